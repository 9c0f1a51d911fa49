"""Static vertical balance of the reduced wheelset at every contact-table node (private; the constraint
functions and normal loads of railwear.dynamics._reduced_kernels, docs/dynamics.md)."""

from __future__ import annotations

import math

import numba
import numpy as np

from railwear.contact._kernels import hertz_from_approach_kernel, hertz_kernel
from railwear.geometry._kernels import JUMP_WHEEL_Y
from railwear.geometry._layout import ANGLE, CURV_A, CURV_B, GAP, NO_CONTACT_GAP, POS_Y, POS_Z, RAIL_Y, WHEEL_Y

# --- static loads per table node: (ny, NSTAT) ------------------------------------------------------------
S_N = 0  # normal forces of the 4 patches (side*2 + patch) [N]
S_A = 4  # Hertz semi-axes a [m]
S_B = 8  # and b [m]
S_Z = 12  # axle height z_c = rigid elevation + static Hertz Δz [m]
S_ROLL = 13  # roll φ_c = rigid roll + static Δφ [rad]
S_RESIDUAL = 14  # relative residual of the static balance [-]
S_PEN = 15  # static penetrations of the 4 patches [m]
S_DZ = 19  # node slopes dz_c/dy [-] and dφ_c/dy [rad/m] (differences that do not cross a contact jump:
S_DROLL = 20  # reduced_constraints.static_loads; the cubic Hermite interpolation of z_c, φ_c uses them)
S_U = 21  # potential of the constrained lateral motion [J]: static_loads_kernel writes the static energy
#           W z_c + Σ (2/5) N δ (weight + Hertz springs at the equilibrium); static_loads of
#           railwear.dynamics.reduced_constraints replaces it by -∫ F_y dy over the nodes, anchored at the
#           centre node's static energy (the kernel's own S_U and S_DU are not a potential and its slope:
#           use static_loads, not the kernel alone)
S_DU = 22  # node slope dU/dy = -F_y [N], F_y = Σ N n_y the lateral force of the static normal contact forces
NSTAT = 23

HERTZ_STIFFNESS_FACTOR = 1.5  # dN/dδ = 1.5 N/δ (Hertz)
HERTZ_ENERGY_FACTOR = 0.4  # ∫ N dδ = (2/5) N δ for N ∝ δ^(3/2) (Hertz)
STATIC_ITERATIONS = 60  # Newton iterations of the static balance (converges in < 10 on S1002/60E1)
STATIC_TOLERANCE = 1e-12  # relative residual of the static balance
STATIC_MAX_DZ = 5.0e-5  # [m] largest height step of one Newton iteration (≈ half the static Hertz approach)
STATIC_MAX_DROLL = 5.0e-3  # [rad] largest roll step of one Newton iteration


@numba.njit(cache=True)
def patch_jumps(data, stat, k, side, p):
    """True where patch slot (side, p) jumps between table nodes k and k + 1: its contact point moves by more
    than JUMP_WHEEL_Y on the wheel or the rail (as railwear.geometry._kernels.lookup_contact), or its static
    load starts or ends. Across such an interval the patch data are taken from the nearer node."""
    i = side * 2 + p
    return (abs(data[k + 1, side, p, WHEEL_Y] - data[k, side, p, WHEEL_Y]) > JUMP_WHEEL_Y
            or abs(data[k + 1, side, p, RAIL_Y] - data[k, side, p, RAIL_Y]) > JUMP_WHEEL_Y
            or (stat[k, S_N + i] > 0.0) != (stat[k + 1, S_N + i] > 0.0))


@numba.njit(cache=True)
def interval_jumps(data, stat, out):
    """out (ny - 1,) bool: True for the intervals between table nodes where any patch slot jumps."""
    for k in range(data.shape[0] - 1):
        jump = False
        for side in range(2):
            for p in range(2):
                if patch_jumps(data, stat, k, side, p):
                    jump = True
        out[k] = jump


@numba.njit(cache=True)
def _pen(pat, sigma, droll, dz):
    """Penetration of one patch for roll/height offsets from the rigid contact (docs/interfaces.md)."""
    ny = -sigma * math.sin(pat[ANGLE])
    nz = math.cos(pat[ANGLE])
    return -((-droll * pat[POS_Z]) * ny + (dz + droll * pat[POS_Y]) * nz) - pat[GAP]


@numba.njit(cache=True)
def _primary_guess(node, weight, e_star, tmp):
    """(Δz, Δφ) of the two primary patches alone (railwear.dynamics.inputs.static_state): their loads
    from the vertical and roll-moment balance, their Hertz approaches, the offsets giving them."""
    n_z0 = math.cos(node[0, 0, ANGLE])
    n_z1 = math.cos(node[1, 0, ANGLE])
    n_y0 = -math.sin(node[0, 0, ANGLE])
    n_y1 = math.sin(node[1, 0, ANGLE])
    arm0 = node[0, 0, POS_Y] * n_z0 - node[0, 0, POS_Z] * n_y0
    arm1 = node[1, 0, POS_Y] * n_z1 - node[1, 0, POS_Z] * n_y1
    det = n_z0 * arm1 - n_z1 * arm0
    if det == 0.0:
        return -1e-4, 0.0
    load0 = max(weight * arm1 / det, 1e-3 * weight)
    load1 = max(-weight * arm0 / det, 1e-3 * weight)
    hertz_kernel(load0, node[0, 0, CURV_A], node[0, 0, CURV_B], e_star, tmp)
    d0 = tmp[3]
    hertz_kernel(load1, node[1, 0, CURV_A], node[1, 0, CURV_B], e_star, tmp)
    d1 = tmp[3]
    # penetration_i = -(n_z,i Δz + arm_i Δφ) - GAP_i = δ_i
    a00, a01, b0 = -n_z0, -arm0, d0 + node[0, 0, GAP]
    a10, a11, b1 = -n_z1, -arm1, d1 + node[1, 0, GAP]
    det2 = a00 * a11 - a01 * a10
    if det2 == 0.0:
        return -1e-4, 0.0
    return (b0 * a11 - a01 * b1) / det2, (a00 * b1 - a10 * b0) / det2


