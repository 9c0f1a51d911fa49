"""Track alignment irregularity: seeded random lateral/vertical alignment with a standard PSD, a sine, or
a user function of distance (model keys ``[track.irregularity]``).

PSD shape (ORE B176, 1989; the form used for the "low"/"high" level spectra of European track, e.g.
Claus & Schiehlen 1998, Iwnicki (ed.) Handbook of Railway Vehicle Dynamics 2006, ch. on track):

    S(Ω) = A Ωc² / ((Ω² + Ωr²) (Ω² + Ωc²))   [m²/(rad/m)],  Ω [rad/m] the spatial angular frequency,

single-sided (the variance is ∫ S dΩ over Ω > 0). Constants: Ωc = 0.8246 rad/m, Ωr = 0.0206 rad/m;
lateral alignment A = 2.119e-7 m·rad (low level) / 6.125e-7 m·rad (high level), vertical level
A = 4.032e-7 m·rad (low) / 1.080e-6 m·rad (high) (values as quoted in the secondary literature; to be
checked against ORE B176 Report 3 before quantitative use).

Realisation (Shinozuka's sum of cosines): y(x) = Σ_k sqrt(2 S(Ω_k) ΔΩ) cos(Ω_k x + θ_k) with Ω_k the
midpoints of n equal bands between 2π/λ_max and 2π/λ_min and θ_k uniform on [0, 2π) from
``numpy.random.default_rng(seed)``: a deterministic function of the distance, so runs that continue in
chunks see one continuous track. Its variance is the midpoint sum Σ S(Ω_k) ΔΩ (second order in ΔΩ
towards ∫ S dΩ, tested).
"""

from __future__ import annotations

import math
from typing import Callable, NamedTuple

import numpy as np

__all__ = [
    "PSD_CUTOFF_RAD_PER_M",
    "PSD_ROLLOFF_RAD_PER_M",
    "PSD_LEVELS",
    "track_psd",
    "psd_variance",
    "IrregularityComponents",
    "irregularity_components",
    "IrregularitySamples",
    "sample_irregularity",
]

PSD_CUTOFF_RAD_PER_M = 0.8246  # Ωc, ORE B176
PSD_ROLLOFF_RAD_PER_M = 0.0206  # Ωr, ORE B176
# A [m·rad] per level and direction (ORE B176 / Claus & Schiehlen 1998, see the module docstring)
PSD_LEVELS = {
    "ERRI_low": {"lateral": 2.119e-7, "vertical": 4.032e-7},
    "ERRI_high": {"lateral": 6.125e-7, "vertical": 1.080e-6},
}
DEFAULT_COMPONENTS = 400  # cosines per direction
SAMPLES_PER_MIN_WAVELENGTH = 24  # sampling of the realisation for the time step (linear interpolation)


def track_psd(wavenumber, level: str = "ERRI_low", direction: str = "lateral") -> np.ndarray:
    """One-sided PSD S(Ω) [m²/(rad/m)] of the track alignment (ORE B176 shape).

    Parameters
    ----------
    wavenumber : array_like
        Spatial angular frequency Ω = 2π/λ [rad/m], ≥ 0.
    level : {"ERRI_low", "ERRI_high"}
    direction : {"lateral", "vertical"}
    """
    if level not in PSD_LEVELS:
        raise ValueError(f"level must be one of {sorted(PSD_LEVELS)}, got {level!r}")
    if direction not in ("lateral", "vertical"):
        raise ValueError(f"direction must be 'lateral' or 'vertical', got {direction!r}")
    om = np.asarray(wavenumber, dtype=float)
    if np.any(~np.isfinite(om)) or np.any(om < 0):
        raise ValueError("wavenumber must be finite and >= 0 [rad/m]")
    amp = PSD_LEVELS[level][direction]
    oc2 = PSD_CUTOFF_RAD_PER_M**2
    return amp * oc2 / ((om**2 + PSD_ROLLOFF_RAD_PER_M**2) * (om**2 + oc2))


def psd_variance(level: str, direction: str, min_wavelength: float, max_wavelength: float) -> float:
    """Exact ∫ S dΩ [m²] over 2π/λ_max .. 2π/λ_min (partial fractions of the ORE B176 shape)."""
    amp = PSD_LEVELS[level][direction]
    wc, wr = PSD_CUTOFF_RAD_PER_M, PSD_ROLLOFF_RAD_PER_M
    lo, hi = 2 * math.pi / max_wavelength, 2 * math.pi / min_wavelength

    def prim(w):
        # 1/((w²+r²)(w²+c²)) = (1/(c²-r²)) (1/(w²+r²) - 1/(w²+c²))
        return (math.atan(w / wr) / wr - math.atan(w / wc) / wc) / (wc**2 - wr**2)

    return amp * wc**2 * (prim(hi) - prim(lo))


