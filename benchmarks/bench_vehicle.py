"""Speed of the vehicle model: the Manchester car (4 wheelsets, 2 bogies, car body) in a curve.

models/manchester_tangent.toml with FASTSIM 16×16 in a 1200 m curve with 100 mm cant on ERRI-low track,
30 m/s. Prints simulated seconds per wall second (target ≥ 1, stretch 3; issue 9) and the cost split:
the vehicle kernel (all 8 wheels in one jitted call), the Python crossing (Exudyn's lists → arrays, the
wrapper), the recorder (per output row the copies of the stage call's outputs and the energies at the
end; one recording kernel call for the final row), and Exudyn (the rest: RK44, bodies, connectors).
Record the machine load (``uptime``) with every figure. Both wall and CPU time (``time.process_time``, this
process only) of the least-CPU run of ``RUNS`` are printed; on the shared 2-core machine the CPU figures are
the ones to compare, and the cost split is taken in CPU time: the parts measured per call at the RK44 stage times with the ledger active
(the run's work) times the run's calls; Exudyn = the CPU time inside the solve minus those parts; the build
and the result assembly (outside the solve) apart. Figure, target and ratio side by side, for both
``[simulation].deposit_quadrature`` rules ("stages": the node deposits at every RK44 stage, the default;
"step": at the first stage only, docs/wear.md "Deposit quadrature") in one run.

    .venv/bin/python benchmarks/bench_vehicle.py
    .venv/bin/python benchmarks/bench_vehicle.py --recorder-ab 4   # the recorder's two paths alternated
    .venv/bin/python benchmarks/bench_vehicle.py --rule-ab 4       # the step rules alternated (issue 13)
    .venv/bin/python benchmarks/bench_vehicle.py --kernel-ab 10    # the kernel per call: stage call, recording call

``--rule-ab N`` alternates the RK44 step rule of railwear/dynamics/stepsize.py: the single safety 0.4 of
every mode (``safety=0.4``, the rule before 2026-12-17: 0.667 ms, spin limited) against the kind-aware
default (oscillatory 0.5, overdamped 0.8: 1.0 ms, vertical Hertz limited), N times each per quadrature.

From a git worktree, put the tree first on the path (``PYTHONPATH=. .venv/bin/python benchmarks/...``): a script's
own folder comes first on ``sys.path``, so without it ``railwear`` is the virtual environment's editable install,
which may be another checkout (docs/performance.md).
"""

from __future__ import annotations

import dataclasses
import os
import time
from pathlib import Path

import numba
import numpy as np

import railwear
from railwear.dynamics import _kernels as K
from railwear.dynamics import _vehicle_kernels as VK
from railwear.dynamics.inputs import build_table, wheel_rail_profiles
from railwear.vehicle import CurveSpec, build_vehicle, simulate_vehicle
from railwear.vehicle.assembly import _force_function

from _timing import least_cpu_s

DURATION = 2.0  # simulated seconds per timing run [s]
RUNS = 3  # timed runs per quadrature: the figures are those of the run with the least CPU time
TARGET = 1.0  # [simulated s per wall s] (issue 9)
STRETCH = 3.0
REPEAT = 2000  # kernel calls in the micro-benchmarks
MODEL = Path(__file__).resolve().parents[1] / "models" / "manchester_tangent.toml"
QUADRATURES = ("stages", "step")  # [simulation].deposit_quadrature, printed side by side


@numba.njit(cache=True)
def _loop_kernel(times, q, qd, ledger, params, tables, irr, prof, work, out):
    """The force function's compiled work: the vehicle kernel at the RK44 stage times, ledger active."""
    acc = 0.0
    for t in times:
        VK.vehicle_force_kernel(q, qd, t, ledger, params, tables, irr, prof, work, out)
        acc += out[0]
    return acc


def _active(ledger, h, step=0.0):
    ledger[:] = 0.0
    ledger[K.L_ACTIVE], ledger[K.L_H], ledger[K.L_DEPOSIT_STEP] = 1.0, h, step
    return ledger


def _row(name, value, target, note="", higher_better=True):
    ratio = value / target if higher_better else target / value
    print(f"  {name:44s} {value:9.3f} {target:8.2f} {ratio:7.2f}  {note}")


def _pair(name, values, target, note="", higher_better=True):
    """One figure for both deposit quadratures, with the target and the ratio of each."""
    ratios = [v / target if higher_better else target / v for v in values]
    print(f"  {name:44s} {values[0]:9.3f} {values[1]:9.3f} {target:8.2f} {ratios[0]:7.2f} {ratios[1]:7.2f}  {note}")


