"""Numba kernels of the rail height table that the rigid contact search reads (private; see
railwear.geometry.search): its cubic Hermite interpolation, per-cell bounds of its slope and height, and sparse
tables for range maxima of those bounds. Kernels take preallocated outputs and never validate.
"""

from __future__ import annotations

import numba

INF = 1e300
SLOPE_PAD = 1e-9  # relative (and absolute) widening of a cell's slope range: far above its rounding (~1e-15)
NRAIL_BOUNDS = 4  # the range tables of a rail (rail_bounds)


@numba.njit(cache=True)
def _rail_height(u, u0, du, zr, dzr):
    """Rail height at u: cubic Hermite interpolation of the table heights zr and slopes dzr (C1)."""
    t = (u - u0) / du
    n = zr.shape[0]
    if t < 0.0 or t > n - 1:
        return -INF
    k = int(t)
    if k >= n - 1:
        k = n - 2
    f = t - k
    f2 = f * f
    f3 = f2 * f
    return ((2.0 * f3 - 3.0 * f2 + 1.0) * zr[k] + (f3 - 2.0 * f2 + f) * du * dzr[k]
            + (-2.0 * f3 + 3.0 * f2) * zr[k + 1] + (f3 - f2) * du * dzr[k + 1])


@numba.njit(cache=True)
def cell_slope_bounds(zr, dzr, du, out):
    """Per rail-table cell k the bound 1.5 |zr[k+1] - zr[k]| / du + |dzr[k]| + |dzr[k+1]| of |dZ/du| on it."""
    for k in range(zr.shape[0] - 1):
        out[k] = 1.5 * abs(zr[k + 1] - zr[k]) / du + abs(dzr[k]) + abs(dzr[k + 1])


@numba.njit(cache=True)
def build_range_max(levels, lg):
    """Sparse table for range maxima: levels[0] holds the values, levels[l][k] = max over k .. k + 2^l - 1;
    lg[n] = floor(log2 n) for n >= 1."""
    n = levels.shape[1]
    for l in range(1, levels.shape[0]):
        half = 1 << (l - 1)
        for k in range(n):
            a = levels[l - 1, k]
            if k + half < n and levels[l - 1, k + half] > a:
                a = levels[l - 1, k + half]
            levels[l, k] = a
    lg[0] = 0
    if lg.shape[0] > 1:
        lg[1] = 0
    for k in range(2, lg.shape[0]):
        lg[k] = lg[k // 2] + 1


@numba.njit(cache=True)
def cell_slope_range(zr, dzr, du, out_max, out_neg_min):
    """Per rail-table cell k the largest dZ/du (out_max) and minus the least (out_neg_min) of the cubic Hermite
    on it: p'(f) = A f^2 + B f + m_k with A = -6d + 3m_k + 3m_k+1, B = 6d - 4m_k - 2m_k+1, d = (zr[k+1] - zr[k])/du,
    at f = 0, 1 and its vertex, widened by SLOPE_PAD relative (rounding)."""
    for k in range(zr.shape[0] - 1):
        m0 = dzr[k]
        m1 = dzr[k + 1]
        d = (zr[k + 1] - zr[k]) / du
        a = -6.0 * d + 3.0 * m0 + 3.0 * m1
        b = 6.0 * d - 4.0 * m0 - 2.0 * m1
        hi = max(m0, m1)
        lo = min(m0, m1)
        if a != 0.0:
            f = -b / (2.0 * a)
            if 0.0 < f < 1.0:
                v = (a * f + b) * f + m0
                hi = max(hi, v)
                lo = min(lo, v)
        pad = SLOPE_PAD * (abs(d) + abs(m0) + abs(m1)) + SLOPE_PAD
        out_max[k] = hi + pad
        out_neg_min[k] = pad - lo


@numba.njit(cache=True)
def cell_height_bounds(zr, dzr, du, out):
    """Per rail-table cell k a bound of the cubic Hermite's height on it: max(zr[k], zr[k+1]) +
    4/27 du (|dzr[k]| + |dzr[k+1]|) (the value basis functions are >= 0 and sum to 1; the slope ones, f (1-f)^2 and
    -f^2 (1-f), are at most 4/27 in size on [0, 1]), widened by SLOPE_PAD relative."""
    for k in range(zr.shape[0] - 1):
        top = max(zr[k], zr[k + 1])
        bulge = 4.0 / 27.0 * du * (abs(dzr[k]) + abs(dzr[k + 1]))
        out[k] = top + bulge + SLOPE_PAD * (abs(top) + bulge)


@numba.njit(cache=True)
def rail_bounds(zr, dzr, du, levels, lg):
    """The range-maximum tables (NRAIL_BOUNDS, L, nu - 1) of one rail that candidate_height bounds with: [0] of
    |dZ/du| (cell_slope_bounds), [1] of the largest dZ/du and [2] of minus the least (cell_slope_range), [3] of
    the height (cell_height_bounds); lg (nu,) the floor(log2) table."""
    cell_slope_bounds(zr, dzr, du, levels[0, 0])
    cell_slope_range(zr, dzr, du, levels[1, 0], levels[2, 0])
    cell_height_bounds(zr, dzr, du, levels[3, 0])
    for t in range(NRAIL_BOUNDS):
        build_range_max(levels[t], lg)


@numba.njit(cache=True)
def _range_max(levels, lg, a, b):
    """max(values[a .. b]) from the sparse table (a <= b)."""
    l = lg[b - a + 1]
    x = levels[l, a]
    y = levels[l, b - (1 << l) + 1]
    return x if x > y else y


@numba.njit(cache=True, inline="always")
def _cells(lo, hi, u0, inv_du, n):
    """Rail-table cells (first, last) that hold [lo, hi] (inv_du = 1/du; one more cell either side covers the
    rounding of the product)."""
    ka = int((lo - u0) * inv_du) - 1
    kb = int((hi - u0) * inv_du) + 1
    return min(max(ka, 0), n - 2), min(max(kb, 0), n - 2)
