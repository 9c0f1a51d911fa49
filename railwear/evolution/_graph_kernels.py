"""Numba kernels of the graph front Ψ_t + H(s, Ψ, Ψ_s) = 0 (see railwear/evolution/graph.py).

H = F·sqrt(J² + Ψ_s²)/J with J = 1 - κ_ref·Ψ (J ≡ 1 without a reference curvature). All arrays
float64, C-contiguous, preallocated by the caller; no validation here.
"""

from __future__ import annotations

import math

import numba

from railwear.evolution._flux import LAX_FRIEDRICHS, WENO5, godunov_slope_1d, weno5_pair_split

NGHOST = 3  # ghost nodes on each side (WENO5 stencil half-width)
# Smallest metric factor J = 1 - κ_ref·Ψ accepted: near the reference's centre of curvature the offset
# coordinates degenerate (dt ∝ J → 0); the front must then be re-referenced.
J_MIN = 1e-3
# SSP-RK3 (Shu & Osher 1988): Ĥ_eff = (Ĥ⁽⁰⁾ + Ĥ⁽¹⁾ + 4Ĥ⁽²⁾)/6, taken as a product (no division per node)
_SIXTH = 1.0 / 6.0


@numba.njit(cache=True)
def _ghost_ends(psi, periodic, work):
    """The 2·NGHOST first and last entries of the ghosted copy work (n+6,) of psi: NGHOST ghost nodes per
    side (periodic, or linear extrapolation of the end slope) and the NGHOST end nodes next to them; the
    interior of work is not written (one_sided_slopes takes the interior differences from psi)."""
    n = psi.size
    for k in range(NGHOST):
        work[NGHOST + k] = psi[k]
        work[n + k] = psi[n - NGHOST + k]
    if periodic:
        for k in range(NGHOST):
            work[k] = psi[n - NGHOST + k]
            work[n + NGHOST + k] = psi[k]
    else:
        dl = psi[1] - psi[0]
        dr = psi[n - 1] - psi[n - 2]
        for k in range(1, NGHOST + 1):
            work[NGHOST - k] = psi[0] - k * dl
            work[n + NGHOST - 1 + k] = psi[n - 1] + k * dr


@numba.njit(cache=True, fastmath=True, error_model="numpy")
def one_sided_slopes(psi, h, scheme, periodic, work, diff, pm, pp):
    """Backward and forward slopes at every node: plain differences, or WENO5 (scheme == WENO5).

    work (n+6,), diff (n+5,) scratch; pm, pp (n+1,) out: pm[j] and pp[j+1] are node j's slopes (the
    forward slope of node j and the backward one of node j+1 share a 5-difference window). Loops are
    branch-free so that LLVM vectorises. diff[k] is the slope between the ghosted nodes k - 3 and k - 2:
    the interior ones come straight from psi, only the 2·NGHOST at the ends from the ghosts in work
    (_ghost_ends; the same numbers as differencing a full ghosted copy, without the copy).
    """
    inv_h = 1.0 / h
    for k in range(psi.size - 1):
        diff[k + NGHOST] = (psi[k + 1] - psi[k]) * inv_h
    _slopes_given_interior(psi, inv_h, scheme, periodic, work, diff, pm, pp)


@numba.njit(cache=True, fastmath=True, error_model="numpy")
def _slopes_given_interior(psi, inv_h, scheme, periodic, work, diff, pm, pp):
    """one_sided_slopes after its interior differences diff[3..n+1] (already in diff): the 2·NGHOST end
    differences from the ghosts, then the slopes."""
    n = psi.size
    _ghost_ends(psi, periodic, work)
    for k in range(NGHOST):
        diff[k] = (work[k + 1] - work[k]) * inv_h
        diff[n + NGHOST - 1 + k] = (work[n + NGHOST + k] - work[n + NGHOST - 1 + k]) * inv_h
    # diff[k] is the slope between work nodes k and k+1; node j sits at work index j+3.
    # window k = diff[k..k+4]: weno5 forward → backward slope of node k, reversed → forward slope of k-1
    if scheme == WENO5:
        for k in range(n + 1):
            pm[k], pp[k] = weno5_pair_split(diff[k], diff[k + 1], diff[k + 2], diff[k + 3], diff[k + 4])
    else:
        for k in range(n + 1):
            pm[k] = diff[k + 2]
            pp[k] = diff[k + 2]


