"""Fixtures of the dynamics tests: models, and an analytic contact table of a cone on a crowned rail.

The analytic table is Klingel's idealisation of a coned wheelset: wheel cone z_w = -γ y_w on both
wheels, a rail whose contact point does not move (knife edge), so the wheel contact point moves by
y_w = -σ y and the rolling radii are r0 + σ γ y (Δr = 2γy exactly), contact points at ±b0; no roll and
no elevation (the rails are taken to follow the wheels, as EN 15302's roll-free reference does), so the
contact angles stay atan γ on both wheels and there is no gravitational stiffness.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from railwear.geometry._layout import (ANGLE, CURV_A, CURV_B, GAP, NFIELD, NO_CONTACT_GAP, POS_Y, POS_Z,
                                       RADIUS, RAIL_Y, SIDE_SIGN, WHEEL_S, WHEEL_Y, X_PER_YAW)
from railwear.dynamics.inputs import build_table, wheel_rail_profiles
from railwear.model import model_from_dict
from railwear.profiles import Profile

# Manchester benchmark wheelset (Iwnicki, The Manchester Benchmarks for Rail Vehicle Simulation, 1998)
WHEELSET = {"mass_kg": 1813.0, "roll_inertia_kg_m2": 1120.0, "spin_inertia_kg_m2": 112.0,
            "yaw_inertia_kg_m2": 1120.0, "vertical_load_N": 100000.0}
CONE_Y_RANGE = 0.06  # wheel cone profile from -60 to +60 mm [m]


def make_model(speed=30.0, y0=0.0, suspension=None, contact=None, irregularity=None, output=1e-3, **sim):
    d = {"model": {"name": "test"}, "wheelset": dict(WHEELSET),
         "simulation": {"speed_m_per_s": speed, "initial_lateral_shift_m": y0, "output_interval_s": output, **sim},
         "contact": {"fastsim_cells_x": 8, "fastsim_cells_y": 8, **(contact or {})}}
    if suspension:
        d["suspension"] = suspension
    if irregularity:
        d["track"] = {"irregularity": irregularity}
    return model_from_dict(d)


def conical_table(gamma, r0=0.46, b0=0.75, rail_radius=0.3, half_width=0.02, n=201):
    """Packed contact table (docs/interfaces.md) of a γ-cone on a crowned knife-edge-like rail."""
    y = np.linspace(-half_width, half_width, n)
    data = np.zeros((n, 2, 2, NFIELD))
    roll = np.zeros(n)
    dw = math.atan(gamma)
    s_offset = CONE_Y_RANGE * math.sqrt(1 + gamma**2)  # arc length of y_w = 0 from the first point
    for side in (0, 1):
        sig = SIDE_SIGN[side]
        yw = -sig * y
        r = r0 - gamma * yw
        yy, zz = sig * (b0 + yw), -r
        data[:, side, 0, WHEEL_Y] = yw
        data[:, side, 0, WHEEL_S] = s_offset + yw * math.sqrt(1 + gamma**2)
        data[:, side, 0, RAIL_Y] = -rail_radius * math.tan(dw)
        data[:, side, 0, POS_Y] = yy * np.cos(roll) - zz * np.sin(roll)
        data[:, side, 0, POS_Z] = yy * np.sin(roll) + zz * np.cos(roll)
        data[:, side, 0, RADIUS] = r
        data[:, side, 0, ANGLE] = dw + sig * roll
        data[:, side, 0, CURV_A] = 0.5 * math.cos(dw) / r
        data[:, side, 0, CURV_B] = 0.5 / rail_radius
        data[:, side, 0, X_PER_YAW] = -data[:, side, 0, POS_Y] + sig * r * math.tan(dw)
        data[:, side, 1] = data[:, side, 0]
        data[:, side, 1, GAP] = NO_CONTACT_GAP
    return SimpleNamespace(y=y, y_start=float(y[0]), y_step=float(y[1] - y[0]), y_min=float(y[0]),
                           y_max=float(y[-1]), roll=np.ascontiguousarray(roll), elevation=np.zeros(n),
                           data=np.ascontiguousarray(data))


def cone_profiles(gamma, rail_radius=0.3):
    wheel = Profile.from_function(lambda yw: -gamma * yw, -CONE_Y_RANGE, CONE_Y_RANGE, "wheel", step=1e-3,
                                  name=f"cone {gamma}")
    rail = Profile.from_function(lambda yr: -yr**2 / (2 * rail_radius), -0.03, 0.03, "rail", step=1e-3,
                                 name="crown")
    return (wheel, wheel), (rail, rail)


def cone_kwargs(gamma, **kw):
    wheels, rails = cone_profiles(gamma)
    return dict(table=conical_table(gamma, **kw), wheel_profiles=wheels, rail_profiles=rails)


@pytest.fixture
def model_factory():
    return make_model


@pytest.fixture
def cone():
    return cone_kwargs


@pytest.fixture(scope="module")
def s1002_table():
    """The packed contact table of make_model()'s wheelset: new S1002 on 60E1 1:40, 241 nodes in ±12 mm."""
    m = make_model()
    w, r = wheel_rail_profiles(m)
    return build_table(m, w, r)[0]
