"""The single wheelset's output rows: Exudyn's pre-step function of a run (railwear.dynamics.simulate).

At every RK44 step the pre-step function checks the stage ledger (4 force calls per step), follows the design
line (curvature, cant, gauge widening) and, on output steps, keeps the row's state and running energies; the
rows are written into the recorder's arrays after the solve (``flush``). Split from simulate.py, which runs
the system and assembles the result.
"""

from __future__ import annotations

import numpy as np

from railwear.geometry.yaw_table import widening_at

from . import _kernels as K
from .deposit_spec import activate_ledger
from .result import fail_non_finite
from .system import WheelsetSystem

# columns of the output rows' scalars (SimulationResult's time series): t, x, y, yaw, roll, z, spin, towing
# power, patch power, track y, track z, mechanical energy, damper power, then the ledger's running energies
# and the external work
_S_MECH, _S_E_TOW, _S_E_PATCH, _S_E_DAMP, _S_E_EXT = 11, 13, 14, 15, 16
_N_SCALARS = 17
# columns of _Recorder.aux (what an output row needs besides q, qd and the kernel's record): guide position,
# guide speed, weight, external work, ledger energies (towing, patch, damper) at the row's time
_A_XG, _A_VG, _A_WEIGHT, _A_EXT, _A_TOW, _A_PATCH, _A_DAMP = range(7)
_N_AUX = 7
_NO_STATE = np.full(6, np.nan)  # the state in a failure message when it could not be read
_NO_STATE.flags.writeable = False
# the pre-step function's indices, bound once (it runs once per step)
_L_CALLS, _L_XG, _L_VG, _L_OUT_OF_TABLE = K.L_CALLS, K.L_XG, K.L_VG, K.L_OUT_OF_TABLE
_STAGES = K.RK44_STAGES
_P_WEIGHT = K.P_WEIGHT


