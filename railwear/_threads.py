"""One BLAS thread while railwear computes (issue 13).

railwear runs in parallel by processes (the load cases of a wear step, the blocks of a contact table, the
variants of a sweep), never by threads, and its hot loops are Numba kernels that call no BLAS. The few BLAS
calls it makes are small matrix-vector products (a contact patch's Gauss weights, the optional smoothing of
the wear along the arc), yet OpenBLAS starts a thread per core for them, and after each call those threads
busy-wait for ≈ 0.13 s on the other cores before they sleep (docs/performance.md, "One BLAS thread, and warm
workers"). On the 2-core machine that took a fifth of the CPU time of a short simulation, on the core the
other load-case worker needs.

:func:`single_threaded_blas` holds every BLAS library loaded in the process (threadpoolctl finds OpenBLAS,
MKL and BLIS, whichever NumPy and SciPy carry; README, "Libraries") to one thread for the duration of a
``with`` block and restores the earlier limits after it. The wear driver, every executor task and every
simulation run inside it.

It is a matter of speed only: railwear's numbers do not depend on the BLAS thread count (the irregularity's
sums, where they did, are each sample's own loop, railwear/dynamics/_irregularity_kernels.py). So a program that runs
railwear in several threads at once loses nothing but speed where the limits of overlapping blocks
interleave (how a BLAS library scopes its thread count, per process or per thread, is its own).
"""

from __future__ import annotations

import contextlib
import functools
import threading

__all__ = ["single_threaded_blas", "with_single_threaded_blas"]


_LOCAL = threading.local()  # .depth: the blocks of this thread that are running (only the outermost limits)


@contextlib.contextmanager
def single_threaded_blas():
    """Run the block with one thread in every loaded BLAS library, restored afterwards. The outermost block
    of a thread looks the libraries up (≈ 3 ms, after SciPy's own OpenBLAS is loaded, so that it is limited
    too) and sets the limit; a block nested in it costs nothing (``simulate`` → ``Simulation.advance`` →
    ``build_system`` nest three deep: 9 ms of a 0.1 s short run before)."""
    depth = getattr(_LOCAL, "depth", 0)
    if depth:
        _LOCAL.depth = depth + 1
        try:
            yield
        finally:
            _LOCAL.depth = depth
        return
    import scipy.linalg  # noqa: F401 - load SciPy's BLAS now, so that the limit covers it
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1, user_api="blas"):
        _LOCAL.depth = 1
        try:
            yield
        finally:
            _LOCAL.depth = 0


def with_single_threaded_blas(fn):
    """Decorator: ``fn`` runs inside :func:`single_threaded_blas` (its signature and docstring kept)."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        with single_threaded_blas():
            return fn(*args, **kwargs)

    return wrapper
