"""Run-time check of the RK44 step against the creep modes the run really met (docs/dynamics.md, "Step guard").

The step rule (railwear/dynamics/stepsize.py) sizes the step from the modes linearised at the STATIC
contact patch. A creep mode's rate grows with the creep stiffness of the patches (Kalker's linear theory,
per wheel f11 = G a b C11, f22 = G a b C22, ∝ N^(2/3) at a fixed geometry), so a heavier wheel or a
contact that moves onto a larger patch raises it. Beyond RK4's real-axis limit the mode is unstable and,
because creep saturation bounds it, the run ends without any failure but with wrong forces and deposits
(measured: models/manchester_r600.toml at 0.4 ms, +35 % frictional power; manchester_r1200.toml at 0.5 ms,
+50 % peak lateral force; docs/dynamics.md "Solver and step size"). This module checks a finished run.

How. Every overdamped mode of the step rule whose rate depends on the creep coefficients is affine in
them: the wheelset's creep modes 2 f/(m V) (``stepsize.OVERDAMPED_MODES``, which take the mean of the
wheelset's two wheels) and the flexible track's lateral creep damper (c + f22/V)/m_rail (one rail, its
own wheel). :func:`creep_rate_model` takes that affine form from the builder's own rate function. At each
output row the rates are evaluated with the recorded patches' coefficients, and RK4's amplification of a
real mode, R(z) = 1 + z + z²/2 + z³/6 + z⁴/24 at z = −λh, is applied over the row's steps. The largest
growth over any stretch of the run (the running log-sum reset at zero: Page's CUSUM, Biometrika 1954) is
the factor by which a perturbation of that mode grows with the rates frozen at each row.

Two stages, so that a safe run costs almost nothing:
1. Kalker's linear f11, f22 of each loaded patch (from its recorded semi-axes), times the FASTSIM grid's
   own unsaturated slope over them (``grid_factor``, 1.065 at 16 × 16). They bound the tangent stiffness
   from above, so if no row takes any mode beyond RK4's limit no perturbation can grow; done.
2. Otherwise, for the wheelsets that went beyond it, FASTSIM's own tangent stiffnesses −∂Fx/∂ξ, −∂Fy/∂η at
   the recorded creepages (saturation lowers them: a flange patch in heavy slip is far less stiff than its
   linear f11), with the larger of the tread and flange μ (the stiffer tangent).

A growth above GROWTH_LIMIT stops the run with a SimulationError naming the mode, the wheel, the time and
the step. Not covered: the oscillatory modes (the Hertz springs, ω ∝ N^(1/6), keep the margin
1/OSCILLATORY_SAFETY of the rule) and the reduced wheelset model.
"""

from __future__ import annotations

import math
from typing import Callable, NamedTuple

import numpy as np

from .stepsize import OVERDAMPED, OVERDAMPED_MODES, mode_kind

# Factor by which a frozen-coefficient perturbation of a creep mode may grow over a stretch of the run
# before the run is stopped. Measured with this module (2.5 s from s = 0, the tangent window of
# benchmarks/study_step_size.py, and 2 s in the arcs; docs/dynamics.md "Step guard", 2026-12-17): the default
# steps give 1 (no row beyond the limit); steps the study found accurate 54 (r1200 at 0.4 ms) and 3.0e3 (r600
# at 0.333 ms); the steps it found wrong 4.4e3 (r1200 at 0.5 ms: +2 % power, +50 % peak lateral force, a
# transient) and 1.6e86 (r600 at 0.4 ms: +35 % power, unstable throughout). The limit stops a mode that is
# unstable for a sustained stretch and lets transients of a few rows pass: a backstop, not an accuracy check.
GROWTH_LIMIT = 1.0e6


class CreepRateModel(NamedTuple):
    """Affine rates λ = base + per_f11·f11 + per_f22·f22 [1/s] of the overdamped modes whose rate depends on
    the creep coefficients f11, f22 [N] per wheel; ``wheelset_mode``: the mode takes the mean of the
    wheelset's two wheels (else each wheel its own); ``static_f11``/``static_f22``: those of the step rule
    [N]; the contact numbers for FASTSIM's tangent: G [Pa], ν, μ, cells along x / across, bound (0
    elliptic, 1 parabolic), speed [m/s]; ``grid_factor``: FASTSIM's unsaturated slope on that grid over
    Kalker's coefficient (the discretised linear force: 1.065 at 16 × 16, 1.134 at 8 × 8; the same for
    f11 and f22 and any a/b)."""

    names: tuple
    wheelset_mode: np.ndarray
    base: np.ndarray
    per_f11: np.ndarray
    per_f22: np.ndarray
    static_f11: float
    static_f22: float
    shear_modulus: float
    poisson_ratio: float
    friction: float
    cells_x: int
    cells_y: int
    bound: float
    speed: float
    grid_factor: float = 1.0


