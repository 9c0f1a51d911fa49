"""The inner loop of the paper's section 6.4: the time-averaged wear speed of one load case on fixed
profiles, F_ΔT(s) = (1/ΔT)∫v_n dt, extended chunk by chunk until it has converged (docs/wear.md).

Each step's dynamics starts from the model's initial state; the irregularity seed of a load case at
step k is derived from the model's seed and k (:func:`step_seed`), so the numbers of a step depend only
on the model, the step index and the profiles.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import os
import time
from dataclasses import dataclass, field

import numpy as np

from railwear.wear import _adapters as adapters
from railwear.wear.batch_means import (CONFIDENCE, batch_standard_error, projected_halfwidth,  # noqa: F401
                                     relative_halfwidth, trapezoid)
from railwear.wear.case_model import case_model
from railwear.wear.worker_warmup import warm_workers

__all__ = ["CaseAverage", "AveragingWarning", "CaseSetup", "case_setup", "average_case", "average_change",
           "average_all", "step_seed", "realisation_seed", "WORKERS_ENV", "batch_standard_error",
           "relative_halfwidth", "projected_halfwidth"]

_SEED_STRIDE = 1_000_003  # prime stride between the seeds of consecutive steps
_SEED_MODULUS = 2**31 - 1
_REALISATION_STRIDE = 7_919  # prime stride between the seeds of a step's realisations (≪ _SEED_STRIDE)
_TIME_ROUND_OFF_S = 1e-12  # summed chunk durations reach a window length to round-off (~1e-16 s per chunk)
_NODE_MATCH_ATOL_M = 1e-12  # the simulation's arc nodes are ours when they agree to round-off (1 pm)


class AveragingWarning(UserWarning):
    """The time average F_ΔT did not converge within max_average_duration_s."""


@dataclass(frozen=True)
class CaseAverage:
    """Time average of one load case on fixed profiles (inner loop of section 6.4).

    line_power : (2, n) q̄(s) [W/m] per physical wheel (left, right) at the profiles' points.
    energy_per_metre : (2,) dissipated energy per metre run per wheel [J/m] (∫q̄ ds / V).
    duration_s : achieved averaging window ΔT [s]; converged: whether the tolerance was met.
    history : (k,) relative change of F_ΔT after each chunk (the first chunk has none: NaN).
    wall_time_s : wall-clock time of the simulations [s].
    elastic_approach_m : (2,) mean normal elastic approach (Hertz penetration) of the loaded primary
        patches per physical wheel [m] (NaN when the result does not carry it).
    deposit_error : |Σ line energy·Δs - patch energy| / patch energy over the averaging window, both
        wheels: the line energy the wear uses against the dynamics' own energy ledger (NaN if absent).
    line_wear : (2, n) w̄(s) [m²/s] per physical wheel: the time average of the local wear law's line
        wear (SimulationResult.line_wear, ∫ḋ dx along the rolling direction per unit profile width), the
        input of the profile step for every law; None when the results carry no line wear.
    wear_law_error : energy law without the severe switch: max|line_wear - (β/ρ)·line_energy| /
        max((β/ρ)·line_energy) over the window (round-off, ~1e-15); NaN for the other laws.
    chunk_line_wear : (k, 2, n) the line wear rate of each chunk [m²/s] (its line wear / its duration), the
        batches of :func:`batch_standard_error`; None when not recorded.
    halfwidth : relative 95 % half-width of F_ΔT from the batch means at the end (norm ``average_norm``),
        NaN with fewer than two chunks.
    projected_halfwidth : the stopping criterion expected at max_average_duration_s from the noise measured
        after the first chunks: rule "confidence", the half-width (∝ 1/sqrt(chunks)); rule "change", the
        chunk-to-chunk change (the running mean's increment (x_k - F_{k-1})/k ∝ 1/chunks); NaN when not
        measured.
    rail_line_wear : (2, m) per physical rail (left, right) the time-averaged rail line wear [m³/m per s]
        (the kernels' rail-side deposit, docs/wear.md "Rail wear"); rail_s (2, m) its rail arc-length
        nodes [m]; None when the results carry none.
    """

    name: str
    share: float
    speed_m_per_s: float
    line_power: np.ndarray
    energy_per_metre: np.ndarray
    duration_s: float
    converged: bool
    history: np.ndarray
    wall_time_s: float
    elastic_approach_m: np.ndarray = field(default_factory=lambda: np.full(2, np.nan))
    deposit_error: float = float("nan")
    line_wear: np.ndarray | None = None
    wear_law_error: float = float("nan")
    chunk_line_wear: np.ndarray | None = None
    halfwidth: float = float("nan")
    projected_halfwidth: float = float("nan")
    wheel_ledger_error: np.ndarray = field(default_factory=lambda: np.full(2, np.nan))  # issue 10 item 5
    rail_line_wear: np.ndarray | None = None
    rail_s: np.ndarray | None = None
    surface_wear: np.ndarray | None = None  # issue 11 surface mode: (2, n, n_τ) (s, τ) wear rate [m³/m per s]


PROJECTION_CHUNKS = 3  # chunks after which the reachable half-width is projected (the "first chunks")


def step_seed(base_seed: int, step: int) -> int:
    """Irregularity seed of a load case at wear step ``step`` (deterministic, derived from the model)."""
    return int((int(base_seed) + _SEED_STRIDE * int(step)) % _SEED_MODULUS)


def realisation_seed(base_seed: int, step: int, realisation: int) -> int:
    """Irregularity seed of realisation ``realisation`` (0, 1, …) of a load case at wear step ``step``: a
    function of the model's seed, the step and the realisation index only (never of the worker).
    Realisation 0 is :func:`step_seed` (the one realisation of ``average_realisations = 1``)."""
    return step_seed(int(base_seed) + _REALISATION_STRIDE * int(realisation), step)


@dataclass(frozen=True)
class CaseSetup:
    """What one load case of a wear step simulates (:func:`case_setup`)."""

    run_case: object  # the load case with the step's irregularity seed (:func:`step_seed`)
    reverse: bool  # the case runs the wheelset backwards: its left wheel is the physical right one
    profiles: tuple  # (left, right) wheel profiles as the running wheelset sees them
    table: object  # the contact table of the case's rails and direction
    rail_kw: dict  # simulate keywords of the case's rails (a [rail] class, or the reversed [track] rails)


def case_setup(model, case, step: int, wheel_profiles, tables) -> CaseSetup:
    """The load case ``case`` of wear step ``step`` as it is simulated, for ``model`` already made the case's
    own (:func:`railwear.wear.case_model.case_model`): its seed, direction, profiles, table and rails. One
    place for :func:`average_case` and the driver's warm-up (railwear.wear.worker_warmup)."""
    base_seed = case.seed if case.seed is not None else model.track.irregularity.seed
    reverse = case.direction == "reverse"
    profiles = (wheel_profiles[1], wheel_profiles[0]) if reverse else tuple(wheel_profiles)
    case_tables, rail_kw = _rail_class_tables(model, case, tables, reverse)  # [rail] classes (rail_evolution.py)
    return CaseSetup(dataclasses.replace(case, seed=step_seed(base_seed, step)), reverse, profiles,
                     case_tables["reverse" if reverse else "forward"], rail_kw)


def average_case(model, case, step: int, wheel_profiles, tables, *, simulate=None) -> CaseAverage:
    """Simulate one load case on fixed profiles until F_ΔT has converged (see the module docstring).

    Stopping rule ``[wear].average_rule``: "change" (the relative change of F_ΔT from one chunk to the
    next below ``average_tolerance``) or "confidence" (the 95 % half-width of F_ΔT from the batch means of
    the chunks, :func:`relative_halfwidth`, below ``average_tolerance``); either between the min and max
    durations. The half-width is measured under both rules; after PROJECTION_CHUNKS chunks the half-width
    reachable at max_average_duration_s is projected (CaseAverage.projected_halfwidth) so that the driver
    can say before the run goes on that the tolerance is out of reach.
    """
    sim = simulate or adapters.simulate
    model = case_model(model, case)  # the case's curve class, load state, wear factor (issue 10)
    spec = model.wear
    base_seed = case.seed if case.seed is not None else model.track.irregularity.seed
    if int(getattr(spec, "average_realisations", 1)) > 1:
        return _average_realisations(model, case, step, wheel_profiles, tables, sim, base_seed)
    setup = case_setup(model, case, step, wheel_profiles, tables)
    run_case, reverse, dyn_profiles, table, rail_kw = (setup.run_case, setup.reverse, setup.profiles, setup.table,
                                                      setup.rail_kw)
    step_tables = tables
    sim = _surface_simulator(sim, tables, reverse)  # issue 11: the step's wheel surfaces (surface mode)
    speed = case.speed_m_per_s if case.speed_m_per_s is not None else model.simulation.speed_m_per_s
    radius = np.stack([model.wheelset.nominal_radius_m + p.z for p in dyn_profiles])
    nodes = np.stack([p.s_nodes for p in dyn_profiles])
    start = time.perf_counter()
    # issue 13: the settling and every chunk continue ONE built system (a stand-in `simulate` is called per
    # chunk with the previous chunk's state instead)
    horizon = spec.settle_duration_s + spec.max_average_duration_s + spec.chunk_duration_s
    # (a stand-in `simulate` is called per chunk; the surface mode's handle carries the surfaces and the track)
    runner = None if simulate is not None else _case_runner(
        model, horizon, step_tables, reverse, load_case=run_case, wheel_profiles=dyn_profiles, table=table, **rail_kw)

    def run(duration, state):
        if runner is not None:
            res = runner.advance(duration)
        else:
            res = sim(model, duration, load_case=run_case, state=state, wheel_profiles=dyn_profiles, table=table,
                      **rail_kw)
        status = getattr(res, "status", 0)
        if status not in (0, "ok", "success", None):
            raise RuntimeError(f"wear step {step}, load case '{case.name}': the simulation failed "
                               f"({getattr(res, 'message', status)})")
        return res

    state = None
    if spec.settle_duration_s > 0.0:
        state = run(spec.settle_duration_s, None).final_state
    energy = np.zeros_like(nodes)
    wear = np.zeros_like(nodes)
    rail_wear, rail_s = None, None
    surf = None  # issue 11: the (s, τ) wear deposit of the chunks [m³/m]
    elapsed = 0.0
    history: list[float] = []
    previous = None
    converged = False
    approach_sum, approach_n = np.zeros(2), np.zeros(2)
    patch_energy, line_total = 0.0, 0.0
    wheel_ledger = np.zeros((2, 2))  # [line energy, ledger energy] per wheel as the dynamics saw them [J]
    chunks: list[np.ndarray] = []  # per-chunk basis rate (line wear, or line energy without wear) [per s]
    chunk_wear: list[np.ndarray] = []
    halfwidth, projected = float("nan"), float("nan")
    max_chunks = max(2, int(math.floor(spec.max_average_duration_s / spec.chunk_duration_s + _TIME_ROUND_OFF_S)))
    rule = getattr(spec, "average_rule", "change")
    while True:
        res = run(spec.chunk_duration_s, state)
        state = res.final_state
        chunk_energy = _on_nodes(res, nodes)
        energy += chunk_energy
        chunk_line = _line_wear_on_nodes(res, nodes, spec, chunk_energy)
        wear += chunk_line
        rail_wear, rail_s = _add_rail_wear(res, rail_wear, rail_s)
        surf = _add_surface(surf, res)
        chunk_wear.append(chunk_line / float(res.duration))
        chunks.append((chunk_line if np.any(chunk_line > 0.0) else chunk_energy) / float(res.duration))
        balance = getattr(res, "energy_balance", None)
        if balance is not None:
            patch_energy += float(balance.dissipated_energy)
            line_total += sum(_dual_sum(chunk_energy[w], nodes[w]) for w in range(2))
        _book_wheel_ledger(res, chunk_energy, nodes, wheel_ledger)  # per-wheel check (issue 10 item 5)
        pen = getattr(res, "penetration", None)
        if pen is not None:
            primary = np.asarray(pen)[:, :, 0]
            loaded = np.asarray(res.normal_force)[:, :, 0] > 0.0
            approach_sum += np.where(loaded, primary, 0.0).sum(axis=0)
            approach_n += loaded.sum(axis=0)
        elapsed += float(res.duration)
        # F_ΔT up to its scale: the wear law's line wear, or the line energy when no wear is booked (a zero
        # coefficient still runs; for the energy law both give the same relative changes)
        basis = wear if np.any(wear > 0.0) else energy
        shape = basis / elapsed / (2.0 * math.pi * radius)
        k = len(chunks)
        if k >= 2:
            se = batch_standard_error(np.stack(chunks)) / (2.0 * math.pi * radius)
            halfwidth = relative_halfwidth(np.mean(np.stack(chunks), axis=0) / (2.0 * math.pi * radius), se, k,
                                           nodes, spec.average_norm)
            if k == PROJECTION_CHUNKS:
                projected = projected_halfwidth(halfwidth, k, max_chunks)
        long_enough = elapsed >= spec.min_average_duration_s - _TIME_ROUND_OFF_S
        if rule == "confidence":
            history.append(halfwidth)
            if long_enough and k >= 2 and halfwidth < spec.average_tolerance:
                converged = True
                break
        elif previous is None:
            history.append(float("nan"))
        else:
            change = average_change(shape, previous, nodes, spec.average_norm)
            history.append(change)
            if k == PROJECTION_CHUNKS:  # the running mean's increment falls as 1/chunks: the change at the max
                projected = change * k / max(max_chunks, k)
            if long_enough and change < spec.average_tolerance:
                converged = True
                break
        if elapsed >= spec.max_average_duration_s - _TIME_ROUND_OFF_S:
            break
        previous = shape
    if runner is not None:
        runner.close()  # (on an exception the handle frees the system when it is collected)
    line_power = energy / elapsed
    line_wear = wear / elapsed
    wear_law_error = _wear_law_error(spec, line_power, line_wear, case)
    approach = np.where(approach_n > 0, approach_sum / np.maximum(approach_n, 1), np.nan)
    batches = np.stack(chunk_wear)
    wheel_error = _wheel_ledger_error(wheel_ledger)
    if reverse:
        wheel_error = wheel_error[::-1].copy()
        batches = batches[:, ::-1].copy()
        line_power = line_power[::-1].copy()
        line_wear = line_wear[::-1].copy()
        nodes = nodes[::-1]
        approach = approach[::-1].copy()
    rail_line = None if rail_wear is None else rail_wear / elapsed
    if reverse and rail_line is not None:  # the running wheelset's left rail is the physical right rail
        rail_line, rail_s = rail_line[::-1].copy(), rail_s[::-1].copy()
    per_metre = np.array([trapezoid(line_power[w], nodes[w]) for w in range(2)]) / speed
    return _with_surface(CaseAverage(case.name, case.share, speed, line_power, per_metre, elapsed, converged,
                       np.array(history), time.perf_counter() - start, approach,
                       abs(line_total - patch_energy) / patch_energy if patch_energy > 0 else float("nan"),
                       line_wear, wear_law_error, batches, halfwidth, projected, wheel_error, rail_line, rail_s),
                         surf, reverse)


def _wear_law_error(spec, line_power: np.ndarray, line_wear: np.ndarray, case=None) -> float:
    """max |line_wear - (β/ρ)·line_power| / max (β/ρ)·line_power: the kernel's local energy law against the
    energy law applied to the averaged line power (exact for the plain energy law; NaN for other laws, and
    for a load ``case`` with a flange wear factor ≠ 1, whose flange patches run with factor·β/ρ)."""
    if not (spec.law == "energy" and spec.severe_power_density_W_per_m2 <= 0.0 and spec.beta_over_rho_m3_per_J > 0):
        return float("nan")
    if case is not None:
        from railwear.dynamics.flange_friction import case_friction  # noqa: PLC0415

        if case_friction(case, 1.0)[2] != 1.0:  # issue 10: the factor is per patch, not in the line power
            return float("nan")
    expected = spec.beta_over_rho_m3_per_J * line_power
    scale = float(np.max(expected))
    return float(np.max(np.abs(line_wear - expected))) / scale if scale > 0.0 else float("nan")


def _book_wheel_ledger(res, chunk_energy: np.ndarray, nodes: np.ndarray, acc: np.ndarray) -> None:
    """Add a chunk's deposited line energy and the ledger's patch energy per wheel to ``acc`` (2, 2) [J]
    (a result without a per-wheel ledger, the single wheelset, books nothing)."""
    from railwear.wear.wheelset_choice import wheel_ledger_energy  # noqa: PLC0415

    ledger = wheel_ledger_energy(res)
    if ledger is None:
        return
    for w in range(2):
        acc[w, 0] += _dual_sum(chunk_energy[w], nodes[w])
        acc[w, 1] += float(ledger[w])


def _wheel_ledger_error(acc: np.ndarray) -> np.ndarray:
    """|deposit - ledger| / ledger per wheel (NaN where nothing was booked)."""
    return np.array([abs(acc[w, 0] - acc[w, 1]) / acc[w, 1] if acc[w, 1] > 0.0 else float("nan")
                     for w in range(2)])


def _rail_class_tables(model, case, tables, reverse: bool):
    """(tables, simulate keywords) of the case's rail class when the model's rails are per class
    (``tables["classes"]``, railwear/wear/rail_evolution.py); the step's tables otherwise."""
    classes = tables.get("classes") if isinstance(tables, dict) else None
    if not classes:  # the [track] rails; in reverse swapped when they differ (adapters.reverse_rails)
        swapped = adapters.reverse_rails(model) if reverse else None
        return tables, ({} if swapped is None else {"rail_profiles": swapped})
    from railwear.wear.rail_spec import rail_class_of

    entry = classes[rail_class_of(model.rail, case.name)]
    rails = tuple(entry["rails"])
    return entry, {"rail_profiles": rails[::-1] if reverse else rails}


def _add_rail_wear(res, total, nodes):
    """Accumulate a chunk's rail line wear [m³/m] (None while the results carry none)."""
    line = getattr(res, "rail_line_wear", None)
    if line is None:
        return total, nodes
    line = np.asarray(line, dtype=float)
    return (line.copy() if total is None else total + line), np.asarray(res.rail_s, dtype=float)


def _average_realisations(model, case, step: int, wheel_profiles, tables, sim, base_seed: int) -> CaseAverage:
    """``[wear].average_realisations`` = R ≥ 2: F_ΔT as the mean over independent track realisations.

    Realisation j (seed :func:`realisation_seed` of the step and j) starts afresh from the model's initial
    state, discards ``settle_duration_s`` (the start transient) and is then averaged over
    ``chunk_duration_s`` in ONE simulation (one system built for the window, no rebuild per chunk). The
    batches of the batch-means SE are the realisations, which are independent (unlike consecutive chunks
    of one realisation, whose SE is a lower bound). Rule "change": exactly R realisations; rule
    "confidence": at least R, more until the 95 % half-width is below ``average_tolerance`` or the averaged
    time reaches ``max_average_duration_s``. Under common random numbers (the corrector) realisation j of
    both evaluations is the same track, so the paired SE pairs them.
    """
    spec = model.wear
    setup = case_setup(model, case, step, wheel_profiles, tables)  # its seed is realisation 0's (step_seed)
    reverse, dyn_profiles, table, rail_kw = setup.reverse, setup.profiles, setup.table, setup.rail_kw
    step_tables, own_dynamics = tables, sim is adapters.simulate
    sim = _surface_simulator(sim, tables, reverse)  # issue 11: the step's wheel surfaces (surface mode)
    speed = case.speed_m_per_s if case.speed_m_per_s is not None else model.simulation.speed_m_per_s
    radius = np.stack([model.wheelset.nominal_radius_m + p.z for p in dyn_profiles])
    nodes = np.stack([p.s_nodes for p in dyn_profiles])
    rail_wear, rail_s = None, None
    surf = None  # issue 11: the (s, τ) wear deposit of the realisations [m³/m]
    wheel_ledger = np.zeros((2, 2))  # [line energy, ledger energy] per wheel (issue 10 item 5)
    circumference = 2.0 * math.pi * radius
    start = time.perf_counter()
    n_min = int(spec.average_realisations)
    n_max = max(n_min, int(math.floor(spec.max_average_duration_s / spec.chunk_duration_s + _TIME_ROUND_OFF_S)))
    rule = getattr(spec, "average_rule", "change")

    def run(duration, state, seed, runner=None):
        res = runner.advance(duration) if runner is not None else sim(
            model, duration, load_case=dataclasses.replace(case, seed=seed), state=state,
            wheel_profiles=dyn_profiles, table=table, **rail_kw)
        status = getattr(res, "status", 0)
        if status not in (0, "ok", "success", None):
            raise RuntimeError(f"wear step {step}, load case '{case.name}': the simulation failed "
                               f"({getattr(res, 'message', status)})")
        return res

    energy, wear = np.zeros_like(nodes), np.zeros_like(nodes)
    elapsed, patch_energy, line_total = 0.0, 0.0, 0.0
    approach_sum, approach_n = np.zeros(2), np.zeros(2)
    batches: list[np.ndarray] = []  # per-realisation line-wear rate [m²/s] (line energy rate without wear)
    chunk_wear: list[np.ndarray] = []
    history: list[float] = []
    halfwidth, projected, converged = float("nan"), float("nan"), False
    while True:
        seed = realisation_seed(base_seed, step, len(batches))
        runner = _case_runner(model, spec.settle_duration_s + spec.chunk_duration_s, step_tables, reverse,  # issue
                              load_case=dataclasses.replace(case, seed=seed),  # 13: one build for both runs
                              wheel_profiles=dyn_profiles, table=table, **rail_kw) if own_dynamics else None
        state = run(spec.settle_duration_s, None, seed, runner).final_state if spec.settle_duration_s > 0.0 else None
        res = run(spec.chunk_duration_s, state, seed, runner)
        if runner is not None:
            runner.close()
        chunk_energy = _on_nodes(res, nodes)
        chunk_line = _line_wear_on_nodes(res, nodes, spec, chunk_energy)
        energy += chunk_energy
        wear += chunk_line
        rail_wear, rail_s = _add_rail_wear(res, rail_wear, rail_s)
        surf = _add_surface(surf, res)
        _book_wheel_ledger(res, chunk_energy, nodes, wheel_ledger)
        duration = float(res.duration)
        elapsed += duration
        chunk_wear.append(chunk_line / duration)
        batches.append((chunk_line if np.any(chunk_line > 0.0) else chunk_energy) / duration)
        balance = getattr(res, "energy_balance", None)
        if balance is not None:
            patch_energy += float(balance.dissipated_energy)
            line_total += sum(_dual_sum(chunk_energy[w], nodes[w]) for w in range(2))
        pen = getattr(res, "penetration", None)
        if pen is not None:
            loaded = np.asarray(res.normal_force)[:, :, 0] > 0.0
            approach_sum += np.where(loaded, np.asarray(pen)[:, :, 0], 0.0).sum(axis=0)
            approach_n += loaded.sum(axis=0)
        k = len(batches)
        if k >= 2:
            stack = np.stack(batches)
            halfwidth = relative_halfwidth(np.mean(stack, axis=0) / circumference,
                                           batch_standard_error(stack) / circumference, k, nodes, spec.average_norm)
            if k == max(PROJECTION_CHUNKS, n_min) and n_max > k:
                projected = projected_halfwidth(halfwidth, k, n_max)
        history.append(halfwidth)
        if k < n_min:
            continue
        if rule != "confidence":
            converged = True  # R realisations are the rule; the half-width is reported
            break
        if halfwidth < spec.average_tolerance or k >= n_max:
            converged = halfwidth < spec.average_tolerance
            break
    line_power, line_wear = energy / elapsed, wear / elapsed
    wear_law_error = _wear_law_error(spec, line_power, line_wear, case)
    approach = np.where(approach_n > 0, approach_sum / np.maximum(approach_n, 1), np.nan)
    stacked = np.stack(chunk_wear)
    wheel_error = _wheel_ledger_error(wheel_ledger)
    rail_line = None if rail_wear is None else rail_wear / elapsed
    if reverse:
        stacked, line_power, line_wear = stacked[:, ::-1].copy(), line_power[::-1].copy(), line_wear[::-1].copy()
        nodes, approach, wheel_error = nodes[::-1], approach[::-1].copy(), wheel_error[::-1].copy()
        if rail_line is not None:  # the running wheelset's left rail is the physical right rail
            rail_line, rail_s = rail_line[::-1].copy(), rail_s[::-1].copy()
    per_metre = np.array([trapezoid(line_power[w], nodes[w]) for w in range(2)]) / speed
    return _with_surface(CaseAverage(case.name, case.share, speed, line_power, per_metre, elapsed, converged,
                       np.array(history), time.perf_counter() - start, approach,
                       abs(line_total - patch_energy) / patch_energy if patch_energy > 0 else float("nan"),
                       line_wear, wear_law_error, stacked, halfwidth, projected, wheel_error, rail_line, rail_s),
                         surf, reverse)


def _case_runner(model, horizon_s, tables, reverse: bool, **kw):
    """The handle that continues one built system over a case's settling and chunks (issue 13): in surface
    mode (issue 11) with the step's wheel surfaces and ``[roundness.track]``
    (railwear.roundness.wear_mode.case_runner), else railwear.wear._adapters.case_simulation."""
    if isinstance(tables, dict) and tables.get("surfaces") is not None:
        from railwear.roundness.wear_mode import case_runner  # noqa: PLC0415

        return case_runner(model, horizon_s, tables, reverse, **kw)
    return adapters.case_simulation(model, horizon_s, **kw)


def _surface_simulator(sim, tables, reverse: bool):
    """Issue 11 surface mode: ``sim`` with the step's wheel surfaces (railwear.roundness.wear_mode)."""
    if not (isinstance(tables, dict) and tables.get("surfaces") is not None):
        return sim
    from railwear.roundness.wear_mode import case_simulator  # noqa: PLC0415

    return case_simulator(sim, tables, reverse)


def _add_surface(total, res):
    """Issue 11: accumulate a chunk's (s, τ) wear deposit (None while the results carry none)."""
    if getattr(res, "surface_wear", None) is None:
        return total
    from railwear.roundness.wear_mode import add_chunk  # noqa: PLC0415

    return add_chunk(total, res)


def _with_surface(average: CaseAverage, total, reverse: bool) -> CaseAverage:
    """Issue 11: the case's averaged (s, τ) wear rate per physical wheel (unchanged without a deposit)."""
    if total is None:
        return average
    from railwear.roundness.wear_mode import case_rate  # noqa: PLC0415

    return dataclasses.replace(average, surface_wear=case_rate(total, average.duration_s, reverse))


def average_change(current: np.ndarray, previous: np.ndarray, nodes: np.ndarray, norm: str = "l1") -> float:
    """Relative change of the averaged wear speed between two chunks, the larger over the two wheels.

    "l1": ∫|F_k - F_{k-1}| ds / ∫|F_k| ds; "max": max|F_k - F_{k-1}| / max|F_k|. Zero where F_k = 0.
    """
    out = 0.0
    for w in range(current.shape[0]):
        if norm == "max":
            scale = float(np.max(np.abs(current[w])))
            diff = float(np.max(np.abs(current[w] - previous[w])))
        else:
            scale = trapezoid(np.abs(current[w]), nodes[w])
            diff = trapezoid(np.abs(current[w] - previous[w]), nodes[w])
        if scale > 0.0:
            out = max(out, diff / scale)
    return out


def _dual_sum(values: np.ndarray, s: np.ndarray) -> float:
    """Σ values·Δs with the nodes' dual lengths (the dynamics' deposit rule; equals the trapezoid rule)."""
    return trapezoid(values, s)


def _on_nodes(res, nodes: np.ndarray) -> np.ndarray:
    """The result's line energy [J/m] on our profile nodes (interpolated only if the dynamics used others)."""
    e = np.asarray(res.line_energy, dtype=float)
    s = np.asarray(res.profile_s, dtype=float)
    if e.shape == nodes.shape and np.allclose(s, nodes, rtol=0.0, atol=_NODE_MATCH_ATOL_M):
        return e
    return np.stack([np.interp(nodes[w], s[w], e[w], left=0.0, right=0.0) for w in range(2)])


def _line_wear_on_nodes(res, nodes: np.ndarray, spec, chunk_energy: np.ndarray) -> np.ndarray:
    """The result's line wear [m³/m] on our nodes. A result without it (a stand-in of the dynamics) is
    accepted for the plain energy law only: (β/ρ)·line energy."""
    w = getattr(res, "line_wear", None)
    if w is None:
        if spec.law != "energy" or spec.severe_power_density_W_per_m2 > 0.0:
            raise ValueError(f"[wear].law = {spec.law!r} needs SimulationResult.line_wear (the local wear law "
                             "evaluated in the dynamics kernel); this simulation result has none")
        return spec.beta_over_rho_m3_per_J * chunk_energy
    w = np.asarray(w, dtype=float)
    s = np.asarray(res.profile_s, dtype=float)
    if w.shape == nodes.shape and np.allclose(s, nodes, rtol=0.0, atol=_NODE_MATCH_ATOL_M):
        return w
    return np.stack([np.interp(nodes[k], s[k], w[k], left=0.0, right=0.0) for k in range(2)])


WORKERS_ENV = "RAILWEAR_WORKERS"  # "0": simulate in this process; a number: at most that many processes


def _workers(n_cases: int) -> int:
    """Worker processes for the load cases of a step (0 = in-process). Default: min(2, n_cases, cores)."""
    text = os.environ.get(WORKERS_ENV, "auto").strip().lower()
    if text in ("", "auto"):
        return max(1, min(2, n_cases, os.cpu_count() or 1))
    try:
        value = int(text)
    except ValueError:
        raise ValueError(f"environment variable {WORKERS_ENV} must be 'auto' or an integer, got {text!r}") from None
    return max(0, min(value, n_cases))


def average_all(model, step: int, profiles, tables, *, executor=None) -> list[CaseAverage]:
    """The inner loop of every load case of one wear step, on an executor (railwear.sweep.executors).

    ``executor``: where the cases run; None takes the one set by
    :func:`railwear.sweep.load_case_executor` (e.g. a :class:`~railwear.sweep.DaskExecutor`, which spreads
    a collective of many curve classes, directions and friction states over a cluster), else the Dask
    cluster at the address in the environment variable ``RAILWEAR_SCHEDULER``, and without either the
    default: each case in a forked worker process that ends after the case (``maxtasksperchild=1``),
    on up to two cores, so that whatever the simulation keeps in memory is returned to the system when
    the worker exits and the driver's memory does not grow with the number of simulated time steps (before
    the first fork this process runs the first case for a few steps, so that every worker inherits the
    loaded kernels: railwear.wear.worker_warmup). ``RAILWEAR_WORKERS=0`` runs them in this process. The
    numbers are the same on every executor: each case is deterministic (its seed comes from the model, the
    case and the step) and the results come back in the order of the model's load cases."""
    from railwear.sweep.executors import current_load_case_executor

    cases = list(model.load_cases)
    chosen = executor if executor is not None else current_load_case_executor()
    if chosen is None:
        warm = functools.partial(warm_workers, model, step, profiles, tables)  # before the fork: worker_warmup
        chosen = _default_executor(len(cases), preload=warm)
    return chosen.map(_case_task, cases, shared=(model, step, profiles, tables))


def _case_task(shared, case) -> CaseAverage:
    """One load case as an executor task (module level: pickled by reference)."""
    model, step, profiles, tables = shared
    return average_case(model, case, step, profiles, tables)


def _default_executor(n_cases: int, preload=None):
    """The fork pool of :func:`_workers` processes, or this process (``RAILWEAR_WORKERS=0``, no fork).
    ``preload`` runs in this process before the pool forks (default: import the dynamics; the wear step's
    is :func:`railwear.wear.worker_warmup.warm_workers`, which also loads the kernels once)."""
    from railwear.sweep.executors import ForkPoolExecutor, InProcessExecutor

    workers = _workers(n_cases)
    if workers == 0 or not ForkPoolExecutor.available():
        return InProcessExecutor()
    return ForkPoolExecutor(workers, preload=preload or adapters.preload_dynamics)
