"""Where independent tasks run: in this process, in a pool of forked processes, or on a Dask cluster.

One small interface, :meth:`Executor.map`, serves both collectives of railwear: the variants of a sweep
(:func:`railwear.sweep.sweep`) and the load cases of one wear step (:func:`railwear.wear.averaging.average_all`).
``map`` returns the results in the order of the items, whatever order they finish in, so the numbers never
depend on the executor or on the number of workers (every task is deterministic: its seeds come from its
own inputs).

- :class:`InProcessExecutor` — one after the other, here (no parallelism, nothing to pickle).
- :class:`ForkPoolExecutor` — ``multiprocessing`` fork pool, a fresh process per task
  (``maxtasksperchild=1``: whatever a simulation keeps in memory goes back to the system with the process).
- :class:`DaskExecutor` — Dask distributed: an embedded ``LocalCluster`` (one single-threaded worker process
  per core) or an existing cluster by scheduler address, with a connection timeout instead of a hang.

:func:`load_case_executor` sets the executor of the load cases for the wear predictions run inside a
``with`` block; without one, ``RAILWEAR_SCHEDULER=ADDRESS`` sends them to that Dask cluster, and without
that ``average_all`` takes the fork pool.
"""

from __future__ import annotations

import contextlib
import contextvars
import multiprocessing
import os
import re
from typing import Any, Callable, Sequence

__all__ = ["Executor", "InProcessExecutor", "ForkPoolExecutor", "DaskExecutor", "TaskFailure",
           "load_case_executor", "current_load_case_executor", "shared_dask_executor", "SCHEDULER_ENV",
           "DEFAULT_CONNECT_TIMEOUT_S"]

#: seconds to wait for an existing Dask scheduler before giving up with a clear error (a scheduler on the
#: same network answers in milliseconds; Dask's own default of 30 s reads as a hang on the command line)
DEFAULT_CONNECT_TIMEOUT_S = 10.0
#: seconds the client waits for the scheduler of an embedded LocalCluster (it starts in this process; a
#: loaded 2-core machine can take several seconds)
LOCAL_CLUSTER_START_TIMEOUT_S = 120.0
_ADDRESS = re.compile(r"^(?:(tcp|tls|ws|wss|inproc|ucx)://)?(?:\[[0-9A-Fa-f:.]+\]|[^\s/:\[\]]+)(?::\d{1,5})?$")


class TaskFailure:
    """What :meth:`Executor.map` returns in place of a task's result when the task raised and the caller
    asked for ``return_exceptions=True``: the exception and its one-line message."""

    def __init__(self, error: BaseException):
        self.error = error
        self.message = f"{type(error).__name__}: {error}"

    def __repr__(self) -> str:
        return f"TaskFailure({self.message!r})"


def _call(fn: Callable, shared: Any, item: Any, capture: bool):
    """Run one task (module level, so that a fork pool and Dask pickle it by reference), with one BLAS
    thread (railwear._threads: no idle BLAS threads spinning on the cores the other tasks need)."""
    from railwear._threads import single_threaded_blas

    try:
        with single_threaded_blas():
            return fn(item) if shared is None else fn(shared, item)
    except Exception as exc:  # noqa: BLE001 - handed back to the caller, who decides
        if capture:
            return TaskFailure(exc)
        raise


class Executor:
    """Runs ``fn(item)`` (or ``fn(shared, item)``) for every item and returns the results in item order.

    ``on_result(index, result)`` is called in this process as each task finishes (for progress bars and
    incremental writes). With ``return_exceptions=True`` a task that raises gives a :class:`TaskFailure`
    and the others go on; otherwise the first failure is raised. Executors are context managers (the Dask
    one owns a cluster or a connection).
    """

    name = "executor"

    def map(self, fn: Callable, items: Sequence, *, shared: Any = None,
            on_result: Callable[[int, Any], None] | None = None, return_exceptions: bool = False) -> list:
        raise NotImplementedError

    def describe(self) -> str:
        return self.name

    def close(self) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class InProcessExecutor(Executor):
    """Every task in this process, one after the other."""

    name = "in-process"

    def map(self, fn, items, *, shared=None, on_result=None, return_exceptions=False) -> list:
        out = []
        for i, item in enumerate(items):
            result = _call(fn, shared, item, return_exceptions)
            out.append(result)
            if on_result is not None:
                on_result(i, result)
        return out


