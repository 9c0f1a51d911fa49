"""The sum of cosines of the PSD irregularity on its sampling grid, by angle addition (private; issue 13).

``railwear.dynamics.irregularity.sample_irregularity`` samples y(x) = Σ_j A_j cos(Ω_j x + θ_j) (and the
vertical one, and both slopes) at x_g = g·dx, g an integer. Evaluating a cosine and a sine per sample and
component was 76 % of a simulation's build (0.3 CPU s for a wear step's 9.5 s horizon; docs/performance.md).
Here the grid is cut into blocks of ``block`` samples anchored at the global indices g_a = a·block (so a
sample's value depends on g alone, never on where a sampled stretch starts), and

    cos(φ_a + θ_m) = cos φ_a cos θ_m − sin φ_a sin θ_m,   sin(φ_a + θ_m) = sin φ_a cos θ_m + cos φ_a sin θ_m,

with φ_a = Ω_j·x_{g_a} + θ_j the anchor's phase and θ_m = Ω_j·(m·dx) the offset inside the block, both
evaluated by the caller with NumPy's cos/sin. Each sample is ONE addition away from values computed
directly: the error is a few units in the last place of 1 per term and does not accumulate along the
track (no recurrence from sample to sample). The direct evaluation itself carries the rounding of its
argument, |Ω x| up to ≈ 10³ rad, i.e. ≈ 10⁻¹³ rad per term; measured against a long-double evaluation
both agree with it to ≈ 10⁻¹⁴ of the largest value (tests/dynamics/test_irregularity_kernels.py).

Each sample's sums run over the components in order, in the sample's own loop: no BLAS, no threads, so the
track does not depend on the machine's core count (docs/performance.md, "One BLAS thread, and warm workers").
Numbers in, numbers out, no validation (the public wrapper checks); runs as plain Python with
``NUMBA_DISABLE_JIT=1``.
"""

from __future__ import annotations

import numba


@numba.njit(cache=True)
def cosine_sums(g0, block, cos_lat, sin_lat, cos_vert, sin_vert, cos_off, sin_off, amp_lat, slope_lat,
                amp_vert, slope_vert, out):
    """out[i] = (y, dy/dx, z, dz/dx) at the grid index g = g0 + i, i < out.shape[0].

    g0 : int, the first sample's global index; block : int ≥ 1, samples per anchor.
    cos_lat, sin_lat, cos_vert, sin_vert : (n_anchors, n_comp) cos and sin of the anchor phases
        Ω_j·(a·block·dx) + θ_j for the anchors a = g0 // block, ..., (g0 + n - 1) // block (row 0 is g0 // block).
    cos_off, sin_off : (block, n_comp) cos and sin of Ω_j·(m·dx), m = 0 ... block - 1.
    amp_lat, amp_vert : (n_comp,) amplitudes A_j [m]; slope_lat, slope_vert : (n_comp,) A_j·Ω_j [-].
    out : (n, 4) output [m, -, m, -].
    """
    n = out.shape[0]
    nc = amp_lat.shape[0]
    a_first = g0 // block
    for i in range(n):
        g = g0 + i
        a = g // block
        m = g - a * block
        r = a - a_first
        y = 0.0
        dy = 0.0
        z = 0.0
        dz = 0.0
        for j in range(nc):
            co = cos_off[m, j]
            so = sin_off[m, j]
            cl = cos_lat[r, j]
            sl = sin_lat[r, j]
            cv = cos_vert[r, j]
            sv = sin_vert[r, j]
            y += (cl * co - sl * so) * amp_lat[j]
            dy += (sl * co + cl * so) * slope_lat[j]
            z += (cv * co - sv * so) * amp_vert[j]
            dz += (sv * co + cv * so) * slope_vert[j]
        out[i, 0] = y
        out[i, 1] = -dy
        out[i, 2] = z
        out[i, 3] = -dz
