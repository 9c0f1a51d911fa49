"""The roll bisection on a shrinking candidate set (railwear/geometry/_search_kernels.candidate_height) must
take the same decisions as the plain bisection over every wheel point: the table is the same bit for bit.
The reference here is the plain bisection written out with the kernel's own side_height."""

import numpy as np
import pytest

from railwear.geometry import Track, WheelsetGeometry
from railwear.geometry import _search_kernels as _k
from railwear.geometry import search as _s
from railwear.profiles import rail_54e1, rail_60e1, s1002


def _plain_roll(inputs, y, pivot):
    """Roll [rad] and the two side heights [m] of the plain bisection (every point at every midpoint)."""
    wy, wz, ws, zr, dzr, u0, du, b0, r_nom = inputs
    sig = (1.0, -1.0)

    def f(phi):
        h = [_k.side_height(y, phi, sig[k], b0, r_nom[k], wy[k], wz[k], u0[k], du[k], zr[k], dzr[k], pivot)[0]
             for k in (0, 1)]
        return h

    lo, hi = -_s.PHI_MAX, _s.PHI_MAX
    while hi - lo > _s.PHI_TOL:
        mid = 0.5 * (lo + hi)
        hl, hr = f(mid)
        if hl - hr > 0.0:
            lo = mid
        else:
            hi = mid
    phi = 0.5 * (lo + hi)
    return phi, f(phi)


CASES = {  # wheels, rails (left, right), inclination, roll mode, yaw [rad]
    "S1002/60E1 1:40": ((s1002(), s1002()), (rail_60e1(), rail_60e1()), 0.025, "axle", 0.0),
    # two rails of different width: the shorter rail table is padded (a step of ~1 m in one cell)
    "60E1 | 54E1 1:20, roll at rail level": ((s1002(), s1002()), (rail_60e1(), rail_54e1()), 0.05, "rail", 0.0),
    "S1002/60E1 yawed 15 mrad": ((s1002(), s1002()), (rail_60e1(), rail_60e1()), 0.025, "axle", 0.015),
}


@pytest.mark.parametrize("name", list(CASES))
def test_pruned_bisection_equals_the_plain_one_bit_for_bit(name):
    wheels, rails, inc, mode, yaw = CASES[name]
    geo = WheelsetGeometry(wheel_left=wheels[0], wheel_right=wheels[1], r0=0.46, flange_back_distance=1.360)
    track = Track(rail_left=rails[0], rail_right=rails[1], gauge=1.435, inclination=inc)
    # tread, the contact jump of S1002/60E1 near 0.2 mm, flange root and flank, both sides
    y = np.array([-0.0095, -0.006, -0.0002, 0.0, 0.00018, 0.0023, 0.0061, 0.0088, 0.0101])
    raw = _s.search(geo, track, y, mode, yaw=yaw)
    wy, wz, ws, zr, dzr, u0, du = _s.kernel_inputs(geo, track, _s.WHEEL_SAMPLE_STEP, _s.RAIL_TABLE_STEP, yaw)
    assert zr.shape[1] > 1000
    inputs = (wy, wz, ws, zr, dzr, u0, du, geo.b0, (geo.radius(0), geo.radius(1)))
    pivot = 0.5 * (geo.radius(0) + geo.radius(1)) if mode == "rail" else 0.0
    for k, yk in enumerate(y):
        phi, (hl, hr) = _plain_roll(inputs, yk, pivot)
        assert raw.roll[k] == phi, (yk, raw.roll[k], phi)
        assert raw.side_height[k, 0] == hl and raw.side_height[k, 1] == hr, yk


def test_the_kept_points_hold_the_maximum_within_the_reach():
    """candidate_height drops only points that cannot hold the maximum within ``reach`` of phi: at random
    roll angles within the reach, the maximum over the kept points equals the maximum over all points."""
    geo = WheelsetGeometry(wheel_left=s1002(), wheel_right=s1002(), r0=0.46, flange_back_distance=1.360)
    track = Track(rail_left=rail_60e1(), rail_right=rail_54e1(), gauge=1.435, inclination=0.025)
    wy, wz, ws, zr, dzr, u0, du = _s.kernel_inputs(geo, track, _s.WHEEL_SAMPLE_STEP, _s.RAIL_TABLE_STEP, 0.0)
    nu, m = zr.shape[1], wy.shape[1]
    levels = np.empty((int(np.floor(np.log2(nu - 1))) + 1, nu - 1))
    lg = np.empty(nu, dtype=np.int64)
    rng = np.random.default_rng(3)
    need, upos = np.empty(m), np.empty(m)
    dropped = 0
    for side, sig in ((0, 1.0), (1, -1.0)):
        _k.cell_slope_bounds(zr[side], dzr[side], du[side], levels[0])
        _k.build_range_max(levels, lg)
        radius = np.hypot(geo.b0 + wy[side], -(geo.radius(side) + wz[side]))
        for y, phi, reach in ((0.0, 0.0, 1e-3), (0.008, -0.004, 2e-4), (-0.009, 0.003, 1e-5), (0.0092, 0.0, 0.05)):
            cand = np.arange(m, dtype=np.int64)
            h, n = _k.candidate_height(y, phi, sig, geo.b0, geo.radius(side), wy[side], wz[side], u0[side],
                                       du[side], zr[side], dzr[side], 0.0, cand, m, radius, levels, lg, reach,
                                       need, upos)
            assert h == _k.side_height(y, phi, sig, geo.b0, geo.radius(side), wy[side], wz[side], u0[side],
                                       du[side], zr[side], dzr[side])[0]
            dropped += m - n
            kept = cand[:n].copy()
            for p in phi + reach * rng.uniform(-1.0, 1.0, 25):
                full = _k.side_height(y, p, sig, geo.b0, geo.radius(side), wy[side], wz[side], u0[side], du[side],
                                      zr[side], dzr[side])[0]
                c, s = np.cos(p), np.sin(p)
                yy = sig * (geo.b0 + wy[side, kept])
                zz = -(geo.radius(side) + wz[side, kept])
                yt = yy * c - zz * s + y
                zt = yy * s + zz * c
                zrail = np.array([_k._rail_height(sig * v, u0[side], du[side], zr[side], dzr[side]) for v in yt])
                assert np.max(np.where(zrail > -1e299, zrail - zt, -np.inf)) == pytest.approx(full, abs=1e-14)
    assert dropped > 0  # the test means something: points were dropped


