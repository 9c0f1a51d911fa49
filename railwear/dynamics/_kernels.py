"""The wheelset's wheel–rail force as ONE jitted kernel (private; see docs/dynamics.md).

``wheelset_force_kernel`` does, for both wheels and both patch slots of the packed contact table
(docs/interfaces.md): table lookup → penetration → Hertz normal force (+ contact damping) → creepages →
FASTSIM → generalized force on the rigid body (global force, torque in the BODY frame, as Exudyn's
``ObjectGenericODE2`` expects for a rotation-vector node), plus the suspension to the moving frame, the
gravity/axle load and, in record mode, the line-energy deposit onto the wheel-profile nodes.

Frames, signs: docs/conventions.md. All parameters arrive as arguments (Numba freezes globals), the
integer constants below are the field indices of the ``params``, ``patch_out`` and ``rec`` arrays.
"""

from __future__ import annotations

import math

import numba

from railwear.contact._kernels import (
    creepage_kernel,
    fastsim_kernel,
    flexibility_kernel,
    hertz_from_approach_kernel,
)
from railwear.geometry._kernels import lookup_contact_curving, lookup_contact_state

from ._deposit import deposit_line_energy as _deposit  # noqa: F401  (the single deposit: tests, callers)
from ._deposit import deposit_line_pair as _deposit_pair
from ._friction import patch_friction
from ._deposit import deposit_rail_patch as _deposit_rail
from . import _surface as _sf
from ._wear_cells import patch_wear
from railwear.geometry._layout import ANGLE, CURV_A, CURV_B, GAP, POS_Y, POS_Z, RAIL_Y, WHEEL_S, WHEEL_Y, X_PER_YAW

# --- params (float64 array) -------------------------------------------------------------------------------
P_SPEED = 0  # prescribed forward speed V [m/s]
P_FRICTION = 1  # Coulomb friction coefficient [-]
P_E_STAR = 2  # E/(2(1-nu^2)) [Pa]
P_SHEAR = 3  # shear modulus G [Pa]
P_POISSON = 4  # Poisson's ratio [-]
P_NX = 5  # FASTSIM cells along the rolling direction
P_NY = 6  # FASTSIM strips across
P_BOUND = 7  # traction bound: 0 elliptic, 1 parabolic
P_WEIGHT = 8  # total downward force on the axle centre: m g + vertical load [N]
P_KY = 9  # lateral suspension stiffness [N/m]
P_CY = 10  # lateral suspension damping [N s/m]
P_KPSI = 11  # yaw suspension stiffness [N m/rad]
P_CPSI = 12  # yaw suspension damping [N m s/rad]
P_ZETA = 13  # contact damping ratio of the linearised Hertz spring [-]
P_MASS_PER_WHEEL = 14  # mass per wheel for the contact damping, m/2 [kg]
P_CONTACT_ON = 15  # 1: wheel-rail forces on, 0: off (benchmark floor)
P_Z0 = 16  # axle-centre height of the rigid contact at y = 0 (track frame) [m]
P_IRR_X0 = 17  # first distance of the sampled irregularity [m]
P_IRR_DX = 18  # its sampling step [m]
P_IRR_N = 19  # its number of samples (0 = ideal track)
P_YMIN = 20  # contact table range [m]
P_YMAX = 21
P_KTOW = 22  # towing spring between guide and wheelset x [N/m]
P_CTOW = 23  # towing damper [N s/m]
# local wear law per FASTSIM cell (railwear.dynamics._wear_cells; docs/wear.md), numbers only
P_WEAR_LAW = 24  # 0 energy, 1 USFD, 2 Archard/KTH (_wear_cells.LAW_*)
P_WEAR_BETA = 25  # energy law β/ρ [m³/J]
P_WEAR_SEVERE_PD = 26  # energy law: severe regime above this power density [W/m²] (0 = off)
P_WEAR_SEVERE_FACTOR = 27  # energy law: β factor of the severe regime [-]
P_WEAR_DENSITY = 28  # wheel density ρ [kg/m³] (USFD)
P_WEAR_HARDNESS = 29  # hardness H [Pa] (Archard)
P_WEAR_KA = 30  # KTH map coefficients of regions A-D [-] (environment factor applied)
P_WEAR_KB = 31
P_WEAR_KC = 32
P_WEAR_KD = 33
# curved track (issue 9; the kernel works in track coordinates along the design line)
P_KAPPA = 34  # curvature of the design line at the wheelset [1/m] (> 0 curving left): the track frame turns
#               at V·κ about its normal, which the creepages see (absolute angular velocity = ω + V κ n)
P_LOAD_Y = 35  # constant lateral load on the wheelset centre in track axes [N] (centrifugal + gravity of
#               the cant, e.g. -(m + F_v/g)(V²κ cos φ + g sin φ)); its potential -P_LOAD_Y·y is in R_E_ELASTIC
# flexible track (issue 9): displacement and velocity of the rail pair under this wheelset from its rest
# position on the design line + irregularity [m], [m/s] (track axes); 0 = rigid track. The contact sees
# the wheelset relative to the moving rails.
P_TRACK_Y = 36
P_TRACK_Z = 37
P_TRACK_VY = 38
P_TRACK_VZ = 39
# contact at curving yaw and gauge widening (issue 9 item 5; railwear/geometry/yaw_table.py): the number of
# yaw nodes of the stacked (y, ψ) table (0 = one table, the first-order yaw), their step [rad], and the
# gauge widening at the wheelset [m] (each rail ±w/2 outwards in the lookup). All 0: today's lookup.
P_YAW_N = 40
P_YAW_STEP = 41
P_WIDENING = 42
# friction per patch (issue 10: a lubricated flange; railwear.dynamics._friction). P_FLANGE_ANGLE = 0: off,
# every patch runs with P_FRICTION and the wear law's own coefficients (the default, bit for bit). (The
# reduced kernel keeps its own params layout from slot 40: railwear.dynamics._reduced_kernels.)
P_FLANGE_FRICTION = 43  # μ of a patch whose contact angle is above P_FLANGE_ANGLE [-]
P_FLANGE_ANGLE = 44  # flange threshold on the contact angle |δ| [rad] (0 = no flange law)
P_FLANGE_BLEND = 45  # half-width of the smoothstep blend around it [rad]
P_FLANGE_WEAR_FACTOR = 46  # wear-coefficient factor of the flange state (β/ρ, KTH k) [-]
NPARAM = 47

