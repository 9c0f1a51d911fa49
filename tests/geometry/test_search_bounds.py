"""The bounds of the pruned roll bisection (railwear/geometry/_prune_kernels.py, _rail_table_kernels.py): the rail
cells' slope ranges and height bounds, the relative bound between a point and the maximum point, and the blocks of
wheel points bounded as a whole. None of them may change a decision of the bisection: the tables stay the same bit
for bit as the plain bisection over every point (the reference, ``prune=False``)."""

import numpy as np
import pytest

from railwear.geometry import Track, WheelsetGeometry
from railwear.geometry import _prune_kernels as _pk
from railwear.geometry import _rail_table_kernels as _rk
from railwear.geometry import _search_kernels as _k
from railwear.geometry import search as _s
from railwear.profiles import rail_60e1, read_profile, s1002


def _hermite(zr, dzr, du, f):
    """Height and slope of the rail table's cubic Hermite at cell fractions f (cells, samples), as _rail_height."""
    z0, z1, m0, m1 = zr[:-1, None], zr[1:, None], dzr[:-1, None], dzr[1:, None]
    h = ((2 * f**3 - 3 * f**2 + 1) * z0 + (f**3 - 2 * f**2 + f) * du * m0 + (-2 * f**3 + 3 * f**2) * z1
         + (f**3 - f**2) * du * m1)
    p = ((6 * f**2 - 6 * f) * z0 / du + (3 * f**2 - 4 * f + 1) * m0 + (-6 * f**2 + 6 * f) * z1 / du
         + (3 * f**2 - 2 * f) * m1)
    return h, p


def _nominal():
    geo = WheelsetGeometry(wheel_left=s1002(), wheel_right=s1002(), r0=0.46, flange_back_distance=1.360)
    track = Track(rail_left=rail_60e1(), rail_right=rail_60e1(), gauge=1.435, inclination=0.025)
    return geo, track


def _crown_and_cone():
    """The review's geometry (2026-12-18): a 0.2 cone wheel on a parabolic crown rail (R 0.3 m) whose table starts
    under the contact, at a slope of 0.1."""
    from railwear.profiles import Profile

    yy = np.linspace(-0.03, 0.035, 131)
    rail = Profile(np.c_[yy, -yy**2 / 0.6], "rail", name="crown")
    yw = np.linspace(-0.07, 0.06, 131)
    cone = Profile(np.c_[yw, -0.2 * yw], "wheel", name="cone 0.2")
    geo = WheelsetGeometry(wheel_left=cone, wheel_right=cone, r0=0.46, flange_back_distance=1.360)
    return geo, Track(rail_left=rail, rail_right=rail, gauge=1.435, inclination=0.0, rail_offsets=(0.7475, 0.7475))


class _Kernel:
    """The search kernel's inputs for a geometry (as search() builds them, roll about the axle), and scratch."""

    def __init__(self, geo, track, step=_s.WHEEL_SAMPLE_STEP):
        self.wy, self.wz, _, self.zr, self.dzr, self.u0, self.du = _s.kernel_inputs(geo, track, step,
                                                                                     _s.RAIL_TABLE_STEP, 0.0)
        self.m = self.wy.shape[1]
        self.sigma, self.b0 = np.array([1.0, -1.0]), np.array([geo.b0, geo.b0])
        self.r_nom = np.array([geo.radius(0), geo.radius(1)])
        self.radius = np.hypot(self.b0[:, None] + self.wy, -(self.r_nom[:, None] + self.wz))
        self.levels, self.lg = _s.rail_bound_tables(self.zr, self.dzr, self.du)
        self.blocks = _s.wheel_blocks(self.wy, self.wz, self.sigma, self.b0, self.r_nom, self.radius)
        self.need, self.upos, self.run_scr = np.empty(self.m), np.empty(self.m), np.empty((3, self.m))

    def args(self, y, phi, side):
        """side_height's arguments."""
        return (y, phi, self.sigma[side], self.b0[side], self.r_nom[side], self.wy[side], self.wz[side],
                self.u0[side], self.du[side], self.zr[side], self.dzr[side], 0.0)

    def candidates(self, y, phi, side, reach, cand=None):
        """candidate_height over every point (or ``cand``): (h, the kept points)."""
        cand = np.arange(self.m, dtype=np.int64) if cand is None else cand
        h, n = _pk.candidate_height(*self.args(y, phi, side), cand, cand.size, self.radius[side], self.levels[side],
                                   self.lg, reach, self.need, self.upos, self.blocks[side], self.run_scr)
        return h, cand[:n].copy()

    def kept_maximum(self, y, p, side, kept):
        c, s = np.cos(p), np.sin(p)
        return max(_pk._point_need(y, c, s, *self.args(y, p, side)[2:], i)[0] for i in kept)


