"""Timing helper shared by the benchmark scripts (not part of the package).

Importing it also guards the scripts' own compiled loops: a ``@numba.njit(cache=True)`` loop of a script
inlines railwear's kernels, and Numba keeps its cache file in ``benchmarks/__pycache__`` keyed only on the
script's own source, so after a change of a kernel (say railwear/dynamics/_deposit.py) the loop would go on
timing the old kernel. Those cache files are removed here when they were written under another
``railwear._cache_guard.cache_key`` (the key over every kernel source; ``sweep_in_tree``).
"""

from __future__ import annotations

import time
from pathlib import Path

from railwear._cache_guard import sweep_in_tree

sweep_in_tree(Path(__file__).resolve().parent)


def least_cpu_s(fn, repeats: int = 3) -> float:
    """The least CPU time [s] of ``repeats`` calls of ``fn()`` (time.process_time: the machines are shared,
    and the least of several runs is the one the other jobs disturbed least)."""
    best = float("inf")
    for _ in range(repeats):
        t0 = time.process_time()
        fn()
        best = min(best, time.process_time() - t0)
    return best
