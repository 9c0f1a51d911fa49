"""One walk for a patch's line energy and line wear (railwear/dynamics/_deposit.py ``deposit_line_pair``, issue 13).

1. The pair books bit for bit what two ``deposit_line_energy`` calls (energy, then wear when the wear rate
   is > 0) booked: random patches, both side signs, strips beyond either profile end, zero strips, repeated
   and non-uniform nodes, coarse and fine spacings, wear off, energy off.
2. Both against a plain reference written here (NumPy, per strip and node interval, the midpoint rule —
   exact for the linear hat functions — instead of the kernel's difference of squares): equal to
   round-off, the booked sum is the patch energy (wear volume) times the time weight, and patches inside
   the profile keep their first moment Σ s_i E_i = Σ_j E_j s_j (the strips' centres; exact for a uniform
   density integrated against hat functions: Σ_i s_i φ_i(s) = s on [s_0, s_n-1]).
3. The pure-Python function (what NUMBA_DISABLE_JIT=1 runs) books what the compiled one books.
4. The wheel surface's (s, τ) deposit (railwear/dynamics/_surface.py), whose τ columns now take only the
   nodes the line deposit can have booked, books bit for bit what the scan over all nodes booked (the
   reference: that deposit as it was, kept here).
"""

from __future__ import annotations

import math

import numba
import numpy as np
import pytest

from railwear.dynamics._deposit import deposit_line_energy, deposit_line_pair
from railwear.dynamics._surface import _hat_integral, deposit_surface

DT = 2.5e-4  # time weight [s] (a stage weight b_i h of a 1 ms step)