class ForkPoolExecutor(Executor):
    """A pool of ``workers`` forked processes, one fresh process per task (``maxtasksperchild=1``).

    Forking shares the loaded code (and the Numba functions already compiled) with the workers; ``preload``
    is called in this process first (e.g. to import the dynamics once). Needs the "fork" start method
    (Linux, macOS): :meth:`available` says whether it is there.
    """

    name = "fork pool"

    def __init__(self, workers: int, preload: Callable[[], None] | None = None):
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise ValueError(f"workers: expected a positive integer, got {workers!r}")
        self.workers = workers
        self.preload = preload

    @staticmethod
    def available() -> bool:
        return "fork" in multiprocessing.get_all_start_methods()

    def describe(self) -> str:
        return f"fork pool of {self.workers} processes"

    def map(self, fn, items, *, shared=None, on_result=None, return_exceptions=False) -> list:
        items = list(items)
        if not items:
            return []
        if self.preload is not None:
            self.preload()
        ctx = multiprocessing.get_context("fork")
        out = []
        with ctx.Pool(processes=min(self.workers, len(items)), maxtasksperchild=1) as pool:
            jobs = [pool.apply_async(_call, (fn, shared, item, return_exceptions)) for item in items]
            for i, job in enumerate(jobs):  # in item order: a failure raises here, the pool is then closed
                result = job.get()
                out.append(result)
                if on_result is not None:
                    on_result(i, result)
        return out


class DaskExecutor(Executor):
    """Tasks on a Dask distributed cluster.

    Parameters
    ----------
    address : str, optional
        Scheduler of an existing cluster (``tcp://host:8786`` or ``host:8786``). Its workers must see the
        files the tasks read and write (a shared folder). None: start an embedded ``LocalCluster`` of
        ``workers`` single-threaded worker processes (default: one per core).
    workers : int, optional
        Worker processes of the embedded cluster (ignored with ``address``).
    connect_timeout_s : float
        Give up connecting to ``address`` after this many seconds, with a ``ValueError`` naming it.
    dashboard_address : str or None
        Where the embedded cluster serves its dashboard (":8787"; ":0" picks a free port; None: none).
    """

    name = "dask"

    def __init__(self, address: str | None = None, *, workers: int | None = None,
                 connect_timeout_s: float = DEFAULT_CONNECT_TIMEOUT_S, dashboard_address: str | None = ":8787"):
        if address is not None and (not isinstance(address, str) or not _ADDRESS.match(address.strip())):
            raise ValueError(f"scheduler address: expected e.g. 'tcp://host:8786' or 'host:8786', got {address!r}")
        if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
            raise ValueError(f"workers: expected a positive integer or None, got {workers!r}")
        if not (isinstance(connect_timeout_s, (int, float)) and connect_timeout_s > 0):
            raise ValueError(f"connect_timeout_s: expected a positive number of seconds, got {connect_timeout_s!r}")
        try:
            import distributed
        except ImportError as exc:  # a dependency of railwear: only a broken install lands here
            raise ValueError("the Dask executor needs the 'distributed' package (pip install "
                             "'dask[distributed]')") from exc
        self.address = address.strip() if address else None
        self.cluster = None
        if self.address is None:
            n = workers or os.cpu_count() or 1
            self.cluster = distributed.LocalCluster(
                n_workers=n, threads_per_worker=1, processes=True, dashboard_address=dashboard_address,
                silence_logs=40)
            self.client = distributed.Client(self.cluster, timeout=LOCAL_CLUSTER_START_TIMEOUT_S)
        else:
            try:
                self.client = distributed.Client(self.address, timeout=connect_timeout_s)
            except Exception as exc:  # noqa: BLE001 - refused, timed out, or something else answered
                raise ValueError(f"scheduler address {self.address!r}: no Dask scheduler answered within "
                                 f"{connect_timeout_s:g} s ({type(exc).__name__}: {exc}); start one with 'dask scheduler' (and workers "
                                 "with 'dask worker ADDRESS'), or leave out --scheduler for a local "
                                 "cluster") from None

    @property
    def dashboard_link(self) -> str | None:
        try:
            return self.client.dashboard_link
        except Exception:  # noqa: BLE001 - no dashboard (e.g. dashboard_address=None)
            return None

    def n_workers(self) -> int:
        return len(self.client.nthreads())

    def describe(self) -> str:
        where = self.address or "embedded LocalCluster"
        return f"Dask ({where}, {self.n_workers()} workers)"

    def workers_see(self, folder) -> list[str]:
        """Addresses of the workers that cannot see ``folder`` (a shared folder is needed for results)."""
        seen = self.client.run(os.path.isdir, str(folder))
        return sorted(addr for addr, ok in seen.items() if not ok)

    def map(self, fn, items, *, shared=None, on_result=None, return_exceptions=False) -> list:
        from distributed import as_completed

        items = list(items)
        if not items:
            return []
        shared_future = None
        if shared is not None:  # sent once, not with every task
            shared_future = self.client.scatter(shared, broadcast=True, hash=False)
        futures = [self.client.submit(_call, fn, shared_future, item, return_exceptions, pure=False)
                   for item in items]
        index = {f.key: i for i, f in enumerate(futures)}
        out: list = [None] * len(items)
        try:
            for future in as_completed(futures):
                i = index[future.key]
                try:
                    result = future.result()
                except Exception as exc:  # noqa: BLE001 - e.g. the worker died (KilledWorker)
                    if not return_exceptions:
                        raise
                    result = TaskFailure(exc)
                out[i] = result
                if on_result is not None:
                    on_result(i, result)
        finally:
            self.client.cancel([f for f in futures if not f.done()])
        return out

    def close(self) -> None:
        try:
            self.client.close()
        finally:
            if self.cluster is not None:
                self.cluster.close()


