"""Standard profiles from their analytic definitions: S1002 wheel, 60E1 and 54E1 rail heads.

Sources
-------
- S1002 (EN 13715 / UIC 510-2): piecewise analytic definition by H. Netter (DLR), coefficients in
  ``../shared/reference/s1002_coefficients.txt`` (the ``_S1002_*`` constants below, in mm).
- 60E1 / 54E1 rail heads (EN 13674-1): arcs R300, R80, R13 and the 1:20 side flank with the
  breakpoints X1, X2 of ``../shared/reference/profiles_and_track.md``.
"""

from __future__ import annotations

import copy
import numbers
from functools import lru_cache

import numpy as np

from .profile import Profile

MM = 1e-3  # [m per mm]

# ---------------------------------------------------------------------------------------- S1002
# Coefficients (mm) of the eight sections A..H, s1002_coefficients.txt.
_AA, _BA = 1.364323640, 0.066666667
_B_COEF = (0.0, -3.358537058e-02, 1.565681624e-03, -2.810427944e-05, 5.844240864e-08,
           -1.562379023e-08, 5.309217349e-15, -5.957839843e-12, 2.646656573e-13)  # F = sum c_k s^k
_C_COEF = (-4.320221063e+03, -1.038384026e+03, -1.065501873e+02, -6.051367875, -2.054332446e-01,
           -4.169739389e-03, -4.687195829e-05, -2.252755540e-07)
_AD, _BD, _CD = 16.446, 13.0, 26.210665
_AE, _BE = 93.576667419, 2.747477419
_AF, _BF, _CF = 8.834924130, 20.0, 58.558326413
_AG, _BG, _CG = 16.0, 12.0, 55.0
_AH, _BH, _CH = 9.519259302, 20.5, 49.5
# Breakpoints [mm] from the flange back (-70) to the field side (+60).
S1002_BREAKS_MM = (-70.0, -62.764705882, -49.662510381, -39.764473993, -38.426669071, -35.0, -26.0,
                   32.15796, 60.0)
S1002_FLANGE_BACK_MM = -70.0  # flange back, 70 mm from the tape circle (EN 13715)
S1002_ARC_STEP = 1e-4  # [m] point spacing along the arc of the sampled S1002


def s1002_function(y) -> np.ndarray:
    """Analytic S1002 radius increase F(y) [m] at wheel-frame lateral y [m] (-0.070 <= y <= 0.060).

    Section formulas of s1002_coefficients.txt (EN 13715 / UIC 510-2 theoretical profile).
    """
    s = np.asarray(y, dtype=float) / MM
    if np.any(s < -70.0 - 1e-9) or np.any(s > 60.0 + 1e-9):
        raise ValueError("y: S1002 is defined for -0.070 <= y <= 0.060 m")
    s = np.clip(s, -70.0, 60.0)
    b = S1002_BREAKS_MM
    f = np.empty_like(s)
    m = s >= b[7]
    f[m] = _AA - _BA * s[m]
    m = (s >= b[6]) & (s < b[7])
    f[m] = np.polynomial.polynomial.polyval(s[m], _B_COEF)
    m = (s >= b[5]) & (s < b[6])
    f[m] = np.polynomial.polynomial.polyval(s[m], _C_COEF)
    m = (s >= b[4]) & (s < b[5])
    f[m] = _AD - np.sqrt(np.maximum(_BD**2 - (s[m] + _CD) ** 2, 0.0))
    m = (s >= b[3]) & (s < b[4])
    f[m] = -_AE - _BE * s[m]
    m = (s >= b[2]) & (s < b[3])
    f[m] = _AF + np.sqrt(np.maximum(_BF**2 - (s[m] + _CF) ** 2, 0.0))
    m = (s >= b[1]) & (s < b[2])
    f[m] = _AG + np.sqrt(np.maximum(_BG**2 - (s[m] + _CG) ** 2, 0.0))
    m = s < b[1]
    f[m] = _AH + np.sqrt(np.maximum(_BH**2 - (s[m] + _CH) ** 2, 0.0))
    return f * MM


