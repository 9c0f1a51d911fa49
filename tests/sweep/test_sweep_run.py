"""The quick sweep (models/sweeps/quick.toml) run for real: on a 2-worker Dask LocalCluster and in this
process (the combined tables must be the same bytes), killed after its first variant and resumed (the same
table again), and the load cases of one wear step through Dask against the fork pool (the same numbers).

One cluster serves the whole file (its start costs seconds); the sweep reaches it by its scheduler address,
the path of an existing cluster."""

from __future__ import annotations

import dataclasses
import json
import os
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

import railwear
from railwear.sweep import DaskExecutor, InProcessExecutor, load_case_executor
from railwear.sweep import table as tables
from railwear.wear import averaging, driver

REPO = Path(__file__).resolve().parents[2]
QUICK_SWEEP = REPO / "models" / "sweeps" / "quick.toml"
KILL_WAIT_S = 600.0  # safety net of the kill test's polling loop (never reached when the sweep runs)


@pytest.fixture(scope="module")
def cluster():
    with DaskExecutor(workers=2, dashboard_address=":0") as ex:
        yield ex


@pytest.fixture(scope="module")
def in_process(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep_here") / "quick"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", driver.AveragingWarning)
        result = railwear.sweep(QUICK_SWEEP, out, executor="in-process")
    return out, result


def test_the_quick_sweep_in_process(in_process):
    out, result = in_process
    names = [v.name for v in result.variants]
    assert names == ["v000_friction-0.3_speed_m_per_s-30.0", "v001_friction-0.3_speed_m_per_s-44.44",
                     "v002_friction-0.4_speed_m_per_s-30.0", "v003_friction-0.4_speed_m_per_s-44.44"]
    assert result.finished == names and not result.skipped and not result.failed
    rows = tables.read_combined_csv(out)
    # a row per variant per step (step 0 = new profiles, then the steps to 300 km: their count depends on the
    # depth limit at β/ρ = 6.8e-13 m³/J), ordered by variant, then step
    steps = {n: len((out / "variants" / n / "summary.csv").read_text().splitlines()) - 1 for n in names}
    assert all(k >= 2 for k in steps.values())
    assert [(r["variant"], r["step"]) for r in rows] == [(n, str(s)) for n in names for s in range(steps[n])]
    for r in rows:
        v = result.variants[int(r["variant_index"])]
        assert float(r["contact.friction"]) == v.model.contact.friction
        assert float(r["simulation.speed_m_per_s"]) == v.model.simulation.speed_m_per_s
    # the variant's own summary.csv cells, unchanged
    for v in result.variants:
        own = (out / "variants" / v.name / "summary.csv").read_text().splitlines()
        mine = [line.split(",", 4)[4] for line in (out / "combined.csv").read_text().splitlines()[1:]
                if line.startswith(v.name + ",")]
        assert mine == own[1:]
    # the variant changes what it should: more friction, more creep force saturation... at least a
    # different dissipated energy; each variant's model file is the base with its two keys changed
    energy = {r["variant"]: float(r["dissipated_energy_left_J"]) for r in rows if r["step"] == "1"}
    assert len(set(energy.values())) == 4 and all(e > 0 for e in energy.values())
    base = railwear.load_model(REPO / "models" / "quick.toml")
    first = railwear.load_model(out / "models" / f"{names[0]}.toml")
    assert first.contact == dataclasses.replace(base.contact, friction=0.3)
    assert first.simulation == dataclasses.replace(base.simulation, speed_m_per_s=30.0)
    assert first.wear == dataclasses.replace(base.wear, target_distance_km=300.0)
    # Parquet holds the same table, typed
    import pyarrow.parquet as pq

    table = pq.read_table(out / "combined.parquet")
    assert table.column_names == list(rows[0])
    assert table.column("step").to_pylist() == [int(r["step"]) for r in rows]
    assert table.column("contact.friction").to_pylist() == [float(r["contact.friction"]) for r in rows]
    assert sorted(set(table.column("contact.friction").to_pylist())) == [0.3, 0.4]
    assert table.column("distance_km").to_pylist() == [float(r["distance_km"]) for r in rows]


def test_dask_cluster_gives_the_same_bytes(in_process, cluster, tmp_path):
    here, _ = in_process
    out = tmp_path / "quick"
    seen = []
    result = railwear.sweep(QUICK_SWEEP, out, scheduler=cluster.client.scheduler.address, progress=seen.append)
    assert result.executor.startswith("Dask") and "2 workers" in result.executor
    assert seen[0]["event"] == "start" and seen[0]["total"] == 4
    assert sorted(e["name"] for e in seen[1:]) == [v.name for v in result.variants]
    for name in ("combined.parquet", "combined.csv", "variants.csv"):
        assert (out / name).read_bytes() == (here / name).read_bytes(), name
    for v in result.variants:
        assert (out / "variants" / v.name / "summary.csv").read_bytes() == \
            (here / "variants" / v.name / "summary.csv").read_bytes()


