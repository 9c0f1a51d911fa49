"""Contact tables (issue 3, item 4): the rigid contact geometry precomputed on a grid of lateral shifts.

``contact_table(wheelset, track, y)`` runs the rigid contact search (railwear.geometry.search) and
derives, per side and patch, the fields of docs/interfaces.md ("the packed contact table"):

- rolling radius r = r_side + z_w(y_w) and the contact position relative to the axle centre: the wheel
  point (sigma (b0 + y_w), -r) of the wheelset cross-section rotated by the roll phi about x;
- contact angle delta = delta_w + sigma phi, delta_w = atan2(-dz_w, dy_w) the tilt of the wheel profile
  normal in the wheel frame (towards the track centre; conventions, "Contact frame");
- Hertz constants (gap h = A x^2 + B y^2, convex positive; Johnson, Contact Mechanics, 1985, §4.1):
  A = (1/2)(cos(delta_w)/r + 0): the wheel's normal curvature in the rolling direction is cos(delta_w)/r
  by Meusnier's theorem (the circumferential circle of radius r has its principal normal along the
  radius, tilted by delta_w from the surface normal), the rail is straight along x;
  B = (1/2)(kappa_w + kappa_r): the profile curvatures, convex positive (railwear.profiles.Profile);
  B <= CURV_B_MIN (conformal contact) is clamped to CURV_B_MIN and flagged in ``b_clamped``;
- X_PER_YAW: for a yaw psi the point of the wheel whose normal stays in the cross-section plane of the
  rail moves by sin(theta) = sigma tan(delta_w) psi around the wheel, so to first order in psi
  x_c = psi (-POS_Y + sigma r tan(delta_w)) (track axes, relative to the axle centre; the first term
  is the rotation of the wheel plane, the second the classical lead of a flange contact);
- GAP of the second candidate: the vertical gap times cos(delta) (normal separation of locally parallel
  surfaces), 0 for the primary patch, NO_CONTACT_GAP where there is no second candidate (its other
  fields then repeat the primary patch so that they stay finite).

Hertz curvature without the grid-noise feedback (issue 12): a worn profile is an interpolating spline
through moved points, so node-scale depth noise e appears in its pointwise curvature as ≈ 2e/h² and,
through B, wears the ripple deeper (docs/wear_outer_loop_study.md). Hertz's gap h = A x² + B y² is a
quadratic over the patch, so the lateral curvature it needs is the profile's over the patch width, not
at one point. With ``curvature_length`` > 0 (a half-width L [m]) or ``patch_load`` (a wheel load N [N]:
L = the patch's lateral semi-axis b, found iteratively from Hertz) the wheel's lateral curvature is its
mean over s ± L weighted by a Hertz patch's line load, 3(1 - u²/L²)/(4L) (:func:`smoothed_curvature`):
exact for a circle, and a node-scale ripple of wavenumber k is divided by ≈ (kL)²/3 (a box mean would
divide it by kL only, too little: its end-point slopes carry the ripple). Only B uses it; the profile itself (and every other field) is unchanged. The rail's
curvature (a new, smooth rail) stays pointwise.

Roll, Δr and contact angles are even functions of the yaw, so the table is exact to first order in psi
with the yaw-free geometry plus the longitudinal shift X_PER_YAW psi.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import _kernels
from ._layout import (ANGLE, CURV_A, CURV_B, GAP, NFIELD, NO_CONTACT_GAP, POS_Y, POS_Z, RADIUS, RAIL_Y,
                      SIDE_SIGN, WHEEL_S, WHEEL_Y, X_PER_YAW)
from .search import ROLL_MODES, WHEEL_SAMPLE_STEP, search, silhouette
from .track import RAIL_TABLE_STEP, Track, WheelsetGeometry

CURV_B_MIN = 0.1  # [1/m] lower clamp of the lateral Hertz constant (conformal contact, B <= 0)
DEFAULT_Y_HALF_RANGE = 0.012  # [m] default table range ±12 mm
DEFAULT_NY = 201
UNIFORM_RTOL = 1e-9  # relative tolerance of the uniform-grid check
MAX_YAW = 0.1  # [rad] the yaw enters to first order only (module docstring); the neglected O(ψ²) ≤ 1 %
MAX_SHIFT = 0.05  # [m] far beyond any flange clearance (S1002, 1435/1360 mm: flange contact at ~6.3 mm)
PATCH_ITERATIONS = 30  # fixed-point iterations of the semi-axis b ↔ B (converges in 3–8 on S1002/60E1)
PATCH_RTOL = 1e-6  # relative change of B at which the semi-axis iteration stops


@dataclass(frozen=True, eq=False)
class ContactTable:
    """Rigid contact geometry on a uniform grid of lateral shifts (SI units, conventions frames).

    Named arrays refer to the primary patch (patch 0) of each side; ``data`` holds both patches in the
    packed layout of docs/interfaces.md (fields: railwear/geometry/_layout.py).
    """

    y: np.ndarray  # (ny,) lateral shift [m]
    roll: np.ndarray  # (ny,) rigid roll [rad]
    elevation: np.ndarray  # (ny,) axle-centre height relative to y = 0 [m]
    data: np.ndarray  # (ny, 2, 2, NFIELD)
    b_clamped: np.ndarray  # (ny, 2, 2) bool: CURV_B was clamped to CURV_B_MIN
    roll_mode: str
    yaw: float
    e: float  # distance between the contact points at y = 0 [m] (EN 15302's e)
    r0: float  # nominal radius [m]
    #: (ny, 2, 2) principal curvatures [1/m] at each patch, convex positive (railwear.profiles):
    #: the wheel profile's (lateral), the rail profile's (lateral) and the wheel's along the rolling
    #: direction, cos(delta_w)/r (Meusnier; the rail is straight along x). CURV_A, CURV_B are built from them.
    wheel_curvature: np.ndarray = field(default=None, repr=False)
    rail_curvature: np.ndarray = field(default=None, repr=False)
    wheel_rolling_curvature: np.ndarray = field(default=None, repr=False)
    #: (ny, 2, 2) half-width [m] over which wheel_curvature (and so CURV_B) was averaged; 0 = pointwise
    curvature_half_width: np.ndarray = field(default=None, repr=False)
    y_start: float = field(init=False)
    y_step: float = field(init=False)
    y_min: float = field(init=False)
    y_max: float = field(init=False)

    def __post_init__(self):
        object.__setattr__(self, "y_start", float(self.y[0]))
        object.__setattr__(self, "y_step", float((self.y[-1] - self.y[0]) / (len(self.y) - 1)))
        object.__setattr__(self, "y_min", float(self.y[0]))
        object.__setattr__(self, "y_max", float(self.y[-1]))

    # --- named views (primary patch) -------------------------------------------------------------
    def _f(self, side, fld, patch=0):
        return self.data[:, side, patch, fld]

    @property
    def rolling_radius_left(self):
        return self._f(0, RADIUS)

    @property
    def rolling_radius_right(self):
        return self._f(1, RADIUS)

    @property
    def delta_r(self):
        """Rolling-radius difference left minus right [m]."""
        return self._f(0, RADIUS) - self._f(1, RADIUS)

    @property
    def contact_angle_left(self):
        return self._f(0, ANGLE)

    @property
    def contact_angle_right(self):
        return self._f(1, ANGLE)

    @property
    def wheel_y_left(self):
        """Contact point on the left wheel profile, wheel-frame y_w [m]."""
        return self._f(0, WHEEL_Y)

    @property
    def wheel_y_right(self):
        return self._f(1, WHEEL_Y)

    @property
    def wheel_s_left(self):
        """Contact point on the left wheel profile as arc length [m]."""
        return self._f(0, WHEEL_S)

    @property
    def wheel_s_right(self):
        return self._f(1, WHEEL_S)

    @property
    def rail_y_left(self):
        """Contact point on the left rail profile, rail-frame y_r [m]."""
        return self._f(0, RAIL_Y)

    @property
    def rail_y_right(self):
        return self._f(1, RAIL_Y)

    @property
    def contact_y_left(self):
        """Lateral contact position relative to the axle centre, track axes [m]."""
        return self._f(0, POS_Y)

    @property
    def contact_y_right(self):
        return self._f(1, POS_Y)

    @property
    def contact_z_left(self):
        return self._f(0, POS_Z)

    @property
    def contact_z_right(self):
        return self._f(1, POS_Z)

    @property
    def contact_x_left(self):
        """Longitudinal contact position at the table's yaw (first order) [m]."""
        return self._f(0, X_PER_YAW) * self.yaw

    @property
    def contact_x_right(self):
        return self._f(1, X_PER_YAW) * self.yaw

    @property
    def second_gap_left(self):
        """Separation of the second candidate on the left wheel [m] (NO_CONTACT_GAP: none)."""
        return self._f(0, GAP, 1)

    @property
    def second_gap_right(self):
        return self._f(1, GAP, 1)

    # --- use ----------------------------------------------------------------------------------------
    def lookup(self, y: float):
        """Interpolated (patches (2, 2, NFIELD), rigid (2,) = (roll, elevation)) at shift y [m].

        y is clamped to [y_min, y_max] like the kernel; a non-finite y raises ValueError.
        """
        y = float(y)
        if not np.isfinite(y):
            raise ValueError(f"y: expected a finite lateral shift [m], got {y}")
        out_p = np.empty((2, 2, NFIELD))
        out_r = np.empty(2)
        _kernels.lookup_contact(self.y_start, self.y_step, self.roll, self.elevation, self.data,
                                y, out_p, out_r)
        return out_p, out_r

    def equivalent_conicity(self, amplitude):
        """Equivalent conicity tan(gamma_e) [-] at the amplitudes [m] (EN 15302 integration method)
        from this table's Δr(y) (its roll convention, ``roll_mode``), e and r0."""
        from .conicity import equivalent_conicity

        return equivalent_conicity(self.y, self.delta_r, amplitude, self.e, self.r0)