def _sample_by_arc(func, y_lo: float, y_hi: float, step: float, breaks=()) -> np.ndarray:
    """Points of the graph z = func(y) spaced about ``step`` in arc length, breakpoints included."""
    fine = np.linspace(y_lo, y_hi, int(round((y_hi - y_lo) / 1e-6)) + 1)  # 1 µm grid
    zf = func(fine)
    arc = np.concatenate(([0.0], np.cumsum(np.hypot(np.diff(fine), np.diff(zf)))))
    targets = np.linspace(0.0, arc[-1], int(np.ceil(arc[-1] / step)) + 1)
    idx = np.unique(np.searchsorted(arc, targets).clip(0, len(fine) - 1))
    y = np.unique(np.concatenate([fine[idx], np.asarray(breaks, dtype=float), [y_lo, y_hi]]))
    y = y[(y >= y_lo) & (y <= y_hi)]
    # drop points that nearly coincide with a breakpoint (keeps the spline well conditioned)
    keep = np.concatenate(([True], np.diff(y) > 0.2 * step))
    keep[-1] = True
    y = y[keep]
    return np.column_stack([y, func(y)])


def s1002(step: float = S1002_ARC_STEP) -> Profile:
    """The S1002 wheel profile (EN 13715) in the wheel frame, from its analytic definition.

    y_w [m] from the tape circle (negative towards the flange, flange back at -0.070, field side to
    +0.060), z_w [m] = radius increase: z_w(-0.055) = 0.028 (flange tip), z_w(0) = 0.

    Parameters
    ----------
    step : float
        Point spacing along the arc [m] of the sampled spline (default 0.1 mm).
    """
    return _copy_of_built("S1002", step)


# ---------------------------------------------------------------------------------- rail heads
RAIL_R1_MM = 300.0  # crown radius (EN 13674-1, 60E1 and 54E1)
RAIL_R2_MM = 80.0
RAIL_R3_MM = 13.0
RAIL_FLANK_SLOPE = 1.0 / 20.0  # side flank, 1:20 from the vertical
RAIL_FLANK_DEPTH_MM = 30.0  # flank drawn down to 30 mm below the top (contact stays on R13 and above)
RAIL_BREAKS_MM = {"60E1": (10.2280, 26.0265), "54E1": (10.0120, 24.8635)}  # X1, X2 (profiles_and_track.md)


def rail_head_geometry(name: str) -> dict:
    """Centres [mm] and end points of the arcs of a rail head built by tangency (one side, x >= 0).

    Returns a dict with keys c1, c2, c3 (arc centres), p1, p2 (tangent points at X1, X2), p3 (end of
    R3 where its tangent reaches the 1:20 flank), all (x, z) in mm.
    """
    x1, x2 = RAIL_BREAKS_MM[name]
    c1 = np.array([0.0, -RAIL_R1_MM])
    p1 = np.array([x1, c1[1] + np.sqrt(RAIL_R1_MM**2 - x1**2)])
    u1 = (p1 - c1) / RAIL_R1_MM
    c2 = c1 + (RAIL_R1_MM - RAIL_R2_MM) * u1
    p2 = np.array([x2, c2[1] + np.sqrt(RAIL_R2_MM**2 - (x2 - c2[0]) ** 2)])
    u2 = (p2 - c2) / RAIL_R2_MM
    c3 = c2 + (RAIL_R2_MM - RAIL_R3_MM) * u2
    n3 = np.array([1.0, RAIL_FLANK_SLOPE]) / np.hypot(1.0, RAIL_FLANK_SLOPE)  # outward normal of the flank
    p3 = c3 + RAIL_R3_MM * n3
    return {"c1": c1, "c2": c2, "c3": c3, "p1": p1, "p2": p2, "p3": p3}


