"""railwear._threads: one BLAS thread inside railwear's computations, restored after (issue 13). The
limit is observed from inside the code it wraps (threadpoolctl's own report), on whatever BLAS the
installed NumPy and SciPy carry."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from threadpoolctl import threadpool_info, threadpool_limits

import railwear
from railwear._threads import single_threaded_blas, with_single_threaded_blas
from railwear.sweep import InProcessExecutor

REPO = Path(__file__).resolve().parents[1]


def _two_threads_reachable() -> bool:
    with threadpool_limits(limits=2, user_api="blas"):
        return 2 in _blas_threads()


#: on a machine with one core (or OPENBLAS_NUM_THREADS=1) no BLAS reaches two threads, and these tests could
#: not tell a working limit from none
needs_two = pytest.mark.skipif("not _two_threads_reachable()", reason="BLAS cannot run two threads here")


def _blas_threads() -> list[int]:
    import scipy.linalg  # noqa: F401 - SciPy's own OpenBLAS is loaded with it

    return [lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"]


@needs_two
def test_a_block_runs_with_one_blas_thread_and_the_limit_is_restored():
    with threadpool_limits(limits=2, user_api="blas"):
        before = _blas_threads()
        assert before, "no BLAS library found: NumPy without BLAS?"
        with single_threaded_blas():
            assert _blas_threads() == [1] * len(before)
            with single_threaded_blas():  # nests
                assert _blas_threads() == [1] * len(before)
            assert _blas_threads() == [1] * len(before)
        assert _blas_threads() == before


@needs_two
def test_the_decorator_keeps_the_function_and_limits_its_call():
    @with_single_threaded_blas
    def inside(x):
        """doc"""
        return x, _blas_threads()

    assert inside.__name__ == "inside" and inside.__doc__ == "doc"
    with threadpool_limits(limits=2, user_api="blas"):
        outer = _blas_threads()
        value, seen = inside(3)
        assert value == 3 and set(seen) == {1}
        assert _blas_threads() == outer  # restored


@needs_two
def test_every_executor_task_runs_with_one_blas_thread():
    with threadpool_limits(limits=2, user_api="blas"):
        seen = InProcessExecutor().map(lambda item: (item, _blas_threads()), [7, 8])
    assert [s[0] for s in seen] == [7, 8]
    assert all(set(s[1]) == {1} for s in seen)


@needs_two
def test_the_simulation_builds_and_runs_with_one_blas_thread(monkeypatch):
    """The irregularity's sum of cosines (a BLAS matrix-vector product) is the simulation's one BLAS call:
    it runs with one thread whatever the caller's limit."""
    from railwear.dynamics import system

    seen = []
    real = system.sample_irregularity

    def spy(*args, **kwargs):
        seen.append(_blas_threads())
        return real(*args, **kwargs)

    monkeypatch.setattr(system, "sample_irregularity", spy)
    model = railwear.load_model(REPO / "models" / "quick.toml")
    with threadpool_limits(limits=2, user_api="blas"):
        res = railwear.dynamics.simulate(model, 0.003)
    assert seen and all(set(s) == {1} for s in seen)
    assert np.all(np.isfinite(res.lateral_shift))


@needs_two
def test_the_track_of_a_simulation_is_the_same_whatever_the_callers_blas_threads(monkeypatch):
    """Fails before this change: OpenBLAS split the irregularity's matrix-vector product between its
    threads, and the rows after an uneven split were summed in another grouping, so the track (and every
    number after it) differed in the last bits between a caller with one BLAS thread (a Dask worker: its
    nanny sets one) and one with two (a 2-core machine's default). Checked with the BLAS limit switched
    off: each sample's own sum (railwear/dynamics/_irregularity_kernels.py) holds on its own. 9.5 s is the wear step's
    horizon of the bundled models (settling 0.5 + at most 8 + one chunk); its 4,106 rows split unevenly."""
    import contextlib

    import railwear._threads as threads

    monkeypatch.setattr(threads, "single_threaded_blas", contextlib.nullcontext)
    from railwear.dynamics import build_system

    model = railwear.load_model(REPO / "models" / "quick.toml")
    tracks = []
    for threads in (1, 2):
        with threadpool_limits(limits=threads, user_api="blas"):
            tracks.append(np.array(build_system(model, duration=9.5).irregularity.values))
    assert tracks[0].shape[0] > 4000
    np.testing.assert_array_equal(tracks[0], tracks[1])


@needs_two
def test_the_public_irregularity_sample_is_the_same_whatever_the_blas_threads():
    """railwear.dynamics.sample_irregularity, outside any railwear limit: lengths whose rows OpenBLAS split
    unevenly (29 of 42 between 1,190 and 1,320 samples gave other last bits before)."""
    from railwear.dynamics.irregularity import sample_irregularity

    spec = railwear.load_model(REPO / "models" / "quick.toml").track.irregularity
    for n in (1196, 1254, 1313):
        runs = []
        for threads in (1, 2):
            with threadpool_limits(limits=threads, user_api="blas"):
                runs.append(sample_irregularity(spec, 0.0, n * 0.125).values)
        np.testing.assert_array_equal(runs[0], runs[1], err_msg=f"{n} samples")


def test_a_nested_block_does_not_look_the_libraries_up_again(monkeypatch):
    """Only a thread's outermost block calls threadpoolctl (≈ 3 ms each); ``simulate`` nests three deep."""
    import threadpoolctl

    calls = []
    real = threadpoolctl.threadpool_limits
    monkeypatch.setattr(threadpoolctl, "threadpool_limits", lambda *a, **k: calls.append(k) or real(*a, **k))
    with single_threaded_blas():
        with single_threaded_blas():
            with single_threaded_blas():
                pass
        assert set(_blas_threads()) == {1}  # the inner blocks' exit keeps the outer limit
    assert calls == [{"limits": 1, "user_api": "blas"}]
    with single_threaded_blas():  # a new outermost block limits again
        pass
    assert len(calls) == 2
