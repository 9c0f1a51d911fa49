"""The wheel surface r(s, τ) in the wheelset's force kernel (private; issue 11, docs/roundness.md).

Called by ``railwear.dynamics._kernels.wheelset_force_kernel`` when it is given the optional ``surface``
tuple (``railwear.dynamics.surface_system.surface_buffers``):

    surface = (dev, dep_energy, dep_wear, line_tmp)
    dev        (2, n_s, n_τ) radius deviation Δr(s_i, τ_j) of the left/right wheel [m] (larger radius
               positive, ``WheelSurface.radius_deviation()``), on the kernel's arc-length nodes s_i and the
               periodic grid τ_j = 2πj/n_τ; C-contiguous
    dep_energy (2, n_s, n_τ) in/out, patch energy booked per (s, τ) cell [J]
    dep_wear   (2, n_s, n_τ) in/out, wear volume per unit circumference booked per cell [m³]
    line_tmp   (n_s,) scratch

τ at the contact (docs/conventions.md, "Wheel surface"): τ_c = θ + x_c/r, θ the spin angle of the body
about its axle (from the rotation of the Exudyn node, 0 at the reference orientation, growing with forward
rolling), x_c the contact point's longitudinal position ahead of the axle centre and r its distance below
it (the material point at τ reaches the contact when θ = τ − x_c/r).

The deviation moves the wheel's surface at the contact radially outward by Δr: along d = −(body z axis) it
enters the penetration as Δr·(−d·n) and the contact point's position (so the rolling radius, and through
it the creepage ξ) as rc + Δr·d; its passage at the spin rate Ω adds Ω·∂Δr/∂τ·(−d·n) to the penetration rate.
Interpolation: linear in s (between the two nodes around s_c), periodic cubic convolution in τ (Keys 1981,
a = −1/2: C¹, third order; exact for constants, so an axisymmetric deviation gives the same value at every τ).
"""

from __future__ import annotations

import math

import numba

from ._deposit import deposit_line_energy, interval_of

TWO_PI = 2.0 * math.pi
KEYS_A = -0.5  # Keys' cubic convolution parameter (the third-order choice; Keys 1981, IEEE TASSP 29:1153)

# fields of the `sw` scratch (8 floats) filled by `surface_at_contact`
SW_DR = 0  # Δr at the contact [m]
SW_DR_TAU = 1  # ∂Δr/∂τ [m/rad]
SW_NPEN = 2  # −d·n: penetration per unit radial displacement [-]
SW_DY = 3  # d in local track axes (y, z components; the x component is second order)
SW_DZ = 4
SW_TAU = 5  # τ at the contact [rad], in [0, 2π)
NSW = 8


@numba.njit(cache=True)
def spin_angle(A, ca, sa, cb, sb, yaw, roll):
    """Spin angle θ [rad] of the body about its axle: A_loc = Rz(ψ)·Rx(φ)·Ry(θ) with A_loc the body
    rotation in local track axes (R = Rz(α)·Ry(−β), cosines/sines ca, sa, cb, sb), ψ = yaw, φ = roll.
    θ = atan2(−e_x·z', e_x·x') with e_x the body x axis and x' = Rz(ψ)Rx(φ)e_x, z' = Rz(ψ)Rx(φ)e_z."""
    g0 = A[0, 0]
    g1 = A[1, 0]
    g2 = A[2, 0]
    e0 = ca * cb * g0 + sa * cb * g1 + sb * g2
    e1 = -sa * g0 + ca * g1
    e2 = -ca * sb * g0 - sa * sb * g1 + cb * g2
    cy = math.cos(yaw)
    sy = math.sin(yaw)
    cr = math.cos(roll)
    sr = math.sin(roll)
    along = e0 * cy + e1 * sy
    up = e0 * sy * sr - e1 * cy * sr + e2 * cr
    return math.atan2(-up, along)


@numba.njit(cache=True)
def _keys(x):
    """Keys' cubic convolution kernel and its derivative at x."""
    ax = abs(x)
    a = KEYS_A
    if ax < 1.0:
        w = ((a + 2.0) * ax - (a + 3.0)) * ax * ax + 1.0
        dw = (3.0 * (a + 2.0) * ax - 2.0 * (a + 3.0)) * ax
    elif ax < 2.0:
        w = ((a * ax - 5.0 * a) * ax + 8.0 * a) * ax - 4.0 * a
        dw = (3.0 * a * ax - 10.0 * a) * ax + 8.0 * a
    else:
        return 0.0, 0.0
    if x < 0.0:
        dw = -dw
    return w, dw


@numba.njit(cache=True)
def _row_at(row, tau):
    """Periodic cubic convolution of row (n_τ,) at τ: value and ∂/∂τ."""
    nt = row.shape[0]
    dtau = TWO_PI / nt
    u = tau / dtau
    k = int(math.floor(u))
    v = 0.0
    dv = 0.0
    for m in range(k - 1, k + 3):
        w, dw = _keys(u - m)
        val = row[m % nt]
        v += w * val
        dv += dw * val
    return v, dv / dtau


