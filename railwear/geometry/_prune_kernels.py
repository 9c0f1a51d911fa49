"""Numba kernels of the roll bisection on a shrinking candidate set (private; see railwear.geometry.search and
_search_kernels.rest_roll): the maximum need of the kept wheel points at a roll, and the points that cannot hold it
within the remaining bracket dropped. Kernels take preallocated outputs and never validate.
"""

from __future__ import annotations

import numpy as np
import numba

from ._rail_table_kernels import INF, _cells, _rail_height, _range_max

# --- the roll bisection on a shrinking candidate set (issue 13: the tables were half of a wear step) ---------
# The bisection needs only the SIGN of h_left(phi) - h_right(phi), where h = max_i need_i(phi) over the wheel
# points (side_height). A point that cannot hold the maximum anywhere in the remaining bracket is dropped for
# good: the brackets are nested, so what is excluded for one bracket is excluded for every later one. The
# bound is the mean-value theorem on need_i(phi) = Z_rail(u_i(phi)) - z_i(phi): |du_i/dphi| and |dz_i/dphi| are
# both at most R_i, the point's distance from the roll centre, so |d need_i/dphi| <= (G_i + 1) R_i with G_i
# a bound of |dZ_rail/du| over the u the point can reach (the cubic Hermite's derivative on a cell is at most
# 1.5 |dZ|/du + |dz_k| + |dz_k+1|: 6f(1-f) <= 1.5, |3f^2-4f+1| <= 1, |3f^2-2f| <= 1 on f in [0, 1]). The kept
# points are evaluated in index order with side_height's own arithmetic, so the maximum, the bisection's
# decisions and the table are the same bit for bit (tests/geometry/test_search_pruned.py, test_search_bounds.py).
# That bound lets every point move by its own (G_i + 1) R_i, about 0.5 m/rad, though neighbouring points move
# almost together; so it kept 600 of 3,069 points ten depths down. A second, relative bound drops a point j that
# cannot overtake the current maximum point *: D = need_j - need_* has
#     dD/dphi = -sigma [Z'(u_j) a_j - Z'(u_*) a_*] - (yt_j - yt_*),   a_i = z_i - z_centre,
# (d u_i/dphi = -sigma a_i, d z_i/dphi = yt_i - y_centre for the roll about the centre), and
# Z'_j a_j - Z'_* a_* = (Z'_j - Z'_*) a_j + Z'_* (a_j - a_*), so
#     |dD/dphi| <= (max Z' - min Z') R_j + (G_* + 1) rho_j*,
# rho_j* >= the points' distance (rigid: |a_j - a_*| and |yt_j - yt_*| never exceed it), the range of Z' over
# the cells both points can reach (rail_bounds: the Hermite derivative's extremes per cell). Where the rail is
# smooth between the two points (the tread) this is ~20x tighter. It is used only where both points' reach
# stays on the rail table (Z' is defined along the whole path); a point is dropped when either bound allows it
# (both are sound), so the kept lists can only be smaller; the maxima and decisions stay bit for bit. Both the
# absolute and the relative bound assume the maximum point's reach stays on the table (candidate_height).
NEED_MARGIN = 1e-11  # [m] added to every bound: far above the rounding of a need (~1e-15 m for |z| ~ 1 m)
# The runs of a block: BLOCK_POINTS consecutive wheel points (0.8 mm of arc at the search's 50 µm) are bounded as a
# whole where at least MIN_GROUP of them are still kept. A block's row of ``blocks`` (wheel_blocks in search.py):
B_YY, B_ZZ = 0, 1  # the centre of its bounding box in the kernel's wheel frame, sigma (b0 + wy) and -(r_nom + wz) [m]
B_EY, B_EZ = 2, 3  # the box's half extents [m]
B_RMAX = 4  # the largest distance of its points from the roll centre [m]
B_WY, B_WZ = 5, 6  # the box's centre in the wheel's own coordinates wy, wz [m]
NBLOCK = 7  # the fields of a block
BLOCK_POINTS = 16  # wheel points per block: 0.8 mm of arc at 50 µm (chosen, not tuned)
MIN_GROUP = 8  # fewer kept points of one block are evaluated one by one (chosen, not tuned)


@numba.njit(cache=True, inline="always")
def _point_need(y, c, s, sigma, b0, r_nom, wy, wz, u0, du, zr, dzr, pivot, i):
    """need of wheel point i at the roll (c, s) = (cos, sin): side_height's arithmetic; returns (need, u)."""
    yy = sigma * (b0 + wy[i])
    zz = -(r_nom + wz[i])
    yt = yy * c - (zz + pivot) * s + y
    zt = yy * s + (zz + pivot) * c - pivot
    u = sigma * yt
    zrail = _rail_height(u, u0, du, zr, dzr)
    if zrail <= -INF:
        return -INF, u
    return zrail - zt, u