_CASE_EXECUTOR: contextvars.ContextVar[Executor | None] = contextvars.ContextVar("railwear_case_executor",
                                                                                default=None)


@contextlib.contextmanager
def load_case_executor(executor: Executor | None):
    """Run the load cases of every wear step inside the ``with`` block on ``executor``.

    >>> with DaskExecutor("tcp://scheduler:8786") as ex, load_case_executor(ex):   # doctest: +SKIP
    ...     railwear.wear.predict(model, "results/collective")
    """
    if executor is not None and not isinstance(executor, Executor):
        raise ValueError(f"executor: expected a railwear.sweep Executor or None, got {type(executor).__name__}")
    token = _CASE_EXECUTOR.set(executor)
    try:
        yield executor
    finally:
        _CASE_EXECUTOR.reset(token)


def current_load_case_executor() -> Executor | None:
    """The executor set by :func:`load_case_executor`; without one, the Dask cluster named by the
    environment variable ``RAILWEAR_SCHEDULER`` (so that ``railwear run`` can spread the load cases of its
    steps over a cluster); None: the default of ``average_all`` (the fork pool)."""
    chosen = _CASE_EXECUTOR.get()
    if chosen is not None:
        return chosen
    address = os.environ.get(SCHEDULER_ENV, "").strip()
    return shared_dask_executor(address) if address else None


SCHEDULER_ENV = "RAILWEAR_SCHEDULER"  # address of a Dask scheduler for the load cases of every wear step
_SHARED: dict[str, DaskExecutor] = {}


def shared_dask_executor(address: str) -> DaskExecutor:
    """One connection per scheduler address and process, opened on first use and closed at exit (a wear
    step takes seconds; connecting for each would cost a noticeable part of it)."""
    if address not in _SHARED:
        import atexit

        try:
            executor = DaskExecutor(address)
        except ValueError as exc:  # the address came from the environment, not from --scheduler
            raise ValueError(f"environment variable {SCHEDULER_ENV} = {address!r}: {exc}; unset it to run the "
                             "load cases on the fork pool") from None
        _SHARED[address] = executor
        atexit.register(executor.close)
    return _SHARED[address]
