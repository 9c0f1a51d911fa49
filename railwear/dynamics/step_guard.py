"""Run-time check of the RK44 step against the creep modes the run really met (docs/dynamics.md, "Step guard").

The step rule (railwear/dynamics/stepsize.py) sizes the step from the modes linearised at the STATIC
contact patch. A creep mode's rate grows with the creep stiffness of the patches (Kalker's linear theory,
per wheel f11 = G a b C11, f22 = G a b C22, ∝ N^(2/3) at a fixed geometry), so a heavier wheel or a
contact that moves onto a larger patch raises it. Beyond RK4's real-axis limit the mode is unstable and,
because creep saturation bounds it, the run ends without any failure but with wrong forces and deposits
(measured: models/manchester_r600.toml at 0.4 ms, +35 % frictional power; manchester_r1200.toml at 0.5 ms,
+50 % peak lateral force; docs/dynamics.md "Solver and step size"). This module checks a finished run.

How. Every overdamped mode of the step rule whose rate depends on the creep coefficients is affine in
them: the wheelset's creep modes 2 f/(m V) and the flexible track's lateral creep damper
(2c + 2 f22/V)/(2 m_y) of the rail pair under the wheelset. Each acts on the whole wheelset — both wheels'
creep forces on one body (the wheelset, or its one rail-pair node) — so the rule's per-wheel f stands
for the mean of the wheelset's two wheels, and so does the guard's. :func:`step_rate_model` takes the
affine form from the builder's own rate function. At each output row the rates are evaluated with the
recorded patches' coefficients, and RK4's amplification of a real mode, R(z) = 1 + z + z²/2 + z³/6 + z⁴/24
at z = −λh, is applied over the row's steps. The largest growth over any stretch of the run (the running
log-sum reset at zero: Page's CUSUM, Biometrika 1954) is the factor by which a perturbation of that mode
grows with the rates frozen at each row. The rows are the output rows (every ``output_interval``): a
spike shorter than a row is missed, one row stands for all its steps — a sampled check.

Two stages, so that a safe run costs almost nothing:
1. Kalker's linear f11, f22 of each loaded patch (from its recorded semi-axes), times the FASTSIM grid's
   own unsaturated slope over them (``grid_factor``, 1.065 at 16 × 16). They bound the tangent stiffness
   from above, so if no row takes any mode beyond RK4's limit no perturbation can grow; done.
2. Otherwise, for the wheelsets that went beyond it, FASTSIM's own tangent stiffnesses −∂Fx/∂ξ, −∂Fy/∂η at
   the recorded creepages (saturation lowers them: a flange patch in heavy slip is far less stiff than its
   linear f11), with the larger of the tread and flange μ (the stiffer tangent).

The Hertz modes (the oscillatory modes whose ω² is affine in the per-wheel contact stiffness k: vertical
and roll Hertz, the flexible track's "track mass on Hertz spring") are checked alongside, with k = Σ 1.5 N/δ
over a wheel's loaded patches (the kernel's linearised Hertz stiffness, N the recorded normal force with its
damping part, δ the penetration), the wheelset's mean, and RK4's amplification on the imaginary axis,
|R(iy)|² = 1 − y⁶/72 + y⁸/576 at y = ωh (> 1 beyond 2√2; the contact damping, which moves the mode off the
axis, is left out: the safe side).

A growth above GROWTH_LIMIT stops the run with a SimulationError naming the mode, the wheelset, the time and
the step; so does, first, a step beyond RK4's limit for any mode of the step rule at the static state (a
user's step: the Hertz modes can lose contact and fly before a perturbation has grown much). Only runs
that would end "ok" are checked; a run that left the contact table says so by its status, and its message
names a step beyond a static limit beside it (:func:`guarded_message`). The reduced wheelset
model (its creep modes; its Hertz modes are constrained away) is checked as well.
"""

from __future__ import annotations

import math
from typing import Callable, NamedTuple

import numpy as np

from .stepsize import OSCILLATORY, OVERDAMPED, mode_kind

