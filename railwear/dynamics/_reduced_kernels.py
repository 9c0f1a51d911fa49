"""Kernels of the reduced wheelset model (private; docs/dynamics.md, "The reduced wheelset model").

The paper's simplification (Frischmuth, section 6.3.1): the wheelset stays in rigid contact with the
rails, so its elevation z and roll φ are functions of the lateral shift y relative to the track (taken
from the contact table, at the static Hertz approach); lateral shift y and yaw ψ are the degrees of
freedom, with the diagonal mass matrix diag(m, I_z); forward speed V is prescribed; the spin Ω is
quasi-static (the creep moment about the axle is zero, solved at every force call), so neither the
vertical/roll Hertz modes nor the axle-spin mode exist.

Generalized velocities u = (V, ẏ, ψ̇, Ω). The velocity of every wheel point and the body's angular
velocity are linear in u (small track slopes, the local track frame of railwear.dynamics._kernels):

    v = V e_x + ẏ e_y + ż e_z,  ż = V z_i' + z_c'(y_r) (ẏ - V y_i'),  y_r = y - y_i(x)
    ω = φ_c'(y_r) (ẏ - V y_i') e_x + ψ̇ e_z + Ω a,  a the axle

so each patch has a creepage column (ξ_k, η_k, φ_k) per u_k and the creepages are Σ_k u_k (ξ_k, η_k,
φ_k). The creep forces' generalized forces are Q_k = V Σ_patches (F_x ξ_k + F_y η_k + M_z φ_k), hence
Σ_k Q_k u_k = -Σ P_patch exactly (FASTSIM's P = -V(F_x ξ + F_y η + M_z φ)). The normal forces' magnitudes
come from the static vertical force and roll-moment balance under the weight W at every table node
(``static_loads_kernel``) and set the Hertz patches; their lateral component acts on y through the
potential U(y_r) = -∫ F_y dy (F_y = Σ N n_y at the nodes: the gravitational stiffness, as the elastic
model's settled normal forces give it; railwear.dynamics.reduced_constraints.static_loads), the weight on the track's
height through W z_i(x). The towing force keeps u_0 = V: P_tow = -Q_0 V. Energy:
P_tow = Σ P_patch + dampers + d/dt(½ m ẏ² + ½ I ψ̇² + ½ k_y y² + ½ k_ψ ψ² + W z_i + U), with a residual
Q_Ω Ω of the spin solve booked apart (it is the solve's error, not physics).

All parameters arrive as arguments (Numba freezes globals); the integer constants are field indices.
"""

from __future__ import annotations

import math

import numba

from railwear.contact._kernels import creepage_kernel, fastsim_kernel, flexibility_kernel
from railwear.geometry._kernels import lookup_contact
from railwear.geometry._layout import ANGLE, POS_Y, POS_Z, RAIL_Y, WHEEL_S, WHEEL_Y, X_PER_YAW

from ._deposit import deposit_line_pair as _deposit_pair
from ._reduced_static import (NSTAT, S_A, S_B, S_DROLL, S_DU, S_DZ, S_N, S_PEN, S_RESIDUAL, S_ROLL, S_U,  # noqa: F401
                              S_Z, patch_jumps, static_loads_kernel)
from ._kernels import (L_ACTIVE, L_BAD_STAGE, L_CALLS, L_H, L_OUT_OF_TABLE, L_T_STEP, L_V_WEAR, NLEDGER, NPOUT,
                       O_A, O_B, O_ETA, O_FX, O_FY, O_MZ, O_N, O_PEN, O_PHI, O_POWER, O_RAIL_Y, O_WHEEL_S,
                       O_WHEEL_Y, O_XI, P_BOUND, P_CPSI, P_CY, P_FRICTION, P_IRR_DX, P_IRR_N, P_IRR_X0, P_KPSI,
                       P_KY, P_NX, P_NY, P_POISSON, P_SHEAR, P_SPEED, P_WEAR_BETA, P_WEAR_DENSITY,
                       P_WEAR_HARDNESS, P_WEAR_KA, P_WEAR_KB, P_WEAR_KC, P_WEAR_KD, P_WEAR_LAW,
                       P_WEAR_SEVERE_FACTOR, P_WEAR_SEVERE_PD, P_WEIGHT, P_YMAX, P_YMIN, RK44_B, RK44_C,
                       STAGE_TIME_TOLERANCE, TIME_ROUNDING, deposit_weight, rk44_stage)