class StepGrowth(NamedTuple):
    """The largest frozen-coefficient growth [-] of a creep mode over a stretch of a run (1.0: none) and
    where that stretch ended: ``mode`` (name, "" none), ``wheel`` (2·wheelset + side, side 0 left / 1
    right; -1 none), ``time`` [s] (absolute; nan none); ``largest_lambda_h``: the largest λh met [-];
    ``tangent``: whether FASTSIM's tangent stiffness was needed (stage 2 of the module docstring)."""

    growth: float
    mode: str
    wheel: int
    time: float
    largest_lambda_h: float
    tangent: bool = False


NO_GROWTH = StepGrowth(1.0, "", -1, math.nan, 0.0)
RK4_REAL_LIMIT = 2.785  # |λh| where RK4's amplification of a real mode reaches 1 (Hairer & Wanner II, IV.2)
# the patch on which creep_rate_model measures the grid factor: semi-axes [m], normal load [N], creepage [-]
# (a round wheel-rail patch; at 1e-6 FASTSIM is linear, so the factor does not depend on these numbers)
GRID_PATCH = (5.0e-3, 8.0e4, 1.0e-6)


def creep_rate_model(rates_at: Callable[[float, float], dict], f11: float, f22: float, params) -> CreepRateModel:
    """The affine form of ``rates_at(f11, f22)`` [1/s] (a builder's mode rates with per-wheel Kalker
    coefficients f11, f22 [N]) for its overdamped modes that depend on them; ``f11``, ``f22``: the static
    ones [N]; ``params``: one wheelset's kernel parameters (railwear.dynamics._kernels P_*)."""
    from . import _kernels as K

    if not (math.isfinite(f11) and f11 > 0 and math.isfinite(f22) and f22 > 0):
        raise ValueError(f"f11, f22: expected static creep coefficients > 0 N, got {f11!r}, {f22!r}")
    r0, r1, r2 = rates_at(0.0, 0.0), rates_at(f11, 0.0), rates_at(0.0, f22)
    names = tuple(n for n in r0 if mode_kind(n) == OVERDAMPED and (r1[n] != r0[n] or r2[n] != r0[n]))
    friction = float(params[K.P_FRICTION])
    if params[K.P_FLANGE_ANGLE] > 0.0:  # a flange friction state: the stiffer tangent of the two μ
        friction = max(friction, float(params[K.P_FLANGE_FRICTION]))
    model = CreepRateModel(
        names, np.array([n in OVERDAMPED_MODES for n in names], dtype=bool), np.array([r0[n] for n in names]),
        np.array([(r1[n] - r0[n]) / f11 for n in names]), np.array([(r2[n] - r0[n]) / f22 for n in names]),
        float(f11), float(f22), float(params[K.P_SHEAR]), float(params[K.P_POISSON]), friction,
        int(params[K.P_NX]), int(params[K.P_NY]), float(params[K.P_BOUND]), float(params[K.P_SPEED]))
    # the grid's unsaturated slope against Kalker's coefficient, on a round patch far below saturation
    one = np.ones((1, 1))
    semi, load, creep = GRID_PATCH
    lin11, _ = wheel_creep_coefficients(load * one, semi * one, semi * one, model.shear_modulus, model.poisson_ratio)
    tan11, _ = wheel_creep_tangents(load * one, semi * one, semi * one, creep * one, 0.0 * one, 0.0 * one, model)
    return model._replace(grid_factor=float(tan11[0] / lin11[0]))


def rk4_real_amplification(x):
    """|R(−x)| of classical RK4 for a real mode with λh = −x (x ≥ 0): |1 − x + x²/2 − x³/6 + x⁴/24|, which
    is 1 at x = 0 and at x = 2.785 and below 1 between (Hairer & Wanner, Solving ODEs II, fig. IV.2.1)."""
    x = np.asarray(x, dtype=float)
    return np.abs(1.0 - x + x * x / 2.0 - x**3 / 6.0 + x**4 / 24.0)


