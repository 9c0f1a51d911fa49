"""simulate_vehicle(): run the Exudyn vehicle (kind "bogie" | "car") with RK44, record, check energy."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from railwear._threads import with_single_threaded_blas
from railwear.dynamics import _kernels as K
from railwear.dynamics import _vehicle_kernels as VK
from railwear.dynamics.inputs import dual_lengths
from railwear.dynamics.result import EnergyBalance, SimulationError
from railwear.dynamics.rk44 import solve_recorded
from railwear.dynamics.step_guard import check_step_growth, guarded_message

from .assembly import build_vehicle
from .recorder import _Recorder  # the pre-step function and output rows (tests and benchmarks patch it here)

# per-patch fields of VehicleResult, (nt, nw, 2, 2)
PATCH_FIELDS = {
    "normal_force": K.O_N, "creep_force_x": K.O_FX, "creep_force_y": K.O_FY, "spin_moment": K.O_MZ,
    "xi": K.O_XI, "eta": K.O_ETA, "phi": K.O_PHI, "contact_wheel_y": K.O_WHEEL_Y,
    "contact_rail_y": K.O_RAIL_Y, "contact_wheel_s": K.O_WHEEL_S, "patch_power": K.O_POWER,
    "penetration": K.O_PEN,
}
# per-wheelset fields, (nt, nw)
WHEELSET_FIELDS = {"lateral_shift": K.R_Y, "yaw": K.R_YAW, "roll": K.R_ROLL, "vertical": K.R_Z, "spin": K.R_SPIN,
                   "track_lateral": K.R_TRACK_Y, "track_vertical": K.R_TRACK_Z,
                   "contact_force_lateral": K.R_F_LATERAL, "contact_force_vertical": K.R_F_VERTICAL}
_TINY_ENERGY_J = 1e-300
WINDOW_TIME_SLACK_S = 1e-12


@dataclass
class VehicleState:
    """State to continue a vehicle run: absolute time [s], all bodies' Exudyn coordinates (6·nb,) each."""

    time: float
    q: np.ndarray
    qd: np.ndarray


