"""The roll bisection on a shrinking candidate set (railwear/geometry/_prune_kernels.candidate_height) must
take the same decisions as the plain bisection over every wheel point: the table is the same bit for bit.
The reference here is the plain bisection written out with the kernel's own side_height."""

import numpy as np
import pytest

from railwear.geometry import Track, WheelsetGeometry
from railwear.geometry import _prune_kernels as _pk
from railwear.geometry import _rail_table_kernels as _rk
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
    # tread, the contact jump of S1002/60E1 near 0.2 mm, flange root and flank, both sides; -7.2 and 6.6 mm are
    # flange-flank rows whose root fails the local test (rest_roll marches, finds no other root, keeps it)
    y = np.array([-0.0095, -0.0072, -0.006, -0.0002, 0.0, 0.00018, 0.0023, 0.0061, 0.0066, 0.0088, 0.0101])
    raw = _s.search(geo, track, y, mode, yaw=yaw)
    wy, wz, ws, zr, dzr, u0, du = _s.kernel_inputs(geo, track, _s.WHEEL_SAMPLE_STEP, _s.RAIL_TABLE_STEP, yaw)
    assert zr.shape[1] > 1000
    inputs = (wy, wz, ws, zr, dzr, u0, du, geo.b0, (geo.radius(0), geo.radius(1)))
    pivot = 0.5 * (geo.radius(0) + geo.radius(1)) if mode == "rail" else 0.0
    for k, yk in enumerate(y):
        phi, (hl, hr) = _plain_roll(inputs, yk, pivot)
        assert raw.roll[k] == phi, (yk, raw.roll[k], phi)
        assert raw.side_height[k, 0] == hl and raw.side_height[k, 1] == hr, yk
    if mode == "axle":
        assert list(np.flatnonzero(raw.marched)) == [1, 8]  # the march ran there and changed nothing


def test_the_kept_points_hold_the_maximum_within_the_reach():
    """candidate_height drops only points that cannot hold the maximum within ``reach`` of phi: at random
    roll angles within the reach, the maximum over the kept points equals the maximum over all points."""
    geo = WheelsetGeometry(wheel_left=s1002(), wheel_right=s1002(), r0=0.46, flange_back_distance=1.360)
    track = Track(rail_left=rail_60e1(), rail_right=rail_54e1(), gauge=1.435, inclination=0.025)
    wy, wz, ws, zr, dzr, u0, du = _s.kernel_inputs(geo, track, _s.WHEEL_SAMPLE_STEP, _s.RAIL_TABLE_STEP, 0.0)
    nu, m = zr.shape[1], wy.shape[1]
    levels, lg = _s.rail_bound_tables(zr, dzr, du)
    rng = np.random.default_rng(3)
    need, upos = np.empty(m), np.empty(m)
    dropped = 0
    for side, sig in ((0, 1.0), (1, -1.0)):
        radius = np.hypot(geo.b0 + wy[side], -(geo.radius(side) + wz[side]))
        blocks = _s.wheel_blocks(wy, wz, (1.0, -1.0), (geo.b0, geo.b0), (geo.radius(0), geo.radius(1)),
                                 np.vstack([radius, radius]))[side]
        run_scr = np.empty((3, m))
        for y, phi, reach in ((0.0, 0.0, 1e-3), (0.008, -0.004, 2e-4), (-0.009, 0.003, 1e-5), (0.0092, 0.0, 0.05)):
            cand = np.arange(m, dtype=np.int64)
            h, n = _pk.candidate_height(y, phi, sig, geo.b0, geo.radius(side), wy[side], wz[side], u0[side],
                                       du[side], zr[side], dzr[side], 0.0, cand, m, radius, levels[side], lg, reach,
                                       need, upos, blocks, run_scr)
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
                zrail = np.array([_rk._rail_height(sig * v, u0[side], du[side], zr[side], dzr[side]) for v in yt])
                assert np.max(np.where(zrail > -1e299, zrail - zt, -np.inf)) == pytest.approx(full, abs=1e-14)
    assert dropped > 0  # the test means something: points were dropped


# three-root rows of S1002 on 60E1 1:40: the band's middle, and its top, where two of the roots are closer
# together than the march's step (found by the review of 2026-12-18: 6.1 mm at 0.625 m, 6.0 mm at 0.7 m)
@pytest.mark.parametrize("r0, y", [(0.625, 0.0059), (0.625, 0.00595), (0.625, 0.0060), (0.625, 0.0061),
                                   (0.7, 0.0060)])
