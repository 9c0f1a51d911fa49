"""The reduced wheelset's constraint functions from the contact table (docs/dynamics.md, "The reduced wheelset
model"): the static Hertz balance at every node (``static_loads``: z_c(y), φ_c(y), the patch loads, the
lateral force of the normal contacts and its potential), the node slopes that do not difference across a
contact jump (``node_slopes``), the lateral range where the balance is solved (``valid_range``) and the rows
beyond it that the force kernel reads (``extend_valid_range``), and the
gravitational stiffness for the step (``reduced_mode_rates``). The kernels are in _reduced_static.py; the
Exudyn system that uses these in railwear/dynamics/reduced.py.
"""

from __future__ import annotations

import math

import numpy as np

from . import _reduced_kernels as R
from ._reduced_static import interval_jumps

# amplitude of the gravitational-stiffness secant [m]: EN 15302's 3 mm reference amplitude (the tread; on
# the flange the constraint is a wall the reduced model does not claim to resolve, docs/dynamics.md)
GRAVITY_MODE_AMPLITUDE_M = 3.0e-3
# modes of the elastic wheelset that the reduced model does not have (railwear.dynamics.stepsize)
_ELIMINATED = ("spin (longitudinal creep)", "longitudinal creep", "vertical Hertz", "roll Hertz")
STATIC_VALID_RESIDUAL = 1e-6  # relative residual of a table node's static balance that counts as solved
KEY = "[simulation].wheelset_model"  # the model key that chooses the reduced wheelset


def static_loads(table, weight: float, e_star: float) -> np.ndarray:
    """(ny, NSTAT) static Hertz equilibrium at every node of the packed table (fields R.S_*): the
    constraint functions z_c(y), φ_c(y) with their node slopes (``node_slopes``), the normal loads and
    semi-axes of the four patch slots, and the potential U of the lateral motion with its node slopes.

    The lateral force is that of the static normal contact forces, F_y = Σ N n_y, at every node: what the
    elastic wheelset feels once its height and roll have settled (it applies N n, docs/dynamics.md). U is
    -∫ F_y dy by the trapezoid rule from the centre node, where it equals the static energy
    W z_c + Σ (2/5) N δ; so the kernel's cubic Hermite interpolation of U with the node slopes -F_y gives
    exactly the linear interpolation of F_y between nodes. The static energy itself is not a potential of
    F_y: the Hertz approach depends on the contact's curvatures, so where the contact point jumps the energy
    jumps (by 0.9 J between the nodes at 0.2 and 0.3 mm on new S1002/60E1 1:40: a spurious well of the
    lateral motion), and elsewhere its slope differs from -F_y by the curvatures' change (6-8 % at
    y = 0.4-0.7 mm).
    """
    for name, value in (("weight", weight), ("e_star", e_star), ("table.y_step", getattr(table, "y_step", None))):
        if not (isinstance(value, (int, float, np.floating)) and math.isfinite(value) and value > 0.0):
            raise ValueError(f"{name}: expected a finite positive number, got {value!r}")
    if np.asarray(table.data).ndim != 4 or np.asarray(table.data).shape[0] < 2:
        raise ValueError(f"table.data: expected a packed contact table (ny >= 2, 2, 2, NFIELD), got shape "
                         f"{np.asarray(table.data).shape}")
    out = np.zeros((np.asarray(table.data).shape[0], R.NSTAT))
    R.static_loads_kernel(np.ascontiguousarray(table.roll, dtype=float),
                          np.ascontiguousarray(table.elevation, dtype=float),
                          np.ascontiguousarray(table.data, dtype=float), float(weight), float(e_star), out)
    step = float(table.y_step)
    jumps = np.zeros(max(out.shape[0] - 1, 0), dtype=bool)
    interval_jumps(np.ascontiguousarray(table.data, dtype=float), out, jumps)
    solved = out[:, R.S_RESIDUAL] < STATIC_VALID_RESIDUAL
    out[:, R.S_DZ] = node_slopes(out[:, R.S_Z], step, jumps, solved)
    out[:, R.S_DROLL] = node_slopes(out[:, R.S_ROLL], step, jumps, solved)
    # U from the centre node outwards, so that nodes beyond the valid range (flange climb, where the static
    # balance is not solved) do not reach the centre's values through the running sum's round-off
    slope = out[:, R.S_DU]
    k0 = int(np.argmin(np.abs(float(table.y_start) + step * np.arange(slope.size))))
    work = 0.5 * step * (slope[1:] + slope[:-1])  # ∫ of the linear F_y over each interval, negated
    u = np.empty(slope.size)
    u[k0] = out[k0, R.S_U]
    u[k0 + 1:] = u[k0] + np.cumsum(work[k0:])
    u[:k0] = u[k0] - np.cumsum(work[:k0][::-1])[::-1]
    out[:, R.S_U] = u
    return out


