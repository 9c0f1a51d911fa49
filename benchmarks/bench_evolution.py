"""Speed of railwear.evolution against the targets of issue 2 (prints a table; not a test).

Run: ``.venv/bin/python benchmarks/bench_evolution.py`` (prints tables; asserts nothing);
``--baseline COMMIT`` times the graph kernel against that commit's copy instead of the default baseline
(e.g. ``--baseline main``), ``--graph-only`` skips the level-set and arrival-time rows.

The machine is often shared: every figure is the best of several runs, printed with ``uptime``, as wall
and as CPU time (process_time, which leaves out waiting for a core). The graph kernel is also timed
against its copy from before the issue-13 speed work (benchmarks/_baseline.py) in the same run, taking
turns, and the ratio new/old is printed with the largest relative difference of the results.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import railwear.evolution as ev
from railwear.evolution import _graph_kernels
from railwear.evolution._flux import SCHEME_CODES

try:  # run as a script: benchmarks/ is on sys.path
    import _baseline
except ImportError:  # imported as benchmarks.bench_evolution
    from benchmarks import _baseline

TARGETS = {  # issue 2, "Speed" (2-core machine)
    ("graph", "weno5"): 20_000.0,  # steps/s on 2,000 nodes
    ("level_set", "weno5"): 50.0,  # steps/s on 512²
}


def _best_of(fn, repeats=3):
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def bench_graph(scheme: str, n: int = 2000, steps: int = 5000) -> float:
    s = np.linspace(0.0, 0.1, n)
    h = s[1] - s[0]
    psi = 1e-3 * np.sin(40 * s)
    speed = -1e-12 * (1.0 + 0.5 * np.cos(30 * s))  # wear-like magnitudes [m/s]
    dt = 0.5 * h / np.abs(speed).max()
    ev.evolve_graph(psi, h, speed, dt, scheme=scheme)  # compile / load cache
    wall, res = _best_of(lambda: ev.evolve_graph(psi, h, speed, steps * dt, scheme=scheme))
    return res.n_steps / wall


def _graph_case(n: int = 2000):
    s = np.linspace(0.0, 0.1, n)
    h = s[1] - s[0]
    psi = 1e-3 * np.sin(40 * s)
    speed = -1e-12 * (1.0 + 0.5 * np.cos(30 * s))  # wear-like magnitudes [m/s]
    return psi, h, speed, 0.5 * h / np.abs(speed).max()


def bench_graph_kernel(steps: int = 400, repeats: int = 9) -> list[tuple]:
    """graph_evolve of the current and the baseline kernel module on the same case, taking turns."""
    old = _baseline.load("railwear/evolution/_flux.py", "_railwear_base_flux")
    if not isinstance(old, str):
        old = _baseline.load("railwear/evolution/_graph_kernels.py", "_railwear_base_graph_kernels",
                             {"from railwear.evolution._flux import": "from _railwear_base_flux import"})
    psi0, h, speed, dt = _graph_case()
    n = psi0.size
    weights = np.full(n, h)
    kappa = np.zeros(n)
    rows = []
    for scheme in ("weno5", "godunov", "lax_friedrichs"):
        code = SCHEME_CODES[scheme]

        def run(mod, code=code):
            psi = psi0.copy()
            bufs = (np.empty(n + 6), np.empty(n + 5), np.empty(n + 1), np.empty(n + 1),
                    *(np.empty(n) for _ in range(5)), np.zeros(4))
            mod.graph_evolve(psi, speed, kappa, False, weights, h, 0.0, steps * dt * (1 + 1e-9), 0.5, code,
                             False, 10 * steps, *bufs)
            return psi, bufs[-1]

        mods = [_graph_kernels] if isinstance(old, str) else [_graph_kernels, old]
        for m in mods:
            run(m)  # compile / load cache
        outs = [run(m) for m in mods]
        times = _baseline.best_times([lambda m=m: run(m) for m in mods], repeats)
        n_steps = outs[0][1][1]
        if len(mods) == 2:
            diff = max(np.max(np.abs(outs[0][0] - outs[1][0])) / np.max(np.abs(outs[1][0])),
                       abs(outs[0][1][2] - outs[1][1][2]) / abs(outs[1][1][2]))
            rows.append((scheme, n_steps / times[0][0], n_steps / times[0][1], n_steps / times[1][0],
                         n_steps / times[1][1], diff))
        else:
            rows.append((scheme, n_steps / times[0][0], n_steps / times[0][1], None, None, None))
    return rows, (old if isinstance(old, str) else None)


def bench_level_set(scheme: str, n: int = 512, steps: int = 20, band_cells: float | None = None) -> float:
    h = 2.0 / (n - 1)
    x, y = ev.grid_coordinates((n, n), h, (-1.0, -1.0))
    phi = np.hypot(x, y) - 0.5
    dt = 0.5 / (2.0 / h)
    band = None if band_cells is None else band_cells * h
    ev.evolve_level_set(phi, h, 1.0, dt, scheme=scheme, narrow_band=band)
    wall, res = _best_of(lambda: ev.evolve_level_set(phi, h, 1.0, steps * dt, scheme=scheme, narrow_band=band),
                         repeats=2)
    return res.n_steps / wall


def bench_arrival(n: int = 1000) -> float:
    h = 2.0 / (n - 1)
    x, y = ev.grid_coordinates((n, n), h, (-1.0, -1.0))
    phi = np.hypot(x, y) - 0.5
    wall, _ = _best_of(lambda: ev.arrival_time(phi, h, 1.0), repeats=2)
    return wall


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", default=_baseline.BASELINE,
                        help="commit whose graph kernel is timed beside this one (default: before issue 13)")
    parser.add_argument("--graph-only", action="store_true", help="only the graph rows")
    args = parser.parse_args(argv)
    _baseline.BASELINE = args.baseline
    print(_baseline.uptime())
    krows, missing = bench_graph_kernel()
    print("graph kernel (graph_evolve), 2,000 nodes, 400 steps: this version against the baseline "
          f"{_baseline.BASELINE[:10]} in the same run (best of 9, taking turns)")
    print(f"{'scheme':<16}{'new wall':>12}{'new CPU':>12}{'old wall':>12}{'old CPU':>12}{'new/old CPU':>13}"
          f"{'target':>9}{'CPU/target':>12}{'max rel diff':>14}")
    for scheme, nw, nc, ow, oc, d in krows:
        target = TARGETS.get(("graph", scheme))
        t = f"{target:>9.0f}" if target else f"{'-':>9}"
        r = f"{nc / target:>12.2f}" if target else f"{'-':>12}"
        if ow is None:
            print(f"{scheme:<16}{nw:>12.0f}{nc:>12.0f}{'-':>12}{'-':>12}{'-':>13}{t}{r}{'-':>14}")
        else:
            print(f"{scheme:<16}{nw:>12.0f}{nc:>12.0f}{ow:>12.0f}{oc:>12.0f}{nc / oc:>13.2f}{t}{r}{d:>14.1e}")
    if missing:
        print(missing)
    print("(steps/s; the ratio new/old is the figure to trust on a loaded machine)")
    print(_baseline.uptime())
    print()
    rows = []
    for scheme in ("weno5", "godunov", "lax_friedrichs"):
        rows.append(("graph, 2,000 nodes", scheme, bench_graph(scheme), "steps/s", TARGETS.get(("graph", scheme))))
    if not args.graph_only:
        for scheme in ("weno5", "godunov"):
            rows.append(("level set, 512²", scheme, bench_level_set(scheme), "steps/s",
                         TARGETS.get(("level_set", scheme))))
        rows.append(("level set, 512², band", "weno5 (10h)",
                     bench_level_set("weno5", steps=40, band_cells=10.0), "steps/s", TARGETS[("level_set", "weno5")]))
        rows.append(("arrival time, 1000²", "skfmm", bench_arrival(), "s/solve", None))
    print(f"{'case':<22}{'scheme':<16}{'measured':>14}  {'unit':<8}{'target':>10}{'ratio':>8}")
    for case, scheme, value, unit, target in rows:
        t = f"{target:>10.0f}" if target else f"{'-':>10}"
        r = f"{value / target:>8.2f}" if target else f"{'-':>8}"
        print(f"{case:<22}{scheme:<16}{value:>14.1f}  {unit:<8}{t}{r}")
    print("(public functions, wall time, best of 2-3)")
    print(_baseline.uptime())


if __name__ == "__main__":
    main()
