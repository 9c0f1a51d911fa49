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


K_HERTZ = 1.5e9  # a static contact stiffness per wheel [N/m]


def _rates_at(f11, f22, k=K_HERTZ):
    """A builder's rates: two wheelset creep modes, a rail mode affine in f22, two Hertz modes (ω² affine in
    k) and modes without contact numbers."""
    return {"spin (longitudinal creep)": 2.0 * f11 * 0.46**2 / (112.0 * 40.0),
            "lateral creep": 2.0 * f22 / (1813.0 * 40.0),
            "track lateral creep damper": (2.0e5 + 2.0 * f22 / 40.0) / 400.0,
            "track lateral damper": 2.0e5 / 400.0, "vertical Hertz": math.sqrt(2.0 * k / 1813.0),
            "track mass on Hertz spring": math.sqrt((2.0 * k + 1.0e6) / 300.0), "primary spring": 80.0}


def test_rk4_amplification_is_rk4_of_the_exponential():
    # RK4 is the degree-4 Taylor polynomial of exp(z): |R(-x) - e^-x| <= x^5/120 (Hairer & Wanner II, IV.2)
    x = np.linspace(0.0, 0.5, 11)
    assert np.all(np.abs(sg.rk4_real_amplification(x) - np.exp(-x)) <= x**5 / 120.0 + 1e-16)
    # the real-axis stability limit 2.785 (Hairer & Wanner II, fig. IV.2.1): |R| = 1 there, < 1 just inside
    assert sg.rk4_real_amplification(2.7853) == pytest.approx(1.0, abs=2e-4)
    assert sg.rk4_real_amplification(2.7) < 1.0 < sg.rk4_real_amplification(2.9)


def test_rk4_amplification_on_the_imaginary_axis():
    # |R(iy)|² = 1 − y⁶/72 + y⁸/576 (R the degree-4 Taylor polynomial of e^z, z = iy): 1 at 2√2
    # (Hairer & Wanner II, fig. IV.2.1), the complex polynomial evaluated directly elsewhere
    y = np.linspace(0.1, 3.5, 35)
    z = 1j * y
    assert np.allclose(sg.rk4_imaginary_amplification(y), np.abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24), rtol=1e-13)
    assert sg.rk4_imaginary_amplification(2.0 * math.sqrt(2.0)) == pytest.approx(1.0, abs=1e-14)
    assert sg.rk4_imaginary_amplification(2.7) < 1.0 < sg.rk4_imaginary_amplification(2.9)


def test_contact_stiffness_is_hertz_dn_dd():
    # Hertz (railwear.contact's hertz_kernel, Johnson 1985 §4.2): dN/dδ at the load N and its approach δ; the
    # guard's 1.5 N/δ per patch must give it, and an unloaded patch adds nothing
    from railwear.contact._kernels import hertz_kernel

    out = np.empty(5)
    loads, approach, dndd = (6.0e4, 3.0e4), [], []
    for n, (A, B) in zip(loads, ((0.5, 3.0), (2.0, 1.2))):
        hertz_kernel(n, A, B, 1.15e11, out)
        approach.append(out[3])
        dndd.append(out[4])
    k = sg.wheel_contact_stiffness(np.array([[loads[0], 0.0], [loads[0], loads[1]]]),
                                   np.array([[approach[0], 0.0], [approach[0], approach[1]]]))
    assert k == pytest.approx([dndd[0], dndd[0] + dndd[1]], rel=1e-12)


