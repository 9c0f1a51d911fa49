"""Creep coefficients of recorded contact patches, for the step guard (private; railwear/dynamics/step_guard.py).

Take preallocated outputs and do not validate (the public wrapper does).
"""

from __future__ import annotations

import numba

from railwear.contact._kernels import fastsim_kernel, flexibility_kernel, kalker_kernel

# central-difference step of the creepage for the FASTSIM tangent: this fraction of the patch's largest
# translational creepage, and at least TANGENT_FLOOR (FASTSIM's force is linear below saturation, so any
# step gives the exact tangent there). Central differences err by O((d/ξ)²) ≈ 1e-6 of the tangent where the
# force curve is smooth, while the round-off of F/d stays near 1e-16/1e-3 = 1e-13 relative; checked against
# the public fastsim in tests/dynamics/test_step_guard.py (linear range 1e-9, full slip 5 %)
TANGENT_RELATIVE_STEP = 1.0e-3
TANGENT_FLOOR = 1.0e-7


@numba.njit(cache=True)
def wheel_creep_sums(normal, a, b, shear_modulus, poisson_ratio, f11, f22):
    """Σ over each wheel's loaded patches of Kalker's f11 = G a b C11 and f22 = G a b C22 [N].

    normal, a, b : (m, p) normal force [N] and semi-axes [m] of the p patches of m wheel rows; a patch
    with normal <= 0 or a semi-axis <= 0 carries nothing. f11, f22 : (m,) out [N].
    """
    m, p = normal.shape
    for i in range(m):
        s11 = 0.0
        s22 = 0.0
        for j in range(p):
            aj = a[i, j]
            bj = b[i, j]
            if normal[i, j] <= 0.0 or aj <= 0.0 or bj <= 0.0:
                continue
            c11, c22, _, _ = kalker_kernel(aj / bj, poisson_ratio)
            gab = shear_modulus * aj * bj
            s11 += gab * c11
            s22 += gab * c22
        f11[i] = s11
        f22[i] = s22


@numba.njit(cache=True)
def wheel_creep_tangents(normal, a, b, xi, eta, phi, friction, shear_modulus, poisson_ratio, speed, nx, ny, bound,
                         px, py, pd, strip, fs, flex, f11, f22):
    """Σ over each wheel's loaded patches of FASTSIM's tangent stiffnesses -∂Fx/∂ξ and -∂Fy/∂η [N] at the
    recorded state (central differences), i.e. f11 and f22 reduced by saturation.

    normal, a, b, xi, eta, phi : (m, p) the patches' normal force [N], semi-axes [m], creepages [-, -, 1/m];
    friction μ [-]; speed V [m/s] (FASTSIM's forces do not depend on it); nx, ny cells; bound 0/1;
    px, py, pd (ny, nx), strip (ny,), fs (4,), flex (3,) work. f11, f22 : (m,) out [N].
    """
    m, p = normal.shape
    for i in range(m):
        s11 = 0.0
        s22 = 0.0
        for j in range(p):
            n = normal[i, j]
            aj = a[i, j]
            bj = b[i, j]
            if n <= 0.0 or aj <= 0.0 or bj <= 0.0:
                continue
            flexibility_kernel(aj, bj, shear_modulus, poisson_ratio, flex)
            x0 = xi[i, j]
            y0 = eta[i, j]
            d = max(TANGENT_RELATIVE_STEP * max(abs(x0), abs(y0)), TANGENT_FLOOR)
            fastsim_kernel(aj, bj, n, x0 + d, y0, phi[i, j], friction, flex[0], flex[1], flex[2], speed,
                           nx, ny, bound, px, py, pd, strip, fs)
            up = fs[0]
            fastsim_kernel(aj, bj, n, x0 - d, y0, phi[i, j], friction, flex[0], flex[1], flex[2], speed,
                           nx, ny, bound, px, py, pd, strip, fs)
            s11 += abs(up - fs[0]) / (2.0 * d)
            fastsim_kernel(aj, bj, n, x0, y0 + d, phi[i, j], friction, flex[0], flex[1], flex[2], speed,
                           nx, ny, bound, px, py, pd, strip, fs)
            up = fs[1]
            fastsim_kernel(aj, bj, n, x0, y0 - d, phi[i, j], friction, flex[0], flex[1], flex[2], speed,
                           nx, ny, bound, px, py, pd, strip, fs)
            s22 += abs(up - fs[1]) / (2.0 * d)
        f11[i] = s11
        f22[i] = s22
