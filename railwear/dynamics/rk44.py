"""Exudyn's RK44 solve as railwear runs it, for the single wheelset and the vehicle alike.

The settings (no end-of-step acceleration call: one force call per stage, Lie-group integration of the
rotation vectors, optional text solution file for ``SolutionViewer``) and the solve (Exudyn's console
warning about per-step allocations — the Python lists of the force user function, measured in
docs/dynamics.md — switched off for this solve only).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Callable

from .stepsize import STEP_COUNT_SLACK

__all__ = ["rk44_settings", "solve_rk44", "step_counts"]

NO_ALLOCATION_WARNING = 2**62  # Exudyn's allocation-count threshold: never reached, so never warned


def rk44_settings(n_steps: int, time_step: float, solution_file=None, solution_period: float = 0.0):
    """``exudyn.SimulationSettings`` for ``n_steps`` RK44 steps of ``time_step`` [s]; a solution file is
    written every ``solution_period`` [s] when ``solution_file`` is given."""
    import exudyn as exu

    s = exu.SimulationSettings()
    s.timeIntegration.numberOfSteps = n_steps
    s.timeIntegration.endTime = n_steps * time_step
    s.timeIntegration.verboseMode = 0
    s.timeIntegration.explicit.computeEndOfStepAccelerations = False  # no extra force call per step
    s.timeIntegration.explicit.useLieGroupIntegration = True
    if solution_file is not None:
        path = Path(solution_file)
        path.parent.mkdir(parents=True, exist_ok=True)
        s.solution.file.write = True
        s.solution.file.name = str(path)
        s.solution.file.writePeriod = solution_period
        s.solution.file.binary = False
        s.solution.file.export.accelerations = False
    else:
        s.solution.file.write = False
    return s


def solve_rk44(mbs, settings, failure: Callable[[Exception], Exception]) -> bool:
    """Solve ``mbs`` with RK44; an exception from inside (Exudyn wraps user-function exceptions in
    ``exu.ModelError``) is re-raised as ``failure(exc)``. Returns Exudyn's success flag."""
    import exudyn as exu
    import exudyn.solver as exu_solver

    check_alloc = getattr(exu_solver, "solverCheckMemoryAllocationsThreshold", None)
    exu_solver.solverCheckMemoryAllocationsThreshold = NO_ALLOCATION_WARNING
    try:
        return exu.SolveDynamic(mbs, settings, solverType=exu.DynamicSolverType.RK44, showHints=False,
                                showCausingItems=False)
    except Exception as exc:
        raise failure(exc) from exc
    finally:
        if check_alloc is not None:
            exu_solver.solverCheckMemoryAllocationsThreshold = check_alloc


def step_counts(duration: float, time_step: float, output_interval: float) -> tuple[int, int]:
    """(number of RK44 steps covering ``duration`` [s] at ``time_step`` [s], steps per recorded output at
    ``output_interval`` [s]); both at least 1 (``STEP_COUNT_SLACK`` absorbs round-off of duration/step)."""
    n_steps = max(1, int(math.ceil(duration / time_step - STEP_COUNT_SLACK)))
    every = max(1, int(round(output_interval / time_step)))
    return n_steps, every


def solve_recorded(system, duration: float, recorder, failure: Callable[[Exception], Exception], solution_file,
                   solution_interval):
    """The run of a built system (the wheelset, the reduced wheelset, a vehicle): ``recorder(n_steps, every)``
    (its class of rows) becomes Exudyn's pre-step function, then RK44 over ``duration`` [s] at the system's
    pinned step (:func:`step_counts`, :func:`rk44_settings`, :func:`solve_rk44`). Returns (the recorder,
    Exudyn's success flag, the number of steps)."""
    h = system.step.time_step
    n_steps, every = step_counts(duration, h, system.output_interval)
    rec = recorder(n_steps, every)
    system.mbs.SetPreStepUserFunction(rec.prestep)
    s = rk44_settings(n_steps, h, solution_file, solution_interval or system.output_interval)
    return rec, solve_rk44(system.mbs, s, failure), n_steps
