"""The run-time step guard (railwear/dynamics/step_guard.py; docs/dynamics.md "Step guard")."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from railwear.contact import fastsim
from railwear.dynamics import SimulationError
from railwear.dynamics import _kernels as K
from railwear.dynamics import step_guard as sg

MODELS = Path(__file__).resolve().parents[2] / "models"
G, NU = 8.2e10, 0.25


def _params(mu=0.4, nx=16, ny=16, flange=0.0):
    p = np.zeros(K.NPARAM)
    p[K.P_SPEED], p[K.P_FRICTION], p[K.P_SHEAR], p[K.P_POISSON] = 40.0, mu, G, NU
    p[K.P_NX], p[K.P_NY], p[K.P_BOUND] = nx, ny, 0.0
    if flange:
        p[K.P_FLANGE_ANGLE], p[K.P_FLANGE_FRICTION] = 0.2, flange
    return p


def _rates_at(f11, f22):
    """A builder's rates: two wheelset creep modes, a rail mode affine in f22, and modes without f."""
    return {"spin (longitudinal creep)": 2.0 * f11 * 0.46**2 / (112.0 * 40.0),
            "lateral creep": 2.0 * f22 / (1813.0 * 40.0),
            "track lateral creep damper": (2.0e5 + 2.0 * f22 / 40.0) / 400.0,
            "track lateral damper": 2.0e5 / 400.0, "vertical Hertz": 1300.0, "primary spring": 80.0}


def test_rk4_amplification_is_rk4_of_the_exponential():
    # RK4 is the degree-4 Taylor polynomial of exp(z): |R(-x) - e^-x| <= x^5/120 (Hairer & Wanner II, IV.2)
    x = np.linspace(0.0, 0.5, 11)
    assert np.all(np.abs(sg.rk4_real_amplification(x) - np.exp(-x)) <= x**5 / 120.0 + 1e-16)
    # the real-axis stability limit 2.785 (Hairer & Wanner II, fig. IV.2.1): |R| = 1 there, < 1 just inside
    assert sg.rk4_real_amplification(2.7853) == pytest.approx(1.0, abs=2e-4)
    assert sg.rk4_real_amplification(2.7) < 1.0 < sg.rk4_real_amplification(2.9)


def test_creep_rate_model_takes_the_affine_creep_modes_only():
    m = sg.creep_rate_model(_rates_at, 9.0e6, 8.0e6, _params())
    assert m.names == ("spin (longitudinal creep)", "lateral creep", "track lateral creep damper")
    assert m.wheelset_mode.tolist() == [True, True, False]
    for i, name in enumerate(m.names):  # the affine form reproduces the rates at other coefficients
        assert m.base[i] + m.per_f11[i] * 3.0e6 + m.per_f22[i] * 2.0e7 == pytest.approx(_rates_at(3.0e6, 2.0e7)[name])
    assert m.base[2] == pytest.approx(500.0)
    # the FASTSIM grid's unsaturated slope over Kalker's coefficient: 1.065 on 16 x 16, 1.134 on 8 x 8
    assert m.grid_factor == pytest.approx(1.0646, abs=2e-4)
    assert sg.creep_rate_model(_rates_at, 9.0e6, 8.0e6, _params(nx=8, ny=8)).grid_factor == pytest.approx(1.1338, abs=2e-4)
    assert sg.creep_rate_model(_rates_at, 9.0e6, 8.0e6, _params(flange=0.5)).friction == 0.5  # the stiffer μ
    with pytest.raises(ValueError, match="f11, f22"):
        sg.creep_rate_model(_rates_at, 0.0, 8.0e6, _params())


def test_wheel_creep_coefficients_are_kalkers():
    # Kalker's table (Kalker 1967; Kalker 1990, table E3) at a/b = 1, ν = 0.25: C11 = 4.12, C22 = 3.67
    a = 5.0e-3
    normal = np.array([[[8.0e4, 0.0], [4.0e4, 3.0e4]]])  # (1 row, 2 wheels, 2 patches); a patch without load
    semi = np.full(normal.shape, a)
    f11, f22 = sg.wheel_creep_coefficients(normal, semi, semi, G, NU)
    assert f11.shape == (1, 2)
    assert f11[0, 0] == pytest.approx(G * a * a * 4.12, rel=3e-3)
    assert f22[0, 0] == pytest.approx(G * a * a * 3.67, rel=3e-3)
    assert f11[0, 1] == pytest.approx(2.0 * f11[0, 0], rel=1e-12)  # two loaded patches add
    with pytest.raises(ValueError, match="normal, a, b"):
        sg.wheel_creep_coefficients(normal, semi[..., :1], semi, G, NU)


