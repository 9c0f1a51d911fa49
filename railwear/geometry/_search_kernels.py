"""Numba kernels of the rigid wheel-rail contact search (private; see railwear.geometry.search).

All lateral coordinates of a side are expressed in the outward coordinate u = sigma * Y (Y the track
lateral coordinate, sigma = +1 left, -1 right), so both sides run the same code. The wheel is a dense
point set uniform in arc length; the rail a height table Z(u) on a uniform u grid (track frame, the
rail already inclined and placed). Kernels take preallocated outputs and never validate.
"""

from __future__ import annotations

import numpy as np
import numba

from ._prune_kernels import _evaluate_runs, candidate_height
from ._rail_table_kernels import INF, _rail_height


@numba.njit(cache=True)
def side_height(y, phi, sigma, b0, r_nom, wy, wz, u0, du, zr, dzr, pivot=0.0):
    """Axle-centre height [m] that makes this side's wheel just touch its rail, and the wheel index.

    y [m] lateral shift, phi [rad] roll about +x through the point ``pivot`` [m] below the axle
    centre (0: the axle centre, the rigid-body kinematics).
    Returns (h, index); h = max_i (Z_rail(u_i) - Z_i) over wheel points i above the rail table.
    """
    c = np.cos(phi)
    s = np.sin(phi)
    best = -INF
    idx = -1
    for i in range(wy.shape[0]):
        yy = sigma * (b0 + wy[i])
        zz = -(r_nom + wz[i])
        yt = yy * c - (zz + pivot) * s + y
        zt = yy * s + (zz + pivot) * c - pivot
        zrail = _rail_height(sigma * yt, u0, du, zr, dzr)
        if zrail <= -INF:
            continue
        need = zrail - zt
        if need > best:
            best = need
            idx = i
    return best, idx


@numba.njit(cache=True)
def side_gaps(y, phi, h, sigma, b0, r_nom, wy, wz, u0, du, zr, dzr, out_gap, pivot=0.0):
    """Vertical gap [m] of every wheel point above the rail at (y, phi, h); INF off the rail table."""
    c = np.cos(phi)
    s = np.sin(phi)
    for i in range(wy.shape[0]):
        yy = sigma * (b0 + wy[i])
        zz = -(r_nom + wz[i])
        yt = yy * c - (zz + pivot) * s + y
        zt = yy * s + (zz + pivot) * c - pivot + h
        zrail = _rail_height(sigma * yt, u0, du, zr, dzr)
        if zrail <= -INF:
            out_gap[i] = INF
        else:
            out_gap[i] = zt - zrail


@numba.njit(cache=True)
def _parabolic(gap, i):
    """Sub-sample offset in [-0.5, 0.5] and value of the parabola through gap[i-1..i+1]."""
    n = gap.shape[0]
    if i <= 0 or i >= n - 1:
        return 0.0, gap[i]
    gm = gap[i - 1]
    g0 = gap[i]
    gp = gap[i + 1]
    if gm >= INF or gp >= INF:
        return 0.0, g0
    den = gm - 2.0 * g0 + gp
    if den <= 0.0:
        return 0.0, g0
    t = 0.5 * (gm - gp) / den
    if t > 0.5:
        t = 0.5
    elif t < -0.5:
        t = -0.5
    return t, g0 - 0.25 * (gm - gp) * t


@numba.njit(cache=True)
def second_minimum(gap, i0, prominence, max_gap, min_sep):
    """Index of the lowest local minimum of ``gap`` distinct from the global one at i0, or -1.

    A local minimum j counts when the highest gap between j and i0 exceeds gap[j] by more than
    ``prominence`` [m] (a separate valley, not noise on the same one), gap[j] < max_gap [m] and
    |j - i0| >= min_sep samples.
    """
    n = gap.shape[0]
    best = -1
    best_gap = max_gap
    for j in range(1, n - 1):
        g = gap[j]
        if g >= best_gap or g >= INF:
            continue
        if not (g < gap[j - 1] and g <= gap[j + 1]):
            continue
        if abs(j - i0) < min_sep:
            continue
        lo = min(j, i0)
        hi = max(j, i0)
        barrier = -INF
        for k in range(lo, hi + 1):
            if gap[k] > barrier:
                barrier = gap[k]
        if barrier - g > prominence:
            best = j
            best_gap = g
    return best


