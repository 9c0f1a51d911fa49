"""The vehicle as an Exudyn system: wheelsets, bogie frames, car body, suspensions (issue 9).

Bodies (all ``CreateRigidBody`` with ``RotationRotationVector`` nodes, docs/dynamics.md): the wheelsets
(leading first), the bogie frames, the car body (kind "car") and a guide frame — a rigid body of
GUIDE_MASS_FACTOR × the vehicle mass moving at V without loads. For kind "bogie" the guide frame stands
for the car body (the secondary suspension connects to it, preloaded with ``body_load_N``); for kind
"car" it tows the car body's x through a critically damped towing spring. Suspensions are Exudyn
``ObjectConnectorCartesianSpringDamper`` (x, y, z in track axes) at their positions: primary per axle
box (on the axle, so the spin does not move it), secondary per bogie side, a longitudinal yaw damper per
bogie side. Their static preloads (``offset``) make the start state the static equilibrium.
Weights and the curve's centrifugal load: ``LoadMassProportional`` per body with the specific load
b = (0, b_y, b_z) at the body's own distance along the design line (railwear/vehicle/line.py; updated
per step by the pre-step function where the line varies). Wheel–rail forces: one
``ObjectGenericODE2`` over all bodies with ONE force user function calling ONE jitted kernel
(``railwear.dynamics._vehicle_kernels.vehicle_force_kernel``) for all wheelsets.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from railwear.dynamics import _kernels as K
from railwear.dynamics import _vehicle_kernels as VK
from railwear.dynamics.deposit_spec import deposit_quadrature
from railwear.dynamics.rail_deposit import rail_nodes as _rail_nodes
from railwear.vehicle.wheelset_tables import own_wheelset_profiles, own_wheelset_tables, pack_nodes, pack_tables
from railwear.dynamics.flange_friction import flange_friction_params
from railwear.dynamics.inputs import (build_table, check_model, check_table, profile_nodes, static_state,
                                      wear_law_params, wheel_rail_profiles)
from railwear.dynamics.irregularity import sample_irregularity
from railwear.dynamics.step_guard import StepRateModel, step_rate_model
from railwear.dynamics.stepsize import StepChoice, choose_time_step, kind_safeties, mode_rates
from railwear.dynamics.system import (DEFAULT_CONTACT_DAMPING_RATIO, NO_IRREGULARITY, TRACK_AHEAD_FACTOR,
                                      TRACK_AHEAD_M, TRACK_BEHIND_M, initial_equilibrium, track_at_start)
from railwear.geometry._layout import POS_Z
from railwear.geometry.track import TAPE_CIRCLE_FROM_FLANGE_BACK

from .curve import CurveSpec
from .line import VehiclePlan, check_on_track, vehicle_plan
from .track_support import support_values

GUIDE_MASS_FACTOR = 1.0e6  # guide frame mass / vehicle mass: its speed changes by < 1e-6 relative
GUIDE_INERTIA_M2 = 100.0  # its inertias = mass × this [m²] (a huge, slow frame)
TOWING_FREQUENCY_HZ = 1.0  # kind "car": towing spring of the whole vehicle mass [Hz] ...
TOWING_DAMPING_RATIO = 1.0  # ... critically damped


@dataclass
class VehicleSystem:
    """A built Exudyn vehicle and what its force function and recorder need."""

    SC: object
    mbs: object
    nodes: list  # node numbers of all bodies in the GenericODE2 order (wheelsets, bogies, body, guide)
    names: list
    masses: np.ndarray  # (nb,) [kg] (guide: 0 — its energy is not the vehicle's)
    inertias: np.ndarray  # (nb, 3) [kg m²]
    ref: np.ndarray  # (nb, 3) reference positions [m]
    n_wheelsets: int
    i_guide: int
    params: np.ndarray
    tables: np.ndarray
    irr: np.ndarray
    profile_s: np.ndarray
    work: np.ndarray
    out: np.ndarray
    ledger: np.ndarray
    idle_ledger: np.ndarray
    step: StepChoice
    speed: float
    load: tuple  # specific load (b_y, b_z) [m/s²] at the vehicle centre at the start
    curve: CurveSpec | None
    table: object
    wheel_profiles: tuple
    output_interval: float
    t0: float = 0.0
    ode2_index: list = field(default_factory=list)
    track_nodes: list = field(default_factory=list)  # rail-pair point nodes under the wheelsets (flexible track)
    track_index: list = field(default_factory=list)
    track_mass: float = 0.0  # per rail pair [kg] (vertical; also carried along x)
    track_mass_lateral: float = 0.0  # per rail pair [kg]
    plan: VehiclePlan | None = None  # the design line the bodies follow (railwear/vehicle/line.py)
    s_start: float = 0.0  # the guide frame's distance along the line at the run start [m]
    body_loads: np.ndarray | None = None  # (nb, 2) specific load (b_y, b_z) per body now [m/s²] (guide: 0)
    load_numbers: list = field(default_factory=list)  # Exudyn LoadMassProportional per body (not the guide)
    conn_objects: list = field(default_factory=list)  # Exudyn connector objects, in the order of the VK.C_* rows
    conn_base: np.ndarray | None = None  # (nc, 3) their static preloads; offset = preload + curve_offsets(...)
    guide_load: int = -1  # LoadForceVector on the guide frame (speed per section), -1: none
    guide_mass: float = 0.0  # [kg]
    deposit_quadrature: str = "stages"  # [simulation].deposit_quadrature (railwear/dynamics/deposit_spec.py)
    failure: dict = field(default_factory=dict)
    # the recorder's request for the record of the next force call (railwear/vehicle/recorder.py, _Recorder):
    # None, or (q row, qd row, record row, ledger call count after that call) that the next call — the first
    # RK44 stage of an output step, at (t_n, q_n, qd_n) itself — copies its coordinates and outputs into
    tap: list = field(default_factory=lambda: [None])
    step_rates: StepRateModel | None = None  # the contact modes' rates for the step guard (step_guard.py)

    def record_slice(self) -> slice:
        """The part of ``out`` an output row keeps: patch outputs, records and the vehicle record (contiguous)."""
        a = 6 * len(self.nodes) + 3 * len(self.track_nodes)
        return slice(a, a + self.n_wheelsets * (4 * K.NPOUT + K.NREC) + VK.NVREC)

    def views(self):
        """(gen (6nb+3nt,), patch (nw,2,2,NPOUT), rec (nw,NREC), vrec (NVREC,), deposit, deposit_wear) of ``out``."""
        nb, nw, nn = len(self.nodes), self.n_wheelsets, self.profile_s.shape[1]
        o = self.out
        a = 6 * nb + 3 * len(self.track_nodes)
        b = a + nw * 4 * K.NPOUT
        c = b + nw * K.NREC
        d = c + VK.NVREC
        e = d + nw * 2 * nn
        return (o[:a], o[a:b].reshape(nw, 2, 2, K.NPOUT), o[b:c].reshape(nw, K.NREC), o[c:d],
                o[d:e].reshape(nw, 2, nn), o[e:e + nw * 2 * nn].reshape(nw, 2, nn))

    def rail_views(self):
        """(rail nodes (2, 2, m), rail deposits (nw, 2, 2, m)): the optional rail-side deposit (VK module doc)."""
        nw = self.n_wheelsets
        m = (self.tables.shape[0] - int(self.params[VK.V_N_TABLES] * self.params[VK.V_TABLE_SIZE])) // 4
        nodes = self.tables[self.tables.shape[0] - 4 * m:].reshape(2, 2, m)
        return nodes, self.out[self.out.shape[0] - nw * 4 * m:].reshape(nw, 2, 2, m)

    def evaluate(self, q, qd):
        """One recording call (no ledger, no deposit) at all-body coordinates (q, qd)."""
        VK.vehicle_force_kernel(q, qd, 0.0, self.idle_ledger, self.params, self.tables, self.irr, self.profile_s,
                                self.work, self.out)
        return self.views()


def build_vehicle(model, *, duration: float, load_case=None, curve: CurveSpec | None = None, state=None,
                  wheel_profiles=None, rail_profiles=None, table=None, irregularity=None,
                  time_step: float | None = None, safety: float | None = None, overdamped_safety: float | None = None,
                  contact_damping_ratio: float = DEFAULT_CONTACT_DAMPING_RATIO, fastsim_cells=None,
                  wear_law=None, track_support=None, graphics: bool = False) -> VehicleSystem:
    """Build and assemble the Exudyn system of ``model.vehicle`` (kind "bogie" or "car").

    Parameters as :func:`railwear.dynamics.build_system`. The track is the model's: ``model.track.sections``
    (each body at its own distance along the design line, railwear/vehicle/line.py) and
    ``model.track.flexibility`` (``[track.flexibility]``, a rail-pair mass under each wheelset; None = rigid).
    The RK44 step follows the kind-aware rule (railwear.dynamics.stepsize.kind_safeties: oscillatory modes
    at ``safety`` = OSCILLATORY_SAFETY 0.5, overdamped ones at ``overdamped_safety`` = OVERDAMPED_SAFETY 0.7,
    benchmarks/study_step_size.py); ``safety`` alone is one safety for every mode (``safety=0.4``: the rule
    before 2026-12-17).
    ``curve`` (a steady :class:`CurveSpec`) and ``track_support`` (a ``TrackFlexibility`` or
    ``TrackSupport``) are Python conveniences for models WITHOUT sections / flexibility: giving both a
    model value and the argument raises ValueError. ``state`` a :class:`VehicleState` to continue
    from; ``graphics`` adds
    drawings of wheelsets (revolved profiles), bogie frames and car body (boxes) and rails for Exudyn's
    SolutionViewer.
    """
    import exudyn as exu
    import exudyn.utilities as eu

    vs = model.vehicle
    if vs is None or vs.kind not in ("bogie", "car"):
        raise ValueError("model.vehicle: build_vehicle needs [vehicle] kind = 'bogie' or 'car'")
    flex = getattr(model.track, "flexibility", None)
    if track_support is not None and flex is not None:
        raise ValueError("track_support: the model has [track.flexibility]; give the track's flexibility in the "
                         "model file or as track_support=, not both")
    support = support_values(flex if track_support is None else track_support)
    loading = check_model(model, duration, load_case)
    wear_numbers = wear_law_params(model, wear_law)
    if not (math.isfinite(contact_damping_ratio) and contact_damping_ratio >= 0):
        raise ValueError(f"contact_damping_ratio: expected >= 0, got {contact_damping_ratio!r}")
    ws, ct, sim = model.wheelset, model.contact, model.simulation
    # the design line (railwear/vehicle/line.py): checked before the profiles and the table are built
    V = loading.speed
    b0 = 0.5 * ws.flange_back_distance_m + TAPE_CIRCLE_FROM_FLANGE_BACK
    plan = vehicle_plan(model, curve, V, rail_distance_m=2.0 * b0)
    i_guide_q = 6 * (len(vs.axle_positions()) + len(vs.bogie_positions()) + (1 if vs.body is not None else 0))
    q_state = np.ravel(getattr(state, "q", ())) if state is not None else ()
    x_start = float(q_state[i_guide_q]) if len(q_state) > i_guide_q else 0.0  # checked with the state below
    reach = max(abs(x) for x in vs.axle_positions())
    v_low, v_high = plan.speed_range(V)  # speed per section (line.py): start at the profile's speed
    V = float(plan.speed_at([x_start], V)[0])
    check_on_track(plan, V, x_start - reach, x_start + reach + max(V, v_high) * duration)
    by, bz = (float(v) for v in plan.specific_load(V, [x_start])[0])
    gn = -bz  # specific load pressing on the track [m/s²]
    own = own_wheelset_profiles(wheel_profiles, len(vs.axle_positions()))  # issue 10 "all": None or NW pairs
    wheels, rails = wheel_rail_profiles(model, own[0] if own else wheel_profiles, rail_profiles)
    own_tables = own_wheelset_tables(model, own, rails, table)  # None: one table for every wheelset
    table = own_tables[0] if own_tables else table
    if table is None:
        table, _ = build_table(model, wheels, rails)
    check_table(table)
    nx, ny = (ct.fastsim_cells_x, ct.fastsim_cells_y) if fastsim_cells is None else fastsim_cells
    if int(nx) < 2 or int(ny) < 2:
        raise ValueError(f"fastsim_cells: expected at least (2, 2), got {fastsim_cells!r}")
    nx, ny = int(nx), int(ny)
    e_star = ct.youngs_modulus_Pa / (2.0 * (1.0 - ct.poisson_ratio**2))

    # --- bodies --------------------------------------------------------------------------------------
    data = np.ascontiguousarray(table.data, dtype=float)
    k_mid = min(max(int(round(-float(table.y_start) / float(table.y_step))), 0), data.shape[0] - 1)
    z_ref = -float(0.5 * (data[k_mid, 0, 0, POS_Z] + data[k_mid, 1, 0, POS_Z]))
    xa = vs.axle_positions()
    xb = vs.bogie_positions()
    nw, nbog = len(xa), len(xb)
    bog, car, prim, sec = vs.bogie, vs.body, vs.primary, vs.secondary
    names, masses, inertias, refs = [], [], [], []
    for j, x in enumerate(xa):
        names.append(f"wheelset {j + 1}")
        masses.append(ws.mass_kg)
        inertias.append((ws.roll_inertia_kg_m2, ws.spin_inertia_kg_m2, ws.yaw_inertia_kg_m2))
        refs.append((x, 0.0, z_ref))
    for j, x in enumerate(xb):
        names.append(f"bogie {j + 1}")
        masses.append(bog.mass_kg)
        inertias.append((bog.roll_inertia_kg_m2, bog.pitch_inertia_kg_m2, bog.yaw_inertia_kg_m2))
        refs.append((x, 0.0, bog.cg_height_m))
    if car is not None:
        names.append("car body")
        masses.append(car.mass_kg)
        inertias.append((car.roll_inertia_kg_m2, car.pitch_inertia_kg_m2, car.yaw_inertia_kg_m2))
        refs.append((0.0, 0.0, car.cg_height_m))
    m_vehicle = float(sum(masses)) + vs.body_load_N / gn
    m_guide = GUIDE_MASS_FACTOR * m_vehicle
    names.append("guide frame")
    refs.append((0.0, 0.0, sec.height_m if car is None else car.cg_height_m))
    nb = len(names)
    i_guide = nb - 1
    i_car = nb - 2 if car is not None else i_guide
    refs = np.array(refs, dtype=float)
    masses_e = np.array(masses + [0.0])
    inertias_e = np.array(inertias + [(0.0, 0.0, 0.0)])

    # static loads: body weight on each bogie side, bogie + body share on each axle box
    body_weight = car.mass_kg * gn if car is not None else vs.body_load_N  # on the bogies [N]
    body_lateral = (car.mass_kg if car is not None else vs.body_load_N / gn) * by
    f_sec = body_weight / (2.0 * nbog)  # per bogie side, vertical [N]
    f_sec_y = body_lateral / (2.0 * nbog)
    f_prim = (bog.mass_kg * gn + 2.0 * f_sec) / 4.0  # per axle box (two-axle bogies)
    axle_load = ws.mass_kg * gn + 2.0 * f_prim

    # --- track, initial state ---------------------------------------------------------------------
    if state is not None:
        n_coord = 6 * nb + (3 * nw if support is not None else 0)
        if np.size(getattr(state, "q", ())) != n_coord or np.size(getattr(state, "qd", ())) != n_coord:
            raise ValueError(f"state: expected a VehicleState of this vehicle and track ({n_coord} coordinates), got "
                             f"{type(state).__name__} with {np.size(getattr(state, 'q', ()))}")
        if not (np.all(np.isfinite(state.q)) and np.all(np.isfinite(state.qd))):
            raise ValueError("state: contains non-finite coordinates")
    body_b = np.zeros((nb, 2))
    body_b[:i_guide] = plan.specific_load(V, x_start + refs[:i_guide, 0])
    kappa_w = plan.at(x_start + refs[:nw, 0])[0]
    irr = sample_irregularity(model.track.irregularity, x_start + min(xa) - TRACK_BEHIND_M,
                              x_start + max(xa) + TRACK_AHEAD_FACTOR * max(V, v_high) * duration + TRACK_AHEAD_M,
                              function=irregularity, seed=loading.seed)
    y0 = sim.initial_lateral_shift_m
    roll0, elev0, dz0, static = static_state(table, y0, axle_load, e_star)
    r_mean = 0.5 * (static[0][4] + static[1][4])
    # the suspension geometry (attachment points, preloads) is that of the centred wheelset on ideal track:
    # it must not depend on the initial disturbance or on the irregularity where a run starts (chunks)
    _, elev_c, dz_c, _ = static_state(table, 0.0, axle_load, e_star)
    # flexible track: the rail pair sinks under the axle load (its rest position is the unloaded rail)
    z_track0 = 0.0 if support is None else -axle_load / (2.0 * support["kz"])
    z_nominal = elev_c + dz_c + z_track0
    q_init = np.zeros((nb, 6))
    v_init = np.zeros((nb, 6))
    for j, x in enumerate(xa):
        tp = track_at_start(irr, x)
        qj, _, vj, wj = initial_equilibrium(tp, V, y0, sim.initial_yaw_rad, roll0, elev0 + dz0 + z_track0, r_mean)
        qj[0] = 0.0
        q_init[j] = qj
        v_init[j, 0:3] = vj
        v_init[j, 3:6] = wj
    v_init[nw:, 0] = V
    # in a curve the undeformed suspension holds each bogie the versine towards the curve centre from its
    # wheelsets and the car body from its bogies (curve_offsets): start there (zero on straight track)
    k_all = plan.at(x_start + refs[:, 0])[0]
    for jb, x in enumerate(xb):
        mine = [j for j, xw in enumerate(xa) if nbog == 1 or (xw > 0) == (jb == 0)]
        q_init[nw + jb, 1] = np.mean([-curve_offsets(k_all[nw + jb], k_all[j], xa[j] - x, 0.0, 0.0)[1]
                                      for j in mine])
    if car is not None:
        q_init[i_car, 1] = np.mean([q_init[nw + jb, 1] - curve_offsets(k_all[i_car], k_all[nw + jb], x, 0.0, 0.0)[1]
                                    for jb, x in enumerate(xb)])

    # --- step size ----------------------------------------------------------------------------------
    from railwear.contact._kernels import flexibility_kernel

    _, a_st, b_st, k_st, _ = static[0]
    flex = np.empty(3)
    flexibility_kernel(a_st, b_st, ct.shear_modulus_Pa, ct.poisson_ratio, flex)
    c11 = 8 * a_st / (3 * ct.shear_modulus_Pa * flex[0])  # Kalker 1982, as railwear.dynamics.system
    c22 = 8 * a_st / (3 * ct.shear_modulus_Pa * flex[1])
    f11 = ct.shear_modulus_Pa * a_st * b_st * c11
    f22 = ct.shear_modulus_Pa * a_st * b_st * c22
    V_step = min(V, v_low)  # the step size holds at the lowest speed of the run (creep damping ~ 1/V)

    def rates_at(f11_, f22_, k_hertz=k_st):
        springs = []
        for lab, st, m in (("primary", prim, ws.mass_kg), ("primary on the bogie", prim, bog.mass_kg / 4.0),
                           ("secondary", sec, bog.mass_kg / 2.0)):
            for k_, c_ in zip(st.stiffness, st.damping):
                springs.append((lab, 2.0 * k_, 2.0 * c_, m))
        springs.append(("yaw damper", 0.0, 2.0 * sec.yaw_damping_Ns_per_m, bog.mass_kg / 2.0))
        if support is not None:  # the rail pair between its supports and the two Hertz springs
            springs.append(("track mass on Hertz", 2.0 * k_hertz + 2.0 * support["kz"], 2.0 * support["cz"],
                            2.0 * support["mz"]))
            springs.append(("track lateral", 2.0 * support["ky"], 2.0 * support["cy"], 2.0 * support["my"]))
            # the light lateral rail mass also carries the creep forces' damping 2 f22 / V of the wheelset above
            springs.append(("track lateral creep", 2.0 * support["ky"], 2.0 * support["cy"] + 2.0 * f22_ / V_step,
                            2.0 * support["my"]))
        return mode_rates(speed=V_step, mass=ws.mass_kg, spin_inertia=ws.spin_inertia_kg_m2,
                          roll_inertia=ws.roll_inertia_kg_m2, yaw_inertia=ws.yaw_inertia_kg_m2, radius=r_mean,
                          half_gauge_b0=b0, f11=f11_, f22=f22_, hertz_stiffness=k_hertz,
                          contact_damping_ratio=contact_damping_ratio, springs=springs)

    rates = rates_at(f11, f22)
    oscillatory, overdamped = kind_safeties(safety, overdamped_safety)
    step = choose_time_step(rates, sim.output_interval_s, safety=oscillatory, overdamped_safety=overdamped)
    h_user = sim.time_step_s if time_step is None else time_step
    if h_user:
        if not (math.isfinite(h_user) and h_user > 0):
            raise ValueError(f"time_step: expected > 0 s, got {h_user!r}")
        step = StepChoice(float(h_user), "user", step.rates)

    # --- Exudyn ---------------------------------------------------------------------------------------
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    drawings = _graphics(model, wheels, rails, table, b0, z_ref, nw, nbog, car is not None, vs, duration * V) \
        if graphics else None
    mbs.CreateGround(graphicsDataList=drawings[-1] if drawings else [])
    nodes, bodies, load_numbers = [], [], []
    guide_load = -1
    for i in range(nb):
        if i == i_guide:
            inertia = np.full(3, m_guide * GUIDE_INERTIA_M2)
            mass = m_guide
        else:
            inertia, mass = np.array(inertias_e[i]), masses_e[i]
        b = mbs.CreateRigidBody(inertia=eu.RigidBodyInertia(mass=mass, inertiaTensor=np.diag(inertia)),
                                nodeType=exu.NodeType.RotationRotationVector, referencePosition=list(refs[i]),
                                referenceRotationMatrix=np.eye(3), returnDict=True,
                                graphicsDataList=drawings[i] if drawings and i < len(drawings) - 1 else [])
        nodes.append(b["nodeNumber"])
        bodies.append(b["bodyNumber"])
        if i == i_guide and plan.variable_speed:  # the force that makes it follow V(s) (simulate.py)
            mg = mbs.AddMarker(eu.MarkerBodyPosition(bodyNumber=b["bodyNumber"]))
            guide_load = mbs.AddLoad(eu.LoadForceVector(markerNumber=mg, loadVector=[0.0, 0.0, 0.0]))
        if i != i_guide:
            mm = mbs.AddMarker(eu.MarkerBodyMass(bodyNumber=b["bodyNumber"]))
            load_numbers.append(mbs.AddLoad(eu.LoadMassProportional(markerNumber=mm,
                                                                    loadVector=[0.0, *body_b[i]])))
    track_nodes = []
    if support is not None:  # one rail-pair mass per wheelset, moving along x with it
        m_z, m_y = 2.0 * support["mz"], 2.0 * support["my"]
        for j, x in enumerate(xa):
            n_t = mbs.AddNode(eu.NodePoint(referenceCoordinates=[x, 0.0, 0.0], initialCoordinates=[0.0, 0.0, z_track0],
                                           initialVelocities=[V, 0.0, 0.0]))
            # lateral and vertical moving track masses differ ([track.flexibility]): a diagonal mass matrix
            # of this node alone (x carries the vertical mass; no force acts on it along x)
            mbs.AddObject(eu.ObjectGenericODE2(nodeNumbers=[n_t], massMatrix=np.diag([m_z, m_y, m_z]),
                                               visualization=eu.VObjectGenericODE2(show=False)))
            track_nodes.append(n_t)
    conn = []  # connector rows for the kernel's energy ledger (VK.C_*)
    conn_base = []  # their static preloads (without the curve's kinematic offset)
    hide = eu.VObjectConnectorCartesianSpringDamper(show=False)

    conn_objects = []  # their Exudyn object numbers
    kappa_b = plan.at(x_start + refs[:, 0])[0]  # κ at every body (guide included) at the start

    def connect(ia, ra, ib, rb, k, c, off):
        ma = mbs.AddMarker(eu.MarkerBodyRigid(bodyNumber=bodies[ia], localPosition=list(ra)))
        mb = mbs.AddMarker(eu.MarkerBodyRigid(bodyNumber=bodies[ib], localPosition=list(rb)))
        # the curve's kinematic offset (curve_offsets) added to the static preload ``off``
        full = np.asarray(off, float) + curve_offsets(kappa_b[ia], kappa_b[ib], refs[ib, 0] - refs[ia, 0],
                                                      rb[0], rb[1])
        conn_objects.append(mbs.AddObject(eu.ObjectConnectorCartesianSpringDamper(
            markerNumbers=[ma, mb], stiffness=list(k), damping=list(c), offset=[float(v) for v in full],
            visualization=hide)))
        conn.append([ia, *ra, ib, *rb, *k, *c, *full])
        conn_base.append(list(off))

    for j, x in enumerate(xa):  # primary: bogie (a) → axle box on the axle (b)
        ib_ = nw + (0 if nbog == 1 or x > 0 else 1)
        for side in (1.0, -1.0):
            rb = (0.0, side * prim.lateral_semi_spacing_m, 0.0)
            pw = refs[j] + np.array([0.0, 0.0, z_nominal]) + np.array(rb)
            ra = tuple(pw - refs[ib_])
            off = np.zeros(3)
            off[2] = -f_prim / prim.vertical_stiffness_N_per_m  # pushes the wheelset down by f_prim
            connect(ib_, ra, j, rb, prim.stiffness, prim.damping, off)
    top = i_car  # the body above the bogies: car body, or the guide frame for kind "bogie"
    for jb, x in enumerate(xb):  # secondary and yaw dampers: body (a) → bogie (b)
        ib_ = nw + jb
        for side in (1.0, -1.0):
            p = np.array([x, side * sec.lateral_semi_spacing_m, sec.height_m])
            off = np.zeros(3)
            off[2] = -f_sec / sec.vertical_stiffness_N_per_m
            if sec.lateral_stiffness_N_per_m > 0:  # the body's lateral load (curve) on the bogie: +f_sec_y
                off[1] = f_sec_y / sec.lateral_stiffness_N_per_m
            connect(top, tuple(p - refs[top]), ib_, tuple(p - refs[ib_]), sec.stiffness, sec.damping, off)
            if sec.yaw_damping_Ns_per_m > 0:
                p = np.array([x, side * sec.yaw_damper_semi_spacing_m, sec.height_m])
                connect(top, tuple(p - refs[top]), ib_, tuple(p - refs[ib_]), (0.0, 0.0, 0.0),
                        (sec.yaw_damping_Ns_per_m, 0.0, 0.0), (0.0, 0.0, 0.0))
    if car is not None:  # tow the car body's x from the guide frame
        w_t = 2.0 * math.pi * TOWING_FREQUENCY_HZ
        m_tot = float(np.sum(masses_e))
        connect(i_guide, (0.0, 0.0, 0.0), i_car, (0.0, 0.0, 0.0), (m_tot * w_t**2, 0.0, 0.0),
                (2.0 * TOWING_DAMPING_RATIO * m_tot * w_t, 0.0, 0.0), (0.0, 0.0, 0.0))

    # --- kernel arrays --------------------------------------------------------------------------------
    profile_s = pack_nodes(wheels, own)  # (2, n), or (2 NW, n) with a table per wheelset
    nn = profile_s.shape[1]
    wsp = np.zeros(K.NPARAM)
    wsp[K.P_SPEED] = V
    wsp[K.P_FRICTION] = loading.friction
    wsp[K.P_E_STAR] = e_star
    wsp[K.P_SHEAR] = ct.shear_modulus_Pa
    wsp[K.P_POISSON] = ct.poisson_ratio
    wsp[K.P_NX], wsp[K.P_NY] = nx, ny
    wsp[K.P_BOUND] = 0.0 if ct.traction_bound == "elliptic" else 1.0
    wsp[K.P_ZETA] = contact_damping_ratio
    wsp[K.P_MASS_PER_WHEEL] = 0.5 * ws.mass_kg
    wsp[K.P_CONTACT_ON] = 1.0
    wsp[K.P_Z0] = z_ref
    wsp[K.P_IRR_X0], wsp[K.P_IRR_DX], wsp[K.P_IRR_N] = irr.x0, irr.dx, irr.values.shape[0]
    ny_tab = data.shape[0]
    wsp[K.P_YMIN] = float(table.y_start)
    wsp[K.P_YMAX] = float(table.y_start) + float(table.y_step) * (ny_tab - 1)
    wsp[K.P_KAPPA] = 0.0  # per wheelset below (and per step from the plan, railwear/vehicle/simulate.py)
    from railwear.geometry.yaw_table import kernel_table, widening_at  # issue 9 item 5: (y, ψ) table, widening

    # one kernel table for every wheelset, or one per wheelset (issue 10 "all"), each stacked over the yaw
    # nodes for a "tabulated" model
    blocks = [kernel_table(model, t, w, rails) for t, w in
              ([(table, wheels)] if own_tables is None else zip(own_tables, own))]
    _, _, data_k, wsp[K.P_YAW_N], wsp[K.P_YAW_STEP] = blocks[0]
    for index, value in wear_numbers.items():
        wsp[index] = value
    for index, value in flange_friction_params(load_case, model.contact.friction).items():  # issue 10: μ per patch
        wsp[index] = value
    head = np.zeros(VK.NV_HEAD)
    head[VK.V_NW], head[VK.V_NB], head[VK.V_NC], head[VK.V_FRAME] = nw, nb, len(conn), i_guide
    head[VK.V_Y_START], head[VK.V_Y_STEP], head[VK.V_NY_TAB] = float(table.y_start), float(table.y_step), data_k.shape[0]
    head[VK.V_NX], head[VK.V_NY], head[VK.V_NNODES] = nx, ny, nn
    head[VK.V_OFF_WS] = VK.NV_HEAD
    head[VK.V_OFF_REF] = VK.NV_HEAD + nw * K.NPARAM
    head[VK.V_OFF_CONN] = head[VK.V_OFF_REF] + 3 * nb
    head[VK.V_NT] = len(track_nodes)
    head[VK.V_OFF_TRACK] = head[VK.V_OFF_CONN] + VK.NCF * len(conn)
    tables, head[VK.V_N_TABLES], head[VK.V_TABLE_SIZE] = pack_tables([b[:3] for b in blocks], _rail_nodes(rails))
    supports = np.zeros((len(track_nodes), VK.NTF))
    if support is not None:
        supports[:, VK.T_KY] = 2.0 * support["ky"]  # both wheels' supports
        supports[:, VK.T_CY] = 2.0 * support["cy"]
        supports[:, VK.T_KZ] = 2.0 * support["kz"]
        supports[:, VK.T_CZ] = 2.0 * support["cz"]
    params = np.ascontiguousarray(np.concatenate([head, np.tile(wsp, nw), refs.ravel(),
                                                  np.array(conn, dtype=float).ravel(), supports.ravel()]))
    params[VK.NV_HEAD + K.P_KAPPA:VK.NV_HEAD + nw * K.NPARAM:K.NPARAM] = kappa_w
    # the line's gauge widening per wheelset (issue 9 item 5)
    params[VK.NV_HEAD + K.P_WIDENING:VK.NV_HEAD + nw * K.NPARAM:K.NPARAM] = widening_at(plan, x_start + refs[:nw, 0])
    n_rail = _rail_nodes(rails).shape[-1]  # the rail-side deposit (railwear/dynamics/rail_deposit.py)
    irr_arr = np.ascontiguousarray(irr.values if irr.values.size else NO_IRREGULARITY)
    system = VehicleSystem(
        SC=SC, mbs=mbs, nodes=nodes, names=names, masses=masses_e, inertias=inertias_e, ref=refs, n_wheelsets=nw,
        i_guide=i_guide, params=params, tables=tables, irr=irr_arr, profile_s=profile_s,
        work=np.zeros(VK.work_size(nx, ny)), out=np.zeros(VK.out_size(nb, nw, nn, len(track_nodes), n_rail)),
        ledger=np.zeros(K.NLEDGER + 2 * nw),  # + per-wheel patch energy (VK.vehicle_force_kernel)
        idle_ledger=np.zeros(K.NLEDGER), step=step, speed=V, load=(by, bz), curve=curve, table=table,
        wheel_profiles=wheels, output_interval=sim.output_interval_s, track_nodes=track_nodes,
        track_mass=0.0 if support is None else 2.0 * support["mz"],
        track_mass_lateral=0.0 if support is None else 2.0 * support["my"], plan=plan, s_start=x_start,
        body_loads=body_b, load_numbers=load_numbers, conn_objects=conn_objects,
        conn_base=np.array(conn_base, dtype=float).reshape(-1, 3), guide_load=guide_load, guide_mass=m_guide,
        deposit_quadrature=deposit_quadrature(model),
        step_rates=step_rate_model(rates_at, f11, f22, wsp, k_st))  # the run-time step guard (dynamics/step_guard.py)
    # no mass matrix: the bodies carry their own (a zero dense block would couple all nodes in the solver)
    mbs.AddObject(eu.ObjectGenericODE2(nodeNumbers=nodes + track_nodes,
                                       forceUserFunction=_force_function(system)))
    mbs.Assemble()
    sd = mbs.systemData
    init = exu.ConfigurationType.Initial
    qi = np.array(sd.GetODE2Coordinates(configuration=init))
    vi = np.array(sd.GetODE2Coordinates_t(configuration=init))
    system.ode2_index = [mbs.GetNodeODE2Index(n) for n in nodes]
    system.track_index = [mbs.GetNodeODE2Index(n) for n in track_nodes]
    q_flat = np.concatenate([q_init.ravel(), np.tile([0.0, 0.0, z_track0], len(track_nodes))])
    v_flat = np.concatenate([v_init.ravel(), np.tile([V, 0.0, 0.0], len(track_nodes))])
    if state is not None:
        q_flat = np.asarray(state.q, float).copy()
        v_flat = np.asarray(state.qd, float).copy()
        system.t0 = float(state.time)
    for i, i0 in enumerate(system.ode2_index):
        qi[i0:i0 + 6] = q_flat[6 * i:6 * i + 6]
        vi[i0:i0 + 6] = v_flat[6 * i:6 * i + 6]
    for j, i0 in enumerate(system.track_index):
        qi[i0:i0 + 3] = q_flat[6 * nb + 3 * j:6 * nb + 3 * j + 3]
        vi[i0:i0 + 3] = v_flat[6 * nb + 3 * j:6 * nb + 3 * j + 3]
    sd.SetODE2Coordinates(qi, configuration=init)
    sd.SetODE2Coordinates_t(vi, configuration=init)
    system.evaluate(np.ascontiguousarray(q_flat), np.ascontiguousarray(v_flat))  # compile/warm the kernel
    return system


def curve_offsets(kappa_a, kappa_b, d, rbx, rby):
    """Kinematic offset (x, y) [m] of a suspension connector from body a to the point (rbx, rby) of body b
    (body frame) whose reference lies ``d`` = x_b - x_a [m] further along a curve of curvature κ_a at a,
    κ_b at b (linear in between; scalars or arrays). In track coordinates (each body relative to its own
    local track frame) b's frame is turned by the heading ψ = d (κ_a + κ_b) / 2 and lies the versine
    v = d² (2 κ_a + κ_b) / 6 to the left of a's (constant κ: κ d, κ d² / 2; κ > 0 curving left,
    docs/conventions.md). The undeformed connector then has p_b - p_a = (ψ r_by, -v - ψ r_bx) in track
    coordinates: that is the offset (the point's true position in a's frame is the track-coordinate one
    plus (-ψ r_by, v + ψ r_bx))."""
    psi = d * (np.asarray(kappa_a) + kappa_b) / 2.0
    v = d * d * (2.0 * np.asarray(kappa_a) + kappa_b) / 6.0
    return np.stack([psi * rby, -v - psi * rbx, np.zeros_like(psi)], axis=-1)


BOGIE_BOX_MARGIN_M = 0.6  # drawn bogie frame: wheelbase + this long [m], 0.3 m high
BODY_BOX = (3.0, 2.8, 2.6)  # drawn car body: bogie centres + 3 m long, 2.8 m wide, 2.6 m high [m]
RAILS_MARGIN_M = 15.0  # drawn rails reach this far beyond the vehicle's axles [m]


def _graphics(model, wheels, rails, table, b0, z_ref, nw, nbog, has_body, vs, run_length):
    """Drawings per body in system order (wheelsets, bogies, car body, guide: none) and the ground's rails."""
    import exudyn.graphics as gr

    from railwear.dynamics.graphics import rail_graphics, scene_geometry, wheelset_graphics

    scene = scene_geometry(wheels, rails, table, model.track.rail_inclination, b0, model.wheelset.nominal_radius_m,
                           z_ref)
    out = [wheelset_graphics(scene) for _ in range(nw)]
    grey = [0.45, 0.45, 0.5, 1.0]
    out += [[gr.Brick(size=[vs.wheelbase_m + BOGIE_BOX_MARGIN_M, 2.0 * vs.primary.lateral_semi_spacing_m, 0.3],
                      color=grey)] for _ in range(nbog)]
    if has_body:
        out.append([gr.Brick(size=[vs.bogie_pivot_distance_m + BODY_BOX[0], BODY_BOX[1], BODY_BOX[2]],
                             color=[0.2, 0.4, 0.7, 0.5])])
    out.append([])  # guide frame
    reach = max(abs(x) for x in vs.axle_positions()) + RAILS_MARGIN_M
    out.append(rail_graphics(scene, -reach, run_length + reach))
    return out