def test_the_cell_bounds_hold_the_rail_on_every_cell():
    """cell_slope_range is the exact range of the Hermite's slope on a cell (its ends and the vertex of the
    quadratic, widened by SLOPE_PAD), cell_height_bounds an upper bound of its height: checked on 60E1's table
    against 2,001 samples per cell."""
    wy, wz, ws, zr, dzr, u0, du = _s.kernel_inputs(*_nominal(), _s.WHEEL_SAMPLE_STEP, _s.RAIL_TABLE_STEP, 0.0)
    z, m, h = zr[0], dzr[0], du[0]
    f = np.linspace(0.0, 1.0, 2001)[None, :]
    height, slope = _hermite(z, m, h, f)
    smax, sneg, zmax = np.empty(z.size - 1), np.empty(z.size - 1), np.empty(z.size - 1)
    _rk.cell_slope_range(z, m, h, smax, sneg)
    _rk.cell_height_bounds(z, m, h, zmax)
    scale = np.abs(slope).max(axis=1)
    assert np.all(slope.max(axis=1) <= smax) and np.all(slope.min(axis=1) >= -sneg)
    # exact up to the pad and the sampling of the vertex (1/2000 of a cell: (5e-4)^2 of the quadratic's spread)
    assert np.all(smax - slope.max(axis=1) <= 1e-6 * scale + 2e-9)
    assert np.all(-sneg - slope.min(axis=1) >= -(1e-6 * scale + 2e-9))
    assert np.all(height.max(axis=1) <= zmax)
    assert np.any(np.abs(m) > 1.0)  # the gauge face is in the table: steep cells are checked too


def test_the_relative_bound_and_the_blocks_drop_more_points_and_keep_the_maximum():
    """candidate_height at a tread and a flange row: the kept points hold the maximum at 40 random rolls within the
    reach (as the plain maximum over every point), and at ten depths down (reach 2e-4 rad) fewer points are kept
    than by the absolute bound alone, the rule before the relative one (written out here with numpy)."""
    K = _Kernel(*_nominal())
    rng = np.random.default_rng(11)
    ratios = []
    for y, phi, reach in ((0.0, 0.0, 2e-4), (0.003, 0.002, 2e-4), (0.0066, 0.004, 2e-4), (0.0, 0.01, 0.02),
                          (-0.0072, -0.003, 3e-3)):
        for side in (0, 1):
            h, kept = K.candidates(y, phi, side, reach)
            assert h == _k.side_height(*K.args(y, phi, side))[0]
            # the absolute rule over every point: need_j + (G_j + 1) R_j reach >= best - (G_* + 1) R_* reach
            full = np.empty(K.m)
            _pk.candidate_height(*K.args(y, phi, side), np.arange(K.m, dtype=np.int64), K.m, K.radius[side],
                                K.levels[side], K.lg, _k.INF, full, K.upos, K.blocks[side], K.run_scr)
            on = full > -_k.INF
            w = K.radius[side] * reach
            lo = np.clip(((K.upos - w - K.u0[side]) / K.du[side]).astype(int), 0, K.zr.shape[1] - 2)
            hi = np.clip(((K.upos + w - K.u0[side]) / K.du[side]).astype(int), 0, K.zr.shape[1] - 2)
            g = np.array([_rk._range_max(K.levels[side, 0], K.lg, a, b) for a, b in zip(lo, hi)])
            star = int(np.argmax(full))
            floor = h - (g[star] + 1.0) * w[star] - _pk.NEED_MARGIN
            absolute = np.count_nonzero(on & (full + (g + 1.0) * w + _pk.NEED_MARGIN >= floor))
            if reach <= 2e-4:
                ratios.append(np.count_nonzero(np.isin(kept, np.flatnonzero(on))) / absolute)
            for p in phi + reach * rng.uniform(-1.0, 1.0, 40):
                assert K.kept_maximum(y, p, side, kept) == _k.side_height(*K.args(y, p, side))[0]
    assert max(ratios) < 0.5 and min(ratios) < 0.2, ratios  # measured 0.05-0.35: the relative bound does its work


