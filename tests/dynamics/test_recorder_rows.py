"""The single wheelset's output rows are the state and running energies of their own step (issue 13).

The pre-step function (railwear/dynamics/simulate.py, ``_Recorder.prestep``) keeps each output row as
Exudyn's coordinate arrays and a ledger copy, and ``flush`` writes them into the row arrays after the solve.
The reference here is what the pre-step call itself saw (copies taken in the call, after its own updates),
so the check is exact bookkeeping: no row early or late, the turning frame's and an extra force's work in,
the weight of the row's own step when a design line changes it. The energy-balance tests did not notice
a row without the frame work or with another step's weight (below their 1e-3 tolerance); these do (the
review of 2026-12-18 checked them against those mistakes).
"""

from __future__ import annotations

import dataclasses
import importlib
from pathlib import Path

import numpy as np
import pytest

import railwear
from railwear.vehicle.curve import CurveSpec

REPO = Path(__file__).resolve().parents[2]
S = importlib.import_module("railwear.dynamics.simulate")
K = S.K


def _spy(monkeypatch):
    """(seen, got): each output step's reference as the pre-step saw it, and the rows handed to _assemble."""
    seen, got = [], {}
    real_prestep, real_assemble = S._Recorder.prestep, S._assemble

    def prestep(self, mbs, t):
        k = self.k
        ok = real_prestep(self, mbs, t)
        if k % self.every == 0:
            sd = mbs.systemData
            q, qd = np.array(sd.GetODE2Coordinates()), np.array(sd.GetODE2Coordinates_t())
            i, ig, led, s = self.i_body, self.i_guide, self.ledger, self.sys
            seen.append((t - self.h, q[i:i + 6], qd[i:i + 6],
                         [q[ig], qd[ig], s.params[K.P_WEIGHT], s.external_energy + led[K.L_E_FRAME],
                          led[K.L_E_TOW], led[K.L_E_PATCH], led[K.L_E_DAMP]]))
        return ok

    def assemble(system, rec, *args, **kwargs):
        got.update(n=rec.row, t=rec.t.copy(), q=rec.q.copy(), qd=rec.qd.copy(), aux=rec.aux.copy())
        return real_assemble(system, rec, *args, **kwargs)

    monkeypatch.setattr(S._Recorder, "prestep", prestep)
    monkeypatch.setattr(S, "_assemble", assemble)
    return seen, got


def _rows_equal(seen, got):
    for j, (t_state, q, qd, aux) in enumerate(seen):
        assert got["t"][j] == t_state, j
        np.testing.assert_array_equal(got["q"][j], q)
        np.testing.assert_array_equal(got["qd"][j], qd)
        np.testing.assert_array_equal(got["aux"][j], aux)


def test_every_output_row_is_its_pre_step_state(monkeypatch):
    model = railwear.load_model(REPO / "models" / "quick.toml")
    seen, got = _spy(monkeypatch)

    def extra(t, q, qd):  # an extra force's work goes into system.external_energy
        return np.array([150.0 * np.sin(40.0 * t), 30.0, -50.0, 0.0, 0.0, 2.0])

    res = S.simulate(model, 0.1, curve=CurveSpec.from_radius(600.0), extra_force=extra, output_interval=4e-3)
    assert got["n"] == len(seen) + 1 == res.t.size  # the pre-step's rows and the final state
    assert any(r[3][3] != 0.0 for r in seen[1:])  # external + frame work present
    _rows_equal(seen, got)


def test_rows_keep_the_weight_of_their_own_step_on_a_design_line(monkeypatch):
    """The design-line follow changes params[P_WEIGHT] and the external work every step; a stand-in load
    function varies them along s, so that a row carrying another step's weight differs."""
    import railwear.vehicle.line as line

    real = line.wheelset_line_loads

    def loads(plan, speed, s_mid, carried):
        kappa, weight, load_y = real(plan, speed, s_mid, carried)
        return kappa, weight * (1.0 + 0.01 * np.sin(3.0 * s_mid)), load_y + 300.0 * np.sin(5.0 * s_mid)

    monkeypatch.setattr(line, "wheelset_line_loads", loads)
    m = railwear.load_model(REPO / "models" / "manchester_r1200.toml")
    m = dataclasses.replace(m, vehicle=None, track=dataclasses.replace(m.track, flexibility=None))
    seen, got = _spy(monkeypatch)
    S.simulate(m, 0.05, output_interval=4e-3)
    weights = [r[3][2] for r in seen]
    assert len(set(weights)) == len(weights)  # a new weight at every row
    _rows_equal(seen, got)


def test_a_failure_in_the_pre_step_reports_the_state_of_any_step(monkeypatch):
    """The state in the failure message is read on every step, not only on output steps (before: NaN
    there). The design line's load function fails on its 7th call, a step without an output row (20 ms
    rows at the model's step of well under 20/7 ms)."""
    import railwear.vehicle.line as line
    from railwear.dynamics import SimulationError

    real, calls = line.wheelset_line_loads, [0]

    def loads(plan, speed, s_mid, carried):
        calls[0] += 1
        if calls[0] == 7:
            raise RuntimeError("the design line's loads failed")
        return real(plan, speed, s_mid, carried)

    monkeypatch.setattr(line, "wheelset_line_loads", loads)
    m = railwear.load_model(REPO / "models" / "manchester_r1200.toml")
    m = dataclasses.replace(m, vehicle=None, track=dataclasses.replace(m.track, flexibility=None))
    with pytest.raises(SimulationError, match="the design line's loads failed") as info:
        S.simulate(m, 0.05, output_interval=0.02)
    message = str(info.value)
    assert "x = " in message and "nan" not in message.lower(), message
