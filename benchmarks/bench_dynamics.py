"""Speed of railwear.dynamics: simulated seconds per wall second for the nominal wheelset.

S1002 on 60E1 1:40, 30 m/s, FASTSIM 20×20 on every patch, the yaw-stiff suspension of the example,
3 mm initial shift. Cost split: the same model with the contact force disabled (the floor: Exudyn's
RK44 and the Python user-function calls), and the kernels' own costs (table lookup, Hertz, FASTSIM)
timed in jitted loops times the number of calls made. Target: ≥ 2× real time (stretch 5×).

    python benchmarks/bench_dynamics.py
"""

from __future__ import annotations

import time

import numba
import numpy as np

import _timing  # noqa: F401  (drops this script's cached loops compiled against other kernel sources)
from railwear.contact._kernels import fastsim_kernel, flexibility_kernel, hertz_from_approach_kernel
from railwear.dynamics import build_system, simulate
from railwear.geometry._kernels import lookup_contact
from railwear.model import model_from_dict

DURATION = 4.0  # simulated seconds per timing run [s]
TARGET = 2.0  # required speed [simulated s per wall s] (the task's target)
STRETCH = 5.0  # stretch goal [simulated s per wall s]
CALLS_PER_STEP = 4.5  # RK44: 4 stages + 1 recorder evaluation per output row (every 2nd step here)


def nominal_model(cells: int = 20):
    return model_from_dict({
        "model": {"name": "nominal"},
        "wheelset": {"mass_kg": 1813.0, "roll_inertia_kg_m2": 1120.0, "spin_inertia_kg_m2": 112.0,
                     "yaw_inertia_kg_m2": 1120.0, "vertical_load_N": 100000.0},
        "suspension": {"lateral_stiffness_N_per_m": 1.0e6, "lateral_damping_Ns_per_m": 1.0e4,
                       "yaw_stiffness_Nm_per_rad": 4.0e6, "yaw_damping_Nms_per_rad": 1.0e4},
        "contact": {"fastsim_cells_x": cells, "fastsim_cells_y": cells},
        "simulation": {"speed_m_per_s": 30.0, "initial_lateral_shift_m": 0.003},
    })


@numba.njit(cache=True)
def _loop_lookup(n, y_start, y_step, roll, elev, data, out_p, out_r):
    acc = 0.0
    for i in range(n):
        lookup_contact(y_start, y_step, roll, elev, data, -0.005 + 0.01 * (i % 1000) / 1000.0, out_p, out_r)
        acc += out_r[0]
    return acc


@numba.njit(cache=True)
def _loop_hertz(n, out):
    acc = 0.0
    for i in range(n):
        hertz_from_approach_kernel(1e-4 * (1.0 + 1e-6 * i), 1.1, 1.7, 1.15e11, out)
        acc += out[0]
    return acc


@numba.njit(cache=True)
def _loop_fastsim(n, nx, ny, px, py, pd, sp, fl, out):
    acc = 0.0
    for i in range(n):
        flexibility_kernel(6e-3, 4.5e-3, 8.08e10, 0.3, fl)
        fastsim_kernel(6e-3, 4.5e-3, 6e4, 1e-4 * (1 + 1e-6 * i), 2e-4, 0.05, 0.4, fl[0], fl[1], fl[2], 30.0,
                       nx, ny, 0, px, py, pd, sp, out)
        acc += out[0]
    return acc


def _per_call(fn, *args, n=200_000):
    fn(10, *args)
    t0 = time.perf_counter()
    fn(n, *args)
    return (time.perf_counter() - t0) / n


def main():
    model = nominal_model()
    system = build_system(model, duration=DURATION)  # builds the table once; reused below
    table = system.table
    simulate(model, 0.02, table=table)  # warm up (Numba cache, Exudyn)

    t0 = time.perf_counter()
    r = simulate(model, DURATION, table=table)
    wall = time.perf_counter() - t0
    t0 = time.perf_counter()
    simulate(model, DURATION, table=table, contact=False)
    wall_floor = time.perf_counter() - t0

    steps = int(round(r.duration / r.time_step))
    calls = steps * CALLS_PER_STEP
    patches = float(np.mean(np.sum(r.normal_force > 0, axis=(1, 2))))
    b = system.buffers
    out_p = np.empty((2, 2, b["data"].shape[-1]))
    t_lookup = _per_call(_loop_lookup, b["y_start"], b["y_step"], b["roll"], b["elev"], b["data"], out_p, np.empty(2))
    t_hertz = _per_call(_loop_hertz, np.empty(4))
    t_fast = _per_call(_loop_fastsim, 20, 20, np.empty((20, 20)), np.empty((20, 20)), np.empty((20, 20)),
                       np.empty(20), np.empty(3), np.empty(4), n=20_000)
    contact = wall - wall_floor  # measured cost of the wheel-rail force (kernels + their glue)
    est = {
        "table lookup": calls * t_lookup,
        "Hertz": calls * patches * t_hertz,
        "FASTSIM 20x20 + flexibilities": calls * patches * t_fast,
    }

    print(f"nominal wheelset S1002/60E1 1:40, 30 m/s, FASTSIM 20x20, {DURATION:g} s simulated")
    print(f"RK44 step {r.time_step * 1e3:.3f} ms ({r.limiting_mode} limited), {steps} steps, "
          f"{CALLS_PER_STEP} kernel calls/step, {patches:.2f} loaded patches per call")
    print(f"{'quantity':46s} {'value':>10s} {'target':>8s} {'ratio':>7s}")
    speed = r.duration / wall
    print(f"{'simulated s per wall s':46s} {speed:10.2f} {TARGET:8.1f} {speed / TARGET:7.2f}")
    print(f"{'  against the stretch target':46s} {speed:10.2f} {STRETCH:8.1f} {speed / STRETCH:7.2f}")
    print(f"{'floor: contact force disabled, sim s/wall s':46s} {r.duration / wall_floor:10.2f}")
    print(f"{'wall time of the run [s]':46s} {wall:10.3f} {'share':>8s}")
    print(f"{'  solver + Python user-function calls (floor)':46s} {wall_floor:10.3f} {wall_floor / wall:8.1%}")
    print(f"{'  wheel-rail force (run - floor)':46s} {contact:10.3f} {contact / wall:8.1%}")
    for name, c in est.items():
        print(f"{'    ' + name + ' (timing x calls)':46s} {c:10.3f} {c / wall:8.1%}")
    rest = contact - sum(est.values())
    print(f"{'    rest: creepages, deposit, glue':46s} {rest:10.3f} {rest / wall:8.1%}"
          + ("   (<0: loop timings over-estimate)" if rest < 0 else ""))
    print(f"{'per call: lookup / Hertz / FASTSIM [us]':42s} {t_lookup * 1e6:6.2f} / {t_hertz * 1e6:5.2f} / "
          f"{t_fast * 1e6:6.2f}")


if __name__ == "__main__":
    main()