def test_step_rate_model_takes_the_affine_contact_modes_only():
    m = sg.step_rate_model(_rates_at, 9.0e6, 8.0e6, _params(), K_HERTZ)
    assert m.names == ("spin (longitudinal creep)", "lateral creep", "track lateral creep damper")
    for i, name in enumerate(m.names):  # the affine form reproduces the rates at other coefficients
        assert m.base[i] + m.per_f11[i] * 3.0e6 + m.per_f22[i] * 2.0e7 == pytest.approx(_rates_at(3.0e6, 2.0e7)[name])
    assert m.base[2] == pytest.approx(500.0)
    # the FASTSIM grid's unsaturated slope over Kalker's coefficient, exactly (1 + 1/nx)(1 + 1/(2 ny²)): the
    # traction is accumulated one cell ahead of the exact (a_j - x) ξ/L1, and the strip sum is a midpoint
    # rule of ∫(1 - y²/b²) dy (derived for the linear range of railwear.contact's fastsim_kernel)
    for nx, ny in ((16, 16), (8, 8), (20, 10), (6, 12)):
        factor = sg.step_rate_model(_rates_at, 9.0e6, 8.0e6, _params(nx=nx, ny=ny), K_HERTZ).grid_factor
        assert factor == pytest.approx((1 + 1 / nx) * (1 + 1 / (2 * ny**2)), rel=1e-12)
    assert sg.step_rate_model(_rates_at, 9.0e6, 8.0e6, _params(flange=0.5), K_HERTZ).friction == 0.5  # the stiffer μ
    assert m.hertz_names == ("vertical Hertz", "track mass on Hertz spring")
    for i, name in enumerate(m.hertz_names):  # ω² affine in k
        assert math.sqrt(m.hertz_base[i] + m.hertz_per_k[i] * 3.0e9) == pytest.approx(_rates_at(1.0, 1.0, 3.0e9)[name])
    with pytest.raises(ValueError, match="f11"):
        sg.step_rate_model(_rates_at, 0.0, 8.0e6, _params(), K_HERTZ)
    with pytest.raises(ValueError, match="not affine"):
        sg.step_rate_model(lambda f11, f22, k=K_HERTZ: {"vertical Hertz": k**0.25}, 9.0e6, 8.0e6, _params(), K_HERTZ)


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
    m = sg.step_rate_model(_rates_at, 9.0e6, 8.0e6, _params(), K_HERTZ)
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
    m = sg.step_rate_model(_rates_at, 9.0e6, 8.0e6, _params(), K_HERTZ)
    h, nt = 1.0e-4, 40
    i = m.names.index("track lateral creep damper")
    f_at = lambda x: (x / h - m.base[i]) / m.per_f22[i]  # f22 that gives λh = x on this mode  # noqa: E731
    f22 = np.full((nt, 2, 2), f_at(1.0))  # two wheelsets
    f22[5:9, 1, :] = f_at(3.2)  # a stretch of 4 rows beyond the limit on wheelset 1
    f22[20:22, 1, :] = f_at(3.0)  # a shorter, weaker one after a long stable stretch: no sum of the two
    f22[30, 0, 0], f22[30, 0, 1] = 2.0 * f_at(3.1) - f_at(0.5), f_at(0.5)  # unequal wheels: their mean
    f11 = np.full((nt, 2, 2), 1.0)
    steps = np.full(nt, 5.0)
    g = sg.step_growth(m, h, steps, f11, f22, np.arange(nt) * 5 * h)
    expected = float(sg.rk4_real_amplification(3.2)) ** 20
    assert g.growth == pytest.approx(expected, rel=1e-9)
    assert (g.mode, g.wheelset, g.time) == ("track lateral creep damper", 1, pytest.approx(8 * 5 * h))
    assert g.largest_lambda_h == pytest.approx(3.2)
    alone = sg.step_growth(m, h, steps, f11[:, :1], f22[:, :1], np.arange(nt) * 5 * h)  # wheelset 0: the mean 3.1
    assert alone.growth == pytest.approx(float(sg.rk4_real_amplification(3.1)) ** 5, rel=1e-9)
    quiet = sg.step_growth(m, h, steps, f11, np.full((nt, 2, 2), f_at(2.0)), np.arange(nt) * 5 * h)
    assert quiet.growth == 1.0 and quiet.mode == ""


def _patches(nt, normal, semi, penetration=1.0):
    pat = np.zeros((nt, 2, 2, K.NPOUT))
    pat[:, :, 0, K.O_N] = normal
    pat[:, :, 0, K.O_A] = pat[:, :, 0, K.O_B] = semi
    pat[:, :, 0, K.O_XI] = 1.0e-5
    pat[:, :, 0, K.O_PEN] = penetration  # 1 m: a soft contact, Hertz modes far from their limit
    return pat


def test_check_stops_a_sustained_instability_and_passes_a_safe_run():
    f_static = G * 5.0e-3**2 * 4.12
    m = sg.step_rate_model(_rates_at, f_static, f_static, _params(), K_HERTZ)
    h_limit = sg.RK4_REAL_LIMIT / _rates_at(f_static, f_static)["track lateral creep damper"]
    safe = sg.check_step_growth(m, 0.7 * h_limit, _patches(200, 8.0e4, 5.0e-3), np.arange(200) * 0.7 * h_limit,
                                "wheelset")
    assert safe.growth == 1.0 and not safe.tangent  # stage 1 alone: the linear bound stays inside the limit
    with pytest.raises(SimulationError, match="'track lateral creep damper'.*on wheelset 0"):
        sg.check_step_growth(m, 1.2 * h_limit, _patches(200, 8.0e4, 5.0e-3), np.arange(200) * 1.2 * h_limit,
                             "wheelset")
    t = np.arange(3.0)
    # the Hertz modes beyond their limit: the stiffness 1.5 N/δ of every row puts "vertical Hertz" at 1.2 × 2√2
    # (and the light track mass on its Hertz spring further)
    k_beyond = (1.2 * sg.RK4_IMAGINARY_LIMIT / (0.5 * h_limit))**2 * 1813.0 / 2.0
    with pytest.raises(SimulationError, match="Hertz spring'.*limit for this mode is 2.828"):
        sg.check_step_growth(m, 0.5 * h_limit, _patches(200, 8.0e4, 5.0e-3, 1.5 * 8.0e4 / k_beyond),
                             np.arange(200) * 0.5 * h_limit, "wheelset")
    assert sg.check_step_growth(None, 1.0, _patches(3, 1.0, 1.0), t[:3], "wheelset") == sg.NO_GROWTH