@dataclass(frozen=True, eq=False)
class VehicleResult:
    """Output of :func:`simulate_vehicle` (SI units, track axes along the design line).

    t (nt,) [s]; distance_x (nt,) of the guide frame (vehicle centre) [m]; body_position (nt, nb, 3) [m]
    and body_rotation (nt, nb, 3) [rad] of every body (``body_names``); towing_power, dissipated_power
    (nt,) [W] of the whole vehicle; ``energy_balance`` of the whole vehicle (its ``external_energy`` is the
    turning track frame's work, ``frame_energy``).
    Per wheel, leading wheelset first: ``wheelsets[name]`` (nt, nw) for lateral_shift, yaw, roll, vertical,
    spin, track_lateral, track_vertical, contact_force_lateral/_vertical [N] (sum of the wheelset's
    wheel–rail forces along the local track y, z) and (nt, nw, 2, 2) for the per-patch fields of SimulationResult
    (normal_force, creep_force_x/_y, spin_moment, xi, eta, phi, contact_wheel_y/_s, contact_rail_y,
    patch_power, penetration); line_energy_wheelsets, line_wear_wheelsets (nw, 2, n) [J/m], [m³/m];
    wheelset_dissipated_energy (nw,) [J] (= Σ line_energy·Δs of each wheelset); wheel_patch_energy
    (nw, 2) [J]: each wheel's ∫ patch power dt over the run from the kernel's ledger (the independent side
    of the deposit's check), ``wheelset_patch_energy`` its sum per wheelset.
    The seam to the wear driver is the LEADING wheelset: ``result.line_energy``, ``line_wear``,
    ``normal_force`` (nt, 2, 2), ``lateral_shift`` (nt,) ... are its arrays (as SimulationResult's), and
    :meth:`wear_view` gives a result whose energy check's dissipated energy is that wheelset's.
    """

    t: np.ndarray
    distance_x: np.ndarray
    body_names: tuple
    body_position: np.ndarray
    body_rotation: np.ndarray
    body_velocity: np.ndarray
    towing_power: np.ndarray
    dissipated_power: np.ndarray
    wheelsets: dict
    profile_s: np.ndarray
    line_energy_wheelsets: np.ndarray
    line_wear_wheelsets: np.ndarray
    wheelset_dissipated_energy: np.ndarray
    energy_balance: EnergyBalance
    frame_energy: float
    final_state: VehicleState
    duration: float
    distance: float
    dissipated_energy_total: float
    wear_volume_total: float
    status: str
    message: str
    time_step: float
    limiting_mode: str
    speed: float
    specific_load: tuple
    force_calls: int = 0  # Python → kernel crossings of the solver (4 per RK44 step for the whole vehicle)
    wheel_patch_energy: np.ndarray | None = None  # (nw, 2) ∫ patch power dt per wheel [J] (ledger)

    @property
    def wheelset_patch_energy(self):
        """(nw,) ∫ patch power dt per wheelset [J] from the ledger (None when not booked)."""
        return None if self.wheel_patch_energy is None else self.wheel_patch_energy.sum(axis=1)
    # rail side (docs/wear.md, "Rail wear"): rail_s (2, m) [m]; rail_line_energy_wheelsets [J/m] and
    # rail_line_wear_wheelsets [m³/m] (nw, 2, m): what each wheelset booked onto the two rails
    rail_s: np.ndarray | None = None
    rail_line_energy_wheelsets: np.ndarray | None = None
    rail_line_wear_wheelsets: np.ndarray | None = None

    @property
    def line_energy(self) -> np.ndarray:
        return self.line_energy_wheelsets[0]

    @property
    def line_wear(self) -> np.ndarray:
        return self.line_wear_wheelsets[0]

    @property
    def rail_line_energy(self):
        """(2, m) [J/m] the rails' line energy per axle: the mean over the wheelsets (each axle passes each
        rail point once; railwear/wear/rail.py counts passages per axle), None when not booked."""
        e = self.rail_line_energy_wheelsets
        return None if e is None else e.mean(axis=0)

    @property
    def rail_line_wear(self):
        """(2, m) [m³/m] the rails' line wear per axle (mean over the wheelsets), None when not booked."""
        w = self.rail_line_wear_wheelsets
        return None if w is None else w.mean(axis=0)

    @property
    def t_gamma(self) -> np.ndarray:
        """Tγ = -(Fx ξ + Fy η + Mz φ) = P / V ≥ 0 per patch (nt, nw, 2, 2) [N] (P the frictional power,
        docs/interfaces.md; the wear number of the USFD law)."""
        return self.wheelsets["patch_power"] / self.speed

    def __getattr__(self, name):  # the leading wheelset's series under SimulationResult's names
        d = self.__dict__.get("wheelsets")
        if d is not None and name in d:
            return d[name][:, 0]
        raise AttributeError(name)

    def wear_view(self, wheelset: int = 0) -> "VehicleResult":
        """This result seen from one wheelset (the wear driver's seam): line energy/wear, per-patch series
        and the energy check's ``dissipated_energy`` are that wheelset's (``relative_error`` stays the
        vehicle's). The dissipated energy is the wheelset's ledger energy (∫ patch power dt), so that the
        driver's check of the deposit against it is not circular."""
        nw = self.line_energy_wheelsets.shape[0]
        if not (isinstance(wheelset, int) and 0 <= wheelset < nw):
            raise ValueError(f"wheelset: expected an index in [0, {nw}), got {wheelset!r}")
        order = [wheelset] + [j for j in range(nw) if j != wheelset]
        ledger = self.wheelset_patch_energy if self.wheelset_patch_energy is not None \
            else self.wheelset_dissipated_energy
        bal = self.energy_balance._replace(dissipated_energy=float(ledger[wheelset]))
        return replace(self, wheelsets={k: v[:, order] for k, v in self.wheelsets.items()},
                       line_energy_wheelsets=self.line_energy_wheelsets[order],
                       line_wear_wheelsets=self.line_wear_wheelsets[order],
                       wheelset_dissipated_energy=self.wheelset_dissipated_energy[order], energy_balance=bal,
                       wheel_patch_energy=None if self.wheel_patch_energy is None else self.wheel_patch_energy[order])


