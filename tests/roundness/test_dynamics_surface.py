"""Issue 11, item 2: the single wheelset's dynamics see the wheel surface r(s, τ) (railwear.dynamics._surface,
railwear.dynamics.surface_system).

- no surface: the kernel's arrays are bit-identical to the code before the surface (reference arrays of
  models/quick.toml written by commit d5ca063, tests/roundness/data/quick_reference_d5ca063.npz), and a zero
  surface on rigid rails gives the same arrays bit for bit;
- the (s, τ) deposit: Σ over τ equals the line deposit to round-off (energy and wear);
- helpers: the spin angle from a rotation matrix, the periodic interpolation (exact for a trigonometric
  polynomial of low order to its third-order error; exact for an axisymmetric deviation), the τ weights'
  sum and first moment;
- the vertical track under the wheelset: its static deflection, and the normal force per radius deviation
  N/r̃ of a seeded harmonic against the closed-form H_N of railwear.track.vertical (the same lumped system:
  wheel mass, linearised Hertz spring, rail, pad, sleeper, ballast) over several orders and two speeds.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from railwear.dynamics import _surface as S
from railwear.dynamics._kernels import rotation_from_vector

DATA = Path(__file__).parent / "data"
QUICK = Path(__file__).parents[2] / "models" / "quick.toml"


def _rot(v):
    out = np.empty((3, 3))
    rotation_from_vector.py_func(np.asarray(v, dtype=float), out)
    return out


def test_spin_angle_recovers_the_rotation_about_the_axle():
    # A = R_track · Rz(ψ) · Rx(φ) · Ry(θ): the helper returns θ for any small track angles, yaw and roll
    from scipy.spatial.transform import Rotation

    for theta in (0.3, 2.0, -2.9, 3.1):
        for yaw, roll, alpha, beta in ((0.0, 0.0, 0.0, 0.0), (0.004, -0.002, 0.001, -0.003)):
            ca, sa, cb, sb = math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta)
            R = Rotation.from_euler("ZY", [alpha, -beta]).as_matrix()
            A = R @ Rotation.from_euler("ZXY", [yaw, roll, theta]).as_matrix()
            got = S.spin_angle.py_func(A, ca, sa, cb, sb, yaw, roll)
            assert math.remainder(got - theta, 2 * math.pi) == pytest.approx(0.0, abs=1e-12)


def test_periodic_interpolation_is_third_order_and_exact_for_an_axisymmetric_surface():
    errs = []
    for nt in (64, 128, 256):
        tau = 2 * np.pi * np.arange(nt) / nt
        row = np.cos(5 * tau + 0.3)
        x = np.linspace(0.0, 2 * np.pi, 997)
        e = max(abs(S._row_at.py_func(row, t)[0] - math.cos(5 * t + 0.3)) for t in x)
        errs.append(e)
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(orders > 2.8), orders  # Keys 1981: third order
    const = np.full(32, 2.5e-6)
    for t in (0.0, 0.1, 3.0, 6.2):
        v, dv = S._row_at.py_func(const, t)
        assert v == pytest.approx(2.5e-6, rel=1e-14, abs=0) and dv == pytest.approx(0.0, abs=1e-15)


@pytest.mark.parametrize("tau_c, half", [(0.01, 0.013), (6.27, 0.013), (1.0, 0.0), (3.0, 0.2)])
def test_tau_weights_sum_to_one_and_keep_the_centre(tau_c, half):
    s = np.linspace(0.0, 0.1, 41)
    nt = 64
    dep = np.zeros((s.size, nt))
    strip = np.array([1.0, 2.0, 3.0, 2.0])
    line = np.zeros(s.size)
    S.deposit_surface.py_func(s, 0.05, 1.0, 0.004, 4, strip, 8.0 * 0.002, 0.5, tau_c, half, line, dep)
    ref = np.zeros(s.size)
    S.deposit_line_energy.py_func(s, 0.05, 1.0, 0.004, 4, strip, 8.0 * 0.002, 0.5, ref)
    assert ref.sum() > 0
    assert np.abs(dep.sum(axis=1) - ref).max() <= 1e-15 * ref.max()
    # the hat functions reproduce linear functions: the weights' first moment is the patch centre
    if half < tau_c < 2 * np.pi - half - 4 * np.pi / nt:
        w = dep.sum(axis=0) / dep.sum()
        tau = 2 * np.pi * np.arange(nt) / nt
        assert np.sum(w * tau) == pytest.approx(tau_c, rel=1e-13, abs=0)


REFERENCE_FIELDS = ("t", "lateral_shift", "vertical", "spin", "normal_force", "creep_force_x", "line_energy",
                    "line_wear", "dissipated_power", "rotation_vector")
REFERENCE_DURATION_S = 0.05  # the reference run of models/quick.toml (written by commit d5ca063)


@pytest.fixture(scope="module")
def quick():
    from railwear.model import load_model

    return load_model(QUICK)


@pytest.fixture(scope="module")
def quick_runs(quick):
    """models/quick.toml for 0.05 s: without a surface, and with a zero surface on rigid rails."""
    from railwear.dynamics import simulate
    from railwear.dynamics.inputs import wheel_rail_profiles
    from railwear.roundness.surface import WheelSurface

    wheels, _ = wheel_rail_profiles(quick)
    zero = (WheelSurface.from_profile(wheels[0], 64, quick.wheelset.nominal_radius_m, max_order=16),
            WheelSurface.from_profile(wheels[1], 64, quick.wheelset.nominal_radius_m, max_order=16))
    plain = simulate(quick, REFERENCE_DURATION_S)
    surf = simulate(quick, REFERENCE_DURATION_S, surface=zero, vertical_track=False)
    return plain, surf


def test_no_surface_is_bit_identical_to_the_code_before_the_surface(quick_runs):
    plain, _ = quick_runs
    ref = np.load(DATA / "quick_reference_d5ca063.npz")
    # bit for bit up to issue 13's packed kernel call (13f27d7), which changed the last bits of the
    # forces (measured: ≤ 1.3e-14 of each field's largest value, normal force; the time grid and spin
    # still equal), and the irregularity's row sums (2026-12-18, railwear/dynamics/irregularity.py: the
    # track moved by ≤ 1 ulp; measured: creep force x 3.0e-13, dissipated power 1.3e-13, normal force
    # 3.5e-14, lateral shift 1e-15 of each field's largest value): the fields agree to 1e-12 of their
    # largest value, far below any physical change
    for name in REFERENCE_FIELDS:
        a, b = np.asarray(getattr(plain, name)), ref[name]
        assert a.shape == b.shape and np.all(np.abs(a - b) <= 1e-12 * np.max(np.abs(b))), name


def test_a_zero_surface_on_rigid_rails_changes_nothing_bit_for_bit(quick_runs):
    plain, surf = quick_runs
    for name in REFERENCE_FIELDS:
        assert np.array_equal(getattr(plain, name), getattr(surf, name)), name
    assert plain.surface_energy is None and surf.surface_energy is not None


def test_surface_deposit_adds_up_to_the_line_deposit(quick_runs):
    _, surf = quick_runs
    for cells, line in ((surf.surface_energy, surf.line_energy), (surf.surface_wear, surf.line_wear)):
        assert line.max() > 0
        assert np.abs(cells.sum(axis=2) - line).max() <= 1e-13 * np.abs(line).max()
        assert cells.min() >= 0.0


def test_surface_grid_must_match_the_profile(quick):
    from railwear.dynamics import simulate
    from railwear.dynamics.inputs import wheel_rail_profiles
    from railwear.roundness.surface import WheelSurface

    wheels, _ = wheel_rail_profiles(quick)
    bad = WheelSurface.from_profile(wheels[0].resample(step=2e-3), 64, 0.46, max_order=16)
    with pytest.raises(ValueError, match="surface"):
        simulate(quick, 0.01, surface=bad)
    from railwear.track.vertical import BALLASTED_60E1_MPE2017, lumped_from_discrete

    neg = replace(lumped_from_discrete(BALLASTED_60E1_MPE2017), pad_stiffness_N_per_m=-1.0)
    with pytest.raises(ValueError, match="vertical_track.pad_stiffness_N_per_m"):
        simulate(quick, 0.01, vertical_track=neg)


@pytest.fixture(scope="module")
def tangent_250(quick):
    """quick.toml centred on an ideal track (no irregularity), fine output (the harmonic fit)."""
    from railwear.model import IrregularitySpec

    return replace(quick, simulation=replace(quick.simulation, output_interval_s=2.5e-4, initial_lateral_shift_m=0.0),
                   track=replace(quick.track, irregularity=IrregularitySpec(kind="none")))


def _static_hertz_stiffness(model):
    from railwear.dynamics.inputs import build_table, static_state, wheel_rail_profiles
    from railwear.dynamics.system import GRAVITY

    wheels, rails = wheel_rail_profiles(model)
    table, _ = build_table(model, wheels, rails)
    ws, ct = model.wheelset, model.contact
    e_star = ct.youngs_modulus_Pa / (2 * (1 - ct.poisson_ratio**2))
    return static_state(table, 0.0, ws.mass_kg * GRAVITY + ws.vertical_load_N, e_star)[3][0][3]


# measured 2026-12-17 (tests/roundness, load 14): |ratio − 1| ≤ 1e-3 and |Δphase| ≤ 1e-3 rad up to order 12,
# 1 % at orders 15–20 (360–480 Hz: the cubic τ interpolation on 128 nodes), 4 % at order 30 (721 Hz)
@pytest.mark.parametrize("speed_kmh, order", [(120.0, 3), (120.0, 12), (250.0, 2), (250.0, 8)])
def test_normal_force_per_radius_deviation_equals_the_closed_form_track_model(tangent_250, speed_kmh, order):
    """The Exudyn wheelset on the lumped track (Exudyn items) against H_N = 1/(α_W + α_H + α_T) of
    railwear.track.vertical for the same system (wheel mass m/2 per wheel, linearised Hertz spring, the
    time-domain track of railwear.dynamics.surface_system): a seeded 1 µm harmonic of the given order."""
    from railwear.dynamics.surface_system import default_vertical_track
    from railwear.roundness.loop_check import harmonic_response, predicted_normal_transfer

    model = replace(tangent_250, simulation=replace(tangent_250.simulation, speed_m_per_s=speed_kmh / 3.6))
    k_h = _static_hertz_stiffness(model)
    track = default_vertical_track(0.5 * model.wheelset.mass_kg, k_h)
    f = order * model.simulation.speed_m_per_s / (2 * math.pi * model.wheelset.nominal_radius_m)
    r = harmonic_response(model, order, settle_s=0.05, measure_s=max(0.05, 4.0 / f), contact_damping_ratio=0.0)
    h = predicted_normal_transfer(model, track, order, model.simulation.speed_m_per_s, k_h)
    for side in range(2):
        ratio = r.normal_per_deviation[side] / h
        assert abs(ratio) == pytest.approx(1.0, abs=3e-3)
        assert abs(np.angle(ratio)) <= 3e-3
    assert r.fit_residual < 0.02


BRAKE_TORQUE_NM = 1840.0  # about the axle: Fx0 ≈ −2 kN per wheel (9 % of μN), the creep term of the growth


# measured 2026-12-17 (load 14), |ΔP| ratio dynamics / model: 250 km/h orders 5, 10, 20: 1.026, 1.002, 0.975;
# 120 km/h orders 8, 15: 1.086, 1.006; below ~50 Hz (order 2 at 250, 3 at 120 km/h) 1.16-1.25: the towing
# spring (20 Hz) and FASTSIM's non-linear creep law, which the model leaves out
@pytest.mark.parametrize("speed_kmh, order, tol", [(250.0, 5, 0.05), (250.0, 10, 0.02), (120.0, 15, 0.03)])
def test_patch_power_per_radius_deviation_follows_the_linearised_model_with_the_spin(tangent_250, speed_kmh, order,
                                                                                     tol):
    """The full loop's power modulation ΔP/r̃ (which sets λ_n = −(β/ρ)/(V W)·F_n·ΔP/r̃) against
    railwear.roundness.loop_check.power_transfer_with_spin: the linearised model of docs/roundness.md with
    the wheelset's spin and forward motion as degrees of freedom and the spin-creep power ∝ N^(4/3)."""
    from railwear.dynamics.surface_system import default_vertical_track
    from railwear.roundness.loop_check import harmonic_response, power_transfer_with_spin

    model = replace(tangent_250, simulation=replace(tangent_250.simulation, speed_m_per_s=speed_kmh / 3.6))
    V = model.simulation.speed_m_per_s
    ws = model.wheelset
    k_h = _static_hertz_stiffness(model)
    track = default_vertical_track(0.5 * ws.mass_kg, k_h)
    free = harmonic_response(model, order, settle_s=0.08, measure_s=0.05, contact_damping_ratio=0.0)
    brake = np.array([0.0, 0.0, 0.0, 0.0, -BRAKE_TORQUE_NM, 0.0])
    f = order * V / (2 * math.pi * ws.nominal_radius_m)
    r = harmonic_response(model, order, settle_s=0.08, measure_s=max(0.05, 4.0 / f), contact_damping_ratio=0.0,
                          extra_force=lambda t, q, qd: brake)
    assert r.mean_creep_force_x_N[0] == pytest.approx(-BRAKE_TORQUE_NM / (2 * ws.nominal_radius_m), rel=0.02)
    model_dp = power_transfer_with_spin(
        [order], speed_m_per_s=V, wheel_radius_m=ws.nominal_radius_m, normal_load_N=r.mean_normal_N[0],
        patch_power_W=r.mean_power_W[0], longitudinal_force_N=r.mean_creep_force_x_N[0], track=track,
        unsprung_mass_kg=0.5 * ws.mass_kg, contact_stiffness_N_per_m=k_h, spin_inertia_kg_m2=ws.spin_inertia_kg_m2,
        wheelset_mass_kg=ws.mass_kg, spin_power_W=free.mean_power_W[0])[0]
    ratio = r.power_per_deviation[0] / model_dp
    assert abs(ratio) == pytest.approx(1.0, abs=tol)
    assert abs(np.angle(ratio)) <= 0.05