@numba.njit(cache=True, fastmath=True, error_model="numpy")
def _node_hamiltonian(psi, speed, kappa, use_metric, scheme, pm, pp, out):
    """Ĥ_j from the one-sided slopes (pm[j], pp[j+1]) into out; no reduction, so every loop vectorises."""
    n = psi.size
    if scheme == LAX_FRIEDRICHS:
        for j in range(n):
            f = speed[j]
            jac = 1.0 - kappa[j] * psi[j] if use_metric else 1.0
            pbar = 0.5 * (pm[j] + pp[j + 1])
            alpha = abs(f) / jac
            out[j] = f * math.sqrt(jac * jac + pbar * pbar) / jac - 0.5 * alpha * (pp[j + 1] - pm[j])
    elif use_metric:
        for j in range(n):
            f = speed[j]
            jac = 1.0 - kappa[j] * psi[j]
            p = godunov_slope_1d(f, pm[j], pp[j + 1])
            out[j] = f * math.sqrt(jac * jac + p * p) / jac
    else:
        for j in range(n):
            f = speed[j]
            p = godunov_slope_1d(f, pm[j], pp[j + 1])
            out[j] = f * math.sqrt(1.0 + p * p)


@numba.njit(cache=True, fastmath=True, error_model="numpy")
def _godunov_node(f, jac, pm, pp):
    """Godunov's Ĥ = F·sqrt(J² + p²)/J of one node (the expression of _node_hamiltonian's metric loop)."""
    p = godunov_slope_1d(f, pm, pp)
    return f * math.sqrt(jac * jac + p * p) / jac


@numba.njit(cache=True, fastmath=True, error_model="numpy")
def _godunov_node_flat(f, pm, pp):
    """Godunov's Ĥ = F·sqrt(1 + p²) of one node (the expression of _node_hamiltonian without the metric)."""
    p = godunov_slope_1d(f, pm, pp)
    return f * math.sqrt(1.0 + p * p)


@numba.njit(cache=True, error_model="numpy")
def _rk3_stage(stage, src, psi, speed, kappa, use_metric, weights, dt, inv_h, pm, pp, diff, h0, h1, s1, s2):
    """Ĥ of src (Godunov, from the WENO5 slopes pm, pp) and the SSP-RK3 update of one stage in one pass.

    stage 1 (src = psi): h0 = Ĥ, s1 = psi - dt·h0; stage 2 (src = s1): h1 = Ĥ,
    s2 = 0.75·psi + 0.25·(s1 - dt·h1); stage 3 (src = s2): psi ← psi - dt·(h0 + h1 + 4·Ĥ)/6 and
    s1 ← the area terms w·(h0 + h1 + 4·Ĥ)/6·J̄. The expressions of the separate loops this replaces: Ĥ in
    fastmath helpers (as _node_hamiltonian), the combination in strict IEEE arithmetic (/6 as the product
    _SIXTH: round-off). The same pass writes the interior differences diff[3..n+1] of its
    output (one_sided_slopes' first loop, the previous node carried in a register) for the next stage,
    or the next step after stage 3. Stage 3 reads src = s2 and writes psi and s1 only.
    """
    n = psi.size
    if stage == 1:
        hv = _godunov_node(speed[0], 1.0 - kappa[0] * src[0], pm[0], pp[1]) if use_metric else \
            _godunov_node_flat(speed[0], pm[0], pp[1])
        h0[0] = hv
        prev = psi[0] - dt * hv
        s1[0] = prev
        if use_metric:
            for j in range(1, n):
                hv = _godunov_node(speed[j], 1.0 - kappa[j] * src[j], pm[j], pp[j + 1])
                h0[j] = hv
                cur = psi[j] - dt * hv
                s1[j] = cur
                diff[j + 2] = (cur - prev) * inv_h
                prev = cur
        else:
            for j in range(1, n):
                hv = _godunov_node_flat(speed[j], pm[j], pp[j + 1])
                h0[j] = hv
                cur = psi[j] - dt * hv
                s1[j] = cur
                diff[j + 2] = (cur - prev) * inv_h
                prev = cur
    elif stage == 2:
        hv = _godunov_node(speed[0], 1.0 - kappa[0] * src[0], pm[0], pp[1]) if use_metric else \
            _godunov_node_flat(speed[0], pm[0], pp[1])
        h1[0] = hv
        prev = 0.75 * psi[0] + 0.25 * (s1[0] - dt * hv)
        s2[0] = prev
        if use_metric:
            for j in range(1, n):
                hv = _godunov_node(speed[j], 1.0 - kappa[j] * src[j], pm[j], pp[j + 1])
                h1[j] = hv
                cur = 0.75 * psi[j] + 0.25 * (s1[j] - dt * hv)
                s2[j] = cur
                diff[j + 2] = (cur - prev) * inv_h
                prev = cur
        else:
            for j in range(1, n):
                hv = _godunov_node_flat(speed[j], pm[j], pp[j + 1])
                h1[j] = hv
                cur = 0.75 * psi[j] + 0.25 * (s1[j] - dt * hv)
                s2[j] = cur
                diff[j + 2] = (cur - prev) * inv_h
                prev = cur
    elif use_metric:
        prev = 0.0
        for j in range(n):
            hv = _godunov_node(speed[j], 1.0 - kappa[j] * src[j], pm[j], pp[j + 1])
            heff = (h0[j] + h1[j] + 4.0 * hv) * _SIXTH
            old = psi[j]
            new = old - dt * heff
            s1[j] = weights[j] * heff * (1.0 - 0.5 * kappa[j] * (old + new))
            psi[j] = new
            if j > 0:
                diff[j + 2] = (new - prev) * inv_h
            prev = new
    else:
        prev = 0.0
        for j in range(n):
            hv = _godunov_node_flat(speed[j], pm[j], pp[j + 1])
            heff = (h0[j] + h1[j] + 4.0 * hv) * _SIXTH
            s1[j] = weights[j] * heff
            new = psi[j] - dt * heff
            psi[j] = new
            if j > 0:
                diff[j + 2] = (new - prev) * inv_h
            prev = new


