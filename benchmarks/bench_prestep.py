"""Benchmark: the single wheelset's pre-step function, rows stored field by field (before) against rows kept
and written at once (now; issue 13).

Exudyn calls the pre-step function once per RK44 step (railwear/dynamics/simulate.py, ``_Recorder.prestep``).
Until 2026-12-18 it fetched ``mbs.systemData`` at every call and wrote each output row's time, state and
running energies into the row arrays one field at a time; now it binds ``systemData`` once, keeps Exudyn's
fresh coordinate arrays and a copy of the ledger per row, and ``flush`` writes all rows after the solve.
The "before" function below is that earlier body (without its error branches and without the design-line
follow, which the tangent nominal model does not use), patched in for the A/B. The rows' bookkeeping on
curves, design lines and with an extra force is pinned by tests/dynamics/test_recorder_rows.py.

In one process, on the nominal model (models/s1002_60e1_tangent.toml, contact table prebuilt; 1 ms steps,
a row per step): the in-run cost of one pre-step call (``time.perf_counter`` around each call, the mean over
a 2 s run), alternated ``--rounds`` times; then the CPU time of the whole 4 s ``simulate`` alternated the same
way (least of each); and whether both give the same results bit for bit.

    .venv/bin/python benchmarks/bench_prestep.py [--rounds N]
"""

from __future__ import annotations

import argparse
import importlib
import os
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "models" / "s1002_60e1_tangent.toml"
COMPARED = ("t", "lateral_shift", "yaw", "roll", "vertical", "spin", "towing_power", "dissipated_power",
            "energy_balance", "line_energy", "line_wear", "normal_force", "creep_force_x", "rotation_vector")


def before_prestep(self, mbs, t):
    """The pre-step function as it was before the change (its error branches left out)."""
    from railwear.dynamics import _kernels as K

    t_state = t - self.h
    sd = self.sys.mbs.systemData
    q_all = sd.GetODE2Coordinates()
    qd_all = sd.GetODE2Coordinates_t()
    ledger = self.ledger
    ig = self.i_guide
    if int(ledger[K.L_CALLS]) != K.RK44_STAGES * self.k:
        raise RuntimeError("unexpected RK44 stage sequence")
    xg = float(q_all[ig])
    vg = float(qd_all[ig])
    ledger[K.L_XG] = xg
    ledger[K.L_VG] = vg
    if self.k % self.every == 0:
        i = self.i_body
        row = self.row
        if row < self.nt:  # _Recorder._store of before: the row's fields one by one
            s = self.sys
            self.t[row] = t_state
            self.q[row] = q_all[i:i + 6]
            self.qd[row] = qd_all[i:i + 6]
            self.aux[row] = (xg, vg, s.params[K.P_WEIGHT], s.external_energy + ledger[K.L_E_FRAME],
                             ledger[K.L_E_TOW], ledger[K.L_E_PATCH], ledger[K.L_E_DAMP])
            self.row += 1
            self.tap[0] = (self.recs[row], self.patch[row])
    self.k += 1
    return self.ledger[K.L_OUT_OF_TABLE] == 0.0


def main(rounds: int) -> None:
    import railwear
    from railwear.dynamics import simulate
    from railwear.wear import _adapters

    sim_mod = importlib.import_module("railwear.dynamics.simulate")
    now = sim_mod._Recorder.prestep
    model = railwear.load_model(MODEL)
    table = _adapters.build_table(model, _adapters.initial_wheel_profiles(model))
    simulate(model, 0.05, table=table)  # compile / load the kernels
    print(f"load average at start: {os.getloadavg()}")
    fns = {"before": before_prestep, "now": now}
    per_call = {k: [] for k in fns}
    for _ in range(rounds):
        for name, fn in fns.items():
            acc = [0.0, 0]

            def timed(self, mbs, t, fn=fn, acc=acc):
                t0 = time.perf_counter()
                r = fn(self, mbs, t)
                acc[0] += time.perf_counter() - t0
                acc[1] += 1
                return r

            sim_mod._Recorder.prestep = timed
            simulate(model, 2.0, table=table)
            per_call[name].append(1e6 * acc[0] / acc[1])
    cpu = {k: [] for k in fns}
    results = {}
    for _ in range(rounds):
        for name, fn in fns.items():
            sim_mod._Recorder.prestep = fn
            c = time.process_time()
            results[name] = simulate(model, 4.0, table=table)
            cpu[name].append(time.process_time() - c)
    sim_mod._Recorder.prestep = now
    print(f"nominal model, {rounds} alternations in one process")
    print(f"{'':>8} {'pre-step call [µs], per round':>40} {'4 s simulate, sim s / CPU s (least)':>38}")
    for name in fns:
        calls = ", ".join(f"{v:.1f}" for v in per_call[name])
        print(f"{name:>8} {calls:>40} {4.0 / min(cpu[name]):>38.3f}")
    print(f"ratio before / now: pre-step call {np.median(per_call['before']) / np.median(per_call['now']):.2f} "
          f"(medians), simulate CPU {min(cpu['before']) / min(cpu['now']):.2f} (least)")
    same = all(np.array_equal(np.asarray(getattr(results["before"], f)), np.asarray(getattr(results["now"], f)))
               for f in COMPARED)
    print(f"results bit for bit the same ({', '.join(COMPARED)}): {same}")
    print(f"load average at end: {os.getloadavg()}")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=4, help="alternations of before and now")
    main(ap.parse_args().rounds)