class IrregularityComponents(NamedTuple):
    """Cosine components of a realisation: y(x) = Σ amp·cos(wavenumber·x + phase)."""

    wavenumber: np.ndarray  # [rad/m]
    lateral_amplitude: np.ndarray  # [m]
    lateral_phase: np.ndarray  # [rad]
    vertical_amplitude: np.ndarray  # [m]
    vertical_phase: np.ndarray  # [rad]


def irregularity_components(spec, *, n_components: int = DEFAULT_COMPONENTS, seed: int | None = None
                            ) -> IrregularityComponents:
    """Seeded random components of ``spec`` (a :class:`railwear.model.IrregularitySpec`, kind "psd")."""
    if n_components < 1:
        raise ValueError(f"n_components must be >= 1, got {n_components}")
    if not 0 < spec.min_wavelength_m < spec.max_wavelength_m:
        raise ValueError("irregularity: need 0 < min_wavelength_m < max_wavelength_m")
    lo = 2 * math.pi / spec.max_wavelength_m
    hi = 2 * math.pi / spec.min_wavelength_m
    dw = (hi - lo) / n_components
    om = lo + (np.arange(n_components) + 0.5) * dw
    rng = np.random.default_rng(spec.seed if seed is None else seed)
    ph_lat = rng.uniform(0.0, 2 * math.pi, n_components)
    ph_vert = rng.uniform(0.0, 2 * math.pi, n_components)
    amp_lat = spec.lateral_scale * np.sqrt(2.0 * track_psd(om, spec.psd, "lateral") * dw)
    amp_vert = spec.vertical_scale * np.sqrt(2.0 * track_psd(om, spec.psd, "vertical") * dw)
    return IrregularityComponents(om, amp_lat, ph_lat, amp_vert, ph_vert)


class IrregularitySamples(NamedTuple):
    """The irregularity sampled on x_k = x0 + k·dx: values (n, 4) = (y [m], dy/dx, z [m], dz/dx)."""

    x0: float
    dx: float
    values: np.ndarray

    def at(self, x) -> np.ndarray:
        """Linear interpolation at distances x [m] → (..., 4)."""
        xs = self.x0 + self.dx * np.arange(self.values.shape[0])
        return np.stack([np.interp(x, xs, self.values[:, f]) for f in range(4)], axis=-1)


# samples per anchor of the angle addition (railwear/dynamics/_irregularity_kernels.py): the NumPy cos/sin
# count is 2·(2·n_comp)·n/B for the anchors plus 2·n_comp·B for the offsets, least at B = sqrt(2n) (≈ 90 for
# a wear step's 4,110 samples); 64 is within 7 % of that least count for 1,000-4,500 samples, and even at
# 16,000 samples (1.6x the least count) it evaluates 1/57 of the direct method's 2·(2·n_comp)·n
ANCHOR_BLOCK = 64
# the grid index g of x_g = g·dx must be an exact integer in float64 (|g| < 2^53), or the samples repeat
MAX_GRID_INDEX = 2**53
MARGIN_SAMPLES = 2  # samples beyond either end of the requested stretch: interpolation there has neighbours


def _psd_samples(c: IrregularityComponents, k0: int, n: int, dx: float) -> np.ndarray:
    """(n, 4) values of the sum of cosines ``c`` at x_g = g·dx, g = k0 ... k0 + n - 1: the anchors' and the
    offsets' cos and sin here, the sums by angle addition in the kernel (its docstring: the error, why each
    sample depends on g alone and not on the BLAS threads)."""
    from ._irregularity_kernels import cosine_sums

    block = ANCHOR_BLOCK
    a0, a1 = k0 // block, (k0 + n - 1) // block
    x_anchor = (np.arange(a0, a1 + 1) * block) * dx  # whole multiples of dx, as the samples themselves
    arg_l = np.outer(x_anchor, c.wavenumber) + c.lateral_phase
    arg_v = np.outer(x_anchor, c.wavenumber) + c.vertical_phase
    offset = np.outer(np.arange(block) * dx, c.wavenumber)
    out = np.empty((n, 4))
    cosine_sums(k0, block, np.cos(arg_l), np.sin(arg_l), np.cos(arg_v), np.sin(arg_v), np.cos(offset),
                np.sin(offset), np.ascontiguousarray(c.lateral_amplitude),
                c.lateral_amplitude * c.wavenumber, np.ascontiguousarray(c.vertical_amplitude),
                c.vertical_amplitude * c.wavenumber, out)
    return out