@numba.njit(cache=True, error_model="numpy")
def _max_rate(psi, speed, kappa, use_metric):
    """max_j |F_j|/J_j (J ≡ 1 without the metric), in four independent lanes (max is exact in any order)."""
    n = psi.size
    m0 = m1 = m2 = m3 = 0.0
    n4 = n - n % 4
    if use_metric:
        for j in range(0, n4, 4):
            m0 = max(m0, abs(speed[j]) / (1.0 - kappa[j] * psi[j]))
            m1 = max(m1, abs(speed[j + 1]) / (1.0 - kappa[j + 1] * psi[j + 1]))
            m2 = max(m2, abs(speed[j + 2]) / (1.0 - kappa[j + 2] * psi[j + 2]))
            m3 = max(m3, abs(speed[j + 3]) / (1.0 - kappa[j + 3] * psi[j + 3]))
        for j in range(n4, n):
            m0 = max(m0, abs(speed[j]) / (1.0 - kappa[j] * psi[j]))
    else:
        for j in range(0, n4, 4):
            m0 = max(m0, abs(speed[j]))
            m1 = max(m1, abs(speed[j + 1]))
            m2 = max(m2, abs(speed[j + 2]))
            m3 = max(m3, abs(speed[j + 3]))
        for j in range(n4, n):
            m0 = max(m0, abs(speed[j]))
    return max(max(m0, m1), max(m2, m3))


@numba.njit(cache=True, error_model="numpy")
def graph_hamiltonian(psi, speed, kappa, use_metric, h, scheme, periodic, work, diff, pm, pp, out):
    """Numerical Hamiltonian Ĥ_j at every node (Ψ_t = -Ĥ); returns max_j |F_j|/J_j."""
    one_sided_slopes(psi, h, scheme, periodic, work, diff, pm, pp)
    _node_hamiltonian(psi, speed, kappa, use_metric, scheme, pm, pp, out)
    return _max_rate(psi, speed, kappa, use_metric)


@numba.njit(cache=True)
def _min_jacobian(psi, kappa, use_metric):
    if not use_metric:
        return 1.0
    jmin = 1.0
    for j in range(psi.size):
        jac = 1.0 - kappa[j] * psi[j]
        if jac < jmin:
            jmin = jac
    return jmin