# Factor by which a frozen-coefficient perturbation of a mode may grow over a stretch of the run before the
# run is stopped. Measured with this module (2.5 s from s = 0, the tangent window of
# benchmarks/study_step_size.py; docs/dynamics.md "Step guard", 2026-12-18): the default steps give 1 (no row
# beyond the limit); the steps that study found accurate 1 (r1200 at 0.4 ms) and 12 (r600 at 0.333 ms); the
# steps it found wrong 115 (r1200 at 0.5 ms: +2 % power, +50 % peak lateral force, a transient) and 1.6e86
# (r600 at 0.4 ms: +35 % power, unstable throughout, and beyond the limit at the static patch). 1e3 lies 80×
# above the accurate ones: a backstop against a mode unstable for a sustained stretch, not an accuracy check.
GROWTH_LIMIT = 1.0e3
RK4_REAL_LIMIT = 2.785  # |λh| where RK4's amplification of a real mode reaches 1 (Hairer & Wanner II, IV.2)
RK4_IMAGINARY_LIMIT = 2.0 * math.sqrt(2.0)  # ωh where it reaches 1 on the imaginary axis (the same figure)
# the patch on which step_rate_model measures the grid factor: semi-axes [m], normal load [N], creepage [-]
# (a round wheel-rail patch; at 1e-6 FASTSIM is linear, so the factor does not depend on these numbers)
GRID_PATCH = (5.0e-3, 8.0e4, 1.0e-6)
# relative tolerance of the check that a Hertz mode's ω² is affine in k (mode_rates: exact up to round-off)
AFFINE_TOLERANCE = 1e-9


class StepRateModel(NamedTuple):
    """The rates of a builder's modes that depend on the wheel-rail contact, in the affine forms the guard
    evaluates per output row (module docstring).

    Creep modes (overdamped): λ = base + per_f11·f11 + per_f22·f22 [1/s] with the creep coefficients f11,
    f22 [N] per wheel (the mean of the wheelset's two wheels); ``static_f11``/``static_f22`` those of the
    step rule [N].
    Hertz modes (oscillatory): ω² = hertz_base + hertz_per_k·k [1/s²] with the wheelset's mean per-wheel
    contact stiffness k [N/m]; ``static_k`` the rule's [N/m].
    Contact numbers for FASTSIM's tangent: G [Pa], ν, μ, cells along x / across, bound (0 elliptic, 1
    parabolic), speed [m/s]; ``grid_factor``: FASTSIM's unsaturated slope on that grid over Kalker's
    coefficient (the discretised linear force: 1.065 at 16 × 16, 1.134 at 8 × 8; the same for f11, f22 and
    any a/b)."""

    names: tuple
    base: np.ndarray
    per_f11: np.ndarray
    per_f22: np.ndarray
    static_f11: float
    static_f22: float
    hertz_names: tuple
    hertz_base: np.ndarray
    hertz_per_k: np.ndarray
    static_k: float
    shear_modulus: float
    poisson_ratio: float
    friction: float
    cells_x: int
    cells_y: int
    bound: float
    speed: float
    grid_factor: float = 1.0


class StepGrowth(NamedTuple):
    """The largest frozen-coefficient growth [-] of a mode over a stretch of a run (1.0: none) and where
    that stretch ended: ``mode`` (name, "" none), ``wheelset`` (its index, leading first; -1 none),
    ``time`` [s] (absolute; nan none); ``largest_lambda_h``: the largest |λ|h met over the creep and Hertz
    modes [-]; ``tangent``: whether FASTSIM's tangent stiffness was needed (stage 2)."""

    growth: float
    mode: str
    wheelset: int
    time: float
    largest_lambda_h: float
    tangent: bool = False


NO_GROWTH = StepGrowth(1.0, "", -1, math.nan, 0.0)
# log of the largest growth reported: exp(700) is near the largest double (a growth beyond it is reported as
# e^700; any such growth is far beyond GROWTH_LIMIT)
MAX_LOG_GROWTH = 700.0


