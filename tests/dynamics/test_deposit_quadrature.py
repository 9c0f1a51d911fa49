"""``[simulation].deposit_quadrature`` (railwear/dynamics/deposit_spec.py; docs/wear.md, "Deposit quadrature").

Exact references: "stages" is the default path bit for bit (the same floating-point operations); with "step"
the deposit of a run is Σ_n h·P(y_n) over its accepted states (the first-stage rows, recorded every step
here), to round-off; at one fixed state a whole step books the same deposit under both rules (Σ b_i = 1).
Order: on a smooth transient (no track irregularity) the difference step − stages is the left-rectangle
rule's boundary term −(h/2)(P(T) − P(0)) + O(h²) (Euler–Maclaurin), so it halves with h.
"""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from railwear.dynamics import _kernels as K
from railwear.dynamics import _packed as P
from railwear.dynamics import build_system, simulate
from railwear.dynamics.inputs import dual_lengths
from railwear.dynamics.simulate import Simulation
from railwear.model import model_from_dict

from .conftest import make_model

STAGES = (0.0, 0.5, 0.5, 1.0)  # RK44 stage times in units of h
SUSPENSION = {"lateral_stiffness_N_per_m": 7.4e6, "yaw_stiffness_Nm_per_rad": 6.28e7,
              "lateral_damping_Ns_per_m": 2.0e4, "yaw_damping_Nms_per_rad": 2.0e4}
IRREGULAR = {"kind": "psd", "psd": "ERRI_low", "seed": 3, "min_wavelength_m": 3.0, "max_wavelength_m": 30.0}
WEAR = {"law": "energy", "beta_over_rho_m3_per_J": 2.0e-13}


def _energy(r):
    return float(np.sum(r.line_energy * dual_lengths(r.profile_s)))


def test_key_is_parsed_and_checked():
    assert not hasattr(make_model().simulation, "deposit_quadrature")  # no key: the plain SimulationSpec
    step = make_model(deposit_quadrature="step")
    assert step.simulation.deposit_quadrature == "step"
    assert pickle.loads(pickle.dumps(step)) == step  # the wear driver's fork pool sends the model to its workers
    with pytest.raises(ValueError, match=r"\[simulation\]\.deposit_quadrature"):
        make_model(deposit_quadrature="midpoint")
    d = {"model": {"name": "t"}, "wheelset": make_model().wheelset.__dict__,
         "simulation": {"speed_m_per_s": 30.0, "deposit_quadrature": "step"}, "roundness": {"mode": "surface"}}
    with pytest.raises(ValueError, match=r"\[simulation\]\.deposit_quadrature = 'step'.*surface"):
        model_from_dict(d)


def test_surface_mode_refuses_step(cone):
    with pytest.raises(ValueError, match=r"\[simulation\]\.deposit_quadrature = 'step'"):
        build_system(make_model(deposit_quadrature="step"), duration=0.01, surface=object(), **cone(0.05))


@pytest.fixture(scope="module")
def irregular_runs():
    """The same 0.06 s on irregular track with each rule after 0.03 s of settling (the start's creep transient,
    P falling from 877 to 54 W in 3 steps, is not resolved by either rule), a row at every step (h = output
    interval = 0.5 ms)."""
    out = {}
    for mode in (None, "stages", "step"):
        kw = {} if mode is None else {"deposit_quadrature": mode}
        m = make_model(speed=30.0, y0=0.002, output=5e-4, time_step_s=5e-4, irregularity=IRREGULAR,
                       suspension=SUSPENSION, **kw)
        with Simulation(m, 0.09, wear_law=WEAR) as run:
            run.advance(0.03)
            out[mode] = run.advance(0.06)
    return out