def test_the_rigid_search_takes_the_lowest_root_where_there_are_several(r0, y):
    """Large wheels in flange contact: for roll about the axle a point's need changes with the roll by about
    r tan(delta) - (b0 + y_w), so on a 70 deg flank with r0 >= 0.6 m h_left - h_right rises again and has
    three roots in +-0.1 rad (S1002/60E1 1:40, y ~ 5.8-6.1 mm). The table's rest position is the root of least
    axle height. The reference: every root of the plain g(phi) on a fine scan, refined by the same bisection,
    and the least of their heights."""
    geo = WheelsetGeometry(wheel_left=s1002(), wheel_right=s1002(), r0=r0, flange_back_distance=1.360)
    track = Track(rail_left=rail_60e1(), rail_right=rail_60e1(), gauge=1.435, inclination=0.025)
    wy, wz, ws, zr, dzr, u0, du = _s.kernel_inputs(geo, track, _s.WHEEL_SAMPLE_STEP, _s.RAIL_TABLE_STEP, 0.0)
    r = (geo.radius(0), geo.radius(1))

    def heights(phi):
        return [_k.side_height(y, phi, (1.0, -1.0)[k], geo.b0, r[k], wy[k], wz[k], u0[k], du[k], zr[k], dzr[k])[0]
                for k in (0, 1)]

    phis = np.linspace(-_s.PHI_MAX, _s.PHI_MAX, 8001)
    g = np.array([np.subtract(*heights(p)) for p in phis])
    roots = []
    for k in np.flatnonzero((g[:-1] > 0.0) != (g[1:] > 0.0)):  # every sign change, either way
        lo, hi = phis[k], phis[k + 1]
        falling = g[k] > 0.0
        while hi - lo > _s.PHI_TOL:
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if (np.subtract(*heights(mid)) > 0.0) == falling else (lo, mid)
        roots.append(0.5 * (lo + hi))
    assert len(roots) == 3  # the case means something: several roots
    lowest = min(roots, key=lambda p: max(heights(p)))
    raw = _s.search(geo, track, np.array([y]))
    assert raw.roll[0] == pytest.approx(lowest, abs=1e-9)
    assert raw.marched[0]  # the bisection's own root (on the flank) failed the local test
    assert _s.search(geo, track, np.array([y]), prune=False).roll[0] == raw.roll[0]  # the plain method agrees
    assert max(heights(raw.roll[0])) == pytest.approx(min(max(heights(p)) for p in roots), abs=1e-12)


def test_the_contact_table_carries_the_lowest_root():
    """The seam search -> table: contact_table's roll and elevation at a three-root row are the tread root's
    (r0 = 0.625 m, y = +-5.9 mm; the flank root lies 4.1 mm higher), as the search gives them."""
    from railwear.geometry import contact_table

    geo = WheelsetGeometry(wheel_left=s1002(), wheel_right=s1002(), r0=0.625, flange_back_distance=1.360)
    track = Track(rail_left=rail_60e1(), rail_right=rail_60e1(), gauge=1.435, inclination=0.025)
    y = np.array([-0.0059, 0.0, 0.0059])  # a uniform grid, as the table asks
    table = contact_table(geo, track, y)
    raw = _s.search(geo, track, y)
    assert np.array_equal(table.roll, raw.roll)
    assert abs(table.roll[2]) < 0.001 and table.roll[2] == -table.roll[0]  # the tread root, mirrored
    assert table.elevation[2] == pytest.approx(raw.height[2] - raw.height[1], abs=1e-15)
    assert table.elevation[2] < 0.0005  # the tread root: 0.3 mm above the centred wheelset (the flank's: 4.4 mm)


def test_rest_roll_reports_too_shallow_storage():
    """status 2 of the kernel (the wrapper turns it into a RuntimeError): candidate storage shallower than the
    bisection's depth for its tolerance is refused, not overrun."""
    geo = WheelsetGeometry(wheel_left=s1002(), wheel_right=s1002(), r0=0.46, flange_back_distance=1.360)
    track = Track(rail_left=rail_60e1(), rail_right=rail_60e1(), gauge=1.435, inclination=0.025)
    wy, wz, ws, zr, dzr, u0, du = _s.kernel_inputs(geo, track, _s.WHEEL_SAMPLE_STEP, _s.RAIL_TABLE_STEP, 0.0)
    nu, m = zr.shape[1], wy.shape[1]
    levels, lg = _s.rail_bound_tables(zr, dzr, du)
    sigma, b0, r_nom = np.array([1.0, -1.0]), np.array([geo.b0, geo.b0]), np.array([geo.radius(0), geo.radius(1)])
    radius = np.hypot(b0[:, None] + wy, -(r_nom[:, None] + wz))
    blocks = _s.wheel_blocks(wy, wz, sigma, b0, r_nom, radius)

    def run(depth):
        slots = np.empty((depth, 2, m), dtype=np.int64)
        return _k.rest_roll(0.001, 0.0, _s.PHI_MAX, _s.PHI_TOL, sigma, b0, r_nom, wy, wz, u0, du, zr, dzr, radius,
                            levels, lg, slots, np.zeros((depth, 2), dtype=np.int64), np.empty((depth, 2)),
                            np.empty(m), np.empty(m), blocks, np.empty((3, m)), True)

    assert run(10)[0] == 2
    status, phi, hl, hr, marched = run(int(np.ceil(np.log2(2.0 * _s.PHI_MAX / _s.PHI_TOL))) + 3)
    assert status == 0 and hl == pytest.approx(hr, abs=1e-12) and not marched
    assert phi == _s.search(geo, track, np.array([0.001])).roll[0]