from ._wear_cells import patch_wear

__all__ = ["NLEDGER", "NPOUT"]

# --- params: the elastic kernel's P_* layout (railwear.dynamics._kernels), plus ---------------------------
P_X0 = 24 + 16  # distance at solver time 0 [m] (x = P_X0 + V t)
P_SPIN_PASSES = 41  # FASTSIM passes of the spin solve per call (1 = the warm-started guess only)
NPARAM_R = 48

# --- stage ledger: the elastic kernel's L_* layout (L_E_TOW, L_E_PATCH, L_E_DAMP as there), plus --------
RL_E_TOW = 5
RL_E_PATCH = 6
RL_E_DAMP = 7
RL_E_SPIN = 12  # ∫ Q_Ω Ω dt: work of the spin solve's residual moment [J] (→ 0 with the passes)

# --- record -----------------------------------------------------------------------------------------------
RR_Y = 0  # lateral shift relative to the track [m]
RR_YAW = 1  # yaw relative to the track [rad]
RR_ROLL = 2  # roll φ_c [rad]
RR_Z = 3  # axle height z over the rigid contact at y = 0 (z_c(y_r) + vertical irregularity) [m]
RR_SPIN = 4  # quasi-static spin rate Ω [rad/s]
RR_P_PATCH = 5  # frictional power of all patches [W]
RR_P_DAMP = 6  # suspension damper power [W]
RR_E_POT = 7  # suspension springs + W z_i + U [J]
RR_TRACK_Y = 8
RR_TRACK_Z = 9
RR_OUT_OF_TABLE = 10
RR_FINITE = 11
RR_P_TOW = 12  # towing power -Q_0 V [W]
RR_Q_SPIN = 13  # residual creep moment about the axle after the spin solve [N m]
RR_WEAR_RATE = 14  # wear volume rate [m³/s] (only when depositing)
RR_F_LATERAL = 15  # Σ creep force along local y + the normal contacts' lateral force F_y = -dU/dy [N]
RR_X = 16  # distance [m]
NREC_R = 17

NCOL = 4  # generalized velocities u = (V, ẏ, ψ̇, Ω)
NLOAD = 2  # creep forces' vertical force and roll moment (load transfer)
# patch scratch (2, 2, NPW): creepage columns (3 per u_k), contact point, normal, flexibilities, N, a, b
W_COL = 0
W_RC = 12
W_NRM = 15
W_FLEX = 18
W_NAB = 21
W_STAT = 24  # the static (N, a, b) of the patch, before the load transfer
NPW = 27
W_SPIN_OFFSET = 24  # work[24]: spin correction of the last call over its linear guess [rad/s] (warm start)
W_LOAD_L = 28  # work[28], work[29]: side-load factors of the last call's load transfer (warm start; 0 = none)
W_LOAD_R = 29
MIN_LOAD_FACTOR = 1.0e-3  # a side's load never drops below this fraction of its static load (wheel lift is
#                           outside the reduced model; the elastic model resolves it)


@numba.njit(cache=True)
def _hermite(stat, k, f, h, value, slope):
    """Cubic Hermite interpolation of stat[:, value] with node slopes stat[:, slope] at node k + f
    (0 ≤ f ≤ 1, node spacing h): (value, d value/dy)."""
    p0 = stat[k, value]
    p1 = stat[k + 1, value]
    m0 = h * stat[k, slope]
    m1 = h * stat[k + 1, slope]
    f2 = f * f
    f3 = f2 * f
    v = (2 * f3 - 3 * f2 + 1) * p0 + (f3 - 2 * f2 + f) * m0 + (-2 * f3 + 3 * f2) * p1 + (f3 - f2) * m1
    d = ((6 * f2 - 6 * f) * p0 + (3 * f2 - 4 * f + 1) * m0 + (6 * f - 6 * f2) * p1 + (3 * f2 - 2 * f) * m1) / h
    return v, d


