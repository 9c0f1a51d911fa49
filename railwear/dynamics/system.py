"""The Exudyn system of the rigid wheelset on straight track (docs/dynamics.md).

- the wheelset: one rigid body, node ``RotationRotationVector`` (Lie-group rotation vector; the only
  rotation parametrisation that works with Exudyn's explicit solvers while the axle spins, see
  ../shared/reference/exudyn_notes.md), 6 DOF, spinning freely;
- the forward speed: a guide mass (``Node1D`` + ``ObjectMass1D`` of GUIDE_MASS_FACTOR times the
  wheelset mass) moving at V, coupled to the body's x by an ``ObjectConnectorCoordinateSpringDamper``
  (the primary longitudinal stiffness/damping of the model, or a stiff towing spring); its force times
  the guide's speed is the towing power;
- gravity, axle load, the lateral/yaw primary suspension to the frame moving along the ideal track, and
  the wheel–rail forces: one ``ObjectGenericODE2`` whose force user function calls the jitted kernel
  ``railwear.dynamics._kernels.wheelset_force_kernel``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from railwear._threads import with_single_threaded_blas
from railwear.geometry._layout import NFIELD, POS_Z
from railwear.geometry.track import TAPE_CIRCLE_FROM_FLANGE_BACK

from . import _kernels as K
from .graphics import Scene, rail_graphics, scene_geometry, wheelset_graphics
from .flange_friction import flange_friction_params
from .inputs import (build_table, check_model, check_table, profile_nodes, static_state, wear_law_params,
                     wheel_rail_profiles)
from .irregularity import IrregularitySamples, sample_irregularity
from .rail_deposit import rail_nodes as _rail_nodes
from .step_guard import StepRateModel, step_rate_model
from .stepsize import DEFAULT_SAFETY, StepChoice, choose_time_step, mode_rates

GRAVITY = 9.81  # [m/s²] (conventions: -9.81 along z)
GUIDE_MASS_FACTOR = 1.0e6  # guide mass / wheelset mass: its speed changes by < 1e-6 relative
TOWING_FREQUENCY_HZ = 20.0  # default towing spring: wheelset-mass frequency [Hz] (no longitudinal suspension)
TOWING_DAMPING_RATIO = 1.0  # its damping ratio (critically damped)
DEFAULT_CONTACT_DAMPING_RATIO = 0.1  # damping of the linearised Hertz spring (stands for track damping)
WORK_SIZE = 64  # scratch floats of the force kernel (it uses work[0:34]; room to grow)
NO_IRREGULARITY = np.zeros((2, 4))  # ideal track: two zero samples of (y, dy/dx, z, dz/dx) for the kernel
STATE_SPEED_TOLERANCE = 1e-3  # a continued state must come from a run at this speed to this relative tolerance
# a continued state whose axle height is further than this from its static height on the track at its
# position comes from another track or geometry [m] (dynamic excursions: < 0.1 mm on S1002/60E1; a
# vertical irregularity of the ERRI-low class moves the track by ±5-10 mm between seeds)
STATE_HEIGHT_TOLERANCE_M = 2.0e-3
TRACK_BEHIND_M = 1.0  # the irregularity is sampled from this far behind the start [m] ...
TRACK_AHEAD_FACTOR = 1.2  # ... to this factor times V·duration (the wheelset may run ahead of the guide) ...
TRACK_AHEAD_M = 5.0  # ... plus this margin [m]
RAILS_BEHIND_M = 2.0  # drawn rails: from this far behind the start [m]
RAILS_AHEAD_M = 3.0  # to this far beyond the end of the run [m]


@dataclass
class SimulationState:
    """The state to continue a run: absolute time [s], Exudyn coordinates of the wheelset node and of
    the guide (q (6,) displacement from (0, 0, z_ref) and rotation vector; qd (6,) velocity and body-frame
    angular velocity; guide position [m] and speed [m/s])."""

    time: float
    q: np.ndarray
    qd: np.ndarray
    guide_position: float
    guide_velocity: float
    track: np.ndarray | None = None  # issue 11: vertical track (rail z, sleeper z, rail v, sleeper v) [m, m/s]


@dataclass
class WheelsetSystem:
    """A built (assembled) Exudyn wheelset system and everything its force function needs."""

    SC: object
    mbs: object
    body_node: int
    guide_node: int
    force_object: int
    params: np.ndarray
    table: object
    track: object
    wheel_profiles: tuple
    rail_profiles: tuple
    profile_s: np.ndarray
    irregularity: IrregularitySamples
    step: StepChoice
    speed: float
    friction: float
    t0: float
    x0: float
    z_ref: float
    b0: float
    r0: float
    mass: float
    inertia: np.ndarray
    towing_stiffness: float
    towing_damping: float
    output_interval: float
    scene: Scene | None = None
    buffers: dict = field(default_factory=dict)
    extra_force: object = None
    failure: dict = field(default_factory=dict)
    step_rates: StepRateModel | None = None  # the contact modes' rates for the step guard (step_guard.py)
    external_energy: float = 0.0  # work of extra_force at the RK44 stages [J]
    plan: object = None  # the design line it follows (railwear.vehicle.line.wheelset_plan), None: straight/steady
    carried_mass: float = 0.0  # m + F_v/g [kg]: the mass the curve's specific load acts on
    deposit_quadrature: str = "stages"  # [simulation].deposit_quadrature (railwear/dynamics/deposit_spec.py)

    def evaluate(self, q, qd, dt_deposit: float = 0.0):
        """Run the kernel at (q, qd): returns (gen (6,), patch_out (2,2,NPOUT), rec (NREC,)) (views)."""
        b = self.buffers
        if "surface_mode" in b:  # issue 11: wheel surface and vertical track (surface_system)
            from .surface_system import evaluate

            return evaluate(self, q, qd, dt_deposit)
        K.wheelset_force_kernel(q, qd, 0.0, b["idle_ledger"], self.params, b["y_start"], b["y_step"], b["roll"],
                                b["elev"], b["data"],
                                b["irr"], self.profile_s, b["work"], b["rot"], b["pats"], b["px"],
                                b["py"], b["pd"], b["strip"], b["gen"], b["patch"], b["rec"], b["deposit"],
                                b["strip_wear"], b["deposit_wear"], dt_deposit, b["rail_nodes"], b["rail_dep"])
        return b["gen"], b["patch"], b["rec"]


def _rotation_matrix(yaw: float, roll: float) -> np.ndarray:
    """A = Rz(yaw)·Rx(roll): the axle (body y) direction (-sinψ cosφ, cosψ cosφ, sinφ)."""
    cy, sy, cr, sr = math.cos(yaw), math.sin(yaw), math.cos(roll), math.sin(roll)
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    return rz @ rx


def _rotation_vector(A) -> np.ndarray:
    """Rotation vector [rad] of the rotation matrix A (3, 3), or (n, 3) for a stack A (n, 3, 3): one scipy
    call for the stack, bit for bit the per-matrix values (tests/dynamics/test_packed.py) at a fraction of
    the cost (a call costs ≈ 0.3 ms of checks, whatever the stack size: issue 13, docs/dynamics.md)."""
    from scipy.spatial.transform import Rotation

    return Rotation.from_matrix(A).as_rotvec()


def _rotation_from_vector(v) -> np.ndarray:
    out = np.empty((3, 3))
    K.rotation_from_vector.py_func(np.asarray(v, dtype=float), out)
    return out


class TrackPoint(NamedTuple):
    """The irregular track at one distance: offsets y, z [m], slopes dy/dx, dz/dx [-] and their
    derivatives d²y/dx², d²z/dx² [1/m] (finite differences of the sampled slopes)."""

    y: float
    dy: float
    z: float
    dz: float
    ddy: float
    ddz: float


def track_at_start(irr: IrregularitySamples, x: float) -> TrackPoint:
    """The sampled irregularity at distance x [m] (ideal track: zeros)."""
    if irr.values.shape[0] < 2:
        return TrackPoint(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    y, dy, z, dz = (float(v) for v in irr.at(x))
    h = irr.dx
    lo, hi = irr.at(x - h), irr.at(x + h)
    return TrackPoint(y, dy, z, dz, float(hi[1] - lo[1]) / (2 * h), float(hi[3] - lo[3]) / (2 * h))


def track_rotation(tp: TrackPoint) -> np.ndarray:
    """R = Rz(α)·Ry(-β), α = atan(dy/dx), β = atan(dz/dx): local track axes → track axes (the kernel's
    local frame, railwear.dynamics._kernels)."""
    a, b = math.atan(tp.dy), math.atan(tp.dz)
    ca, sa, cb, sb = math.cos(a), math.sin(a), math.cos(b), math.sin(b)
    rz = np.array([[ca, -sa, 0.0], [sa, ca, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[cb, 0.0, -sb], [0.0, 1.0, 0.0], [sb, 0.0, cb]])  # Ry(-β)
    return rz @ ry


def initial_equilibrium(tp: TrackPoint, speed: float, y_rel: float, yaw_rel: float, roll: float, z_rel: float,
                        rolling_radius: float):
    """Static equilibrium of the wheelset on the track as it is at the start point, moving with it.

    Position: the track offsets plus the shift y_rel [m] and height z_rel [m] (table elevation + static
    Hertz approach) relative to the track; orientation A = R·Rz(ψ)·Rx(φ) with R the local track frame
    (so that the kernel sees roll φ and yaw ψ relative to the track); velocity (V, V·dy/dx, V·dz/dx)
    (the guide keeps x at V); angular velocity: pure rolling about the axle (|v_local|/r) plus the
    heading rate of the track, V·d²y/dx²/(1 + (dy/dx)²), about z.
    Returns (q (6,), A (3, 3), velocity (3,), body-frame angular velocity (3,)).
    """
    R = track_rotation(tp)
    A = R @ _rotation_matrix(yaw_rel, roll)
    q = np.zeros(6)
    q[1] = tp.y + y_rel
    q[2] = tp.z + z_rel
    q[3:6] = _rotation_vector(A)
    v = np.array([speed, speed * tp.dy, speed * tp.dz])
    v_along = float((R.T @ v)[0])
    heading_rate = speed * tp.ddy / (1.0 + tp.dy * tp.dy)
    w_global = (v_along / rolling_radius) * A[:, 1] + np.array([0.0, 0.0, heading_rate])
    return q, A, v, A.T @ w_global


@with_single_threaded_blas
def build_system(model, *, duration: float, load_case=None, state: SimulationState | None = None,
                 wheel_profiles=None, rail_profiles=None, table=None, irregularity=None,
                 time_step: float | None = None, safety: float = DEFAULT_SAFETY,
                 contact_damping_ratio: float = DEFAULT_CONTACT_DAMPING_RATIO, contact: bool = True,
                 fastsim_cells: tuple[int, int] | None = None, extra_force=None, graphics: bool = False,
                 wear_law=None, curve=None, surface=None, vertical_track=None) -> WheelsetSystem:
    """Build and assemble the Exudyn wheelset system (see the module docstring).

    Parameters
    ----------
    model : railwear.model.Model
    duration : float
        Simulated time the system will run [s] (sizes the track irregularity and the rail graphics).
    load_case : railwear.model.LoadCase, optional
        Overrides speed, friction and irregularity seed.
    state : SimulationState, optional
        Continue from this state (``SimulationResult.final_state``); else start from the model's
        initial lateral shift and yaw at the static Hertz equilibrium, pure rolling.
    wheel_profiles, rail_profiles : (left, right) Profiles, optional
        Override the model's profile names (the wear driver passes worn wheels).
    table : packed contact table, optional
        Reuse a prebuilt table (``railwear.geometry.ContactTable`` or any object with the packed fields).
    irregularity : callable, optional
        User track irregularity ``f(x) -> (y, z)`` [m] of the distance [m]; overrides the model's.
    time_step : float, optional
        RK44 step [s]; default from the model (``time_step_s``, 0 = automatic from the stiffest mode).
    safety : float
        Fraction of the RK4 stability limit for the automatic step.
    contact_damping_ratio : float
        Damping ratio of the linearised Hertz springs [-] (≥ 0).
    contact : bool
        False switches the wheel–rail forces off (the benchmark's floor).
    fastsim_cells : (nx, ny), optional
        FASTSIM grid; default the model's ``fastsim_cells_x/_y``.
    extra_force : callable, optional
        ``extra_force(t, q, qd) -> (6,)`` generalized force added to the wheelset (global force [N],
        body-frame torque [N m]), e.g. a lateral impulse.
    graphics : bool
        Add wheel and rail graphics drawn from the profiles (for the solution viewer).
    curve : railwear.vehicle.CurveSpec, optional
        A steady curve (curvature, cant; default straight track). The wheelset then runs in track
        coordinates along the design line, its suspension frame following the design line: the
        creepages see the frame's turning rate V κ, and the weight plus axle load act as the specific load
        (b_y, b_z) of the curve (gravity of the cant and centrifugal term) on the mass m + F_v/g.
    wear_law : mapping, optional
        Overrides of the local wear law evaluated per FASTSIM cell (default: ``model.wear``), keys
        ``law``, ``beta_over_rho_m3_per_J``, ``severe_power_density_W_per_m2``, ``severe_factor``,
        ``density_kg_per_m3``, ``hardness_Pa``, ``kth_coefficient``, ``environment_factor``
        (railwear.dynamics.inputs.wear_law_params).
    surface : railwear.roundness.WheelSurface or (left, right) pair, optional
        Issue 11: the wheels' radius deviation r(s, τ) enters the contact (docs/roundness.md), the patch
        energy and wear are also deposited per (s, τ) cell, and a vertical track is put under the wheelset.
    vertical_track : railwear.track.vertical.VerticalTrack or False, optional
        The lumped vertical track under the wheelset (per wheel; default with a surface: the published
        BALLASTED_60E1_MPE2017 lumped track; False: rigid rails). Given alone it runs without a surface.
    """
    import exudyn as exu
    import exudyn.utilities as eu

    loading = check_model(model, duration, load_case)
    _refuse_track_layout(model)
    wear_numbers = wear_law_params(model, wear_law)
    if not (math.isfinite(contact_damping_ratio) and contact_damping_ratio >= 0):
        raise ValueError(f"contact_damping_ratio: expected >= 0, got {contact_damping_ratio!r}")
    if extra_force is not None and not callable(extra_force):
        raise ValueError("extra_force: expected a callable f(t, q, qd) -> (6,)")
    ws, ct, sim = model.wheelset, model.contact, model.simulation
    from .deposit_spec import deposit_quadrature, refuse_step

    quadrature = deposit_quadrature(model)
    if surface is not None or (vertical_track is not None and vertical_track is not False):
        refuse_step(quadrature, "the wheel surface r(s, τ) and its (s, τ) deposit (issue 11)")
    wheels, rails = wheel_rail_profiles(model, wheel_profiles, rail_profiles)
    track = None
    if table is None:
        table, track = build_table(model, wheels, rails)
    check_table(table)
    nx, ny = (ct.fastsim_cells_x, ct.fastsim_cells_y) if fastsim_cells is None else fastsim_cells
    if int(nx) < 2 or int(ny) < 2:
        raise ValueError(f"fastsim_cells: expected at least (2, 2), got {fastsim_cells!r}")
    nx, ny = int(nx), int(ny)

    mass = ws.mass_kg
    inertia = np.array([ws.roll_inertia_kg_m2, ws.spin_inertia_kg_m2, ws.yaw_inertia_kg_m2])
    weight = mass * GRAVITY + ws.vertical_load_N
    kappa, load_y = 0.0, 0.0
    from railwear.vehicle.line import wheelset_plan  # the design line, when the model has sections

    x_from = 0.0 if state is None else float(state.q[0])
    line = wheelset_plan(model, curve, loading.speed, x_from, x_from + loading.speed * duration,
                         ws.flange_back_distance_m + 2.0 * TAPE_CIRCLE_FROM_FLANGE_BACK)
    if line is not None:
        curve = line[1]  # the line at the start; the pre-step function follows it (railwear/dynamics/simulate.py)
    if curve is not None:  # issue 9: steady curve in track coordinates (railwear/vehicle/curve.py)
        from railwear.vehicle.curve import CurveSpec

        if not isinstance(curve, CurveSpec):
            raise ValueError(f"curve: expected a railwear.vehicle.CurveSpec, got {type(curve).__name__}")
        by, bz = curve.specific_load(loading.speed)
        if not bz < 0:
            raise ValueError(f"curve: at {loading.speed:g} m/s the centrifugal load lifts the wheelset off the track")
        carried = weight / GRAVITY  # the mass whose weight the wheels carry: m + F_v/g
        weight, load_y, kappa = -carried * bz, carried * by, curve.at(0.0)[0]
    e_star = ct.youngs_modulus_Pa / (2.0 * (1.0 - ct.poisson_ratio**2))
    susp = model.suspension
    k_y = susp.lateral_stiffness_N_per_m if susp else 0.0
    c_y = susp.lateral_damping_Ns_per_m if susp else 0.0
    k_psi = susp.yaw_stiffness_Nm_per_rad if susp else 0.0
    c_psi = susp.yaw_damping_Nms_per_rad if susp else 0.0
    if susp and susp.longitudinal_stiffness_N_per_m > 0:
        k_tow, c_tow = susp.longitudinal_stiffness_N_per_m, susp.longitudinal_damping_Ns_per_m
    else:
        w_tow = 2 * math.pi * TOWING_FREQUENCY_HZ
        k_tow, c_tow = mass * w_tow**2, 2 * TOWING_DAMPING_RATIO * mass * w_tow
    V = loading.speed

    # the track irregularity over the run (a deterministic function of the distance: chunks see one track)
    x_start = 0.0 if state is None else float(state.q[0])
    irr = sample_irregularity(model.track.irregularity, x_start - TRACK_BEHIND_M,
                              x_start + TRACK_AHEAD_FACTOR * V * duration + TRACK_AHEAD_M,
                              function=irregularity, seed=loading.seed)
    track0 = track_at_start(irr, x_start)

    # initial state: the static equilibrium on the track as it is at the start point (fresh run), or the
    # continued state (checked against the same track)
    if state is None:
        y_init = sim.initial_lateral_shift_m  # relative to the (irregular) track, as `lateral_shift`
    else:
        y_init = float(state.q[1]) - track0.y
    y_lo_tab = float(table.y_start)
    y_hi_tab = y_lo_tab + float(table.y_step) * (np.asarray(table.data).shape[0] - 1)
    if not y_lo_tab <= y_init <= y_hi_tab:
        what = "state: lateral shift" if state is not None else "model.simulation.initial_lateral_shift_m:"
        raise ValueError(f"{what} {y_init:.6g} m relative to the track is outside the contact table range "
                         f"[{y_lo_tab:.6g}, {y_hi_tab:.6g}] m")
    roll0, elev0, dz0, static = static_state(table, y_init, weight, e_star)
    b0 = 0.5 * ws.flange_back_distance_m + TAPE_CIRCLE_FROM_FLANGE_BACK  # conventions, "Profile frames"
    data = np.ascontiguousarray(table.data, dtype=float)
    k_mid = min(max(int(round(-float(table.y_start) / float(table.y_step))), 0), data.shape[0] - 1)
    pos_z0 = 0.5 * (data[k_mid, 0, 0, POS_Z] + data[k_mid, 1, 0, POS_Z])
    z_ref = -float(pos_z0)  # axle height of the rigid contact at y = 0 above the contact points
    r_mean = 0.5 * (static[0][4] + static[1][4])
    if state is None:
        t0, x0 = 0.0, 0.0
        q0, A0, v0, w_body = initial_equilibrium(track0, V, y_init, sim.initial_yaw_rad, roll0, elev0 + dz0,
                                                 r_mean)
        guide_x, guide_v = 0.0, V
    else:
        t0, x0 = float(state.time), float(state.q[0])
        q0 = np.array(state.q, dtype=float)
        A0 = _rotation_from_vector(q0[3:6])
        v0 = np.array(state.qd[0:3], dtype=float)
        w_body = np.array(state.qd[3:6], dtype=float)
        guide_x, guide_v = float(state.guide_position), float(state.guide_velocity)
        if not (np.all(np.isfinite(q0)) and np.all(np.isfinite(state.qd))):
            raise ValueError("state: contains non-finite coordinates")
        if abs(guide_v - V) > STATE_SPEED_TOLERANCE * V:
            raise ValueError(f"state: the run it comes from went at {guide_v:.6g} m/s, this one asks for "
                             f"{V:.6g} m/s; start a new run for a new speed")
        dz_state = float(q0[2]) - track0.z - (elev0 + dz0)
        if abs(dz_state) > STATE_HEIGHT_TOLERANCE_M:
            raise ValueError(f"state: the axle centre is {dz_state * 1e3:.3g} mm off its static height on this "
                             f"track at x = {x0:.6g} m (more than {STATE_HEIGHT_TOLERANCE_M * 1e3:g} mm): it "
                             f"comes from another track (irregularity, seed) or another wheel/rail geometry")

    # time step from the stiffest mode
    _, a_st, b_st, k_st, _ = static[0]
    flex = np.empty(3)
    from railwear.contact._kernels import flexibility_kernel

    flexibility_kernel(a_st, b_st, ct.shear_modulus_Pa, ct.poisson_ratio, flex)
    # Kalker's creep coefficients from FASTSIM's flexibilities L = 8a/(3 G c) (Kalker 1982; the same
    # relation as railwear.contact's flexibility_kernel), for the creep-damping mode rates
    c11 = 8 * a_st / (3 * ct.shear_modulus_Pa * flex[0])
    c22 = 8 * a_st / (3 * ct.shear_modulus_Pa * flex[1])
    f11 = ct.shear_modulus_Pa * a_st * b_st * c11
    f22 = ct.shear_modulus_Pa * a_st * b_st * c22
    springs = [("towing", k_tow, c_tow, mass), ("lateral suspension", k_y, c_y, mass),
               ("yaw suspension", k_psi, c_psi, inertia[2])]

    def rates_at(f11_, f22_, k_hertz=k_st):
        return mode_rates(speed=V, mass=mass, spin_inertia=inertia[1], roll_inertia=inertia[0],
                          yaw_inertia=inertia[2], radius=r_mean, half_gauge_b0=b0, f11=f11_, f22=f22_,
                          hertz_stiffness=k_hertz, contact_damping_ratio=contact_damping_ratio, springs=springs)

    rates = rates_at(f11, f22)
    h_user = sim.time_step_s if time_step is None else time_step
    step = choose_time_step(rates, sim.output_interval_s, safety=safety)
    if h_user:
        if not (math.isfinite(h_user) and h_user > 0):
            raise ValueError(f"time_step: expected > 0 s, got {h_user!r}")
        step = StepChoice(float(h_user), "user", step.rates)

    params = np.zeros(K.NPARAM)
    params[K.P_SPEED] = V
    params[K.P_FRICTION] = loading.friction
    params[K.P_E_STAR] = e_star
    params[K.P_SHEAR] = ct.shear_modulus_Pa
    params[K.P_POISSON] = ct.poisson_ratio
    params[K.P_NX] = nx
    params[K.P_NY] = ny
    params[K.P_BOUND] = 0.0 if ct.traction_bound == "elliptic" else 1.0
    params[K.P_WEIGHT] = weight
    params[K.P_KY], params[K.P_CY], params[K.P_KPSI], params[K.P_CPSI] = k_y, c_y, k_psi, c_psi
    params[K.P_ZETA] = contact_damping_ratio
    params[K.P_MASS_PER_WHEEL] = 0.5 * mass
    params[K.P_CONTACT_ON] = 1.0 if contact else 0.0
    params[K.P_Z0] = z_ref
    params[K.P_IRR_X0], params[K.P_IRR_DX], params[K.P_IRR_N] = irr.x0, irr.dx, irr.values.shape[0]
    y_lo = float(table.y_start)
    params[K.P_YMIN] = y_lo
    params[K.P_YMAX] = y_lo + float(table.y_step) * (data.shape[0] - 1)
    params[K.P_KTOW], params[K.P_CTOW] = k_tow, c_tow
    params[K.P_KAPPA], params[K.P_LOAD_Y] = kappa, load_y
    for index, value in wear_numbers.items():
        params[index] = value
    for index, value in flange_friction_params(load_case, model.contact.friction).items():  # issue 10: μ per patch
        params[index] = value

    profile_s = profile_nodes(wheels)
    buffers = dict(
        y_start=float(table.y_start), y_step=float(table.y_step),
        roll=np.ascontiguousarray(table.roll, dtype=float), elev=np.ascontiguousarray(table.elevation, dtype=float),
        data=data, irr=np.ascontiguousarray(irr.values if irr.values.size else NO_IRREGULARITY),
        work=np.zeros(WORK_SIZE), rot=np.zeros((3, 3)), pats=np.zeros((2, 2, NFIELD)),
        px=np.zeros((ny, nx)), py=np.zeros((ny, nx)), pd=np.zeros((ny, nx)),
        strip=np.zeros(ny), gen=np.zeros(6), patch=np.zeros((2, 2, K.NPOUT)), rec=np.zeros(K.NREC),
        deposit=np.zeros_like(profile_s), strip_wear=np.zeros(ny), deposit_wear=np.zeros_like(profile_s),
        ledger=np.zeros(K.NLEDGER),
        idle_ledger=np.zeros(K.NLEDGER),
    )
    from railwear.geometry.yaw_table import kernel_table  # issue 9 item 5: [contact].yaw_table = "tabulated"

    buffers["roll"], buffers["elev"], buffers["data"], params[K.P_YAW_N], params[K.P_YAW_STEP] = \
        kernel_table(model, table, wheels, rails)
    if line is not None:  # the line's gauge widening at the start (then per step, railwear/dynamics/simulate.py)
        from railwear.geometry.yaw_table import widening_at

        params[K.P_WIDENING] = widening_at(line[0], x_from)[0]
    buffers["rail_nodes"] = _rail_nodes(rails)  # the rail-side deposit (railwear/dynamics/rail_deposit.py)
    buffers["rail_dep"] = np.zeros_like(buffers["rail_nodes"])
    from ._packed import pack_buffers  # issue 13: the force function's kernel call takes 9 packed arguments

    profile_s = pack_buffers(buffers, profile_s)

    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    gl = []
    ground_gl = []
    scene = scene_geometry(wheels, rails, table, model.track.rail_inclination, b0, ws.nominal_radius_m, z_ref)
    if graphics:
        gl = wheelset_graphics(scene)
        ground_gl = rail_graphics(scene, x0 - RAILS_BEHIND_M, x0 + V * duration + RAILS_AHEAD_M)
    mbs.CreateGround(graphicsDataList=ground_gl)
    body = mbs.CreateRigidBody(
        inertia=eu.RigidBodyInertia(mass=mass, inertiaTensor=np.diag(inertia)),
        nodeType=exu.NodeType.RotationRotationVector,
        referencePosition=[0.0, 0.0, z_ref], referenceRotationMatrix=np.eye(3),
        graphicsDataList=gl, returnDict=True)
    n_body = body["nodeNumber"]
    n_guide = mbs.AddNode(eu.Node1D(referenceCoordinates=[0.0], initialCoordinates=[guide_x],
                                    initialVelocities=[guide_v]))
    mbs.AddObject(eu.ObjectMass1D(nodeNumber=n_guide, mass=GUIDE_MASS_FACTOR * mass,
                                  visualization=eu.VObjectMass1D(show=False)))
    m_guide = mbs.AddMarker(eu.MarkerNodeCoordinate(nodeNumber=n_guide, coordinate=0))
    m_body = mbs.AddMarker(eu.MarkerNodeCoordinate(nodeNumber=n_body, coordinate=0))
    hide = eu.VObjectConnectorCoordinateSpringDamper(show=False)
    mbs.AddObject(eu.ObjectConnectorCoordinateSpringDamper(markerNumbers=[m_guide, m_body], stiffness=k_tow,
                                                          damping=c_tow, visualization=hide))

    system = WheelsetSystem(SC=SC, mbs=mbs, body_node=n_body, guide_node=n_guide, force_object=-1, params=params,
                            table=table, track=track, wheel_profiles=wheels, rail_profiles=rails,
                            profile_s=profile_s, irregularity=irr, step=step, speed=V, friction=loading.friction,
                            t0=t0, x0=x0, z_ref=z_ref, b0=b0, r0=ws.nominal_radius_m, mass=mass, inertia=inertia,
                            towing_stiffness=k_tow, towing_damping=c_tow, output_interval=sim.output_interval_s,
                            scene=scene, buffers=buffers, extra_force=extra_force,
                            plan=None if line is None else line[0],
                            carried_mass=(mass * GRAVITY + ws.vertical_load_N) / GRAVITY,
                            deposit_quadrature=quadrature,
                            step_rates=step_rate_model(rates_at, f11, f22, params, k_st))  # the step guard
    generic_nodes, force_function = [n_body], None
    if surface is not None or (vertical_track is not None and vertical_track is not False):
        from .surface_system import attach  # issue 11: wheel surface r(s, τ) and vertical track

        generic_nodes, force_function, dz_track = attach(system, mbs, n_body, surface, vertical_track, k_st, state,
                                                         safety)
        q0 = np.array(q0, dtype=float)
        q0[2] += dz_track
    n_gen = 6 * len(generic_nodes) - 5 * (len(generic_nodes) - 1)
    system.force_object = mbs.AddObject(eu.ObjectGenericODE2(
        nodeNumbers=generic_nodes, massMatrix=np.zeros((n_gen, n_gen)),
        forceUserFunction=force_function or _make_force_function(system)))
    mbs.Assemble()
    # initial coordinates of the rotation-vector node set directly (CreateRigidBody's conversion of an
    # initial rotation/angular velocity does not round-trip a continued state): q = (displacement,
    # rotation vector), q_t = (velocity, body-frame angular velocity)
    sd = mbs.systemData
    i0 = mbs.GetNodeODE2Index(n_body)
    init = exu.ConfigurationType.Initial
    qi = np.array(sd.GetODE2Coordinates(configuration=init))
    vi = np.array(sd.GetODE2Coordinates_t(configuration=init))
    qi[i0:i0 + 3] = q0[0:3]
    qi[i0 + 3:i0 + 6] = q0[3:6]
    vi[i0:i0 + 3] = v0
    vi[i0 + 3:i0 + 6] = w_body
    sd.SetODE2Coordinates(qi, configuration=init)
    sd.SetODE2Coordinates_t(vi, configuration=init)
    q0 = qi[i0:i0 + 6].copy()
    # warm start: compile (or load the Numba cache) before the solver's first call
    system.evaluate(np.ascontiguousarray(q0), np.concatenate([v0, w_body]))
    return system


def describe_state(t: float, q, qd) -> str:
    """Readable state for error messages."""
    q = np.asarray(q, dtype=float)
    qd = np.asarray(qd, dtype=float)
    return (f"t = {t:.6g} s, x = {q[0]:.6g} m, y = {q[1]:.6g} m, z = {q[2]:.6g} m, rotation vector = "
            f"{np.array2string(q[3:6], precision=5)}, velocity = {np.array2string(qd[0:3], precision=5)} m/s, "
            f"angular velocity (body) = {np.array2string(qd[3:6], precision=5)} rad/s")


def _make_force_function(system: WheelsetSystem):
    """The Exudyn force user function: a thin wrapper around the jitted kernel with a finiteness check.
    With the ledger active (simulate), the kernel books energies and line energy at the RK44 stages."""
    b = system.buffers
    params = system.params
    gen, patch, rec = b["gen"], b["patch"], b["rec"]
    extra = system.extra_force
    fail = system.failure
    # the recorder's request for the record of this call (recorder.py, _Recorder): None, or the (rec, patch)
    # rows the next call, the first RK44 stage of an output step at (t_n, q_n), copies its outputs into
    tap = b.setdefault("tap", [None])

    ledger = b["ledger"]
    from ._packed import wheelset_force_packed as packed  # the kernel on 9 packed arguments (issue 13)

    tab, scr, out, lay = b["packed"]
    # indices bound once: the function runs 4 times per RK44 step (no module look-ups per call)
    r_finite, l_calls, l_bad, l_active, l_h = K.R_FINITE, K.L_CALLS, K.L_BAD_STAGE, K.L_ACTIVE, K.L_H
    weights = K.RK44_B

    # Exudyn hands q and q_t over as Python lists: a conversion is unavoidable, into arrays allocated once
    # (0.46 against 0.60 µs for np.asarray per list, measured for issue 13; figures in docs/performance.md)
    qa, qda = np.zeros(6), np.zeros(6)

    def force(mbs, t, itemIndex, q, q_t):
        try:
            qa[:] = q
            qda[:] = q_t
            packed(qa, qda, t, ledger, params, tab, scr, out, lay)
            if rec[r_finite] == 0.0:
                raise FloatingPointError("non-finite state or wheel-rail force")
            if ledger[l_bad] != 0.0:
                raise RuntimeError(f"unexpected RK44 stage sequence: force call {int(ledger[l_calls]) - 1} "
                                   f"at t = {t!r} s does not match the step {ledger[l_h]!r} s")
            rows = tap[0]
            if rows is not None:
                rows[0][:] = rec
                rows[1][:] = patch
                tap[0] = None
            if extra is None:
                return gen
            f = np.asarray(extra(system.t0 + t, qa.copy(), qda.copy()), dtype=float)  # the user's own arrays
            if f.shape != (6,) or not np.all(np.isfinite(f)):
                raise FloatingPointError(f"extra_force returned {f!r}, expected 6 finite numbers")
            if ledger[l_active] != 0.0:  # work of the extra force, same stage weight (the kernel counted
                stage = (int(ledger[l_calls]) - 1) & 3  # this call already)
                system.external_energy += (weights[stage] * ledger[l_h]
                                           * float(f[0:3] @ qda[0:3] + f[3:6] @ qda[3:6]))
            return gen + f
        except BaseException as exc:  # record where it failed, let Exudyn stop the solver
            if not fail:
                fail.update(time=system.t0 + t, q=qa.copy(), qd=qda.copy(), error=exc)
            raise

    return force


def _refuse_track_layout(model) -> None:
    """The single wheelset (kind "wheelset") follows the design line (``wheelset_plan`` in build_system) but
    not a flexible track yet: a model giving one must not run silently on rigid rails (issue 9).
    ValueError naming the model key."""
    if getattr(model.track, "flexibility", None) is not None:
        raise ValueError("[track.flexibility]: the single wheelset (no [vehicle] or kind = 'wheelset') runs on rigid "
                         "rails; the flexible track is modelled for [vehicle] kind = 'bogie' or 'car'")