CURVATURE_QUADRATURE_INTERVALS = 256  # Simpson intervals across the window (≥ 10 per node at L = 16 mm)


def smoothed_curvature(profile, s, half_length) -> np.ndarray:
    """Lateral curvature [1/m] of ``profile`` weighted over the arc s ± L with the line load of a Hertz patch
    of lateral semi-axis L, convex positive.

    κ̄(s) = ∫ w(u) κ(s + u) du, w(u) = 3(1 - u²/L²)/(4L) on |u| ≤ L: the normal load per unit width of a
    Hertz ellipse (∫ p dx ∝ 1 - y²/b², Johnson 1985 §4.2) normalised to 1, so κ̄ is the curvature the
    load sees. With κ = -dθ/ds (θ = ``profile.angle_at``, no second derivative) and w(±L) = 0 this is
    κ̄ = -(3/(2L³))∫ u·θ(s + u) du, integrated by Simpson's rule (exact for a circle and a parabola in θ).
    The weight's spectrum falls as 1/(kL)², a box mean's only as 1/(kL): a node-scale ripple of wavenumber k
    is divided by ≈ (kL)²/3. The window is cut at the profile's ends (θ held there); L = 0 gives the
    pointwise curvature.

    Parameters
    ----------
    profile : railwear.profiles.Profile
    s : array_like
        Arc lengths [m].
    half_length : float or array_like
        L ≥ 0 [m] (broadcast against s).
    """
    s = np.asarray(s, dtype=float)
    half = np.broadcast_to(np.asarray(half_length, dtype=float), s.shape)
    if not np.all(np.isfinite(half)) or np.any(half < 0.0):
        raise ValueError("half_length: expected finite lengths ≥ 0 [m]")
    point = profile.curvature_at(s)
    ok = half > 0.0
    if not np.any(ok):
        return point
    n = CURVATURE_QUADRATURE_INTERVALS
    x = np.linspace(-1.0, 1.0, n + 1)  # u = x·L
    simpson = np.ones(n + 1)
    simpson[1:-1:2], simpson[2:-1:2] = 4.0, 2.0
    simpson *= (2.0 / n) / 3.0
    lh = half[ok]
    q = np.clip(s[ok][:, None] + lh[:, None] * x[None, :], 0.0, profile.length)
    theta = profile.angle_at(q.ravel()).reshape(q.shape)
    theta = np.unwrap(theta, axis=1)  # the window turns by less than π
    # -(3/(2L³))∫ u θ du with u = xL: -(3/(2L))∫ x θ dx
    out = point.copy()
    out[ok] = -(1.5 / lh) * ((x * simpson)[None, :] * theta).sum(axis=1)
    return out