@numba.njit(cache=True)
def _track_offsets(irr, x0, dx, n, x, out):
    """Cubic Hermite interpolation of the sampled irregularity offsets with their sampled slopes:
    out = (y_i, y_i', z_i, z_i') at x [m, -, m, -]; C1 in x, so that the weight's potential W z_i(x) and the
    towing force that lifts it agree exactly and the towing power has no jumps between samples. Clamped
    (zero slope) outside the samples."""
    if n < 2:
        for i in range(4):
            out[i] = 0.0
        return
    u = (x - x0) / dx
    if u <= 0.0 or u >= n - 1.0:
        j = 0 if u <= 0.0 else n - 1
        out[0] = irr[j, 0]
        out[1] = 0.0
        out[2] = irr[j, 2]
        out[3] = 0.0
        return
    k = int(u)
    if k > n - 2:
        k = n - 2
    f = u - k
    f2 = f * f
    f3 = f2 * f
    for c in range(2):
        p0 = irr[k, 2 * c]
        p1 = irr[k + 1, 2 * c]
        m0 = dx * irr[k, 2 * c + 1]
        m1 = dx * irr[k + 1, 2 * c + 1]
        out[2 * c] = (2 * f3 - 3 * f2 + 1) * p0 + (f3 - 2 * f2 + f) * m0 + (-2 * f3 + 3 * f2) * p1 + (f3 - f2) * m1
        out[2 * c + 1] = ((6 * f2 - 6 * f) * p0 + (3 * f2 - 4 * f + 1) * m0 + (6 * f - 6 * f2) * p1
                          + (3 * f2 - 2 * f) * m1) / dx


@numba.njit(cache=True)
def _column_creepages(pw, vx, vy, vz, wx, wy, wz, col, V, cr, vel, om):
    """Creepages (ξ, η, φ) of the patch for the velocity column (v, ω) into pw[W_COL + 3 col ...]."""
    vel[0] = vx
    vel[1] = vy
    vel[2] = vz
    om[0] = wx
    om[1] = wy
    om[2] = wz
    creepage_kernel(vel, om, pw[W_RC:W_RC + 3], pw[W_NRM:W_NRM + 3], V, cr)
    pw[W_COL + 3 * col] = cr[0]
    pw[W_COL + 3 * col + 1] = cr[1]
    pw[W_COL + 3 * col + 2] = cr[2]


@numba.njit(cache=True)
def _side_loads(pwork, active, weight, fz_creep, mx_creep):
    """Side-load factors (left, right) of the quasi-static vertical balance with the creep forces:
    Σ_sides λ_s Σ_p N_p n_z,p = W - F_z,creep and Σ_sides λ_s Σ_p N_p arm_p = -M_x,creep, N_p the static
    patch loads (each side's patches keep their static shares); arm = POS_Y n_z - POS_Z n_y. (1, 1) when
    one side has no static load (flange climb or lift: outside the model's validity)."""
    vz0 = 0.0
    vz1 = 0.0
    mx0 = 0.0
    mx1 = 0.0
    for side in range(2):
        for p in range(2):
            if not active[side, p]:
                continue
            pw = pwork[side, p]
            n = pw[W_STAT]
            nzc = pw[W_NRM + 2]
            nyc = pw[W_NRM + 1]
            if side == 0:
                vz0 += n * nzc
                mx0 += n * (pw[W_RC + 1] * nzc - pw[W_RC + 2] * nyc)
            else:
                vz1 += n * nzc
                mx1 += n * (pw[W_RC + 1] * nzc - pw[W_RC + 2] * nyc)
    det = vz0 * mx1 - vz1 * mx0
    if vz0 <= 0.0 or vz1 <= 0.0 or det == 0.0:
        return 1.0, 1.0
    r0 = weight - fz_creep
    r1 = -mx_creep
    fl = (r0 * mx1 - vz1 * r1) / det
    fr = (vz0 * r1 - mx0 * r0) / det
    return max(fl, MIN_LOAD_FACTOR), max(fr, MIN_LOAD_FACTOR)


@numba.njit(cache=True)
def _transfer(pwork, active, fl, fr, params):
    """Set every active patch's (N, a, b, flexibilities) to its static values times the side factor
    (Hertz: a, b ∝ N^(1/3); FASTSIM's L ∝ a at a fixed a/b). Factor 0 (no warm start): static."""
    for side in range(2):
        fac = fl if side == 0 else fr
        if fac <= 0.0:
            fac = 1.0
        s3 = fac ** (1.0 / 3.0)
        for p in range(2):
            if not active[side, p]:
                continue
            pw = pwork[side, p]
            pw[W_NAB] = pw[W_STAT] * fac
            pw[W_NAB + 1] = pw[W_STAT + 1] * s3
            pw[W_NAB + 2] = pw[W_STAT + 2] * s3
            flexibility_kernel(pw[W_NAB + 1], pw[W_NAB + 2], params[P_SHEAR], params[P_POISSON],
                               pw[W_FLEX:W_FLEX + 3])


