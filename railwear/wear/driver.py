"""The wear driver: the outer loop of the paper's section 6.4, with a results folder that never loses work.

Per wear step k (profiles P_k of both wheels):

1. contact table of P_k (railwear.geometry), built once per step (it also gives the previous row's
   conicity) and shared by every load case; the "reverse" cases' table of the swapped wheelset is the
   mirror of it when the two rails are identical (built otherwise);
2. for every load case i: settle the wheelset for ``settle_duration_s`` (discarded), then simulate chunks
   of ``chunk_duration_s`` and accumulate the line energy E(s) and the line wear L(s) of the local wear
   law (``[wear].law``, evaluated per FASTSIM cell in the dynamics); F_ΔT(s) = -L(s)/(ΔT·2π r(s)) (for
   the energy law L = (β/ρ)·E: -(β/ρ)·q̄(s)/(2π r(s)), docs/conventions.md, "Wear"). ΔT is extended until
   F_ΔT changes by less than ``average_tolerance`` from one chunk to the next (relative, in the L1
   or max norm over the profile, ``average_norm``), at least ``min_average_duration_s`` and at most ``max_average_duration_s``;
   the achieved ΔT and the history of the changes are stored. Direction "reverse": the wheelset runs
   the other way round, so the left wheel runs on the right rail: the dynamics gets the profiles swapped
   and the wear is mapped back to the physical wheels;
3. the load cases are combined per metre of running: w(s) = Σ_i share_i·F_i(s)/V_i [m/m];
4. the step mileage D = min(max_depth_per_step_m / max|w|, max_step_distance_km, stability limit,
   step_growth_factor·D_{k-1}, remaining mileage); stability limit (the paper warns that too large
   steps oscillate): no step removes more than ``stability_depth_fraction`` × the mean elastic approach
   of the loaded patches, since a spot worn deeper than that leaves contact in the next step
   (:func:`choose_step_distance`);
5. each wheel profile advances with railwear.evolution.evolve_graph in normal-offset coordinates
   (:mod:`railwear.wear.profile_update`), F frozen over the step;
6. conservation: the removed area per wheel is checked against D·Σ_i share_i·∫w̄_i/(2πr) ds/V_i, w̄_i
   the averaged line wear (energy law: (β/ρ)·q̄_i, the dissipated energy spread over the circumference);
   a ConservationWarning is issued when the relative difference exceeds ``conservation_tolerance``, or
   when the energy law's line wear differs from (β/ρ)·line energy by more than round-off;
7. the step's files are written atomically; the summary row last.

Items 3–6 are the step function :func:`railwear.wear.step.wear_step` (profiles and model in, step result
out), shared by ``[wear].step_scheme`` "explicit" (the above, default) and the predictor–corrector schemes
"heun" / "trapezoidal" with their error control (docs/wear.md, "The outer loop"); this module composes it
with the results folder.

``[wear].wear_wheelset = "all"`` (every wheelset of a vehicle its own profile pair) runs the same loop
for NW pairs in :func:`railwear.wear.all_wheelsets.run_all` (docs/wear.md, "Every wheelset wears").

Determinism: each step's dynamics starts from the model's initial state; the irregularity seed of load
case i at step k is derived from the model (its seed) and k, so a resumed run repeats the same numbers.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from railwear._threads import single_threaded_blas
from railwear.wear import _adapters as adapters
from railwear.wear import all_wheelsets
from railwear.wear import folder
from railwear.wear import results as io
from railwear.wear.averaging import (
    AveragingWarning,
    CaseAverage,
    average_all,
    average_case,
    average_change,
    step_seed,
    trapezoid,
)
from railwear.wear import rail_evolution as rail_evo
from railwear.wear import surface_state as surface
from railwear.wear.coefficients import band_columns
from railwear.wear import wheel_metrics
from railwear.wear.step import (
    ConservationWarning,
    check_outer_loop,
    choose_step_distance,
    combine_cases,
    rate_change,
    rate_from_cases,
    warn_averaging,
    wear_step,
)

__all__ = ["predict", "WearHistory", "CaseAverage", "ConservationWarning", "AveragingWarning", "SlowProgressWarning",
           "average_case", "average_change", "combine_cases", "choose_step_distance", "step_seed"]

KM = 1000.0
TARGET_REACHED_RTOL = 1e-12  # the summed step mileages reach the target to round-off (~1e-16 per step)
_SIDES = ("left", "right")


@dataclass
class WearHistory:
    """What :func:`predict` returns: the summary rows and the profiles of every step."""

    out_dir: Path
    rows: list = field(default_factory=list)
    profiles: list = field(default_factory=list)  # [(left, right) Profile] per step, step 0 = new
    resumed_from: int | None = None
    # [wear].wear_wheelset = "all": [[(left, right)] × NW, leading first] per step (``profiles`` holds the
    # leading pair); empty for the other choices (railwear/wear/all_wheelsets.py)
    wheelset_profiles: list = field(default_factory=list)

    @property
    def distance_km(self) -> np.ndarray:
        return np.array([r["distance_km"] for r in self.rows])

    def column(self, name: str) -> np.ndarray:
        """One summary column as an array."""
        return np.array([r[name] for r in self.rows], dtype=float)


# --- the driver ----------------------------------------------------------------------------------------

def _tables(model, profiles, need_reverse: bool, forward=None):
    """The step's contact tables: "forward" (the wheelset as it is; every load case of that direction
    shares it, speed/friction/seed do not enter the geometry) and "reverse" (the swapped wheelset, the
    mirror of the forward table on a symmetric track, :func:`railwear.wear._adapters.reverse_table`).
    ``forward``: the table of ``profiles`` when it is already built."""
    if forward is None:
        forward = adapters.build_table(model, profiles)
    reverse = adapters.reverse_table(model, profiles, forward) if need_reverse else None
    return {"forward": forward, "reverse": reverse}


def predict(model, out_dir, resume: bool = False, progress: Callable[[dict], None] | None = None, *,
            overwrite: bool = False, repair: bool = False) -> WearHistory:
    """Predict the wear of the model's wheel profiles up to ``model.wear.target_distance_km``.

    Parameters
    ----------
    model : railwear.model.Model
        The model (``railwear.load_model``). Every ``[wear].law`` ("energy" with its optional severe
        switch, "usfd", "archard") is evaluated per FASTSIM cell in the wheelset simulation, whose
        ``line_wear`` drives the profile step.
    out_dir : str or Path
        Results folder (created). The rules of ``railwear run`` (:mod:`railwear.wear.folder`): a folder
        that already holds results is refused unless ``resume`` or ``overwrite``; a second run into the
        same folder at the same time is refused (lock); only railwear's own files are ever replaced.
    resume : bool
        Continue from the last finished step in ``out_dir`` (the model must be the same: same hash; the
        folder must pass the consistency check of :func:`railwear.wear.folder.check_resume`).
    progress : callable, optional
        Called with a dict (step, distance_km, target_km, step_distance_km) after setup and each step.
    overwrite : bool
        Replace the results in ``out_dir`` (railwear's own files only).
    repair : bool
        With ``resume``: first rebuild summary.csv, profiles/ and manifest.json from the step arrays.

    Returns
    -------
    WearHistory
    """
    if not all(hasattr(model, key) for key in ("wear", "wheelset", "load_cases")):
        raise ValueError(f"model: expected a railwear.model.Model (railwear.load_model), got {type(model).__name__}")
    if progress is not None and not callable(progress):
        raise ValueError(f"progress: expected a callable or None, got {type(progress).__name__}")
    for name, flag in (("resume", resume), ("overwrite", overwrite), ("repair", repair)):
        if not isinstance(flag, (bool, np.bool_)):
            raise ValueError(f"{name}: expected True or False, got {flag!r}")
    check_outer_loop(model.wear)  # before the folder is touched: a model changed with dataclasses.replace
    all_wheelsets.check_all_model(model)  # [wear].wear_wheelset = "all": what it is not combined with
    from railwear.wear.line_preflight import check_line  # the reduced model and the single wheelset's speed

    check_line(model)  # on the design line (also on reading the model file; here for a model changed in Python)
    if _surface_mode(model) is not None:  # issue 11: [roundness] mode = "surface" (single wheelset, explicit)
        _surface_mode(model).check_surface_model(model)
    with folder.open_results(out_dir, model, resume=resume, overwrite=overwrite, repair_folder=repair) as run, \
            single_threaded_blas():  # no idle BLAS threads spinning on the workers' cores (issue 13)
        return _predict(model, run, progress)


def _predict(model, run: folder.ResultsFolder, progress) -> WearHistory:
    """The wear loop, in an open results folder (lock held)."""
    spec = model.wear
    out = run.out
    target_m = spec.target_distance_km * KM
    history = WearHistory(out_dir=out)
    if all_wheelsets.is_all(model):  # every wheelset its own pair of profiles (issue 10 item 5)
        return all_wheelsets.run_all(model, run, progress, history)
    data = {}  # the last finished step's arrays on resume (surface state, step proposal)
    if run.state is not None:
        resumed = run.state
        last, rows = resumed.last, resumed.rows
        profiles = resumed.profiles[-1]
        distance, prev_rate, prev_step = resumed.distance_m, resumed.previous_rate, resumed.previous_step_m
        history.resumed_from = last
        history.rows = rows
        history.profiles.extend(resumed.profiles)
        data = io.read_step_arrays(out, last)
        rails = rail_evo.rails_at_start(model, data)  # [rail] evolving/measured: the rails of that step
        rmode = _surface_mode(model)  # issue 11: the wheel surfaces of that step
        surfaces = None if rmode is None else rmode.surfaces_from_arrays(data, profiles)
    else:
        profiles = adapters.initial_wheel_profiles(model)
        distance, prev_rate, prev_step, last = 0.0, None, None, 0
        if getattr(model, "collective", None) is not None:  # the classes and shares of [collective] (issue 10)
            from railwear.wear.collective import write_collective

            write_collective(out, model.collective)
        rails = rail_evo.rails_at_start(model)  # None: the [track] rails, fixed
        t0 = time.perf_counter()
        tables = _tables(model, profiles, False)
        row = {"step": 0, "distance_km": 0.0, "step_distance_km": 0.0,
               "beta_over_rho_m3_per_J": spec.beta_over_rho_m3_per_J, "table_time_s": time.perf_counter() - t0}
        for key in ("removed_area", "removed_volume", "dissipated_energy"):
            for side in _SIDES:
                row[f"{key}_{side}_{dict(removed_area='m2', removed_volume='m3', dissipated_energy='J')[key]}"] = 0.0
        row.update(adapters.geometry_metrics(tables["forward"], profiles))
        row.update(band_columns(spec, 0.0))
        rail_row, rail0 = rail_evo.start_output(rails)
        row.update(rail_row)
        row.update(rail_evo.rail_conicity_columns(model, profiles, rails)[0])  # on each class's rails
        rmode = _surface_mode(model)  # issue 11: the seeded wheel surfaces of the new profiles
        surfaces = None if rmode is None else rmode.initial_surfaces(model, profiles)
        if surfaces is not None:
            row.update(rmode.summary_columns(model, surfaces))
            rail0 = {**rail0, **rmode.surface_arrays(model, surfaces)}
        run.write_step(0, {**{f"points_{s}": p.points for s, p in zip(_SIDES, profiles)},
                           "conicity_amplitude_m": wheel_metrics.CONICITY_AMPLITUDES_M,
                           "conicity_curve": wheel_metrics.conicity_curve(tables["forward"]),
                           **{f"name_{s}": np.array(p.name) for s, p in zip(_SIDES, profiles)},
                           "distance_m": distance, "step_distance_m": 0.0, "rate": np.zeros((0,)), **rail0},
                       row, profiles, 0.0)
        rows = [row]
        history.rows = rows
        history.profiles.append(profiles)
        run.write_summary(rows, 0, False)
    need_reverse = any(c.direction == "reverse" for c in model.load_cases)
    step = last
    # the table of the current profiles, built for the previous row's metrics (step 0: the setup's)
    cached_forward = None if history.resumed_from is not None else tables["forward"]
    class_forward = None  # {class: forward table on its current rails} from the step before
    proposal, state = None, None  # the step controller's proposal [m]; the surface state σ (None: off)
    if surface.state_enabled(spec):
        state = surface.resumed_state(data.get("surface_state"), last, (2, len(profiles[0].s_nodes)),
                                      spec.surface_state_initial)
    if history.resumed_from is not None and "step_proposal_m" in data and np.isfinite(data["step_proposal_m"]):
        proposal = float(data["step_proposal_m"])
    while distance < target_m * (1.0 - TARGET_REACHED_RTOL):
        step += 1
        t0 = time.perf_counter()
        # with [rail] classes every case runs on its class's tables: the [track] rails need no reverse table
        track_reverse = need_reverse and rails is None
        tables = _tables(model, profiles, track_reverse, forward=cached_forward)
        if rails is not None:  # each rail class's tables on its own rails (railwear/wear/rail_evolution.py)
            tables["classes"] = rail_evo.class_tables(model, profiles, rails, need_reverse, forward=class_forward)
        if surfaces is not None:  # issue 11: every case runs with the wheel surfaces on [roundness.track]
            tables["surfaces"] = (*surfaces, rmode.surface_spec(model).track)
        t_table = time.perf_counter() - t0
        t0 = time.perf_counter()
        cases = average_all(model, step, profiles, tables)
        t_sim = time.perf_counter() - t0  # wall time of the step's simulations (cases may run in parallel)
        warn_averaging(step, spec, cases)
        wheel_metrics.check_wheel_ledger(step, spec, cases, ConservationWarning)  # per wheel (issue 10)

        def evaluate(profs, realisation):  # the corrector's simulations: every load case on profiles profs
            t_a = time.perf_counter()
            tabs = _tables(model, profs, track_reverse)
            if rails is not None:
                tabs["classes"] = rail_evo.class_tables(model, profs, rails, need_reverse)
            t_b = time.perf_counter()
            found = average_all(model, realisation, profs, tabs)
            t_c = time.perf_counter()
            warn_averaging(step, spec, found)
            return rate_from_cases(model, step, profs, found, t_sim=t_c - t_b, t_table=t_b - t_a)

        base = rate_from_cases(model, step, profiles, cases, t_sim=t_sim, t_table=t_table)
        store = {}  # issue 11: the surface step's new surfaces and applied (s, τ) rate
        result = wear_step(model, step, profiles, evaluate, remaining_m=target_m - distance,
                           previous_step_m=prev_step, previous_rate=prev_rate, proposal_m=proposal,
                           state=state, base=base,
                           advance=None if surfaces is None else rmode.surface_advance(model, surfaces, cases, store))
        updates, d_step, reason = result.updates, result.distance_m, result.limit
        rate, change, energy = result.rate, result.change, result.energy
        expected_area, errors = result.expected_area, result.conservation_errors
        approach, approach_min = base.approach, base.approach_min
        radius = base.radius
        nodes = np.stack([p.s_nodes for p in profiles])
        profiles = result.profiles
        if step == (history.resumed_from or 0) + 1:
            _warn_slow_progress(spec, step, reason, d_step, target_m - distance)
        distance += d_step
        row = step_columns(step, distance, d_step, spec, cases, result, change, reason, approach_min, cases)
        for w, side in enumerate(_SIDES):
            row[f"removed_area_{side}_m2"] = updates[w].removed_area
            row[f"removed_volume_{side}_m3"] = updates[w].removed_volume
            row[f"dissipated_energy_{side}_J"] = float(energy[w])
            row[f"max_depth_{side}_mm"] = float(np.max(updates[w].depth)) / 1e-3
            row[f"conservation_error_{side}"] = errors[w]
        # the rails advance by the step's traffic with the base evaluation's rail wear (fixed rails: nothing)
        rails, rail_row, rail_arrays = rail_evo.step_rails(model, rails, result.base.cases, d_step, step)
        row.update(rail_row)
        t0 = time.perf_counter()
        next_tables = _tables(model, profiles, False)
        rail_conicity, class_forward = rail_evo.rail_conicity_columns(model, profiles, rails)
        row["table_time_s"] += time.perf_counter() - t0
        row.update(adapters.geometry_metrics(next_tables["forward"], profiles))
        row.update(rail_conicity)  # the conicity on each class's current rails (evolving/measured)
        arrays = {
            **{f"points_{s}": p.points for s, p in zip(_SIDES, profiles)},
            **{f"name_{s}": np.array(p.name) for s, p in zip(_SIDES, profiles)},
            "distance_m": distance, "step_distance_m": d_step, "step_limit": np.array(reason),
            "elastic_approach_m": approach,
            "rate": rate, "s_nodes": nodes, "radius": radius,
            "depth": np.stack([u.depth for u in updates]),
            "case_names": np.array([c.name for c in cases]), "case_shares": np.array([c.share for c in cases]),
            "case_speeds": np.array([c.speed_m_per_s for c in cases]),
            "case_line_power": np.stack([c.line_power for c in cases]),
            "case_line_wear": np.stack([c.line_wear if c.line_wear is not None
                                        else spec.beta_over_rho_m3_per_J * c.line_power for c in cases]),
            "case_wear_law_error": np.array([c.wear_law_error for c in cases]),
            "case_duration_s": np.array([c.duration_s for c in cases]),
            "case_wall_time_s": np.array([c.wall_time_s for c in cases]),
            "case_converged": np.array([c.converged for c in cases]),
            "case_history": _pad([c.history for c in cases]),
            "chunk_duration_s": spec.chunk_duration_s,
            "removed_area": np.array([u.removed_area for u in updates]), "expected_area": expected_area,
            "dissipated_energy": energy,
            "rate_standard_error": result.rate_standard_error if result.rate_standard_error is not None
            else np.zeros((0,)),
            "case_halfwidth": np.array([c.halfwidth for c in cases]),
            "step_proposal_m": result.proposal_m if result.proposal_m is not None else float("nan"),
            "noise_band_quantile": result.noise_band_quantile,
            "surface_state": result.state if result.state is not None else np.zeros((0,)),
            "case_wheel_ledger_error": np.array([c.wheel_ledger_error for c in cases]),
            "conicity_amplitude_m": wheel_metrics.CONICITY_AMPLITUDES_M,
            "conicity_curve": wheel_metrics.conicity_curve(next_tables["forward"]),
            **rail_arrays,
        }
        if surfaces is not None:  # issue 11: the worn surfaces, their summary columns and arrays
            surfaces = store["surfaces"]
            row.update(rmode.summary_columns(model, surfaces))
            arrays.update(rmode.surface_arrays(model, surfaces, store["rate"]))
        run.write_step(step, arrays, row, profiles, distance / KM)
        rows.append(row)
        history.profiles.append(profiles)
        done = distance >= target_m * (1.0 - TARGET_REACHED_RTOL)
        run.write_summary(rows, step, done)
        prev_rate, prev_step, proposal, state = rate, d_step, result.proposal_m, result.state
        cached_forward = next_tables["forward"]
        if progress is not None:
            progress({"step": step, "distance_km": distance / KM, "target_km": spec.target_distance_km,
                      "step_distance_km": d_step / KM})
    if rows and not (io.read_manifest(out) or {}).get("finished"):
        run.write_manifest(step, True)
    history.rows = rows
    return history


def _surface_mode(model):
    """Issue 11: the module railwear.roundness.wear_mode when ``[roundness] mode = "surface"``, else None."""
    if getattr(getattr(model, "roundness", None), "mode", None) != "surface":
        return None
    from railwear.roundness import wear_mode  # noqa: PLC0415

    return wear_mode


def step_columns(step: int, distance: float, d_step: float, spec, cases, result, change: float, reason: str,
                 approach_min: float, ledger) -> dict:
    """The summary.csv columns of a step that do not depend on the wheels' profiles (distances [m] in,
    km and mm out): shared by the one-pair loop and the every-wheelset loop (all_wheelsets.py). ``cases``:
    the step's CaseAverages; ``ledger``: what wheel_metrics.ledger_columns reads (the cases of the wheelset
    whose per-wheel ledger fills the unsuffixed columns)."""
    return {"step": step, "distance_km": distance / KM, "step_distance_km": d_step / KM,
            "beta_over_rho_m3_per_J": spec.beta_over_rho_m3_per_J,
            "averaging_duration_max_s": max(c.duration_s for c in cases),
            "averaging_converged": int(all(c.converged for c in cases)),
            "wear_rate_change": change, "step_limit": reason,
            "elastic_approach_min_mm": approach_min / 1e-3,
            "line_energy_error": max((c.deposit_error for c in cases), default=float("nan")),
            "simulation_time_s": result.time_simulation_s, "table_time_s": result.time_table_s,
            "update_time_s": result.time_update_s,
            "averaging_halfwidth": result.halfwidth, "simulations": result.evaluations,
            "rejected_steps": result.rejected, "error_estimate_mm": result.error_estimate_m / 1e-3,
            "error_raw_mm": result.error_raw_m / 1e-3, "error_noise_mm": result.error_noise_m / 1e-3,
            "error_band_quantile": result.error_band_quantile,
            "depth_standard_error_mm": _depth_se(result) / 1e-3, **band_columns(spec, distance / KM),
            **wheel_metrics.ledger_columns(ledger)}


def _depth_se(result) -> float:
    """The step's depth uncertainty: D·max SE of the applied rate [m] (NaN when not measured)."""
    se = result.rate_standard_error
    if se is None or not np.any(np.isfinite(se)):
        return float("nan")
    return result.distance_m * float(np.nanmax(se))