def _patch_semi_axis(load, a_const, b_const, youngs_modulus, poisson_ratio) -> np.ndarray:
    """Lateral Hertz semi-axis b [m] (along y, the direction of B) of each row under ``load`` [N]."""
    from railwear.contact import hertz

    out = np.empty(b_const.shape)
    for i, (a_, b_) in enumerate(zip(a_const.ravel(), b_const.ravel())):
        out.flat[i] = hertz(load, float(a_), float(b_), youngs_modulus, poisson_ratio).b
    return out


def _hertz_b(wheel, s, kap_w, kap_r, a_const, curvature_length, patch_load, youngs_modulus, poisson_ratio):
    """(B, wheel curvature used for it, half-length used) of one side and patch, see the module docstring."""
    if patch_load is None:
        if curvature_length <= 0.0:
            return 0.5 * (kap_w + kap_r), kap_w, np.zeros_like(s)
        kap = smoothed_curvature(wheel, s, curvature_length)
        return 0.5 * (kap + kap_r), kap, np.full_like(s, curvature_length)
    b_const = np.maximum(0.5 * (kap_w + kap_r), CURV_B_MIN)
    kap = kap_w
    half = np.zeros_like(s)
    for _ in range(PATCH_ITERATIONS):
        half = _patch_semi_axis(patch_load, a_const, b_const, youngs_modulus, poisson_ratio)
        if curvature_length > 0.0:  # the cap: a conformal (B → 0) patch would average over the whole tread
            half = np.minimum(half, curvature_length)
        kap = smoothed_curvature(wheel, s, half)
        new = np.maximum(0.5 * (kap + kap_r), CURV_B_MIN)
        done = np.max(np.abs(new - b_const) / b_const) <= PATCH_RTOL
        b_const = new
        if done:
            break
    return 0.5 * (kap + kap_r), kap, half