def step_rate_model(rates_at: Callable[..., dict], f11: float, f22: float, params, k: float, *,
                    flange: bool = True) -> StepRateModel:
    """The affine forms (:class:`StepRateModel`) of ``rates_at(f11, f22, k)`` [1/s] (a builder's mode rates
    with per-wheel Kalker coefficients f11, f22 [N] and contact stiffness k [N/m]); ``f11``, ``f22``, ``k``:
    the static ones; ``params``: one wheelset's kernel parameters (railwear.dynamics._kernels P_*);
    ``flange``: whether they carry the flange friction slots (not the reduced model's)."""
    from . import _kernels as K

    for key, v in (("f11", f11), ("f22", f22), ("k", k)):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{key}: expected a static contact coefficient > 0, got {v!r}")
    r0, r1, r2 = rates_at(0.0, 0.0, k), rates_at(f11, 0.0, k), rates_at(0.0, f22, k)
    names = tuple(n for n in r0 if mode_kind(n) == OVERDAMPED and (r1[n] != r0[n] or r2[n] != r0[n]))
    h0, h1, h2 = rates_at(f11, f22, 0.0), rates_at(f11, f22, k), rates_at(f11, f22, 2.0 * k)
    hertz = tuple(n for n in h1 if mode_kind(n) == OSCILLATORY and h1[n] != h0.get(n, 0.0))
    for n in hertz:  # ω² affine in k: ω²(2k) - ω²(k) = ω²(k) - ω²(0)
        if abs(h2[n]**2 - 2.0 * h1[n]**2 + h0.get(n, 0.0)**2) > AFFINE_TOLERANCE * h2[n]**2:
            raise ValueError(f"rates_at: the mode {n!r} is not affine in the contact stiffness (ω²)")
    friction = float(params[K.P_FRICTION])
    if flange and params[K.P_FLANGE_ANGLE] > 0.0:  # a flange friction state: the stiffer tangent of the two μ
        friction = max(friction, float(params[K.P_FLANGE_FRICTION]))
    model = StepRateModel(
        names, np.array([r0[n] for n in names]),
        np.array([(r1[n] - r0[n]) / f11 for n in names]), np.array([(r2[n] - r0[n]) / f22 for n in names]),
        float(f11), float(f22), hertz, np.array([h0.get(n, 0.0)**2 for n in hertz]),
        np.array([(h1[n]**2 - h0.get(n, 0.0)**2) / k for n in hertz]), float(k),
        float(params[K.P_SHEAR]), float(params[K.P_POISSON]), friction, int(params[K.P_NX]), int(params[K.P_NY]),
        float(params[K.P_BOUND]), float(params[K.P_SPEED]))
    # the grid's unsaturated slope against Kalker's coefficient, on a round patch far below saturation
    one = np.ones((1, 1))
    semi, load, creep = GRID_PATCH
    lin11, _ = wheel_creep_coefficients(load * one, semi * one, semi * one, model.shear_modulus, model.poisson_ratio)
    tan11, _ = wheel_creep_tangents(load * one, semi * one, semi * one, creep * one, 0.0 * one, 0.0 * one, model)
    return model._replace(grid_factor=float(tan11[0] / lin11[0]))


def rk4_real_amplification(x):
    """|R(−x)| of classical RK4 for a real mode with λh = −x (x ≥ 0): |1 − x + x²/2 − x³/6 + x⁴/24|,
    which is 1 at x = 0 and at x = 2.785 and below 1 between (Hairer & Wanner, Solving ODEs II, fig. IV.2.1)."""
    x = np.asarray(x, dtype=float)
    return np.abs(1.0 - x + x * x / 2.0 - x**3 / 6.0 + x**4 / 24.0)


def rk4_imaginary_amplification(y):
    """|R(iy)| of classical RK4 for an undamped oscillatory mode with ωh = y: sqrt(1 − y⁶/72 + y⁸/576),
    below 1 for 0 < y < 2√2 and above beyond (Hairer & Wanner, Solving ODEs II, fig. IV.2.1)."""
    y = np.asarray(y, dtype=float)
    return np.sqrt(1.0 - y**6 / 72.0 + y**8 / 576.0)


def _validate_patches(**named):
    arrays = [np.asarray(v, dtype=float) for v in named.values()]
    if not (all(v.shape == arrays[0].shape for v in arrays) and arrays[0].ndim >= 1):
        raise ValueError(f"{', '.join(named)}: expected arrays of one shape (..., patches), got "
                         f"{', '.join(str(v.shape) for v in arrays)}")
    return arrays