def _nodes(rng, n, spacing, repeats):
    steps = spacing * rng.uniform(0.2, 1.8, n - 1)
    if repeats:
        steps[rng.integers(0, n - 1, max(1, n // 20))] = 0.0  # repeated nodes (a kink sampled twice)
    return 0.01 + np.concatenate([[0.0], np.cumsum(steps)])


def _plain(s, s_c, sigma, b, strips, total, dt):
    """Reference remap: strip j (width 2b/nyc, centre s_c + σ(-b + (j + ½)Δy)) carries total·dt·p_j/Σp;
    its density over [lo, hi] is integrated against the hat functions of ``s`` by the midpoint rule on every
    overlap with a node interval; the parts beyond the ends go to the end nodes."""
    nyc = strips.size
    dy = 2.0 * b / nyc
    dep = np.zeros(s.size)
    if total <= 0.0 or strips.sum() <= 0.0:
        return dep
    energy = total * dt * strips / strips.sum()
    sa, sb = s[:-1], s[1:]
    h = sb - sa
    ok = h > 0.0
    for j in range(nyc):
        centre = s_c + sigma * (-b + (j + 0.5) * dy)  # the strip's edges as docs/conventions.md defines them
        lo, hi = centre - 0.5 * dy, centre + 0.5 * dy
        rho = energy[j] / dy
        dep[0] += rho * max(0.0, min(hi, s[0]) - lo)
        dep[-1] += rho * max(0.0, hi - max(lo, s[-1]))
        left = np.clip(np.maximum(lo, sa), sa, sb)
        right = np.clip(np.minimum(hi, sb), sa, sb)
        length = np.where(ok & (right > left), right - left, 0.0)
        mid = 0.5 * (left + right)
        frac_hi = np.where(ok, (mid - sa) / np.where(ok, h, 1.0), 0.0)  # hat of node k+1 at the midpoint
        dep[1:] += rho * length * frac_hi
        dep[:-1] += rho * length * (1.0 - frac_hi)
    return dep


def _case(rng, length, k):
    nyc = int(rng.integers(1, 33))
    strip = rng.uniform(0.0, 5e4, nyc)
    strip[rng.uniform(size=nyc) < 0.2] = 0.0  # strips without slip
    wear = rng.uniform(0.0, 1e-9, nyc)
    wear[rng.uniform(size=nyc) < 0.3] = 0.0  # other strips without wear (no cell above the law's threshold)
    b = rng.uniform(1e-4, 8e-3)
    s_c = rng.uniform(-0.2 * length, 1.2 * length)  # patches over either end as well
    sigma = 1.0 if k % 2 else -1.0
    dy = 2.0 * b / nyc
    power, wear_rate = float(strip.sum() * dy), float(wear.sum() * dy)
    if k % 7 == 3:
        wear_rate = 0.0  # no wear (the kernel's wear_rate ≤ 0)
    if k % 11 == 5:
        power = 0.0  # no energy, only wear
    if k % 13 == 6:
        power *= 1.0 + 1e-3  # a patch power that differs from the strip sum (the scale ≠ 1)
    return nyc, strip, wear, b, s_c, sigma, power, wear_rate


@pytest.mark.parametrize("spacing, repeats", [(1e-4, False), (2e-5, False), (2e-3, False), (1e-4, True)])
def test_pair_books_what_two_single_deposits_booked(spacing, repeats):
    rng = np.random.default_rng(int(spacing * 1e6) + 7 * repeats)
    s = _nodes(rng, 600, spacing, repeats)
    length = s[-1]
    booked = 0
    for k in range(400):
        nyc, strip, wear, b, s_c, sigma, power, wear_rate = _case(rng, length, k)
        start = rng.uniform(0.0, 1e-3, (2, s.size))  # booking onto earlier deposits
        e, w = start[0].copy(), start[1].copy()
        e_ref, w_ref = start[0].copy(), start[1].copy()
        deposit_line_pair(s, s_c, sigma, b, nyc, strip, power, wear, wear_rate, DT, e, w)
        deposit_line_energy(s, s_c, sigma, b, nyc, strip, power, DT, e_ref)
        if wear_rate > 0.0:
            deposit_line_energy(s, s_c, sigma, b, nyc, wear, wear_rate, DT, w_ref)
        np.testing.assert_array_equal(e, e_ref, err_msg=f"energy, case {k}")
        np.testing.assert_array_equal(w, w_ref, err_msg=f"wear, case {k}")
        booked += int(np.any(e != start[0]) and np.any(w != start[1]))
    assert booked > 200  # most patches book both (the rest: no slip, no wear, or nothing left of the profile)


@pytest.mark.parametrize("spacing, repeats", [(1e-4, False), (2e-3, False), (1e-4, True)])
def test_pair_against_a_plain_reference(spacing, repeats):
    rng = np.random.default_rng(100 + int(spacing * 1e6) + repeats)
    s = _nodes(rng, 400, spacing, repeats)
    length = s[-1] - s[0]
    inner = 0
    for k in range(200):
        nyc, strip, wear, b, s_c, sigma, power, wear_rate = _case(rng, length, k)
        s_c += s[0]
        e, w = np.zeros(s.size), np.zeros(s.size)
        deposit_line_pair(s, s_c, sigma, b, nyc, strip, power, wear, wear_rate, DT, e, w)
        e_ref = _plain(s, s_c, sigma, b, strip, power, DT)
        w_ref = _plain(s, s_c, sigma, b, wear, wear_rate, DT)
        # round-off: the hat weights' difference of squares loses ≈ ε·h/Δy of a strip's share, and a strip's
        # edges (centre ± Δy/2 at arc lengths ≈ s) are off by ≈ ε·s, i.e. ε·s/Δy of its width
        eps = np.finfo(float).eps
        rel = 1e-13 + 16.0 * eps * (np.max(np.abs(s)) + abs(s_c) + np.max(np.diff(s))) / (2.0 * b / nyc)
        for got, ref, total, name in ((e, e_ref, power, "energy"), (w, w_ref, wear_rate, "wear")):
            scale = max(np.max(np.abs(ref)), 1e-300)
            assert np.max(np.abs(got - ref)) <= rel * scale, f"{name}, case {k}"
            expected = total * DT if total > 0.0 and ref.any() else 0.0
            assert abs(got.sum() - expected) <= rel * max(expected, 1e-300), f"{name} sum, case {k}"
        if s[0] < s_c - b and s_c + b < s[-1] and power > 0.0:  # inside the profile: the first moment
            dy = 2.0 * b / nyc
            centres = s_c + sigma * (-b + (np.arange(nyc) + 0.5) * dy)
            moment = np.sum(power * DT * strip / strip.sum() * centres)
            assert abs(np.dot(s, e) - moment) <= rel * abs(moment), f"moment, case {k}"
            inner += 1
    assert inner > 20


def test_pair_without_jit_books_what_the_compiled_pair_books():
    rng = np.random.default_rng(3)
    s = _nodes(rng, 300, 1e-4, True)
    for k in range(20):
        nyc, strip, wear, b, s_c, sigma, power, wear_rate = _case(rng, s[-1], k)
        a, b_ = np.zeros((2, s.size)), np.zeros((2, s.size))
        deposit_line_pair(s, s_c, sigma, b, nyc, strip, power, wear, wear_rate, DT, a[0], a[1])
        deposit_line_pair.py_func(s, s_c, sigma, b, nyc, strip, power, wear, wear_rate, DT, b_[0], b_[1])
        np.testing.assert_allclose(a, b_, rtol=0, atol=1e-15 * max(np.max(np.abs(a)), 1e-300))


@numba.njit
def _surface_full_scan(s_nodes, s_c, sigma, b, nyc, strip_power, power, dt, tau_c, half_tau, line_tmp, dep):
    """deposit_surface before issue 13's node range: every τ column scans all nodes."""
    n = s_nodes.shape[0]
    for i in range(n):
        line_tmp[i] = 0.0
    deposit_line_energy(s_nodes, s_c, sigma, b, nyc, strip_power, power, dt, line_tmp)
    nt = dep.shape[1]
    dtau = 2.0 * math.pi / nt
    u = (tau_c - half_tau) / dtau
    v = (tau_c + half_tau) / dtau
    width = v - u
    for j in range(int(math.floor(u)), int(math.ceil(v)) + 2):
        if width > 0.0:
            wj = (_hat_integral(v, j) - _hat_integral(u, j)) / width
        else:
            wj = max(0.0, 1.0 - abs(u - j))
        if wj == 0.0:
            continue
        jj = j % nt
        for i in range(n):
            e = line_tmp[i]
            if e != 0.0:
                dep[i, jj] += wj * e


@pytest.mark.parametrize("spacing, repeats", [(1e-4, False), (2e-3, False), (1e-4, True)])
def test_surface_deposit_books_what_the_full_scan_booked(spacing, repeats):
    rng = np.random.default_rng(200 + int(spacing * 1e6) + repeats)
    s = _nodes(rng, 500, spacing, repeats)
    booked = 0
    for k in range(200):
        nyc, strip, wear, b, s_c, sigma, power, wear_rate = _case(rng, s[-1], k)
        nt = int(rng.integers(8, 65))
        tau_c, half_tau = rng.uniform(0.0, 2.0 * math.pi), (0.0 if k % 17 == 0 else rng.uniform(1e-3, 0.3))
        start = rng.uniform(0.0, 1e-3, (s.size, nt))
        got, ref = start.copy(), start.copy()
        tmp = np.zeros(s.size)
        deposit_surface(s, s_c, sigma, b, nyc, strip, power, DT, tau_c, half_tau, tmp, got)
        _surface_full_scan(s, s_c, sigma, b, nyc, strip, power, DT, tau_c, half_tau, np.zeros(s.size), ref)
        np.testing.assert_array_equal(got, ref, err_msg=f"case {k}")
        booked += int(np.any(got != start))
    assert booked > 150
