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


def _bench(load_module):
    sys.path.insert(0, str(BENCHMARKS))  # it imports bench_dynamics beside it
    try:
        return load_module(BENCHMARKS / "bench_issue13.py", "_bench_issue13")
    finally:
        sys.path.remove(str(BENCHMARKS))


def test_the_benchmarks_solve_timer_times_the_solve(model_factory, cone, load_module):
    bench = _bench(load_module)
    with bench._SolveTimer() as timer:
        simulate(model_factory(), 0.05, **cone(0.05))
    assert timer.cpu > 0.0
    assert rk44.solve_rk44.__name__ == "solve_rk44"  # restored on exit


@pytest.mark.parametrize("kind, name", [("elastic", "wheelset_force_packed"), ("reduced", "reduced_force_packed")])
def test_the_benchmarks_call_capture_sees_the_runs_force_calls(model_factory, cone, load_module, kind, name):
    """bench_issue13's cost split replays a run's own force calls: its capture (patched into
    railwear.dynamics._packed, where the force functions take their kernel when they are made) must see every
    call of the run, at the RK44 stage times in order, and be undone on exit."""
    import numpy as np

    import railwear.dynamics._packed as P

    bench = _bench(load_module)
    real = getattr(P, name)
    with bench._CallCapture(name, 10_000) as cap:
        r = simulate(model_factory(wheelset_model=kind, y0=0.001), 0.04, **cone(0.05))
    assert getattr(P, name) is real
    t, q, qd = cap.arrays()
    h = r.time_step
    steps = int(round(r.duration / h))
    assert t.size >= 4 * steps and q.shape[0] == t.size == qd.shape[0]
    stages = (np.arange(4 * steps) // 4 + np.tile([0.0, 0.5, 0.5, 1.0], steps)) * h
    assert np.allclose(t[:4 * steps], stages, rtol=0, atol=1e-12)
    assert np.ptp(q[:4 * steps, 0 if kind == "reduced" else 1]) > 1e-6  # the states move: not one state repeated
