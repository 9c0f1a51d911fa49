"""Standard profiles: S1002 (EN 13715) and the 60E1/54E1 rail heads (EN 13674-1)."""

import numpy as np
import pytest
from scipy.optimize import least_squares
from scipy.spatial import cKDTree

from railwear.profiles import rail_54e1, rail_60e1, read_profile, s1002, s1002_function
from railwear.profiles.standard import S1002_BREAKS_MM, rail_head_geometry

MM = 1e-3


@pytest.fixture(scope="module")
def wheel():
    return s1002()


def test_s1002_known_values(wheel):
    """../shared/reference/profiles_and_track.md: F(0) = 0, F(-55) = 28.000 (flange tip),
    F(-70) = 9.5193, F(60) = -2.6357 mm; table values of s1002_coefficients.txt."""
    assert wheel.height(0.0) == pytest.approx(0.0, abs=1e-9)
    assert wheel.height(-0.055) == pytest.approx(0.028, abs=1e-9)
    assert wheel.height(-0.070) == pytest.approx(9.5193e-3, abs=1e-7)
    assert wheel.height(0.060) == pytest.approx(-2.6357e-3, abs=1e-7)
    table = {-65: 22.93567, -45: 23.53771, -38: 10.96772, -30: 3.92157, -20: 1.59656, 10: -0.20840,
             40: -1.30234}
    for s_mm, f_mm in table.items():
        assert wheel.height(s_mm * MM) == pytest.approx(f_mm * MM, abs=2e-8)
    assert wheel.y_min == pytest.approx(-0.070) and wheel.y_max == pytest.approx(0.060)


def test_s1002_tread_slopes(wheel):
    """dF/ds = -0.0336 at s = 0, about -0.010 for s = 10..20 mm, -1/15 beyond 32.16 mm."""
    assert wheel.slope(0.0) == pytest.approx(-0.03359, abs=2e-5)
    assert np.all(np.abs(wheel.slope(np.linspace(0.010, 0.0175, 4)) + 0.010) < 0.0015)
    y = np.linspace(-0.050, 0.055, 43)
    y = y[np.min(np.abs(y[:, None] - np.array(S1002_BREAKS_MM)[None, :] * MM), axis=1) > 1e-5]
    h = 1e-7
    fd = (s1002_function(y + h) - s1002_function(y - h)) / (2 * h)
    assert np.allclose(wheel.slope(y), fd, atol=1e-5)
    assert np.allclose(wheel.slope(np.linspace(0.034, 0.058, 5)), -1 / 15, atol=1e-6)


def test_s1002_section_continuity():
    """The analytic sections join with jumps below 2e-4 mm."""
    for b in S1002_BREAKS_MM[1:-1]:
        left = s1002_function(np.array([b * MM - 1e-12]))[0]
        right = s1002_function(np.array([b * MM + 1e-12]))[0]
        assert abs(left - right) < 2e-7, b


def test_s1002_agrees_with_simpack_sample(shared_data, wheel):
    """MBench_S1002_v3.prw (CONTACT examples) read through read_profile (mirror.y, inversion, mm)
    agrees with the analytic S1002 to < 1e-5 mm at its points, and our spline to < 1e-4 mm."""
    prw = read_profile(shared_data / "profiles" / "MBench_S1002_v3.prw")
    assert prw.kind == "wheel"
    y = prw.y
    inner = y > -0.0695  # away from the vertical tangent of the flange back
    assert np.max(np.abs(prw.z - s1002_function(y))) < 1e-8
    assert np.max(np.abs(wheel.height(y[inner]) - prw.z[inner])) < 1e-7


def test_rail_arcs_tangent_and_end_points():
    """60E1: tangency of R300/R80/R13 reproduces the centres (7.5005, -80.1279), (23.0160, -14.9492)
    and the end of R13 at (36.000, -14.300) mm; 54E1 likewise (profiles_and_track.md)."""
    ref = {"60E1": ((7.5005, -80.1279), (23.0160, -14.9492), (36.000, -14.300)),
           "54E1": ((7.3421, -80.1226), (22.0163, -14.7492), (35.000, -14.100))}
    for name, (c2, c3, p3) in ref.items():
        g = rail_head_geometry(name)
        assert np.allclose(g["c2"], c2, atol=2e-4)
        assert np.allclose(g["c3"], c3, atol=2e-4)
        assert np.allclose(g["p3"], p3, atol=5e-4)
        # tangency: the centres and the joint are collinear, distances = radius differences
        assert np.linalg.norm(g["c2"] - g["c1"]) == pytest.approx(300 - 80, abs=1e-9)
        assert np.linalg.norm(g["c3"] - g["c2"]) == pytest.approx(80 - 13, abs=1e-9)


