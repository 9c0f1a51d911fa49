"""Scalar WENO5 / Godunov building blocks of railwear.evolution._flux: exact values."""

import numpy as np
import pytest

from railwear.evolution._flux import godunov_slope_1d, weno5, weno5_pair, weno5_pair_split


def _cubic(x):
    return 0.7 * x**3 - x**2 + 2.0 * x + 0.3


def test_weno5_is_exact_for_a_cubic_both_biases():
    # each of the three candidate stencils interpolates Φ by a cubic, so for a cubic Φ every candidate is the
    # exact derivative and so is any convex combination (Jiang & Peng 2000, sec. 2; Osher & Fedkiw sec. 3.4)
    h, x0 = 0.1, 0.37
    phi = _cubic(x0 + np.arange(-3, 4) * h)
    d = np.diff(phi) / h  # d[k] = D⁻Φ at node k + 1 = D⁺Φ at node k
    exact = 3 * 0.7 * x0**2 - 2.0 * x0 + 2.0
    backward = weno5(*d[0:5])  # D⁻Φ at nodes 1..5, centred on node 3
    forward = weno5(*d[1:6][::-1])  # D⁺Φ at nodes 5..1
    assert backward == pytest.approx(exact, rel=1e-13)
    assert forward == pytest.approx(exact, rel=1e-13)


@pytest.mark.parametrize("v", [(1.0, 1.0, 1.0, 1.0, -1.0), (-1.0, 1.0, 1.0, 1.0, 1.0)])
def test_weno5_ignores_the_stencil_across_a_kink(v):
    # ENO property: a jump in one outer difference gets weight O(ε²); the result is the smooth slope 1
    assert weno5(*v) == pytest.approx(1.0, abs=1e-12)


def test_weno5_pair_equals_two_single_evaluations():
    rng = np.random.default_rng(7)
    windows = rng.normal(size=(200, 5)) * rng.choice([1e-9, 1.0, 1e4], size=(200, 1))
    windows[:3] = 0.0  # flat data: the ε floor keeps the weights finite
    for v in windows:
        fwd, rev = weno5_pair(*v)
        # same indicators up to the order of round-off in s1 ↔ s3 (algebraically equal formulas)
        tol = 1e-12 * np.abs(v).max() + 1e-300
        assert np.isfinite(fwd) and np.isfinite(rev)
        assert abs(fwd - weno5(*v)) <= tol
        assert abs(rev - weno5(*v[::-1])) <= tol


def test_weno5_pair_split_equals_weno5_pair_to_round_off():
    # the split form (graph kernel) is weno5_pair rearranged: equal in exact arithmetic, so the two agree
    # to round-off on any window, flat, tiny, large, kinked; a wrong coefficient moves them apart by O(1)
    rng = np.random.default_rng(11)
    windows = rng.normal(size=(400, 5)) * rng.choice([1e-30, 1e-9, 1.0, 1e4], size=(400, 1))
    windows[:3] = 0.0
    windows[3:50, 2:] += 5.0 * rng.choice([-1.0, 1.0], size=(47, 1))  # a jump inside the window
    for v in windows:
        fwd, rev = weno5_pair_split(*v)
        ref_fwd, ref_rev = weno5_pair(*v)
        tol = 1e-13 * np.abs(v).max()
        assert np.isfinite(fwd) and np.isfinite(rev)
        assert abs(fwd - ref_fwd) <= tol
        assert abs(rev - ref_rev) <= tol


def test_weno5_pair_split_exact_for_a_cubic_and_eno_at_a_kink():
    # the cubic: every candidate stencil is exact, so is the split form (as test_weno5_is_exact_for_a_cubic)
    h, x0 = 0.1, 0.37
    d = np.diff(_cubic(x0 + np.arange(-3, 4) * h)) / h
    exact = 3 * 0.7 * x0**2 - 2.0 * x0 + 2.0
    assert weno5_pair_split(*d[0:5])[0] == pytest.approx(exact, rel=1e-13)
    assert weno5_pair_split(*d[1:6])[1] == pytest.approx(exact, rel=1e-13)
    # a jump in the last difference: the backward slope keeps the smooth value 1 (weight O(ε²))
    assert weno5_pair_split(1.0, 1.0, 1.0, 1.0, -1.0)[0] == pytest.approx(1.0, abs=1e-12)
    assert weno5_pair_split(-1.0, 1.0, 1.0, 1.0, 1.0)[1] == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize(
    "speed, pm, pp, expected",
    [
        (1.0, 2.0, 3.0, 2.0),  # F > 0, both slopes > 0: upwind is the backward slope
        (1.0, -3.0, -2.0, 2.0),  # F > 0, both < 0: the forward slope
        (1.0, -1.0, 1.0, 0.0),  # F > 0, a minimum between the slopes (rarefaction): |p| = 0
        (1.0, 1.0, -2.0, 2.0),  # F > 0, a shock: the larger of the two
        (-1.0, 2.0, 3.0, 3.0),  # F < 0 mirrored
        (-1.0, 1.0, -2.0, 0.0),
    ],
)
def test_godunov_slope_1d_exact_cases(speed, pm, pp, expected):
    # Rouy & Tourin (1992): |p| = max(±p⁻, ∓p⁺, 0)
    assert godunov_slope_1d(speed, pm, pp) == expected


def test_weno5_is_fifth_order_on_smooth_data():
    # with the Jiang & Peng (2000) linear weights (0.1, 0.6, 0.3) the nonlinear weights tend to them on smooth
    # data and the combination is the fifth-order upwind-biased difference; any other convex weights leave
    # third order (a cubic, above, cannot tell them apart). Measured on exp(0.8x): orders 4.96, 4.99
    # (h = 0.1, 0.05, 0.025); band ≥ 4.8
    x0 = 0.37
    errs = []
    for h in (0.1, 0.05, 0.025):
        d = np.diff(np.exp(0.8 * (x0 + np.arange(-3, 4) * h))) / h
        errs.append(abs(weno5(*d[0:5]) - 0.8 * np.exp(0.8 * x0)))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(orders >= 4.8), orders
    assert errs[-1] == pytest.approx(3.969e-10, rel=0.01, abs=0)  # measured 3.9688e-10