def _grid(y) -> np.ndarray:
    if y is None:
        return np.linspace(-DEFAULT_Y_HALF_RANGE, DEFAULT_Y_HALF_RANGE, DEFAULT_NY)
    y = np.asarray(y, dtype=float)
    if y.ndim != 1 or y.size < 3 or not np.all(np.isfinite(y)):
        raise ValueError("y: expected a 1-D array of at least 3 finite lateral shifts [m]")
    d = np.diff(y)
    if np.any(d <= 0) or np.ptp(d) > UNIFORM_RTOL * max(abs(d.mean()), 1e-300) + 1e-15:
        raise ValueError("y: expected a uniform, increasing grid (the packed table is y_start + k*y_step)")
    if np.max(np.abs(y)) > MAX_SHIFT:
        raise ValueError(f"y: lateral shifts beyond ±{MAX_SHIFT} m are outside any flange clearance, got {np.max(np.abs(y))}")
    return np.ascontiguousarray(y)


def contact_table(wheelset: WheelsetGeometry, track: Track, y=None, yaw: float | None = None, *,
                  roll_mode: str = "axle", wheel_step: float = WHEEL_SAMPLE_STEP,
                  rail_step: float = RAIL_TABLE_STEP, curvature_length: float = 0.0,
                  patch_load: float | None = None, youngs_modulus: float = 2.1e11,
                  poisson_ratio: float = 0.3, exact_yaw: bool = False) -> ContactTable:
    """Precompute the rigid contact geometry of a wheelset on a track.

    Parameters
    ----------
    wheelset : WheelsetGeometry
    track : Track
    y : array_like, optional
        Uniform increasing grid of lateral shifts [m]; default 201 points over ±12 mm.
    yaw : float, optional
        Yaw angle psi [rad] (first order: only the longitudinal contact positions depend on it).
    roll_mode : {"axle", "none", "rail"}
        "axle": roll about the axle centre so that both wheels touch (rigid-body kinematics, default);
        "none": no roll, each wheel touches at its own height; "rail": roll about a point at rail
        level (r0 below the axle centre), the axle centre following; y is then the shift of that point.
        The EN 15302 reference Δr neglects the roll-induced lateral shift of the contact points, as
        "none" and "rail" do ("none" reproduces the standard's tables best).
    wheel_step : float
        Arc-length spacing [m] of the wheel points of the search (default 0.05 mm).
    rail_step : float
        Spacing [m] of the rail height table of the search (default 0.02 mm).
    curvature_length : float
        Half-width L [m] over which the wheel's lateral curvature is averaged for Hertz B (0 = pointwise,
        the default; module docstring).
    patch_load : float, optional
        Wheel load N [N]: the half-width is the lateral Hertz semi-axis b of each row under N (found
        iteratively, B ↔ b); ``curvature_length`` > 0 then caps the half-width (a conformal contact, B → 0
        over the window, has b → ∞: measured on a worn S1002, b = 16.5 mm with B clamped on 151 of 241 rows).
    youngs_modulus, poisson_ratio : float
        E [Pa], ν [-] of both bodies, for the semi-axis under ``patch_load``.
    exact_yaw : bool
        False (default): the yaw enters to first order only (X_PER_YAW, module docstring). True (issue 9
        item 5): the geometry of the wheelset yawed by ``yaw``, by the search on the wheels' outlines seen
        along the track (railwear.geometry.search.silhouette; exact for a rail constant along the track):
        positions POS_Y/POS_Z of the outline point, contact angle asin(sin δ_w / cos ψ) + σφ, X_PER_YAW =
        the exact longitudinal position / ψ (its secant, even in ψ), GAP, roll and elevation of the
        yawed search. CURV_A, CURV_B are the yaw-free formulas at the yawed contact point (their change
        with ψ is O(ψ²) relative). Used per yaw node by railwear.geometry.yaw_table.

    Returns
    -------
    ContactTable
    """
    if not isinstance(wheelset, WheelsetGeometry):
        raise ValueError(f"wheelset: expected a WheelsetGeometry, got {type(wheelset).__name__}")
    if not isinstance(track, Track):
        raise ValueError(f"track: expected a Track, got {type(track).__name__}")
    if roll_mode not in ROLL_MODES:
        raise ValueError(f"roll_mode: expected one of {tuple(ROLL_MODES)}, got {roll_mode!r}")
    if not (np.isfinite(curvature_length) and curvature_length >= 0.0):
        raise ValueError(f"curvature_length: expected a finite half-width ≥ 0 [m], got {curvature_length!r}")
    if patch_load is not None and not (np.isfinite(patch_load) and patch_load > 0.0):
        raise ValueError(f"patch_load: expected a positive wheel load [N] or None, got {patch_load!r}")
    yaw = 0.0 if yaw is None else float(yaw)
    if not (np.isfinite(yaw) and abs(yaw) < MAX_YAW):
        raise ValueError(f"yaw: expected a small angle in radians (|yaw| < {MAX_YAW:g}), got {yaw}")
    grid = _grid(y)
    exact = bool(exact_yaw) and yaw != 0.0
    raw = search(wheelset, track, np.concatenate([grid, [0.0]]), roll_mode, wheel_step=wheel_step,
                 rail_step=rail_step, yaw=yaw if exact else 0.0)
    ny = grid.size
    data = np.empty((ny, 2, 2, NFIELD))
    clamped = np.zeros((ny, 2, 2), dtype=bool)
    kappa = np.empty((3, ny, 2, 2))  # wheel lateral, rail lateral, wheel rolling [1/m]
    semi = np.zeros((ny, 2, 2))  # half-width of the wheel-curvature average [m] (0 = pointwise)
    th = track.rail_angle
    cth, sth = np.cos(th), np.sin(th)
    phi = raw.roll[:ny]
    cphi, sphi = np.cos(phi), np.sin(phi)
    # roll about a pivot below the axle centre ("rail" mode) moves the axle centre itself
    pivot = 0.5 * (wheelset.radius(0) + wheelset.radius(1)) if roll_mode == "rail" else 0.0
    axle_dy = -pivot * sphi
    axle_dz = pivot * (cphi - 1.0)
    pos_y0 = np.empty(2)
    for side in (0, 1):
        sig = SIDE_SIGN[side]
        wheel = wheelset.wheel(side)
        rail = track.rail(side)
        e_r = track.rail_offset(side)
        r_nom = wheelset.radius(side)
        for patch in (0, 1):
            s = raw.wheel_s[:ny, side, patch]
            has = np.isfinite(s)
            s = np.where(has, s, raw.wheel_s[:ny, side, 0])
            yw = wheel.y_at(s)
            zw = wheel.z_at(s)
            t = wheel.tangent(s)
            delta_w = np.arctan2(-t[:, 1], t[:, 0])
            r = r_nom + zw
            yy = sig * (wheelset.b0 + yw)
            zz = -r
            if exact:  # issue 9 item 5: the yawed wheel's outline point (search.silhouette)
                yy, zz, x_yaw, _ = silhouette(wheelset, side, s, yaw)
            pos_y = yy * cphi - zz * sphi
            pos_z = yy * sphi + zz * cphi
            # rail contact point: the same track point, back into the uninclined rail frame
            u = sig * (pos_y + grid + axle_dy)
            zt = pos_z + raw.side_height[:ny, side] + axle_dz
            y_rot = u - e_r
            y_r = np.clip(y_rot * cth + zt * sth, rail.y_min, rail.y_max)
            kap_w = wheel.curvature_at(s)
            kap_r = rail.curvature(y_r)
            a_const = 0.5 * np.cos(delta_w) / r
            b_const, kap_w, half = _hertz_b(wheel, s, kap_w, kap_r, a_const, curvature_length, patch_load,
                                            youngs_modulus, poisson_ratio)
            semi[:, side, patch] = half
            kappa[0, :, side, patch] = kap_w
            kappa[1, :, side, patch] = kap_r
            kappa[2, :, side, patch] = 2.0 * a_const
            low = b_const < CURV_B_MIN
            clamped[:, side, patch] = low & has
            b_const = np.where(low, CURV_B_MIN, b_const)
            delta = delta_w + sig * phi
            if exact:  # the outline's normal: σ sin δ = cos δ_w sin θ sin ψ + σ sin δ_w cos ψ = σ sin δ_w / cos ψ
                delta = np.arcsin(np.clip(np.sin(delta_w) / np.cos(yaw), -1.0, 1.0)) + sig * phi
            if patch == 0:
                gap = np.zeros(ny)
            else:
                gap = np.where(has, raw.gap_vertical[:ny, side, 1] * np.cos(delta), NO_CONTACT_GAP)
            d = data[:, side, patch]
            d[:, GAP] = gap
            d[:, WHEEL_Y] = yw
            d[:, WHEEL_S] = s
            d[:, RAIL_Y] = y_r
            d[:, POS_Y] = pos_y
            d[:, POS_Z] = pos_z
            d[:, RADIUS] = r
            d[:, ANGLE] = delta
            d[:, CURV_A] = a_const
            d[:, CURV_B] = b_const
            d[:, X_PER_YAW] = x_yaw / yaw if exact else -pos_y + sig * r * np.tan(delta_w)
        # contact position at y = 0 (for e)
        s0 = raw.wheel_s[ny, side, 0]
        pos_y0[side] = sig * (wheelset.b0 + float(wheel.y_at(s0)))
    if not np.all(np.isfinite(data)):
        raise RuntimeError("contact_table: non-finite contact fields (degenerate profile geometry)")
    elevation = raw.height[:ny] + axle_dz - raw.height[ny]
    return ContactTable(y=grid.copy(), roll=np.ascontiguousarray(phi.copy()),
                        elevation=np.ascontiguousarray(elevation), data=np.ascontiguousarray(data),
                        b_clamped=clamped, roll_mode=roll_mode, yaw=yaw, e=float(pos_y0[0] - pos_y0[1]),
                        r0=float(wheelset.r0), wheel_curvature=kappa[0], rail_curvature=kappa[1],
                        wheel_rolling_curvature=kappa[2], curvature_half_width=semi)