def node_slopes(values, step: float, jumps, solved=None) -> np.ndarray:
    """Node slopes of node values (n,) with spacing ``step`` [m]. Of a node's two intervals (one at an end
    node) those reaching a node with ``solved`` (n,) False are not used. With both usable: the central
    difference, unless exactly one of them has ``jumps`` (n - 1,) True, then the other one's difference. With
    one usable: its difference, whether it jumps or not. With none: zero.

    Where the contact point jumps, the static Hertz approach jumps with it (z_c by 14 µm between the nodes
    at 0.2 and 0.3 mm on new S1002/60E1 1:40), and a difference across it would be a spurious slope of the
    constraint; the constraint's own jump is left to the cubic Hermite interpolation over that interval.
    Between two jump intervals the central difference is kept: on worn, conformal profiles the contact point
    moves by more than the jump threshold between nodes in whole runs of smooth z_c (39 such intervals inside
    ±6.2 mm on the elastic model's S1002 after 20,000 km), where a zero slope would be wrong. A node whose
    balance is not solved (Newton from the primary-patch guess does not converge: the band beyond the valid
    range, 6.3-7.7 mm on new S1002) must not be differenced into: on S1002 worn to 34,180 km by the reduced
    model the valid range's edge node had jump intervals on both sides, and the central difference reaching
    the unsolved node gave it dz_c/dy = -28 and dφ_c/dy = -43 rad/m, against 0.37 and 0.40 on its inner
    side, which drove a run out of the table (cb49ae3).
    """
    if not (isinstance(step, (int, float, np.floating)) and math.isfinite(step) and step > 0.0):
        raise ValueError(f"step: expected a finite positive node spacing [m], got {step!r}")
    values = np.asarray(values, dtype=float)
    jumps = np.asarray(jumps)
    n = values.size
    if jumps.shape != (max(n - 1, 0),) or jumps.dtype != bool:
        raise ValueError(f"jumps: expected {max(n - 1, 0)} boolean interval flags, got {jumps.dtype} of shape "
                         f"{jumps.shape}")
    solved = np.ones(n, dtype=bool) if solved is None else np.asarray(solved)
    if solved.shape != (n,) or solved.dtype != bool:
        raise ValueError(f"solved: expected {n} boolean node flags, got {solved.dtype} of shape {solved.shape}")
    out = np.zeros(n)
    if n < 2:
        return out
    d = np.diff(values) / step
    usable = solved[:-1] & solved[1:]
    # each node's left and right interval (none beyond the ends): its slope, whether usable, whether it jumps
    dl, dr = np.concatenate(([0.0], d)), np.concatenate((d, [0.0]))
    ul, ur = np.concatenate(([False], usable)), np.concatenate((usable, [False]))
    jl, jr = np.concatenate(([False], jumps)), np.concatenate((jumps, [False]))
    both = ul & ur
    central = both & (jl == jr)
    out[central] = 0.5 * (dl[central] + dr[central])
    take_left = (ul & ~ur) | (both & jr & ~jl)
    take_right = (ur & ~ul) | (both & jl & ~jr)
    out[take_left] = dl[take_left]
    out[take_right] = dr[take_right]
    return out


def valid_range(table, stat) -> tuple[float, float]:
    """The lateral range [m] around y = 0, grown outwards from the centre node, where the static balance is
    solved (relative residual < STATIC_VALID_RESIDUAL, both wheels loaded): beyond it (deep flange contact,
    where the flange's normal force tips the wheelset over the tread of the other wheel) Newton from the
    primary-patch guess does not converge (6.3-7.7 mm on new S1002/60E1 1:40; from 7.8 mm it converges again,
    on the flange-climb branch, which the range does not reach), the reduced model does not apply, and a
    run reaching it ends with status "left_table_range" and says so."""
    y = float(table.y_start) + float(table.y_step) * np.arange(stat.shape[0])
    ok = stat[:, R.S_RESIDUAL] < STATIC_VALID_RESIDUAL
    k0 = int(np.argmin(np.abs(y)))
    if not ok[k0]:
        raise ValueError(f"table: the static balance of the centred wheelset is not solved with both wheels "
                         f"loaded (residual {stat[k0, R.S_RESIDUAL]:.3g}); {KEY} = 'reduced' cannot run on it")
    lo = k0
    while lo > 0 and ok[lo - 1]:
        lo -= 1
    hi = k0
    while hi < len(y) - 1 and ok[hi + 1]:
        hi += 1
    return float(y[lo]), float(y[hi])


