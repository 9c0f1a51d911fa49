"""Issue 13's speed table in one run: every figure with its target and ratio, and the cost split of one
simulation step against its compiled work (recorder, kernel dispatch + wrapper, Exudyn + conversions).

Rows (CPU time of this process, ``time.process_time``: on the shared 2-core machine wall time says more
about the other jobs than about railwear; the load is printed):

1. nominal wear prediction (models/s1002_60e1_tangent.toml), measured to ``--wear-km`` (default 200 km:
   the first steps) and projected to 100,000 km with the step count of a full run (``--steps-100k``,
   default 96: the issue's table); ``--wear-km 100000`` measures it; ``--from-run DIR`` prints the row of a
   finished ``railwear run`` folder (summary.csv, timings.csv: step count, tables / simulation / update);
2. benchmarks/bench_dynamics.py's wheelset (30 m/s, FASTSIM 20×20): simulated s per CPU s;
3. the nominal model's ``simulate`` of 4 s with the table prebuilt, elastic and reduced wheelset model;
   rows 2 and 3 also with ``[simulation].deposit_quadrature = "step"`` (the node deposits at the first RK44
   stage only, docs/wear.md "Deposit quadrature") beside the default "stages";
4. FASTSIM 20×20 in a jitted loop [cells/s];
5. graph WENO5 on 2,000 nodes [steps/s] (benchmarks/bench_evolution.py);
6. the cost split of one RK44 step of row 3, every part on the run's own force calls (their times and states,
   captured), and the ratio step / compiled work (target ≤ 1.5).

    .venv/bin/python benchmarks/bench_issue13.py [--wear-km KM] [--steps-100k N] [--quick] [--from-run DIR]

From a git worktree, put the tree first on the path (``PYTHONPATH=. .venv/bin/python benchmarks/...``): a script's
own folder comes first on ``sys.path``, so without it ``railwear`` is the virtual environment's editable install,
which may be another checkout (docs/performance.md).
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

import railwear
from railwear.dynamics import _kernels as K
from railwear.dynamics import _packed as P
from railwear.dynamics import build_system, simulate
from railwear.dynamics.deposit_spec import with_deposit_quadrature
from railwear.dynamics.reduced import build_reduced

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_dynamics import _loop_fastsim, nominal_model  # noqa: E402

MODEL = Path(__file__).resolve().parents[1] / "models" / "s1002_60e1_tangent.toml"
TARGETS = {"wear": 60.0, "dynamics": 5.0, "nominal": 10.0, "fastsim": 50e6, "weno": 20_000.0, "split": 1.5}
DURATION = 4.0  # [s] simulated per timing run (the rows)
REPEATS = 3  # timing runs per figure; the least CPU time is reported
STEPS_100K = 96  # wear steps of the nominal 100,000 km run (the table)


def cpu():
    return time.process_time()


@numba.njit(cache=True)
def _loop_elastic(times, qs, qds, ledger, params, tab, scr, out, lay):
    """The elastic force function's compiled work: its packed kernel on a run's own call sequence (the times and
    states of its force calls, in order, ledger active: stage check, energy booking and the line-energy/wear
    deposit, as in the run)."""
    acc = 0.0
    for i in range(times.size):
        P.wheelset_force_packed(qs[i], qds[i], times[i], ledger, params, tab, scr, out, lay)
        acc += out[1]
    return acc


@numba.njit(cache=True)
def _loop_reduced(times, qs, qds, ledger, params, tab, scr, active, out, lay):
    """The same for the reduced model's packed kernel."""
    acc = 0.0
    for i in range(times.size):
        P.reduced_force_packed(qs[i], qds[i], times[i], ledger, params, tab, scr, active, out, lay, 0.0)
        acc += out[0]
    return acc