@numba.njit(cache=True)
def _fastsim_pass(spin, u1, u2, V, pwork, active, params, nx, nyc, bound, px, py, pd, strip_power, fs, q_out,
                  load_out, final, patch_out, pats, node_s, deposit, strip_wear, deposit_wear, dt_deposit):
    """One FASTSIM evaluation of all active patches at spin rate ``spin``; q_out (NCOL,) = Q_k; load_out
    (NLOAD,) = (vertical force, roll moment about the axle centre) of the creep forces [N, N m].
    ``final``: write the patch outputs and book the deposits. Returns (patch power, wear rate)."""
    for c in range(NCOL):
        q_out[c] = 0.0
    for i in range(NLOAD):
        load_out[i] = 0.0
    p_patch = 0.0
    p_wear = 0.0
    for side in range(2):
        sigma = 1.0 if side == 0 else -1.0
        for p in range(2):
            if not active[side, p]:
                continue
            pw = pwork[side, p]
            xi = V * pw[W_COL] + u1 * pw[W_COL + 3] + u2 * pw[W_COL + 6] + spin * pw[W_COL + 9]
            eta = V * pw[W_COL + 1] + u1 * pw[W_COL + 4] + u2 * pw[W_COL + 7] + spin * pw[W_COL + 10]
            phi = V * pw[W_COL + 2] + u1 * pw[W_COL + 5] + u2 * pw[W_COL + 8] + spin * pw[W_COL + 11]
            n_tot = pw[W_NAB]
            a = pw[W_NAB + 1]
            b = pw[W_NAB + 2]
            fastsim_kernel(a, b, n_tot, xi, eta, phi, params[P_FRICTION], pw[W_FLEX], pw[W_FLEX + 1],
                           pw[W_FLEX + 2], V, nx, nyc, bound, px, py, pd, strip_power, fs)
            for c in range(NCOL):
                q_out[c] += V * (fs[0] * pw[W_COL + 3 * c] + fs[1] * pw[W_COL + 3 * c + 1]
                                 + fs[2] * pw[W_COL + 3 * c + 2])
            # vertical force and roll moment about the axle centre of the creep force fx t1 + fy t2,
            # t2 = (0, n_z, -n_y) (the load transfer of the quasi-static vertical balance)
            gy = fs[1] * pw[W_NRM + 2]
            gz = -fs[1] * pw[W_NRM + 1]
            load_out[0] += gz
            load_out[1] += pw[W_RC + 1] * gz - pw[W_RC + 2] * gy
            p_patch += fs[3]
            if final:
                out = patch_out[side, p]
                pat = pats[side, p]
                out[O_N] = n_tot
                out[O_FX] = fs[0]
                out[O_FY] = fs[1]
                out[O_MZ] = fs[2]
                out[O_XI] = xi
                out[O_ETA] = eta
                out[O_PHI] = phi
                out[O_POWER] = fs[3]
                out[O_A] = a
                out[O_B] = b
                if dt_deposit > 0.0:
                    wear_rate = patch_wear(int(params[P_WEAR_LAW]), params[P_WEAR_BETA], params[P_WEAR_SEVERE_PD],
                                           params[P_WEAR_SEVERE_FACTOR], params[P_WEAR_DENSITY],
                                           params[P_WEAR_HARDNESS], params[P_WEAR_KA], params[P_WEAR_KB],
                                           params[P_WEAR_KC], params[P_WEAR_KD], a, b, n_tot,
                                           params[P_FRICTION], bound, V, nx, nyc, px, py, pd, strip_wear)
                    # line energy and line wear in one walk (issue 13; bit for bit the two single deposits)
                    _deposit_pair(node_s[side], pat[WHEEL_S], sigma, b, nyc, strip_power, fs[3], strip_wear,
                                  wear_rate, dt_deposit, deposit[side], deposit_wear[side])
                    if wear_rate > 0.0:
                        p_wear += wear_rate
    return p_patch, p_wear


