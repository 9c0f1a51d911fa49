"""The reduced wheelset model, ``[simulation].wheelset_model = "reduced"`` (issue 13 item 2; Frischmuth 6.3.1).

Checked against Klingel's kinematic wavelength, Wickens' linear critical speed (railwear.dynamics.linear),
the static vertical balance, its own energy balance and the elastic model (the default, unchanged).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from railwear.dynamics import simulate
from railwear.dynamics import _reduced_kernels as R
from railwear.dynamics.inputs import dual_lengths
from railwear.dynamics.reduced import build_reduced
from railwear.model import model_from_dict

from .test_simulate import HUNT_SUSPENSION, _linear_critical_speed, _zero_crossings

WEIGHT = 1813 * 9.81 + 1e5  # conftest's wheelset: m g + axle load [N]
E_STAR = 2.1e11 / (2 * (1 - 0.3**2))


def _reduced(model_factory, **kw):
    return model_factory(wheelset_model="reduced", **kw)


def test_klingel_wavelength_and_frequency_scaling(model_factory, cone):
    # Klingel (1883): λ = 2π sqrt(r0 b0/γ) on the γ = 0.05 cone (conftest); measured -0.056 % / -0.054 %
    # (the elastic model: -0.05 %, docs/dynamics.md)
    gamma = 0.05
    lam = 2 * math.pi * math.sqrt(0.46 * 0.75 / gamma)
    freqs = {}
    for speed in (5.0, 10.0):
        m = _reduced(model_factory, speed=speed, y0=0.002, output=2e-3,
                     contact={"fastsim_cells_x": 6, "fastsim_cells_y": 6})
        r = simulate(m, 1.3 * lam / speed, **cone(gamma))
        assert "reduced model" in r.message
        xz = _zero_crossings(r.distance_x, r.lateral_shift)
        assert len(xz) >= 2
        assert 2 * np.mean(np.diff(xz)) == pytest.approx(lam, rel=1.5e-3)
        tz = _zero_crossings(r.t, r.lateral_shift)
        freqs[speed] = 1.0 / (2 * np.mean(np.diff(tz)))
    assert freqs[10.0] / freqs[5.0] == pytest.approx(2.0, rel=2e-3)


def test_hunting_onset_at_the_linear_critical_speed(model_factory, cone):
    # Wickens' linear model gives 40.1 m/s; the reduced wheelset's measured onset is 0.997x (bisection on the
    # amplitude ratio of the last to the first third of a 3 s run; the elastic model: 1.01x)
    vc = _linear_critical_speed()
    growth = {}
    for factor in (0.95, 1.05):
        m = _reduced(model_factory, speed=factor * vc, y0=0.001, suspension=HUNT_SUSPENSION)
        r = simulate(m, 3.0, **cone(0.05))
        n3 = len(r.t) // 3
        growth[factor] = np.max(np.abs(r.lateral_shift[-n3:])) / np.max(np.abs(r.lateral_shift[:n3]))
    assert growth[0.95] < 0.95  # measured 0.86
    assert growth[1.05] > 1.05


def test_energy_balance_closes_on_a_smooth_irregular_track(model_factory, s1002_table):
    # towing = dissipated + dampers + change of (kinetic + springs + W z_i + the lateral potential U), at the
    # RK44 stages. At 1 ms with 8 spin passes, so that neither the step's truncation nor the spin solve's
    # residual hides the other: measured -2.4e-5 (lateral; the run crosses the contact jump at |y| = 0.25 mm)
    # and 3.0e-10 (vertical). At the default 4 ms and 4 passes the two were -1.07e-3 and +1.15e-3 and cancelled.
    m = _reduced(model_factory, speed=44.0, y0=0.002, suspension={"lateral_stiffness_N_per_m": 7.4e6,
                                                                  "yaw_stiffness_Nm_per_rad": 6.28e7,
                                                                  "lateral_damping_Ns_per_m": 2e4})
    track = {"lateral": lambda x: (1e-3 * np.sin(x / 5.0), 0.0 * x),
             "vertical": lambda x: (0.0 * x, 1e-3 * np.sin(x / 5.0))}
    for name, f in track.items():
        r = simulate(m, 1.0, table=s1002_table, irregularity=f, time_step=1e-3, spin_passes=8)
        eb = r.energy_balance
        assert eb.dissipated_energy > 20.0, name
        assert abs(eb.relative_error) < 1e-4, (name, eb)
    # the vertical irregularity is paid by the towing: it lifts the weight
    assert eb.towing_energy > eb.dissipated_energy + 0.5 * abs(eb.mechanical_energy_change)


def test_line_energy_and_wear_are_booked_like_the_elastic_model(model_factory, s1002_table):
    m = _reduced(model_factory, speed=30.0, y0=0.003)
    r = simulate(m, 0.5, table=s1002_table)
    total = np.sum(r.line_energy * dual_lengths(r.profile_s))
    np.testing.assert_allclose(total, r.dissipated_energy_total, rtol=1e-9)
    np.testing.assert_allclose(r.line_wear, m.wear.beta_over_rho_m3_per_J * r.line_energy, rtol=1e-9,
                               atol=1e-9 * m.wear.beta_over_rho_m3_per_J * r.line_energy.max())
    np.testing.assert_allclose(np.sum(r.line_wear * dual_lengths(r.profile_s)), r.wear_volume_total, rtol=1e-9)


def test_mirror_symmetry(model_factory, s1002_table):
    a = simulate(_reduced(model_factory, speed=30.0, y0=0.002), 0.3, table=s1002_table)
    b = simulate(_reduced(model_factory, speed=30.0, y0=-0.002), 0.3, table=s1002_table)
    np.testing.assert_allclose(a.lateral_shift, -b.lateral_shift, atol=1e-9 * 0.002)
    np.testing.assert_allclose(a.normal_force[:, 0], b.normal_force[:, 1], rtol=1e-6, atol=1e-3)


def test_step_is_several_times_the_elastic_one_and_without_the_stiff_modes(model_factory, s1002_table):
    base = model_factory(speed=30.0)
    el = simulate(base, 0.02, table=s1002_table)
    red = simulate(dataclasses.replace(base, simulation=dataclasses.replace(base.simulation,
                                                                           wheelset_model="reduced")),
                   0.02, table=s1002_table)
    assert red.time_step >= 3 * el.time_step
    sys = build_reduced(dataclasses.replace(base, simulation=dataclasses.replace(base.simulation,
                                                                                wheelset_model="reduced")),
                        duration=0.01, table=s1002_table)
    try:
        for gone in ("spin (longitudinal creep)", "vertical Hertz", "roll Hertz"):
            assert gone not in sys.step.rates
        assert "lateral creep" in sys.step.rates and "gravitational stiffness" in sys.step.rates
    finally:
        sys.mbs.Reset()


def test_chunks_continue(model_factory, cone):
    m = _reduced(model_factory, speed=20.0, y0=0.001, suspension=HUNT_SUSPENSION)
    kw = cone(0.05)
    whole = simulate(m, 0.4, **kw)
    first = simulate(m, 0.2, **kw)
    second = simulate(m, 0.2, state=first.final_state, **kw)
    assert second.t[0] == pytest.approx(0.2)
    # the spin solve's warm start restarts at a chunk boundary: equal to the solve's residual
    assert second.lateral_shift[-1] == pytest.approx(whole.lateral_shift[-1], abs=1e-8)


def test_default_is_the_elastic_model_bit_for_bit(model_factory, cone):
    a = simulate(model_factory(speed=20.0, y0=0.001), 0.05, **cone(0.05))
    b = simulate(model_factory(speed=20.0, y0=0.001, wheelset_model="elastic"), 0.05, **cone(0.05))
    assert "reduced" not in a.message
    for name in ("lateral_shift", "yaw", "vertical", "spin", "normal_force", "line_energy", "line_wear"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))


def test_bad_input_names_the_key(model_factory, cone):
    with pytest.raises(ValueError, match=r"\[simulation\]\.wheelset_model"):
        model_from_dict({"model": {"name": "x"}, "wheelset": {}, "simulation": {"speed_m_per_s": 10.0,
                                                                                "wheelset_model": "rigid"}})
    m = _reduced(model_factory, speed=20.0)
    with pytest.raises(ValueError, match="extra_force"):
        simulate(m, 0.01, extra_force=lambda t, q, qd: np.zeros(6), **cone(0.05))
    with pytest.raises(ValueError, match="spin_passes"):
        simulate(m, 0.01, spin_passes=0, **cone(0.05))


def test_vehicle_refuses_the_reduced_model():
    from pathlib import Path

    import railwear

    path = Path(__file__).resolve().parents[2] / "models" / "manchester_tangent_wear.toml"
    if not path.is_file():
        pytest.skip("no bundled vehicle model")
    m = railwear.load_model(path)
    m = dataclasses.replace(m, simulation=dataclasses.replace(m.simulation, wheelset_model="reduced"))
    with pytest.raises(ValueError, match=r"\[simulation\]\.wheelset_model = 'reduced'.*single wheelset"):
        simulate(m, 0.01)


def test_reduced_wheelset_released_off_centre_returns_to_the_centre(model_factory, s1002_table):
    # until 2026-12-18 the reduced wheelset stopped at y = 0.301 mm (a spurious well of the static energy at the
    # contact jump, docs/dynamics.md); the elastic model: 2.2e-12 m after 1 s, the reduced one now 2.7e-12 m
    m = _reduced(model_factory, speed=44.44, y0=0.002, suspension={"lateral_stiffness_N_per_m": 7.4e6,
                                                                    "yaw_stiffness_Nm_per_rad": 6.28e7})
    r = simulate(m, 1.0, table=s1002_table)
    assert abs(r.lateral_shift[-1]) < 0.05e-3


def _quasi_static_elastic(system, y, psi, speed, weight, table):
    """The elastic kernel's (lateral force, yaw moment, patch power) at (y, ψ) with zero lateral and yaw rates,
    once height, roll and spin have settled: Newton on (vertical force, roll moment, spin moment) = 0."""
    from railwear.dynamics import _kernels as K
    from railwear.dynamics.inputs import static_state
    from railwear.dynamics.system import _rotation_matrix, _rotation_vector

    def kernel(x):
        a = _rotation_matrix(psi, x[1])
        q = np.zeros(6)
        q[1], q[2], q[3:6] = y, x[0], _rotation_vector(a)
        qd = np.zeros(6)
        qd[0], qd[3:6] = speed, a.T @ (x[2] * a[:, 1])
        gen, _, rec = system.evaluate(q, qd)
        torque = a @ gen[3:6]
        return np.array([gen[2], torque[0], gen[4]]) / weight, gen[1], torque[2], rec[K.R_P_PATCH]

    roll, elevation, dz, _ = static_state(table, y, weight, E_STAR)
    x = np.array([elevation + dz, roll, speed / 0.46])
    for _ in range(20):
        r0 = kernel(x)[0]
        if np.max(np.abs(r0)) < 1e-12:
            break
        jac = np.empty((3, 3))
        for j, h in enumerate((1e-8, 1e-7, 1e-4)):
            xp = x.copy()
            xp[j] += h
            jac[:, j] = (kernel(xp)[0] - r0) / h
        x = x + np.linalg.solve(jac, -r0)
    assert np.max(np.abs(kernel(x)[0])) < 1e-10
    return kernel(x)[1:]


def test_the_seam_reduced_against_the_elastic_kernel_at_quasi_static_states(model_factory, s1002_table):
    # the reduced kernel at (y, ψ) against the elastic kernel at the same (y, ψ) with its height, roll and spin
    # settled (no rates): lateral force, yaw moment and frictional power agree to 1.5 % at these table nodes
    # (measured at most 0.68 %, 0.51 %, 0.89 %; what is left is the roll the elastic wheelset takes under the
    # creep forces' moment, ≈ 1 µrad, which tilts the spin axis). With the static energy's slope as the lateral
    # normal force the reduced kernel gave -3,222 N against the elastic -3,452 N at 0.4 mm (7 %) and
    # +3,096 N against -2,696 N at 0.3 mm. The states avoid the jump interval 0.2-0.3 mm itself, where the reduced
    # force goes linearly from node to node and the elastic one steps (docs/dynamics.md).
    from railwear.dynamics.reduced import _make_force_function
    from railwear.dynamics.system import build_system

    susp = {"lateral_stiffness_N_per_m": 7.4e6, "yaw_stiffness_Nm_per_rad": 6.28e7}
    speed = 44.44
    elastic = build_system(model_factory(speed=speed, suspension=susp), duration=0.1, table=s1002_table)
    reduced = build_reduced(_reduced(model_factory, speed=speed, suspension=susp), duration=0.1, table=s1002_table)
    force = _make_force_function(reduced)
    dev = []
    for psi in (0.0, -0.13e-3):
        for y in (0.1e-3, 0.3e-3, 0.4e-3, 0.6e-3, -0.5e-3):
            for _ in range(4):  # the spin and load-transfer warm starts settle
                gen = np.array(force(None, 0.0, 0, [y, psi], [0.0, 0.0]))
            power = reduced.buffers["rec"][R.RR_P_PATCH]
            f_e, m_e, p_e = _quasi_static_elastic(elastic, y, psi, speed, WEIGHT, s1002_table)
            dev.append((abs(gen[0] / f_e - 1.0), abs(gen[1] / m_e - 1.0), abs(power / p_e - 1.0)))
    worst = np.max(np.array(dev), axis=0)  # measured 0.68 %, 0.51 %, 0.89 % (10 states)
    assert np.all(worst < 0.015), worst


def test_a_stage_just_beyond_the_valid_range_feels_the_edge_not_the_unsolved_rows(model_factory, s1002_table):
    # the seam table -> force kernel beyond [y_lo, y_hi] (docs/dynamics.md, "Where it is valid"): a later RK stage
    # may land beyond the edge node (6.2 mm on new S1002/60E1); only a step's first stage ends the run. Before
    # 2026-12-18 the kernel interpolated towards the next node's unsolved balance there: Q_y = -14.6 MN and
    # z_c = -3.5 mm 0.05 mm beyond. With the rows continuing the edge but the patches looked up at the stage's own
    # y, the next node's flange patch took the edge's tread load in its slot: the load balance had no positive
    # solution, and Q_y (+65 ... +112 kN against -70 kN at the edge), the yaw moment (-0.37 MNm against
    # -0.03) and the patch power (0.6-0.9 MW against 12.5 kW) changed from call to call (review 2). Now every
    # call, the first after the edge included (a stage is one call), feels the edge, plus the suspension's change.
    from railwear.dynamics import _kernels as K
    from railwear.dynamics.reduced import _make_force_function

    susp = {"lateral_stiffness_N_per_m": 7.4e6, "yaw_stiffness_Nm_per_rad": 6.28e7}
    reduced = build_reduced(_reduced(model_factory, speed=44.44, suspension=susp), duration=0.1, table=s1002_table)
    force = _make_force_function(reduced)
    rec = reduced.buffers["rec"]
    y_lo, y_hi = reduced.params[K.P_YMIN], reduced.params[K.P_YMAX]
    step = s1002_table.y_step
    for edge, beyond in ((y_hi, y_hi + 0.5 * step), (y_lo, y_lo - 0.5 * step), (y_hi, y_hi + 2.0 * step)):
        for _ in range(12):  # the spin and load-transfer warm starts settle at the edge
            at_edge = np.array(force(None, 0.0, 0, [edge, 0.0], [0.0, 0.0]))
        p_edge, z_edge = rec[R.RR_P_PATCH], rec[R.RR_Z]
        for _ in range(3):  # measured within 2.3 %, 0.5 %, 2.1 % of the edge's from the first call on
            gen = np.array(force(None, 0.0, 0, [beyond, 0.0], [0.0, 0.0]))
            assert abs(gen[0] / at_edge[0] - 1.0) < 0.05, (edge, at_edge[0], gen[0])
            assert abs(gen[1] / at_edge[1] - 1.0) < 0.05, (edge, at_edge[1], gen[1])
            assert abs(rec[R.RR_P_PATCH] / p_edge - 1.0) < 0.05, (edge, p_edge, rec[R.RR_P_PATCH])
            assert abs(rec[R.RR_Z] - z_edge) < 0.1e-3, (z_edge, rec[R.RR_Z])  # on the edge's tangent line


def test_reduced_dissipates_like_the_elastic_model_on_a_lateral_sine(model_factory, s1002_table):
    # the nominal suspension at 44.44 m/s on a lateral sine 2 mm / 25 m, 1.5 s (means over the last 2/3): measured
    # elastic 436.9 W, reduced 439.4 W (+0.6 %), line energy on the profiles L1 1.5 % apart; with the static
    # energy's slope as the lateral normal force the reduced model gave 504.0 W (+15 %) and L1 17 %
    # (models/s1002_60e1_tangent.toml, 16 x 16 cells: 383.9 W against 386.1 W, and 434.6 W before)
    susp = {"lateral_stiffness_N_per_m": 7.4e6, "yaw_stiffness_Nm_per_rad": 6.28e7,
            "lateral_damping_Ns_per_m": 2.0e4, "yaw_damping_Nms_per_rad": 2.0e4}
    track = lambda x: (2e-3 * np.sin(2 * np.pi * x / 25.0), 0.0 * x)  # noqa: E731
    out = {}
    for kind in ("elastic", "reduced"):
        r = simulate(model_factory(speed=44.44, suspension=susp, wheelset_model=kind), 1.5, table=s1002_table,
                     irregularity=track)
        n = len(r.t) // 3
        out[kind] = (np.mean(r.dissipated_power[n:]), r.line_energy * dual_lengths(r.profile_s))
    assert out["reduced"][0] == pytest.approx(out["elastic"][0], rel=0.02)
    spread = np.sum(np.abs(out["reduced"][1] - out["elastic"][1])) / np.sum(np.abs(out["elastic"][1]))
    assert spread < 0.04


def test_reduced_model_refuses_a_curved_design_line(model_factory, cone):
    # seam: the reduced kernel has no P_KAPPA / P_LOAD_Y / P_WIDENING (its layout from slot 40 is its own,
    # railwear/dynamics/_reduced_kernels.py) and build_reduced never reads the design line, so a model with
    # [[track.section]] curves (or a curve load case, railwear/wear/case_model.py) ran silently on tangent track
    from railwear.track.sections import TrackSection

    m = _reduced(model_factory, speed=20.0)
    m = dataclasses.replace(m, track=dataclasses.replace(
        m.track, sections=(TrackSection("curve", 500.0, radius_m=300.0, cant_m=0.0),)))
    with pytest.raises(ValueError, match=r"\[\[track\.section\]\].*reduced"):
        simulate(m, 0.01, **cone(0.05))


def test_reduced_model_refuses_the_tabulated_yaw_table_given_in_code(model_factory, cone):
    # seam: the model file refuses yaw_table = "tabulated" with the reduced model (railwear/geometry/yaw_spec.py),
    # but a model built in code (dataclasses.replace, as the sweep of a Model does) reached build_reduced, whose
    # kernel looks up the first-order table only: the key was silently ignored
    from railwear.geometry.yaw_spec import _curving_class

    m = _reduced(model_factory, speed=20.0)
    base = type(m.contact)
    cls = _curving_class(base)
    contact = cls(**{f.name: getattr(m.contact, f.name) for f in dataclasses.fields(base)}, yaw_table="tabulated")
    m = dataclasses.replace(m, contact=contact)
    with pytest.raises(ValueError, match=r"yaw_table.*reduced"):
        simulate(m, 0.01, **cone(0.05))