def wheel_creep_coefficients(normal, a, b, shear_modulus: float, poisson_ratio: float):
    """Per-wheel Σ over loaded patches of Kalker's f11 = G a b C11 and f22 = G a b C22 [N] (Kalker 1982,
    the coefficients of railwear.contact), from arrays (..., p) of the patches' normal force [N] and
    semi-axes [m]; returns two arrays of shape (...)."""
    from ._step_guard_kernels import wheel_creep_sums

    normal, a, b = _validate_patches(normal=normal, a=a, b=b)
    if not (shear_modulus > 0 and 0 <= poisson_ratio < 0.5):
        raise ValueError(f"shear_modulus, poisson_ratio: expected > 0 Pa and in [0, 0.5), got {shear_modulus!r}, "
                         f"{poisson_ratio!r}")
    lead, p = normal.shape[:-1], normal.shape[-1]
    f11, f22 = np.empty(int(np.prod(lead))), np.empty(int(np.prod(lead)))
    wheel_creep_sums(np.ascontiguousarray(normal.reshape(-1, p)), np.ascontiguousarray(a.reshape(-1, p)),
                     np.ascontiguousarray(b.reshape(-1, p)), float(shear_modulus), float(poisson_ratio), f11, f22)
    return f11.reshape(lead), f22.reshape(lead)


def wheel_creep_tangents(normal, a, b, xi, eta, phi, model: StepRateModel):
    """Per-wheel Σ over loaded patches of FASTSIM's tangent stiffnesses −∂Fx/∂ξ, −∂Fy/∂η [N] at the
    creepages ξ, η [-], φ [1/m] (arrays (..., p) as :func:`wheel_creep_coefficients`), with the contact
    numbers of ``model``; below saturation they equal FASTSIM's linear f11, f22 (Kalker 1982)."""
    from ._step_guard_kernels import wheel_creep_tangents as kernel

    normal, a, b, xi, eta, phi = _validate_patches(normal=normal, a=a, b=b, xi=xi, eta=eta, phi=phi)
    lead, p = normal.shape[:-1], normal.shape[-1]
    nx, ny = model.cells_x, model.cells_y
    f11, f22 = np.empty(int(np.prod(lead))), np.empty(int(np.prod(lead)))
    flat = [np.ascontiguousarray(v.reshape(-1, p)) for v in (normal, a, b, xi, eta, phi)]
    kernel(*flat, model.friction, model.shear_modulus, model.poisson_ratio, model.speed, nx, ny, model.bound,
           np.empty((ny, nx)), np.empty((ny, nx)), np.empty((ny, nx)), np.empty(ny), np.empty(4), np.empty(3),
           f11, f22)
    return f11.reshape(lead), f22.reshape(lead)


def wheel_contact_stiffness(normal, penetration):
    """Per-wheel Σ over loaded patches of the linearised Hertz stiffness 1.5 N/δ [N/m] (N = K δ^1.5; the
    kernel's HERTZ_STIFFNESS_FACTOR), from arrays (..., p) of normal force [N] and penetration [m]."""
    normal, penetration = _validate_patches(normal=normal, penetration=penetration)
    from . import _kernels as K

    loaded = (normal > 0.0) & (penetration > 0.0)
    return np.where(loaded, K.HERTZ_STIFFNESS_FACTOR * normal / np.where(loaded, penetration, 1.0), 0.0).sum(axis=-1)


def _creep_rates(model: StepRateModel, f11, f22):
    """λ (nt, nw, creep modes) [1/s] from per-wheel coefficients (nt, nw, 2) [N] (the wheelset's mean)."""
    return (model.base + model.per_f11 * f11.mean(axis=2)[..., None]
            + model.per_f22 * f22.mean(axis=2)[..., None])


def _hertz_rates(model: StepRateModel, k):
    """ω (nt, nw, Hertz modes) [1/s] from per-wheel stiffnesses (nt, nw, 2) [N/m] (the wheelset's mean)."""
    return np.sqrt(np.maximum(model.hertz_base + model.hertz_per_k * k.mean(axis=2)[..., None], 0.0))


