"""The reduced wheelset model as an Exudyn system: ``[simulation].wheelset_model = "reduced"``.

The paper's simplification (Frischmuth, section 6.3.1; kernels and equations in
railwear.dynamics._reduced_kernels): lateral shift y and yaw ψ are the two ODE2 coordinates of one
``NodeGenericODE2``; one ``ObjectGenericODE2`` with the diagonal mass matrix diag(m, I_z) whose force user
function calls the jitted kernel. Elevation and roll follow y from the contact table at the static Hertz
approach (``reduced_constraints.static_loads``), the normal loads come from the static vertical balance,
the spin is quasi-static, the forward speed is prescribed. The stiff vertical/roll Hertz and axle-spin
modes are gone, so the RK44 step follows from the lateral and yaw creep modes
(``reduced_constraints.reduced_mode_rates``). The line energy / line wear deposit and the energy check
are those of the elastic model (docs/dynamics.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from railwear.geometry._layout import NFIELD

from . import _kernels as K
from . import _reduced_kernels as R
from .deposit_spec import activate_ledger, deposit_quadrature
from .inputs import (build_table, check_model, check_table, dual_lengths, profile_nodes, static_state,
                     wear_law_params, wheel_rail_profiles)
from .irregularity import sample_irregularity
from .result import EnergyBalance, SimulationError, SimulationResult, fail_non_finite
from .reduced_constraints import (GRAVITY_MODE_AMPLITUDE_M, KEY, STATIC_VALID_RESIDUAL,  # noqa: F401
                                  extend_valid_range, node_slopes, reduced_mode_rates, static_loads, valid_range)
from .rk44 import solve_recorded
from .step_guard import StepRateModel, check_step_growth, guarded_message, step_rate_model
from .stepsize import (DEFAULT_SAFETY, RK4_STABILITY_RADIUS, STEP_COUNT_SLACK, StepChoice, choose_time_step,
                       mode_rates)
from .system import (GRAVITY, NO_IRREGULARITY, STATE_SPEED_TOLERANCE, TRACK_AHEAD_FACTOR, TRACK_AHEAD_M,
                     TRACK_BEHIND_M, SimulationState, _rotation_matrix, _rotation_vector, track_at_start)

WHEELSET_MODELS = ("elastic", "reduced")
# FASTSIM passes per force call: warm-started spin and side loads, then 3 Newton + load-transfer updates
# (residual spin work ~1e-5 of the towing energy on the nominal case; 2 passes: 1e-2)
DEFAULT_SPIN_PASSES = 4
WORK_SIZE_R = 32  # scratch floats of the reduced kernel (work[0:30]; work[24], work[28:30] persist: warm starts)
# the kernel's state between calls in its argument tuple (buffers["args"], built in build_reduced): work (the
# warm starts), patch states, patch work, active slots; kept across a run's final row (solve_reduced)
WARM_ARGS = slice(9, 13)
_PATCH_FIELDS = {
    "normal_force": K.O_N, "creep_force_x": K.O_FX, "creep_force_y": K.O_FY, "spin_moment": K.O_MZ,
    "xi": K.O_XI, "eta": K.O_ETA, "phi": K.O_PHI, "contact_wheel_y": K.O_WHEEL_Y,
    "contact_rail_y": K.O_RAIL_Y, "contact_wheel_s": K.O_WHEEL_S, "patch_power": K.O_POWER,
    "penetration": K.O_PEN,
}
WINDOW_TIME_SLACK_S = 1e-12  # [s] as railwear.dynamics.simulate
_TINY_ENERGY_J = 1e-300


def check_wheelset_model(model) -> str:
    """The model's ``[simulation].wheelset_model`` ("elastic" when absent); ValueError naming the key for an
    unknown value or for "reduced" with a [vehicle] of kind bogie/car (vehicles are elastic only)."""
    value = getattr(getattr(model, "simulation", None), "wheelset_model", "elastic")  # not a Model: the
    # caller's own check names it
    if value not in WHEELSET_MODELS:
        raise ValueError(f"{KEY}: expected one of {', '.join(repr(v) for v in WHEELSET_MODELS)}, got {value!r}")
    vehicle = getattr(model, "vehicle", None)
    if value == "reduced" and vehicle is not None and vehicle.kind != "wheelset":
        raise ValueError(f"{KEY} = 'reduced' is available for the single wheelset only; [vehicle] kind = "
                         f"{vehicle.kind!r} runs the elastic model (set {KEY} = 'elastic' or remove it)")
    return value


def reduced_time_step(rates: dict, output_interval: float, *, safety: float = DEFAULT_SAFETY) -> StepChoice:
    """As railwear.dynamics.stepsize.choose_time_step, but a step longer than the output interval is kept
    (a whole multiple of it; the rows are then recorded at every step)."""
    choice = choose_time_step(rates, output_interval, safety=safety)
    h_max = safety * RK4_STABILITY_RADIUS / rates[choice.limiting_mode]
    if h_max <= output_interval:
        return choice
    return StepChoice(output_interval * math.floor(h_max / output_interval + STEP_COUNT_SLACK),
                      choice.limiting_mode, choice.rates)


@dataclass
class ReducedSystem:
    """A built Exudyn system of the reduced wheelset and what its force function needs."""

    SC: object
    mbs: object
    node: int
    params: np.ndarray
    stat: np.ndarray
    profile_s: np.ndarray
    step: StepChoice
    speed: float
    t0: float
    x0: float
    mass: float
    yaw_inertia: float
    output_interval: float
    buffers: dict = field(default_factory=dict)
    failure: dict = field(default_factory=dict)
    pending_row: object = None  # the recorder, when the next force call (a first stage) is to give a row
    deposit_quadrature: str = "stages"  # [simulation].deposit_quadrature (railwear/dynamics/deposit_spec.py)
    step_rates: StepRateModel | None = None  # the creep modes' rates for the step guard (step_guard.py)

    def evaluate(self, q, qd, t: float):
        """The kernel at (q, qd) (2,) and solver time t, no ledger: (gen (2,), patch_out, rec) (views)."""
        b = self.buffers
        R.reduced_force_kernel(np.ascontiguousarray(q, dtype=float), np.ascontiguousarray(qd, dtype=float),
                               float(t), b["idle_ledger"], *b["args"], 0.0)
        return b["gen"], b["patch"], b["rec"]


def _refuse(options: dict) -> None:
    unknown = sorted(set(options) - {"extra_force", "curve", "graphics", "contact"})
    if unknown:
        raise ValueError(f"{unknown[0]}: not an option of simulate/build_system")
    for key in ("extra_force", "curve", "graphics"):
        if options.get(key) is not None and options.get(key) is not False:
            raise ValueError(f"{key}: not available with {KEY} = 'reduced' (use the elastic model)")
    if options.get("contact", True) is not True:
        raise ValueError(f"contact: the reduced model ({KEY} = 'reduced') is defined by its rigid contact")


def build_reduced(model, *, duration: float, load_case=None, state: SimulationState | None = None,
                  wheel_profiles=None, rail_profiles=None, table=None, irregularity=None,
                  time_step: float | None = None, safety: float = DEFAULT_SAFETY, fastsim_cells=None,
                  wear_law=None, spin_passes: int = DEFAULT_SPIN_PASSES, contact_damping_ratio=None,
                  **refused) -> ReducedSystem:
    """Build and assemble the reduced wheelset (module docstring); arguments as
    :func:`railwear.dynamics.build_system` (``contact_damping_ratio`` has no effect: no Hertz spring)."""
    import exudyn as exu
    import exudyn.utilities as eu

    from .system import _refuse_track_layout

    _refuse(refused)
    loading = check_model(model, duration, load_case)
    _refuse_track_layout(model)
    from railwear.vehicle.line import has_layout

    if has_layout(model):  # its kernel has no P_KAPPA / P_LOAD_Y / P_WIDENING: a curve must not run as a tangent
        raise ValueError(f"[[track.section]]: {KEY} = 'reduced' runs on an endless tangent only (its kernel has no "
                         "curvature, cant or gauge widening); use the elastic model on a design line")
    if getattr(model.contact, "yaw_table", "first_order") != "first_order":  # as the model file (yaw_spec.py)
        raise ValueError(f"[contact].yaw_table = {model.contact.yaw_table!r} is not available with {KEY} = "
                         "'reduced' (its kernel has no yaw-dependent lookup)")
    wear_numbers = wear_law_params(model, wear_law)
    from .flange_friction import flange_friction_params  # issue 10: the reduced kernel has one μ

    if flange_friction_params(load_case, loading.friction):
        raise ValueError("load_case: a flange μ or wear factor of its own (flange_friction, friction_state = "
                         "'lubricated_flange') needs [simulation].wheelset_model = 'elastic': the reduced kernel "
                         "uses one μ for every patch")
    if not (isinstance(spin_passes, int) and spin_passes >= 1):
        raise ValueError(f"spin_passes: expected an integer >= 1, got {spin_passes!r}")
    ws, ct, sim = model.wheelset, model.contact, model.simulation
    wheels, rails = wheel_rail_profiles(model, wheel_profiles, rail_profiles)
    if table is None:
        table, _ = build_table(model, wheels, rails)
    check_table(table)
    nx, ny = (ct.fastsim_cells_x, ct.fastsim_cells_y) if fastsim_cells is None else fastsim_cells
    if int(nx) < 2 or int(ny) < 2:
        raise ValueError(f"fastsim_cells: expected at least (2, 2), got {fastsim_cells!r}")
    nx, ny = int(nx), int(ny)
    mass, i_yaw = ws.mass_kg, ws.yaw_inertia_kg_m2
    weight = mass * GRAVITY + ws.vertical_load_N
    e_star = ct.youngs_modulus_Pa / (2.0 * (1.0 - ct.poisson_ratio**2))
    susp = model.suspension
    k_y = susp.lateral_stiffness_N_per_m if susp else 0.0
    c_y = susp.lateral_damping_Ns_per_m if susp else 0.0
    k_psi = susp.yaw_stiffness_Nm_per_rad if susp else 0.0
    c_psi = susp.yaw_damping_Nms_per_rad if susp else 0.0
    V = loading.speed

    x_start = 0.0 if state is None else float(state.q[0])
    irr = sample_irregularity(model.track.irregularity, x_start - TRACK_BEHIND_M,
                              x_start + TRACK_AHEAD_FACTOR * V * duration + TRACK_AHEAD_M,
                              function=irregularity, seed=loading.seed)
    track0 = track_at_start(irr, x_start)
    data = np.ascontiguousarray(table.data, dtype=float)
    y_lo = float(table.y_start)
    y_hi = y_lo + float(table.y_step) * (data.shape[0] - 1)
    if state is None:
        t0, x0 = 0.0, 0.0
        y0, psi0 = track0.y + sim.initial_lateral_shift_m, math.atan(track0.dy) + sim.initial_yaw_rad
        yd0, psid0 = V * track0.dy, V * track0.ddy / (1.0 + track0.dy**2)
    else:
        q, qd = np.asarray(state.q, dtype=float), np.asarray(state.qd, dtype=float)
        if not (q.shape == (6,) and qd.shape == (6,) and np.all(np.isfinite(q)) and np.all(np.isfinite(qd))):
            raise ValueError("state: expected finite q (6,) and qd (6,) (SimulationResult.final_state)")
        if abs(float(state.guide_velocity) - V) > STATE_SPEED_TOLERANCE * V:
            raise ValueError(f"state: the run it comes from went at {state.guide_velocity:.6g} m/s, this one asks "
                             f"for {V:.6g} m/s; start a new run for a new speed")
        from .system import _rotation_from_vector

        A = _rotation_from_vector(q[3:6])
        t0, x0 = float(state.time), float(q[0])
        y0, yd0 = float(q[1]), float(qd[1])
        psi0 = math.atan2(-A[0, 1], A[1, 1])
        psid0 = float((A @ qd[3:6])[2])
    stat = static_loads(table, weight, e_star)
    y_lo, y_hi = valid_range(table, stat)
    stat = extend_valid_range(stat, float(table.y_start), float(table.y_step), y_lo, y_hi)
    if not y_lo <= y0 - track0.y <= y_hi:
        raise ValueError(f"lateral shift {y0 - track0.y:.6g} m relative to the track is outside the reduced model's "
                         f"range [{y_lo:.6g}, {y_hi:.6g}] m (the contact table where both wheels carry load)")
    # time step: the elastic model's modes at the static patch, less those the constraints remove
    _, a_st, b_st, _, _ = static_state(table, y0 - track0.y, weight, e_star)[3][0]
    from railwear.contact._kernels import flexibility_kernel

    flex = np.empty(3)
    flexibility_kernel(a_st, b_st, ct.shear_modulus_Pa, ct.poisson_ratio, flex)
    f11 = 8.0 * a_st * a_st * b_st / (3.0 * flex[0])
    f22 = 8.0 * a_st * a_st * b_st / (3.0 * flex[1])
    from railwear.geometry.track import TAPE_CIRCLE_FROM_FLANGE_BACK

    b0 = 0.5 * ws.flange_back_distance_m + TAPE_CIRCLE_FROM_FLANGE_BACK
    def rates_at(f11_, f22_, k_hertz=1.0):  # the Hertz modes are constrained away (k only a placeholder)
        rates = mode_rates(speed=V, mass=mass, spin_inertia=ws.spin_inertia_kg_m2,
                           roll_inertia=ws.roll_inertia_kg_m2, yaw_inertia=i_yaw, radius=ws.nominal_radius_m,
                           half_gauge_b0=b0, f11=f11_, f22=f22_, hertz_stiffness=k_hertz,
                           springs=[("lateral suspension", k_y, c_y, mass), ("yaw suspension", k_psi, c_psi, i_yaw)])
        return reduced_mode_rates(rates, mass=mass, stat=stat, y_start=float(table.y_start),
                                  y_step=float(table.y_step))

    rates = rates_at(f11, f22)
    step = reduced_time_step(rates, sim.output_interval_s, safety=safety)
    h_user = sim.time_step_s if time_step is None else time_step
    if h_user:
        if not (math.isfinite(h_user) and h_user > 0):
            raise ValueError(f"time_step: expected > 0 s, got {h_user!r}")
        step = StepChoice(float(h_user), "user", step.rates)

    params = np.zeros(R.NPARAM_R)
    params[K.P_SPEED], params[K.P_FRICTION] = V, loading.friction
    params[K.P_E_STAR], params[K.P_SHEAR], params[K.P_POISSON] = e_star, ct.shear_modulus_Pa, ct.poisson_ratio
    params[K.P_NX], params[K.P_NY] = nx, ny
    params[K.P_BOUND] = 0.0 if ct.traction_bound == "elliptic" else 1.0
    params[K.P_WEIGHT] = weight
    params[K.P_KY], params[K.P_CY], params[K.P_KPSI], params[K.P_CPSI] = k_y, c_y, k_psi, c_psi
    params[K.P_IRR_X0], params[K.P_IRR_DX], params[K.P_IRR_N] = irr.x0, irr.dx, irr.values.shape[0]
    params[K.P_YMIN], params[K.P_YMAX] = y_lo, y_hi
    params[R.P_X0] = x0
    params[R.P_SPIN_PASSES] = spin_passes
    for index, value in wear_numbers.items():
        params[index] = value
    profile_s = profile_nodes(wheels)
    b = dict(gen=np.zeros(2), patch=np.zeros((2, 2, K.NPOUT)), rec=np.zeros(R.NREC_R),
             deposit=np.zeros_like(profile_s), deposit_wear=np.zeros_like(profile_s),
             ledger=np.zeros(K.NLEDGER), idle_ledger=np.zeros(K.NLEDGER))
    b["args"] = (params, float(table.y_start), float(table.y_step), np.ascontiguousarray(table.roll, dtype=float),
                 np.ascontiguousarray(table.elevation, dtype=float), data, stat,
                 np.ascontiguousarray(irr.values if irr.values.size else NO_IRREGULARITY), profile_s,
                 np.zeros(WORK_SIZE_R), np.zeros((2, 2, NFIELD)), np.zeros((2, 2, R.NPW)), np.zeros((2, 2), np.bool_),
                 np.zeros((ny, nx)), np.zeros((ny, nx)), np.zeros((ny, nx)), np.zeros(ny), b["gen"], b["patch"],
                 b["rec"], b["deposit"], np.zeros(ny), b["deposit_wear"])
    # the kernel's arrays moved into a few contiguous ones (railwear/dynamics/_packed.py): the force function
    # calls it on 11 arguments instead of 28 (issue 13); every array of args and b is a view into them
    from ._packed import pack_reduced_args

    b["args"], b["packed"] = pack_reduced_args(b["args"])
    for name, view in zip(("gen", "patch", "rec", "deposit", "deposit_wear"), b["args"][17:21] + b["args"][22:]):
        b[name] = view

    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    node = mbs.AddNode(eu.NodeGenericODE2(referenceCoordinates=[0.0, 0.0], initialCoordinates=[y0, psi0],
                                          initialCoordinates_t=[yd0, psid0], numberOfODE2Coordinates=2))
    system = ReducedSystem(SC=SC, mbs=mbs, node=node, params=params, stat=stat, profile_s=profile_s, step=step,
                           speed=V, t0=t0, x0=x0, mass=mass, yaw_inertia=i_yaw,
                           output_interval=sim.output_interval_s, buffers=b,
                           deposit_quadrature=deposit_quadrature(model),
                           step_rates=step_rate_model(rates_at, f11, f22, params, 1.0, flange=False))
    mbs.AddObject(eu.ObjectGenericODE2(nodeNumbers=[node], massMatrix=np.diag([mass, i_yaw]),
                                       forceUserFunction=_make_force_function(system)))
    mbs.Assemble()
    system.evaluate(np.array([y0, psi0]), np.array([yd0, psid0]), 0.0)  # compile / load the cache now
    return system


def _make_force_function(system: ReducedSystem):
    """The Exudyn force user function: the kernel on its packed arguments (railwear/dynamics/_packed.py),
    the finiteness and stage checks, and the recorder's row from the step's first call."""
    from ._packed import reduced_force_packed as packed

    b = system.buffers
    ledger, gen, rec = b["ledger"], b["gen"], b["rec"]
    params = b["args"][0]
    tab, scr, active, out, lay = b["packed"]
    fail = system.failure
    r_finite, l_bad, l_calls, l_h = R.RR_FINITE, K.L_BAD_STAGE, K.L_CALLS, K.L_H

    e_tow, e_patch, e_damp, e_spin = R.RL_E_TOW, R.RL_E_PATCH, R.RL_E_DAMP, R.RL_E_SPIN
    # Exudyn hands q and q_t over as Python lists: converted into arrays allocated once (as the elastic path)
    qa, qda = np.zeros(2), np.zeros(2)

    def force(mbs, t, itemIndex, q, q_t):
        try:
            qa[:] = q
            qda[:] = q_t
            row = system.pending_row
            if row is not None:
                energies = (ledger[e_tow], ledger[e_patch], ledger[e_damp], ledger[e_spin])
            packed(qa, qda, t, ledger, params, tab, scr, active, out, lay, 0.0)
            if rec[r_finite] == 0.0:
                raise FloatingPointError("non-finite state or wheel-rail force")
            if ledger[l_bad] != 0.0:
                raise RuntimeError(f"unexpected RK44 stage sequence: force call {int(ledger[l_calls]) - 1} "
                                   f"at t = {t!r} s does not match the step {ledger[l_h]!r} s")
            if row is not None:
                system.pending_row = None
                row.store(t, qda, *energies)
            return gen
        except BaseException as exc:
            if not fail:
                fail.update(time=system.t0 + t, q=qa.copy(), qd=qda.copy(), error=exc)  # t0 moves per chunk
            raise

    return force


# columns of the recorder's rows
_C = dict(t=0, x=1, y=2, yaw=3, roll=4, z=5, spin=6, p_tow=7, p_patch=8, track_y=9, track_z=10, mech=11,
          e_tow=12, e_patch=13, e_damp=14, e_spin=15, q_spin=16)
_NC = 17


class _Recorder:
    """Pre-step function: checks the 4 force calls per step and stores a row every ``every`` steps."""

    def __init__(self, system: ReducedSystem, n_steps: int, every: int):
        self.sys, self.h, self.every = system, system.step.time_step, every
        self.nt = n_steps // every + 2
        self.k = self.row = 0
        self.rows = np.zeros((self.nt, _NC))
        self.patch = np.zeros((self.nt, 2, 2, K.NPOUT))
        self.stop_reason = ""
        led = activate_ledger(system.buffers["ledger"], self.h, system.deposit_quadrature)
        self.ledger = led
        self.i0 = system.mbs.GetNodeODE2Index(system.node)

    def state(self):
        sd = self.sys.mbs.systemData
        i = self.i0
        return (np.array(sd.GetODE2Coordinates()[i:i + 2], dtype=float),
                np.array(sd.GetODE2Coordinates_t()[i:i + 2], dtype=float))

    def sample(self, t_state, q, qd):
        s = self.sys
        _, patch, rec = s.evaluate(q, qd, t_state)
        if rec[R.RR_FINITE] == 0.0:
            fail_non_finite(s.failure, s.t0 + t_state, q, qd)
        led = self.ledger
        self.store(t_state, qd, led[R.RL_E_TOW], led[R.RL_E_PATCH], led[R.RL_E_DAMP], led[R.RL_E_SPIN])

    def store(self, t_state, qd, e_tow, e_patch, e_damp, e_spin):
        """One row from the kernel's outputs just computed at (t_state, q, qd) and the ledger's energies
        up to t_state."""
        if self.row >= self.nt:
            return
        s = self.sys
        rec = s.buffers["rec"]
        ke = 0.5 * s.mass * qd[0] ** 2 + 0.5 * s.yaw_inertia * qd[1] ** 2
        self.rows[self.row] = (t_state, rec[R.RR_X], rec[R.RR_Y], rec[R.RR_YAW], rec[R.RR_ROLL], rec[R.RR_Z],
                               rec[R.RR_SPIN], rec[R.RR_P_TOW], rec[R.RR_P_PATCH], rec[R.RR_TRACK_Y],
                               rec[R.RR_TRACK_Z], ke + rec[R.RR_E_POT], e_tow, e_patch, e_damp, e_spin,
                               rec[R.RR_Q_SPIN])
        self.patch[self.row] = s.buffers["patch"]
        self.row += 1

    def prestep(self, mbs, t):
        t_state = t - self.h
        try:
            calls = int(self.ledger[K.L_CALLS])
            if calls != K.RK44_STAGES * self.k:
                raise RuntimeError(f"unexpected RK44 stage sequence: {calls} force calls before step {self.k}, "
                                   f"expected {K.RK44_STAGES * self.k} (4 per step)")
            if self.k % self.every == 0:
                # the row is taken from the step's first force call, which runs at exactly this state and
                # time (no extra kernel evaluation: it was 1/5 of the kernel work at one row per step)
                self.sys.pending_row = self
            self.k += 1
        except BaseException as exc:
            if not self.sys.failure:
                self.sys.failure.update(time=self.sys.t0 + t_state, q=np.full(2, np.nan), qd=np.full(2, np.nan),
                                        error=exc)
            raise
        if self.ledger[K.L_OUT_OF_TABLE] != 0.0:
            self.stop_reason = (f"lateral shift left the contact table range [{self.sys.params[K.P_YMIN]:.4g}, "
                                f"{self.sys.params[K.P_YMAX]:.4g}] m at t = {self.sys.t0 + t_state:.6g} s")
            return False
        return True


def _error(system: ReducedSystem, exc) -> SimulationError:
    f = system.failure
    if f:
        return SimulationError(f"reduced wheelset simulation failed at t = {f['time']:.6g} s, (y, ψ) = "
                               f"{np.array2string(np.asarray(f['q']), precision=6)}, rates = "
                               f"{np.array2string(np.asarray(f['qd']), precision=6)}: {type(f['error']).__name__}: "
                               f"{f['error']}")
    return SimulationError(f"reduced wheelset simulation failed: {type(exc).__name__}: {exc}")


def simulate_reduced(model, duration, *, solution_file=None, solution_interval=None, energy_window=None,
                     **options) -> SimulationResult:
    """:func:`railwear.dynamics.simulate` for ``[simulation].wheelset_model = "reduced"`` (arguments as
    there; validated by the caller)."""
    system = build_reduced(model, duration=duration, **options)
    try:
        return solve_reduced(system, duration, solution_file, solution_interval, energy_window)
    finally:
        system.mbs.Reset()


def solve_reduced(system: ReducedSystem, duration: float, solution_file=None, solution_interval=None,
                  energy_window=None) -> SimulationResult:
    """Run the built reduced system for ``duration`` [s] with RK44 from its initial state (a fresh build, or
    the state :func:`restart_reduced` made initial): the chunk's :class:`SimulationResult`."""
    from pathlib import Path

    h = system.step.time_step
    rec, ok, n_steps = solve_recorded(system, duration, lambda n, every: _Recorder(system, n, every),
                                      lambda exc: _error(system, exc), solution_file, solution_interval)
    if system.failure:
        raise _error(system, None)
    status, message = "ok", (f"{n_steps} RK44 steps of {h:.4g} s ({system.step.limiting_mode} limited; reduced "
                             f"model)")
    if rec.stop_reason:
        status, message = "left_table_range", rec.stop_reason
    elif not ok:
        raise SimulationError("Exudyn's SolveDynamic reported failure (reduced wheelset)")
    t_end = system.mbs.systemData.GetTime()
    system.buffers["ledger"][K.L_ACTIVE] = 0.0
    # the final row's evaluation must not move the kernel's warm starts (spin correction, load transfer):
    # a continued chunk (restart_reduced) then starts from those of the last stage, as one long run would
    scratch = system.buffers["args"][WARM_ARGS]
    warm = [a.copy() for a in scratch]
    try:
        rec.sample(t_end, *rec.state())
    except FloatingPointError as exc:
        raise _error(system, exc) from exc
    for a, kept in zip(scratch, warm):
        a[...] = kept
    if status == "ok":  # the step guard: did a creep mode meet a rate beyond the step's stability limit?
        check_step_growth(system.step_rates, h, rec.patch[:rec.row], system.t0 + rec.rows[:rec.row, 0],
                          "reduced wheelset", system.step.rates)
    else:  # the run says what stopped it; a step beyond a static limit is named beside it
        message = guarded_message(message, system.step.rates, h, "reduced wheelset")
    return _assemble(system, rec, t_end, status, message, energy_window,
                     Path(solution_file) if solution_file is not None else None)