@with_single_threaded_blas
def simulate_vehicle(model, duration: float, *, curve=None, load_case=None, state: VehicleState | None = None,
                     output_interval: float | None = None, energy_window=None, solution_file=None,
                     solution_interval: float | None = None, **build_options) -> VehicleResult:
    """Run ``model.vehicle`` (kind "bogie" or "car") for ``duration`` simulated seconds.

    The track is the model's (``[[track.section]]`` / ``track.line``: every body at its own distance along
    the design line; ``[track.flexibility]``); ``curve``: a steady :class:`railwear.vehicle.CurveSpec` for
    a model without sections (refused with sections); ``output_interval`` [s]
    (default the model's); ``energy_window`` (t_from, t_to) [s] relative to the start (default the second
    half); ``solution_file``: an Exudyn solution file (text) of the whole vehicle with its drawings, every
    ``solution_interval`` s (default the output interval), for ``SolutionViewer``; build options as :func:`railwear.vehicle.build_vehicle`. Raises ValueError for bad input and
    :class:`railwear.dynamics.SimulationError` for a numerical failure (time and body named).
    """

    if energy_window is not None:
        w = tuple(energy_window)
        if not (len(w) == 2 and all(isinstance(v, (int, float)) and math.isfinite(v) for v in w) and 0 <= w[0] < w[1]):
            raise ValueError(f"energy_window: expected (t_from, t_to) [s] with 0 <= t_from < t_to, got {energy_window!r}")
    if output_interval is not None:
        if not (math.isfinite(output_interval) and output_interval > 0):
            raise ValueError(f"output_interval: expected > 0 s, got {output_interval!r}")
        model = replace(model, simulation=replace(model.simulation, output_interval_s=float(output_interval)))
    if solution_interval is not None and not (math.isfinite(solution_interval) and solution_interval > 0):
        raise ValueError(f"solution_interval: expected > 0 s, got {solution_interval!r}")
    system = build_vehicle(model, duration=duration, load_case=load_case, curve=curve, state=state,
                           graphics=solution_file is not None, **build_options)
    try:
        h = system.step.time_step
        rec, ok, n_steps = solve_recorded(system, duration, lambda n, every: _Recorder(system, n, every),
                                          lambda exc: _failure(system, exc), solution_file, solution_interval)
        if system.failure:
            raise _failure(system, None)
        status, message = "ok", f"{n_steps} RK44 steps of {h:.4g} s ({system.step.limiting_mode} limited)"
        if rec.stop_reason:
            status, message = "left_table_range", rec.stop_reason
        elif not ok:
            raise SimulationError("Exudyn's SolveDynamic reported failure")
        t_end = system.mbs.systemData.GetTime()
        system.ledger[K.L_ACTIVE] = 0.0
        q, qd = rec.state()
        try:
            rec.record(t_end, q, qd)
        except FloatingPointError as exc:  # the final row's state: a SimulationError with its time, as in the run
            raise _failure(system, exc) from exc
        rec.finish()
        if status == "ok":  # the step guard (step_guard.py): a step beyond a mode's stability limit?
            check_step_growth(system.step_rates, h, rec.patch[:rec.row], system.t0 + rec.scalars[:rec.row, 0],
                              "vehicle", system.step.rates)
        else:  # the run says what stopped it; a step beyond a static limit is named beside it
            message = guarded_message(message, system.step.rates, h, "vehicle")
        return _assemble(system, rec, t_end, status, message, energy_window, VehicleState(system.t0 + t_end, q, qd))
    finally:
        system.mbs.Reset()  # break the user-function reference cycle (railwear.dynamics.simulate._release)