@numba.njit(cache=True, inline="always")
def _run(cand, ncand, j):
    """The run of cand[j:]: its block and the position after its last point (the points of one block kept)."""
    b = cand[j] // BLOCK_POINTS
    k = j + 1
    while k < ncand and cand[k] // BLOCK_POINTS == b:
        k += 1
    return b, k


@numba.njit(cache=True)
def _evaluate_runs(y, c, s, sigma, b0, r_nom, wy, wz, u0, du, zr, dzr, pivot, cand, ncand, levels, lg, need, upos,
                   blocks, run_scr):
    """The maximum need over cand[:ncand] at the roll (c, s) = (cos, sin), the same number as side_height's over
    those points: a run of at least MIN_GROUP points of one block whose block bound lies below the exact need of
    another run's middle point is not evaluated (run_scr[0] at the run's start: its bound, -INF where the run lies off
    the rail table; run_scr[1], run_scr[2]: the rotated block's centre u and half extent in u); every other point in
    index order, its need and u into need, upos. Returns (best, its position in cand (-1: none on the table), the
    lower bound the runs were culled against)."""
    n = zr.shape[0]
    u_end = u0 + (n - 1) * du
    inv_du = 1.0 / du
    best = -INF
    istar = -1
    # 1. the runs of one block: the block's bound of the need (INF: evaluate) and a lower bound of the maximum
    ac = abs(c)
    as_ = abs(s)
    best_lo = -INF
    j = 0
    while j < ncand:
        b, k = _run(cand, ncand, j)
        ub = INF
        if k - j >= MIN_GROUP:
            yy = blocks[b, B_YY]
            zp = blocks[b, B_ZZ] + pivot
            uc = sigma * (yy * c - zp * s + y)
            ztc = yy * s + zp * c - pivot
            eu = blocks[b, B_EY] * ac + blocks[b, B_EZ] * as_  # the rotated box's extents
            ez = blocks[b, B_EY] * as_ + blocks[b, B_EZ] * ac
            run_scr[1, j] = uc
            run_scr[2, j] = eu
            if uc - eu >= u0 and uc + eu <= u_end:
                ka, kb = _cells(uc - eu, uc + eu, u0, inv_du, n)
                ub = _range_max(levels[3], lg, ka, kb) - (ztc - ez) + NEED_MARGIN
                nd, _ = _point_need(y, c, s, sigma, b0, r_nom, wy, wz, u0, du, zr, dzr, pivot, cand[(j + k) // 2])
                if nd > best_lo:
                    best_lo = nd
            elif uc + eu < u0 - NEED_MARGIN or uc - eu > u_end + NEED_MARGIN:
                ub = -INF  # the whole run lies off the rail table: every need is -INF
        run_scr[0, j] = ub
        j = k
    # 2. every run that may hold the maximum, point by point, in index order (so istar is the plain one's)
    j = 0
    while j < ncand:
        b, k = _run(cand, ncand, j)
        if run_scr[0, j] >= best_lo and run_scr[0, j] > -INF:
            for jj in range(j, k):
                nd, upos[jj] = _point_need(y, c, s, sigma, b0, r_nom, wy, wz, u0, du, zr, dzr, pivot, cand[jj])
                need[jj] = nd
                if nd > best:
                    best = nd
                    istar = jj
        j = k
    return best, istar, best_lo


@numba.njit(cache=True)
def candidate_height(y, phi, sigma, b0, r_nom, wy, wz, u0, du, zr, dzr, pivot, cand, ncand, radius, levels, lg,
                     reach, need, upos, blocks, run_scr):
    """side_height over the kept points cand[:ncand] (index order, the same arithmetic), then the points
    that cannot hold the maximum anywhere within ``reach`` [rad] of phi are dropped from cand.

    With ``reach`` < INF (the pruned bisection) a run of at least MIN_GROUP kept points of one block of
    BLOCK_POINTS wheel points (``blocks`` (nb, NBLOCK), wheel_blocks) is first bounded as a whole: where the
    block's bound of the need lies below the exact need of another run's middle point, the run cannot hold the
    maximum, is not evaluated point by point, and is kept or dropped as a whole by the same two bounds with the
    block's extents. run_scr (3, m) scratch. Returns (h, new ncand)."""
    c = np.cos(phi)
    s = np.sin(phi)
    best = -INF
    istar = -1
    n = zr.shape[0]
    u_end = u0 + (n - 1) * du
    inv_du = 1.0 / du
    if reach >= INF:  # the plain bisection, or a list kept whole: every point, nothing dropped
        for j in range(ncand):
            nd, upos[j] = _point_need(y, c, s, sigma, b0, r_nom, wy, wz, u0, du, zr, dzr, pivot, cand[j])
            need[j] = nd
            if nd > best:
                best = nd
                istar = j
        return best, ncand
    best, istar, best_lo = _evaluate_runs(y, c, s, sigma, b0, r_nom, wy, wz, u0, du, zr, dzr, pivot, cand, ncand,
                                          levels, lg, need, upos, blocks, run_scr)
    if istar < 0:  # nothing on the table yet: keep every point
        return best, ncand
    # 3. the bound of the maximum from below: best(phi') >= need_star(phi') >= best - L_star |phi' - phi|
    i_star = cand[istar]
    w_star = radius[i_star] * reach
    u_star = upos[istar]
    ka, kb = _cells(u_star - w_star, u_star + w_star, u0, inv_du, n)
    g_star = _range_max(levels[0], lg, ka, kb)
    # both bounds need the maximum point's reach on the rail table: where it can leave the table its need turns
    # -INF, so it bounds nothing (review 2026-12-18: a crown rail whose table starts under the contact, at a
    # gentle slope, lost the maximum within the reach); then nothing is dropped at this roll
    relative = u_star - w_star >= u0 and u_star + w_star <= u_end
    floor_best = best - (g_star + 1.0) * w_star - NEED_MARGIN if relative else -INF
    wy_star = wy[i_star]
    wz_star = wz[i_star]
    kept = 0
    j = 0
    while j < ncand:
        b, k = _run(cand, ncand, j)
        ub = run_scr[0, j]
        if ub < best_lo or ub <= -INF:  # a run not evaluated: kept or dropped whole, by the block's bounds
            w = blocks[b, B_RMAX] * reach
            lo = run_scr[1, j] - run_scr[2, j] - w
            hi = run_scr[1, j] + run_scr[2, j] + w
            if ub <= -INF:  # off the table: kept while it can still reach the table
                keep = hi + NEED_MARGIN >= u0 and lo - NEED_MARGIN <= u_end
            else:
                ka, kb = _cells(lo, hi, u0, inv_du, n)
                keep = ub + (_range_max(levels[0], lg, ka, kb) + 1.0) * w + NEED_MARGIN >= floor_best
            if keep and ub > -INF and relative and lo >= u0 and hi <= u_end:
                ka, kb = _cells(min(lo, u_star - w_star), max(hi, u_star + w_star), u0, inv_du, n)
                spread = _range_max(levels[1], lg, ka, kb) + _range_max(levels[2], lg, ka, kb)
                rho = (abs(blocks[b, B_WY] - wy_star) + abs(blocks[b, B_WZ] - wz_star) + blocks[b, B_EY]
                       + blocks[b, B_EZ])
                keep = ub + reach * (spread * blocks[b, B_RMAX] + (g_star + 1.0) * rho) + NEED_MARGIN >= best
            if keep:
                for jj in range(j, k):
                    cand[kept] = cand[jj]
                    kept += 1
            j = k
            continue
        for jj in range(j, k):
            i = cand[jj]
            w = radius[i] * reach
            u = upos[jj]
            if need[jj] <= -INF:  # off the table: kept while it can still reach the table
                if u + w + NEED_MARGIN >= u0 and u - w - NEED_MARGIN <= u_end:
                    cand[kept] = i
                    kept += 1
                continue
            if need[jj] + w + NEED_MARGIN < floor_best:  # the absolute bound, first without the rail's slope ...
                ka, kb = _cells(u - w, u + w, u0, inv_du, n)
                if need[jj] + (_range_max(levels[0], lg, ka, kb) + 1.0) * w + NEED_MARGIN < floor_best:
                    continue  # ... then with it: dropped
            if relative and u - w >= u0 and u + w <= u_end:
                ka, kb = _cells(min(u - w, u_star - w_star), max(u + w, u_star + w_star), u0, inv_du, n)
                spread = _range_max(levels[1], lg, ka, kb) + _range_max(levels[2], lg, ka, kb)
                rho = abs(wy[i] - wy_star) + abs(wz[i] - wz_star)
                if need[jj] + reach * (spread * radius[i] + (g_star + 1.0) * rho) + NEED_MARGIN < best:
                    continue  # cannot overtake the maximum point within the reach: dropped
            cand[kept] = i
            kept += 1
        j = k
    return best, kept