TABLE_GRID = np.linspace(-0.012, 0.012, 241)  # the model's default table grid (table_half_width_m, table_points)


def _raw_equal(a, b) -> bool:
    return (np.array_equal(a.roll, b.roll) and np.array_equal(a.height, b.height)
            and np.array_equal(a.side_height, b.side_height) and np.array_equal(a.wheel_s, b.wheel_s, equal_nan=True)
            and np.array_equal(a.gap_vertical, b.gap_vertical))


@pytest.mark.parametrize("name", list(CASES))
def test_the_warm_bracket_gives_the_plain_tables_bit_for_bit(name):
    """On a table's grid the warm window (_search_kernels._warm_window) decides most midpoints of almost
    every shift; the decisions, hence the table, must be those of the plain bisection (prune=False)."""
    wheels, rails, inc, mode, yaw = CASES[name]
    geo = WheelsetGeometry(wheel_left=wheels[0], wheel_right=wheels[1], r0=0.46, flange_back_distance=1.360,
                           radius_right=0.46 * 0.995)  # unequal radii: an asymmetric roll curve
    track = Track(rail_left=rails[0], rail_right=rails[1], gauge=1.435, inclination=inc)
    assert _raw_equal(_s.search(geo, track, TABLE_GRID, mode, yaw=yaw),
                      _s.search(geo, track, TABLE_GRID, mode, yaw=yaw, prune=False))


def _warm_inputs():
    geo = WheelsetGeometry(wheel_left=s1002(), wheel_right=s1002(), r0=0.46, flange_back_distance=1.360)
    track = Track(rail_left=rail_60e1(), rail_right=rail_60e1(), gauge=1.435, inclination=0.025)
    wy, wz, ws, zr, dzr, u0, du = _s.kernel_inputs(geo, track, _s.WHEEL_SAMPLE_STEP, _s.RAIL_TABLE_STEP, 0.0)
    b0 = np.array([geo.b0, geo.b0])
    r_nom = np.array([geo.radius(0), geo.radius(1)])
    scratch = _s.pruning_scratch(wy, wz, zr, dzr, du, b0, r_nom, 0.0)
    return geo, track, (np.array([1.0, -1.0]), b0, r_nom, wy, wz, u0, du, zr, dzr, 0.0), scratch


def _warm(y, phi1, phi2, args, scratch):
    radius, levels, lg, cand, need, upos = scratch
    return _k._warm_window(y, phi1, phi2, _s.PHI_MAX, *args, cand, radius, levels, lg, need, upos)


def test_the_warm_window_is_narrow_pruned_and_holds_the_plain_root():
    geo, track, args, scratch = _warm_inputs()
    m = args[3].shape[1]
    for y in (-0.006, 0.0021, 0.0055, 0.0089):  # tread both ways, flange root, flank
        ys = y + 1e-4 * np.arange(3)
        roll = _s.search(geo, track, ys, prune=False).roll
        ok, a, b, nl, nr = _warm(ys[2], roll[1], roll[0], args, scratch)
        assert ok, y
        assert a <= roll[2] <= b, (y, a, b, roll[2])
        assert b - a <= 2.0 * _k.WARM_WIDTH_FACTOR * abs(roll[1] - roll[0]) + 2.0 * _k.WARM_WIDTH_MIN
        assert max(nl, nr) < m / 4  # the candidates pruned for the whole window at once (the plain start: m)


def test_a_wrong_guess_falls_back_to_the_plain_start():
    """A guess whose bracket does not hold the root (a contact jump between two shifts, here the roll of
    another shift) is refused, and the search starts from ±PHI_MAX: the row is the plain one."""
    geo, track, args, scratch = _warm_inputs()
    far = _s.search(geo, track, np.array([-0.009, -0.0089]), prune=False).roll
    ok = _warm(0.009, far[1], far[0], args, scratch)[0]
    assert not ok
    ys = np.array([-0.009, -0.0089, 0.009])  # the third row's warm guess comes from the first two
    assert _raw_equal(_s.search(geo, track, ys), _s.search(geo, track, ys, prune=False))