# measured 2026-12-17 (load 14), 200 km/h, −Re(ΔP/r̃) [W/m] of orders 6..11: 2.08e5, 2.83e5, 3.50e5, 3.55e5,
# 2.11e5, −9.5e4 (the peak at 9; f·πD/V = 8.6 with the 165 Hz minimum of Re H_N of the time-domain track)
@pytest.mark.parametrize("speed_kmh", [200.0, 300.0])
def test_fastest_growing_order_of_the_full_loop_follows_f_pi_d_over_v(tangent_250, speed_kmh):
    """Coasting (Fx0 = 0): the full loop's growth, ∝ −Re(ΔP/r̃) (λ_n = −(β/ρ)/(V W)·F_n·ΔP/r̃, F_n ≈ 1 here),
    peaks at the order n ≈ f_k·πD/V of the growth frequency f_k (minimum of Re H_N) of the same track."""
    from railwear.dynamics.surface_system import default_vertical_track
    from railwear.roundness.growth import growth_frequencies
    from railwear.roundness.loop_check import harmonic_response

    model = replace(tangent_250, simulation=replace(tangent_250.simulation, speed_m_per_s=speed_kmh / 3.6))
    V, ws = model.simulation.speed_m_per_s, model.wheelset
    k_h = _static_hertz_stiffness(model)
    f_k = growth_frequencies(default_vertical_track(0.5 * ws.mass_kg, k_h), 0.5 * ws.mass_kg, k_h)[0]
    n_pred = f_k * math.pi * 2 * ws.nominal_radius_m / V
    orders = range(max(1, int(n_pred) - 3), int(n_pred) + 4)
    growth = []
    for n in orders:
        f = n * V / (2 * math.pi * ws.nominal_radius_m)
        r = harmonic_response(model, n, settle_s=0.05, measure_s=max(0.04, 4.0 / f), contact_damping_ratio=0.0)
        growth.append(-r.power_per_deviation[0].real)
    n_best = list(orders)[int(np.argmax(growth))]
    assert abs(n_best - n_pred) <= 1.0, (n_best, n_pred, growth)
    assert max(growth) > 0
