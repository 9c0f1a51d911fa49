"""Shared test fixtures: the reference folder ../shared (skipped with a reason when absent)."""

import importlib.util
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]

# pytest.approx refuses an implied absolute tolerance on a small quantity for the whole session
# (tests/approx_guard.py states the rule); loaded by path, as the tests are not a package
_spec = importlib.util.spec_from_file_location("approx_guard", Path(__file__).with_name("approx_guard.py"))
approx_guard = sys.modules.setdefault("approx_guard", importlib.util.module_from_spec(_spec))
if not hasattr(approx_guard, "install"):
    _spec.loader.exec_module(approx_guard)
approx_guard.install()
SHARED = REPO.parent / "shared"
SHARED_DATA = SHARED / "data"


@pytest.fixture
def shared_data() -> Path:
    """Path of ../shared/data; skips the test when the folder is absent (a user's own clone)."""
    if not SHARED_DATA.is_dir():
        pytest.skip("../shared/data is absent (reference data are not part of the repository)")
    return SHARED_DATA


EXAMPLES = REPO / "examples"


def _module_from_path(path: Path, name: str):
    """The module of the file ``path``, imported under ``name`` (the tests, examples and benchmarks are not
    packages, and several test folders share the file name conftest.py)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture
def load_module():
    """``load(path, name)``: a file imported by path under a name of its own (``_module_from_path``)."""
    return _module_from_path


@pytest.fixture
def load_example():
    """A function that imports ``examples/<name>.py`` by path and returns the module.

    Every example has ``main(out_dir, quick=False)``; the tests run its quick form.
    """

    def load(name: str):
        path = EXAMPLES / (name if name.endswith(".py") else name + ".py")
        return _module_from_path(path, "example_" + path.stem)

    return load


@pytest.fixture
def counted_rk44_solves(monkeypatch):
    """The settings of every ``railwear.dynamics.rk44.solve_rk44`` call during the test, in a list (the one
    solve that every built system goes through; the benchmarks time it there)."""
    import railwear.dynamics.rk44 as rk44

    calls = []
    real = rk44.solve_rk44

    def counting(*a, **kw):
        calls.append(a[1])
        return real(*a, **kw)

    monkeypatch.setattr(rk44, "solve_rk44", counting)
    return calls


class RunStopped(Exception):
    """Raised by the progress callback of :func:`stop_and_resume` to stop a wear run after a finished step."""


@pytest.fixture
def stop_and_resume():
    """``run(predict, model, folder, after_step, between=None, **kw)`` → the resumed run's history: ``predict``
    (railwear.wear.predict or a wrapper with its signature) is stopped by its progress callback right after wear
    step ``after_step`` is written (the folder keeps the finished steps), ``between(folder)`` checks the stopped
    folder if given, then ``predict(model, folder, resume=True)`` continues it. ``kw`` go to both calls."""

    def run(predict, model, folder, after_step, between=None, **kw):
        def progress(event):
            if event["step"] == after_step:
                raise RunStopped

        with pytest.raises(RunStopped):
            predict(model, folder, progress=progress, **kw)
        if between is not None:
            between(folder)
        return predict(model, folder, resume=True, **kw)

    return run


@pytest.fixture
def two_load_cases():
    """``make()`` → (model, initial wheel profiles, step tables) of models/quick.toml with two load cases,
    "out" (seed 11) and "back" (seed 12, reverse, friction 0.3): one wear step's collective on an executor."""

    def make():
        import dataclasses

        import railwear
        from railwear.wear import _adapters as adapters
        from railwear.wear import driver

        base = railwear.load_model(REPO / "models" / "quick.toml")
        cases = (railwear.model.LoadCase(name="out", share=0.5, seed=11),
                 railwear.model.LoadCase(name="back", share=0.5, seed=12, direction="reverse", friction=0.3))
        model = dataclasses.replace(base, load_cases=cases)
        profiles = adapters.initial_wheel_profiles(model)
        return model, profiles, driver._tables(model, profiles, True)

    return make


def pytest_terminal_summary(terminalreporter):
    """The bad-input suite (tests/test_bad_inputs.py, issue 15) reports how many inputs it tried."""
    outcome = {}
    for key in ("passed", "failed", "skipped", "error"):
        for report in terminalreporter.stats.get(key, []):
            nodeid = getattr(report, "nodeid", "")
            if "test_bad_inputs.py" in nodeid and (key != "passed" or report.when == "call"):
                outcome.setdefault(nodeid, key)
    if outcome:
        counts = {k: sum(1 for v in outcome.values() if v == k) for k in ("passed", "failed", "skipped", "error")}
        terminalreporter.write_line(f"bad-input suite: {len(outcome)} inputs tried, "
                                    + ", ".join(f"{v} {k}" for k, v in counts.items() if v))