class _Recorder:
    """Output rows in Exudyn's pre-step function (the state is still at t_n there).

    Every step it hands the guide state at t_n to the stage ledger of the kernel (which integrates
    towing, patch and damper power and books the line energy at the RK44 stages with the integrator's
    weights, see railwear.dynamics._kernels). Every ``every`` steps it takes one output row at t_n: the
    state and the running energies here, kept as Exudyn's own arrays and a copy of the ledger until
    :meth:`flush` writes them into the row arrays after the solve (issue 13), and the kernel's record and
    patch outputs from the step's first force call, the RK44 stage at (t_n, q_n, q_t n) itself (the force
    function's ``tap``, railwear/dynamics/system.py): no extra kernel evaluation per row. A force function
    without a tap (the surface system) gets the old treatment: the row stored at once and one kernel
    evaluation at t_n per row. The rows' scalars (energies, powers) are formed once at the end, vectorised
    (:meth:`scalars`). Every reader of the row arrays (t, q, qd, aux) runs after :meth:`flush`; :meth:`_store`
    and :meth:`scalars` flush first themselves.
    """

    def __init__(self, system: WheelsetSystem, n_steps: int, every: int):
        self.sys = system
        self.h = system.step.time_step
        self.every = every
        self.n_steps = n_steps
        nt = n_steps // every + 2  # rows at steps 0, every, 2·every, ... and the final state
        self.nt = nt
        self.k = 0  # step index
        self.row = 0
        self.t = np.zeros(nt)
        self.q = np.zeros((nt, 6))
        self.qd = np.zeros((nt, 6))
        self.aux = np.zeros((nt, _N_AUX))
        self.recs = np.zeros((nt, K.NREC))
        self.patch = np.zeros((nt, 2, 2, K.NPOUT))
        self.stop_reason = ""
        self.tap = system.buffers.get("tap")  # None: the force function cannot hand its record over
        if self.tap is not None:
            self.tap[0] = None
        led = activate_ledger(system.buffers["ledger"], self.h, system.deposit_quadrature)
        self.ledger = led
        system.external_energy = 0.0
        mbs = system.mbs
        self.i_body = mbs.GetNodeODE2Index(system.body_node)
        self.i_guide = mbs.GetNodeODE2Index(system.guide_node)
        self.follow = system.plan is not None and not system.plan.constant  # a design line with sections
        # the pre-step function runs once per step: its look-ups are bound here (``mbs.systemData`` alone
        # costs ≈ 1 µs per access), and its output rows are kept as Exudyn's own fresh arrays and a copy
        # of the ledger, written into the row arrays at once by :meth:`flush` (≈ 8 µs less per step than
        # storing each row's fields one by one; docs/performance.md, "The pre-step's rows")
        self._sd = mbs.systemData
        self._pending = []

    @property
    def rotvec(self):
        return self.q[:, 3:6]

    def _state(self):
        sd = self._sd
        q = np.asarray(sd.GetODE2Coordinates())
        qd = np.asarray(sd.GetODE2Coordinates_t())
        i = self.i_body
        return q[i:i + 6].copy(), qd[i:i + 6].copy(), float(q[self.i_guide]), float(qd[self.i_guide])

    def _store(self, t_state: float, q, qd, xg, vg):
        """Store the row's state and running energies; returns its index (None when the rows are full)."""
        self.flush()  # the rows kept by the pre-step come first
        row = self.row
        if row >= self.nt:
            return None
        s = self.sys
        led = self.ledger
        self.t[row] = t_state
        self.q[row] = q
        self.qd[row] = qd
        # + the turning track frame's work (curves) in the external work
        self.aux[row] = (xg, vg, s.params[K.P_WEIGHT], s.external_energy + led[K.L_E_FRAME], led[K.L_E_TOW],
                         led[K.L_E_PATCH], led[K.L_E_DAMP])
        self.row += 1
        return row

    def _evaluate_into(self, row, q, qd, t_state) -> None:
        """The kernel at (q, qd) (no deposit) into the record of ``row`` (None: only the finiteness check)."""
        s = self.sys
        _, patch, rec = s.evaluate(q, qd, 0.0)
        if rec[K.R_FINITE] == 0.0:
            fail_non_finite(s.failure, s.t0 + t_state, q, qd)
        if row is not None:
            self.recs[row] = rec
            self.patch[row] = patch

    def sample(self, t_state: float, q, qd, xg, vg) -> None:
        """Store one output row at the state (q, qd, guide xg, vg) of time t_state (relative), evaluating the
        kernel there (the final row, and every row of a force function without a tap)."""
        row = self._store(t_state, q, qd, xg, vg)
        self._evaluate_into(row, q, qd, t_state)

    def scalars(self) -> np.ndarray:
        """(rows, _N_SCALARS) the rows' time series, energies and powers (the columns above)."""
        self.flush()
        s = self.sys
        n = self.row
        q, qd, r, a = self.q[:n], self.qd[:n], self.recs[:n], self.aux[:n]
        xg, vg = a[:, _A_XG], a[:, _A_VG]
        out = np.empty((n, _N_SCALARS))
        f_tow = s.towing_stiffness * (xg - q[:, 0]) + s.towing_damping * (vg - qd[:, 0])
        ke = 0.5 * s.mass * np.sum(qd[:, 0:3] ** 2, axis=1) + 0.5 * np.sum(s.inertia * qd[:, 3:6] ** 2, axis=1)
        pe = a[:, _A_WEIGHT] * q[:, 2] + r[:, K.R_E_ELASTIC] + 0.5 * s.towing_stiffness * (xg - q[:, 0]) ** 2
        out[:, 0] = self.t[:n]
        out[:, 1] = q[:, 0]
        for col, idx in enumerate((K.R_Y, K.R_YAW, K.R_ROLL, K.R_Z, K.R_SPIN), start=2):
            out[:, col] = r[:, idx]
        out[:, 7] = f_tow * vg
        out[:, 8] = r[:, K.R_P_PATCH]
        out[:, 9] = r[:, K.R_TRACK_Y]
        out[:, 10] = r[:, K.R_TRACK_Z]
        out[:, _S_MECH] = ke + pe
        out[:, 12] = r[:, K.R_P_DAMP] + s.towing_damping * (vg - qd[:, 0]) ** 2 + r[:, K.R_P_NORMAL]
        out[:, _S_E_TOW] = a[:, _A_TOW]
        out[:, _S_E_PATCH] = a[:, _A_PATCH]
        out[:, _S_E_DAMP] = a[:, _A_DAMP]
        out[:, _S_E_EXT] = a[:, _A_EXT]
        return out

    def _follow_line(self, s_mid, q_all):
        """κ, weight and lateral load of the design line at the mid-step distance into the kernel; their
        change at the present state changes the load potential W z - L y without work of the wheelset:
        booked as external work (as the vehicle's, railwear/vehicle/simulate.py)."""
        from railwear.vehicle.line import wheelset_line_loads

        s = self.sys
        p = s.params
        kappa, weight, load_y = wheelset_line_loads(s.plan, s.speed, s_mid, s.carried_mass)
        i = self.i_body
        s.external_energy += ((weight - p[K.P_WEIGHT]) * float(q_all[i + 2])
                              - (load_y - p[K.P_LOAD_Y]) * float(q_all[i + 1]))
        p[K.P_KAPPA], p[K.P_WEIGHT], p[K.P_LOAD_Y] = kappa, weight, load_y
        p[K.P_WIDENING] = widening_at(s.plan, s_mid)[0]  # issue 9 item 5: the line's gauge widening in the lookup

    def prestep(self, mbs, t):
        t_state = t - self.h
        q_all = qd_all = None
        try:
            # every step only the guide state is needed; the body's 6 coordinates are taken out only on
            # the output steps (and on a failure, for the message)
            sd = self._sd
            q_all = sd.GetODE2Coordinates()
            qd_all = sd.GetODE2Coordinates_t()
            ledger = self.ledger
            k = self.k
            if ledger[_L_CALLS] != _STAGES * k:  # the stage ledger needs exactly 4 force calls per step
                raise RuntimeError(f"unexpected RK44 stage sequence: {int(ledger[_L_CALLS])} force calls before "
                                   f"step {k}, expected {_STAGES * k} (4 per step)")
            ig = self.i_guide
            ledger[_L_XG] = q_all[ig]
            ledger[_L_VG] = qd_all[ig]
            if self.follow:
                self._follow_line(float(q_all[ig]) + 0.5 * self.h * float(qd_all[ig]), q_all)
            if k % self.every == 0:
                if self.tap is None:
                    i = self.i_body
                    self.sample(t_state, q_all[i:i + 6], qd_all[i:i + 6], float(q_all[ig]), float(qd_all[ig]))
                else:
                    row = self.row
                    if row < self.nt:
                        # Exudyn hands out fresh arrays of its own (owndata) at every call and nothing else
                        # writes into them, so the row keeps them; the ledger moves on, so it is copied
                        s = self.sys
                        self._pending.append((row, t_state, q_all, qd_all, ledger.copy(), s.params[_P_WEIGHT],
                                              s.external_energy))
                        self.row = row + 1
                        # the step's first force call (stage 1 at t_n) fills the record
                        self.tap[0] = (self.recs[row], self.patch[row])
            self.k = k + 1
        except BaseException as exc:
            if not self.sys.failure:
                self.sys.failure.update(time=self.sys.t0 + t_state, q=self._body_of(q_all),
                                        qd=self._body_of(qd_all), error=exc)
            raise
        if self.ledger[_L_OUT_OF_TABLE] != 0.0:
            self.stop_reason = (f"lateral shift left the contact table range [{self.sys.params[K.P_YMIN]:.4g}, "
                                f"{self.sys.params[K.P_YMAX]:.4g}] m at t = {self.sys.t0 + t_state:.6g} s")
            self._untap(self._body_of(q_all), self._body_of(qd_all), t_state)
            return False
        return True

    def _body_of(self, values):
        """The wheelset node's 6 entries of Exudyn's coordinate vector ``values`` (None: not read)."""
        if values is None:
            return _NO_STATE
        i = self.i_body
        return values[i:i + 6]

    def flush(self) -> None:
        """Write the output rows kept by the pre-step function into the row arrays (t, q, qd, aux), each
        value as :meth:`_store` would have written it: the state from Exudyn's arrays, the running
        energies from the ledger's copy at the row's step (the same sums, element by element)."""
        pending = self._pending
        if not pending:
            return
        self._pending = []
        rows = np.array([p[0] for p in pending], dtype=np.intp)
        q_all = np.array([p[2] for p in pending])
        qd_all = np.array([p[3] for p in pending])
        led = np.array([p[4] for p in pending])
        i, ig = self.i_body, self.i_guide
        self.t[rows] = [p[1] for p in pending]
        self.q[rows] = q_all[:, i:i + 6]
        self.qd[rows] = qd_all[:, i:i + 6]
        aux = self.aux
        aux[rows, _A_XG] = q_all[:, ig]
        aux[rows, _A_VG] = qd_all[:, ig]
        aux[rows, _A_WEIGHT] = [p[5] for p in pending]
        aux[rows, _A_EXT] = np.array([p[6] for p in pending], dtype=float) + led[:, K.L_E_FRAME]
        aux[rows, _A_TOW] = led[:, K.L_E_TOW]
        aux[rows, _A_PATCH] = led[:, K.L_E_PATCH]
        aux[rows, _A_DAMP] = led[:, K.L_E_DAMP]

    def _untap(self, q, qd, t_state) -> None:
        """The solver stops before the step's force calls: fill a row still waiting for its record."""
        if self.tap is not None and self.tap[0] is not None:
            self.tap[0] = None
            self._evaluate_into(self.row - 1, q, qd, t_state)