def _none_samples() -> IrregularitySamples:
    return IrregularitySamples(0.0, 1.0, np.zeros((0, 4)))


def sample_irregularity(spec, x_start: float, x_end: float, *,
                        function: Callable | None = None, seed: int | None = None,
                        dx: float | None = None) -> IrregularitySamples:
    """Sample the track irregularity over distances [x_start, x_end] [m] for the time step.

    Parameters
    ----------
    spec : railwear.model.IrregularitySpec or None
        kind "none" gives an empty sample (ideal track), "psd" the seeded ORE B176 realisation, "sine"
        amplitude_m·sin(2π x/wavelength_m) times lateral_scale (lateral) and vertical_scale (vertical).
    function : callable, optional
        User irregularity ``function(x) -> (y, z)`` [m] of the distance x [m] (arrays in, arrays out);
        overrides ``spec``. Slopes by central differences of the sampled values.
    seed : int, optional
        Overrides ``spec.seed`` (load cases).
    dx : float, optional
        Sampling step [m]; default min_wavelength/24 (psd), wavelength/24 (sine), 0.1 m (function).
    """
    if not (math.isfinite(x_start) and math.isfinite(x_end)) or x_end < x_start:
        raise ValueError(f"need finite x_start <= x_end, got {x_start}, {x_end}")
    kind = "function" if function is not None else ("none" if spec is None else spec.kind)
    if kind == "none":
        return _none_samples()
    if dx is None:
        if kind == "psd":
            dx = spec.min_wavelength_m / SAMPLES_PER_MIN_WAVELENGTH
        elif kind == "sine":
            dx = spec.wavelength_m / SAMPLES_PER_MIN_WAVELENGTH
        else:
            dx = 0.1
    if not (math.isfinite(dx) and dx > 0):
        raise ValueError(f"dx must be finite and > 0, got {dx}")
    margin = MARGIN_SAMPLES * dx
    # the grid is anchored at x = 0 (x_k = k·dx), so that every chunk of a continued run interpolates the
    # same samples: one track, whatever the chunking (a grid starting at each chunk's own start gave
    # chunked runs a slightly different interpolated track, 2e-5 m apart after 0.2 s)
    if max(abs(x_start), abs(x_end)) / dx + MARGIN_SAMPLES + 1 >= MAX_GRID_INDEX:  # the margin and the end sample
        raise ValueError(f"x_start, x_end: expected |x| / dx below 2^53 (the sampling grid's index), got "
                         f"{x_start}, {x_end} m at dx = {dx} m")
    k0 = int(math.floor((x_start - margin) / dx))
    x0 = k0 * dx
    n = int(math.ceil((x_end + margin - x0) / dx)) + 1
    if kind == "psd":
        vals = _psd_samples(irregularity_components(spec, seed=seed), k0, n, dx)
        return IrregularitySamples(float(x0), float(dx), vals)
    # every sample at x_g = g·dx of its own global index g (one rounding), so that overlapping stretches agree
    # bit for bit whatever their start (the PSD kernel's grid too)
    x = (k0 + np.arange(n)) * dx
    vals = np.zeros((n, 4))
    if kind == "sine":
        k = 2 * math.pi / spec.wavelength_m
        amp = spec.amplitude_m
        vals[:, 0] = spec.lateral_scale * amp * np.sin(k * x)
        vals[:, 1] = spec.lateral_scale * amp * k * np.cos(k * x)
        vals[:, 2] = spec.vertical_scale * amp * np.sin(k * x)
        vals[:, 3] = spec.vertical_scale * amp * k * np.cos(k * x)
    else:
        y, z = function(x)
        y = np.broadcast_to(np.asarray(y, dtype=float), x.shape)
        z = np.broadcast_to(np.asarray(z, dtype=float), x.shape)
        if not (np.all(np.isfinite(y)) and np.all(np.isfinite(z))):
            raise ValueError("irregularity function returned non-finite values")
        vals[:, 0] = y
        vals[:, 2] = z
        vals[:, 1] = np.gradient(y, dx)
        vals[:, 3] = np.gradient(z, dx)
    return IrregularitySamples(float(x0), float(dx), np.ascontiguousarray(vals))