def _failure(system, exc) -> SimulationError:
    f = system.failure
    if f:
        return SimulationError(f"vehicle simulation failed at t = {f['time']:.6g} s: {type(f['error']).__name__}: "
                               f"{f['error']}")
    return SimulationError(f"vehicle simulation failed: {type(exc).__name__}: {exc}")


def _assemble(system, rec, t_end, status, message, window, final) -> VehicleResult:
    n = rec.row
    sc = rec.scalars[:n]
    t = sc[:, 0]
    if window is None:
        window = (0.5 * t[-1], t[-1])
    ia = min(int(np.searchsorted(t, window[0] - WINDOW_TIME_SLACK_S)), n - 1)
    ib = min(max(int(np.searchsorted(t, window[1] - WINDOW_TIME_SLACK_S)), ia), n - 1)
    e_tow, e_patch, e_damp, e_frame = (sc[ib, c] - sc[ia, c] for c in (5, 6, 7, 8))
    d_mech = sc[ib, 4] - sc[ia, 4]
    scale = max(abs(e_tow) + abs(e_frame), abs(e_patch), _TINY_ENERGY_J)
    # the turning frame's work enters like the external work of the wheelset model
    balance = EnergyBalance(float(system.t0 + t[ia]), float(system.t0 + t[ib]), float(e_tow), float(e_patch),
                            float(e_damp), float(d_mech),
                            float((e_tow + e_frame - d_mech - e_patch - e_damp) / scale),
                            float(e_patch / e_tow) if e_tow != 0 else float("nan"), float(e_frame))
    _, _, _, _, dep, dep_wear = system.views()
    dual = dual_lengths(system.profile_s).reshape(-1, 2, system.profile_s.shape[1])  # per wheelset ("all")
    per_wheel = {name: rec.rec[:n, :, i].copy() for name, i in WHEELSET_FIELDS.items()}
    per_wheel.update({name: np.ascontiguousarray(rec.patch[:n, :, :, :, i]) for name, i in PATCH_FIELDS.items()})
    return VehicleResult(
        t=system.t0 + t, distance_x=sc[:, 1].copy(), body_names=tuple(system.names),
        body_position=rec.pos[:n].copy(), body_rotation=rec.rot[:n].copy(), body_velocity=rec.vel[:n].copy(), towing_power=sc[:, 2].copy(),
        dissipated_power=sc[:, 3].copy(),
        wheelsets=per_wheel, profile_s=system.profile_s.copy(), line_energy_wheelsets=dep / dual,
        line_wear_wheelsets=dep_wear / dual, wheelset_dissipated_energy=dep.sum(axis=(1, 2)),
        energy_balance=balance, frame_energy=float(e_frame), final_state=final, duration=float(t_end),
        distance=float(sc[-1, 1] - sc[0, 1]), dissipated_energy_total=float(sc[-1, 6] - sc[0, 6]),
        wear_volume_total=float(system.ledger[K.L_V_WEAR]), status=status, message=message,
        time_step=system.step.time_step, limiting_mode=system.step.limiting_mode, speed=system.speed,
        specific_load=tuple(system.load), force_calls=int(system.ledger[K.L_CALLS]),
        wheel_patch_energy=np.array(system.ledger[K.NLEDGER:], dtype=float).reshape(-1, 2), **_rail_fields(system))


def _rail_fields(system) -> dict:
    """The rail-side deposit as VehicleResult fields (railwear/dynamics/rail_deposit.py)."""
    from railwear.dynamics.rail_deposit import rail_line_values

    nodes, dep = system.rail_views()
    if nodes.shape[-1] < 2:
        return {}
    energy, wear = rail_line_values(dep, nodes)
    return {"rail_s": nodes[:, 0].copy(), "rail_line_energy_wheelsets": energy, "rail_line_wear_wheelsets": wear}