# --- stage ledger (float64 array): energy bookkeeping at the RK44 stages --------------------------------
L_ACTIVE = 0  # 1: book energies and line energy at the stages of the force calls
L_CALLS = 1  # force calls so far (4 per RK44 step)
L_H = 2  # time step [s]
L_XG = 3  # guide position and speed at the start of the step [m], [m/s]
L_VG = 4
L_E_TOW = 5  # ∫ towing power [J]
L_E_PATCH = 6  # ∫ patch power [J]
L_E_DAMP = 7  # ∫ damper and normal-contact power [J]
L_BAD_STAGE = 8  # 1 when a call came at an unexpected time
L_OUT_OF_TABLE = 9  # 1 when a first-stage call was outside the table range
L_T_STEP = 10  # solver time of the current step's first stage [s] (relative to the run start)
L_V_WEAR = 11  # ∫ wear volume rate of all patches [m³] (the local wear law, at the stages)
L_E_FRAME = 12  # ∫ work rate of the turning track frame on the contacts, -V κ T_z [J] (0 on tangent track)
# the time rule of the node deposits ([simulation].deposit_quadrature, railwear/dynamics/deposit_spec.py):
# 0 "stages", weight RK44_B[i]·h at every stage (the default); 1 "step", weight h at stage 0 only (the
# accepted state y_n), nothing at stages 1-3. The scalar power integrals above keep the stage weights.
L_DEPOSIT_STEP = 13
NLEDGER = 14
RK44_B = (1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0)  # classical Runge-Kutta weights b_i
RK44_C = (0.0, 0.5, 0.5, 1.0)  # and nodes c_i
RK44_STAGES = 4  # force calls per RK44 step
# Stage-time check: a call must come within STAGE_TIME_TOLERANCE·h + TIME_ROUNDING·|t| of its expected
# time. Each step is checked against the previous step's first-stage time, not against k·h: Exudyn
# accumulates t += h, whose round-off drifts from k·h by more than 1e-6 h after ~10^5-10^6 steps
# (measured: 1.3e-6 h after 3.3e5 steps of 20 µs).
STAGE_TIME_TOLERANCE = 1e-6  # [fraction of h]
TIME_ROUNDING = 1e-12  # [relative to t], ≫ the double-precision round-off of one t + c·h