class _CallCapture:
    """The (t, q, q_t) of the first ``limit`` calls of a packed kernel in a run, in order. It is patched into
    railwear.dynamics._packed: the force functions take their kernel from there when they are made, so the
    system must be built inside the ``with`` block (``simulate`` builds its own)."""

    def __init__(self, name: str, limit: int):
        self.name, self.limit = name, limit
        self.t, self.q, self.qd = [], [], []

    def __enter__(self):
        self.real = getattr(P, self.name)

        def capturing(q, qd, t, *rest):
            if len(self.t) < self.limit:
                self.t.append(float(t))
                self.q.append(np.array(q))
                self.qd.append(np.array(qd))
            return self.real(q, qd, t, *rest)

        setattr(P, self.name, capturing)
        return self

    def __exit__(self, *exc):
        setattr(P, self.name, self.real)

    def arrays(self):
        return np.array(self.t), np.ascontiguousarray(self.q), np.ascontiguousarray(self.qd)


def _active(ledger, h):
    """``ledger`` reset to an active stage ledger of step h (in place; returned)."""
    ledger[:] = 0.0
    ledger[K.L_ACTIVE], ledger[K.L_H] = 1.0, h
    return ledger


class _SolveTimer:
    """CPU seconds spent inside ``solve_rk44`` (Exudyn's SolveDynamic with every user function) during a
    ``with`` block: the rest of a ``simulate`` call is the build and the result assembly."""

    # solve_recorded (railwear/dynamics/rk44.py), which the wheelset, the reduced wheelset and the vehicle share,
    # calls solve_rk44 through its own module: one patch there times them all
    MODULES = ("railwear.dynamics.rk44",)

    def __enter__(self):
        import importlib

        self.cpu = 0.0
        self.saved = []
        for name in self.MODULES:
            mod = importlib.import_module(name)
            real = mod.solve_rk44

            def timed(*a, _real=real, **kw):
                c = cpu()
                try:
                    return _real(*a, **kw)
                finally:
                    self.cpu += cpu() - c

            self.saved.append((mod, real))
            mod.solve_rk44 = timed
        return self

    def __exit__(self, *exc):
        for mod, real in self.saved:
            mod.solve_rk44 = real


