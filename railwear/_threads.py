"""One BLAS thread inside railwear's computations (issue 13).

railwear runs in parallel by processes (the load cases of a wear step, the blocks of a contact table, the
variants of a sweep), never by threads, and its hot loops are Numba kernels that call no BLAS. The few
BLAS calls it makes (the irregularity's sum of cosines, NumPy reductions in the profile update) are small,
yet OpenBLAS starts a thread per core for them, and after each call those threads spin for ≈ 0.13 s on
the other cores (measured in docs/performance.md, "One BLAS thread"). On the 2-core machine that is
10–20 % of the CPU time of a simulation, taken from the other worker; and OpenBLAS splits some reductions
by thread, so the results depended at round-off on the number of cores of the machine (a Dask worker, whose
nanny sets one thread, and an in-process run differed in the last digits from the third wear step on).

:func:`single_threaded_blas` limits every BLAS library loaded in the process to one thread for the
duration of a ``with`` block and restores the limits after it (threadpoolctl: it finds OpenBLAS, MKL and
BLIS whichever NumPy and SciPy carry; see README, "Libraries"). The wear driver, every executor task and
the wheelset simulation run inside it, so the numbers are the same on every machine and executor.
"""

from __future__ import annotations

import contextlib
import functools

__all__ = ["single_threaded_blas", "with_single_threaded_blas"]


@contextlib.contextmanager
def single_threaded_blas():
    """Run the block with one thread in every loaded BLAS library (restored afterwards; nests). The
    libraries are looked up at every entry (≈ 0.7 ms), so that one loaded since (SciPy's OpenBLAS comes
    with the first ``scipy.linalg`` import) is limited too."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1, user_api="blas"):
        yield


def with_single_threaded_blas(fn):
    """Decorator: ``fn`` runs inside :func:`single_threaded_blas` (its signature and docstring kept)."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        with single_threaded_blas():
            return fn(*args, **kwargs)

    return wrapper