@numba.njit(cache=True, error_model="numpy")
def _sum4(v):
    """Σ v in four interleaved partial sums (breaks the latency chain of one accumulator)."""
    n = v.size
    n4 = n - n % 4
    a0 = a1 = a2 = a3 = 0.0
    for j in range(0, n4, 4):
        a0 += v[j]
        a1 += v[j + 1]
        a2 += v[j + 2]
        a3 += v[j + 3]
    for j in range(n4, n):
        a0 += v[j]
    return (a0 + a1) + (a2 + a3)


@numba.njit(cache=True, error_model="numpy")
def graph_evolve(psi, speed, kappa, use_metric, weights, h, t0, t_end, cfl, scheme, periodic,
                 max_steps, work, diff, pm, pp, h0, h1, h2, s1, s2, info):
    """Advance psi (in place) from t0 towards t_end with frozen speed; at most max_steps steps.

    Forward Euler for Lax-Friedrichs and Godunov, SSP-RK3 (Shu & Osher 1988) for WENO5. The step is
    dt = cfl·h / max_j(|F_j|/J_j) (|∂H/∂p| ≤ |F|/J), the last step shortened to hit t_end.
    info (4,) out: [t reached, steps taken, removed area increment, status (0 ok, 1 J ≤ J_MIN)].
    Removed area = Σ_steps dt·Σ_j w_j·(-Ĥ_eff,j)·J̄_j with J̄ = 1 - κ(Ψ_old + Ψ_new)/2, which equals
    Σ_j w_j ∫ J dη between the old and new nodal profiles exactly (the area swept, positive when Ψ rises).
    """
    n = psi.size
    t = t0
    steps = 0
    removed = 0.0
    info[3] = 0.0
    # the speed is frozen: without the metric max|F|/J does not change from step to step
    amax_frozen = _max_rate(psi, speed, kappa, use_metric)
    inv_h = 1.0 / h
    primed = False
    while t < t_end and steps < max_steps:
        jmin = _min_jacobian(psi, kappa, use_metric)
        if jmin <= J_MIN:
            info[3] = 1.0
            break
        amax = _max_rate(psi, speed, kappa, use_metric) if use_metric else amax_frozen
        if amax <= 0.0:
            t = t_end
            break
        dt = cfl * h / amax
        last = t + dt >= t_end
        if last:
            dt = t_end - t
        if scheme == WENO5:
            # each stage: slopes, then Ĥ and the stage's update in one pass (the last one moves psi and
            # puts the area terms into s1)
            if not primed:  # psi's interior differences; afterwards each step's last pass leaves them
                for k in range(n - 1):
                    diff[k + NGHOST] = (psi[k + 1] - psi[k]) * inv_h
                primed = True
            _slopes_given_interior(psi, inv_h, scheme, periodic, work, diff, pm, pp)
            _rk3_stage(1, psi, psi, speed, kappa, use_metric, weights, dt, inv_h, pm, pp, diff, h0, h1, s1, s2)
            _slopes_given_interior(s1, inv_h, scheme, periodic, work, diff, pm, pp)
            _rk3_stage(2, s1, psi, speed, kappa, use_metric, weights, dt, inv_h, pm, pp, diff, h0, h1, s1, s2)
            _slopes_given_interior(s2, inv_h, scheme, periodic, work, diff, pm, pp)
            _rk3_stage(3, s2, psi, speed, kappa, use_metric, weights, dt, inv_h, pm, pp, diff, h0, h1, s1, s2)
        else:
            one_sided_slopes(psi, h, scheme, periodic, work, diff, pm, pp)
            _node_hamiltonian(psi, speed, kappa, use_metric, scheme, pm, pp, h0)
            # the update vectorises; the area terms go to s1 and are summed in four lanes
            for j in range(n):
                old = psi[j]
                new = old - dt * h0[j]
                jbar = 1.0
                if use_metric:
                    jbar = 1.0 - 0.5 * kappa[j] * (old + new)
                s1[j] = weights[j] * h0[j] * jbar
                psi[j] = new
        acc = -_sum4(s1)
        removed += dt * acc
        t = t_end if last else t + dt
        steps += 1
    info[0] = t
    info[1] = steps
    info[2] = removed