@pytest.mark.parametrize("case", ["S1002/60E1 1:40, 241 shifts", "EN 15302 H|I on 60E1 1:40",
                                  "S1002/60E1, wheel points 0.2 mm apart", "cone on a crown rail, table end"])
def test_the_whole_grid_is_the_plain_bisections_bit_for_bit(case, request):
    """Every row of a table's grid, tread to flange on both sides (the contact jump, the flank rows where the roll
    is marched): roll, axle height and both side heights equal those of the plain bisection exactly; also on two
    measured worn wheels of EN 15302 (profiles H and I, ../shared/data), with another wheel sample step (blocks of
    3.2 mm), and with the contact at the rail table's first point (the review's geometry, see below)."""
    step = _s.WHEEL_SAMPLE_STEP
    if case.startswith("cone"):
        geo, track = _crown_and_cone()
        y, step = np.linspace(-0.005, 0.005, 41), 1e-3
    elif case.startswith("S1002/60E1, wheel"):
        geo, track = _nominal()
        y, step = np.linspace(-0.011, 0.011, 111), 2e-4
    elif case.startswith("EN"):
        shared = request.getfixturevalue("shared_data")
        root = shared / "en15302"
        wl = read_profile(root / "RUIC519H.dat", kind="wheel")
        wr = read_profile(root / "RUIC519I.dat", kind="wheel")
        geo = WheelsetGeometry(wheel_left=wl, wheel_right=wr, r0=0.46, flange_back_distance=1.360)
        track = _nominal()[1]
        y = np.linspace(-0.008, 0.008, 81)
    else:
        geo, track = _nominal()
        y = np.linspace(-0.012, 0.012, 241)
    fast = _s.search(geo, track, y, wheel_step=step)
    plain = _s.search(geo, track, y, prune=False, wheel_step=step)
    assert np.array_equal(fast.roll, plain.roll)
    assert np.array_equal(fast.height, plain.height)
    assert np.array_equal(fast.side_height, plain.side_height)
    assert np.array_equal(fast.marched, plain.marched)
    if case.startswith("S1002/60E1 1:40"):
        assert np.count_nonzero(fast.marched) == 30  # the flank rows: the march ran and agreed


