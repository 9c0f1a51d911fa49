"""railwear/dynamics/rk44.py: the one RK44 solve of every built system.

The wheelset and the reduced wheelset (here) and the vehicle (tests/vehicle/test_vehicle_run.py) run through
``solve_recorded``, which calls ``solve_rk44`` through its own module. The benchmarks time the solve by
patching that name (benchmarks/bench_issue13.py, benchmarks/bench_vehicle.py): until 2026-12-18 they patched it
in railwear.dynamics.simulate and railwear.vehicle.simulate, where it no longer was, and both failed with an
AttributeError that no test saw.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

import railwear.dynamics.rk44 as rk44
from railwear.dynamics import simulate

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"


@pytest.mark.parametrize("kind", ["elastic", "reduced"])
def test_every_wheelset_model_solves_through_rk44(model_factory, cone, kind, counted_rk44_solves):
    r = simulate(model_factory(wheelset_model=kind), 0.05, **cone(0.05))
    assert r.status == "ok"
    assert len(counted_rk44_solves) == 1


def test_the_benchmarks_solve_timer_times_the_solve(model_factory, cone, load_module):
    sys.path.insert(0, str(BENCHMARKS))  # it imports bench_dynamics beside it
    try:
        bench = load_module(BENCHMARKS / "bench_issue13.py", "_bench_issue13")
    finally:
        sys.path.remove(str(BENCHMARKS))
    with bench._SolveTimer() as timer:
        simulate(model_factory(), 0.05, **cone(0.05))
    assert timer.cpu > 0.0
    assert rk44.solve_rk44.__name__ == "solve_rk44"  # restored on exit