def _with_quadrature(m, mode):
    """The model with [simulation].deposit_quadrature = mode (railwear/dynamics/deposit_spec.py)."""
    from railwear.dynamics.deposit_spec import with_deposit_quadrature

    return with_deposit_quadrature(m, mode)


def _measure(m, table, curve, step_flag):
    """The timed run and the per-call figures of one deposit quadrature (dict of CPU seconds and counts).

    The per-call figures are taken at the run's final state (≈ 60 m along the track), so the timing system is
    built for the run's own duration: its irregularity sample and its design line then cover that state, as
    the run's did (same seed, same reach), and the kernel sees the run's contact conditions. A system built
    for a shorter run (0.1 s, as before 2026-12-17) ends its irregularity sample after the first metres:
    at the final state most wheels came out unloaded (3 loaded patches instead of ≈ 10), and a recording
    call cost 40 µs instead of 96 µs, so the per-call split did not add up to the run."""
    import railwear.dynamics.rk44 as vsim  # solve_recorded calls solve_rk44 through this module

    solve_cpu = [0.0]
    real_solve = vsim.solve_rk44

    def timed_solve(*a, **kw):  # CPU time inside Exudyn's solve (with every user function)
        c = time.process_time()
        try:
            return real_solve(*a, **kw)
        finally:
            solve_cpu[0] += time.process_time() - c

    vsim.solve_rk44 = timed_solve
    best = None
    try:
        for _ in range(RUNS):  # the run with the least CPU time (the one the other jobs disturbed least)
            solve_cpu[0] = 0.0
            t0, c0 = time.perf_counter(), time.process_time()
            res = simulate_vehicle(m, DURATION, table=table, curve=curve)
            wall = time.perf_counter() - t0
            cpu = time.process_time() - c0
            if best is None or cpu < best[1]:
                best = (wall, cpu, solve_cpu[0], res)
    finally:
        vsim.solve_rk44 = real_solve
    wall, cpu, solve, res = best
    h = res.time_step
    n_steps = round(DURATION / h)
    calls = res.force_calls
    rows = res.t.size

    # the kernel calls inside a second, identical run, each timed on its own (CPU, the clock's own cost
    # taken off): against the loop at one state below, what the run's changing states cost the kernel
    real_kernel = VK.vehicle_force_kernel
    in_run = [0.0, 0]
    clock = time.process_time

    def timed_kernel(*a):
        c = clock()
        real_kernel(*a)
        in_run[0] += clock() - c
        in_run[1] += 1

    pair = least_cpu_s(lambda: [clock() - clock() for _ in range(REPEAT)], 5) / REPEAT  # one clock pair
    VK.vehicle_force_kernel = timed_kernel  # bound by the force function when the system is built
    try:
        simulate_vehicle(m, DURATION, table=table, curve=curve)
    finally:
        VK.vehicle_force_kernel = real_kernel
    t_in_run = in_run[0] / in_run[1] - pair

    # per call, at the run's final state and at the RK44 stage times with the ledger active (the run's work:
    # contact, energy booking, line-energy/wear and rail deposits: at every stage, or at the first only)
    system = build_vehicle(m, duration=DURATION, table=table, curve=curve)  # the run's reach (docstring)
    q = np.ascontiguousarray(res.final_state.q)
    qd = np.ascontiguousarray(res.final_state.qd)
    args = (system.params, system.tables, system.irr, system.profile_s, system.work, system.out)
    stage = (0.0, 0.5, 0.5, 1.0)
    times = np.array([(i // 4 + stage[i % 4]) * h for i in range(REPEAT)])
    _loop_kernel(times[:8], q, qd, _active(np.zeros(K.NLEDGER), h, step_flag), *args)
    t_compiled = least_cpu_s(lambda: _loop_kernel(times, q, qd, _active(np.zeros(K.NLEDGER), h, step_flag), *args), 5) / REPEAT

    def direct():
        led = _active(np.zeros(K.NLEDGER), h, step_flag)
        for ti in times:
            VK.vehicle_force_kernel(q, qd, ti, led, *args)

    t_direct = least_cpu_s(direct, 5) / REPEAT

    def recording():
        for _ in range(REPEAT):
            VK.vehicle_force_kernel(q, qd, 0.0, system.idle_ledger, *args)

    t_record = least_cpu_s(recording, 5) / REPEAT
    loaded = int(np.sum(system.views()[1][..., K.O_N] > 0.0))  # at the timing state (a recording call's out)
    loaded_run = float(np.mean(np.sum(res.wheelsets["normal_force"] > 0.0, axis=(1, 2, 3))))
    force = _force_function(system)
    ql, qdl = list(q), list(qd)  # Exudyn hands the user function Python lists

    def wrapped():
        _active(system.ledger, h, step_flag)
        for ti in times:
            force(None, ti, 0, ql, qdl)

    t_force = least_cpu_s(wrapped, 5) / REPEAT
    from railwear.vehicle.simulate import _Recorder

    rec = _Recorder(system, 10, 1)

    def samples():  # the re-evaluating path (before 2026-12-17): one recording kernel call + numpy per row
        for _ in range(200):
            rec.row = 0
            rec.sample(0.0, q, qd)

    t_sample = least_cpu_s(samples, 5) / 200
    n_rows = 200
    rec_tap = _Recorder(system, n_rows, 1)
    sl = system.record_slice()

    def tapped():  # the tap path: the pre-step's store, the force call's three row copies, the final numpy
        rec_tap.row = 0
        for _ in range(n_rows):
            r = rec_tap._store(0.0)
            rec_tap.q_rows[r][:] = q
            rec_tap.qd_rows[r][:] = qd
            rec_tap.out_rows[r][:] = system.out[sl]
        rec_tap.finish()

    t_row = least_cpu_s(tapped, 5) / n_rows
    system.mbs.Reset()
    kernels = calls * t_compiled
    crossing = calls * (t_force - t_compiled)  # Numba dispatch + lists -> arrays + the wrapper's checks
    recorder = (rows - 1) * t_row + t_sample  # rows from the tap; the final row evaluated (as before)
    return dict(res=res, wall=wall, cpu=cpu, solve=solve, h=h, n_steps=n_steps, calls=calls, rows=rows,
                loaded=loaded, loaded_run=loaded_run, t_compiled=t_compiled, t_direct=t_direct, t_record=t_record, t_force=t_force, t_sample=t_sample, t_row=t_row, t_in_run=t_in_run,
                kernels=kernels, crossing=crossing, recorder=recorder, exudyn=solve - kernels - crossing - recorder)


def _recorder_ab(models, table, curve, n):
    """The two recorder paths of railwear/vehicle/simulate.py alternated ``n`` times in this process (the
    same process and minute: the shared machine's drift cancels): ``_Recorder.reevaluate = True`` (one
    recording kernel call and the row's numpy per output row, as before 2026-12-17) against the tap."""
    import railwear.dynamics.rk44 as vsim  # solve_recorded calls solve_rk44 through this module

    print(f"recorder A/B, {n} alternations of {DURATION:g} s runs (CPU s; least, and the median of the pairwise "
          "ratios re-evaluating / tap)")
    try:
        for mode, m in models.items():
            cpu = {True: [], False: []}
            for i in range(n):
                for flag in ((True, False) if i % 2 == 0 else (False, True)):
                    vsim._Recorder.reevaluate = flag
                    c = time.process_time()
                    simulate_vehicle(m, DURATION, table=table, curve=curve)
                    cpu[flag].append(time.process_time() - c)
            old, new = np.array(cpu[True]), np.array(cpu[False])
            print(f"  '{mode}': re-evaluating {old.min():.3f} s ({DURATION / old.min():.3f} simulated s per CPU s), "
                  f"tap {new.min():.3f} s ({DURATION / new.min():.3f}); median ratio {np.median(old / new):.3f}")
    finally:
        vsim._Recorder.reevaluate = False


def _kernel_ab(m, table, curve, n):
    """The vehicle kernel alone at the state after a 2 s run ("stages"): the compiled loop at the RK44 stage
    times with the ledger active (contact, booking and the node deposits of every loaded patch) and a
    recording call (no ledger, no deposit), alternated ``n`` times in this process, the least CPU of each;
    their difference is the deposits' share of a stage call (the line energy and line wear onto the wheel
    and rail nodes, and the wear law over the cells). For comparing trees (docs/performance.md, "The deposit
    walks"): run this script with ``PYTHONPATH`` at either tree."""
    res = simulate_vehicle(m, DURATION, table=table, curve=curve)
    system = build_vehicle(m, duration=DURATION, table=table, curve=curve)  # the run's reach (_measure)
    q = np.ascontiguousarray(res.final_state.q)
    qd = np.ascontiguousarray(res.final_state.qd)
    args = (system.params, system.tables, system.irr, system.profile_s, system.work, system.out)
    h = res.time_step
    stage = (0.0, 0.5, 0.5, 1.0)
    times = np.array([(i // 4 + stage[i % 4]) * h for i in range(REPEAT)])
    _loop_kernel(times[:8], q, qd, _active(np.zeros(K.NLEDGER), h), *args)

    def recording():
        for _ in range(REPEAT):
            VK.vehicle_force_kernel(q, qd, 0.0, system.idle_ledger, *args)

    t_stage, t_record = [], []
    for _ in range(n):
        t_stage.append(least_cpu_s(lambda: _loop_kernel(times, q, qd, _active(np.zeros(K.NLEDGER), h), *args), 1)
                       / REPEAT)
        t_record.append(least_cpu_s(recording, 1) / REPEAT)
    loaded = int(np.sum(system.views()[1][..., K.O_N] > 0.0))
    a, b = min(t_stage) * 1e6, min(t_record) * 1e6
    print(f"kernel A/B, {n} alternations ({railwear.__file__}): 'stages' kernel call {a:.1f} us (median "
          f"{np.median(t_stage) * 1e6:.1f}), recording call {b:.1f} us (median {np.median(t_record) * 1e6:.1f}), "
          f"the deposits' share {a - b:.1f} us; {loaded} loaded patches")


def _rule_ab(models, table, curve, n):
    """The two step rules alternated ``n`` times in this process (same process and minute): ``safety=0.4``
    (one safety for every mode, the rule before 2026-12-17) against the default kind-aware rule."""
    print(f"step rule A/B, {n} alternations of {DURATION:g} s runs (least CPU s and wall s; the median of the "
          "pairwise CPU ratios single / kind-aware)")
    rules = {"single 0.4": dict(safety=0.4), "kind-aware": {}}
    for mode, m in models.items():
        cpu = {k: [] for k in rules}
        wall = {k: [] for k in rules}
        steps = {}
        for i in range(n):
            for k in (tuple(rules) if i % 2 == 0 else tuple(rules)[::-1]):
                c, w = time.process_time(), time.perf_counter()
                res = simulate_vehicle(m, DURATION, table=table, curve=curve, **rules[k])
                cpu[k].append(time.process_time() - c)
                wall[k].append(time.perf_counter() - w)
                steps[k] = f"h = {res.time_step * 1e3:.3f} ms ({res.limiting_mode})"
        a, b = (np.array(cpu[k]) for k in rules)
        for k in rules:
            c, w = min(cpu[k]), min(wall[k])
            print(f"  '{mode}', {k:10s}: {steps[k]}: CPU {c:.3f} s ({DURATION / c:.3f} simulated s per CPU s), "
                  f"wall {w:.3f} s ({DURATION / w:.3f} per wall s)")
        print(f"  '{mode}': median CPU ratio single / kind-aware {np.median(a / b):.3f}")


def main() -> None:
    import sys

    m = railwear.load_model(MODEL)
    m = dataclasses.replace(m, contact=dataclasses.replace(m.contact, fastsim_cells_x=16, fastsim_cells_y=16))
    curve = CurveSpec.from_radius(1200.0, 0.10)
    wheels, rails = wheel_rail_profiles(m)
    table = build_table(m, wheels, rails)[0]
    models = {mode: _with_quadrature(m, mode) for mode in QUADRATURES}
    for mode in QUADRATURES:
        simulate_vehicle(models[mode], 0.05, table=table, curve=curve)  # warm (Numba cache)
    if "--recorder-ab" in sys.argv:  # --recorder-ab N: only the recorder's A/B (≈ 4 N × 2.5 s CPU)
        load0 = os.getloadavg()
        _recorder_ab(models, table, curve, int(sys.argv[sys.argv.index("--recorder-ab") + 1]))
        load = os.getloadavg()
        print(f"load average {load0[0]:.2f} -> {load[0]:.2f} (record `uptime` with the figures)")
        return
    if "--kernel-ab" in sys.argv:  # --kernel-ab N: only the vehicle kernel per call (≈ 6 s + N × 0.6 s CPU)
        load0 = os.getloadavg()
        _kernel_ab(models["stages"], table, curve, int(sys.argv[sys.argv.index("--kernel-ab") + 1]))
        load = os.getloadavg()
        print(f"load average {load0[0]:.2f} -> {load[0]:.2f} (record `uptime` with the figures)")
        return
    if "--rule-ab" in sys.argv:  # --rule-ab N: only the step rules' A/B (≈ 4 N × 2.5 s CPU)
        load0 = os.getloadavg()
        _rule_ab(models, table, curve, int(sys.argv[sys.argv.index("--rule-ab") + 1]))
        load = os.getloadavg()
        print(f"load average {load0[0]:.2f} -> {load[0]:.2f} (record `uptime` with the figures)")
        return
    load0 = os.getloadavg()
    f = {mode: _measure(models[mode], table, curve, 1.0 if mode == "step" else 0.0) for mode in QUADRATURES}
    load = os.getloadavg()
    a = f["stages"]
    print(f"load average {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f} -> {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} "
          "(record `uptime` with the figures)")
    print("Manchester car, 4 wheelsets, FASTSIM 16x16, R = 1200 m, h = 100 mm, ERRI low, 30 m/s, "
          f"{DURATION:g} s simulated")
    print(f"  {a['n_steps']} RK44 steps of {a['h'] * 1e3:.3f} ms ({a['res'].limiting_mode}), {a['calls']} force calls "
          f"(= 4 per step: one crossing per stage for the whole vehicle), {a['rows']} output rows")
    print("  [simulation].deposit_quadrature: 'stages' (node deposits at every RK44 stage, the default) and 'step'"
          " (at the first stage only; docs/wear.md)")
    print(f"  {'figure':44s} {'stages':>9s} {'step':>9s} {'target':>8s} {'ratio':>7s} {'ratio':>7s}")
    b = f["step"]
    _pair("simulated s per wall s (issue 9's unit)", [DURATION / f[k]["wall"] for k in QUADRATURES], TARGET,
          f"wall {a['wall']:.2f} / {b['wall']:.2f} s, load-dependent")
    _pair("  against the stretch target", [DURATION / f[k]["wall"] for k in QUADRATURES], STRETCH)
    _pair("simulated s per CPU s (this process)", [DURATION / f[k]["cpu"] for k in QUADRATURES], TARGET,
          f"CPU {a['cpu']:.2f} / {b['cpu']:.2f} s")
    _pair("  against the stretch target", [DURATION / f[k]["cpu"] for k in QUADRATURES], STRETCH)
    _pair("step / compiled work (issue 13's measure)",
          [f[k]["solve"] / f[k]["n_steps"] / (K.RK44_STAGES * f[k]["t_compiled"]) for k in QUADRATURES], 1.5,
          "x (lower is better; ratio = target / value)", higher_better=False)
    for k in QUADRATURES:
        x = f[k]
        print(f"  '{k}': per force call (CPU): compiled kernel {x['t_compiled'] * 1e6:.1f} us (ledger active, the "
              f"mean of the 4 stages; a recording call without deposit {x['t_record'] * 1e6:.1f} us), + crossing "
              f"{(x['t_force'] - x['t_compiled']) * 1e6:.1f} us (of it the Numba dispatch "
              f"{(x['t_direct'] - x['t_compiled']) * 1e6:.1f} us: noisy under load); per output row "
              f"{x['t_row'] * 1e6:.1f} us from the stage call's tap (re-evaluating, as before 2026-12-17: "
              f"{x['t_sample'] * 1e6:.1f} us)")
        print(f"  '{k}': a kernel call inside the run (dispatch included, each call timed) {x['t_in_run'] * 1e6:.1f} us "
              f"against {x['t_direct'] * 1e6:.1f} us in the loop at the final state (dispatch included)")
        print(f"  '{k}': loaded patches at the timing state {x['loaded']} (the run's mean per row "
              f"{x['loaded_run']:.1f}: the per-call figures hold for the run when these agree)")
        cpu = x["cpu"]
        print(f"  '{k}': CPU split of the run ({cpu:.3f} s; {x['solve']:.3f} s inside the solve, "
              f"{cpu - x['solve']:.3f} s outside: build, result assembly):")
        for name, v in (("kernels (8 wheels, compiled work)", x["kernels"]),
                        ("crossing (dispatch of 10 arguments, lists, checks)", x["crossing"]),
                        ("recorder (rows from the stage call; final row)", x["recorder"]),
                        ("Exudyn (RK44, bodies, connectors; rest of the solve)", x["exudyn"]),
                        ("outside the solve (build, result assembly)", cpu - x["solve"])):
            print(f"    {name:52s} {v:7.3f} s  {100 * v / cpu:5.1f} %  {v / x['n_steps'] * 1e6:7.1f} us/step")
    print(f"  'step' against 'stages': kernel {b['t_compiled'] / a['t_compiled']:.2f}x, run CPU "
          f"{b['cpu'] / a['cpu']:.2f}x; leading wheelset's deposited energy {_leading(b['res']) / _leading(a['res']) - 1:+.2e} "
          "(relative; the quadrature difference)")


def _leading(res):
    """Σ line energy·Δs of the leading wheelset [J]."""
    from railwear.dynamics.inputs import dual_lengths

    return float(np.sum(res.line_energy_wheelsets[0] * dual_lengths(res.profile_s)))


if __name__ == "__main__":
    main()