def test_a_killed_sweep_resumes_to_the_same_table(in_process, tmp_path):
    here, reference = in_process
    out = tmp_path / "quick"
    first = out / "variants" / reference.variants[0].name / "manifest.json"
    env = {**os.environ, "RAILWEAR_WORKERS": "0"}  # no forked children that could outlive the kill
    proc = subprocess.Popen([sys.executable, "-m", "railwear.cli", "sweep", str(QUICK_SWEEP), "--out", str(out),
                             "--in-process", "--no-progress"], env=env, cwd=REPO,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + KILL_WAIT_S
        while time.monotonic() < deadline and proc.poll() is None:
            try:
                if json.loads(first.read_text()).get("finished"):
                    break
            except (OSError, ValueError):
                pass
            time.sleep(0.05)
        assert proc.poll() is None, "the sweep ended before it could be killed"
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.kill()
        proc.wait()
    assert not (out / "variants" / reference.variants[-1].name / "manifest.json").is_file()
    with pytest.raises(ValueError, match="already holds a sweep"):
        railwear.sweep(QUICK_SWEEP, out, executor="in-process")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", driver.AveragingWarning)
        resumed = railwear.sweep(QUICK_SWEEP, out, executor="in-process", resume=True)
    assert resumed.skipped[0] == reference.variants[0].name
    assert resumed.skipped + resumed.finished == [v.name for v in reference.variants]
    for name in ("combined.parquet", "combined.csv"):
        assert (out / name).read_bytes() == (here / name).read_bytes(), name
    again = railwear.sweep(QUICK_SWEEP, out, executor="in-process", resume=True)  # nothing left to do
    assert again.finished == [] and len(again.skipped) == 4
    assert (out / "combined.csv").read_bytes() == (here / "combined.csv").read_bytes()


def _same(a, b):
    for f in dataclasses.fields(a):
        if f.name != "wall_time_s":
            np.testing.assert_array_equal(getattr(a, f.name), getattr(b, f.name), err_msg=f.name)


def test_load_cases_through_dask_equal_the_fork_pool(cluster, monkeypatch, two_load_cases):
    monkeypatch.setenv(averaging.WORKERS_ENV, "2")
    model, profiles, step_tables = two_load_cases()
    pool = averaging.average_all(model, 1, profiles, step_tables)  # the default: the fork pool
    dask = averaging.average_all(model, 1, profiles, step_tables, executor=cluster)
    assert [c.name for c in dask] == ["out", "back"]
    for a, b in zip(pool, dask):
        _same(a, b)
    assert not np.array_equal(pool[0].line_power, pool[1].line_power)  # two different cases


def test_average_all_takes_the_executor_of_the_context(monkeypatch, two_load_cases):
    calls = []

    class Recording(InProcessExecutor):
        def map(self, fn, items, **kwargs):
            calls.append([c.name for c in items])
            return super().map(fn, items, **kwargs)

    monkeypatch.setattr(averaging, "average_case", lambda model, case, step, profiles, tables: case.name)
    model, profiles, step_tables = two_load_cases()
    with load_case_executor(Recording()):
        assert averaging.average_all(model, 3, profiles, step_tables) == ["out", "back"]
    assert calls == [["out", "back"]]
    assert averaging.average_all(model, 3, profiles, step_tables) == ["out", "back"]  # default again
    assert len(calls) == 1


def test_cli_sweep_resume_of_a_finished_sweep(in_process, tmp_path, capsys):
    import shutil

    from railwear.cli import main

    here, _ = in_process
    out = tmp_path / "copy"
    shutil.copytree(here, out)
    assert main(["sweep", str(QUICK_SWEEP), "--out", str(out), "--in-process", "--resume"]) == 0
    captured = capsys.readouterr()
    assert "sweep 'quick': 4 variants (4 finished) on in-process" in captured.err
    assert "4 variants in" in captured.out and "(4 already finished)" in captured.out
    assert main(["sweep", str(QUICK_SWEEP), "--out", str(out), "--in-process"]) == 2  # no --resume: refused
    assert "--resume" in capsys.readouterr().err
    assert (out / "combined.csv").read_bytes() == (here / "combined.csv").read_bytes()


def test_railwear_scheduler_sends_the_load_cases_to_that_cluster(cluster, monkeypatch, two_load_cases):
    from railwear.sweep import executors

    address = cluster.client.scheduler.address
    monkeypatch.setattr(executors, "_SHARED", {})  # this test's connection only
    monkeypatch.setenv(executors.SCHEDULER_ENV, address)
    chosen = executors.current_load_case_executor()
    assert isinstance(chosen, DaskExecutor) and chosen.address == address
    assert executors.current_load_case_executor() is chosen  # one connection per process and address
    with load_case_executor(InProcessExecutor()):  # a context wins (a sweep's variants run their cases here)
        assert isinstance(executors.current_load_case_executor(), InProcessExecutor)
    model, profiles, step_tables = two_load_cases()
    routed, original = [], DaskExecutor.map

    def record(self, fn, items, **kwargs):
        routed.append((self, [c.name for c in items]))
        return original(self, fn, items, **kwargs)

    monkeypatch.setattr(DaskExecutor, "map", record)
    cases = averaging.average_all(model, 1, profiles, step_tables)
    assert routed == [(chosen, ["out", "back"])]
    monkeypatch.setenv(averaging.WORKERS_ENV, "0")
    monkeypatch.delenv(executors.SCHEDULER_ENV)
    for a, b in zip(cases, averaging.average_all(model, 1, profiles, step_tables)):  # in this process
        _same(a, b)
    chosen.close()