# --- the rest roll: the root of least height (the defect found 2026-12-18, mended) -------------------------
# h_left - h_right need not fall monotonically with the roll. For roll about the axle a point's need changes with
# phi by sigma (Z'(u) a - q), a = -(z + pivot) > 0 its depth below the roll centre and q its outward lever arm,
# so a point on a steep flank of a large wheel (Z' a > q) rises with the roll of its own side, and the bisection
# may meet one root of several: S1002 on 60E1 1:40 has three roots in +-0.1 rad at y ~ 5.8-6.1 mm for
# r0 >= 0.6 m, and the bisection met the highest (the flank). The table's convention is the rigid two-point
# contact: of the rolls where both wheels touch, the one of least axle height (gravity lowers the wheelset as far
# as both contacts allow; Iwnicki (ed.), Handbook of Railway Vehicle Dynamics, 2006, ch. 4). So:
# 1. The local test: where the height max(h_left, h_right) rises on both sides of the bisection's root (by
#    LOCAL_STEP), the root is a stable rest position (a V of the two sides' heights) and is kept, bit for bit.
# 2. Otherwise the roll is marched from that root towards +-PHI_REST in steps growing by MARCH_RATIO from
#    LOCAL_STEP. Every sign change between two marched rolls is bisected; where |g| dips below its neighbours
#    at three marched rolls of one sign, a golden-section search looks for the opposite sign between them (a
#    pair of roots closer together than the step, as at the top of the three-root band, where two roots merge);
#    the root of least height is the result. On S1002/60E1 with r0 = 0.46 m the march runs only in the
#    flange-flank rows (|y| ~ 6.3-7.8 mm: the flank's need rises with the roll, so the height falls to one side
#    of the only root) and changes nothing.
# Limits (docs/profiles_and_geometry.md): a root that passes the local test is kept even if a lower one exists
# elsewhere (two stable rest positions: none seen); a pair of roots that no three marched rolls see as a dip is
# passed over. It is a search, not a proof. A proof (interval bounds of both heights over cells of roll) was
# built and measured first: 4-7x the search's time on the bundled geometry, because the flank's contact lies
# within a millimetre of the rail table's near-vertical gauge face, so every slope bound over a cell is loose.
HEIGHT_GAIN = 1e-9  # [m] another root replaces the bisection's only when it is lower by more than this
LOCAL_STEP = 1e-7  # [rad] the local test's step either side of the bisection's root, and the march's first step
MARCH_RATIO = 1.5  # growth of the march's step (with 2, the march alone passed over the roots at y = 6.0 mm)
PHI_REST = 0.05  # [rad] the march ends here: no rigid rest position rolls further (the contacts' heights would
#                  differ by 0.05 x 1.5 m = 75 mm, more than a flange's height and the rail head's gauge drop)
GOLDEN = 0.3819660112501051  # (3 - sqrt 5) / 2, the golden-section probe's fraction
DIP_TOL = 1e-10  # [rad] the golden-section search for a dip of |g| below zero stops at this bracket ...
DIP_STEPS = 60  # ... or after this many probes (0.618^60 ~ 3e-13 of the bracket)
LOCAL_RISE = 1e-13  # [m] the rise of the height the local test asks for (a V rises ~0.7 m/rad x 1e-7 rad)


@numba.njit(cache=True)
def _copy_slot(slots, counts, d, src):
    """The candidate lists of depth src (both sides) copied to depth d."""
    for side in range(2):
        n = counts[src, side]
        for j in range(n):
            slots[d, side, j] = slots[src, side, j]
        counts[d, side] = n


@numba.njit(cache=True)
def _containing(path, d, p, q):
    """The deepest of the bisection's cells 0 .. d - 1 that holds [p, q] (cell 0 is the whole bracket)."""
    k = d - 1
    while k > 0 and not (path[k, 0] <= p and q <= path[k, 1]):
        k -= 1
    return max(k, 0)