_FORK_JOB: dict = {}  # the parallel build's arguments, inherited by the forked workers (never pickled)
# A process that has never run the search loads its compiled kernels from Numba's disk cache on the first call:
# ≈ 0.6 CPU s, paid by every forked block of the first parallel table (docs/performance.md). The first parallel
# build therefore runs WARM_ROWS rows here first (thrown away; the table is the same bit for bit).
WARM_ROWS = 3
_SEARCH_LOADED: list = []  # non-empty once this process has run the search


def _table_block(block: np.ndarray) -> ContactTable:
    job = _FORK_JOB
    return contact_table(job["wheelset"], job["track"], block, **job["options"])


def contact_table_parallel(wheelset: WheelsetGeometry, track: Track, y=None, *, workers: int = 2,
                           **options) -> ContactTable:
    """:func:`contact_table` built by ``workers`` forked processes, each over a contiguous block of the grid
    (issue 13: the wear driver builds its tables while the load-case workers wait).

    Every row of the table is a function of its own lateral shift only (the contact search per shift,
    the Hertz constants per row, the elevation relative to the shift 0 that every block adds to its own
    search), so the blocks joined are the serial table bit for bit (tests/geometry/test_table_parallel.py).
    Built serially instead (the same result): ``workers`` < 2, a grid of fewer than 3 points per block,
    no ``fork`` start method, inside a daemonic worker (it may not fork), or ``patch_load`` given (its
    semi-axis iteration stops on the largest change over ALL rows, so a block would stop at another
    iteration: an exact block split does not exist for it).
    """
    import multiprocessing as mp

    grid = _grid(y)
    blocks = np.array_split(grid, max(1, int(workers)))
    serial = (int(workers) < 2 or min(b.size for b in blocks) < 3 or options.get("patch_load") is not None
              or "fork" not in mp.get_all_start_methods() or mp.current_process().daemon)
    if serial:
        return contact_table(wheelset, track, grid, **options)
    if not _SEARCH_LOADED:  # the blocks' processes inherit the search kernels loaded here, instead of each
        contact_table(wheelset, track, grid[:WARM_ROWS], **options)  # loading them from the disk cache
        _SEARCH_LOADED.append(True)
    _FORK_JOB.update(wheelset=wheelset, track=track, options=options)
    try:
        with mp.get_context("fork").Pool(len(blocks)) as pool:
            parts = pool.map(_table_block, blocks)
    finally:
        _FORK_JOB.clear()
    return _join_blocks(parts)


def _join_blocks(parts: list[ContactTable]) -> ContactTable:
    """The tables of consecutive grid blocks as one table: per-row arrays joined along the grid, the
    other fields (roll mode, yaw, e, r0: the same in every block) from the first."""
    import dataclasses

    ny = [p.y.size for p in parts]
    joined = {}
    for f in dataclasses.fields(ContactTable):
        if not f.init:  # derived from the joined grid (y_start, y_step, ...)
            continue
        values = [getattr(p, f.name) for p in parts]
        v0 = values[0]
        if isinstance(v0, np.ndarray) and v0.ndim >= 1 and all(v.shape[0] == n for v, n in zip(values, ny)):
            joined[f.name] = np.ascontiguousarray(np.concatenate(values, axis=0))
        else:
            joined[f.name] = v0
    return ContactTable(**joined)