class SlowProgressWarning(UserWarning):
    """The step control lets the run advance so little per step that it would need very many steps."""


MAX_PROJECTED_STEPS = 1000  # more wear steps than this to the target: warn (the bundled models need < 50)


def _warn_slow_progress(spec, step: int, reason: str, d_step: float, remaining_m: float) -> None:
    """Warn, naming the key, when the first step's mileage projects to more than MAX_PROJECTED_STEPS steps
    (e.g. ``max_depth_per_step_m = 1e-12``: each step then covers millimetres of running)."""
    if d_step <= 0.0 or remaining_m / d_step <= MAX_PROJECTED_STEPS:
        return
    key = {"depth": "[wear].max_depth_per_step_m", "max_step": "[wear].max_step_distance_km",
           "stability": "[wear].stability_depth_fraction"}.get(reason, f"the step limit '{reason}'")
    value = {"depth": f" = {spec.max_depth_per_step_m:g} m", "max_step": f" = {spec.max_step_distance_km:g} km",
             "stability": f" = {spec.stability_depth_fraction:g}"}.get(reason, "")
    warnings.warn(f"wear step {step}: {key}{value} limits the step to {d_step / KM:.3g} km, so the remaining "
                  f"{remaining_m / KM:,.4g} km need about {remaining_m / d_step:.3g} steps (more than "
                  f"{MAX_PROJECTED_STEPS}); the step control grows later steps by at most "
                  f"step_growth_factor = {spec.step_growth_factor:g} each", SlowProgressWarning, stacklevel=3)


def _pad(arrays: list[np.ndarray]) -> np.ndarray:
    n = max((a.size for a in arrays), default=0)
    out = np.full((len(arrays), n), np.nan)
    for i, a in enumerate(arrays):
        out[i, : a.size] = a
    return out