@numba.njit(cache=True)
def _both(y, phi, sigma, b0, r_nom, wy, wz, u0, du, zr, dzr, pivot, slots, d, n0, n1, radius, levels, lg, reach, need,
          upos, blocks, run_scr):
    """candidate_height of both sides at phi on the candidate lists of depth d (n0, n1 entries; pruned in place
    for ``reach``). Returns (h_left, new n0, h_right, new n1)."""
    hl, n0 = candidate_height(y, phi, sigma[0], b0[0], r_nom[0], wy[0], wz[0], u0[0], du[0], zr[0], dzr[0], pivot,
                              slots[d, 0], n0, radius[0], levels[0], lg, reach, need, upos, blocks[0], run_scr)
    hr, n1 = candidate_height(y, phi, sigma[1], b0[1], r_nom[1], wy[1], wz[1], u0[1], du[1], zr[1], dzr[1], pivot,
                              slots[d, 1], n1, radius[1], levels[1], lg, reach, need, upos, blocks[1], run_scr)
    return hl, n0, hr, n1


@numba.njit(cache=True)
def _heights(y, phi, sigma, b0, r_nom, wy, wz, u0, du, zr, dzr, pivot, slots, counts, d, radius, levels, lg, need,
             upos, blocks, run_scr):
    """Both side heights at phi over the candidate lists of depth d (kept whole: valid within that cell)."""
    hl, _, hr, _ = _both(y, phi, sigma, b0, r_nom, wy, wz, u0, du, zr, dzr, pivot, slots, d, counts[d, 0],
                         counts[d, 1], radius, levels, lg, INF, need, upos, blocks, run_scr)
    return hl, hr


@numba.njit(cache=True)
def _bisect(y, lo, hi, falling, phi_tol, sigma, b0, r_nom, wy, wz, u0, du, zr, dzr, pivot, slots, counts, d,
            radius, levels, lg, need, upos, blocks, run_scr, prune):
    """The pruned bisection of h_left - h_right on [lo, hi] on the candidate lists of depth d (shrunk in place):
    ``falling`` True when the sign goes from > 0 at lo to <= 0 at hi. Returns (phi, h_left, h_right)."""
    nl = counts[d, 0]
    nr = counts[d, 1]
    while hi - lo > phi_tol:
        mid = 0.5 * (lo + hi)
        reach = 0.5 * (hi - lo) if prune else INF
        hl, nl, hr, nr = _both(y, mid, sigma, b0, r_nom, wy, wz, u0, du, zr, dzr, pivot, slots, d, nl, nr, radius,
                               levels, lg, reach, need, upos, blocks, run_scr)
        if (hl - hr > 0.0) == falling:
            lo = mid
        else:
            hi = mid
    phi = 0.5 * (lo + hi)  # within reach of the last midpoint: the kept points hold the maxima
    reach = 0.5 * (hi - lo) if prune else INF
    hl, nl, hr, nr = _both(y, phi, sigma, b0, r_nom, wy, wz, u0, du, zr, dzr, pivot, slots, d, nl, nr, radius,
                           levels, lg, reach, need, upos, blocks, run_scr)
    return phi, hl, hr


@numba.njit(cache=True)
def _dip(y, a, m, b, sgn, g_m, sigma, b0, r_nom, wy, wz, u0, du, zr, dzr, pivot, slots, counts, d, radius, levels,
         lg, need, upos, blocks, run_scr):
    """Golden-section search on [a, b] for the least sgn * g (g = h_left - h_right), from the interior point m
    where it is below both ends, until g changes sign, the bracket is DIP_TOL wide or DIP_STEPS probes are spent.
    Candidate lists of depth d (valid on [a, b]). Returns (phi, g) of the least value found."""
    fm = sgn * g_m
    for _ in range(DIP_STEPS):
        if b - a <= DIP_TOL or fm <= 0.0:
            break
        if m - a > b - m:
            x = m - GOLDEN * (m - a)
        else:
            x = m + GOLDEN * (b - m)
        h0, h1 = _heights(y, x, sigma, b0, r_nom, wy, wz, u0, du, zr, dzr, pivot, slots, counts, d, radius, levels,
                          lg, need, upos, blocks, run_scr)
        fx = sgn * (h0 - h1)
        if fx < fm:
            if x < m:
                b = m
            else:
                a = m
            m = x
            fm = fx
        else:
            if x < m:
                a = x
            else:
                b = x
    return m, sgn * fm


