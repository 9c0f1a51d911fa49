"""The speed-tuned graph kernels (issue 13) against a plain NumPy statement of the same scheme.

The reference below is written from the scheme's definition (Jiang & Peng 2000 WENO5 in the form of
Osher & Fedkiw 2003 sec. 3.4, Godunov's flux for F·sqrt(J² + p²) as in railwear/evolution/_flux.py,
Lax-Friedrichs, SSP-RK3 of Shu & Osher 1988, the exact area booking of docs/evolution.md), not from the
kernels, so a reordering of the kernels that changed their results beyond round-off fails here.
"""

from __future__ import annotations

import numpy as np
import pytest

import railwear.evolution as ev
from railwear.evolution import _graph_kernels as gk
from railwear.evolution._flux import GODUNOV, LAX_FRIEDRICHS, WENO5

# tolerance: round-off of a few hundred flops per node and step, relative to the field's scale
RTOL = 1e-12


def _ghosts(psi, periodic):
    if periodic:
        return np.concatenate([psi[-3:], psi, psi[:3]])
    k = np.arange(1, 4)
    left = psi[0] - k[::-1] * (psi[1] - psi[0])
    right = psi[-1] + k * (psi[-1] - psi[-2])
    return np.concatenate([left, psi, right])


def _weno5(v1, v2, v3, v4, v5):
    p1 = v1 / 3 - 7 * v2 / 6 + 11 * v3 / 6
    p2 = -v2 / 6 + 5 * v3 / 6 + v4 / 3
    p3 = v3 / 3 + 5 * v4 / 6 - v5 / 6
    s1 = 13 / 12 * (v1 - 2 * v2 + v3) ** 2 + 0.25 * (v1 - 4 * v2 + 3 * v3) ** 2
    s2 = 13 / 12 * (v2 - 2 * v3 + v4) ** 2 + 0.25 * (v2 - v4) ** 2
    s3 = 13 / 12 * (v3 - 2 * v4 + v5) ** 2 + 0.25 * (3 * v3 - 4 * v4 + v5) ** 2
    eps = 1e-6 * np.max([v1 * v1, v2 * v2, v3 * v3, v4 * v4, v5 * v5], axis=0) + 1e-40
    a1, a2, a3 = 0.1 / (s1 + eps) ** 2, 0.6 / (s2 + eps) ** 2, 0.3 / (s3 + eps) ** 2
    return (a1 * p1 + a2 * p2 + a3 * p3) / (a1 + a2 + a3)


def _slopes(psi, h, scheme, periodic):
    d = np.diff(_ghosts(psi, periodic)) / h  # n + 5 differences; node j sits at work index j + 3
    n = psi.size
    if scheme != WENO5:
        return d[2:n + 2], d[3:n + 3]
    win = [d[k:k + n + 1] for k in range(5)]
    bwd = _weno5(*win)  # backward slope of node k
    fwd = _weno5(*win[::-1])  # forward slope of node k - 1
    return bwd[:n], fwd[1:]


def _hamiltonian(psi, speed, kappa, h, scheme, periodic):
    pm, pp = _slopes(psi, h, scheme, periodic)
    jac = 1.0 - kappa * psi
    if scheme == LAX_FRIEDRICHS:
        pbar = 0.5 * (pm + pp)
        alpha = np.abs(speed) / jac
        ham = speed * np.sqrt(jac**2 + pbar**2) / jac - 0.5 * alpha * (pp - pm)
    else:
        sgn = np.where(speed >= 0, 1.0, -1.0)
        p = np.maximum(np.maximum(sgn * pm, -sgn * pp), 0.0)
        ham = speed * np.sqrt(jac**2 + p**2) / jac
    return ham, float(np.max(np.abs(speed) / jac))


def _evolve(psi, speed, kappa, weights, h, t_end, cfl, scheme, periodic):
    psi = psi.copy()
    t, steps, removed = 0.0, 0, 0.0
    while t < t_end:
        h0, amax = _hamiltonian(psi, speed, kappa, h, scheme, periodic)
        dt = cfl * h / amax
        last = t + dt >= t_end
        dt = t_end - t if last else dt
        if scheme == WENO5:
            s1 = psi - dt * h0
            h1, _ = _hamiltonian(s1, speed, kappa, h, scheme, periodic)
            s2 = 0.75 * psi + 0.25 * (s1 - dt * h1)
            h2, _ = _hamiltonian(s2, speed, kappa, h, scheme, periodic)
            h0 = (h0 + h1 + 4.0 * h2) / 6.0
        new = psi - dt * h0
        removed -= dt * np.sum(weights * h0 * (1.0 - 0.5 * kappa * (psi + new)))
        psi = new
        t = t_end if last else t + dt
        steps += 1
    return psi, steps, removed


def _case(n, metric, seed):
    rng = np.random.default_rng(seed)
    s = np.linspace(0.0, 1.0, n)
    h = s[1] - s[0]
    # smooth part, a kink (WENO switches stencils there) and a sign change of the speed
    psi = 0.05 * np.sin(2 * np.pi * s) + 0.02 * np.abs(s - 0.4) + 1e-3 * rng.standard_normal(n)
    speed = np.cos(3 * np.pi * s) + 0.2
    kappa = np.full(n, 0.8) if metric else np.zeros(n)
    return psi, speed, kappa, np.full(n, h), h


