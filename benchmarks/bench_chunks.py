"""Benchmark: one load case's chunks on one built system against a build per chunk (issue 13).

The wear driver runs a load case as chunks (the settling, then ``chunk_duration_s`` at a time up to the
longest averaging; models/s1002_60e1_tangent.toml's ``[wear]`` keys). Since 2026-12-18 the reduced wheelset
runs them on one built system (``Simulation``, railwear/dynamics/reduced.py ``restart_reduced``), as the
elastic one already did, and the standard profiles are built once per process (railwear/profiles/
standard.py). Before, each chunk of the reduced model was a fresh ``simulate(..., state=...)`` that also
rebuilt the 60E1 rails from their arcs.

In this process, taking turns, for the nominal model with its table prebuilt (the driver hands each case
its table): "before" = a build per chunk with the profiles built at every call (the code before), "now" =
one ``Simulation`` for the whole case. Printed: the least CPU time of each over the rounds, the ratio, the
share of the build in "before", and how far each sequence of chunks is from one long run of the same
length (the largest difference of lateral shift, yaw and dissipated power, relative to its largest value):
"now" is one long run to round-off.

    .venv/bin/python benchmarks/bench_chunks.py [--rounds N]
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import time

import numpy as np
from _prediction_runs import nominal_model

import railwear.profiles.standard as standard
from railwear.dynamics import simulate
from railwear.dynamics.inputs import build_table, wheel_rail_profiles
from railwear.dynamics.simulate import Simulation

FIELDS = ("lateral_shift", "yaw", "dissipated_power")


def _model(kind: str):
    m = nominal_model(100.0)
    return dataclasses.replace(m, simulation=dataclasses.replace(m.simulation, wheelset_model=kind))


def _durations(model) -> list[float]:
    w = model.wear
    n = int(round(w.max_average_duration_s / w.chunk_duration_s))
    return [w.settle_duration_s] + [w.chunk_duration_s] * n


def _per_chunk_builds(model, table, durations):
    """The code before: every chunk a fresh build from the last final state, the profiles rebuilt."""
    cached = standard._built
    standard._built = cached.__wrapped__  # every standard profile built from its arcs again
    try:
        out, state = [], None
        for d in durations:
            r = simulate(model, d, state=state, table=table, energy_window=(0.0, d))
            out.append(r)
            state = r.final_state
        return out
    finally:
        standard._built = cached


def _one_system(model, table, durations):
    with Simulation(model, sum(durations), table=table) as run:
        return [run.advance(d, energy_window=(0.0, d)) for d in durations]


def _distance_from_long(chunks, long) -> tuple[float, list[float]]:
    """The largest relative difference of FIELDS from one long run, and the chunks' RK44 steps [s]. A chunk
    on another step than the long run's (a rebuild chooses its step from its start state) is compared at
    its own times, the long run linearly interpolated."""
    worst, row = 0.0, 0
    for c in chunks:
        n = c.t.size
        seg = long.t[row:row + n]
        same = seg.size == n and np.allclose(c.t, seg, rtol=0, atol=1e-9)
        for name in FIELDS:
            ref = getattr(long, name)[row:row + n] if same else np.interp(c.t, long.t, getattr(long, name))
            worst = max(worst, float(np.max(np.abs(getattr(c, name) - ref)) / max(np.max(np.abs(ref)), 1e-300)))
        row = int(np.searchsorted(long.t, c.t[-1] - 1e-9))  # a chunk's last row is the next one's first
    return worst, sorted({float(c.time_step) for c in chunks})


def main(rounds: int) -> None:
    kind = "reduced"
    model = _model(kind)
    wheels, rails = wheel_rail_profiles(model)
    table, _ = build_table(model, wheels, rails)
    durations = _durations(model)
    print(f"load average at start: {os.getloadavg()}")
    print(f"nominal model, {kind} wheelset, table prebuilt; chunks {durations} s")
    _one_system(model, table, durations[:2])  # compile / load the caches outside the timing
    _per_chunk_builds(model, table, durations[:2])
    best = {"before": float("inf"), "now": float("inf")}
    runs = {}
    for _ in range(rounds):
        for mode, fn in (("before", _per_chunk_builds), ("now", _one_system)):
            t0 = time.process_time()
            runs[mode] = fn(model, table, durations)
            best[mode] = min(best[mode], time.process_time() - t0)
    t0 = time.process_time()
    for _ in durations:
        wheel_rail_profiles(model)  # what "before" spent on the standard profiles per chunk
    standard._built.cache_clear()
    t_prof = time.process_time()
    for _ in durations:
        standard._built.cache_clear()
        wheel_rail_profiles(model)
    t_prof = (time.process_time() - t_prof) - (t_prof - t0)
    long = simulate(model, sum(durations), table=table)
    sim_s = sum(durations)
    print(f"{'mode':<8} {'CPU s':>8} {'sim s / CPU s':>14} {'off one long run':>17}  RK44 steps [ms]")
    for mode in ("before", "now"):
        off, steps = _distance_from_long(runs[mode], long)
        print(f"{mode:<8} {best[mode]:8.3f} {sim_s / best[mode]:14.2f} {off:17.2e}  "
              f"{', '.join(f'{1e3 * h:g}' for h in steps)} (long run {1e3 * long.time_step:g})")
    print(f"ratio before / now: {best['before'] / best['now']:.2f}; of 'before', the standard profiles built at "
          f"every chunk: {t_prof:.3f} CPU s ({len(durations)} chunks)")
    print(f"load average at end: {os.getloadavg()}")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=3)
    a = ap.parse_args()
    main(a.rounds)
