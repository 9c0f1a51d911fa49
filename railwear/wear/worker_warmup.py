"""Warm the driver process once before the fork pool forks the load-case workers (issue 13).

Every load case of a wear step runs in a freshly forked worker (railwear.sweep.executors.ForkPoolExecutor,
``maxtasksperchild=1``). A child inherits what its parent has loaded, and nothing else: the first
simulation in a child of a parent that has never simulated loads the dynamics' Numba kernels from the
on-disk cache and imports Exudyn (docs/performance.md, "One BLAS thread, and warm workers"), and the nominal
model forks two children at each of its ≈ 380 steps. So before the first fork the driver runs the first
load case's own code path for a few RK44 steps (:data:`WARM_UP_S`) in its own process, once per process and
per kind of dynamics (:func:`warm_up_key`); every later child inherits the loaded kernels.

The warm-up computes nothing that the run uses: its result is thrown away, and the numbers of every case
are the same with and without it (tests/wear/test_worker_warmup.py, against a reference computed before
any warm-up). It is the first :data:`WARM_UP_S` of the first case itself — the same model, seed, initial
state, profiles and table (railwear.wear.averaging.case_setup) — so an error it meets is the error that
case would meet in its worker at the same instant: it is raised, here, at once.

Not warmed (their workers load the kernels themselves, as before): ``[wear].wear_wheelset = "all"``
(railwear/wear/all_wheelsets.py runs its own collective), and a run whose load cases go to Dask or stay
in this process (``RAILWEAR_WORKERS=0``): nothing is forked there.
"""

from __future__ import annotations

from railwear.wear import _adapters as adapters
from railwear.wear.case_model import case_model

__all__ = ["WARM_UP_S", "warm_up_key", "warm_workers"]

#: simulated time of the warm-up [s]: a few RK44 steps (five at the elastic wheelset's 1 ms), enough to call
#: every kernel of a run (the force at all four stages, the deposits, the pre-step and the result assembly)
WARM_UP_S = 0.005

_WARMED: set[tuple] = set()  # the kinds of dynamics this process has warmed


def warm_up_key(model) -> tuple:
    """The kind of dynamics of ``model``, i.e. which compiled kernels its cases call: the vehicle kind, the
    wheelset model, the deposit quadrature, the [roundness] mode and its vertical track (none, lumped or
    network), and whether the track is flexible (``[track.flexibility]``)."""
    vehicle = getattr(model, "vehicle", None)
    sim = model.simulation
    roundness = getattr(model, "roundness", None)
    return (getattr(vehicle, "kind", "wheelset"), getattr(sim, "wheelset_model", "elastic"),
            getattr(sim, "deposit_quadrature", "stages"), getattr(roundness, "mode", None),
            type(getattr(roundness, "track", None)).__name__,  # rigid (NoneType), lumped or network track
            getattr(model.track, "flexibility", None) is not None)


def warm_workers(model, step: int, wheel_profiles, tables) -> bool:
    """The fork pool's ``preload`` for the load cases of wear step ``step``: import the dynamics
    (:func:`railwear.wear._adapters.preload_dynamics`) and, the first time this process meets this kind of
    dynamics, run the first load case for :data:`WARM_UP_S` on the step's profiles and tables. Returns True
    when it simulated (False: already warm, no load case, or a stand-in dynamics). An exception of the
    simulation is raised (the module docstring says why it is the case's own)."""
    adapters.preload_dynamics()
    if not model.load_cases:
        return False
    key = warm_up_key(model)
    if key in _WARMED:
        return False
    from railwear.wear import averaging  # noqa: PLC0415 - averaging imports this module

    case = model.load_cases[0]
    case_m = case_model(model, case)
    setup = averaging.case_setup(case_m, case, step, wheel_profiles, tables)
    runner = averaging._case_runner(case_m, 2.0 * WARM_UP_S, tables, setup.reverse, load_case=setup.run_case,
                                    wheel_profiles=setup.profiles, table=setup.table, **setup.rail_kw)
    _WARMED.add(key)  # once, also when the dynamics is a stand-in (nothing compiled to warm then)
    if runner is None:
        return False
    try:
        runner.advance(WARM_UP_S)
    finally:
        runner.close()
    return True
