"""simulate(): build the Exudyn wheelset, run RK44, record outputs, line energy and the energy check."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from railwear._threads import with_single_threaded_blas
from . import _kernels as K
from .inputs import dual_lengths
from .deposit_spec import ledger_flag
from .result import EnergyBalance, SimulationError, SimulationResult, fail_non_finite
from .rk44 import solve_recorded
from .step_guard import check_step_growth, guarded_message
from .stepsize import STEP_COUNT_SLACK
from railwear.geometry.yaw_table import widening_at
from .system import SimulationState, WheelsetSystem, build_system, describe_state

_PATCH_FIELDS = {
    "normal_force": K.O_N, "creep_force_x": K.O_FX, "creep_force_y": K.O_FY, "spin_moment": K.O_MZ,
    "xi": K.O_XI, "eta": K.O_ETA, "phi": K.O_PHI, "contact_wheel_y": K.O_WHEEL_Y,
    "contact_rail_y": K.O_RAIL_Y, "contact_wheel_s": K.O_WHEEL_S, "patch_power": K.O_POWER,
    "penetration": K.O_PEN,
}


# columns of the output rows' scalars (SimulationResult's time series): t, x, y, yaw, roll, z, spin, towing
# power, patch power, track y, track z, mechanical energy, damper power, then the ledger's running energies
# and the external work
_S_MECH, _S_E_TOW, _S_E_PATCH, _S_E_DAMP, _S_E_EXT = 11, 13, 14, 15, 16
_N_SCALARS = 17
# columns of _Recorder.aux (what an output row needs besides q, qd and the kernel's record): guide position,
# guide speed, weight, external work, ledger energies (towing, patch, damper) at the row's time
_A_XG, _A_VG, _A_WEIGHT, _A_EXT, _A_TOW, _A_PATCH, _A_DAMP = range(7)
_N_AUX = 7
# [s] the energy window's ends are matched to output times this much early (round-off of t = k·h)
WINDOW_TIME_SLACK_S = 1e-12
_TINY_ENERGY_J = 1e-300  # [J] floor of the energy check's scale (a run without any work: error 0, not NaN)
_NO_STATE = np.full(6, np.nan)  # the state in a failure message when it could not be read
_NO_STATE.flags.writeable = False
# the pre-step function's indices, bound once (it runs once per step)
_L_CALLS, _L_XG, _L_VG, _L_OUT_OF_TABLE = K.L_CALLS, K.L_XG, K.L_VG, K.L_OUT_OF_TABLE
_STAGES = K.RK44_STAGES
_P_WEIGHT = K.P_WEIGHT


class _Recorder:
    """Output rows in Exudyn's pre-step function (the state is still at t_n there).

    Every step it hands the guide state at t_n to the stage ledger of the kernel (which integrates
    towing, patch and damper power and books the line energy at the RK44 stages with the integrator's
    weights, see railwear.dynamics._kernels). Every ``every`` steps it takes one output row at t_n: the
    state and the running energies here, kept as Exudyn's own arrays and a copy of the ledger until
    :meth:`flush` writes them into the row arrays after the solve (issue 13), and the kernel's record and
    patch outputs from the step's first force call, the RK44 stage at (t_n, q_n, q_t n) itself (the force
    function's ``tap``, railwear/dynamics/system.py): no extra kernel evaluation per row. A force function
    without a tap (the surface system) gets the old treatment: the row stored at once and one kernel
    evaluation at t_n per row. The rows' scalars (energies, powers) are formed once at the end, vectorised
    (:meth:`scalars`). Every reader of the row arrays (t, q, qd, aux) runs after :meth:`flush`; :meth:`_store`
    and :meth:`scalars` flush first themselves.
    """

    def __init__(self, system: WheelsetSystem, n_steps: int, every: int):
        self.sys = system
        self.h = system.step.time_step
        self.every = every
        self.n_steps = n_steps
        nt = n_steps // every + 2  # rows at steps 0, every, 2·every, ... and the final state
        self.nt = nt
        self.k = 0  # step index
        self.row = 0
        self.t = np.zeros(nt)
        self.q = np.zeros((nt, 6))
        self.qd = np.zeros((nt, 6))
        self.aux = np.zeros((nt, _N_AUX))
        self.recs = np.zeros((nt, K.NREC))
        self.patch = np.zeros((nt, 2, 2, K.NPOUT))
        self.stop_reason = ""
        self.tap = system.buffers.get("tap")  # None: the force function cannot hand its record over
        if self.tap is not None:
            self.tap[0] = None
        led = system.buffers["ledger"]
        led[:] = 0.0
        led[K.L_ACTIVE] = 1.0
        led[K.L_H] = self.h
        led[K.L_DEPOSIT_STEP] = ledger_flag(system.deposit_quadrature)  # [simulation].deposit_quadrature
        self.ledger = led
        system.external_energy = 0.0
        mbs = system.mbs
        self.i_body = mbs.GetNodeODE2Index(system.body_node)
        self.i_guide = mbs.GetNodeODE2Index(system.guide_node)
        self.follow = system.plan is not None and not system.plan.constant  # a design line with sections
        # the pre-step function runs once per step: its look-ups are bound here (``mbs.systemData`` alone
        # costs ≈ 1 µs per access), and its output rows are kept as Exudyn's own fresh arrays and a copy
        # of the ledger, written into the row arrays at once by :meth:`flush` (≈ 8 µs less per step than
        # storing each row's fields one by one; docs/performance.md, "The pre-step's rows")
        self._sd = mbs.systemData
        self._pending = []

    @property
    def rotvec(self):
        return self.q[:, 3:6]

    def _state(self):
        sd = self._sd
        q = np.asarray(sd.GetODE2Coordinates())
        qd = np.asarray(sd.GetODE2Coordinates_t())
        i = self.i_body
        return q[i:i + 6].copy(), qd[i:i + 6].copy(), float(q[self.i_guide]), float(qd[self.i_guide])

    def _store(self, t_state: float, q, qd, xg, vg):
        """Store the row's state and running energies; returns its index (None when the rows are full)."""
        self.flush()  # the rows kept by the pre-step come first
        row = self.row
        if row >= self.nt:
            return None
        s = self.sys
        led = self.ledger
        self.t[row] = t_state
        self.q[row] = q
        self.qd[row] = qd
        # + the turning track frame's work (curves) in the external work
        self.aux[row] = (xg, vg, s.params[K.P_WEIGHT], s.external_energy + led[K.L_E_FRAME], led[K.L_E_TOW],
                         led[K.L_E_PATCH], led[K.L_E_DAMP])
        self.row += 1
        return row

    def _evaluate_into(self, row, q, qd, t_state) -> None:
        """The kernel at (q, qd) (no deposit) into the record of ``row`` (None: only the finiteness check)."""
        s = self.sys
        _, patch, rec = s.evaluate(q, qd, 0.0)
        if rec[K.R_FINITE] == 0.0:
            fail_non_finite(s.failure, s.t0 + t_state, q, qd)
        if row is not None:
            self.recs[row] = rec
            self.patch[row] = patch

    def sample(self, t_state: float, q, qd, xg, vg) -> None:
        """Store one output row at the state (q, qd, guide xg, vg) of time t_state (relative), evaluating the
        kernel there (the final row, and every row of a force function without a tap)."""
        row = self._store(t_state, q, qd, xg, vg)
        self._evaluate_into(row, q, qd, t_state)

    def scalars(self) -> np.ndarray:
        """(rows, _N_SCALARS) the rows' time series, energies and powers (the columns above)."""
        self.flush()
        s = self.sys
        n = self.row
        q, qd, r, a = self.q[:n], self.qd[:n], self.recs[:n], self.aux[:n]
        xg, vg = a[:, _A_XG], a[:, _A_VG]
        out = np.empty((n, _N_SCALARS))
        f_tow = s.towing_stiffness * (xg - q[:, 0]) + s.towing_damping * (vg - qd[:, 0])
        ke = 0.5 * s.mass * np.sum(qd[:, 0:3] ** 2, axis=1) + 0.5 * np.sum(s.inertia * qd[:, 3:6] ** 2, axis=1)
        pe = a[:, _A_WEIGHT] * q[:, 2] + r[:, K.R_E_ELASTIC] + 0.5 * s.towing_stiffness * (xg - q[:, 0]) ** 2
        out[:, 0] = self.t[:n]
        out[:, 1] = q[:, 0]
        for col, idx in enumerate((K.R_Y, K.R_YAW, K.R_ROLL, K.R_Z, K.R_SPIN), start=2):
            out[:, col] = r[:, idx]
        out[:, 7] = f_tow * vg
        out[:, 8] = r[:, K.R_P_PATCH]
        out[:, 9] = r[:, K.R_TRACK_Y]
        out[:, 10] = r[:, K.R_TRACK_Z]
        out[:, _S_MECH] = ke + pe
        out[:, 12] = r[:, K.R_P_DAMP] + s.towing_damping * (vg - qd[:, 0]) ** 2 + r[:, K.R_P_NORMAL]
        out[:, _S_E_TOW] = a[:, _A_TOW]
        out[:, _S_E_PATCH] = a[:, _A_PATCH]
        out[:, _S_E_DAMP] = a[:, _A_DAMP]
        out[:, _S_E_EXT] = a[:, _A_EXT]
        return out

    def _follow_line(self, s_mid, q_all):
        """κ, weight and lateral load of the design line at the mid-step distance into the kernel; their
        change at the present state changes the load potential W z - L y without work of the wheelset:
        booked as external work (as the vehicle's, railwear/vehicle/simulate.py)."""
        from railwear.vehicle.line import wheelset_line_loads

        s = self.sys
        p = s.params
        kappa, weight, load_y = wheelset_line_loads(s.plan, s.speed, s_mid, s.carried_mass)
        i = self.i_body
        s.external_energy += ((weight - p[K.P_WEIGHT]) * float(q_all[i + 2])
                              - (load_y - p[K.P_LOAD_Y]) * float(q_all[i + 1]))
        p[K.P_KAPPA], p[K.P_WEIGHT], p[K.P_LOAD_Y] = kappa, weight, load_y
        p[K.P_WIDENING] = widening_at(s.plan, s_mid)[0]  # issue 9 item 5: the line's gauge widening in the lookup

    def prestep(self, mbs, t):
        t_state = t - self.h
        q_all = qd_all = None
        try:
            # every step only the guide state is needed; the body's 6 coordinates are taken out only on
            # the output steps (and on a failure, for the message)
            sd = self._sd
            q_all = sd.GetODE2Coordinates()
            qd_all = sd.GetODE2Coordinates_t()
            ledger = self.ledger
            k = self.k
            if ledger[_L_CALLS] != _STAGES * k:  # the stage ledger needs exactly 4 force calls per step
                raise RuntimeError(f"unexpected RK44 stage sequence: {int(ledger[_L_CALLS])} force calls before "
                                   f"step {k}, expected {_STAGES * k} (4 per step)")
            ig = self.i_guide
            ledger[_L_XG] = q_all[ig]
            ledger[_L_VG] = qd_all[ig]
            if self.follow:
                self._follow_line(float(q_all[ig]) + 0.5 * self.h * float(qd_all[ig]), q_all)
            if k % self.every == 0:
                if self.tap is None:
                    i = self.i_body
                    self.sample(t_state, q_all[i:i + 6], qd_all[i:i + 6], float(q_all[ig]), float(qd_all[ig]))
                else:
                    row = self.row
                    if row < self.nt:
                        # Exudyn hands out fresh arrays of its own (owndata) at every call and nothing else
                        # writes into them, so the row keeps them; the ledger moves on, so it is copied
                        s = self.sys
                        self._pending.append((row, t_state, q_all, qd_all, ledger.copy(), s.params[_P_WEIGHT],
                                              s.external_energy))
                        self.row = row + 1
                        # the step's first force call (stage 1 at t_n) fills the record
                        self.tap[0] = (self.recs[row], self.patch[row])
            self.k = k + 1
        except BaseException as exc:
            if not self.sys.failure:
                self.sys.failure.update(time=self.sys.t0 + t_state, q=self._body_of(q_all),
                                        qd=self._body_of(qd_all), error=exc)
            raise
        if self.ledger[_L_OUT_OF_TABLE] != 0.0:
            self.stop_reason = (f"lateral shift left the contact table range [{self.sys.params[K.P_YMIN]:.4g}, "
                                f"{self.sys.params[K.P_YMAX]:.4g}] m at t = {self.sys.t0 + t_state:.6g} s")
            self._untap(self._body_of(q_all), self._body_of(qd_all), t_state)
            return False
        return True

    def _body_of(self, values):
        """The wheelset node's 6 entries of Exudyn's coordinate vector ``values`` (None: not read)."""
        if values is None:
            return _NO_STATE
        i = self.i_body
        return values[i:i + 6]

    def flush(self) -> None:
        """Write the output rows kept by the pre-step function into the row arrays (t, q, qd, aux), each
        value as :meth:`_store` would have written it: the state from Exudyn's arrays, the running
        energies from the ledger's copy at the row's step (the same sums, element by element)."""
        pending = self._pending
        if not pending:
            return
        self._pending = []
        rows = np.array([p[0] for p in pending], dtype=np.intp)
        q_all = np.array([p[2] for p in pending])
        qd_all = np.array([p[3] for p in pending])
        led = np.array([p[4] for p in pending])
        i, ig = self.i_body, self.i_guide
        self.t[rows] = [p[1] for p in pending]
        self.q[rows] = q_all[:, i:i + 6]
        self.qd[rows] = qd_all[:, i:i + 6]
        aux = self.aux
        aux[rows, _A_XG] = q_all[:, ig]
        aux[rows, _A_VG] = qd_all[:, ig]
        aux[rows, _A_WEIGHT] = [p[5] for p in pending]
        aux[rows, _A_EXT] = np.array([p[6] for p in pending], dtype=float) + led[:, K.L_E_FRAME]
        aux[rows, _A_TOW] = led[:, K.L_E_TOW]
        aux[rows, _A_PATCH] = led[:, K.L_E_PATCH]
        aux[rows, _A_DAMP] = led[:, K.L_E_DAMP]

    def _untap(self, q, qd, t_state) -> None:
        """The solver stops before the step's force calls: fill a row still waiting for its record."""
        if self.tap is not None and self.tap[0] is not None:
            self.tap[0] = None
            self._evaluate_into(self.row - 1, q, qd, t_state)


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