# --- patch outputs (2 sides, 2 patches, NPOUT) ---------------------------------------------------------
O_N = 0  # normal force [N] (Hertz + damping, >= 0)
O_FX = 1  # creep force along t1 on the wheel [N]
O_FY = 2  # creep force along t2 on the wheel [N]
O_MZ = 3  # spin moment about n on the wheel [N m]
O_XI = 4  # creepages [-], [-], [1/m]
O_ETA = 5
O_PHI = 6
O_WHEEL_Y = 7  # contact point on the wheel profile, y_w [m]
O_RAIL_Y = 8  # contact point on the rail profile, y_r [m]
O_WHEEL_S = 9  # contact point as wheel arc length [m]
O_POWER = 10  # frictional power of the patch [W]
O_PEN = 11  # penetration [m]
O_A = 12  # semi-axes [m]
O_B = 13
NPOUT = 14

# --- record (scalars) ----------------------------------------------------------------------------------
R_Y = 0  # lateral shift relative to the (irregular) track [m]
R_YAW = 1  # yaw relative to the track [rad]
R_ROLL = 2  # roll [rad]
R_Z = 3  # axle-centre height over the rigid-contact height at y = 0 [m]
R_SPIN = 4  # spin rate about the axle [rad/s]
R_P_PATCH = 5  # frictional power of all patches [W]
R_P_DAMP = 6  # power of the suspension dampers [W]
R_E_ELASTIC = 7  # elastic energy of the suspension springs [J]
R_TRACK_Y = 8  # lateral irregularity at the wheelset [m]
R_TRACK_Z = 9  # vertical irregularity at the wheelset [m]
R_OUT_OF_TABLE = 10  # 1 when y left the table range
R_FINITE = 11  # 1 when the state and the force are finite
R_P_NORMAL = 12  # work rate into the normal contacts, Σ N·(penetration rate): Hertz springs + damping [W]
R_P_FRAME = 13  # work rate of the turning track frame, -V κ T_z (T_z the contacts' moment about the normal) [W]
R_WEAR_RATE = 14  # wear volume rate of the patches [m³/s] (evaluated only when dt_deposit > 0)
R_F_LATERAL = 15  # sum of the wheel-rail forces on the wheelset along the local track y [N] (rail → wheel)
R_F_VERTICAL = 16  # ... along the local track z [N]
NREC = 17

HERTZ_STIFFNESS_FACTOR = 1.5  # dN/dd = 1.5 N/d for N = K d^1.5 (Hertz)
# below this rotation angle [rad] Rodrigues' sin θ/θ and (1 - cos θ)/θ² are replaced by their Taylor
# series (exact to round-off there; the quotients themselves lose all digits near 0)
SMALL_ANGLE = 1e-12
CONTACT_FORCE_LIMIT = 2.0  # damped normal force clipped to [0, 2 N_Hertz] (damping at most the Hertz force)


@numba.njit(cache=True)
def rotation_from_vector(v, out):
    """Rodrigues: rotation matrix (3, 3) of the rotation vector v (3,) [rad]."""
    th = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    if th < SMALL_ANGLE:
        s = 1.0 - th * th / 6.0
        c = 0.5 - th * th / 24.0
    else:
        s = math.sin(th) / th
        c = (1.0 - math.cos(th)) / (th * th)
    x, y, z = v[0], v[1], v[2]
    out[0, 0] = 1.0 - c * (y * y + z * z)
    out[1, 1] = 1.0 - c * (x * x + z * z)
    out[2, 2] = 1.0 - c * (x * x + y * y)
    out[0, 1] = -s * z + c * x * y
    out[1, 0] = s * z + c * x * y
    out[0, 2] = s * y + c * x * z
    out[2, 0] = -s * y + c * x * z
    out[1, 2] = -s * x + c * y * z
    out[2, 1] = s * x + c * y * z


@numba.njit(cache=True)
def irregularity_at(irr, x0, dx, n, x, out):
    """Linear interpolation of the sampled irregularity irr (n, 4) = (y, y', z, z') at distance x."""
    if n < 2:
        out[0] = 0.0
        out[1] = 0.0
        out[2] = 0.0
        out[3] = 0.0
        return
    u = (x - x0) / dx
    if u < 0.0:
        u = 0.0
    if u > n - 1.0:
        u = n - 1.0
    k = int(u)
    if k > n - 2:
        k = n - 2
    w = u - k
    for f in range(4):
        out[f] = (1.0 - w) * irr[k, f] + w * irr[k + 1, f]


