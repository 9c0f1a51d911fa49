"""Cost of one patch's deposit parts in jitted loops (CPU µs per call): the line-energy deposit onto the wheel
nodes for three node counts, the wheel's line energy and line wear as the force kernel books them (one walk,
``deposit_line_pair``, for either side sign) beside the two single deposits they replace, the rail-side deposit
(energy + wear onto 1,179 nodes, one walk), the energy law over the 16×16 FASTSIM cells, and FASTSIM 16×16 itself
for scale (railwear/dynamics/_deposit.py, _wear_cells.py).
Synthetic patch: a = 6 mm, b = 5 mm, 16 strips, uniform nodes; the least of 5 timings of 20,000 calls.
Record `uptime` with the figures (docs/performance.md).

    PYTHONPATH=. .venv/bin/python benchmarks/bench_deposit.py
"""

from __future__ import annotations

import os
import time

import numba
import numpy as np

import _timing  # noqa: F401  (drops this script's cached loops compiled against other kernel sources)
from railwear.contact._kernels import fastsim_kernel, flexibility_kernel
from railwear.dynamics._deposit import deposit_line_energy, deposit_line_pair, deposit_rail_patch
from railwear.dynamics._wear_cells import LAW_ENERGY, patch_wear

A, B = 6e-3, 5e-3  # semi-axes of the synthetic patch [m]
N_LOAD = 8e4  # normal force [N]
V = 30.0  # speed [m/s]
CELLS = 16  # FASTSIM cells per direction
CALLS = 20_000
REPEATS = 5
PROFILE_LENGTH = 0.15  # wheel-profile arc length the nodes cover [m]
RAIL_NODES = 1179
WEAR = (LAW_ENERGY, 1.8e-13, 0.0, 1.0, 7800.0, 2.75e9, 0.0, 0.0, 0.0, 0.0)  # the car model's energy law


@numba.njit(cache=True)
def _loop_wheel(n, s_nodes, s_c, b, nyc, strip, power, dep):
    for k in range(n):
        deposit_line_energy(s_nodes, s_c + 1e-7 * (k % 7), 1.0, b, nyc, strip, power, 1e-4, dep)


@numba.njit(cache=True)
def _loop_wheel_pair(n, s_nodes, s_c, sigma, b, nyc, strip, power, strip_wear, wear_rate, dep, dep_wear):
    for k in range(n):
        deposit_line_pair(s_nodes, s_c + 1e-7 * (k % 7), sigma, b, nyc, strip, power, strip_wear, wear_rate, 1e-4,
                          dep, dep_wear)


@numba.njit(cache=True)
def _loop_wheel_two(n, s_nodes, s_c, sigma, b, nyc, strip, power, strip_wear, wear_rate, dep, dep_wear):
    for k in range(n):  # the two single deposits the pair replaced (issue 13)
        deposit_line_energy(s_nodes, s_c + 1e-7 * (k % 7), sigma, b, nyc, strip, power, 1e-4, dep)
        deposit_line_energy(s_nodes, s_c + 1e-7 * (k % 7), sigma, b, nyc, strip_wear, wear_rate, 1e-4, dep_wear)


@numba.njit(cache=True)
def _loop_rail(n, nodes, dep, y_r, b, nyc, strip, power, strip_wear, wear_rate):
    for k in range(n):
        deposit_rail_patch(nodes, dep, y_r, 1.0, b, nyc, strip, power, strip_wear, wear_rate, 1e-4)


@numba.njit(cache=True)
def _loop_wear(n, law, beta, severe_pd, severe_f, rho, hardness, ka, kb, kc, kd, a, b, load, nx, ny, px, py, pd,
               strip_wear):
    acc = 0.0
    for _ in range(n):
        acc += patch_wear(law, beta, severe_pd, severe_f, rho, hardness, ka, kb, kc, kd, a, b, load, 0.4, 0, V, nx, ny,
                          px, py, pd, strip_wear)
    return acc


@numba.njit(cache=True)
def _loop_fastsim(n, a, b, load, nx, ny, px, py, pd, strip, fs, flex):
    for _ in range(n):
        fastsim_kernel(a, b, load, 1e-3, 5e-4, 0.1, 0.4, flex[0], flex[1], flex[2], V, nx, ny, 0, px, py, pd, strip,
                       fs)


def _per_call(fn) -> float:
    """Least CPU µs per call of fn(n) over REPEATS timings of CALLS calls, after a warm-up."""
    fn(10)
    best = float("inf")
    for _ in range(REPEATS):
        c = time.process_time()
        fn(CALLS)
        best = min(best, time.process_time() - c)
    return best / CALLS * 1e6


def main() -> None:
    load = os.getloadavg()
    print(f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}; CPU µs per call, patch a = {A * 1e3:g} mm, "
          f"b = {B * 1e3:g} mm, {CELLS} strips")
    strip = np.abs(np.sin(np.arange(CELLS))) + 0.1
    for n_nodes in (1496, 400, 160):
        s = np.linspace(0.0, PROFILE_LENGTH, n_nodes)
        dep = np.zeros(n_nodes)
        us = _per_call(lambda n: _loop_wheel(n, s, 0.07, B, CELLS, strip, 500.0, dep))
        print(f"  wheel line-energy deposit, {n_nodes:5d} nodes over {PROFILE_LENGTH * 1e3:.0f} mm   {us:7.3f}")
    s = np.linspace(0.0, PROFILE_LENGTH, 1496)
    dep = np.zeros((2, s.size))
    for sigma in (1.0, -1.0):
        for name, loop in (("one walk (pair)", _loop_wheel_pair), ("two single walks", _loop_wheel_two)):
            us = _per_call(lambda n: loop(n, s, 0.07, sigma, B, CELLS, strip, 500.0, strip * 1e-12, 1e-12, dep[0],
                                          dep[1]))
            print(f"  wheel energy + wear, 1496 nodes, sigma {sigma:+.0f}, {name:17s} {us:7.3f}")
    rail = np.zeros((2, RAIL_NODES))
    rail[0] = np.linspace(0.0, 0.12, RAIL_NODES)
    rail[1] = np.linspace(-0.04, 0.04, RAIL_NODES)
    rail_dep = np.zeros((2, RAIL_NODES))
    us = _per_call(lambda n: _loop_rail(n, rail, rail_dep, 0.0, B, CELLS, strip, 500.0, strip * 1e-12, 1e-12))
    print(f"  rail deposit (energy + wear), {RAIL_NODES} nodes                  {us:7.3f}")
    px, py, pd = (np.zeros((CELLS, CELLS)) for _ in range(3))
    sp, fs, flex = np.zeros(CELLS), np.zeros(4), np.empty(3)
    flexibility_kernel(A, B, 8.0e10, 0.3, flex)
    us_fs = _per_call(lambda n: _loop_fastsim(n, A, B, N_LOAD, CELLS, CELLS, px, py, pd, sp, fs, flex))
    us = _per_call(lambda n: _loop_wear(n, *WEAR, A, B, N_LOAD, CELLS, CELLS, px, py, pd, sp))
    print(f"  energy law over the {CELLS}x{CELLS} cells                          {us:7.3f}")
    print(f"  FASTSIM {CELLS}x{CELLS} (for scale)                                 {us_fs:7.3f}")


if __name__ == "__main__":
    main()