@numba.njit(cache=True)
def rest_roll(y, pivot, phi_max, phi_tol, sigma, b0, r_nom, wy, wz, u0, du, zr, dzr, radius, levels, lg, slots,
              counts, path, need, upos, blocks, run_scr, prune):
    """Roll [rad] of the rigid rest position at shift y [m] and both side heights [m] there.

    The pruned (prune False: plain) bisection of h_left - h_right on [-phi_max, phi_max]; where its root fails the
    local test, the march for the root of least height (see the comment above). slots (D, 2, m) int64 and
    counts (D, 2) int64 hold the candidate lists of each bisection depth (the last depth is the march's
    scratch), path (D, 2) the bisection's cells; blocks, levels, need, upos, run_scr as candidate_height's. The
    bracket's ends are evaluated over every point (by blocks when pruning: _evaluate_runs).
    Returns (status, phi, h_left, h_right, marched): status 0, 1 = the bracket holds no sign change, 2 = the
    candidate storage is too shallow for phi_tol; marched True where the local test failed.
    """
    m = wy.shape[1]
    scratch = slots.shape[0] - 1
    lo = -phi_max
    hi = phi_max
    for i in range(m):
        slots[0, 0, i] = i
        slots[0, 1, i] = i
    counts[0, 0] = m
    counts[0, 1] = m
    g_lo = 0.0  # h_left - h_right at both ends of the bracket
    g_hi = 0.0
    for e in range(2):
        x = lo if e == 0 else hi
        if prune:  # the same heights, with the runs of blocks that cannot hold the maximum left out
            c = np.cos(x)
            s = np.sin(x)
            hl, _, _ = _evaluate_runs(y, c, s, sigma[0], b0[0], r_nom[0], wy[0], wz[0], u0[0], du[0], zr[0], dzr[0],
                                      pivot, slots[0, 0], m, levels[0], lg, need, upos, blocks[0], run_scr)
            hr, _, _ = _evaluate_runs(y, c, s, sigma[1], b0[1], r_nom[1], wy[1], wz[1], u0[1], du[1], zr[1], dzr[1],
                                      pivot, slots[0, 1], m, levels[1], lg, need, upos, blocks[1], run_scr)
        else:
            hl, _ = side_height(y, x, sigma[0], b0[0], r_nom[0], wy[0], wz[0], u0[0], du[0], zr[0], dzr[0], pivot)
            hr, _ = side_height(y, x, sigma[1], b0[1], r_nom[1], wy[1], wz[1], u0[1], du[1], zr[1], dzr[1], pivot)
        if e == 0:
            g_lo = hl - hr
        else:
            g_hi = hl - hr
    if not (g_lo >= 0.0 and g_hi <= 0.0):
        return 1, 0.0, 0.0, 0.0, False
    d = 0
    while hi - lo > phi_tol:  # the bisection, keeping each depth's candidate lists for the march
        if d + 1 >= scratch:
            return 2, 0.0, 0.0, 0.0, False
        if d > 0:
            _copy_slot(slots, counts, d, d - 1)
        path[d, 0] = lo
        path[d, 1] = hi
        mid = 0.5 * (lo + hi)
        reach = 0.5 * (hi - lo)  # every later midpoint lies within half the bracket of this one
        if not prune:
            reach = INF  # keeps every point
        hl, counts[d, 0], hr, counts[d, 1] = _both(y, mid, sigma, b0, r_nom, wy, wz, u0, du, zr, dzr, pivot, slots,
                                                   d, counts[d, 0], counts[d, 1], radius, levels, lg, reach, need,
                                                   upos, blocks, run_scr)
        if hl - hr > 0.0:
            lo = mid
        else:
            hi = mid
        d += 1
    if d > 0:
        _copy_slot(slots, counts, d, d - 1)
    phi = 0.5 * (lo + hi)  # within reach of the last midpoint: the kept points hold the maxima
    reach = 0.5 * (hi - lo) if prune else INF
    hl, _, hr, _ = _both(y, phi, sigma, b0, r_nom, wy, wz, u0, du, zr, dzr, pivot, slots, d, counts[d, 0],
                         counts[d, 1], radius, levels, lg, reach, need, upos, blocks, run_scr)
    if d == 0:
        return 0, phi, hl, hr, False
    best = max(hl, hr)
    phi1 = phi
    # 1. the local test
    x_l = max(phi1 - LOCAL_STEP, -phi_max)  # within the bracket, where depth 0's lists hold
    x_r = min(phi1 + LOCAL_STEP, phi_max)
    k = _containing(path, d, x_l, x_r)
    h0, h1 = _heights(y, x_l, sigma, b0, r_nom, wy, wz, u0, du, zr, dzr, pivot, slots, counts, k, radius, levels,
                      lg, need, upos, blocks, run_scr)
    h2, h3 = _heights(y, x_r, sigma, b0, r_nom, wy, wz, u0, du, zr, dzr, pivot, slots, counts, k, radius, levels,
                      lg, need, upos, blocks, run_scr)
    if max(h0, h1) > best + LOCAL_RISE and max(h2, h3) > best + LOCAL_RISE:
        return 0, phi, hl, hr, False
    # 2. the march to both ends of +-PHI_REST (or to the local test's point, where the root lies beyond)
    lim_lo = min(-PHI_REST, x_l)
    lim_hi = max(PHI_REST, x_r)
    for direction in (-1.0, 1.0):
        x_prev = x_l if direction < 0.0 else x_r
        g_prev = (h0 - h1) if direction < 0.0 else (h2 - h3)
        x_pp = x_prev
        g_pp = g_prev
        triple = False  # x_pp, x_prev and the next point hold no sign change between them
        step = LOCAL_STEP
        last = False
        while not last:
            step *= MARCH_RATIO
            x = phi1 + direction * step
            if x <= lim_lo:
                x = lim_lo
                last = True
            elif x >= lim_hi:
                x = lim_hi
                last = True
            k = _containing(path, d, min(x, x_prev), max(x, x_prev))
            hx0, hx1 = _heights(y, x, sigma, b0, r_nom, wy, wz, u0, du, zr, dzr, pivot, slots, counts, k, radius,
                                levels, lg, need, upos, blocks, run_scr)
            gx = hx0 - hx1
            n_roots = 0
            if (gx > 0.0) != (g_prev > 0.0):  # a sign change between the two: its root
                n_roots = 1
                ra = min(x, x_prev)
                rb = max(x, x_prev)
                g_ra = g_prev if x_prev < x else gx
            elif triple and abs(g_prev) < abs(g_pp) and abs(g_prev) < abs(gx):
                # |g| dips between x_pp and x: a pair of roots may lie inside, closer than the step
                lo_d = min(x_pp, x)
                hi_d = max(x_pp, x)
                k = _containing(path, d, lo_d, hi_d)
                xs, gs = _dip(y, lo_d, x_prev, hi_d, 1.0 if g_prev > 0.0 else -1.0, g_prev, sigma, b0, r_nom, wy, wz,
                              u0, du, zr, dzr, pivot, slots, counts, k, radius, levels, lg, need, upos, blocks, run_scr)
                if (gs > 0.0) != (g_prev > 0.0):
                    n_roots = 2
                    ra = lo_d
                    rb = xs
                    g_ra = g_prev
            for which in range(n_roots):  # bisect each root found: [ra, rb] and, for a pair, [xs, hi_d]
                if which == 1:
                    ra = xs
                    rb = hi_d
                    g_ra = gs
                _copy_slot(slots, counts, scratch, _containing(path, d, ra, rb))
                r, hr0, hr1 = _bisect(y, ra, rb, g_ra > 0.0, phi_tol, sigma, b0, r_nom, wy, wz, u0, du, zr, dzr,
                                      pivot, slots, counts, scratch, radius, levels, lg, need, upos, blocks, run_scr,
                                      prune)
                if max(hr0, hr1) < best - HEIGHT_GAIN:
                    best = max(hr0, hr1)
                    phi = r
                    hl = hr0
                    hr = hr1
            triple = (gx > 0.0) == (g_prev > 0.0)
            x_pp = x_prev
            g_pp = g_prev
            x_prev = x
            g_prev = gx
    return 0, phi, hl, hr, True