def _buffers(n):
    return (np.empty(n + 6), np.empty(n + 5), np.empty(n + 1), np.empty(n + 1),
            *(np.empty(n) for _ in range(5)), np.zeros(4))


@pytest.mark.parametrize("scheme", [WENO5, GODUNOV, LAX_FRIEDRICHS])
@pytest.mark.parametrize("metric", [False, True])
@pytest.mark.parametrize("periodic", [False, True])
@pytest.mark.parametrize("n", [37, 64])  # n % 4 ≠ 0 and = 0: the four-lane loops' remainders
def test_graph_evolve_equals_numpy_statement_of_the_scheme(scheme, metric, periodic, n):
    psi, speed, kappa, weights, h = _case(n, metric, seed=n)
    t_end = 25 * 0.4 * h / np.max(np.abs(speed))
    ref_psi, ref_steps, ref_removed = _evolve(psi, speed, kappa, weights, h, t_end, 0.4, scheme, periodic)
    out = psi.copy()
    bufs = _buffers(n)
    gk.graph_evolve(out, speed, kappa, metric, weights, h, 0.0, t_end, 0.4, scheme, periodic, 1000, *bufs)
    info = bufs[-1]
    assert info[3] == 0.0 and info[0] == t_end
    assert int(info[1]) == ref_steps
    assert np.max(np.abs(out - ref_psi)) <= RTOL * np.max(np.abs(ref_psi))
    # the area terms are summed in another order: compare with the scale of the summed terms
    scale = t_end * np.sum(weights * np.abs(speed)) * 2.0
    assert abs(info[2] - ref_removed) <= RTOL * scale


@pytest.mark.parametrize("scheme", [WENO5, GODUNOV, LAX_FRIEDRICHS])
@pytest.mark.parametrize("metric", [False, True])
def test_graph_hamiltonian_values_and_rate(scheme, metric):
    n = 41
    psi, speed, kappa, _, h = _case(n, metric, seed=3)
    bufs = _buffers(n)
    out = np.empty(n)
    amax = gk.graph_hamiltonian(psi, speed, kappa, metric, h, scheme, False, *bufs[:4], out)
    ref, ref_amax = _hamiltonian(psi, speed, kappa, h, scheme, False)
    assert np.max(np.abs(out - ref)) <= RTOL * np.max(np.abs(ref))
    assert amax == ref_amax  # a maximum is exact in any order


@pytest.mark.parametrize("n", range(1, 10))
def test_four_lane_reductions_cover_every_remainder(n):
    rng = np.random.default_rng(n)
    v = rng.standard_normal(n)
    assert gk._sum4(v) == pytest.approx(float(np.sum(v)), rel=1e-14, abs=0)
    psi, kappa = 0.1 * rng.standard_normal(n), rng.uniform(-1.0, 1.0, n)
    assert gk._max_rate(psi, v, kappa, True) == np.max(np.abs(v) / (1.0 - kappa * psi))
    assert gk._max_rate(psi, v, kappa, False) == np.max(np.abs(v))
    v[-1] = 50.0  # the largest value in the remainder lane
    assert gk._max_rate(psi, v, kappa, False) == 50.0


