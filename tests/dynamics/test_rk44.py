"""railwear/dynamics/rk44.py: the one RK44 solve of every built system.

The wheelset, the reduced wheelset and the vehicle run through ``solve_recorded``, which calls ``solve_rk44``
through its own module. The benchmarks time the solve by patching that name (benchmarks/bench_issue13.py,
benchmarks/bench_vehicle.py): until 2026-12-18 they patched it in railwear.dynamics.simulate and
railwear.vehicle.simulate, where it no longer was, and both failed with an AttributeError that no test saw.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

import railwear.dynamics.rk44 as rk44
from railwear.dynamics import simulate

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"


@pytest.fixture
def counted_solve(monkeypatch):
    calls = []
    real = rk44.solve_rk44

    def counting(*a, **kw):
        calls.append(a[1])  # the settings handed to Exudyn's solver
        return real(*a, **kw)

    monkeypatch.setattr(rk44, "solve_rk44", counting)
    return calls


@pytest.mark.parametrize("kind", ["elastic", "reduced"])
def test_every_wheelset_model_solves_through_rk44(model_factory, cone, kind, counted_solve):
    r = simulate(model_factory(wheelset_model=kind), 0.05, **cone(0.05))
    assert r.status == "ok"
    assert len(counted_solve) == 1


def _load(path: Path, name: str):
    """A module from its file, under a name of its own (not ``conftest``, which several test folders share)."""
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_vehicle_solves_through_rk44(counted_solve):
    from railwear.vehicle import simulate_vehicle

    vehicle_tests = _load(Path(__file__).resolve().parents[1] / "vehicle" / "conftest.py", "_vehicle_conftest")
    r = simulate_vehicle(vehicle_tests.vehicle_model(kind="bogie"), 0.02)  # the Manchester bogie
    assert r.status == "ok"
    assert len(counted_solve) == 1


def test_the_benchmarks_solve_timer_times_the_solve(model_factory, cone):
    sys.path.insert(0, str(BENCHMARKS))  # it imports bench_dynamics beside it
    try:
        bench = _load(BENCHMARKS / "bench_issue13.py", "_bench_issue13")
    finally:
        sys.path.remove(str(BENCHMARKS))
    with bench._SolveTimer() as timer:
        simulate(model_factory(), 0.05, **cone(0.05))
    assert timer.cpu > 0.0
    assert rk44.solve_rk44.__name__ == "solve_rk44"  # restored on exit
