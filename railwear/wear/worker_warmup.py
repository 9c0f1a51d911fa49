"""Warm the driver process once before the fork pool forks the load-case workers (issue 13).

Every load case of a wear step runs in a freshly forked worker (railwear.sweep.executors.ForkPoolExecutor,
``maxtasksperchild=1``). A child inherits what its parent has loaded, and nothing else: the first
simulation in a child of a parent that has never simulated loads every Numba kernel of the dynamics from the
on-disk cache and imports Exudyn, ≈ 0.5 CPU s (measured in docs/performance.md, "Warm workers"), and the
nominal model forks two children at each of its ≈ 380 steps. So before the first fork the driver runs the
first load case's own code path for a few RK44 steps (:data:`WARM_UP_S`) in its own process, once per process
and per kind of dynamics (:func:`warm_up_key`); every later child inherits the loaded kernels.

The warm-up computes nothing that the run uses: its result is thrown away, and the numbers of every case
are the same with and without it (tests/wear/test_worker_warmup.py compares them bit for bit). If the
warm-up itself fails, the step goes on unwarmed: the case that would fail the same way fails in its worker
with the wear step and the load case named (railwear.wear.averaging.average_case), and nothing is hidden.
"""

from __future__ import annotations

import dataclasses

from railwear.wear import _adapters as adapters
from railwear.wear.case_model import case_model

__all__ = ["WARM_UP_S", "warm_up_key", "warm_workers"]

#: simulated time of the warm-up [s]: a few RK44 steps (five at the elastic wheelset's 1 ms), enough to call
#: every kernel of a run (the force at all four stages, the deposits, the pre-step and the result assembly)
WARM_UP_S = 0.005

_WARMED: set[tuple] = set()  # the kinds of dynamics this process has warmed


def warm_up_key(model) -> tuple:
    """The kind of dynamics of ``model`` (which compiled kernels a case calls): the vehicle kind, the
    wheelset model, the deposit quadrature, whether a wheel surface or a vertical track is simulated."""
    vehicle = getattr(model, "vehicle", None)
    sim = model.simulation
    roundness = getattr(model, "roundness", None)
    return (getattr(vehicle, "kind", "wheelset"), getattr(sim, "wheelset_model", "elastic"),
            getattr(sim, "deposit_quadrature", "stages"), roundness is not None,
            getattr(model.track, "flexibility", None) is not None)


def warm_workers(model, step: int, wheel_profiles, tables) -> bool:
    """The fork pool's ``preload`` for the load cases of wear step ``step``: import the dynamics
    (:func:`railwear.wear._adapters.preload_dynamics`) and, the first time this process meets this kind of
    dynamics, run the first load case for :data:`WARM_UP_S` on the step's profiles and tables. Returns True
    when it simulated (False: already warm, a stand-in dynamics, or the warm-up failed)."""
    adapters.preload_dynamics()
    if not model.load_cases:
        return False
    key = warm_up_key(model)
    if key in _WARMED:
        return False
    _WARMED.add(key)  # once, whether or not it succeeds: a failing warm-up is not retried at every step
    from railwear.wear import averaging  # noqa: PLC0415 - averaging imports this module's caller

    case = model.load_cases[0]
    case_m = case_model(model, case)
    reverse = case.direction == "reverse"
    base_seed = case.seed if case.seed is not None else case_m.track.irregularity.seed
    run_case = dataclasses.replace(case, seed=averaging.step_seed(base_seed, step))
    profiles = (wheel_profiles[1], wheel_profiles[0]) if reverse else tuple(wheel_profiles)
    try:
        case_tables, rail_kw = averaging._rail_class_tables(case_m, case, tables, reverse)
        table = case_tables["reverse" if reverse else "forward"]
        runner = averaging._case_runner(case_m, 2.0 * WARM_UP_S, tables, reverse, load_case=run_case,
                                        wheel_profiles=profiles, table=table, **rail_kw)
    except Exception:  # noqa: BLE001 - the case itself reports it, with its step and name (module docstring)
        return False
    if runner is None:  # a stand-in dynamics (tests): nothing compiled to warm
        return False
    try:
        runner.advance(WARM_UP_S)
    except Exception:  # noqa: BLE001 - as above
        return False
    finally:
        runner.close()
    return True
