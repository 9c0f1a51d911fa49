"""Scalar building blocks of the Hamilton-Jacobi schemes (Numba, inlined into the kernels).

Sources: WENO5 derivatives of Jiang & Peng (2000), SIAM J. Sci. Comput. 21, 2126, in the form of
Osher & Fedkiw, *Level Set Methods and Dynamic Implicit Surfaces* (2003), sec. 3.4; Godunov's flux
for H(p) = F·sqrt(c² + p²) (convex for F > 0, concave for F < 0) as the exact min/max of H over the
interval spanned by the one-sided slopes (Osher & Shu 1991); Rouy & Tourin (1992) in 2D.
"""

from __future__ import annotations

import numba

# Scheme codes shared by the kernels and the public wrappers.
LAX_FRIEDRICHS = 0
GODUNOV = 1
WENO5 = 2
SCHEME_CODES = {"lax_friedrichs": LAX_FRIEDRICHS, "godunov": GODUNOV, "weno5": WENO5}

# WENO5 linear weights and smoothness-indicator regularisation, Jiang & Peng (2000) eq. 2.9;
# the epsilon is scaled by the largest squared difference of the stencil (Osher & Fedkiw, eq. 3.34).
_W1 = 0.1
_W2 = 0.6
_W3 = 0.3
_EPS_REL = 1e-6
_EPS_ABS = 1e-40  # floor for flat data; keeps Π(s_k+ε)² > 0 in float64 (1e-160)
# The same linear weights divided by _W1 (weno5_pair_split: only their ratios enter the combination).
_R2 = _W2 / _W1
_R3 = _W3 / _W1


@numba.njit(cache=True, inline="always", fastmath=True, error_model="numpy")
def _weno5_stencils(v1, v2, v3, v4, v5):
    """The three third-order candidates of stencils (v1, v2, v3), (v2, v3, v4), (v3, v4, v5)."""
    p1 = v1 / 3.0 - 7.0 * v2 / 6.0 + 11.0 * v3 / 6.0
    p2 = -v2 / 6.0 + 5.0 * v3 / 6.0 + v4 / 3.0
    p3 = v3 / 3.0 + 5.0 * v4 / 6.0 - v5 / 6.0
    return p1, p2, p3


@numba.njit(cache=True, inline="always", fastmath=True, error_model="numpy")
def _weno5_indicators(v1, v2, v3, v4, v5):
    """(s_k + ε)², k = 1..3: squared regularised smoothness indicators of the three stencils."""
    a = v1 - 2.0 * v2 + v3
    b = v1 - 4.0 * v2 + 3.0 * v3
    s1 = 13.0 / 12.0 * a * a + 0.25 * b * b
    a = v2 - 2.0 * v3 + v4
    b = v2 - v4
    s2 = 13.0 / 12.0 * a * a + 0.25 * b * b
    a = v3 - 2.0 * v4 + v5
    b = 3.0 * v3 - 4.0 * v4 + v5
    s3 = 13.0 / 12.0 * a * a + 0.25 * b * b
    m = max(v1 * v1, v2 * v2, v3 * v3, v4 * v4, v5 * v5)
    eps = _EPS_REL * m + _EPS_ABS
    q1 = (s1 + eps) * (s1 + eps)
    q2 = (s2 + eps) * (s2 + eps)
    q3 = (s3 + eps) * (s3 + eps)
    return q1, q2, q3


@numba.njit(cache=True, inline="always", fastmath=True, error_model="numpy")
def _weno5_combine(p1, p2, p3, q1, q2, q3):
    """Σ α_k p_k / Σ α_k with α_k = w_k/q_k, multiplied through by q1·q2·q3 so that one division remains."""
    a1 = _W1 * q2 * q3
    a2 = _W2 * q1 * q3
    a3 = _W3 * q1 * q2
    return (a1 * p1 + a2 * p2 + a3 * p3) / (a1 + a2 + a3)


@numba.njit(cache=True, inline="always", fastmath=True, error_model="numpy")
def weno5(v1, v2, v3, v4, v5):
    """Fifth-order WENO combination of five consecutive one-sided differences (v3 is the central one)."""
    p1, p2, p3 = _weno5_stencils(v1, v2, v3, v4, v5)
    q1, q2, q3 = _weno5_indicators(v1, v2, v3, v4, v5)
    return _weno5_combine(p1, p2, p3, q1, q2, q3)


@numba.njit(cache=True, inline="always", fastmath=True, error_model="numpy")
def weno5_pair(v1, v2, v3, v4, v5):
    """Both WENO5 combinations of one 5-difference window: (weno5(v1..v5), weno5(v5..v1)).

    Reversing the window swaps the smoothness indicators s1 ↔ s3 and keeps s2 and ε, so they are shared.
    """
    q1, q2, q3 = _weno5_indicators(v1, v2, v3, v4, v5)
    p1, p2, p3 = _weno5_stencils(v1, v2, v3, v4, v5)
    fwd = _weno5_combine(p1, p2, p3, q1, q2, q3)
    r1, r2, r3 = _weno5_stencils(v5, v4, v3, v2, v1)
    rev = _weno5_combine(r1, r2, r3, q3, q2, q1)
    return fwd, rev