@numba.njit(cache=True)
def contact_search(y_grid, roll_mode, pivot, phi_max, phi_tol, sigma, b0, r_nom, wy, wz, u0, du, zr, dzr,
                   prominence, max_gap, min_sep, out_rigid, out_index, out_frac, out_gap, work,
                   radius, levels, lg, slots, counts, path, need, upos, blocks, run_scr, out_status, out_marched,
                   prune=True):
    """Rigid contact search on a grid of lateral shifts.

    Parameters (per side arrays have a leading side axis of length 2: 0 left, 1 right)
    ----------
    y_grid : (ny,) lateral shifts [m]
    roll_mode : 0 = roll so that both wheels touch; 1 = no roll (each side touches at its own height)
    pivot : depth [m] of the roll centre below the axle centre (0: the axle centre)
    phi_max, phi_tol : roll bracket and tolerance [rad] of the bisection
    sigma, b0, r_nom : (2,) side sign, lateral distance of the tape circle from the axle centre [m],
        nominal radius [m]
    wy, wz : (2, m) dense wheel points (wheel frame) uniform in arc length
    u0, du : (2,) rail table start and step [m]; zr, dzr : (2, nu) rail heights [m] and slopes
    out_rigid : (ny, 4) = roll [rad], axle height [m], height needed by left, by right [m]
    out_index : (ny, 2, 2) int64 wheel sample index of patch 0 / 1 (-1 = none)
    out_frac : (ny, 2, 2) sub-sample offset of the parabolic refinement
    out_gap : (ny, 2, 2) vertical gap [m] of each patch at the rigid configuration
    work : (m,) scratch
    radius : (2, m) distance of every wheel point from the roll centre [m] (fixed wheel frame)
    levels : (2, NRAIL_BOUNDS, L, nu - 1) the rails' range-maximum tables of slope and height bounds
        (rail_bounds), lg : (nu,) int64 floor(log2) table
    slots, counts, path, need, upos, run_scr : scratch of rest_roll
    blocks : (2, nb, NBLOCK) the wheel points' blocks (search.wheel_blocks)
    out_status : (2,) int64, on failure the status and the index k of the shift
    out_marched : (ny,) bool, True where the bisection's root failed rest_roll's local test and the roll was
        marched for the root of least height
    prune : False = every point at every midpoint of the bisection (the plain method: the same result, slower)
    Returns 0 on success; 1 if the roll bracket did not contain a sign change, 2 if the candidate storage was
    too shallow for phi_tol (rest_roll), at y_grid[out_status[1]].
    """
    ny = y_grid.shape[0]
    for k in range(ny):
        y = y_grid[k]
        phi = 0.0
        if roll_mode == 0:
            status, phi, hl, hr, marched = rest_roll(y, pivot, phi_max, phi_tol, sigma, b0, r_nom, wy, wz, u0, du,
                                                     zr, dzr, radius, levels, lg, slots, counts, path, need, upos,
                                                     blocks, run_scr,
                                                     prune)
            out_marched[k] = marched
            if status != 0:
                out_status[0] = status
                out_status[1] = k
                return status
        else:
            hl, _ = side_height(y, phi, sigma[0], b0[0], r_nom[0], wy[0], wz[0], u0[0], du[0], zr[0], dzr[0], pivot)
            hr, _ = side_height(y, phi, sigma[1], b0[1], r_nom[1], wy[1], wz[1], u0[1], du[1], zr[1], dzr[1], pivot)
        out_rigid[k, 0] = phi
        out_rigid[k, 2] = hl
        out_rigid[k, 3] = hr
        out_rigid[k, 1] = 0.5 * (hl + hr)  # equal when both touch; their mean without roll
        for side in range(2):
            h = hl if side == 0 else hr  # each side exactly touching (equal in roll_mode 0)
            side_gaps(y, phi, h, sigma[side], b0[side], r_nom[side], wy[side], wz[side], u0[side],
                      du[side], zr[side], dzr[side], work, pivot)
            i0 = 0
            gmin = INF
            for i in range(work.shape[0]):
                if work[i] < gmin:
                    gmin = work[i]
                    i0 = i
            t0, g0 = _parabolic(work, i0)
            out_index[k, side, 0] = i0
            out_frac[k, side, 0] = t0
            out_gap[k, side, 0] = 0.0
            j = second_minimum(work, i0, prominence, max_gap, min_sep)
            out_index[k, side, 1] = j
            if j >= 0:
                t1, g1 = _parabolic(work, j)
                out_frac[k, side, 1] = t1
                gap1 = g1 - g0
                out_gap[k, side, 1] = gap1 if gap1 > 0.0 else 0.0
            else:
                out_frac[k, side, 1] = 0.0
                out_gap[k, side, 1] = INF
    return 0