@numba.njit(cache=True)
def _to_local(ca, sa, cb, sb, g0, g1, g2):
    """R^T g for R = Rz(α)·Ry(-β) (cosines/sines of α, β): track axes → local track axes."""
    return (ca * cb * g0 + sa * cb * g1 + sb * g2, -sa * g0 + ca * g1, -ca * sb * g0 - sa * sb * g1 + cb * g2)


@numba.njit(cache=True)
def _to_track(ca, sa, cb, sb, l0, l1, l2):
    """R l: local track axes → track axes."""
    return (ca * cb * l0 - sa * l1 - ca * sb * l2, sa * cb * l0 + ca * l1 - sa * sb * l2, sb * l0 + cb * l2)


@numba.njit(cache=True)
def _penetration(pat, sigma, droll, dz):
    """Penetration of one patch (docs/interfaces.md) for roll and height offsets from the rigid contact."""
    dyc = -droll * pat[POS_Z]
    dzc = dz + droll * pat[POS_Y]
    ny = -sigma * math.sin(pat[ANGLE])
    nz = math.cos(pat[ANGLE])
    return -(dyc * ny + dzc * nz) - pat[GAP]


@numba.njit(cache=True)
def rk44_stage(ledger, t):
    """The RK44 stage (0-3) of this force call from the active stage ledger's call count: checks the call's
    time against the stage it must be (a mismatch sets L_BAD_STAGE: t = 0 for the first call, t_step + h for
    a first stage, t_step + c_i h for the others) and records a first stage's time in L_T_STEP. Shared by
    the wheelset, reduced and vehicle kernels; the caller's stage weight is RK44_B[stage] * ledger[L_H]."""
    calls = int(ledger[L_CALLS])
    stage = calls & 3
    h = ledger[L_H]
    if stage == 0:
        expected = ledger[L_T_STEP] + h if calls > 0 else 0.0
    else:
        expected = ledger[L_T_STEP] + RK44_C[stage] * h
    if abs(t - expected) > STAGE_TIME_TOLERANCE * h + TIME_ROUNDING * abs(t):
        ledger[L_BAD_STAGE] = 1.0
    if stage == 0:
        ledger[L_T_STEP] = t
    return stage


@numba.njit(cache=True)
def deposit_weight(ledger, stage):
    """Time weight [s] of the node deposits of this RK44 stage (active ledger): RK44_B[stage]·h ("stages",
    L_DEPOSIT_STEP = 0), or h at stage 0 and 0 at stages 1-3 ("step", L_DEPOSIT_STEP = 1: the composite
    left-rectangle rule at the accepted states; docs/wear.md, "Deposit quadrature"). Shared by the
    wheelset, reduced and vehicle kernels; the ledger's wear volume L_V_WEAR takes the same weight."""
    if ledger[L_DEPOSIT_STEP] > 0.5:
        return ledger[L_H] if stage == 0 else 0.0
    return RK44_B[stage] * ledger[L_H]