@numba.njit(cache=True)
def reduced_force_kernel(q, qd, t, ledger, params, y_start, y_step, roll_tab, elev_tab, data, stat, irr,
                         node_s, work, pats, pwork, active, px, py, pd, strip, gen, patch_out, rec, deposit,
                         strip_wear, deposit_wear, dt_deposit):
    """Generalized force (2,) on (y, ψ) of the reduced wheelset (see the module docstring).

    q, qd : (2,) lateral shift y [m] (from the ideal track line) and yaw ψ [rad]; their rates.
    t : solver time [s] (relative; x = P_X0 + V t). ledger (NLEDGER,): the elastic kernel's stage
    ledger (railwear.dynamics._kernels), with RL_E_SPIN. params (NPARAM_R,). y_start, y_step, roll_tab,
    elev_tab, data: the packed contact table; stat (ny, NSTAT): ``static_loads_kernel``'s output.
    irr (n, 4): sampled irregularity. node_s (2, n): wheel nodes [m]. work (≥ 16,), pats (2, 2, NFIELD),
    pwork (2, 2, NPW), active (2, 2) bool: scratch. px, py, pd (ny, nx), strip (ny,): FASTSIM scratch.
    gen (2,) out; patch_out (2, 2, NPOUT) out; rec (NREC_R,) out; deposit, strip_wear, deposit_wear as
    in the elastic kernel; dt_deposit [s] (ignored when the ledger is active: ``deposit_weight``).
    """
    gen[0] = 0.0
    gen[1] = 0.0
    for i in range(NREC_R):
        rec[i] = 0.0
    for s in range(2):
        for p in range(2):
            active[s, p] = False
            for f in range(NPOUT):
                patch_out[s, p, f] = 0.0
    if not (math.isfinite(q[0]) and math.isfinite(q[1]) and math.isfinite(qd[0]) and math.isfinite(qd[1])):
        rec[RR_FINITE] = 0.0
        return
    stage = 0
    if ledger[L_ACTIVE] > 0.5:
        stage = rk44_stage(ledger, t)
        dt_deposit = deposit_weight(ledger, stage)  # b_i h, or h at stage 0 only (L_DEPOSIT_STEP, "step")

    V = params[P_SPEED]
    nx = int(params[P_NX])
    nyc = int(params[P_NY])
    bound = int(params[P_BOUND])
    x = params[P_X0] + V * t
    irr_val = work[0:4]
    _track_offsets(irr, params[P_IRR_X0], params[P_IRR_DX], int(params[P_IRR_N]), x, irr_val)
    yi = irr_val[0]
    dyi = irr_val[1]
    zi = irr_val[2]
    dzi = irr_val[3]
    alpha = math.atan(dyi)
    beta = math.atan(dzi)
    ca = math.cos(alpha)
    sa = math.sin(alpha)
    cb = math.cos(beta)
    sb = math.sin(beta)
    y_rel = q[0] - yi
    psi_rel = q[1] - alpha
    rec[RR_Y] = y_rel
    rec[RR_YAW] = psi_rel
    rec[RR_TRACK_Y] = yi
    rec[RR_TRACK_Z] = zi
    rec[RR_X] = x
    if y_rel < params[P_YMIN] or y_rel > params[P_YMAX]:
        rec[RR_OUT_OF_TABLE] = 1.0

    # constraint functions z_c(y_r), φ_c(y_r) and the static loads, linear between table nodes
    ny_tab = stat.shape[0]
    u = (y_rel - y_start) / y_step
    if u < 0.0:
        u = 0.0
    if u > ny_tab - 1.0:
        u = ny_tab - 1.0
    k = int(u)
    if k > ny_tab - 2:
        k = ny_tab - 2
    f = u - k
    g = 1.0 - f
    zc, dzc = _hermite(stat, k, f, y_step, S_Z, S_DZ)
    u_pot, du_pot = _hermite(stat, k, f, y_step, S_U, S_DU)
    roll, droll = _hermite(stat, k, f, y_step, S_ROLL, S_DROLL)
    rec[RR_ROLL] = roll
    rec[RR_Z] = zc + zi
    rigid = work[4:6]
    # beyond the valid range (a later RK stage may reach there; only a step's first stage ends the run) the patches
    # are the edge node's, as the loads there are (reduced_constraints.extend_valid_range): at the table's own y
    # the next node's flange patch took the edge's tread load in its slot (review 2026-12-18)
    y_look = min(max(y_rel, params[P_YMIN]), params[P_YMAX])
    lookup_contact(y_start, y_step, roll_tab, elev_tab, data, y_look, pats, rigid)

    cpsi = math.cos(psi_rel)
    spsi = math.sin(psi_rel)
    cphi = math.cos(roll)
    sphi = math.sin(roll)
    ax = -spsi * cphi  # the axle in local track axes
    ay = cpsi * cphi
    az = sphi
    # absolute e_z in local axes: R^T e_z, R = Rz(α) Ry(-β)
    ezx = sb
    ezy = 0.0
    ezz = cb
    # absolute (V, ẏ, ż) columns in local axes: R^T (1, 0, z_i' - z_c' y_i'), R^T (0, 1, z_c'), with the
    # slopes of the interpolated offsets (d/dt of y_r and z exactly)
    syi = dyi
    vz_v = dzi - dzc * dyi
    cr = work[6:9]
    vel = work[9:12]
    om = work[12:15]
    for side in range(2):
        sigma = 1.0 if side == 0 else -1.0
        for p in range(2):
            pat = pats[side, p]
            out = patch_out[side, p]
            out[O_WHEEL_Y] = pat[WHEEL_Y]
            out[O_RAIL_Y] = pat[RAIL_Y]
            out[O_WHEEL_S] = pat[WHEEL_S]
            i = side * 2 + p
            # static load, from the nearer node where the patch jumps between the nodes (as lookup_contact)
            if patch_jumps(data, stat, k, side, p):
                src = k if f < 0.5 else k + 1
                n_s = stat[src, S_N + i]
                a = stat[src, S_A + i]
                b = stat[src, S_B + i]
                pen = stat[src, S_PEN + i]
            else:
                n_s = g * stat[k, S_N + i] + f * stat[k + 1, S_N + i]
                a = g * stat[k, S_A + i] + f * stat[k + 1, S_A + i]
                b = g * stat[k, S_B + i] + f * stat[k + 1, S_B + i]
                pen = g * stat[k, S_PEN + i] + f * stat[k + 1, S_PEN + i]
            out[O_PEN] = pen
            if n_s <= 0.0 or a <= 0.0 or b <= 0.0:
                continue
            active[side, p] = True
            pw = pwork[side, p]
            pw[W_NAB] = n_s
            pw[W_NAB + 1] = a
            pw[W_NAB + 2] = b
            pw[W_STAT] = n_s
            pw[W_STAT + 1] = a
            pw[W_STAT + 2] = b
            pw[W_RC] = pat[X_PER_YAW] * psi_rel
            pw[W_RC + 1] = pat[POS_Y]
            pw[W_RC + 2] = pat[POS_Z]
            pw[W_NRM] = 0.0
            pw[W_NRM + 1] = -sigma * math.sin(pat[ANGLE])
            pw[W_NRM + 2] = math.cos(pat[ANGLE])
            flexibility_kernel(a, b, params[P_SHEAR], params[P_POISSON], pw[W_FLEX:W_FLEX + 3])
            # column V: translation R^T (1, 0, vz_v), roll rate -φ_c' y_i' about local x
            l0 = ca * cb * 1.0 + sb * vz_v
            l1 = -sa * 1.0
            l2 = -ca * sb * 1.0 + cb * vz_v
            _column_creepages(pw, l0, l1, l2, -droll * syi, 0.0, 0.0, 0, V, cr, vel, om)
            # column ẏ: translation R^T (0, 1, dzc), roll rate φ_c'
            l0 = sa * cb + sb * dzc
            l1 = ca
            l2 = -sa * sb + cb * dzc
            _column_creepages(pw, l0, l1, l2, droll, 0.0, 0.0, 1, V, cr, vel, om)
            # column ψ̇: rotation about absolute z
            _column_creepages(pw, 0.0, 0.0, 0.0, ezx, ezy, ezz, 2, V, cr, vel, om)
            # column Ω: rotation about the axle
            _column_creepages(pw, 0.0, 0.0, 0.0, ax, ay, az, 3, V, cr, vel, om)

    # spin: linear (Kalker C11) guess plus the last call's correction, then FASTSIM passes, each followed by
    # a Newton step on the linear slope and the load transfer of its creep forces; the last pass is the output
    s_num = 0.0
    s_den = 0.0
    for side in range(2):
        for p in range(2):
            if not active[side, p]:
                continue
            pw = pwork[side, p]
            a = pw[W_NAB + 1]
            b = pw[W_NAB + 2]
            f11 = 8.0 * a * a * b / (3.0 * pw[W_FLEX])  # G a b C11 (FASTSIM's L1 = 8a/(3 G C11))
            xi0 = V * pw[W_COL] + qd[0] * pw[W_COL + 3] + qd[1] * pw[W_COL + 6]
            s_num += f11 * pw[W_COL + 9] * xi0
            s_den += f11 * pw[W_COL + 9] * pw[W_COL + 9]
    qv = work[16:20]
    lv = work[26:28]
    passes = int(params[P_SPIN_PASSES])
    if s_den > 0.0:
        guess = -s_num / s_den
        spin = guess + work[W_SPIN_OFFSET]  # warm start: the previous call's correction of the linear guess
        slope = -V * s_den
    else:  # no contact: no creep moment to balance
        guess = 0.0
        spin = 0.0
        slope = 0.0
    # load transfer: warm start from the previous call's side-load factors
    _transfer(pwork, active, work[W_LOAD_L], work[W_LOAD_R], params)
    p_patch = 0.0
    p_wear = 0.0
    for it in range(passes):
        final = it == passes - 1
        p_patch, p_wear = _fastsim_pass(spin, qd[0], qd[1], V, pwork, active, params, nx, nyc, bound, px, py, pd,
                                        strip, work[20:24], qv, lv, final, patch_out, pats, node_s, deposit,
                                        strip_wear, deposit_wear, dt_deposit)
        if final:
            break
        if slope != 0.0:  # Newton on Kalker's linear slope (|true slope| ≤ |linear|: no overshoot)
            spin -= qv[3] / slope
        fl, fr = _side_loads(pwork, active, params[P_WEIGHT], lv[0], lv[1])
        work[W_LOAD_L] = fl
        work[W_LOAD_R] = fr
        _transfer(pwork, active, fl, fr, params)
    q_spin = qv[3]
    work[W_SPIN_OFFSET] = spin - guess

    # generalized forces: creep + the normal forces' potential U + suspension to the ideal frame
    W = params[P_WEIGHT]
    q_y = qv[1] - du_pot - params[P_KY] * q[0] - params[P_CY] * qd[0]
    q_psi = qv[2] - params[P_KPSI] * q[1] - params[P_CPSI] * qd[1]
    q_v = qv[0] - W * dzi + du_pot * dyi  # -d/dx of W z_i(x) + U(y - y_i(x))
    gen[0] = q_y
    gen[1] = q_psi
    p_tow = -q_v * V
    p_damp = params[P_CY] * qd[0] * qd[0] + params[P_CPSI] * qd[1] * qd[1]
    rec[RR_SPIN] = spin
    rec[RR_P_PATCH] = p_patch
    rec[RR_P_DAMP] = p_damp
    rec[RR_E_POT] = (0.5 * params[P_KY] * q[0] * q[0] + 0.5 * params[P_KPSI] * q[1] * q[1]
                     + W * zi + u_pot)
    rec[RR_P_TOW] = p_tow
    rec[RR_Q_SPIN] = q_spin
    rec[RR_WEAR_RATE] = p_wear
    rec[RR_F_LATERAL] = qv[1] - du_pot
    rec[RR_FINITE] = 1.0 if (math.isfinite(q_y) and math.isfinite(q_psi) and math.isfinite(p_patch)
                             and math.isfinite(p_tow)) else 0.0
    if ledger[L_ACTIVE] > 0.5:
        w = RK44_B[stage] * ledger[L_H]
        ledger[RL_E_TOW] += w * p_tow
        ledger[RL_E_PATCH] += w * p_patch
        ledger[RL_E_DAMP] += w * p_damp
        ledger[RL_E_SPIN] += w * q_spin * spin
        ledger[L_V_WEAR] += dt_deposit * p_wear  # the deposit's weight (= w with "stages")
        if stage == 0 and rec[RR_OUT_OF_TABLE] != 0.0:
            ledger[L_OUT_OF_TABLE] = 1.0
        ledger[L_CALLS] += 1.0


def _guard_cache() -> None:
    from ._cache_guard import check

    check(reduced_force_kernel)


_guard_cache()