def extend_valid_range(stat, y_start: float, y_step: float, y_lo: float, y_hi: float) -> np.ndarray:
    """A copy of ``static_loads``' rows (ny, NSTAT) in which every node outside the valid range [y_lo, y_hi] [m]
    (``valid_range``) carries the nearer edge node's static loads, semi-axes, penetrations and slopes, and z_c,
    φ_c and U on the edge node's tangent lines (their node slopes are the edge's, so the kernel's cubic Hermite
    over the interval beyond the edge is exactly that line: the lateral force stays the edge's). The residual
    field is left as it is, so ``valid_range`` of the copy is the same range.

    Why: beyond the valid range the static balance is not solved (Newton does not converge, 6.3-7.7 mm on new
    S1002/60E1 1:40) and its rows hold what the last iterate left: at 6.3 mm z_c = -7.4 mm and a lateral force
    of 0.5 MN. The force kernel interpolates between the edge node and the next one, so a stage that reached
    0.05 mm beyond the edge felt -14.6 MN (measured on the nominal model) for one RK stage; only a step's first
    stage ends the run ("left_table_range"), so a step whose later stage grazed the edge went on with that
    impulse. With the tangent lines, and the patches looked up at y clamped to the valid range (the force
    kernel, so that the edge's loads sit in the edge's patches), it feels the edge, and the run still ends at
    the next first stage outside the range."""
    stat = np.asarray(stat, dtype=float)
    for name, value in (("y_step", y_step), ("y_start", y_start), ("y_lo", y_lo), ("y_hi", y_hi)):
        if not (isinstance(value, (int, float, np.floating)) and math.isfinite(value)):
            raise ValueError(f"{name}: expected a finite number [m], got {value!r}")
    if not y_step > 0.0:
        raise ValueError(f"y_step: expected a node spacing > 0 m, got {y_step!r}")
    if stat.ndim != 2 or stat.shape[1] != R.NSTAT:
        raise ValueError(f"stat: expected static_loads' rows (ny, {R.NSTAT}), got shape {stat.shape}")
    y = float(y_start) + float(y_step) * np.arange(stat.shape[0])
    k_lo = int(round((float(y_lo) - float(y_start)) / float(y_step)))
    k_hi = int(round((float(y_hi) - float(y_start)) / float(y_step)))
    if not (0 <= k_lo <= k_hi < stat.shape[0]) or abs(y[k_lo] - y_lo) > 1e-9 * y_step \
            or abs(y[k_hi] - y_hi) > 1e-9 * y_step:
        raise ValueError(f"y_lo, y_hi: expected two table nodes (valid_range), got {y_lo!r}, {y_hi!r}")
    out = stat.copy()
    for edge, rows in ((k_lo, np.arange(0, k_lo)), (k_hi, np.arange(k_hi + 1, stat.shape[0]))):
        if rows.size == 0:
            continue
        d = y[rows] - y[edge]
        out[rows] = stat[edge]
        out[rows, R.S_RESIDUAL] = stat[rows, R.S_RESIDUAL]
        for value, slope in ((R.S_Z, R.S_DZ), (R.S_ROLL, R.S_DROLL), (R.S_U, R.S_DU)):
            out[rows, value] = stat[edge, value] + stat[edge, slope] * d
    return out


def reduced_mode_rates(rates: dict, *, mass, stat, y_start, y_step) -> dict:
    """The elastic model's mode rates without the modes the constraints remove, plus the gravitational
    stiffness of the lateral potential U(y): ω = sqrt(k / m) with k the secant stiffness of the normal
    contacts' lateral force over ±GRAVITY_MODE_AMPLITUDE_M, k = (dU/dy(a) - dU/dy(-a)) / (2a) (a secant: the
    contact jumps make the node-to-node stiffness a series of steps, not a stiffness an oscillation sees).
    ``stat`` is ``static_loads`` of the table whose first node is at ``y_start`` [m] (spacing ``y_step``);
    ``mass`` [kg]. Until 2026-12-18 the stiffness was W times the curvature of z_c, read from a grid that
    started at the valid range's edge instead of the table's first node (5.8 mm off on S1002/60E1: 211 rad/s,
    30.7 rad/s read at the right nodes; from the lateral force 29.0 rad/s). The nominal model's step is set by
    its yaw spring, 237 rad/s, either way."""
    out = {k: v for k, v in rates.items() if k not in _ELIMINATED}
    y = y_start + y_step * np.arange(stat.shape[0])
    a = GRAVITY_MODE_AMPLITUDE_M
    if y[0] <= -a and a <= y[-1]:
        du = np.interp([-a, a], y, stat[:, R.S_DU])
        k = (du[1] - du[0]) / (2.0 * a)
        if k > 0:
            out["gravitational stiffness"] = math.sqrt(k / mass)
    return out