@numba.njit(cache=True)
def wheelset_force_kernel(q, qd, t, ledger, params, y_start, y_step, roll_tab, elev_tab, data, irr, node_s,
                          work, rot, pats, px, py, pd, strip_power, gen, patch_out, rec, deposit,
                          strip_wear, deposit_wear, dt_deposit, rail_nodes, rail_dep, surface=None):
    """Generalized wheel–rail, suspension and load force on the wheelset.

    Parameters
    ----------
    q, qd : (6,) float64
        Exudyn coordinates of the rotation-vector node: displacement [m] (x, y, z relative to the
        track origin; z over the rigid-contact height P_Z0) and rotation vector [rad]; velocities
        [m/s] and the angular velocity in the BODY frame [rad/s].
    t : float
        Solver time of the call [s] (relative to the run start).
    ledger : (NLEDGER,) float64 in/out, see the ``L_*`` indices. When active, call k of the run is
        taken as RK44 stage i = k mod 4 of step k div 4 (checked against its time: t = 0 for the first
        call, t = t_step + h for a first stage, t = t_step + c_i h for the others, t_step the previous
        first-stage time; a mismatch sets L_BAD_STAGE): its
        towing, patch and damper powers are integrated with weight b_i h — the integrator's own
        quadrature — and the node deposits (line energy and wear, wheel and rail) with the weight of
        :func:`deposit_weight`: the same b_i h, or h at stage 0 only with L_DEPOSIT_STEP = 1
        (``dt_deposit`` is ignored).
    params : (NPARAM,) float64, see the ``P_*`` indices.
    y_start, y_step, roll_tab, elev_tab, data : the packed contact table (docs/interfaces.md).
    irr : (n, 4) float64, sampled track irregularity (y, dy/dx, z, dz/dx) [m, -, m, -].
    node_s : (2, n_nodes) wheel arc-length nodes [m], increasing.
    work : (64,) float64 scratch; rot : (3, 3) scratch; pats : (2, 2, NFIELD) scratch.
    px, py, pd : (ny, nx) FASTSIM work. strip_power : (ny,).
    gen : (6,) out, global force [N] then torque in the body frame [N m].
    patch_out : (2, 2, NPOUT) out. rec : (NREC,) out.
    deposit : (2, n_nodes) in/out, energy booked onto the nodes [J] (only when dt_deposit > 0).
    strip_wear : (ny,) scratch. deposit_wear : (2, n_nodes) in/out, wear volume per unit circumference
        booked onto the nodes [m³] by the local wear law of the ``P_WEAR_*`` params (only when
        dt_deposit > 0): the depth rate of every FASTSIM cell integrated along the rolling direction,
        spread over the strips' widths like the energy (railwear.dynamics._wear_cells).
    dt_deposit : float, time weight of the deposit [s] (0 = no deposit).
    rail_nodes : (2, 2, m) per side the rail profile's arc-length nodes and their y_r [m] (m = 0: no rail
        deposit). rail_dep : (2, 2, m) in/out, per side the energy [J] and wear volume [m³] booked onto
        the rail nodes with the same weights (railwear.dynamics._deposit.deposit_rail_patch).
    surface : tuple, optional (issue 11)
        The wheel surfaces r(s, τ) (railwear.dynamics._surface: radius deviation grid, (s, τ) deposits of
        energy and wear, scratch). None (the default) is today's axisymmetric wheel, bit for bit.
    """
    for i in range(6):
        gen[i] = 0.0
    for i in range(NREC):
        rec[i] = 0.0
    for s in range(2):
        for p in range(2):
            for f in range(NPOUT):
                patch_out[s, p, f] = 0.0
    finite = True
    for i in range(6):
        if not (math.isfinite(q[i]) and math.isfinite(qd[i])):
            finite = False
    if not finite:
        rec[R_FINITE] = 0.0
        return

    stage = 0
    if ledger[L_ACTIVE] > 0.5:
        stage = rk44_stage(ledger, t)
        dt_deposit = deposit_weight(ledger, stage)

    V = params[P_SPEED]
    nx = int(params[P_NX])
    nyc = int(params[P_NY])
    bound = int(params[P_BOUND])

    # scratch layout inside `work`
    A = rot
    rotation_from_vector(q[3:6], A)
    # angular velocity in track axes
    wg0 = A[0, 0] * qd[3] + A[0, 1] * qd[4] + A[0, 2] * qd[5]
    wg1 = A[1, 0] * qd[3] + A[1, 1] * qd[4] + A[1, 2] * qd[5]
    wg2 = A[2, 0] * qd[3] + A[2, 1] * qd[4] + A[2, 2] * qd[5]

    # local track frame of the irregular track: offsets (y_i, z_i), heading α = atan(y_i'), pitch
    # β = atan(z_i'); R = Rz(α)·Ry(-β) maps local to track axes (its first column is the local track
    # direction). Velocities, axle and forces are transformed with the same R, so the work of the
    # contact forces on the body is the work booked in the local frame.
    irr_val = work[0:4]
    irregularity_at(irr, params[P_IRR_X0], params[P_IRR_DX], int(params[P_IRR_N]), q[0], irr_val)
    alpha = math.atan(irr_val[1])
    beta = math.atan(irr_val[3])
    ca = math.cos(alpha)
    sa = math.sin(alpha)
    cb = math.cos(beta)
    sb = math.sin(beta)
    y_rel = q[1] - irr_val[0] - params[P_TRACK_Y]
    z_rel = q[2] - irr_val[2] - params[P_TRACK_Z]
    ax, ay, az = _to_local(ca, sa, cb, sb, A[0, 1], A[1, 1], A[2, 1])
    roll = math.asin(max(-1.0, min(1.0, az)))
    yaw = math.atan2(-ax, ay)
    vel = work[4:7]
    vel[0], vel[1], vel[2] = _to_local(ca, sa, cb, sb, qd[0], qd[1] - params[P_TRACK_VY], qd[2] - params[P_TRACK_VZ])
    om = work[7:10]
    om[0], om[1], om[2] = _to_local(ca, sa, cb, sb, wg0, wg1, wg2)
    frame_rate = V * params[P_KAPPA]  # turning rate of the track frame about its normal [rad/s]
    om[2] += frame_rate

    # --- issue 11: the wheel surface r(s, τ); spin angle of the body about its axle -----------------
    spin = 0.0
    if surface is not None:
        spin = _sf.spin_angle(A, ca, sa, cb, sb, yaw, roll)
    # ------------------------------------------------------------------------------------------------
    rec[R_Y] = y_rel
    rec[R_YAW] = yaw
    rec[R_ROLL] = roll
    rec[R_Z] = q[2]
    rec[R_SPIN] = qd[4]
    rec[R_TRACK_Y] = irr_val[0]
    rec[R_TRACK_Z] = irr_val[2]
    half_w = 0.5 * abs(params[P_WIDENING])  # issue 9 item 5: the wheels meet their rails at y ∓ w/2
    if y_rel - half_w < params[P_YMIN] or y_rel + half_w > params[P_YMAX]:
        rec[R_OUT_OF_TABLE] = 1.0

    # force and torque accumulators in local axes
    f0 = 0.0
    f1 = 0.0
    f2 = 0.0
    t0 = 0.0
    t1 = 0.0
    t2 = 0.0
    p_patch = 0.0
    p_normal = 0.0
    p_wear = 0.0  # wear volume rate of the patches [m³/s] (only evaluated when dt_deposit > 0)

    if params[P_CONTACT_ON] > 0.5:
        rigid = work[10:12]
        if params[P_YAW_N] > 1.5 or params[P_WIDENING] != 0.0:  # issue 9 item 5: (y, ψ) table, widening
            lookup_contact_curving(y_start, y_step, int(params[P_YAW_N]), params[P_YAW_STEP], roll_tab, elev_tab, data,
                                   y_rel, yaw, params[P_WIDENING], roll, z_rel, pats, rigid)
        else:
            lookup_contact_state(y_start, y_step, roll_tab, elev_tab, data, y_rel, roll, z_rel, pats, rigid)
        droll = roll - rigid[0]
        dz = z_rel - rigid[1]
        hz = work[14:18]
        flex = work[18:21]
        cr = work[21:24]
        rc = work[24:27]
        nrm = work[27:30]
        fs = work[30:34]
        sw = work[40:40 + _sf.NSW]  # issue 11: the surface at the contact
        for side in range(2):
            sigma = 1.0 if side == 0 else -1.0
            for p in range(2):
                pat = pats[side, p]
                pen = _penetration(pat, sigma, droll, dz)
                if surface is not None:  # issue 11: radial deviation of this wheel at the contact's (s, τ)
                    _sf.surface_at_contact(surface[0], side, node_s[side], pat[WHEEL_S], sigma, pat[ANGLE], spin,
                                           pat[X_PER_YAW] * yaw, -pat[POS_Z], roll, sw)
                    pen += sw[_sf.SW_DR] * sw[_sf.SW_NPEN]
                out = patch_out[side, p]
                out[O_WHEEL_Y] = pat[WHEEL_Y]
                out[O_RAIL_Y] = pat[RAIL_Y]
                out[O_WHEEL_S] = pat[WHEEL_S]
                out[O_PEN] = pen
                if pen <= 0.0:
                    continue
                hertz_from_approach_kernel(pen, pat[CURV_A], pat[CURV_B], params[P_E_STAR], hz)
                n_h = hz[0]
                a = hz[1]
                b = hz[2]
                if n_h <= 0.0 or a <= 0.0 or b <= 0.0:
                    continue
                sd = math.sin(pat[ANGLE])
                cd = math.cos(pat[ANGLE])
                nrm[0] = 0.0
                nrm[1] = -sigma * sd
                nrm[2] = cd
                # contact point relative to the axle centre (local track axes)
                rc[0] = pat[X_PER_YAW] * yaw
                rc[1] = pat[POS_Y]
                rc[2] = pat[POS_Z]
                if surface is not None:  # issue 11: the contact point (rolling radius) moves with Δr
                    rc[1] += sw[_sf.SW_DR] * sw[_sf.SW_DY]
                    rc[2] += sw[_sf.SW_DR] * sw[_sf.SW_DZ]
                # penetration rate = -(normal velocity of the wheel material point), rail at rest
                vn = ((vel[0] + om[1] * rc[2] - om[2] * rc[1]) * nrm[0]
                      + (vel[1] + om[2] * rc[0] - om[0] * rc[2]) * nrm[1]
                      + (vel[2] + om[0] * rc[1] - om[1] * rc[0]) * nrm[2])
                pen_rate = -vn
                if surface is not None:  # issue 11: the deviation passing the contact at the spin rate
                    pen_rate += qd[4] * sw[_sf.SW_DR_TAU] * sw[_sf.SW_NPEN]
                k_lin = HERTZ_STIFFNESS_FACTOR * n_h / pen
                c_n = 2.0 * params[P_ZETA] * math.sqrt(k_lin * params[P_MASS_PER_WHEEL])
                n_tot = n_h + c_n * pen_rate
                if n_tot < 0.0:
                    n_tot = 0.0
                if n_tot > CONTACT_FORCE_LIMIT * n_h:  # bound the damping force by the Hertz force
                    n_tot = CONTACT_FORCE_LIMIT * n_h
                p_normal += n_tot * pen_rate
                creepage_kernel(vel, om, rc, nrm, V, cr)
                xi = cr[0]
                eta = cr[1]
                phi = cr[2]
                flexibility_kernel(a, b, params[P_SHEAR], params[P_POISSON], flex)
                mu = params[P_FRICTION]
                wear_factor = 1.0
                if params[P_FLANGE_ANGLE] > 0.0:  # issue 10: μ and wear factor per patch (lubricated flange)
                    mu, wear_factor = patch_friction(pat[ANGLE], mu, params[P_FLANGE_FRICTION],
                                                     params[P_FLANGE_ANGLE], params[P_FLANGE_BLEND],
                                                     params[P_FLANGE_WEAR_FACTOR])
                fastsim_kernel(a, b, n_tot, xi, eta, phi, mu, flex[0], flex[1], flex[2], V,
                               nx, nyc, bound, px, py, pd, strip_power, fs)
                fx = fs[0]
                fy = fs[1]
                mz = fs[2]
                # t1 = (1, 0, 0), t2 = n x t1 = (0, n_z, -n_y)
                g0 = fx
                g1 = fy * nrm[2] + n_tot * nrm[1]
                g2 = -fy * nrm[1] + n_tot * nrm[2]
                f0 += g0
                f1 += g1
                f2 += g2
                t0 += rc[1] * g2 - rc[2] * g1 + mz * nrm[0]
                t1 += rc[2] * g0 - rc[0] * g2 + mz * nrm[1]
                t2 += rc[0] * g1 - rc[1] * g0 + mz * nrm[2]
                p_patch += fs[3]
                out[O_N] = n_tot
                out[O_FX] = fx
                out[O_FY] = fy
                out[O_MZ] = mz
                out[O_XI] = xi
                out[O_ETA] = eta
                out[O_PHI] = phi
                out[O_POWER] = fs[3]
                out[O_A] = a
                out[O_B] = b
                if dt_deposit > 0.0:
                    wear_rate = patch_wear(int(params[P_WEAR_LAW]), wear_factor * params[P_WEAR_BETA],
                                           params[P_WEAR_SEVERE_PD],
                                           params[P_WEAR_SEVERE_FACTOR], params[P_WEAR_DENSITY],
                                           params[P_WEAR_HARDNESS], wear_factor * params[P_WEAR_KA],
                                           wear_factor * params[P_WEAR_KB], wear_factor * params[P_WEAR_KC],
                                           wear_factor * params[P_WEAR_KD], a, b, n_tot,
                                           mu, bound, V, nx, nyc, px, py, pd, strip_wear)
                    # line energy and line wear onto the wheel nodes in one walk (issue 13; bit for bit the
                    # two deposit_line_energy calls of before). The wear strips' sum is the patch total, so
                    # the wear's scale is exactly 1
                    _deposit_pair(node_s[side], pat[WHEEL_S], sigma, b, nyc, strip_power, fs[3], strip_wear,
                                  wear_rate, dt_deposit, deposit[side], deposit_wear[side])
                    if wear_rate > 0.0:
                        p_wear += wear_rate
                    # rail side: the same patch energy and wear onto the rail profile nodes (own helper)
                    _deposit_rail(rail_nodes[side], rail_dep[side], pat[RAIL_Y], sigma, b, nyc, strip_power,
                                  fs[3], strip_wear, wear_rate, dt_deposit)
                    if surface is not None:  # issue 11: the same deposits per (s, τ) cell
                        half_tau = a / (-rc[2])
                        _sf.deposit_surface(node_s[side], pat[WHEEL_S], sigma, b, nyc, strip_power, fs[3],
                                            dt_deposit, sw[_sf.SW_TAU], half_tau, surface[3], surface[1][side])
                        if wear_rate > 0.0:
                            _sf.deposit_surface(node_s[side], pat[WHEEL_S], sigma, b, nyc, strip_wear, wear_rate,
                                                dt_deposit, sw[_sf.SW_TAU], half_tau, surface[3],
                                                surface[2][side])

    # the turning track frame's work on the contacts: the creepages used omega + V kappa n
    p_frame = -frame_rate * t2
    # rotate contact force/torque back to track axes
    F0, F1, F2 = _to_track(ca, sa, cb, sb, f0, f1, f2)
    T0, T1, T2 = _to_track(ca, sa, cb, sb, t0, t1, t2)
    # suspension to the frame moving along the ideal track, and the axle load
    F1 += -params[P_KY] * q[1] - params[P_CY] * qd[1]
    # yaw spring/damper: torque conjugate to psi = atan2(-a_x, a_y) of the axle a (no work on the spin):
    # T = -(k psi + c psi_dot) (a x grad psi), psi_dot = omega . (a x grad psi)
    gx = A[0, 1]
    gy = A[1, 1]
    gz = A[2, 1]
    rho2 = gx * gx + gy * gy
    ux = -gz * gx / rho2
    uy = -gz * gy / rho2
    yaw_abs = math.atan2(-gx, gy)
    yaw_rate = wg0 * ux + wg1 * uy + wg2
    m_yaw = -params[P_KPSI] * yaw_abs - params[P_CPSI] * yaw_rate
    T0 += m_yaw * ux
    T1 += m_yaw * uy
    T2 += m_yaw
    F2 -= params[P_WEIGHT]
    F1 += params[P_LOAD_Y]
    p_damp = params[P_CY] * qd[1] * qd[1] + params[P_CPSI] * yaw_rate * yaw_rate
    e_el = (0.5 * params[P_KY] * q[1] * q[1] + 0.5 * params[P_KPSI] * yaw_abs * yaw_abs
            - params[P_LOAD_Y] * q[1])

    gen[0] = F0
    gen[1] = F1
    gen[2] = F2
    # torque in the body frame: A^T T
    gen[3] = A[0, 0] * T0 + A[1, 0] * T1 + A[2, 0] * T2
    gen[4] = A[0, 1] * T0 + A[1, 1] * T1 + A[2, 1] * T2
    gen[5] = A[0, 2] * T0 + A[1, 2] * T1 + A[2, 2] * T2
    rec[R_P_PATCH] = p_patch
    rec[R_P_DAMP] = p_damp
    rec[R_P_NORMAL] = p_normal
    rec[R_P_FRAME] = p_frame
    rec[R_WEAR_RATE] = p_wear
    rec[R_F_LATERAL] = f1
    rec[R_F_VERTICAL] = f2
    rec[R_E_ELASTIC] = e_el
    total = 0.0
    for i in range(6):
        total += gen[i]
    rec[R_FINITE] = 1.0 if math.isfinite(total) and math.isfinite(p_patch) else 0.0
    if ledger[L_ACTIVE] > 0.5:
        w = RK44_B[stage] * ledger[L_H]
        dv = ledger[L_VG] - qd[0]
        x_guide = ledger[L_XG] + ledger[L_VG] * RK44_C[stage] * ledger[L_H]
        f_tow = params[P_KTOW] * (x_guide - q[0]) + params[P_CTOW] * dv
        ledger[L_E_TOW] += w * f_tow * ledger[L_VG]
        ledger[L_E_PATCH] += w * p_patch
        ledger[L_E_FRAME] += w * p_frame
        ledger[L_V_WEAR] += dt_deposit * p_wear  # the deposit's weight (= w with "stages")
        ledger[L_E_DAMP] += w * (p_damp + p_normal + params[P_CTOW] * dv * dv)
        if stage == 0 and rec[R_OUT_OF_TABLE] != 0.0:
            ledger[L_OUT_OF_TABLE] = 1.0
        ledger[L_CALLS] += 1.0


def _guard_cache() -> None:
    from ._cache_guard import check

    check(wheelset_force_kernel)


_guard_cache()