def test_a_step_beyond_a_static_limit_is_refused_first():
    rates = {"vertical Hertz": 1000.0, "lateral creep": 500.0, "yaw suspension damper": 100.0}
    assert sg.static_limit_message(rates, 2.8e-3, "wheelset") is None  # ωh 2.8 < 2√2, λh 1.4 < 2.785
    message = sg.static_limit_message(rates, 2.9e-3, "wheelset")
    assert "'vertical Hertz' mode at the static state (1.03 × the limit" in message
    assert "'lateral creep' mode" in sg.static_limit_message({"lateral creep": 500.0}, 5.6e-3, "vehicle")
    with pytest.raises(SimulationError, match="at the static state"):
        sg.check_step_growth(None, 2.9e-3, np.zeros((2, 2, 2, K.NPOUT)), np.zeros(2), "wheelset", rates)


def test_single_wheelset_runs_are_checked(monkeypatch):
    # quick.toml's step is 1 ms (vertical Hertz at 0.4 of the limit). At 3 ms ωh = 3.26 > 2√2 at the static
    # state, and the run used to end "ok" (the frozen-coefficient growth was 6e8). At 2 ms the spin mode
    # reaches λh 3.1 for a few rows (growth ≈ 1.5, passes): with the limit lowered the growth stops the run.
    import railwear
    from railwear.dynamics import simulate

    model = railwear.load_model(MODELS / "quick.toml")
    assert simulate(model, 0.3).status == "ok"
    gone = simulate(model, 1.0, time_step=3.0e-3)  # it leaves the contact table: the status says so,
    assert gone.status == "left_table_range"  # and the message names the step beside it
    assert "left the contact table" in gone.message
    assert "beyond RK4's stability limit of the 'vertical Hertz'" in gone.message
    # a run that ends before it leaves raises. Where it leaves moves with round-off (the unstable growth
    # starts from it): 0.81 s, 0.45 s, 0.22 s after three round-off changes of the track in 2026-12, so the
    # shorter run is taken from this run's own exit time
    t_left = float(gone.t[-1])
    assert 0.05 < t_left < 0.95  # it leaves well before the run's end
    with pytest.raises(SimulationError, match="step 3 ms is beyond RK4's stability limit of the 'vertical Hertz'"):
        simulate(model, 0.5 * t_left, time_step=3.0e-3)
    assert simulate(model, 1.0, time_step=2.0e-3).status == "ok"
    monkeypatch.setattr(sg, "GROWTH_LIMIT", 1.0 + 1e-9)
    with pytest.raises(SimulationError, match="'spin \\(longitudinal creep\\)' mode as the run met it"):
        simulate(model, 1.0, time_step=2.0e-3)


def _reproduces_the_step_rule(step, model):
    """The guard's affine forms at the static coefficients give the step rule's own rates (the seam
    between the builder's rate function and the guard)."""
    for i, name in enumerate(model.names):
        static = model.base[i] + model.per_f11[i] * model.static_f11 + model.per_f22[i] * model.static_f22
        assert static == pytest.approx(step.rates[name], rel=1e-12), name
    for i, name in enumerate(model.hertz_names):
        assert math.sqrt(model.hertz_base[i] + model.hertz_per_k[i] * model.static_k) == pytest.approx(
            step.rates[name], rel=1e-12), name
    return True


def test_the_wheelsets_guard_model_is_its_step_rule():
    import railwear
    from railwear.dynamics.system import build_system

    system = build_system(railwear.load_model(MODELS / "quick.toml"), duration=0.01)
    try:
        assert system.step_rates.names == ("spin (longitudinal creep)", "longitudinal creep", "lateral creep",
                                           "yaw (longitudinal creep)")
        assert system.step_rates.hertz_names == ("vertical Hertz", "roll Hertz")
        assert _reproduces_the_step_rule(system.step, system.step_rates)
    finally:
        system.mbs.Reset()