def _rail_head_half(name: str, step_mm: float) -> np.ndarray:
    g = rail_head_geometry(name)
    pts = []

    def arc(c, r, a0, a1):
        n = max(2, int(np.ceil(abs(a1 - a0) * r / step_mm)) + 1)
        a = np.linspace(a0, a1, n)
        return np.column_stack([c[0] + r * np.cos(a), c[1] + r * np.sin(a)])

    ang = lambda p, c: np.arctan2(p[1] - c[1], p[0] - c[0])  # noqa: E731
    pts.append(arc(g["c1"], RAIL_R1_MM, np.pi / 2, ang(g["p1"], g["c1"])))
    pts.append(arc(g["c2"], RAIL_R2_MM, ang(g["p1"], g["c2"]), ang(g["p2"], g["c2"]))[1:])
    pts.append(arc(g["c3"], RAIL_R3_MM, ang(g["p2"], g["c3"]), ang(g["p3"], g["c3"]))[1:])
    depth = RAIL_FLANK_DEPTH_MM + g["p3"][1]  # remaining depth below the end of R3 (p3 z < 0)
    nf = max(2, int(np.ceil(abs(depth) / step_mm)) + 1)
    zf = np.linspace(g["p3"][1], -RAIL_FLANK_DEPTH_MM, nf)[1:]
    xf = g["p3"][0] + RAIL_FLANK_SLOPE * (g["p3"][1] - zf)
    pts.append(np.column_stack([xf, zf]))
    return np.concatenate(pts)


def _rail(name: str, step: float) -> Profile:
    return _copy_of_built(name, step)


# ---------------------------------------------------------------------------------- built once per process
# A standard profile is the same for every call with the same step, and its construction (sampling and two
# spline fits by arc length) costs ~15 ms: a wear step resolved the rails once per simulation build (the
# reduced wheelset: once per chunk), ~1/7 of the reduced model's wear step (docs/performance.md). Each call
# returns its own Profile object (name and kind are its own) sharing the built, read-only arrays.
BUILT_PROFILES_KEPT = 16  # (name, step) pairs kept; more distinct steps are rebuilt as needed


@lru_cache(maxsize=BUILT_PROFILES_KEPT)
def _built(name: str, step: float) -> Profile:
    if name == "S1002":
        pts = _sample_by_arc(s1002_function, -0.070, 0.060, step, np.asarray(S1002_BREAKS_MM) * MM)
        profile = Profile(pts, "wheel", name="S1002")
    else:
        half = _rail_head_half(name, step / MM)
        full = np.concatenate([half[:0:-1] * np.array([-1.0, 1.0]), half])
        profile = Profile(full * MM, "rail", name=name)
    for value in vars(profile).values():  # the shared arrays, the splines' too, cannot be written through a copy
        for array in [value] + [getattr(value, a, None) for a in ("c", "x")]:
            if isinstance(array, np.ndarray):
                array.setflags(write=False)
    return profile


def _copy_of_built(name: str, step) -> Profile:
    if isinstance(step, (bool, str, bytes)) or not isinstance(step, numbers.Real):
        raise ValueError(f"step: expected a point spacing > 0 m, got {step!r}")
    step = float(step)
    if not (np.isfinite(step) and step > 0):
        raise ValueError(f"step: expected a point spacing > 0 m, got {step!r}")
    return copy.copy(_built(name, step))


def rail_60e1(step: float = 1e-4) -> Profile:
    """The 60E1 (UIC60) rail head in the uninclined rail frame (EN 13674-1 arc construction).

    y_r [m] from the rail centre line (positive towards the field side), z_r [m] up, top at 0.
    Arcs R300 (|y| <= 10.228 mm), R80 (to 26.0265 mm), R13 (to (36.000, -14.300) mm), then the
    1:20 flank down to 30 mm below the top.
    """
    return _rail("60E1", step)


def rail_54e1(step: float = 1e-4) -> Profile:
    """The 54E1 (UIC54) rail head in the uninclined rail frame (EN 13674-1 arc construction).

    Arcs R300 (|y| <= 10.012 mm), R80 (to 24.8635 mm), R13 (to (35.000, -14.100) mm), 1:20 flank.
    """
    return _rail("54E1", step)
