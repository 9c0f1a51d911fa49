"""The PSD irregularity's sum of cosines by angle addition (railwear/dynamics/_irregularity_kernels.py).

Checked against the exact sum (the direct cosines evaluated in long double, x87 80-bit where NumPy has it),
against the direct float64 evaluation the samples had before (the same numbers to round-off), for the
property the chunked runs rely on (a sample depends on its grid index alone), and in plain Python (what
NUMBA_DISABLE_JIT=1 runs).
"""

from __future__ import annotations

import numpy as np
import pytest

from railwear.dynamics import _irregularity_kernels as IK
from railwear.dynamics.irregularity import (ANCHOR_BLOCK, SAMPLES_PER_MIN_WAVELENGTH, _psd_samples,
                                            irregularity_components, sample_irregularity)
from railwear.model import IrregularitySpec

PSD = IrregularitySpec(kind="psd", seed=2024, psd="ERRI_low")
DX = PSD.min_wavelength_m / SAMPLES_PER_MIN_WAVELENGTH


def _direct(c, g, dtype):
    """The four sums evaluated directly, cos/sin of every argument, in ``dtype``: (n, 4)."""
    x = g.astype(dtype) * dtype(DX)
    w = c.wavenumber.astype(dtype)
    arg_l = np.outer(x, w) + c.lateral_phase.astype(dtype)
    arg_v = np.outer(x, w) + c.vertical_phase.astype(dtype)
    al, av = c.lateral_amplitude.astype(dtype), c.vertical_amplitude.astype(dtype)
    return np.stack([np.cos(arg_l) @ al, -(np.sin(arg_l) @ (al * w)), np.cos(arg_v) @ av, -(np.sin(arg_v) @ (av * w))],
                    axis=1)


def test_angle_addition_equals_the_exact_sum_to_round_off():
    # a wear step's horizon and beyond: |Ω x| up to 2π/3 · 1,000 m ≈ 2,100 rad, where float64's own
    # argument rounding is ulp(2,100) ≈ 4.5e-13 rad per term
    c = irregularity_components(PSD)
    g = np.arange(-200, 8000)
    new = _psd_samples(c, int(g[0]), g.size, DX)
    old = _direct(c, g, np.float64)  # the samples before the angle addition (direct cos/sin, float64)
    scale = np.abs(old).max(axis=0)
    np.testing.assert_array_less(np.abs(new - old).max(axis=0) / scale, 1e-13)
    if not np.finfo(np.longdouble).eps < np.finfo(np.float64).eps:
        pytest.skip("no long double wider than float64 here: the exact reference is not available")
    exact = _direct(c, g, np.longdouble)
    err_new = (np.abs(new - exact).max(axis=0) / scale).astype(float)
    err_old = (np.abs(old - exact).max(axis=0) / scale).astype(float)
    # measured (x = -25 ... 1,000 m): new 1.3-4.5e-14, old 1.7-4.9e-14 of each column's largest value
    assert np.all(err_new < 1e-13), err_new
    assert np.all(err_new < 3.0 * err_old + 1e-15), (err_new, err_old)


SINE = IrregularitySpec(kind="sine", amplitude_m=0.002, wavelength_m=25.0)


@pytest.mark.parametrize("spec, dx", [(PSD, None), (PSD, 0.1), (PSD, 1.0 / 24.0), (SINE, None)])
def test_a_sample_depends_on_its_grid_index_alone(spec, dx):
    # stretches starting anywhere (inside a block, at a block's start, before x = 0) give the same
    # samples bit for bit where they overlap: a continued run's chunks see one track. With the default
    # dx = 3/24 m (exact in binary) the grid x0 + k·dx of before agreed too; with dx = 0.1 or 1/24 m (and the
    # sine's default λ/24) it did not (0 of 5 overlaps equal; the review of 2026-12-18)
    long = sample_irregularity(spec, -50.0, 900.0, dx=dx)
    k_long = round(long.x0 / long.dx)
    block = ANCHOR_BLOCK * long.dx
    for x_start, x_end in ((0.0, 100.0), (37.3, 412.9), (-20.0, 5.0), (block, 2 * block), (611.0, 611.0)):
        s = sample_irregularity(spec, x_start, x_end, dx=dx)
        k = round(s.x0 / s.dx)
        assert s.x0 == k * s.dx
        np.testing.assert_array_equal(s.values, long.values[k - k_long:k - k_long + s.values.shape[0]])


def test_the_slopes_are_the_derivatives_of_the_values():
    s = sample_irregularity(PSD, 0.0, 200.0, dx=0.005)
    for col in (0, 2):
        d = np.gradient(s.values[:, col], s.dx)[2:-2]  # central differences: O(dx² Ω³ A) ≈ 1e-7 of the slope
        np.testing.assert_allclose(d, s.values[2:-2, col + 1], rtol=0, atol=1e-5 * np.abs(s.values[:, col + 1]).max())


@pytest.mark.parametrize("g0", [-130, -64, 0, 5, 127])
def test_plain_python_gives_the_compiled_sums(g0):
    # NUMBA_DISABLE_JIT=1 runs the kernel's Python body: the same operations, the same bits
    c = irregularity_components(PSD, n_components=17)
    n, block = 150, 16
    a0, a1 = g0 // block, (g0 + n - 1) // block
    xa = (np.arange(a0, a1 + 1) * block) * DX
    arg_l = np.outer(xa, c.wavenumber) + c.lateral_phase
    arg_v = np.outer(xa, c.wavenumber) + c.vertical_phase
    off = np.outer(np.arange(block) * DX, c.wavenumber)
    args = (g0, block, np.cos(arg_l), np.sin(arg_l), np.cos(arg_v), np.sin(arg_v), np.cos(off), np.sin(off),
            c.lateral_amplitude, c.lateral_amplitude * c.wavenumber, c.vertical_amplitude,
            c.vertical_amplitude * c.wavenumber)
    jit, py = np.empty((n, 4)), np.empty((n, 4))
    IK.cosine_sums(*args, jit)
    getattr(IK.cosine_sums, "py_func", IK.cosine_sums)(*args, py)  # under NUMBA_DISABLE_JIT=1 both are Python
    np.testing.assert_array_equal(jit, py)
    exact = _direct(c, np.arange(g0, g0 + n), np.float64)
    np.testing.assert_allclose(jit, exact, rtol=0, atol=1e-13 * np.abs(exact).max())


def test_a_grid_index_beyond_float64_integers_is_refused():
    with pytest.raises(ValueError, match="x_start, x_end"):
        sample_irregularity(PSD, 1e20, 1e20 + 1.0)