def _force_function(system: VehicleSystem):
    """Exudyn force user function: one conversion of q, q_t, one kernel call for the whole vehicle."""
    kernel = VK.vehicle_force_kernel
    ledger, params, tables, irr, prof, work, out = (system.ledger, system.params, system.tables, system.irr,
                                                    system.profile_s, system.work, system.out)
    nb6 = 6 * len(system.nodes) + 3 * len(system.track_nodes)
    gen = out[:nb6]
    i_fin = nb6 + system.n_wheelsets * (4 * K.NPOUT + K.NREC) + VK.VR_FINITE
    l_bad, l_calls, l_h = K.L_BAD_STAGE, K.L_CALLS, K.L_H
    fail = system.failure
    tap = system.tap
    recorded = out[system.record_slice()]
    # Exudyn hands q and q_t over as Python lists: converted into arrays allocated once (no allocation per
    # call; docs/performance.md, "The recorder's tap"); the kernel only reads them, a failure and an output
    # row take copies
    qa, qda = np.zeros(nb6), np.zeros(nb6)

    def force(mbs, t, itemIndex, q, q_t):
        try:
            qa[:] = q
            qda[:] = q_t
            kernel(qa, qda, t, ledger, params, tables, irr, prof, work, out)
            if out[i_fin] == 0.0:
                raise FloatingPointError("non-finite state or wheel-rail force")
            if ledger[l_bad] != 0.0:
                raise RuntimeError(f"unexpected RK44 stage sequence: force call {int(ledger[l_calls]) - 1} "
                                   f"at t = {t!r} s does not match the step {ledger[l_h]!r} s")
            rows = tap[0]
            if rows is not None:  # an output row at this call's state (the first RK44 stage of the step)
                tap[0] = None
                if ledger[l_calls] != rows[3]:
                    raise RuntimeError(f"output row: force call {int(ledger[l_calls]) - 1} at t = {t!r} s is not "
                                       f"the first RK44 stage (call {int(rows[3]) - 1}) of the output step")
                rows[0][:] = qa
                rows[1][:] = qda
                rows[2][:] = recorded
            return gen
        except BaseException as exc:
            if not fail:
                fail.update(time=system.t0 + t, q=qa.copy(), qd=qda.copy(), error=exc)
            raise

    return force