@pytest.mark.slow
def test_vehicle_runs_are_checked(monkeypatch):
    # models/manchester_r600.toml at 0.4 ms: the flexible track's lateral creep damper at λh = 2.85 at the
    # static patch, beyond RK4's 2.785; the run used to end "ok" with +35 % frictional power
    # (benchmarks/study_step_size.py, docs/dynamics.md "Solver and step size"). manchester_r1200.toml at
    # 0.5 ms (0.94 of that limit at the static patch) reaches λh 3.46 in the settling (growth 115, below
    # GROWTH_LIMIT; the study found +50 % peak lateral force): with the limit lowered the growth stops it.
    import railwear
    from railwear.vehicle import build_vehicle, simulate_vehicle

    system = build_vehicle(railwear.load_model(MODELS / "manchester_r1200.toml"), duration=0.01)
    try:
        assert "track lateral creep damper" in system.step_rates.names
        assert "track mass on Hertz spring" in system.step_rates.hertz_names
        assert _reproduces_the_step_rule(system.step, system.step_rates)
    finally:
        system.mbs.Reset()
    with pytest.raises(SimulationError, match="'track lateral creep damper' mode at the static state"):
        simulate_vehicle(railwear.load_model(MODELS / "manchester_r600.toml"), 0.2, time_step=4.0e-4)
    monkeypatch.setattr(sg, "GROWTH_LIMIT", 50.0)
    with pytest.raises(SimulationError, match="'track lateral creep damper' mode as the run met it"):
        simulate_vehicle(railwear.load_model(MODELS / "manchester_r1200.toml"), 2.5, time_step=5.0e-4)


def test_reduced_wheelset_runs_are_checked():
    # the reduced model's default step is 4 ms (the yaw suspension spring at 0.4 of its limit; its default
    # runs pass the guard in tests/dynamics/test_reduced.py); at 16 ms that spring is 1.34 × beyond 2√2 at
    # the static state
    import dataclasses

    import railwear
    from railwear.dynamics import simulate

    m = railwear.load_model(MODELS / "quick.toml")
    m = dataclasses.replace(m, simulation=dataclasses.replace(m.simulation, wheelset_model="reduced"))
    expected = ("reduced wheelset simulation: the RK44 step 16 ms is beyond RK4.s stability limit of the .yaw "
                "suspension spring. mode at the static state \\(1.34 ×")
    with pytest.raises(SimulationError, match=expected):
        simulate(m, 0.1, time_step=0.016)


def test_a_users_step_keeps_the_vertical_tracks_modes():
    # the surface mode's vertical track adds its modes to the step rule's rates; with a user's step they stay in
    # the rates the static check reads (they used to be dropped)
    import railwear
    from railwear.dynamics.surface_system import default_vertical_track
    from railwear.dynamics.system import build_system

    model = railwear.load_model(MODELS / "quick.toml")
    kw = dict(duration=0.01, vertical_track=default_vertical_track(0.5 * 1813.0, 1.5e9))
    auto = build_system(model, **kw)
    user = build_system(model, time_step=5.0e-4, **kw)
    try:
        track = set(auto.step.rates) - set(build_system(model, duration=0.01).step.rates)
        assert track and track <= set(user.step.rates)
        assert user.step.time_step == 5.0e-4 and user.step.limiting_mode == "user"
    finally:
        auto.mbs.Reset()
        user.mbs.Reset()


def test_guard_kernels_run_without_jit():
    # the pure-Python bodies (what NUMBA_DISABLE_JIT=1 runs) give what the compiled kernels give
    from railwear.dynamics import _step_guard_kernels as GK

    rng = np.random.default_rng(7)
    n, a, b = rng.uniform(0.0, 9e4, (5, 2)), rng.uniform(3e-3, 8e-3, (5, 2)), rng.uniform(3e-3, 8e-3, (5, 2))
    n[0, 1] = 0.0
    xi, eta, phi = rng.normal(0, 2e-3, (5, 2)), rng.normal(0, 2e-3, (5, 2)), rng.normal(0, 0.5, (5, 2))
    for kernel, args in ((GK.wheel_creep_sums, (n, a, b, G, NU)),
                         (GK.wheel_creep_tangents, (n, a, b, xi, eta, phi, 0.4, G, NU, 40.0, 8, 8, 0.0,
                                                    np.empty((8, 8)), np.empty((8, 8)), np.empty((8, 8)),
                                                    np.empty(8), np.empty(4), np.empty(3)))):
        jit, py = (np.empty(5), np.empty(5)), (np.empty(5), np.empty(5))
        kernel(*args, *jit)
        kernel.py_func(*args, *py)
        assert np.allclose(jit, py, rtol=1e-12, atol=0.0) and np.all(np.isfinite(jit))