def restart_reduced(system: ReducedSystem, state: SimulationState) -> None:
    """Continue a built reduced system from the end of its last chunk (railwear.dynamics.simulate.Simulation,
    issue 13): Exudyn's present (y, ψ) and rates become its initial ones and its time starts again at 0 (the
    stage ledger expects it); the absolute time and the distance at solver time 0 move on to ``state``, the
    chunk's ``final_state`` (x = P_X0 + V t, as a build from that state sets them); the deposits of the last
    chunk are emptied (each result holds only its own)."""
    import exudyn as exu

    sd = system.mbs.systemData
    init = exu.ConfigurationType.Initial
    sd.SetODE2Coordinates(sd.GetODE2Coordinates(), configuration=init)
    sd.SetODE2Coordinates_t(sd.GetODE2Coordinates_t(), configuration=init)
    system.t0 = float(state.time)
    system.x0 = float(state.q[0])
    system.params[R.P_X0] = system.x0
    for key in ("deposit", "deposit_wear"):
        system.buffers[key][...] = 0.0


def _final_state(system: ReducedSystem, rec: _Recorder, t_end: float) -> SimulationState:
    """The elastic model's state layout: (x, y, z, rotation vector of Rz(ψ)·Rx(φ)), (V, ẏ, ż, body ω)."""
    q, qd = rec.state()
    row = rec.rows[rec.row - 1]
    A = _rotation_matrix(float(q[1]), float(row[_C["roll"]]))
    w_body = A.T @ np.array([0.0, 0.0, float(qd[1])]) + np.array([0.0, float(row[_C["spin"]]), 0.0])
    return SimulationState(time=system.t0 + t_end, q=np.array([row[_C["x"]], q[0], row[_C["z"]],
                                                                *_rotation_vector(A)]),
                           qd=np.array([system.speed, qd[0], 0.0, *w_body]), guide_position=float(row[_C["x"]]),
                           guide_velocity=system.speed)