def test_stages_is_the_default_bit_for_bit(irregular_runs):
    a, b = irregular_runs[None], irregular_runs["stages"]
    for name in ("line_energy", "line_wear", "rail_line_energy", "rail_line_wear", "lateral_shift",
                 "dissipated_power"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert a.wear_volume_total == b.wear_volume_total and a.dissipated_energy_total == b.dissipated_energy_total


def test_step_books_h_times_the_accepted_states(irregular_runs):
    s, r = irregular_runs["stages"], irregular_runs["step"]
    # the deposit does not act on the dynamics: the same trajectory, the same scalar power integrals
    np.testing.assert_array_equal(r.lateral_shift, s.lateral_shift)
    assert r.dissipated_energy_total == s.dissipated_energy_total
    assert r.energy_balance == s.energy_balance
    # Σ line energy·Δs = Σ_n h P(y_n): the rows (one per step, the first stage's record) without the final one
    h = r.time_step
    assert r.t.size == round(0.06 / h) + 1
    assert _energy(r) == pytest.approx(h * float(np.sum(r.dissipated_power[:-1])), rel=1e-12, abs=0)
    # wheel and rail book the same patch energy; the ledger's wear volume follows the deposit
    rail = float(np.sum(r.rail_line_energy * dual_lengths(r.rail_s)))
    assert rail == pytest.approx(_energy(r), rel=1e-12, abs=0)
    assert float(np.sum(r.line_wear * dual_lengths(r.profile_s))) == pytest.approx(r.wear_volume_total, rel=1e-12,
                                                                                   abs=0)
    np.testing.assert_allclose(r.line_wear, WEAR["beta_over_rho_m3_per_J"] * r.line_energy, rtol=1e-12,
                               atol=1e-14 * WEAR["beta_over_rho_m3_per_J"] * r.line_energy.max())
    # the driver's energy check: deposit against the ledger's stage-weighted patch energy, now the quadrature
    # difference. Measured 2026-12-17: 5.6e-3 here (a window in the decaying start transient, P(0) = 2.6 P(T));
    # models/quick.toml 1.1e-3 (h = 1 ms, 0.8 s after 0.2 s) and the car 1.0e-3 (docs/wear.md, "Deposit
    # quadrature"), against the driver's conservation_tolerance 0.02. Most of it is the left-rectangle rule's
    # boundary term -(h/2)(P(T) - P(0)) (0.097 J of the 0.082 J here)
    diff = _energy(r) - r.dissipated_energy_total
    assert 0.0 < abs(diff) / r.dissipated_energy_total < 1e-2
    bound = -0.5 * h * (r.dissipated_power[-1] - r.dissipated_power[0])
    assert abs(diff - bound) < 0.3 * abs(bound)
    assert abs(_energy(s) - s.dissipated_energy_total) / s.dissipated_energy_total < 1e-12


def test_one_step_at_a_fixed_state_books_the_same_under_both_rules(cone):
    """At one (q, qd) the 4 stage calls of a step book Σ b_i·h = h under "stages", and h at the first call
    (nothing at calls 2-4) under "step"; the ledger's power integrals are the same bit for bit."""
    m = make_model(speed=20.0, suspension=SUSPENSION)
    start = simulate(m, 0.005, wear_law=WEAR, **cone(0.05)).final_state  # both wheels in contact
    system = build_system(m, duration=0.01, wear_law=WEAR, **cone(0.05))
    try:
        b = system.buffers
        tab, scr, out, lay = b["packed"]
        q, qd = np.array(start.q, dtype=float), np.array(start.qd, dtype=float)
        q[1] += 1.5e-3  # a lateral shift and a lateral and yaw rate: creepages, a frictional power
        qd[1] += 0.05
        qd[5] += 0.02
        h = 1e-3
        booked, ledgers = {}, {}
        for mode, flag in (("stages", 0.0), ("step", 1.0)):
            led = np.zeros(K.NLEDGER)
            led[K.L_ACTIVE], led[K.L_H], led[K.L_DEPOSIT_STEP] = 1.0, h, flag
            for key in ("deposit", "deposit_wear", "rail_dep"):
                b[key][...] = 0.0
            after = []
            for i in range(4):
                P.wheelset_force_packed(q, qd, STAGES[i] * h, led, system.params, tab, scr, out, lay)
                after.append(tuple(b[key].copy() for key in ("deposit", "deposit_wear", "rail_dep")))
            booked[mode], ledgers[mode] = after, led.copy()
        assert np.sum(booked["step"][0][0]) > 0.0 and np.sum(booked["step"][0][2]) > 0.0
        for k in range(3):  # step: everything at the first call
            np.testing.assert_array_equal(booked["step"][3][k], booked["step"][0][k])
            np.testing.assert_allclose(booked["step"][3][k], booked["stages"][3][k], rtol=1e-14,
                                       atol=1e-14 * np.max(booked["stages"][3][k]))
        for i in (K.L_E_TOW, K.L_E_PATCH, K.L_E_DAMP, K.L_E_FRAME):
            assert ledgers["step"][i] == ledgers["stages"][i]
        wear = float(np.sum(booked["step"][3][1]))  # node values [m³]: Σ line_wear·Δs
        assert ledgers["step"][K.L_V_WEAR] == pytest.approx(wear, rel=1e-12, abs=0)
    finally:
        system.mbs.Reset()


def test_step_converges_to_stages_at_first_order():
    """Smooth transient (no irregularity): step − stages ≈ −(h/2)(P(T) − P(0)), halving with h. Measured
    2026-12-17: +0.098, +0.051 J at h = 0.667, 0.333 ms (boundary terms +0.120, +0.060 J) of 23.9 J."""
    diff, bound = [], []
    h = None
    for factor in (1.0, 0.5):
        energy = {}
        for mode in ("stages", "step"):
            m = make_model(speed=30.0, y0=0.002, output=2e-3, suspension=SUSPENSION, deposit_quadrature=mode)
            with Simulation(m, 0.15, time_step=None if h is None else h * factor) as run:
                run.advance(0.05)
                r = run.advance(0.1)
                h = run.time_step if h is None else h
            energy[mode] = _energy(r)
        diff.append(energy["step"] - energy["stages"])
        bound.append(-0.5 * r.time_step * (r.dissipated_power[-1] - r.dissipated_power[0]))
    assert 1.5 < diff[0] / diff[1] < 2.5  # first order in h
    for d, e in zip(diff, bound):
        assert d * e > 0 and abs(d - e) < 0.25 * abs(e)  # the boundary term, up to O(h²)


def test_chunks_equal_one_long_run_with_step():
    m = make_model(speed=30.0, y0=0.002, output=2e-3, irregularity=IRREGULAR, suspension=SUSPENSION,
                   deposit_quadrature="step")
    long = simulate(m, 0.09, wear_law=WEAR)
    with Simulation(m, 0.09, wear_law=WEAR) as run:
        chunks = [run.advance(0.03) for _ in range(3)]
    for name in ("line_energy", "line_wear", "rail_line_energy"):
        total = sum(getattr(c, name) for c in chunks)
        ref = getattr(long, name)
        assert np.max(np.abs(total - ref)) <= 1e-9 * np.max(ref), name
    assert sum(c.wear_volume_total for c in chunks) == pytest.approx(long.wear_volume_total, rel=1e-9, abs=0)


def test_reduced_model_books_step_too():
    """The reduced kernel (h = 2 ms here) with "step": same dynamics, the deposit identities, and an energy
    check of 1.5e-2 (measured 2026-12-17, 0.2 s after 0.1 s; boundary term -0.18 J of the -0.74 J): its
    larger step makes the left-rectangle rule coarser than the elastic model's (docs/wear.md)."""
    kw = dict(speed=30.0, y0=0.002, output=4e-3, irregularity=IRREGULAR, suspension=SUSPENSION,
              wheelset_model="reduced")
    start = simulate(make_model(**kw), 0.1).final_state
    s = simulate(make_model(**kw), 0.2, state=start, wear_law=WEAR)
    r = simulate(make_model(deposit_quadrature="step", **kw), 0.2, state=start, wear_law=WEAR)
    np.testing.assert_array_equal(r.lateral_shift, s.lateral_shift)
    assert r.dissipated_energy_total == s.dissipated_energy_total
    assert float(np.sum(r.line_wear * dual_lengths(r.profile_s))) == pytest.approx(r.wear_volume_total, rel=1e-12,
                                                                                   abs=0)
    err = abs(_energy(r) - r.dissipated_energy_total) / r.dissipated_energy_total
    assert 0.0 < err < 3e-2
    assert abs(_energy(s) - s.dissipated_energy_total) / s.dissipated_energy_total < 1e-12


def test_activate_ledger_starts_every_run_from_a_clean_ledger():
    """railwear/dynamics/deposit_spec.activate_ledger, shared by the three recorders: whatever a run left in
    the ledger (energies, call count, an out-of-table flag) is gone; booking on, the step and the quadrature
    set; an unknown quadrature refused before the ledger is touched."""
    from railwear.dynamics import _kernels as K
    from railwear.dynamics.deposit_spec import activate_ledger

    led = np.full(K.NLEDGER, 7.0)
    assert activate_ledger(led, 1e-3, "step") is led
    expected = np.zeros(K.NLEDGER)
    expected[K.L_ACTIVE], expected[K.L_H], expected[K.L_DEPOSIT_STEP] = 1.0, 1e-3, 1.0
    np.testing.assert_array_equal(led, expected)
    activate_ledger(led, 4e-3, "stages")
    assert led[K.L_DEPOSIT_STEP] == 0.0 and led[K.L_H] == 4e-3
    before = led.copy()
    with pytest.raises(ValueError, match="deposit_quadrature"):
        activate_ledger(led, 1e-3, "midpoint")
    np.testing.assert_array_equal(led, before)
