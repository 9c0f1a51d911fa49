"""Rigid wheel-rail contact search (issue 3, item 3): roll, elevation and contact points for shifts y.

Method: the rail of each side is a height table Z(u) in the track frame (inclined and placed, see
``Track.rail_table``); the wheel a dense point set uniform in arc length. For a lateral shift y and a
roll phi about the axle centre, the height the axle centre must have for the wheel of a side to touch is
h(phi) = max_i (Z_rail(u_i) - Z_i) (the global minimum of the vertical gap function). h_left - h_right is
positive at -0.1 rad and negative at +0.1 rad, so a roll where both touch (h_left = h_right) is bracketed and
found by bisection (rigid-body kinematics, e.g. Iwnicki (ed.), Handbook of Railway Vehicle Dynamics, 2006,
ch. 4); each step drops the wheel points that cannot hold the maximum within the remaining bracket (a
Lipschitz bound of each point, and one relative to the maximum point; blocks of 16 points bounded as a whole,
_prune_kernels.candidate_height), the same roll bit for bit as evaluating every point.
The rest position is the root of least height: where the height does not rise on both sides of the
bisection's root (a large wheel's flank can make h_left - h_right turn and cross zero three times), the roll
is marched for other roots (_search_kernels.rest_roll; ``RawContacts.marched`` marks those rows).
The contact point is the minimum of the vertical gap, refined by a parabola through the neighbouring
samples; a second local minimum of the gap (separated by a ridge) is the second candidate (tread/flange),
with its separation.

Roll conventions (``roll_mode``):
- ``"axle"``: the wheelset rolls about its axle centre so that both wheels touch (the rigid-body
  kinematics; the default, what the dynamics uses).
- ``"none"``: no roll; each wheel touches its rail at its own height.
- ``"rail"``: roll about a point at rail level (r0 below the axle centre) so that both wheels touch.
The EN 15302 reference Δr tables neglect the roll-induced lateral shift of the contact points; "none"
and "rail" follow that convention (they differ by the tilt of the profiles only).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _prune_kernels as _pk
from . import _rail_table_kernels as _rk
from . import _search_kernels as _k
from .track import RAIL_TABLE_STEP, Track, WheelsetGeometry

WHEEL_SAMPLE_STEP = 5e-5  # [m] arc-length spacing of the wheel points of the search
PHI_MAX = 0.1  # [rad] roll bracket of the bisection
PHI_TOL = 1e-12  # [rad] roll tolerance
SECOND_PROMINENCE = 5e-6  # [m] a second gap minimum must sit 5 µm below the ridge separating it
SECOND_MAX_GAP = 0.01  # [m] second candidates further than 10 mm are ignored
SECOND_MIN_SEP = 2e-3  # [m] minimum arc-length distance between the two candidates
ROLL_MODES = {"axle": 0, "none": 1, "rail": 0}
RAIL_PAD_HEIGHT = -1.0  # [m] height of the padding of a shorter rail table (1 m below the top)
# accepted sample spacings [m]: finer than 1 µm is below the resolution of measured profiles (files in mm
# with 3 decimals) and only adds cost; coarser than 1 mm no longer resolves a contact patch (semi-axes of a
# few mm, Hertz) nor the h² convergence of the contact positions
STEP_MIN = 1e-6
STEP_MAX = 1e-3


@dataclass(frozen=True)
class RawContacts:
    """Kernel output of the search (internal)."""

    y: np.ndarray  # (ny,)
    roll: np.ndarray  # (ny,)
    height: np.ndarray  # (ny,) axle-centre height [m] (track frame, rail frame z = 0 at the rail top)
    side_height: np.ndarray  # (ny, 2)
    wheel_s: np.ndarray  # (ny, 2, 2) wheel arc length of each patch [m] (NaN: no candidate)
    gap_vertical: np.ndarray  # (ny, 2, 2) vertical gap [m] (inf: no candidate)
    marched: np.ndarray  # (ny,) bool: the bisection's root was not a local minimum of the axle height, so the
    #                     roll was marched for the root of least height (_search_kernels.rest_roll)


def wheel_samples(wheelset: WheelsetGeometry, step: float = WHEEL_SAMPLE_STEP):
    """Dense wheel points (2, m) y, z and their arc length (2, m) [m] (m common to both sides)."""
    lengths = [wheelset.wheel(k).length for k in (0, 1)]
    m = int(np.ceil(max(lengths) / step)) + 1
    wy = np.empty((2, m))
    wz = np.empty((2, m))
    ws = np.empty((2, m))
    for k in (0, 1):
        w = wheelset.wheel(k)
        s = np.linspace(0.0, w.length, m)
        p = w.point(s)
        wy[k], wz[k], ws[k] = p[:, 0], p[:, 1], s
    return wy, wz, ws


def silhouette(wheelset: WheelsetGeometry, side: int, s, yaw: float):
    """The yawed wheel as seen along the track (issue 9 item 5): per wheel-profile point at arc length s
    [m], the point of its circle whose surface normal lies in the track's y–z plane, sin θ = σ tan δ_w tan ψ
    (the normal's x component cos δ_w sin θ cos ψ - σ sin δ_w sin ψ vanishes; δ_w the profile normal's tilt
    towards the track centre, table.py). Returns (Y, Z, X, θ) [m, m, m, rad]: lateral and vertical position
    relative to the axle centre in the wheelset's roll-free cross-section (Y = σ(b0 + y_w) cos ψ +
    r sin θ sin ψ, Z = -r cos θ) and the longitudinal one, X = -σ(b0 + y_w) sin ψ + r sin θ cos ψ; θ is NaN
    where |σ tan δ_w tan ψ| ≥ 1 (a wall steeper than 90° - ψ: no point of that circle faces the rail).
    The rail being constant along x, the contact of the yawed wheel with it is the 2-D contact of this
    outline (exact), so the rigid search runs on it unchanged; the wheelset's roll is then applied about
    the track x axis (the kernel's roll is about the yawed axle's normal plane: they differ at O(φ²ψ))."""
    sig = 1.0 if side == 0 else -1.0
    wheel = wheelset.wheel(side)
    s = np.asarray(s, dtype=float)
    t = wheel.tangent(s)
    tan_dw = -t[:, 1] / t[:, 0]  # tan δ_w, δ_w = atan2(-t_z, t_y) (table.py)
    r = wheelset.radius(side) + wheel.z_at(s)
    axial = sig * (wheelset.b0 + wheel.y_at(s))
    sin_th = sig * tan_dw * np.tan(yaw)
    theta = np.where(np.abs(sin_th) < 1.0, np.arcsin(np.clip(sin_th, -1.0, 1.0)), np.nan)
    c, sn = np.cos(yaw), np.sin(yaw)
    rs = r * np.sin(theta)
    return axial * c + rs * sn, -r * np.cos(theta), -axial * sn + rs * c, theta


def kernel_inputs(wheelset: WheelsetGeometry, track: Track, wheel_step: float, rail_step: float, yaw: float):
    """The search kernel's geometry: wheel points wy, wz (2, m) [m] and their arc lengths ws (2, m) [m] (the
    yawed outlines when ``yaw`` ≠ 0), rail height tables zr, dzr (2, nu) [m, -] (a shorter one padded far
    below the rail) with starts u0 and steps du (2,) [m]. Steps are not validated here (see :func:`search`)."""
    wy, wz, ws = wheel_samples(wheelset, wheel_step)
    if yaw != 0.0:  # the outline seen along the track, in the search's wheel-sample coordinates
        for k, sig in ((0, 1.0), (1, -1.0)):
            yy, zz, _, theta = silhouette(wheelset, k, ws[k], yaw)
            ok = np.isfinite(theta)
            # a point with no circle point facing the rail: lifted to the axle height (never touches)
            wy[k] = np.where(ok, sig * yy - wheelset.b0, wy[k])
            wz[k] = np.where(ok, -zz - wheelset.radius(k), -wheelset.radius(k))
    tables = [track.rail_table(k, rail_step) for k in (0, 1)]
    nu = max(len(t[2]) for t in tables)
    zr = np.full((2, nu), RAIL_PAD_HEIGHT)  # a shorter table is padded far below the rail: never touched
    dzr = np.zeros((2, nu))
    for k in (0, 1):
        zr[k, : len(tables[k][2])] = tables[k][2]
        dzr[k, : len(tables[k][3])] = tables[k][3]
        if len(tables[k][2]) < nu:
            dzr[k, len(tables[k][2]) - 1] = 0.0  # flat step down into the padding
    u0 = np.array([tables[0][0], tables[1][0]])
    du = np.array([tables[0][1], tables[1][1]])
    return wy, wz, ws, zr, dzr, u0, du


def rail_bound_tables(zr, dzr, du):
    """The range-maximum tables (2, NRAIL_BOUNDS, L, nu - 1) of both rails' slope and height bounds and the
    floor(log2) table (nu,) that the pruned roll bisection reads (_rail_table_kernels.rail_bounds); zr, dzr
    (2, nu) and du (2,) as ``kernel_inputs`` gives them."""
    nu = zr.shape[1]
    levels = np.empty((2, _rk.NRAIL_BOUNDS, int(np.floor(np.log2(nu - 1))) + 1, nu - 1))
    lg = np.empty(nu, dtype=np.int64)
    for k in (0, 1):
        _rk.rail_bounds(zr[k], dzr[k], du[k], levels[k], lg)
    return levels, lg


def wheel_blocks(wy, wz, sigma, b0, r_nom, radius):
    """(2, nb, NBLOCK) the bounding boxes of every BLOCK_POINTS consecutive wheel points of each side, in the
    search kernel's wheel frame (sigma (b0 + wy), -(r_nom + wz)) and the wheel's own (_prune_kernels.B_*), with
    the largest distance from the roll centre; the pruned bisection bounds a block's need with them."""
    wy, wz, radius = (np.asarray(a, dtype=float) for a in (wy, wz, radius))
    sigma, b0, r_nom = (np.asarray(a, dtype=float)[:, None] for a in (sigma, b0, r_nom))
    m = wy.shape[1]
    nb = -(-m // _pk.BLOCK_POINTS)
    # the last block padded with its last point (the same box)
    take = np.minimum(np.arange(nb * _pk.BLOCK_POINTS), m - 1).reshape(nb, _pk.BLOCK_POINTS)
    lo_y, hi_y = wy[:, take].min(axis=2), wy[:, take].max(axis=2)
    lo_z, hi_z = wz[:, take].min(axis=2), wz[:, take].max(axis=2)
    cy, cz = 0.5 * (lo_y + hi_y), 0.5 * (lo_z + hi_z)
    pad = 1e-12  # [m] covers the rounding of the extents (1e-16 m)
    out = np.empty((2, nb, _pk.NBLOCK))
    out[:, :, _pk.B_WY], out[:, :, _pk.B_WZ] = cy, cz
    out[:, :, _pk.B_YY] = sigma * (b0 + cy)
    out[:, :, _pk.B_ZZ] = -(r_nom + cz)
    out[:, :, _pk.B_EY] = 0.5 * (hi_y - lo_y) + pad
    out[:, :, _pk.B_EZ] = 0.5 * (hi_z - lo_z) + pad
    out[:, :, _pk.B_RMAX] = radius[:, take].max(axis=2)
    return out


def search(wheelset: WheelsetGeometry, track: Track, y, roll_mode: str = "axle", *,
           wheel_step: float = WHEEL_SAMPLE_STEP, rail_step: float = RAIL_TABLE_STEP, yaw: float = 0.0,
           prune: bool = True) -> RawContacts:
    """Rigid contact search for the lateral shifts ``y`` [m]; see the module docstring.

    ``wheel_step`` [m] is the arc-length spacing of the wheel sample points and ``rail_step`` [m] the
    spacing of the rail height table (the discretisation; contact positions converge like h²).
    ``yaw`` [rad] ≠ 0: the search runs on the yawed wheels' outlines seen along the track
    (:func:`silhouette`; exact for a rail constant along the track), the wheel-sample index still naming
    the profile point (so ``wheel_s`` is the wheel-profile arc length of the contact).
    ``prune`` = False evaluates every wheel point at every step of the roll bisections (the plain method, the
    reference of the default, which drops the points that cannot touch within the remaining bracket: the
    same result bit for bit, 2-3x faster; tests/geometry/test_search_pruned.py, benchmarks/bench_geometry.py).
    """
    if roll_mode not in ROLL_MODES:
        raise ValueError(f"roll_mode: expected one of {tuple(ROLL_MODES)}, got {roll_mode!r}")
    y = np.ascontiguousarray(np.atleast_1d(np.asarray(y, dtype=float)))
    if y.ndim != 1 or not np.all(np.isfinite(y)):
        raise ValueError(f"y: expected finite lateral shifts [m] (a number or a 1-D array), got {y!r}")
    if not (STEP_MIN <= wheel_step <= STEP_MAX):
        raise ValueError(f"wheel_step: expected {STEP_MIN:g}..{STEP_MAX:g} m, got {wheel_step}")
    if not (STEP_MIN <= rail_step <= STEP_MAX):
        raise ValueError(f"rail_step: expected {STEP_MIN:g}..{STEP_MAX:g} m, got {rail_step}")
    wy, wz, ws, zr, dzr, u0, du = kernel_inputs(wheelset, track, wheel_step, rail_step, yaw)
    sigma = np.array([1.0, -1.0])
    b0 = np.array([wheelset.b0, wheelset.b0])
    r_nom = np.array([wheelset.radius(0), wheelset.radius(1)])
    ny = y.shape[0]
    out_rigid = np.empty((ny, 4))
    out_index = np.empty((ny, 2, 2), dtype=np.int64)
    out_frac = np.empty((ny, 2, 2))
    out_gap = np.empty((ny, 2, 2))
    work = np.empty(wy.shape[1])
    min_sep = int(np.ceil(SECOND_MIN_SEP / wheel_step))
    pivot = float(np.mean(r_nom)) if roll_mode == "rail" else 0.0
    # scratch of the pruned roll bisection (_prune_kernels.candidate_height): each wheel point's distance from
    # the roll centre and range maxima of the rail cells' slope bounds and slope ranges
    radius = np.hypot(b0[:, None] + wy, pivot - (r_nom[:, None] + wz))
    levels, lg = rail_bound_tables(zr, dzr, du)
    blocks = wheel_blocks(wy, wz, sigma, b0, r_nom, radius)
    # and of the march for the lowest root (_search_kernels.rest_roll): the candidate lists of every bisection
    # depth, the bisection's cells, and the march's scratch: the bisection halves 2 PHI_MAX to PHI_TOL in
    # ceil(log2(2 PHI_MAX / PHI_TOL)) steps (38), then its final list takes one depth and the scratch the last,
    # with one to spare against the rounding of the bracket's widths
    depth = int(np.ceil(np.log2(2.0 * PHI_MAX / PHI_TOL))) + 3
    slots = np.empty((depth, 2, wy.shape[1]), dtype=np.int64)
    counts = np.zeros((depth, 2), dtype=np.int64)
    path = np.empty((depth, 2))
    need = np.empty(wy.shape[1])
    upos = np.empty(wy.shape[1])
    run_scr = np.empty((3, wy.shape[1]))
    out_status = np.zeros(2, dtype=np.int64)
    out_marched = np.zeros(ny, dtype=np.bool_)
    status = _k.contact_search(y, ROLL_MODES[roll_mode], pivot, PHI_MAX, PHI_TOL, sigma, b0, r_nom, wy, wz, u0,
                               du, zr, dzr, SECOND_PROMINENCE, SECOND_MAX_GAP, min_sep, out_rigid, out_index,
                               out_frac, out_gap, work, radius, levels, lg, slots, counts, path, need, upos,
                               blocks, run_scr, out_status, out_marched, bool(prune))
    if status == 1:
        raise RuntimeError(f"contact search: no roll angle within ±{PHI_MAX} rad makes both wheels touch "
                           f"at y = {y[out_status[1]]:.6g} m (is the shift beyond the flanges?)")
    if status == 2:
        raise RuntimeError(f"contact search: the candidate storage of the roll bisection is too shallow for its "
                           f"tolerance {PHI_TOL} rad at y = {y[out_status[1]]:.6g} m")
    # a side whose wheel has no point over its rail table needs "height -INF" (_search_kernels.INF): the sign
    # test of the bracket passes with both sides so, and the roll would be the bracket's end
    off = out_rigid[:, 2:4] <= -0.5 * _k.INF
    if np.any(off) or np.any(out_index[:, :, 0] < 0) or not np.all(np.isfinite(out_rigid)):
        k = int(np.flatnonzero(np.any(off, axis=1) | np.any(out_index[:, :, 0] < 0, axis=1)
                               | ~np.all(np.isfinite(out_rigid), axis=1))[0])
        raise RuntimeError(f"contact search: a wheel does not lie over its rail at y = {y[k]:.6g} m (wheel and "
                           "rail profiles do not overlap laterally; check the shift, the gauge and the "
                           "flange-back distance)")
    ds = ws[:, 1] - ws[:, 0]  # (2,)
    s = np.full((ny, 2, 2), np.nan)
    for side in (0, 1):
        for patch in (0, 1):
            idx = out_index[:, side, patch]
            ok = idx >= 0
            s[ok, side, patch] = np.clip(ws[side, idx[ok]] + out_frac[ok, side, patch] * ds[side],
                                         0.0, ws[side, -1])
    gap = np.where(out_index >= 0, out_gap, np.inf)
    return RawContacts(y=y, roll=out_rigid[:, 0].copy(), height=out_rigid[:, 1].copy(),
                       side_height=out_rigid[:, 2:4].copy(), wheel_s=s, gap_vertical=gap, marched=out_marched)