def _assemble(system, rec: _Recorder, t_end, status, message, window, solution_file) -> SimulationResult:
    n = rec.row
    sc = rec.rows[:n]
    t = sc[:, 0]
    if window is None:
        window = (0.5 * t[-1], t[-1])
    ia = min(int(np.searchsorted(t, window[0] - WINDOW_TIME_SLACK_S)), n - 1)
    ib = min(max(int(np.searchsorted(t, window[1] - WINDOW_TIME_SLACK_S)), ia), n - 1)
    e_tow, e_patch, e_damp, d_mech = (float(sc[ib, _C[c]] - sc[ia, _C[c]]) for c in ("e_tow", "e_patch", "e_damp",
                                                                                    "mech"))
    scale = max(abs(e_tow), abs(e_patch), _TINY_ENERGY_J)
    balance = EnergyBalance(float(system.t0 + t[ia]), float(system.t0 + t[ib]), e_tow, e_patch, e_damp, d_mech,
                            (e_tow - d_mech - e_patch - e_damp) / scale,
                            e_patch / e_tow if e_tow != 0 else float("nan"), 0.0)
    spin_work = float(sc[ib, _C["e_spin"]] - sc[ia, _C["e_spin"]])
    message += f"; spin-solve residual work {spin_work / scale:.2e} of the towing energy"
    lengths = dual_lengths(system.profile_s)
    fields = {name: np.ascontiguousarray(rec.patch[:n, :, :, idx]) for name, idx in _PATCH_FIELDS.items()}
    # one scipy call for all rows (per row it was half of a 4 s run's CPU time: issue 13)
    rotvec = _rotation_vector(np.array([_rotation_matrix(float(sc[i, _C["yaw"]]), float(sc[i, _C["roll"]]))
                                        for i in range(n)])) if n else np.zeros((0, 3))
    return SimulationResult(
        t=system.t0 + t, distance_x=sc[:, _C["x"]].copy(), lateral_shift=sc[:, _C["y"]].copy(),
        yaw=sc[:, _C["yaw"]].copy(), roll=sc[:, _C["roll"]].copy(), vertical=sc[:, _C["z"]].copy(),
        spin=sc[:, _C["spin"]].copy(), towing_power=sc[:, _C["p_tow"]].copy(),
        dissipated_power=sc[:, _C["p_patch"]].copy(), track_lateral=sc[:, _C["track_y"]].copy(),
        track_vertical=sc[:, _C["track_z"]].copy(), rotation_vector=rotvec, profile_s=system.profile_s.copy(),
        line_energy=system.buffers["deposit"] / lengths, duration=float(t_end),
        distance=float(sc[-1, _C["x"]] - sc[0, _C["x"]]), energy_balance=balance,
        final_state=_final_state(system, rec, t_end),
        dissipated_energy_total=float(sc[-1, _C["e_patch"]] - sc[0, _C["e_patch"]]), status=status,
        message=message, time_step=system.step.time_step, limiting_mode=system.step.limiting_mode,
        speed=system.speed, solution_file=solution_file, scene=None,
        line_wear=system.buffers["deposit_wear"] / lengths,
        wear_volume_total=float(system.buffers["ledger"][K.L_V_WEAR]), **fields)
