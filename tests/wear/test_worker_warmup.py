"""railwear.wear.worker_warmup: the driver simulates the first load case for a few steps before the fork
pool forks the workers, once per process and kind of dynamics; it changes no number (issue 13)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from railwear.wear import averaging, worker_warmup


@pytest.fixture
def fresh(monkeypatch):
    """A process that has warmed nothing yet."""
    monkeypatch.setattr(worker_warmup, "_WARMED", set())


def test_the_warm_up_simulates_once_per_kind_of_dynamics(fresh, monkeypatch, two_load_cases):
    model, profiles, tables = two_load_cases()
    runs = []
    real = averaging._case_runner

    def spy(case_model, horizon, *args, **kw):
        runner = real(case_model, horizon, *args, **kw)
        real_advance = runner.advance
        runner.advance = lambda duration: runs.append((horizon, duration, kw["load_case"].seed)) or real_advance(duration)
        return runner

    monkeypatch.setattr(averaging, "_case_runner", spy)
    assert worker_warmup.warm_workers(model, 3, profiles, tables) is True
    assert worker_warmup.warm_workers(model, 4, profiles, tables) is False  # warm already
    assert len(runs) == 1
    horizon, duration, seed = runs[0]
    assert duration == worker_warmup.WARM_UP_S and horizon >= duration
    assert seed == averaging.step_seed(11, 3)  # the first case's own seed of this step
    reduced = dataclasses.replace(model, simulation=dataclasses.replace(model.simulation, wheelset_model="reduced"))
    assert worker_warmup.warm_up_key(reduced) != worker_warmup.warm_up_key(model)
    assert worker_warmup.warm_workers(reduced, 3, profiles, tables) is True  # another kind: its own warm-up


def test_the_fork_pool_with_the_warm_up_gives_the_numbers_of_a_process_never_warmed(fresh, monkeypatch,
                                                                                   two_load_cases):
    """The reference is computed first, in this process, before any warm-up (RAILWEAR_WORKERS=0 forks
    nothing and warms nothing); a warm-up that changed any shared state (the tables, the profiles, a cache)
    would then show in the pool's numbers."""
    model, profiles, tables = two_load_cases()
    warmed = []
    real = worker_warmup.warm_workers
    monkeypatch.setattr(averaging, "warm_workers", lambda *a: warmed.append(real(*a)))
    monkeypatch.setenv(averaging.WORKERS_ENV, "0")
    here = averaging.average_all(model, 1, profiles, tables)
    assert warmed == []  # in this process: no fork, no warm-up
    monkeypatch.setenv(averaging.WORKERS_ENV, "2")
    pool = averaging.average_all(model, 1, profiles, tables)
    assert warmed == [True]
    for a, b in zip(pool, here):
        for f in dataclasses.fields(a):
            if f.name != "wall_time_s":
                np.testing.assert_array_equal(getattr(a, f.name), getattr(b, f.name), err_msg=f.name)


def test_a_failing_warm_up_raises_the_cases_own_error_and_a_stand_in_is_not_warmed(fresh, monkeypatch,
                                                                                   two_load_cases):
    """The warm-up is the first 5 ms of the first case: what fails there fails the case, so it is raised
    (never swallowed); a stand-in dynamics (no runner) is not simulated."""
    model, profiles, tables = two_load_cases()
    real = averaging._case_runner

    class Broken:
        def __init__(self, runner):
            self.runner, self.closed = runner, False

        def advance(self, duration):
            raise FloatingPointError("non-finite state or wheel-rail force")

        def close(self):
            self.closed = True
            self.runner.close()

    made = []
    monkeypatch.setattr(averaging, "_case_runner", lambda *a, **k: made.append(Broken(real(*a, **k))) or made[-1])
    monkeypatch.setenv(averaging.WORKERS_ENV, "2")
    with pytest.raises(FloatingPointError, match="non-finite"):
        averaging.average_all(model, 1, profiles, tables)
    assert len(made) == 1 and made[0].closed  # raised in this process, before any fork; the system freed
    monkeypatch.setattr(worker_warmup, "_WARMED", set())
    monkeypatch.setattr(averaging, "_case_runner", lambda *a, **k: None)  # a stand-in dynamics
    assert worker_warmup.warm_workers(model, 1, profiles, tables) is False
    assert worker_warmup.warm_workers(model, 2, profiles, tables) is False