def _per(fn, n, repeats=REPEATS):
    """CPU seconds per call of ``fn(n)`` / n, the least of ``repeats`` timings (the one the other jobs of the
    shared machine disturbed least), after a warm-up."""
    fn(max(2, n // 50))
    best = float("inf")
    for _ in range(repeats):
        c = cpu()
        fn(n)
        best = min(best, cpu() - c)
    return best / n


def _row(name, value, target, unit, higher_better=True, note=""):
    ratio = value / target if higher_better else target / value
    print(f"{name:58s} {value:12.4g} {target:10.4g} {ratio:7.2f}  {unit} {note}")


def _run_cpu(model, duration, repeats=REPEATS, **kw):
    """(result, least CPU seconds, least wall seconds of ``repeats`` runs): the least is the run the other jobs
    disturbed least."""
    best, wall = float("inf"), float("inf")
    for _ in range(repeats):
        c, w = cpu(), time.perf_counter()
        r = simulate(model, duration, **kw)
        best, wall = min(best, cpu() - c), min(wall, time.perf_counter() - w)
    return r, best, wall


def split(kind, model, table, n_calls):
    """Cost split of one RK44 step (CPU µs) of ``model`` on ``table``: every part on the first ``n_calls`` force
    calls of a run (their times and states, captured; ledger active: the work of a run), the step from the time
    inside the solve."""
    m = dataclasses.replace(model, simulation=dataclasses.replace(model.simulation, wheelset_model=kind))
    simulate(m, 0.05, table=table)  # warm
    best = None
    for _ in range(REPEATS):
        c = cpu()
        with _SolveTimer() as st:
            r = simulate(m, DURATION, table=table)
        c_run = cpu() - c
        if best is None or c_run < best[0]:
            best = (c_run, st.cpu, r)
    c_run, c_solve, r = best
    h = r.time_step
    steps = int(round(r.duration / h))
    every = max(1, int(round(m.simulation.output_interval_s / h)))
    n_calls = min(n_calls, K.RK44_STAGES * steps)  # the first calls of the run, within its horizon
    # every part on the run's own call sequence (the times and states Exudyn handed the force function, in
    # order): the kernel's cost depends on the state (patches, spin passes, warm starts), so a part timed at one
    # fixed state does not add up with the run's (until 2026-12-18 this split timed the parts at the run's final
    # state and gave a negative rest)
    name = "wheelset_force_packed" if kind == "elastic" else "reduced_force_packed"
    with _CallCapture(name, n_calls) as cap:
        simulate(m, DURATION, table=table)
    times, qs, qds = cap.arrays()
    n_calls = times.size
    if kind == "elastic":
        from railwear.dynamics.simulate import _Recorder
        from railwear.dynamics.system import _make_force_function

        s = build_system(m, duration=DURATION, table=table)
        b = s.buffers
        tab, scr, out, lay = b["packed"]
        args = (s.params, tab, scr, out, lay)
        kernel = P.wheelset_force_packed
        compiled = _per(lambda n: _loop_elastic(times[:n], qs[:n], qds[:n], _active(np.zeros(K.NLEDGER), h), *args),
                        n_calls)
        recorder = _Recorder(s, n_calls, 1)
        q, qd = qs[0], qds[0]

        def rows(n):
            for _ in range(n):
                recorder.row = 0
                i = recorder._store(0.0, q, qd, float(q[0]), float(qd[0]))
                recorder.recs[i] = b["rec"]
                recorder.patch[i] = b["patch"]
    else:
        from railwear.dynamics.reduced import _make_force_function, _Recorder

        s = build_reduced(m, duration=DURATION, table=table)
        b = s.buffers
        tab, scr, active, out, lay = b["packed"]
        args = (b["args"][0], tab, scr, active, out, lay, 0.0)
        kernel = P.reduced_force_packed
        compiled = _per(lambda n: _loop_reduced(times[:n], qs[:n], qds[:n], _active(np.zeros(K.NLEDGER), h),
                                                *args[:-1]), n_calls)
        recorder = _Recorder(s, n_calls, 1)
        qd = qds[0]

        def rows(n):
            for _ in range(n):
                recorder.row = 0
                recorder.store(0.0, qd, 0.0, 0.0, 0.0, 0.0)

    m_calls = n_calls // 4
    # the recorder's work per row, timed on its own (elastic: the row's state and energies stored in the
    # pre-step function and the record copied from the step's first force call, railwear/dynamics/simulate.py;
    # reduced: the row copied from the step's first force call)
    rec_cost = _per(rows, m_calls) / every

    def direct_calls(n):
        led = _active(np.zeros(K.NLEDGER), h)
        for i in range(n):
            kernel(qs[i], qds[i], times[i], led, *args)

    direct = _per(direct_calls, m_calls)
    qa, qda = np.zeros(qs.shape[1]), np.zeros(qds.shape[1])
    qls, qdls = [list(v) for v in qs], [list(v) for v in qds]  # Exudyn hands over Python lists (docs/dynamics.md)

    def conversions(n):
        for i in range(n):
            qa[:] = qls[i]
            qda[:] = qdls[i]

    convert = _per(conversions, m_calls)  # the wrappers' q, q_t copy into arrays allocated once
    force = _make_force_function(s)

    def wrapper_calls(n):
        _active(b["ledger"], h)
        for i in range(n):
            force(s.mbs, times[i], 0, qls[i], qdls[i])

    wrapper = _per(wrapper_calls, m_calls)
    s.mbs.Reset()
    step = c_solve / steps
    work = K.RK44_STAGES * compiled
    dispatch = K.RK44_STAGES * (direct - compiled)
    conversion = K.RK44_STAGES * convert
    glue = K.RK44_STAGES * (wrapper - direct) - conversion
    exu = step - work - dispatch - conversion - glue - rec_cost
    print(f"  {kind}: RK44 step {h * 1e3:.3g} ms ({r.limiting_mode}), {steps} steps, recorder every {every} "
          f"step(s); {c_run:.2f} CPU s per {DURATION:g} s run, {c_solve:.2f} of them in the solve, "
          f"{c_run - c_solve:.2f} outside (build, result assembly); one step [µs CPU]: {step * 1e6:.1f}")
    for name, v in (("compiled work (4 packed kernel calls in a jitted loop)", work),
                    (f"Numba dispatch of the {len(args) + 4} packed arguments (4 calls)", dispatch),
                    ("q, q_t lists -> preallocated arrays (4 calls)", conversion),
                    ("rest of the Python wrapper (checks, row tap; 4 calls)", glue),
                    ("recorder (output rows, timed on its own)", rec_cost),
                    ("Exudyn solver, Exudyn<->Python, pre-step (rest)", exu)):
        print(f"    {name:56s} {v * 1e6:9.1f}  {v / step:6.1%}")
    _row(f"  {kind}: step / compiled work", step / work, TARGETS["split"], "x (lower is better)",
         higher_better=False)
    return r, c_run


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--wear-km", type=float, default=200.0)
    ap.add_argument("--steps-100k", type=int, default=STEPS_100K)
    ap.add_argument("--quick", action="store_true", help="skip the wear row")
    ap.add_argument("--from-run", type=Path, default=None,
                    help="also print the wear row of a finished 100,000 km run folder (its summary.csv)")
    a = ap.parse_args()
    print(f"load average at start: {os.getloadavg()}  (CPU seconds of this process throughout)")
    print(f"{'figure':58s} {'value':>12s} {'target':>10s} {'ratio':>7s}")

    # 2. bench_dynamics' wheelset
    dm = nominal_model()
    dtab = build_system(dm, duration=0.1).table
    simulate(dm, 0.05, table=dtab)
    r, c, w = _run_cpu(dm, DURATION, table=dtab)
    _row("bench_dynamics wheelset (30 m/s, FASTSIM 20x20) sim s / CPU s", r.duration / c, TARGETS["dynamics"], "")
    _row("  the same, sim s / wall s (the issue's unit; load-dependent)", r.duration / w, TARGETS["dynamics"], "")
    sm = with_deposit_quadrature(dm, "step")  # [simulation].deposit_quadrature (docs/wear.md)
    r, c, w = _run_cpu(sm, DURATION, table=dtab)
    _row("  the same, deposit_quadrature = 'step', sim s / CPU s", r.duration / c, TARGETS["dynamics"], "")
    rm = dataclasses.replace(dm, simulation=dataclasses.replace(dm.simulation, wheelset_model="reduced"))
    simulate(rm, 0.05, table=dtab)
    r, c, w = _run_cpu(rm, DURATION, table=dtab)
    _row("  the same, reduced wheelset model, sim s / CPU s", r.duration / c, TARGETS["dynamics"], "")

    # 3 + 6. the nominal model, table prebuilt, and the cost split
    nm = railwear.load_model(MODEL)
    from railwear.dynamics.inputs import build_table, wheel_rail_profiles

    w, rl = wheel_rail_profiles(nm)
    ntab = build_table(nm, w, rl)[0]
    print("cost split of one RK44 step of the nominal simulate (4 s, table prebuilt):")
    results = {}
    for kind in ("elastic", "reduced"):
        r, c = split(kind, nm, ntab, 20_000)
        results[kind] = (r, c)
        _row(f"nominal simulate 4 s ({kind}) sim s / CPU s", r.duration / c, TARGETS["nominal"], "")
        km = with_deposit_quadrature(dataclasses.replace(nm, simulation=dataclasses.replace(
            nm.simulation, wheelset_model=kind)), "step")
        r, c, _ = _run_cpu(km, DURATION, table=ntab)
        _row("  the same, deposit_quadrature = 'step', sim s / CPU s", r.duration / c, TARGETS["nominal"], "")

    # 4. FASTSIM
    n = 20
    t = _per(lambda k: _loop_fastsim(k, n, n, np.empty((n, n)), np.empty((n, n)), np.empty((n, n)), np.empty(n),
                                     np.empty(3), np.empty(4)), 20_000)
    _row("FASTSIM 20x20 (jitted loop, with flexibilities) cells/s", n * n / t, TARGETS["fastsim"], "")

    # 5. graph WENO5
    from bench_evolution import bench_graph

    _row("graph WENO5, 2,000 nodes, steps/s (bench_evolution, wall)", bench_graph("weno5"), TARGETS["weno"], "")

    # 1. wear prediction
    if not a.quick:
        from railwear.wear import predict

        with tempfile.TemporaryDirectory() as tmp:
            for kind in ("elastic", "reduced"):
                m = dataclasses.replace(nm, simulation=dataclasses.replace(nm.simulation, wheelset_model=kind),
                                        wear=dataclasses.replace(nm.wear, target_distance_km=a.wear_km))
                import resource

                def _c():
                    s, ch = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
                    return s.ru_utime + s.ru_stime + ch.ru_utime + ch.ru_stime

                c0, t0 = _c(), time.perf_counter()
                hist = predict(m, Path(tmp) / kind)
                c1, wall = _c() - c0, time.perf_counter() - t0
                steps = len(hist.rows) - 1
                print(f"  {kind}: " + _split_text(hist.rows[1:]))
                proj = c1 / max(steps, 1) * a.steps_100k if a.wear_km < 1e5 else c1
                how = (f"projected: {steps} steps to {a.wear_km:g} km in {c1:.1f} CPU s ({wall:.1f} s wall) x "
                       f"{a.steps_100k}/{steps}" if a.wear_km < 1e5 else f"{steps} steps, {wall:.1f} s wall")
                _row(f"nominal wear prediction 100,000 km ({kind}) CPU s, 2 cores", proj, 2 * TARGETS["wear"], "",
                     higher_better=False, note=f"({how}; target 60 s wall on 2 cores = 120 CPU s)")
    if a.from_run is not None:
        rows, wall = _read_run(a.from_run)
        km = float(rows[-1]["distance_km"])
        _row(f"nominal wear prediction {km:,.0f} km, measured (wall s)", wall, TARGETS["wear"], "",
             higher_better=False, note=f"({len(rows)} steps; {_split_text(rows)}; folder {a.from_run})")
    print(f"load average at end: {os.getloadavg()}")


def _split_text(rows) -> str:
    """'tables T s, simulation S s, update U s' (wall, summed over the steps' timing rows)."""
    tot = {k: sum(float(r[k] or 0.0) for r in rows) for k in ("table_time_s", "simulation_time_s", "update_time_s")}
    return (f"wall split: tables {tot['table_time_s']:.1f} s, simulation {tot['simulation_time_s']:.1f} s, "
            f"update {tot['update_time_s']:.1f} s")


def _read_run(folder: Path):
    """The step rows of a results folder's timings.csv (wall times per step) with summary.csv's distance, and
    their summed wall time [s]."""
    import csv

    with open(folder / "summary.csv", newline="") as f:
        km = {r["step"]: r["distance_km"] for r in csv.DictReader(f)}
    with open(folder / "timings.csv", newline="") as f:
        rows = [dict(r, distance_km=km.get(r["step"], "nan")) for r in csv.DictReader(f) if int(r["step"]) > 0]
    wall = sum(float(r[k] or 0.0) for r in rows for k in ("table_time_s", "simulation_time_s", "update_time_s"))
    return rows, wall


if __name__ == "__main__":
    main()