def _validate_patches(normal, a, b):
    normal, a, b = (np.asarray(v, dtype=float) for v in (normal, a, b))
    if not (normal.shape == a.shape == b.shape and normal.ndim >= 1):
        raise ValueError(f"normal, a, b: expected arrays of one shape (..., patches), got {normal.shape}, "
                         f"{a.shape}, {b.shape}")
    return normal, a, b


def wheel_creep_coefficients(normal, a, b, shear_modulus: float, poisson_ratio: float):
    """Per-wheel Σ over loaded patches of Kalker's f11 = G a b C11 and f22 = G a b C22 [N] (Kalker 1982,
    the coefficients of railwear.contact), from arrays (..., p) of the patches' normal force [N] and
    semi-axes [m]; returns two arrays of shape (...)."""
    from ._step_guard_kernels import wheel_creep_sums

    normal, a, b = _validate_patches(normal, a, b)
    if not (shear_modulus > 0 and 0 <= poisson_ratio < 0.5):
        raise ValueError(f"shear_modulus, poisson_ratio: expected > 0 Pa and in [0, 0.5), got {shear_modulus!r}, "
                         f"{poisson_ratio!r}")
    lead, p = normal.shape[:-1], normal.shape[-1]
    f11, f22 = np.empty(int(np.prod(lead))), np.empty(int(np.prod(lead)))
    wheel_creep_sums(np.ascontiguousarray(normal.reshape(-1, p)), np.ascontiguousarray(a.reshape(-1, p)),
                     np.ascontiguousarray(b.reshape(-1, p)), float(shear_modulus), float(poisson_ratio), f11, f22)
    return f11.reshape(lead), f22.reshape(lead)


def wheel_creep_tangents(normal, a, b, xi, eta, phi, model: CreepRateModel):
    """Per-wheel Σ over loaded patches of FASTSIM's tangent stiffnesses −∂Fx/∂ξ, −∂Fy/∂η [N] at the
    creepages ξ, η [-], φ [1/m] (arrays (..., p) as :func:`wheel_creep_coefficients`), with the contact
    numbers of ``model``; below saturation they equal FASTSIM's linear f11, f22 (Kalker 1982)."""
    from ._step_guard_kernels import wheel_creep_tangents as kernel

    normal, a, b = _validate_patches(normal, a, b)
    xi, eta, phi = (np.asarray(v, dtype=float) for v in (xi, eta, phi))
    if not xi.shape == eta.shape == phi.shape == normal.shape:
        raise ValueError(f"xi, eta, phi: expected the shape {normal.shape} of normal, got {xi.shape}, "
                         f"{eta.shape}, {phi.shape}")
    lead, p = normal.shape[:-1], normal.shape[-1]
    nx, ny = model.cells_x, model.cells_y
    f11, f22 = np.empty(int(np.prod(lead))), np.empty(int(np.prod(lead)))
    flat = [np.ascontiguousarray(v.reshape(-1, p)) for v in (normal, a, b, xi, eta, phi)]
    kernel(*flat, model.friction, model.shear_modulus, model.poisson_ratio, model.speed, nx, ny, model.bound,
           np.empty((ny, nx)), np.empty((ny, nx)), np.empty((ny, nx)), np.empty(ny), np.empty(4), np.empty(3),
           f11, f22)
    return f11.reshape(lead), f22.reshape(lead)


def _rates(model: CreepRateModel, f11, f22):
    """λ (nt, nw, 2, modes) [1/s] from per-wheel coefficients (nt, nw, 2) [N]."""
    use11 = np.where(model.wheelset_mode[None, None, None, :], f11.mean(axis=2, keepdims=True)[..., None],
                     f11[..., None])
    use22 = np.where(model.wheelset_mode[None, None, None, :], f22.mean(axis=2, keepdims=True)[..., None],
                     f22[..., None])
    return model.base + model.per_f11 * use11 + model.per_f22 * use22


