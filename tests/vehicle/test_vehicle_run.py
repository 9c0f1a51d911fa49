"""The Exudyn vehicle (kind "bogie" / "car"): static equilibrium, one crossing per stage, energy balance."""

from __future__ import annotations

import numpy as np
import pytest

import railwear.dynamics
from railwear.dynamics.inputs import dual_lengths
from railwear.vehicle import simulate_vehicle

GRAVITY = 9.81


def test_car_starts_in_static_equilibrium_with_one_crossing_per_stage(vehicle_factory, s1002_table):
    m = vehicle_factory("car")
    res = simulate_vehicle(m, 0.2, table=s1002_table)
    assert res.status == "ok"
    v = m.vehicle
    # static wheel load from the masses (Iwnicki 1998 via TTB-2D): (m_w + m_b/2 + m_c/4) g / 2
    wheel_load = (m.wheelset.mass_kg + v.bogie.mass_kg / 2 + v.body.mass_kg / 4) * GRAVITY / 2
    n = res.wheelsets["normal_force"][:, :, :, 0]  # (nt, 4 wheelsets, 2 wheels)
    # N ≈ wheel load / cos δ, δ ≈ 2-3° on the tread of S1002/60E1 (cos δ > 0.998)
    np.testing.assert_allclose(n, wheel_load, rtol=3e-3)
    assert np.ptp(res.body_position[:, :, 2], axis=0).max() < 1e-6  # nothing sags: the preloads balance
    # the axle loads stay at their static value (creep forces redistribute < 0.1 %)
    assert np.ptp(n.sum(axis=2), axis=0).max() < 2e-3 * wheel_load
    # all 4 wheelsets through ONE force call per RK44 stage
    n_steps = round(0.2 / res.time_step)
    assert res.force_calls == 4 * n_steps
    assert abs(res.energy_balance.relative_error) < 1e-6


def test_bogie_on_irregular_track_balances_energy(vehicle_factory, s1002_table):
    m = vehicle_factory("bogie", irregularity="psd")
    # the soft secondary (160 kN/m longitudinal) lets the bogie surge: over this window the towing work
    # is negative and of the order of the friction; the balance error is the step's (measured 2.2e-3 at
    # safety 0.4, 3.6e-4 at 0.2: it converges with the step, it is not a missing term)
    res = simulate_vehicle(m, 0.6, table=s1002_table, energy_window=(0.1, 0.6), safety=0.2)
    assert res.status == "ok"
    bal = res.energy_balance
    assert bal.dissipated_energy > 0 and bal.damper_energy > 0
    # towing (+ frame work, 0 here) = friction + dampers + Δ mechanical energy
    assert abs(bal.relative_error) < 1e-3
    assert res.frame_energy == 0.0
    # the deposited line energy is each wheelset's patch energy
    dual = dual_lengths(res.profile_s)
    assert np.sum(res.line_energy_wheelsets * dual) == pytest.approx(res.dissipated_energy_total, rel=1e-9)
    assert res.wheelsets["lateral_shift"].shape[1] == 2
    # Tγ per patch = P / V ≥ 0, and P = -V (Fx ξ + Fy η + Mz φ) (docs/interfaces.md)
    w = res.wheelsets
    assert np.all(res.t_gamma >= 0)
    np.testing.assert_allclose(res.t_gamma, -(w["creep_force_x"] * w["xi"] + w["creep_force_y"] * w["eta"]
                                              + w["spin_moment"] * w["phi"]), rtol=1e-6, atol=1e-6)


def test_dynamics_simulate_runs_a_vehicle_seen_from_its_leading_wheelset(vehicle_factory, s1002_table):
    m = vehicle_factory("bogie", irregularity="psd")
    res = railwear.dynamics.simulate(m, 0.1, table=s1002_table)
    dual = dual_lengths(res.profile_s)
    assert res.line_energy.shape == res.profile_s.shape
    np.testing.assert_array_equal(res.line_energy, res.line_energy_wheelsets[0])
    # the wear driver's check: the energy balance's friction energy is the leading wheelset's
    assert res.energy_balance.dissipated_energy == pytest.approx(float(np.sum(res.line_energy * dual)), rel=1e-9)
    assert res.normal_force.shape == (res.t.size, 2, 2)
    with pytest.raises(ValueError, match="extra_force"):
        railwear.dynamics.simulate(m, 0.1, table=s1002_table, extra_force=lambda t, q, qd: np.zeros(6))


def test_vehicle_solution_file_holds_every_body(vehicle_factory, s1002_table, tmp_path):
    from exudyn.utilities import LoadSolutionFile

    m = vehicle_factory("car")
    path = tmp_path / "car.txt"
    res = simulate_vehicle(m, 0.02, table=s1002_table, solution_file=path, solution_interval=0.002)
    sol = LoadSolutionFile(str(path))
    assert sol["data"].shape[0] == 11  # t = 0, 0.002, ..., 0.02
    # t, then the coordinates and the velocities of all bodies: wheelsets, bogies, car body, guide frame
    assert sol["data"].shape[1] == 1 + 2 * 6 * len(res.body_names)
    # the car body's vertical coordinate in the file is the result's (static: 2.0 m CG height + 0)
    i_body = res.body_names.index("car body")
    assert sol["data"][-1, 1 + 6 * i_body + 2] == pytest.approx(res.body_position[-1, i_body, 2] - 2.0, abs=1e-9)
    from railwear.dynamics import view_solution

    system, sol2 = view_solution(m, path, run_viewer=False, table=s1002_table)  # rebuilt with drawings
    assert len(system.nodes) == len(res.body_names)
    system.mbs.Reset()
    with pytest.raises(ValueError, match="solution_interval"):
        simulate_vehicle(m, 0.02, table=s1002_table, solution_file=path, solution_interval=0.0)


def test_vehicle_chunks_continue_seamlessly(vehicle_factory, s1002_table):
    m = vehicle_factory("bogie", irregularity="psd")
    whole = simulate_vehicle(m, 0.1, table=s1002_table)
    a = simulate_vehicle(m, 0.05, table=s1002_table)
    b = simulate_vehicle(m, 0.05, table=s1002_table, state=a.final_state)
    np.testing.assert_allclose(b.final_state.q, whole.final_state.q, atol=1e-9)
    np.testing.assert_allclose(a.line_energy_wheelsets + b.line_energy_wheelsets, whole.line_energy_wheelsets,
                               rtol=1e-6, atol=1e-9 * whole.line_energy_wheelsets.max())
    with pytest.raises(ValueError, match="state"):
        simulate_vehicle(vehicle_factory("car"), 0.05, table=s1002_table, state=a.final_state)


def test_the_vehicle_solves_through_rk44(vehicle_factory, s1002_table, counted_rk44_solves):
    # the one solve benchmarks/bench_vehicle.py times (tests/dynamics/test_rk44.py: the wheelsets)
    r = simulate_vehicle(vehicle_factory(kind="bogie"), 0.02, table=s1002_table)
    assert r.status == "ok"
    assert len(counted_rk44_solves) == 1
