"""simulate(): build the Exudyn wheelset, run RK44, record outputs, line energy and the energy check."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from railwear._threads import with_single_threaded_blas
from . import _kernels as K
from .inputs import dual_lengths
from .recorder import _S_E_DAMP, _S_E_EXT, _S_E_PATCH, _S_E_TOW, _S_MECH, _Recorder
from .result import EnergyBalance, SimulationError, SimulationResult
from .rk44 import solve_recorded
from .step_guard import check_step_growth, guarded_message
from .stepsize import STEP_COUNT_SLACK
from .system import SimulationState, WheelsetSystem, build_system, describe_state

_PATCH_FIELDS = {
    "normal_force": K.O_N, "creep_force_x": K.O_FX, "creep_force_y": K.O_FY, "spin_moment": K.O_MZ,
    "xi": K.O_XI, "eta": K.O_ETA, "phi": K.O_PHI, "contact_wheel_y": K.O_WHEEL_Y,
    "contact_rail_y": K.O_RAIL_Y, "contact_wheel_s": K.O_WHEEL_S, "patch_power": K.O_POWER,
    "penetration": K.O_PEN,
}


# [s] the energy window's ends are matched to output times this much early (round-off of t = k·h)
WINDOW_TIME_SLACK_S = 1e-12
_TINY_ENERGY_J = 1e-300  # [J] floor of the energy check's scale (a run without any work: error 0, not NaN)


@with_single_threaded_blas
def simulate(model, duration: float, *, load_case=None, state: SimulationState | None = None,
             wheel_profiles=None, rail_profiles=None, table=None, irregularity=None,
             time_step: float | None = None, output_interval: float | None = None,
             solution_file: str | Path | None = None, solution_interval: float | None = None,
             energy_window: tuple[float, float] | None = None, **build_options) -> SimulationResult:
    """Run the Exudyn wheelset model for ``duration`` simulated seconds.

    Parameters
    ----------
    model : railwear.model.Model
    duration : float
        Simulated time [s] (> 0); rounded up to whole time steps.
    load_case : railwear.model.LoadCase, optional
        Overrides speed, friction and seed (direction is the wear driver's business).
    state : SimulationState, optional
        Continue from ``SimulationResult.final_state`` (chunked runs).
    wheel_profiles, rail_profiles, table, irregularity, time_step :
        See :func:`railwear.dynamics.build_system`.
    output_interval : float, optional
        Sampling of the time series [s]; default the model's ``output_interval_s``.
    solution_file : path, optional
        Write an Exudyn solution file (text; ``exudyn.utilities.LoadSolutionFile``) with wheel and rail
        graphics in the system, every ``solution_interval`` (default the output interval) seconds.
    energy_window : (t_from, t_to), optional
        Window of the energy check [s, relative to the run start]; default the second half of the run.
    **build_options :
        ``safety``, ``contact_damping_ratio``, ``contact``, ``fastsim_cells``, ``extra_force``,
        ``wear_law`` (overrides of the local wear law behind ``line_wear``; see build_system).

    Returns
    -------
    SimulationResult

    Raises
    ------
    ValueError
        Bad model or arguments (before any work).
    SimulationError
        A non-finite state or force, or an exception inside the force function; the message names the
        simulated time and the state. A run whose lateral shift leaves the contact table range ends early
        with ``status = "left_table_range"`` instead.
    """

    from .reduced import check_wheelset_model, simulate_reduced  # issue 13: [simulation].wheelset_model

    reduced = check_wheelset_model(model) == "reduced"
    vehicle = getattr(model, "vehicle", None)
    if vehicle is not None and vehicle.kind != "wheelset":  # issue 9: a bogie or a car (railwear.vehicle)
        return _simulate_vehicle(model, duration, load_case=load_case, state=state, wheel_profiles=wheel_profiles,
                                 rail_profiles=rail_profiles, table=table, irregularity=irregularity,
                                 time_step=time_step, output_interval=output_interval, solution_file=solution_file,
                                 solution_interval=solution_interval, energy_window=energy_window, **build_options)
    if output_interval is not None and not (math.isfinite(output_interval) and output_interval > 0):
        raise ValueError(f"output_interval: expected > 0 s, got {output_interval!r}")
    if solution_interval is not None and not (math.isfinite(solution_interval) and solution_interval > 0):
        raise ValueError(f"solution_interval: expected > 0 s, got {solution_interval!r}")
    if energy_window is not None:
        w = tuple(energy_window)
        if not (len(w) == 2 and all(isinstance(v, (int, float)) and math.isfinite(v) for v in w)
                and 0 <= w[0] < w[1] and (not isinstance(duration, (int, float)) or w[0] < duration)):
            raise ValueError(f"energy_window: expected (t_from, t_to) [s] relative to the run start with "
                             f"0 <= t_from < t_to and t_from < duration, got {energy_window!r}")
    if output_interval is not None:
        from dataclasses import replace

        model = replace(model, simulation=replace(model.simulation, output_interval_s=float(output_interval)))
    if reduced:
        return simulate_reduced(model, duration, load_case=load_case, state=state, wheel_profiles=wheel_profiles,
                                rail_profiles=rail_profiles, table=table, irregularity=irregularity,
                                time_step=time_step, solution_file=solution_file, solution_interval=solution_interval,
                                energy_window=energy_window, **build_options)
    with Simulation(model, duration, load_case=load_case, state=state, wheel_profiles=wheel_profiles,
                    rail_profiles=rail_profiles, table=table, irregularity=irregularity, time_step=time_step,
                    graphics=solution_file is not None, **build_options) as run:
        return run.advance(duration, solution_file=solution_file, solution_interval=solution_interval,
                           energy_window=energy_window)


class Simulation:
    """A built wheelset system that runs on chunk by chunk (issue 13: build once per load case and step).

    ``Simulation(model, horizon, ...)`` builds the Exudyn system once for ``horizon`` simulated seconds (the
    track irregularity, design line and rail graphics are sized for it; other arguments as
    :func:`simulate`); each ``advance(T)`` integrates the next T seconds from where the last one ended and
    returns that chunk's :class:`SimulationResult` (its own time series from the chunk's start, line energy
    and wear deposited during the chunk, energy check over the chunk, ``final_state``), the same numbers as
    the same stretch of one long run to round-off (the state is handed on in Exudyn's own coordinates; the
    RK44 step is the one chosen at the build, pinned for every chunk). ``simulate(model, T)`` is one
    ``advance(T)`` of a fresh handle.

    The reduced wheelset is built once too (railwear/dynamics/reduced.py: ``restart_reduced`` hands its own
    (y, ψ) and rates on, and the kernel's warm starts). The vehicle (bogie, car) is run by its own module: for
    it each ``advance`` is a fresh ``simulate(..., state=<the previous final state>)`` (rebuilt per chunk).
    Close the handle (``close()`` or a ``with`` block) to free the Exudyn system.
    """

    def __init__(self, model, horizon: float, *, load_case=None, state: SimulationState | None = None,
                 wheel_profiles=None, rail_profiles=None, table=None, irregularity=None,
                 time_step: float | None = None, output_interval: float | None = None, graphics: bool = False,
                 **build_options):
        from .reduced import check_wheelset_model

        if not (isinstance(horizon, (int, float)) and math.isfinite(horizon) and horizon > 0):
            raise ValueError(f"horizon: expected a simulated duration > 0 s, got {horizon!r}")
        if output_interval is not None and not (math.isfinite(output_interval) and output_interval > 0):
            raise ValueError(f"output_interval: expected > 0 s, got {output_interval!r}")
        self.horizon = float(horizon)
        self.elapsed = 0.0  # [s] simulated so far
        self.state = state
        self.system = None
        self.reduced = False
        self.stopped = ""  # why the last chunk cannot be continued ("" while it can)
        vehicle = getattr(model, "vehicle", None)
        options = dict(load_case=load_case, wheel_profiles=wheel_profiles, rail_profiles=rail_profiles, table=table,
                       irregularity=irregularity, time_step=time_step, output_interval=output_interval,
                       **build_options)
        self.reduced = check_wheelset_model(model) == "reduced"  # refused here for a bogie or car
        if vehicle is not None and vehicle.kind != "wheelset":
            self._rebuild = (model, options)  # advance = simulate(..., state=...) per chunk
            return
        self._rebuild = None
        if output_interval is not None:
            from dataclasses import replace

            model = replace(model, simulation=replace(model.simulation, output_interval_s=float(output_interval)))
        options.pop("output_interval")
        if self.reduced:  # its own module; graphics only when asked (the reduced build refuses them)
            from .reduced import build_reduced

            extra = {"graphics": graphics} if graphics else {}
            self.system = build_reduced(model, duration=self.horizon, state=state, **options, **extra)
        else:
            self.system = build_system(model, duration=self.horizon, state=state, graphics=graphics, **options)

    @property
    def time_step(self) -> float:
        """[s] the pinned RK44 step (NaN for the models rebuilt per chunk)."""
        return self.system.step.time_step if self.system is not None else float("nan")

    @with_single_threaded_blas
    def advance(self, duration: float, *, solution_file: str | Path | None = None,
                solution_interval: float | None = None,
                energy_window: tuple[float, float] | None = None) -> SimulationResult:
        """Integrate the next ``duration`` seconds (rounded up to whole steps) and return the chunk's result.

        ValueError when the handle is closed, the chunk would run past the horizon (the track was sampled
        only that far), or the last chunk did not end "ok" (it raised, or its status says it stopped: the
        built system holds that chunk's state, not one to go on from); arguments as :func:`simulate`."""
        if not (isinstance(duration, (int, float)) and math.isfinite(duration) and duration > 0):
            raise ValueError(f"duration: expected > 0 s, got {duration!r}")
        if self.stopped:
            raise ValueError(f"Simulation.advance: the last chunk {self.stopped}; it cannot be continued (build a "
                             "new Simulation from a good state)")
        if self._rebuild is not None:
            model, options = self._rebuild
            try:
                res = simulate(model, duration, state=self.state, solution_file=solution_file,
                               solution_interval=solution_interval, energy_window=energy_window, **options)
            except BaseException as exc:
                self.stopped = f"failed ({type(exc).__name__}: {exc})"
                raise
            if res.status != "ok":
                self.stopped = f"ended with status {res.status!r} ({res.message})"
            self.state, self.elapsed = res.final_state, self.elapsed + float(res.duration)
            return res
        system = self.system
        if system is None:
            raise ValueError("Simulation.advance: the handle is closed")
        h = system.step.time_step
        if self.elapsed + duration > self.horizon * (1.0 + STEP_COUNT_SLACK) + h:
            raise ValueError(f"duration: {duration:g} s after {self.elapsed:g} s runs past the horizon "
                             f"{self.horizon:g} s this simulation was built for")
        try:
            if self.reduced:
                from .reduced import restart_reduced, solve_reduced

                if self.elapsed > 0.0:
                    restart_reduced(system, self.state)
                result = solve_reduced(system, duration, solution_file, solution_interval, energy_window)
            else:
                if self.elapsed > 0.0:
                    _restart(system, self.state)
                result = _solve(system, duration, solution_file, solution_interval, energy_window)
        except BaseException as exc:
            self.stopped = f"failed ({type(exc).__name__}: {exc})"
            raise
        if result.status != "ok":
            self.stopped = f"ended with status {result.status!r} ({result.message})"
        self.state, self.elapsed = result.final_state, self.elapsed + float(result.duration)
        return result

    def close(self) -> None:
        if getattr(self, "system", None) is not None:
            _release(self.system)
            self.system = None

    def __del__(self):  # the system and its user functions form a cycle the collector cannot see
        self.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


def _restart(system: WheelsetSystem, state: SimulationState) -> None:
    """Make the built system's present state its initial one: Exudyn's time starts again at 0 (the stage
    ledger expects it), ``system.t0`` moves on to the state's absolute time, and the deposit buffers of the
    last chunk are emptied (each chunk's result holds only its own deposit)."""
    import exudyn as exu

    sd = system.mbs.systemData
    init = exu.ConfigurationType.Initial
    sd.SetODE2Coordinates(sd.GetODE2Coordinates(), configuration=init)
    sd.SetODE2Coordinates_t(sd.GetODE2Coordinates_t(), configuration=init)
    system.t0 = float(state.time)
    b = system.buffers
    for key in ("deposit", "deposit_wear", "rail_dep"):
        b[key][...] = 0.0
    surface = b.get("surface")
    if surface is not None:  # issue 11: the (s, τ) deposits of energy and wear
        surface[1][...] = 0.0
        surface[2][...] = 0.0


def _simulate_vehicle(model, duration, *, solution_file, solution_interval, **options):
    """A [vehicle] of kind "bogie"/"car": railwear.vehicle.simulate_vehicle, seen from its leading wheelset
    (``VehicleResult.wear_view(0)``: line energy/wear and the energy check's dissipated energy are the
    leading wheelset's; the whole vehicle's arrays stay in ``result.wheelsets``)."""
    from railwear.vehicle.simulate import simulate_vehicle

    for key in ("contact", "extra_force"):
        if key in options:
            raise ValueError(f"{key}: not available for a [vehicle] of kind 'bogie'/'car'")
    return simulate_vehicle(model, duration, solution_file=solution_file, solution_interval=solution_interval,
                            **options).wear_view(0)


def _release(system: WheelsetSystem) -> None:
    """Empty the Exudyn system after a run. Its user functions (closures over ``system``, the recorder's
    bound method) and ``system.mbs`` form a reference cycle through Exudyn's C++ objects that Python's
    garbage collector cannot see: without this every run kept its whole system alive (measured: all
    WheelsetSystem instances of a session stayed in memory, ~1.4 MB per 0.2 s run)."""
    system.mbs.Reset()


def _solve(system: WheelsetSystem, duration: float, solution_file, solution_interval, energy_window
           ) -> SimulationResult:
    """Run the built system with RK44 (see :func:`simulate`)."""

    h = system.step.time_step
    rec, ok, n_steps = solve_recorded(system, duration, lambda n, every: _Recorder(system, n, every),
                                      lambda exc: _failure(system, exc), solution_file, solution_interval)
    if system.failure:
        raise _failure(system, None)
    rec.flush()  # the rows the pre-step function kept, before anything reads or adds a row
    status, message = "ok", f"{n_steps} RK44 steps of {h:.4g} s ({system.step.limiting_mode} limited)"
    if rec.stop_reason:
        status, message = "left_table_range", rec.stop_reason
    elif not ok:
        raise SimulationError("Exudyn's SolveDynamic reported failure: " + describe_state(
            system.t0 + system.mbs.systemData.GetTime(), *rec._state()[:2]))
    t_end = system.mbs.systemData.GetTime()
    system.buffers["ledger"][K.L_ACTIVE] = 0.0
    try:
        rec.sample(t_end, *rec._state())  # the final state
    except FloatingPointError as exc:
        raise _failure(system, exc) from exc
    if status == "ok":  # the step guard (step_guard.py): a step beyond a mode's stability limit?
        check_step_growth(system.step_rates, h, rec.patch[:rec.row], system.t0 + rec.t[:rec.row], "wheelset",
                          system.step.rates)
    else:  # the run says what stopped it; a step beyond a static limit is named beside it
        message = guarded_message(message, system.step.rates, h, "wheelset")
    return _assemble(system, rec, t_end, status, message, energy_window,
                     Path(solution_file) if solution_file is not None else None)


def _failure(system: WheelsetSystem, exc) -> SimulationError:
    f = system.failure
    if f:
        where = describe_state(f["time"], f["q"], f["qd"])
        return SimulationError(f"wheelset simulation failed at {where}: {type(f['error']).__name__}: {f['error']}")
    return SimulationError(f"wheelset simulation failed: {type(exc).__name__}: {exc}")


def _assemble(system, rec: _Recorder, t_end, status, message, window, solution_file) -> SimulationResult:
    n = rec.row
    sc = rec.scalars()
    t = sc[:, 0]
    q, qd, xg, vg = rec._state()
    final = SimulationState(time=system.t0 + t_end, q=q, qd=qd, guide_position=xg, guide_velocity=vg)
    surface_energy = surface_wear = None
    if "surface_mode" in system.buffers:  # issue 11: wheel surface and vertical track
        from .surface_system import surface_deposits, track_coordinates

        final.track = track_coordinates(system)
        surface_energy, surface_wear = surface_deposits(system)
    t_rel = t
    if window is None:
        window = (0.5 * t_rel[-1], t_rel[-1])
    ia = int(np.searchsorted(t_rel, window[0] - WINDOW_TIME_SLACK_S))
    ib = int(np.searchsorted(t_rel, window[1] - WINDOW_TIME_SLACK_S))
    ia, ib = min(ia, n - 1), min(max(ib, ia), n - 1)
    e_tow = sc[ib, _S_E_TOW] - sc[ia, _S_E_TOW]
    e_patch = sc[ib, _S_E_PATCH] - sc[ia, _S_E_PATCH]
    e_damp = sc[ib, _S_E_DAMP] - sc[ia, _S_E_DAMP]
    e_ext = sc[ib, _S_E_EXT] - sc[ia, _S_E_EXT]
    d_mech = sc[ib, _S_MECH] - sc[ia, _S_MECH]
    scale = max(abs(e_tow) + abs(e_ext), abs(e_patch), _TINY_ENERGY_J)
    balance = EnergyBalance(float(system.t0 + t_rel[ia]), float(system.t0 + t_rel[ib]), float(e_tow),
                            float(e_patch), float(e_damp), float(d_mech),
                            float((e_tow + e_ext - d_mech - e_patch - e_damp) / scale),
                            float(e_patch / e_tow) if e_tow != 0 else float("nan"), float(e_ext))
    line_energy = system.buffers["deposit"] / dual_lengths(system.profile_s)
    line_wear = system.buffers["deposit_wear"] / dual_lengths(system.profile_s)
    fields = {name: np.ascontiguousarray(rec.patch[:n, :, :, idx]) for name, idx in _PATCH_FIELDS.items()}
    fields.update(_rail_fields(system.buffers))
    return SimulationResult(
        t=system.t0 + t, distance_x=sc[:, 1].copy(), lateral_shift=sc[:, 2].copy(), yaw=sc[:, 3].copy(),
        roll=sc[:, 4].copy(), vertical=sc[:, 5].copy(), spin=sc[:, 6].copy(), towing_power=sc[:, 7].copy(),
        dissipated_power=sc[:, 8].copy(), track_lateral=sc[:, 9].copy(), track_vertical=sc[:, 10].copy(),
        rotation_vector=rec.q[:n, 3:6].copy(), profile_s=system.profile_s.copy(), line_energy=line_energy,
        duration=float(t_end), distance=float(sc[-1, 1] - sc[0, 1]), energy_balance=balance, final_state=final,
        dissipated_energy_total=float(sc[-1, _S_E_PATCH] - sc[0, _S_E_PATCH]),
        status=status, message=message, time_step=system.step.time_step, limiting_mode=system.step.limiting_mode,
        speed=system.speed, solution_file=solution_file, scene=system.scene, line_wear=line_wear,
        wear_volume_total=float(system.buffers["ledger"][K.L_V_WEAR]), surface_energy=surface_energy,
        surface_wear=surface_wear, **fields)


def _rail_fields(buffers) -> dict:
    """The rail-side deposit as SimulationResult fields (railwear/dynamics/rail_deposit.py)."""
    from .rail_deposit import rail_line_values

    nodes = buffers.get("rail_nodes")
    if nodes is None or nodes.shape[-1] < 2:
        return {}
    energy, wear = rail_line_values(buffers["rail_dep"], nodes)
    return {"rail_s": nodes[:, 0].copy(), "rail_line_energy": energy, "rail_line_wear": wear}