# Saved with the public evolve_graph of main at 8330b77, before the issue-13 WENO5 speed work (the split
# WENO5 form, the fused stage passes): the benchmark's profile and wear-like speed (bench_evolution) on
# 48 nodes with a kink added, 30 steps at Courant number 0.5 (Ψ rises by ≈ 0.03, 15 node spacings). A
# kernel change that moves the result beyond round-off fails here.
_PINNED = {
    "weno5": (30, 0.00219840154727998, [
        0.03194072549462615, 0.03199868281685278, 0.032011781642498856, 0.031984966226956235,
        0.03191796810474466, 0.03181078096331195, 0.03166353612657794, 0.03147645232937239,
        0.03124985103982056, 0.03098416166648249, 0.030679926042971508, 0.03033780413413556,
        0.02995858104110538, 0.029543171827267633, 0.029092639719265522, 0.028608165251161038,
        0.028091166008155664, 0.027543077386981134, 0.026965600944752786, 0.026360910477469048,
        0.025731191158154795, 0.025078490429954445, 0.024405044448646777, 0.023713418589973535,
        0.023006409473793614, 0.022286973069082536, 0.02155821575849787, 0.020823386497057672,
        0.020085856787794794, 0.01934909619508191, 0.018616646214052887, 0.017892091399456408,
        0.017179028335916006, 0.01648103388419121, 0.015801633430590645, 0.015144270053857248,
        0.014512275537784874, 0.013908844029956704, 0.013337008974025576, 0.012799623742252984,
        0.01229934617424207, 0.011838627025513783, 0.01141970198185896, 0.011044587968520264,
        0.010715074231642394, 0.010432789479200679, 0.010198777062682636, 0.010018538369668699]),
    "godunov": (30, 0.0021971123364984677, [
        0.031940424703549505, 0.03199563247535668, 0.03201065712743922, 0.03198372902026749,
        0.031915229752356694, 0.031806043910425706, 0.03165652749789404, 0.03146701207932499,
        0.031237892817077912, 0.0309696566797661, 0.03066289613018705, 0.030318317997495035,
        0.02993675278644943, 0.02951916012693584, 0.029066637230946418, 0.0285804262284157,
        0.02806192205367733, 0.027512678124137744, 0.02693451583374987, 0.02632945005266195,
        0.02569955484169008, 0.02504699292792609, 0.024374104072714866, 0.02368343784036731,
        0.02297773986235824, 0.022259928506317018, 0.021533075052604725, 0.02080038575742894,
        0.020065182638695882, 0.01933088163333619, 0.01860096799843865, 0.01787896933866645,
        0.017168426863563374, 0.01647286560466153, 0.01579576439878781, 0.015140526472781416,
        0.014510451442613075, 0.013908709466499731, 0.013338318171654942, 0.012802122816942754,
        0.012302779971540176, 0.01184274479736561, 0.011424261835335804, 0.011049359025880933,
        0.010719844553228646, 0.010437305997860332, 0.010203111215575055, 0.010018410334655198]),
    "lax_friedrichs": (30, 0.002192657630694537, [
        0.03193278444462037, 0.031922944538567144, 0.031898594770453016, 0.0318499123487883,
        0.03177059098568703, 0.03165678626807918, 0.03150630568085957, 0.031318037216675275,
        0.031091568026852135, 0.030826941198876252, 0.03052450771833082, 0.03018484142510932,
        0.029808694049489076, 0.02939697462012058, 0.028950742846936377, 0.028471209826930622,
        0.02795974194850234, 0.027417865528428106, 0.02684727082243949, 0.026249814838912207,
        0.02562752295322347, 0.024982589630691526, 0.024317378526336902, 0.023634421828923266,
        0.02293641812903804, 0.022226227643384954, 0.02150686361352059, 0.020781479165314136,
        0.02005334962154287, 0.01932585084949976, 0.01860243448941672, 0.01788660089114474,
        0.017181870472530808, 0.016491754153009814, 0.015819723538937028, 0.01516918158982791,
        0.014543434515831448, 0.013945665612080833, 0.013378911594785011, 0.012846041632808489,
        0.012349738051789988, 0.011892473321305249, 0.011476463340899098, 0.01110353509189918,
        0.010774748210626767, 0.010489432706212325, 0.01024308766608478, 0.010023442195286107]),
    "weno5_metric_periodic": (32, 0.0022249618979005223, [
        0.031947328317283814, 0.031999411397884474, 0.0320121323764217, 0.03198532409440003,
        0.03191891315680167, 0.03181290731867785, 0.03166739777941791, 0.03148256195129822,
        0.03125866732276052, 0.030996076661623708, 0.03069525448704802, 0.03035677456018469,
        0.029981329239022362, 0.029569735640277994, 0.029122959678492436, 0.02864208094765301,
        0.028128421181476602, 0.02758334873725592, 0.027008444745423552, 0.02640578282472829,
        0.02577755673187039, 0.025125825280829496, 0.024452785074304508, 0.023760974476939374,
        0.023053204907833014, 0.022332470566462176, 0.021601928340658282, 0.020864889777718092,
        0.020124799452407194, 0.019385206735667418, 0.018649735889787578, 0.01792205366175819,
        0.017205834821711296, 0.016504727460836578, 0.015822318916550296, 0.015162103336160556,
        0.014527451856938711, 0.013921586184449511, 0.013347556112533241, 0.012808221313341873,
        0.012306237238212343, 0.011844046344694483, 0.011423907237469687, 0.011047593924573442,
        0.010765968954331576, 0.014012083308124942, 0.02112338421962248, 0.027613605536638476]),
}


def _pinned_case():
    n = 48
    s = np.linspace(0.0, 0.1, n)
    h = s[1] - s[0]
    psi = 1e-3 * np.sin(40 * s) + 2e-4 * np.abs(s - 0.037)
    speed = -1e-12 * (1.0 + 0.5 * np.cos(30 * s))
    return psi, h, speed, 30 * 0.5 * h / np.abs(speed).max()


@pytest.mark.parametrize("name", sorted(_PINNED))
def test_evolve_graph_equals_the_result_saved_before_the_speed_work(name):
    psi, h, speed, t_end = _pinned_case()
    kw = {"scheme": name.split("_metric")[0]}
    if name.endswith("metric_periodic"):
        kw.update(reference_curvature=np.full(psi.size, 3.0), boundary="periodic")
    r = ev.evolve_graph(psi, h, speed, t_end, **kw)
    steps, area, ref = _PINNED[name]
    ref = np.array(ref)
    assert r.n_steps == steps
    # round-off of the reordered WENO5 arithmetic only: a few ulp of the field's scale per step
    assert np.max(np.abs(r.psi - ref)) <= 1e-13 * np.max(np.abs(ref))
    assert abs(r.removed_area - area) <= 1e-13 * abs(area)
