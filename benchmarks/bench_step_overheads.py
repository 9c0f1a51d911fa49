"""Benchmark: two fixed costs of a wear step, switched off and on, side by side (issue 13):

- the driver's warm-up before the fork pool forks the load-case workers (railwear/wear/worker_warmup.py):
  without it every worker loads the dynamics' Numba kernels from the disk cache on its first simulation;
- one BLAS thread in the simulations and the driver (railwear/_threads.py): without it idle OpenBLAS
  threads spin after each BLAS call on the other core.

Each round runs the same short prediction (models/s1002_60e1_tangent.toml to ``--km``, default 800 km:
four steps) three times, each in a fresh Python process, one after the other so that all see the same
machine load: "before" (neither), "warm-up" (the warm-up only) and "both" (as railwear runs). Printed per
round: the simulation wall time summed over the steps (timings.csv), the CPU time of the driver and all
its workers (resource.getrusage, self + children), and the ratios before / both. The runs' results are
compared too (the worn profiles, removed areas, depths, energies and conicity of every step, relative to
each field's largest value): "before" and "warm-up" must be equal (the warm-up changes no number), and
"both" differs from them at most at round-off (printed; with railwear's numbers independent of the BLAS
thread count since the irregularity sums each sample on its own, railwear/dynamics/_irregularity_kernels.py,
it is 0 as well).

First, in this process: the nominal ``simulate`` of 4 s alternately without and with the BLAS limit (CPU
time counts every thread of the process, so spinning BLAS threads show as CPU / wall > 1).

    .venv/bin/python benchmarks/bench_step_overheads.py [--km KM] [--rounds N] [--alternations N]
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np
from _prediction_runs import nominal_model, process_cpu_s, run_child, step_differences

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "models" / "s1002_60e1_tangent.toml"


def child(mode: str, km: float, out: str) -> None:
    """One prediction in this process; prints one JSON line of timings."""
    import railwear.wear
    from railwear.wear import _adapters, averaging

    if mode == "before":  # the fork pool's preload as before the warm-up: imports only
        averaging.warm_workers = lambda model, step, profiles, tables: _adapters.preload_dynamics()
    if mode in ("before", "warm-up"):  # BLAS with its own thread count, as before
        import contextlib

        import railwear._threads as threads
        from railwear.wear import driver

        threads.single_threaded_blas = driver.single_threaded_blas = contextlib.nullcontext
    model = nominal_model(km)
    t0 = time.perf_counter()
    railwear.wear.predict(model, out)
    wall = time.perf_counter() - t0
    with open(Path(out) / "timings.csv", newline="") as f:
        sim = sum(float(r["simulation_time_s"]) for r in csv.DictReader(f) if r["simulation_time_s"])
    print(json.dumps({"wall": wall, "sim": sim, "cpu": process_cpu_s()}))


#: the step arrays compared: the worn profiles and what the step removed and dissipated (the diagnostics that
#: are themselves round-off, such as the energy ledger's error, are not: their relative change is noise)
COMPARED = ("points_left", "points_right", "depth", "removed_area", "dissipated_energy", "distance_m",
            "conicity_curve", "rate")


MODES = ("before", "warm-up", "both")


def simulate_ab(alternations: int) -> None:
    """The nominal ``simulate`` of 4 s (table prebuilt) in this process, alternately without and with the
    BLAS limit: CPU (all threads of the process) and wall time per run, the least of each and their ratio."""
    import contextlib
    import time

    import railwear
    import railwear._threads as threads
    from railwear.dynamics import simulate
    from railwear.wear import _adapters

    model = railwear.load_model(MODEL)
    table = _adapters.build_table(model, _adapters.initial_wheel_profiles(model))
    simulate(model, 0.05, table=table)  # compile / load the kernels
    real = threads.single_threaded_blas
    rows = {"without": [], "with": []}
    for _ in range(alternations):
        for mode in rows:
            threads.single_threaded_blas = contextlib.nullcontext if mode == "without" else real
            c, w = time.process_time(), time.perf_counter()
            simulate(model, 4.0, table=table)
            rows[mode].append((time.process_time() - c, time.perf_counter() - w))
    threads.single_threaded_blas = real
    print(f"nominal simulate 4 s, table prebuilt, {alternations} alternations in one process (least of each):")
    for mode, r in rows.items():
        cpu, wall = min(c for c, _ in r), min(w for _, w in r)
        print(f"  {mode:>7} the BLAS limit: {4.0 / cpu:6.2f} sim s / CPU s, {4.0 / wall:6.2f} sim s / wall s  "
              f"(CPU / wall {np.median([c / w for c, w in r]):.2f})")
    ratio = min(c for c, _ in rows["without"]) / min(c for c, _ in rows["with"])
    print(f"  CPU ratio without / with: {ratio:.2f}")


def main(km: float, rounds: int, alternations: int) -> None:
    print(f"load average at start: {os.getloadavg()}")
    simulate_ab(alternations)
    print(f"load average: {os.getloadavg()}  (nominal model to {km:g} km; per round: "
          + ", ".join(MODES) + ")")
    print(f"{'round':>5} " + " ".join(f"{'sim wall ' + m:>16}" for m in MODES) + f" {'ratio':>6} "
          + " ".join(f"{'CPU ' + m:>12}" for m in MODES) + f" {'ratio':>6}  results: warm-up vs before, both vs before")
    ratios = []
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(rounds):
            dirs = {m: Path(tmp) / f"{m}{r}" for m in MODES}
            res = {m: run_child(__file__, m, km, dirs[m]) for m in MODES}
            d_warm = max(step_differences(dirs["before"], dirs["warm-up"], COMPARED).values())
            d_both = max(step_differences(dirs["before"], dirs["both"], COMPARED).values())
            ratios.append((res["before"]["sim"] / res["both"]["sim"], res["before"]["cpu"] / res["both"]["cpu"]))
            print(f"{r + 1:>5} " + " ".join(f"{res[m]['sim']:>15.2f}s" for m in MODES) + f" {ratios[-1][0]:>6.2f} "
                  + " ".join(f"{res[m]['cpu']:>11.1f}s" for m in MODES) + f" {ratios[-1][1]:>6.2f}  "
                  f"{'equal' if d_warm == 0.0 else f'{d_warm:.1e}'}, {'equal' if d_both == 0.0 else f'{d_both:.1e}'}")
    if ratios:
        med = np.median(np.array(ratios), axis=0)
        print(f"median ratio before / both: simulation wall {med[0]:.2f}, CPU {med[1]:.2f}")
    print(f"load average at end: {os.getloadavg()}")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--km", type=float, default=800.0, help="mileage of each prediction [km]")
    ap.add_argument("--rounds", type=int, default=3, help="rounds of the three runs")
    ap.add_argument("--alternations", type=int, default=4, help="simulate runs without / with the BLAS limit")
    ap.add_argument("--child", choices=MODES, help=argparse.SUPPRESS)
    ap.add_argument("--out", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.child:
        child(a.child, a.km, a.out)
    else:
        main(a.km, a.rounds, a.alternations)