def step_growth(model: StepRateModel, time_step: float, steps_per_row, f11, f22, times, k=None,
                tangent: bool = False) -> StepGrowth:
    """The largest growth (:class:`StepGrowth`) of a creep or Hertz mode over a run at ``time_step`` [s],
    from the per-wheel creep coefficients ``f11``, ``f22`` [N] and contact stiffness ``k`` [N/m] (each
    (nt, n_wheelsets, 2); k None: the Hertz modes are not checked) at the rows ``times`` (nt,) [s];
    ``steps_per_row`` (nt,): the RK44 steps each row stands for (those since the row before)."""
    f11, f22 = np.asarray(f11, dtype=float), np.asarray(f22, dtype=float)
    names = model.names + (model.hertz_names if k is not None else ())
    if not names or f11.size == 0:
        return NO_GROWTH
    x = time_step * _creep_rates(model, f11, f22)  # (nt, nw, modes)
    amp = rk4_real_amplification(x)
    if k is not None and model.hertz_names:
        y = time_step * _hertz_rates(model, np.asarray(k, dtype=float))
        x, amp = np.concatenate([x, y], axis=2), np.concatenate([amp, rk4_imaginary_amplification(y)], axis=2)
    log_r = np.asarray(steps_per_row, dtype=float)[:, None, None] * np.log(np.maximum(amp, np.finfo(float).tiny))
    running = np.zeros(x.shape[1:])
    best, where = 0.0, None
    for i in range(x.shape[0]):
        running = np.maximum(running + log_r[i], 0.0)
        j = np.unravel_index(int(np.argmax(running)), running.shape)
        if running[j] > best:
            best, where = float(running[j]), (i, j)
    if where is None:
        return StepGrowth(1.0, "", -1, math.nan, float(x.max()), tangent)
    i, (ws, mode) = where
    return StepGrowth(math.exp(min(best, MAX_LOG_GROWTH)), names[mode], int(ws), float(times[i]), float(x.max()),
                      tangent)


def growth_message(growth: StepGrowth, time_step: float, model: StepRateModel, what: str) -> str:
    """The SimulationError text of a growth beyond GROWTH_LIMIT (``what``: "wheelset", "vehicle")."""
    if growth.mode in model.names:
        i = model.names.index(growth.mode)
        static = model.base[i] + model.per_f11[i] * model.static_f11 + model.per_f22[i] * model.static_f22
        limit = RK4_REAL_LIMIT
    else:
        i = model.hertz_names.index(growth.mode)
        static = math.sqrt(model.hertz_base[i] + model.hertz_per_k[i] * model.static_k)
        limit = RK4_IMAGINARY_LIMIT
    return (f"{what} simulation: the RK44 step {time_step * 1e3:.4g} ms is beyond the stability limit of the "
            f"'{growth.mode}' mode as the run met it (|λ|h up to {growth.largest_lambda_h:.3g} over the checked "
            f"modes; RK4's limit for this mode is {limit:.4g}; {time_step * static:.3g} at the static patch): a "
            f"perturbation grew {growth.growth:.3g}-fold (limit {GROWTH_LIMIT:.0e}) up to t = {growth.time:.6g} s "
            f"on wheelset {growth.wheelset}; its forces and deposits would be wrong without any other failure. Use a "
            f"smaller step ([simulation].time_step_s; 0 = the automatic one)")


def static_limit_message(rates: dict, time_step: float, what: str) -> str | None:
    """The SimulationError text when ``time_step`` [s] is beyond RK4's limit (2.785 real, 2√2 imaginary, by
    :func:`railwear.dynamics.stepsize.mode_kind`) for a mode of the step rule's ``rates`` [1/s] at the static
    state, else None."""
    over = {n: time_step * r / (RK4_REAL_LIMIT if mode_kind(n) == OVERDAMPED else RK4_IMAGINARY_LIMIT)
            for n, r in rates.items() if r > 0}
    name = max(over, key=over.get, default=None)
    if name is None or over[name] <= 1.0:
        return None
    return (f"{what} simulation: the RK44 step {time_step * 1e3:.4g} ms is beyond RK4's stability limit of the "
            f"'{name}' mode at the static state ({over[name]:.3g} × the limit, |λ| = {rates[name]:.4g} 1/s); its "
            f"results would be wrong without any other failure. Use a smaller step ([simulation].time_step_s; 0 = "
            f"the automatic one)")