@numba.njit(cache=True, inline="always", fastmath=True, error_model="numpy")
def weno5_pair_split(v1, v2, v3, v4, v5):
    """weno5_pair in fewer operations: (weno5(v1..v5), weno5(v5..v1)), equal in exact arithmetic.

    The split form of Jiang & Peng (2000) (Osher & Fedkiw 2003, sec. 3.4): the candidate p2 of the
    middle stencil plus Σ_k ω_k (p_k - p2), where p1 - p2 = -Δ³_0/3 and p3 - p2 = -Δ³_1/6 are third
    differences of the window, so one stencil per direction remains instead of three. With
    e_k = v_{k+2} - v_{k+1} (k = 0..3) and t_k = e_{k+1} - e_k: p2 = v3 + e1/6 + e2/3, Δ³_0 = t1 - t0,
    Δ³_1 = t2 - t1, and the indicators s_k of weno5_pair are 13/12·t² + 1/4·b² with the same b. The
    weights are those of weno5_pair multiplied through by q1·q2·q3/_W1 (ratios 1 : _R2 : _R3); ε uses
    max|v|², which equals max v² exactly (rounding a square is monotone). Results differ from
    weno5_pair by round-off only (tests/evolution/test_flux.py). The reversed window mirrors e and t.
    """
    e0 = v2 - v1
    e1 = v3 - v2
    e2 = v4 - v3
    e3 = v5 - v4
    t0 = e1 - e0
    t1 = e2 - e1
    t2 = e3 - e2
    b = 3.0 * e1 - e0  # v1 - 4 v2 + 3 v3
    s1 = 13.0 / 12.0 * t0 * t0 + 0.25 * b * b
    b = e1 + e2  # v4 - v2
    s2 = 13.0 / 12.0 * t1 * t1 + 0.25 * b * b
    b = e3 - 3.0 * e2  # 3 v3 - 4 v4 + v5
    s3 = 13.0 / 12.0 * t2 * t2 + 0.25 * b * b
    a = max(abs(v1), abs(v2), abs(v3), abs(v4), abs(v5))
    eps = _EPS_REL * (a * a) + _EPS_ABS
    q1 = (s1 + eps) * (s1 + eps)
    q2 = (s2 + eps) * (s2 + eps)
    q3 = (s3 + eps) * (s3 + eps)
    p12 = q1 * q2
    p23 = q2 * q3
    a2 = _R2 * (q1 * q3)  # the middle weight, the same in both directions
    g0 = t1 - t0
    g1 = t2 - t1
    fwd = (v3 + e1 / 6.0 + e2 / 3.0) - (p23 * g0 / 3.0 + _R3 * p12 * g1 / 6.0) / (p23 + a2 + _R3 * p12)
    rev = (v3 - e1 / 3.0 - e2 / 6.0) + (p12 * g1 / 3.0 + _R3 * p23 * g0 / 6.0) / (p12 + a2 + _R3 * p23)
    return fwd, rev


@numba.njit(cache=True, inline="always", fastmath=True, error_model="numpy")
def godunov_slope_1d(speed, pm, pp):
    """|p| at which Godunov's flux of H = F·φ(|p|) (φ even, increasing in |p|) is attained.

    pm, pp: backward and forward slopes. For F ≥ 0, H is convex with its minimum at p = 0: the flux is
    min H on [pm, pp] when pm ≤ pp and max H on [pp, pm] otherwise; both cases reduce to
    |p| = max(pm, -pp, 0) (Rouy & Tourin 1992). Mirrored for F < 0: |p| = max(-pm, pp, 0).
    """
    sgn = 1.0 if speed >= 0.0 else -1.0
    return max(sgn * pm, -sgn * pp, 0.0)


@numba.njit(cache=True, inline="always", fastmath=True, error_model="numpy")
def godunov_sq_2d(speed, pxm, pxp, pym, pyp):
    """Squared |∇φ| of the Rouy-Tourin / Osher-Sethian upwind Hamiltonian for H = F|∇φ|."""
    if speed >= 0.0:
        a = max(pxm, 0.0)
        b = min(pxp, 0.0)
        c = max(pym, 0.0)
        d = min(pyp, 0.0)
    else:
        a = min(pxm, 0.0)
        b = max(pxp, 0.0)
        c = min(pym, 0.0)
        d = max(pyp, 0.0)
    return max(a * a, b * b) + max(c * c, d * d)