def test_the_blocks_hold_their_points():
    """wheel_blocks: every wheel point lies in its block's box (both frames), no point is farther from the roll
    centre than its block's B_RMAX, and the last, shorter block is covered too (3,069 points = 191 x 16 + 13)."""
    K = _Kernel(*_nominal())
    wy, wz, sigma, b0, r_nom, radius, blocks, m = K.wy, K.wz, K.sigma, K.b0, K.r_nom, K.radius, K.blocks, K.m
    assert m % _pk.BLOCK_POINTS != 0 and blocks.shape == (2, -(-m // _pk.BLOCK_POINTS), _pk.NBLOCK)
    b = np.arange(m) // _pk.BLOCK_POINTS
    for k in (0, 1):
        B = blocks[k, b]
        assert np.all(np.abs(wy[k] - B[:, _pk.B_WY]) <= B[:, _pk.B_EY])
        assert np.all(np.abs(wz[k] - B[:, _pk.B_WZ]) <= B[:, _pk.B_EZ])
        assert np.all(np.abs(sigma[k] * (b0[k] + wy[k]) - B[:, _pk.B_YY]) <= B[:, _pk.B_EY])
        assert np.all(np.abs(-(r_nom[k] + wz[k]) - B[:, _pk.B_ZZ]) <= B[:, _pk.B_EZ])
        assert np.all(radius[k] <= B[:, _pk.B_RMAX])


def test_the_pruned_search_runs_without_the_jit():
    """NUMBA_DISABLE_JIT=1 runs the kernels' Python bodies: two rows (tread; flank, where the roll is marched)
    give the compiled search's roll and heights exactly."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    code = ("import numpy as np\n"
            "from railwear.geometry import Track, WheelsetGeometry\n"
            "from railwear.geometry.search import search\n"
            "from railwear.profiles import rail_60e1, s1002\n"
            "geo = WheelsetGeometry(wheel_left=s1002(), wheel_right=s1002(), r0=0.46, flange_back_distance=1.360)\n"
            "tr = Track(rail_left=rail_60e1(), rail_right=rail_60e1(), gauge=1.435, inclination=0.025)\n"
            "r = search(geo, tr, np.array([0.0023, 0.0074]))\n"
            "print(*[repr(float(v)) for v in (*r.roll, *r.height)])\n")
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    out = subprocess.run([sys.executable, "-c", code], env=env, cwd=Path(__file__).resolve().parents[2],
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    geo, track = _nominal()
    r = _s.search(geo, track, np.array([0.0023, 0.0074]))
    assert r.marched[1] and not r.marched[0]
    assert [float(v) for v in out.stdout.split()] == [float(v) for v in (*r.roll, *r.height)]


def test_the_maximum_point_may_leave_the_rail_table_within_the_reach():
    """Both bounds assume the maximum point's reach stays on the rail table (found by the review of 2026-12-18).
    A cone wheel on a parabolic crown rail whose table starts under the contact at a gentle slope (0.1): where
    the maximum passes from one wheel point to the next near the table's first point, candidate_height at a roll
    5e-6 rad beyond that change kept one point, and 5e-6 rad before it (inside the reach 1e-5) the kept maximum
    was -1e300 against side_height's 0.477 m (120 such failures per side before the guard). The kept points must
    hold the maximum at every roll within the reach."""
    K = _Kernel(*_crown_and_cone(), step=1e-3)
    checked = 0
    for side in (0, 1):
        rolls = np.linspace(-0.02, 0.02, 801)
        owner = np.array([_k.side_height(*K.args(0.0, p, side))[1] for p in rolls])
        for k in np.flatnonzero(owner[1:] != owner[:-1])[:6]:  # where the maximum passes to another point
            a, b = rolls[k], rolls[k + 1]
            for _ in range(60):
                c = 0.5 * (a + b)
                a, b = (c, b) if _k.side_height(*K.args(0.0, c, side))[1] == owner[k] else (a, c)
            change = 0.5 * (a + b)
            for reach in (1e-5, 1e-6):
                for phi in (change - 0.5 * reach, change + 0.5 * reach):
                    _, kept = K.candidates(0.0, phi, side, reach)
                    for p in (change - 0.5 * reach, change + 0.5 * reach, phi - reach, phi + reach):
                        assert K.kept_maximum(0.0, p, side, kept) == _k.side_height(*K.args(0.0, p, side))[0], \
                            (side, change, reach, phi, p)
                        checked += 1
    assert checked >= 64  # the case means something: changes of the maximum point were found on both sides