def guarded_message(message: str, rates: dict, time_step: float, what: str) -> str:
    """A run's status message with :func:`static_limit_message` appended when the step is beyond a static
    limit (for a run that ended with another status than "ok": that status says what stopped it)."""
    note = static_limit_message(rates, time_step, what)
    return message if note is None else f"{message}; {note}"


def check_step_growth(model: StepRateModel | None, time_step: float, patches, times, what: str,
                      static_rates: dict | None = None) -> StepGrowth:
    """Check a finished run (module docstring). ``patches``: the recorded patch outputs (nt, [nw,] 2 sides,
    2 patches, NPOUT) of railwear.dynamics._kernels (O_N, O_PEN, O_A, O_B, O_XI, O_ETA, O_PHI used);
    ``times`` (nt,) [s] their rows; ``static_rates``: the step rule's rates [1/s] (every mode at the static
    state, :class:`railwear.dynamics.stepsize.StepChoice`), checked first. Returns the
    :class:`StepGrowth`; raises railwear.dynamics.SimulationError when the step is beyond a mode's limit at
    the static state or the growth exceeds GROWTH_LIMIT."""
    from . import _kernels as K
    from .result import SimulationError

    if not (math.isfinite(time_step) and time_step > 0):
        raise ValueError(f"time_step: expected > 0 s, got {time_step!r}")
    message = static_limit_message(static_rates or {}, time_step, what)
    if message:
        raise SimulationError(message)
    if model is None or len(times) == 0 or not (model.names or model.hertz_names):
        return NO_GROWTH
    pat = np.asarray(patches, dtype=float)
    if pat.ndim == 4:  # the single wheelset: one wheelset axis
        pat = pat[:, None]
    t = np.asarray(times, dtype=float)
    if pat.ndim != 5 or pat.shape[0] != t.shape[0] or pat.shape[-1] != K.NPOUT:
        raise ValueError(f"patches, times: expected (nt, [nw,] 2, 2, {K.NPOUT}) patch outputs and nt row times, got "
                         f"{pat.shape} and {t.shape}")
    steps = np.zeros(t.shape[0])  # the first row is the run's start: no step led to it
    steps[1:] = np.maximum(np.round(np.diff(t) / time_step), 0.0)
    f11, f22 = wheel_creep_coefficients(pat[..., K.O_N], pat[..., K.O_A], pat[..., K.O_B], model.shear_modulus,
                                        model.poisson_ratio)
    f11, f22 = model.grid_factor * f11, model.grid_factor * f22  # FASTSIM's unsaturated slope: the upper bound
    k = wheel_contact_stiffness(pat[..., K.O_N], pat[..., K.O_PEN])
    x = time_step * _creep_rates(model, f11, f22)
    y = time_step * _hertz_rates(model, k)
    beyond = (x > RK4_REAL_LIMIT).any(axis=(0, 2))  # (nw,)
    if not beyond.any() and not (y > RK4_IMAGINARY_LIMIT).any():  # |R| <= 1 on every row: nothing can grow
        return StepGrowth(1.0, "", -1, math.nan, float(max(x.max(initial=0.0), y.max(initial=0.0))))
    if beyond.any():  # stage 2: FASTSIM's tangent for the wheelsets whose linear bound crossed the limit
        sel = pat[:, beyond]
        f11[:, beyond], f22[:, beyond] = wheel_creep_tangents(
            sel[..., K.O_N], sel[..., K.O_A], sel[..., K.O_B], sel[..., K.O_XI], sel[..., K.O_ETA], sel[..., K.O_PHI],
            model)
    growth = step_growth(model, time_step, steps, f11, f22, t, k, tangent=bool(beyond.any()))
    if growth.growth > GROWTH_LIMIT:
        raise SimulationError(growth_message(growth, time_step, model, what))
    return growth