@pytest.mark.parametrize("make, x1, x2", [(rail_60e1, 10.228, 26.0265), (rail_54e1, 10.012, 24.8635)])
def test_rail_profile_curvatures_and_slopes(make, x1, x2):
    rail = make()
    assert rail.height(0.0) == pytest.approx(0.0, abs=1e-12)
    assert np.allclose(rail.curvature(np.array([0.0, 0.5 * x1 * MM])), 1 / 0.300, rtol=1e-4)
    assert rail.curvature(0.5 * (x1 + x2) * MM) == pytest.approx(1 / 0.080, rel=1e-4)
    assert rail.curvature((x2 + 4.0) * MM) == pytest.approx(1 / 0.013, rel=1e-3)
    assert rail.slope(-0.025) == pytest.approx(-rail.slope(0.025), rel=1e-9)  # symmetric head
    # slope continuous across X1 and X2 (tangent arcs)
    for x in (x1, x2):
        sl = rail.slope(np.array([x - 0.01, x + 0.01]) * MM)
        assert abs(sl[1] - sl[0]) < 2e-3


def _fit_offset(points, reference):
    """Best rigid translation (dy, dz) of ``points`` onto the dense reference curve; max distance."""
    tree = cKDTree(reference)
    res = least_squares(lambda x: tree.query(points + x)[0], np.zeros(2), x_scale=1e-4)
    return res.x, np.max(tree.query(points + res.x)[0])


def test_inclined_60e1_agrees_with_mbench_uic60(shared_data):
    """60E1 canted 1:40 with its highest point at the origin vs MBench_UIC60_v3.prr (z down): after
    a best-fit translation below 0.1 mm (the file's origin convention), deviation < 0.03 mm."""
    prr = read_profile(shared_data / "profiles" / "MBench_UIC60_v3.prr")
    q = rail_60e1().rotated(np.arctan(1 / 40))
    top = q.points[np.argmax(q.z)]
    q = q.shifted(-top[0], -top[1])
    dense = q.point(np.linspace(0.0, q.length, 200000))
    p = prr.points
    m = (p[:, 0] > q.y_min) & (p[:, 0] < q.y_max) & (p[:, 1] > -0.025)
    shift, dev = _fit_offset(p[m], dense)
    assert np.all(np.abs(shift) < 1e-4) and dev < 3e-5


def test_inclined_60e1_agrees_with_en15302_rail_a(shared_data):
    """EN 15302 rail profile A (SUIC519A.dat, 60E1 at 1:20, centred-wheelset frame) vs our 60E1
    inclined 1:20 and placed with its gauge point at y_w = -32.5 mm: after a best-fit translation
    below 0.2 mm, deviation < 0.04 mm (the file's vertical reference differs by 0.16 mm)."""
    from railwear.geometry import Track

    rail = rail_60e1()
    e_r = Track(rail_left=rail, rail_right=rail, inclination=1 / 20).rail_offset(0)
    q = rail.rotated(np.arctan(1 / 20), graph=False).shifted(e_r - 0.75, 0.0)
    dense = q.point(np.linspace(0.0, q.length, 200000))
    a = read_profile(shared_data / "en15302" / "SUIC519A.dat", kind="rail").points
    shift, dev = _fit_offset(a[a[:, 1] > -0.025], dense)
    assert np.all(np.abs(shift) < 2e-4) and dev < 4e-5


@pytest.mark.parametrize("make", [s1002, rail_60e1, rail_54e1])
def test_a_standard_profile_is_built_once_and_handed_out_as_its_own_object(make):
    """Built once per process and step (railwear/profiles/standard.py, ``_built``): each call gives a Profile
    of its own whose arrays equal a fresh construction's bit for bit and cannot be written."""
    import railwear.profiles.standard as std

    hits = std._built.cache_info().hits
    a, b = make(), make()
    assert a is not b
    assert std._built.cache_info().hits >= hits + 1  # the second call did not build
    assert a._points is b._points and a._sy is b._sy  # built once, shared
    a.name = "renamed"
    assert b.name != "renamed" and make().name != "renamed"
    fresh = std._built.__wrapped__(b.name, 1e-4 if make is not s1002 else std.S1002_ARC_STEP)
    np.testing.assert_array_equal(a.points, fresh.points)
    np.testing.assert_array_equal(a.s_nodes, fresh.s_nodes)
    np.testing.assert_array_equal(a.curvature_at(a.s_nodes), fresh.curvature_at(fresh.s_nodes))
    for array in (a._points, a._s, a._sy.c, a._sz.x):
        with pytest.raises(ValueError, match="read-only"):
            array.flat[0] = 1.0
    coarse = make(step=2e-4)
    assert len(coarse) < len(a)  # another step is another profile
    for bad in (0.0, -1e-4, float("nan"), "x", "1e-4", None, True):
        with pytest.raises(ValueError, match="step"):
            make(step=bad)