def step_growth(model: CreepRateModel, time_step: float, steps_per_row, f11, f22, times,
                tangent: bool = False) -> StepGrowth:
    """The largest growth (:class:`StepGrowth`) of a creep mode over a run at ``time_step`` [s], from the
    per-wheel coefficients ``f11``, ``f22`` (nt, n_wheelsets, 2) [N] at the rows ``times`` (nt,) [s];
    ``steps_per_row`` (nt,): the RK44 steps each row stands for (those since the row before)."""
    f11, f22 = np.asarray(f11, dtype=float), np.asarray(f22, dtype=float)
    if not model.names or f11.size == 0:
        return NO_GROWTH
    x = time_step * _rates(model, f11, f22)  # (nt, nw, 2, modes)
    log_r = np.asarray(steps_per_row, dtype=float)[:, None, None, None] * np.log(
        np.maximum(rk4_real_amplification(x), np.finfo(float).tiny))
    running = np.zeros(x.shape[1:])
    best, where = 0.0, None
    for k in range(x.shape[0]):
        running = np.maximum(running + log_r[k], 0.0)
        j = np.unravel_index(int(np.argmax(running)), running.shape)
        if running[j] > best:
            best, where = float(running[j]), (k, j)
    if where is None:
        return StepGrowth(1.0, "", -1, math.nan, float(x.max()), tangent)
    k, (ws, side, mode) = where
    return StepGrowth(math.exp(min(best, 700.0)), model.names[mode], int(2 * ws + side), float(times[k]),
                      float(x.max()), tangent)


def growth_message(growth: StepGrowth, time_step: float, model: CreepRateModel, what: str) -> str:
    """The SimulationError text of a growth beyond GROWTH_LIMIT (``what``: "wheelset", "vehicle")."""
    j = growth.wheel
    i = model.names.index(growth.mode)
    lam_static = model.base[i] + model.per_f11[i] * model.static_f11 + model.per_f22[i] * model.static_f22
    return (f"{what} simulation: the RK44 step {time_step * 1e3:.4g} ms is beyond the stability limit of the "
            f"'{growth.mode}' mode as the run met it (λh up to {growth.largest_lambda_h:.3g}; RK4's real-axis "
            f"limit is {RK4_REAL_LIMIT}; λh = {time_step * lam_static:.3g} at the static patch): a perturbation "
            f"grew {growth.growth:.3g}-fold (limit {GROWTH_LIMIT:.0e}) up to t = {growth.time:.6g} s on wheelset "
            f"{j // 2}, {'left' if j % 2 == 0 else 'right'} wheel; its forces and deposits would be wrong "
            f"without any other failure. Use a smaller step ([simulation].time_step_s; 0 = the automatic one)")


def check_step_growth(model: CreepRateModel | None, time_step: float, patches, times, what: str) -> StepGrowth:
    """Check a finished run (module docstring). ``patches``: the recorded patch outputs (nt, [nw,] 2 sides,
    2 patches, NPOUT) of railwear.dynamics._kernels (O_N, O_A, O_B, O_XI, O_ETA, O_PHI used); ``times``
    (nt,) [s] their rows. Returns the :class:`StepGrowth`; raises railwear.dynamics.SimulationError when
    the growth exceeds GROWTH_LIMIT."""
    from . import _kernels as K
    from .result import SimulationError

    if model is None or len(times) == 0 or not model.names:
        return NO_GROWTH
    pat = np.asarray(patches, dtype=float)
    if pat.ndim == 4:  # the single wheelset: one wheelset axis
        pat = pat[:, None]
    t = np.asarray(times, dtype=float)
    steps = np.zeros(t.shape[0])  # the first row is the run's start: no step led to it
    steps[1:] = np.maximum(np.round(np.diff(t) / time_step), 0.0)
    f11, f22 = wheel_creep_coefficients(pat[..., K.O_N], pat[..., K.O_A], pat[..., K.O_B], model.shear_modulus,
                                        model.poisson_ratio)
    f11, f22 = model.grid_factor * f11, model.grid_factor * f22  # FASTSIM's unsaturated slope: the upper bound
    x = time_step * _rates(model, f11, f22)
    beyond = (x > RK4_REAL_LIMIT).any(axis=(0, 2, 3))  # (nw,)
    if not beyond.any():  # stage 1: the linear bound never crosses the limit, so |R| <= 1 on every row
        return StepGrowth(1.0, "", -1, math.nan, float(x.max()))
    sel = pat[:, beyond]
    f11[:, beyond], f22[:, beyond] = wheel_creep_tangents(
        sel[..., K.O_N], sel[..., K.O_A], sel[..., K.O_B], sel[..., K.O_XI], sel[..., K.O_ETA], sel[..., K.O_PHI],
        model)
    growth = step_growth(model, time_step, steps, f11, f22, t, tangent=True)
    if growth.growth > GROWTH_LIMIT:
        raise SimulationError(growth_message(growth, time_step, model, what))
    return growth
