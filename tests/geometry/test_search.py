"""Rigid contact search against exact solutions: cone on a round-top rail, two circles, Hertz
constants, the yaw shift of a flange contact, second candidates."""

import numpy as np
import pytest

from railwear.geometry import Track, WheelsetGeometry, contact_table
from railwear.geometry._layout import CURV_A, CURV_B, GAP, NO_CONTACT_GAP, X_PER_YAW
from railwear.profiles import Profile

GAMMA = 0.05  # cone conicity


def cone_wheelset(gamma=GAMMA):
    yw = np.linspace(-0.06, 0.06, 241)
    cone = Profile(np.column_stack([yw, -gamma * yw]), "wheel", name="cone")
    return WheelsetGeometry(wheel_left=cone, wheel_right=cone)


def knife_track(rho=0.5e-3):
    """A 'knife-edge' rail: a parabolic top of 0.5 mm radius."""
    yr = np.linspace(-2e-3, 2e-3, 401)
    knife = Profile(np.column_stack([yr, -yr**2 / (2 * rho)]), "rail", name="knife")
    return Track(rail_left=knife, rail_right=knife, inclination=0.0, gauge_point_depth=1.9e-3)


def test_pure_cone_on_knife_edge():
    """Δr = 2γy exactly without roll (the EN 15302 convention), and tan γe = γ at every amplitude."""
    y = np.linspace(-0.008, 0.008, 81)
    tb = contact_table(cone_wheelset(), knife_track(), y, roll_mode="none")
    assert np.allclose(tb.delta_r, 2 * GAMMA * y, rtol=1e-9, atol=1e-14)
    amps = np.array([0.0005, 0.001, 0.002, 0.004, 0.0075])
    assert np.allclose(tb.equivalent_conicity(amps), GAMMA, rtol=1e-6)
    # contact angle = the cone angle, A = cos(δ)/(2r) (Meusnier), B from the knife's curvature
    assert np.allclose(tb.contact_angle_left, np.arctan(GAMMA), atol=1e-9)
    k = 40
    r = tb.rolling_radius_left[k]
    assert tb.data[k, 0, 0, CURV_A] == pytest.approx(np.cos(np.arctan(GAMMA)) / (2 * r), rel=1e-9)


def test_pure_cone_with_axle_roll():
    """With the roll about the axle centre, the contact points shift by about r0·φ laterally, which
    changes Δr by the relative amount γ·r0/b (first order): bounded by 2γr0/b, roll = Δr/(2b)."""
    y = np.linspace(-0.008, 0.008, 41)
    ws = cone_wheelset()
    tb = contact_table(ws, knife_track(), y)
    m = y != 0
    rel = np.abs(tb.delta_r[m] / (2 * GAMMA * y[m]) - 1)
    assert np.all(rel < 2 * GAMMA * ws.r0 / ws.b0) and np.all(rel > 0.1 * GAMMA * ws.r0 / ws.b0)
    b = 0.5 * tb.e
    assert np.allclose(tb.roll, tb.delta_r / (2 * b), rtol=0.05, atol=1e-9)


def _circles(rw=0.25, rr=0.08, yc=0.004):
    yw = np.linspace(-0.05, 0.05, 401)
    wheel = Profile(np.column_stack([yw, -rw + np.sqrt(rw**2 - (yw - yc) ** 2)]), "wheel")
    yr = np.linspace(-0.03, 0.03, 301)
    rail = Profile(np.column_stack([yr, -rr + np.sqrt(rr**2 - yr**2)]), "rail")
    return (WheelsetGeometry(wheel_left=wheel, wheel_right=wheel),
            Track(rail_left=rail, rail_right=rail, inclination=0.0, gauge_point_depth=0.004))


def test_two_circles_exact_and_second_order():
    """A convex circular wheel profile (R 0.25 m) on a circular rail (R 0.08 m), no roll: the contact
    lies on the line of centres. The contact position converges like h² in the sampling steps
    (measured order in [1.6, 2.4]); B = (1/Rw + 1/Rr)/2 exactly."""
    rw, rr, yc = 0.25, 0.08, 0.004
    ws, tr = _circles(rw, rr, yc)
    e_r = tr.rail_offset(0)
    y = np.linspace(-0.008, 0.008, 17)
    uc = e_r + rr * (ws.b0 + yc + y - e_r) / (rw + rr)
    exact = uc - y - ws.b0
    errs = []
    for h in (4e-4, 2e-4, 1e-4):
        tb = contact_table(ws, tr, y, roll_mode="none", wheel_step=h, rail_step=h / 2)
        errs.append(np.max(np.abs(tb.wheel_y_left - exact)))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all((orders > 1.6) & (orders < 2.4)), orders
    assert errs[-1] < 1e-8
    assert np.allclose(tb.data[:, :, 0, CURV_B], 0.5 * (1 / rw + 1 / rr), rtol=1e-5)


def test_flange_contact_leads_under_yaw():
    """A positive yaw turns the wheelset's front to the left: the left flange contact (δ ≈ 1 rad)
    moves forward relative to the wheel plane by r tan δ ψ (the classical flange lead)."""
    y = np.linspace(-0.008, 0.008, 33)
    tb = contact_table(WheelsetGeometry(), Track(), y, yaw=0.01)
    k = -1  # y = +8 mm: left flange contact
    assert tb.contact_angle_left[k] > 0.8
    lead = tb.data[k, 0, 0, X_PER_YAW] + tb.contact_y_left[k]  # remove the rigid rotation -POS_Y ψ
    assert lead == pytest.approx(tb.rolling_radius_left[k] * np.tan(tb.contact_angle_left[k] - tb.roll[k]),
                                 rel=1e-9)
    assert lead > 0.5
    assert tb.contact_x_left[k] == pytest.approx(0.01 * tb.data[k, 0, 0, X_PER_YAW])
    # at the centre the tread contacts barely lead: X_PER_YAW ≈ -POS_Y
    i0 = len(y) // 2
    assert tb.data[i0, 0, 0, X_PER_YAW] == pytest.approx(-tb.contact_y_left[i0], abs=0.05)


def test_second_candidate_tread_and_flange():
    """S1002 on 60E1 1:40 just before flange contact: the primary contact is on the tread/root and a
    second candidate exists with a small positive separation, which closes as y grows."""
    y = np.linspace(0.0, 0.0075, 61)
    tb = contact_table(WheelsetGeometry(), Track(), y)
    gaps = tb.second_gap_left
    has = gaps < NO_CONTACT_GAP
    assert np.any(has)
    assert np.all(gaps[has] > 0) and np.all(gaps[has] < 0.01)
    assert np.all(tb.data[:, :, 0, GAP] == 0.0)
    assert np.all(tb.data[..., CURV_A] > 0)


@pytest.mark.parametrize("y", [np.nan, np.inf, -np.inf])
def test_search_refuses_a_non_finite_shift(y):
    from railwear.geometry.search import search

    with pytest.raises(ValueError, match="y: expected finite lateral shifts"):
        search(WheelsetGeometry(), Track(), [0.0, y])


@pytest.mark.parametrize("y", [0.1, -0.2, 0.5])
def test_search_refuses_a_shift_where_a_wheel_leaves_its_rail(y):
    """Both side heights are then -INF, which passed the bracket's sign test: the search returned the roll
    -0.1 rad and a height of -1e300 m, with no error (found in the read-through of 2026-12-18)."""
    from railwear.geometry.search import search

    with pytest.raises(RuntimeError, match=r"does not lie over its rail at y = "):
        search(WheelsetGeometry(), Track(), [0.0, y])