@numba.njit(cache=True)
def static_loads_kernel(roll_tab, elev_tab, data, weight, e_star, out):
    """Static Hertz equilibrium at every table node: out (ny, NSTAT) (the S_* fields).

    Unknowns (Δz, Δφ) from the rigid contact; every patch of the node (primary and second, with its
    gap) carries the Hertz load of its penetration; Newton on Σ N n_z = weight and
    Σ N (POS_Y n_z - POS_Z n_y) = 0 (creep forces neglected, as railwear.dynamics.inputs.static_state).
    Also the lateral force of those normal forces, S_DU = -Σ N n_y, and the static energy in S_U; the node
    slopes S_DZ, S_DROLL and the potential S_U of the lateral motion are the wrapper's
    (railwear.dynamics.reduced_constraints.static_loads).
    """
    tmp = np.zeros(5)
    for k in range(data.shape[0]):
        dz, droll = _primary_guess(data[k], weight, e_star, tmp)
        res = 1.0
        for _ in range(STATIC_ITERATIONS):
            r0 = -weight
            r1 = 0.0
            j00 = 0.0
            j01 = 0.0
            j11 = 0.0
            for side in range(2):
                sigma = 1.0 if side == 0 else -1.0
                for p in range(2):
                    pat = data[k, side, p]
                    if pat[GAP] >= NO_CONTACT_GAP:
                        continue
                    pen = _pen(pat, sigma, droll, dz)
                    if pen <= 0.0:
                        continue
                    hertz_from_approach_kernel(pen, pat[CURV_A], pat[CURV_B], e_star, tmp)
                    n = tmp[0]
                    kl = HERTZ_STIFFNESS_FACTOR * n / pen
                    nzc = math.cos(pat[ANGLE])
                    nyc = -sigma * math.sin(pat[ANGLE])
                    arm = pat[POS_Y] * nzc - pat[POS_Z] * nyc
                    r0 += n * nzc
                    r1 += n * arm
                    # d pen/d dz = -n_z, d pen/d droll = -arm
                    j00 += -kl * nzc * nzc
                    j01 += -kl * nzc * arm
                    j11 += -kl * arm * arm
            res = math.sqrt(r0 * r0 + r1 * r1) / weight
            if res < STATIC_TOLERANCE:
                break
            det = j00 * j11 - j01 * j01
            if det == 0.0 or not math.isfinite(det):
                if j00 != 0.0:  # a single patch: height only
                    dz -= r0 / j00
                else:
                    dz -= 1e-5
                continue
            ddz = (j11 * r0 - j01 * r1) / det
            ddr = (-j01 * r0 + j00 * r1) / det
            # bounded steps (a patch whose penetration changes sign makes the Jacobian jump)
            scale = max(abs(ddz) / STATIC_MAX_DZ, abs(ddr) / STATIC_MAX_DROLL, 1.0)
            dz -= ddz / scale
            droll -= ddr / scale
        for side in range(2):
            sigma = 1.0 if side == 0 else -1.0
            for p in range(2):
                i = side * 2 + p
                pat = data[k, side, p]
                out[k, S_N + i] = 0.0
                out[k, S_A + i] = 0.0
                out[k, S_B + i] = 0.0
                pen = _pen(pat, sigma, droll, dz)
                out[k, S_PEN + i] = pen
                if pat[GAP] >= NO_CONTACT_GAP or pen <= 0.0:
                    continue
                hertz_from_approach_kernel(pen, pat[CURV_A], pat[CURV_B], e_star, tmp)
                out[k, S_N + i] = tmp[0]
                out[k, S_A + i] = tmp[1]
                out[k, S_B + i] = tmp[2]
        out[k, S_Z] = elev_tab[k] + dz
        out[k, S_ROLL] = roll_tab[k] + droll
        e_hertz = 0.0
        f_y = 0.0
        for side in range(2):
            sigma = 1.0 if side == 0 else -1.0
            for p in range(2):
                n = out[k, S_N + side * 2 + p]
                if n > 0.0:
                    e_hertz += HERTZ_ENERGY_FACTOR * n * out[k, S_PEN + side * 2 + p]
                    f_y += n * (-sigma * math.sin(data[k, side, p, ANGLE]))  # N n_y, n as in _pen
        out[k, S_U] = weight * out[k, S_Z] + e_hertz
        out[k, S_DU] = -f_y
        out[k, S_RESIDUAL] = res
