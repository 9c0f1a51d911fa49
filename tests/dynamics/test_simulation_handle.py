"""The built-once simulation (issue 13): ``Simulation(model, horizon).advance(T)`` chunk by chunk gives the
arrays of one long ``simulate`` run to round-off, and its bad input is refused before any work.

Exact reference: the same ODE integrated by the same RK44 steps from the same state (only Exudyn's time
restarts at 0 in each chunk; the force does not depend on time), so a chunk's rows are the long run's rows
of that stretch, and the chunks' deposits add up to the long run's deposit.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from railwear.dynamics import simulate
from railwear.dynamics.simulate import Simulation

from .conftest import make_model

REPO = Path(__file__).resolve().parents[2]

SERIES = ("lateral_shift", "yaw", "roll", "vertical", "spin", "towing_power", "dissipated_power")
PATCH = ("normal_force", "creep_force_x", "creep_force_y", "penetration")


def _model():
    # an irregular track (the chunks must see one track) and a lateral start offset (a transient to follow)
    irr = {"kind": "psd", "psd": "ERRI_low", "seed": 3, "min_wavelength_m": 3.0, "max_wavelength_m": 30.0}
    return make_model(speed=30.0, y0=0.002, output=2e-3, irregularity=irr,
                      suspension={"lateral_stiffness_N_per_m": 7.4e6, "yaw_stiffness_Nm_per_rad": 6.28e7,
                                  "lateral_damping_Ns_per_m": 2.0e4, "yaw_damping_Nms_per_rad": 2.0e4})


@pytest.fixture(scope="module")
def runs():
    m = _model()
    long = simulate(m, 0.3)
    with Simulation(m, 0.3) as run:
        chunks = [run.advance(0.1, energy_window=(0.0, 0.1)) for _ in range(3)]  # as the wear driver
        h = run.time_step
    return long, chunks, h


def test_chunks_equal_one_long_run(runs):
    long, chunks, h = runs
    assert long.time_step == h == chunks[1].time_step
    n = chunks[0].t.size - 1  # rows per chunk without its final row (= the next chunk's first row)
    for k, c in enumerate(chunks):
        rows = slice(k * n, k * n + c.t.size)
        np.testing.assert_allclose(c.t, long.t[rows], rtol=0, atol=1e-12)
        for name in SERIES + PATCH:
            ref = getattr(long, name)[rows]
            scale = max(float(np.max(np.abs(ref))), 1e-300)
            assert np.max(np.abs(getattr(c, name) - ref)) <= 1e-9 * scale, name
    for name in ("line_energy", "line_wear"):
        total = sum(getattr(c, name) for c in chunks)
        ref = getattr(long, name)
        assert np.max(np.abs(total - ref)) <= 1e-9 * np.max(ref), name
    np.testing.assert_allclose(chunks[-1].final_state.q, long.final_state.q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(chunks[-1].final_state.qd, long.final_state.qd, rtol=1e-10, atol=1e-9)
    assert chunks[-1].final_state.time == pytest.approx(long.final_state.time, abs=1e-12)
    # each chunk's energy check closes on its own (within the transient's 3.5e-3 of a fresh 0.1 s run)
    assert all(abs(c.energy_balance.relative_error) < 5e-3 for c in chunks)
    # the chunks' dissipated energies add up to the long run's
    e = sum(c.dissipated_energy_total for c in chunks)
    assert e == pytest.approx(long.dissipated_energy_total, rel=1e-9, abs=0)


def test_the_same_as_simulate_with_state(runs):
    """Today's rebuild path (simulate with the previous final state) agrees with the continued system when
    the rebuild chooses the same step (it does here: the step is set by the model's output interval)."""
    long, chunks, _ = runs
    m = _model()
    again = simulate(m, 0.1, state=chunks[0].final_state)
    assert again.time_step == chunks[1].time_step
    np.testing.assert_allclose(again.lateral_shift, chunks[1].lateral_shift, rtol=0, atol=1e-10)
    np.testing.assert_allclose(again.line_energy, chunks[1].line_energy, rtol=1e-8, atol=1e-8 * np.max(again.line_energy))


def test_bad_input_and_horizon():
    m = _model()
    with pytest.raises(ValueError, match="horizon"):
        Simulation(m, 0.0)
    with pytest.raises(ValueError, match="horizon"):
        Simulation(m, float("nan"))
    run = Simulation(m, 0.02)
    with pytest.raises(ValueError, match="duration"):
        run.advance(-1.0)
    run.advance(0.01)
    with pytest.raises(ValueError, match="horizon"):
        run.advance(0.05)
    run.close()
    with pytest.raises(ValueError, match="closed"):
        run.advance(0.01)


def _reduced(m):
    return dataclasses.replace(m, simulation=dataclasses.replace(m.simulation, wheelset_model="reduced"))


def test_reduced_chunks_equal_one_long_run():
    """The reduced wheelset is built once too (railwear/dynamics/reduced.py, restart_reduced): its chunks are
    the long run's rows to round-off, as the elastic model's. Rebuilt per chunk (the code before) they were
    not: the rebuild restarted the kernel's spin and load-transfer warm starts and round-tripped (y, ψ)
    through the rotation vector, which moved the lateral shift by 3.6e-4, the yaw by 1.2e-3 and the
    dissipated power by 1.2e-2 of each chunk's largest value over 3 chunks of 0.2 s (measured 2026-12-18)."""
    m = _reduced(_model())
    long = simulate(m, 0.6)
    with Simulation(m, 0.6) as run:
        chunks = [run.advance(0.2, energy_window=(0.0, 0.2)) for _ in range(3)]
        h = run.time_step
    n = chunks[0].t.size - 1
    for k, c in enumerate(chunks):
        rows = slice(k * n, k * n + c.t.size)
        np.testing.assert_allclose(c.t, long.t[rows], rtol=0, atol=1e-12)
        for name in ("lateral_shift", "yaw", "roll", "vertical", "spin", "dissipated_power", "distance_x",
                     "track_lateral") + PATCH[:3]:
            ref = getattr(long, name)[rows]
            assert np.max(np.abs(getattr(c, name) - ref)) <= 1e-10 * np.max(np.abs(ref)), name
    total = sum(c.line_energy for c in chunks)
    assert np.max(np.abs(total - long.line_energy)) <= 1e-10 * np.max(long.line_energy)
    np.testing.assert_allclose(chunks[-1].final_state.q, long.final_state.q, rtol=0, atol=1e-12)
    assert chunks[-1].final_state.time == pytest.approx(long.final_state.time, abs=1e-12)
    assert h == long.time_step  # pinned at the build


def test_reduced_handle_refuses_a_chunk_past_its_horizon():
    with Simulation(_reduced(_model()), 0.02) as run:
        run.advance(0.01)
        with pytest.raises(ValueError, match="horizon"):
            run.advance(0.05)


@pytest.mark.parametrize("kind", ["elastic", "reduced"])
def test_a_failed_chunk_is_not_continued(kind):
    """The built system holds a failed chunk's state: a further advance is refused, not run from it (found
    by the session's review: the reduced handle ran the next chunk and then raised the old failure)."""
    from railwear.dynamics import SimulationError

    m = _model() if kind == "elastic" else _reduced(_model())
    with Simulation(m, 0.1) as run:
        run.advance(0.01)
        sd = run.system.mbs.systemData
        q = np.array(sd.GetODE2Coordinates())
        q[:] = np.nan
        sd.SetODE2Coordinates(q)  # what a chunk that went non-finite leaves behind
        with pytest.raises(SimulationError):
            run.advance(0.01)
        with pytest.raises(ValueError, match="cannot be continued"):
            run.advance(0.01)


def test_a_chunk_that_left_the_table_is_not_continued():
    """A chunk that stopped with status "left_table_range" ends outside the reduced model's range: the next
    advance is refused (a rebuild from that state refused it too)."""
    # far beyond the step rule: unstable. (At 30 ms, until the rows beyond the valid range continued the edge,
    # the run left the table too; now it stays inside for 0.4 s and the step guard refuses the step instead.)
    with Simulation(_reduced(_model()), 0.5, time_step=0.04) as run:
        first = run.advance(0.4)
        assert first.status == "left_table_range"
        with pytest.raises(ValueError, match="left_table_range"):
            run.advance(0.01)


def test_a_reduced_vehicle_is_refused_when_the_handle_is_built():
    import railwear

    car = railwear.load_model(REPO / "models" / "manchester_r1200.toml")
    car = dataclasses.replace(car, simulation=dataclasses.replace(car.simulation, wheelset_model="reduced"))
    with pytest.raises(ValueError, match="wheelset_model"):
        Simulation(car, 0.1)


def test_exudyn_hands_out_fresh_arrays_of_its_own():
    """The pre-step stores each output row (and a failure's record) from views of
    ``systemData.GetODE2Coordinates()`` and ``..._t()`` (railwear/dynamics/recorder.py, _Recorder.prestep):
    that needs every call to return a new array that owns its memory and is not written by Exudyn after."""
    with Simulation(_model(), 0.01) as sim:
        sd = sim.system.mbs.systemData
        for get in (sd.GetODE2Coordinates, sd.GetODE2Coordinates_t):
            a, b = get(), get()
            assert a.flags.owndata and b.flags.owndata and not np.shares_memory(a, b)
            before = a.copy()
            sim.advance(0.002)
            np.testing.assert_array_equal(a, before)  # the solver moved on; the array handed out did not
            a[:] = 123.0
            assert not np.any(get() == 123.0)  # writing into it does not write into the system