def test_tangent_is_fastsims_slope_and_falls_with_saturation():
    m = sg.creep_rate_model(_rates_at, 9.0e6, 8.0e6, _params())
    a, b, n = 6.0e-3, 4.0e-3, 7.0e4
    one = np.ones((1, 1))

    def tangents(xi, eta, phi=0.0):
        return sg.wheel_creep_tangents(n * one, a * one, b * one, xi * one, eta * one, phi * one, m)

    def fx(xi):
        return fastsim(a, b, n, xi, 0.0, 0.0, shear_modulus=G, poisson_ratio=NU, friction=0.4, nx=16, ny=16).fx

    t11, t22 = tangents(1.0e-6, 0.0)
    assert t11[0] == pytest.approx(-fx(1.0e-6) / 1.0e-6, rel=1e-9)  # the public FASTSIM's secant, linear range
    lin11, lin22 = sg.wheel_creep_coefficients(n * one, a * one, b * one, G, NU)
    assert t22[0] == pytest.approx(m.grid_factor * lin22[0], rel=1e-9)
    d = 1.0e-6  # deep in full slip the force hardly changes with the creepage
    s11, _ = tangents(0.05, 0.0)
    assert s11[0] == pytest.approx(abs(fx(0.05 + d) - fx(0.05 - d)) / (2 * d), rel=0.05)
    assert s11[0] < 0.02 * t11[0]
    assert 0.0 < tangents(2.0e-3, 1.0e-3, 0.5)[0][0] < t11[0]  # partial slip with spin: in between


def test_step_growth_is_the_largest_stretch():
    m = sg.creep_rate_model(_rates_at, 9.0e6, 8.0e6, _params())
    h, nt = 1.0e-4, 40
    i = m.names.index("track lateral creep damper")
    f_at = lambda x: (x / h - m.base[i]) / m.per_f22[i]  # f22 that gives λh = x on this mode  # noqa: E731
    f22 = np.full((nt, 1, 2), f_at(1.0))
    f22[5:9, 0, 1] = f_at(3.2)  # a stretch of 4 rows beyond the limit on the right wheel
    f22[20:22, 0, 1] = f_at(3.0)  # a shorter, weaker one after a long stable stretch: no sum of the two
    f11 = np.full((nt, 1, 2), 1.0)
    steps = np.full(nt, 5.0)
    g = sg.step_growth(m, h, steps, f11, f22, np.arange(nt) * 5 * h)
    expected = float(sg.rk4_real_amplification(3.2)) ** 20
    assert g.growth == pytest.approx(expected, rel=1e-9)
    assert (g.mode, g.wheel, g.time) == ("track lateral creep damper", 1, pytest.approx(8 * 5 * h))
    assert g.largest_lambda_h == pytest.approx(3.2)
    quiet = sg.step_growth(m, h, steps, f11, np.full((nt, 1, 2), f_at(2.0)), np.arange(nt) * 5 * h)
    assert quiet.growth == 1.0 and quiet.mode == ""


def _patches(nt, normal, semi):
    pat = np.zeros((nt, 2, 2, K.NPOUT))
    pat[:, :, 0, K.O_N] = normal
    pat[:, :, 0, K.O_A] = pat[:, :, 0, K.O_B] = semi
    pat[:, :, 0, K.O_XI] = 1.0e-5
    return pat


def test_check_stops_a_sustained_instability_and_passes_a_safe_run():
    f_static = G * 5.0e-3**2 * 4.12
    m = sg.creep_rate_model(_rates_at, f_static, f_static, _params())
    h_limit = sg.RK4_REAL_LIMIT / _rates_at(f_static, f_static)["track lateral creep damper"]
    safe = sg.check_step_growth(m, 0.7 * h_limit, _patches(200, 8.0e4, 5.0e-3), np.arange(200) * 0.7 * h_limit,
                                "wheelset")
    assert safe.growth == 1.0 and not safe.tangent  # stage 1 alone: the linear bound stays inside the limit
    with pytest.raises(SimulationError, match="'track lateral creep damper'.*wheelset 0, left wheel"):
        sg.check_step_growth(m, 1.2 * h_limit, _patches(200, 8.0e4, 5.0e-3), np.arange(200) * 1.2 * h_limit,
                             "wheelset")
    t = np.arange(3.0)
    assert sg.check_step_growth(None, 1.0, _patches(3, 1.0, 1.0), t[:3], "wheelset") == sg.NO_GROWTH


def test_single_wheelset_run_is_checked(monkeypatch):
    # the guard is wired into simulate: quick.toml at twice its step reaches λh 3.2 on the spin mode for a
    # few rows (growth ≈ 1.7); with the limit lowered below that the run stops
    import railwear
    from railwear.dynamics import simulate

    model = railwear.load_model(MODELS / "quick.toml")
    r = simulate(model, 0.3)
    assert r.status == "ok"
    monkeypatch.setattr(sg, "GROWTH_LIMIT", 1.0 + 1e-9)
    with pytest.raises(SimulationError, match="RK44 step 4 ms is beyond the stability limit"):
        simulate(model, 1.5, time_step=4.0e-3)


@pytest.mark.slow
def test_vehicle_beyond_the_creep_limit_stops():
    # models/manchester_r600.toml at 0.4 ms: the flexible track's lateral creep damper at λh = 2.85 at the
    # static patch, beyond RK4's 2.785; the run used to end "ok" with +35 % frictional power
    # (benchmarks/study_step_size.py, docs/dynamics.md "Solver and step size")
    import railwear
    from railwear.vehicle import simulate_vehicle

    model = railwear.load_model(MODELS / "manchester_r600.toml")
    with pytest.raises(SimulationError, match="'track lateral creep damper'"):
        simulate_vehicle(model, 1.5, time_step=4.0e-4)