@numba.njit(cache=True)
def surface_at_contact(dev, side, s_nodes, s_c, sigma, angle, spin, x_c, r_c, roll, sw):
    """Fill sw (NSW,) with Δr, ∂Δr/∂τ, −d·n, d and τ at the contact of one patch.

    dev (2, n_s, n_τ) [m]; side 0 left / 1 right; s_nodes (n_s,) increasing [m]; s_c contact arc length [m];
    sigma side sign; angle the contact angle δ [rad] (normal n = (0, −σ sin δ, cos δ) in local track axes);
    spin θ [rad]; x_c, r_c the contact point's position ahead of and below the axle centre [m]; roll φ [rad].
    """
    tau = (spin + x_c / r_c) % TWO_PI
    n = s_nodes.shape[0]
    if s_c <= s_nodes[0]:
        i = 0
        w = 0.0
    elif s_c >= s_nodes[n - 1]:
        i = n - 2
        w = 1.0
    else:
        i = interval_of(s_nodes, s_c, -1)  # the interval holding s_c (binary search)
        w = (s_c - s_nodes[i]) / (s_nodes[i + 1] - s_nodes[i])
    v0, d0 = _row_at(dev[side, i], tau)
    v1, d1 = _row_at(dev[side, i + 1], tau)
    dr = (1.0 - w) * v0 + w * v1
    dr_tau = (1.0 - w) * d0 + w * d1
    # outward radial direction d = −(body z axis) ≈ (0, sin φ, −cos φ) in local track axes
    dy = math.sin(roll)
    dz = -math.cos(roll)
    ny = -sigma * math.sin(angle)
    nz = math.cos(angle)
    sw[SW_DR] = dr
    sw[SW_DR_TAU] = dr_tau
    sw[SW_NPEN] = -(dy * ny + dz * nz)
    sw[SW_DY] = dy
    sw[SW_DZ] = dz
    sw[SW_TAU] = tau


@numba.njit(cache=True)
def _hat_integral(x, j):
    """∫_{−∞}^{x} hat_j, hat_j the unit hat function on the integer node j."""
    if x <= j - 1.0:
        return 0.0
    if x <= j:
        d = x - (j - 1.0)
        return 0.5 * d * d
    if x <= j + 1.0:
        d = j + 1.0 - x
        return 1.0 - 0.5 * d * d
    return 1.0


@numba.njit(cache=True)
def booked_node_range(s_nodes, s_lo, s_hi):
    """Index range (i_lo, i_hi) holding every node that ``deposit_line_energy`` books strips inside
    [s_lo, s_hi] onto: i_lo the last node at or below s_lo (0 below the first node), i_hi the first node at
    or above s_hi (n − 1 beyond the last; non-decreasing nodes). A strip [lo, hi] inside books the nodes
    of its intervals, from the one containing lo to the first node at or above hi, and the end nodes only
    when it reaches beyond them."""
    n = s_nodes.shape[0]
    i_lo = interval_of(s_nodes, s_lo, -1) if s_lo > s_nodes[0] else 0
    i_hi = n - 1
    if s_hi < s_nodes[n - 1]:
        i0 = 0
        while i_hi - i0 > 1:
            mid = (i0 + i_hi) // 2
            if s_nodes[mid] >= s_hi:
                i_hi = mid
            else:
                i0 = mid
    return i_lo, i_hi


@numba.njit(cache=True)
def deposit_surface(s_nodes, s_c, sigma, b, nyc, strip_power, power, dt, tau_c, half_tau, line_tmp, dep):
    """Book one patch's strip energies onto the (s, τ) cells of one wheel: the line deposit of
    ``deposit_line_energy`` (the same call as the kernel's line deposit, into ``line_tmp``) times the
    τ weights of a uniform distribution over the patch length τ_c ± half_tau (= a/r) integrated against the
    periodic hat functions of the τ nodes (weights ≥ 0, Σ = 1: Σ_τ dep = the line deposit to round-off).

    dep (n_s, n_τ) in/out [J] (or [m³] for the wear volume). The τ columns take only the nodes the line
    deposit can have booked (:func:`booked_node_range`; the others hold zeros and added nothing): the
    same sums as a scan over all n_s nodes per column, ≈ 100 instead of 1,496 nodes (issue 13)."""
    n = s_nodes.shape[0]
    for i in range(n):
        line_tmp[i] = 0.0
    deposit_line_energy(s_nodes, s_c, sigma, b, nyc, strip_power, power, dt, line_tmp)
    dy = 2.0 * b / nyc
    i_lo, i_hi = booked_node_range(s_nodes, s_c - b - dy, s_c + b + dy)
    nt = dep.shape[1]
    dtau = TWO_PI / nt
    u = (tau_c - half_tau) / dtau
    v = (tau_c + half_tau) / dtau
    j0 = int(math.floor(u))
    j1 = int(math.ceil(v)) + 1
    width = v - u
    for j in range(j0, j1 + 1):
        if width > 0.0:
            wj = (_hat_integral(v, j) - _hat_integral(u, j)) / width
        else:  # a point patch: linear interpolation weights
            wj = max(0.0, 1.0 - abs(u - j))
        if wj == 0.0:
            continue
        jj = j % nt
        for i in range(i_lo, i_hi + 1):
            e = line_tmp[i]
            if e != 0.0:
                dep[i, jj] += wj * e
