"""The vehicle run's pre-step function and output rows (private to railwear/vehicle/simulate.py).

``_Recorder`` is Exudyn's pre-step user function of a vehicle run: it checks the RK44 call count, follows the
design line for the coming step (κ, specific load and gauge widening per body, the suspension connectors'
curve offsets; docs/performance.md "Following the design line") and stores the output rows. A row takes its
kernel outputs and coordinates from the step's first RK44 stage call (the force function's tap), with a
recording call where that call cannot give them (docs/dynamics.md, docs/performance.md "The recorder's tap").
"""

from __future__ import annotations

import numpy as np

from railwear.dynamics import _kernels as K
from railwear.dynamics import _vehicle_kernels as VK
from railwear.dynamics.deposit_spec import activate_ledger
from railwear.dynamics.result import fail_non_finite

from ._line_kernels import offset_update
from .assembly import VehicleSystem

# scalar columns: t, x of the guide, towing power, patch power, mechanical energy, then the ledger's
# running energies: towing, patch, dampers, frame
_NS = 9
# speed per section: the guide frame's speed error decays with this time constant [s] on top of the
# profile's acceleration V V'(s) (a drift correction, short against a transition's seconds)
SPEED_TIME_CONSTANT_S = 0.2


class _Recorder:
    """Pre-step function: checks the RK44 call count and stores an output row every ``every`` steps.

    A row at t_n takes the state and the running energies here, and the kernel's coordinates and outputs
    from the step's first force call, the RK44 stage at (t_n, q_n, qd_n) itself (the force function's
    ``tap``, railwear/vehicle/assembly.py): no extra kernel evaluation per row (issue 13 item 1). The
    rows' energies, positions and per-wheel arrays are formed once at the end, vectorised (:meth:`finish`).
    One recording kernel call (no ledger, no deposit) is left where no stage call has the row's inputs:
    the final row after the solve, a step the solver will not take (a wheelset left the table), and a
    step where ``follow_line`` changed the kernel's parameters (κ, widening, speed, connector offsets):
    that call runs with the parameters before the change, as the row's time has them.
    ``reevaluate = True`` (class attribute) restores the earlier path, one recording call and the numpy of
    the row in :meth:`sample` per row (the reference of tests/vehicle/test_recorder_tap.py).
    """

    reevaluate = False

    def __init__(self, system: VehicleSystem, n_steps: int, every: int):
        self.sys = system
        self.h = system.step.time_step
        self.every = every
        nt = n_steps // every + 2
        self.nt = nt
        nb, nw = len(system.nodes), system.n_wheelsets
        self.k = 0
        self.row = 0
        self.scalars = np.zeros((nt, _NS))
        self.patch = np.zeros((nt, nw, 2, 2, K.NPOUT))
        self.rec = np.zeros((nt, nw, K.NREC))
        self.pos = np.zeros((nt, nb, 3))
        self.rot = np.zeros((nt, nb, 3))
        self.vel = np.zeros((nt, nb, 3))
        self.stop_reason = ""
        # the rows as stored during the run (tap path): coordinates, the kernel's outputs (record_slice of
        # out), the running energies (t, towing, patch, dampers, frame + load work) and the bodies' loads
        self.tap = system.tap
        self.tap[0] = None
        self.record_slice = system.record_slice()
        n_q = 6 * nb + 3 * len(system.track_nodes)
        self.q_rows = np.zeros((nt, n_q))
        self.qd_rows = np.zeros((nt, n_q))
        self.out_rows = np.zeros((nt, self.record_slice.stop - self.record_slice.start))
        self.aux = np.zeros((nt, 5))
        self.load_rows = np.zeros((nt, nb, 3))
        led = activate_ledger(system.ledger, self.h, system.deposit_quadrature)
        idx = np.concatenate([np.arange(i, i + 6) for i in system.ode2_index]
                              + [np.arange(i, i + 3) for i in system.track_index])
        self.idx = idx
        # potential of the mass-proportional loads: -Σ m_i b_i·x_i (b_i per body, from the design line)
        nb_ = len(system.nodes)
        self.body_load = np.zeros((nb_, 3))
        self.body_load[:, 1:] = system.body_loads
        # where the line varies, the loads are updated each step at the bodies' distances; a change of
        # b at fixed x changes the load potential without work of the bodies: booked as external work
        self.load_work = 0.0
        self.follow = system.plan is not None and (not system.plan.constant or system.plan.variable_speed)
        self.i_speed = VK.NV_HEAD + K.P_SPEED + K.NPARAM * np.arange(system.n_wheelsets)
        self.s_ref = system.ref[:, 0].copy()  # all bodies (the guide frame last: the body of kind "bogie")
        # suspension connectors (VK.C_* rows) whose curve offset follows κ at their bodies (curve_offsets):
        # those with a stiffness between bodies at different x; a change of the offset at fixed x changes
        # the spring energy without work of the bodies: booked as external work (with the load work)
        nc = int(system.params[VK.V_NC])
        o = int(system.params[VK.V_OFF_CONN])
        rows = system.params[o:o + VK.NCF * nc].reshape(nc, VK.NCF) if nc else np.zeros((0, VK.NCF))
        ia, ib = rows[:, VK.C_A].astype(int), rows[:, VK.C_B].astype(int)
        d = system.ref[ib, 0] - system.ref[ia, 0]
        sel = np.nonzero((d != 0.0) & np.any(rows[:, VK.C_K:VK.C_K + 3] != 0.0, axis=1))[0]
        self.c_sel, self.c_ia, self.c_ib, self.c_d = sel, ia[sel], ib[sel], d[sel]
        self.c_rows = rows[sel]
        self.c_off_index = (o + VK.NCF * sel)[:, None] + VK.C_OFF + np.arange(3)
        self.c_base = system.conn_base[sel] if system.conn_base is not None else np.zeros((len(sel), 3))
        self.offset_updates = 0
        self.c_q = None  # set on the first follow_offsets (with its work arrays)
        self.c_rows = np.ascontiguousarray(self.c_rows, dtype=float)
        self.c_base = np.ascontiguousarray(self.c_base, dtype=float)
        self.c_ia, self.c_ib = np.ascontiguousarray(self.c_ia, dtype=np.int64), np.ascontiguousarray(self.c_ib, dtype=np.int64)
        self.c_d = np.ascontiguousarray(self.c_d, dtype=float)
        self.last_kappa = None  # κ of every body at the last follow_line (None: not evaluated yet)
        self.i_kappa = VK.NV_HEAD + K.P_KAPPA + K.NPARAM * np.arange(system.n_wheelsets)

    def state(self):
        sd = self.sys.mbs.systemData
        q = np.asarray(sd.GetODE2Coordinates())[self.idx]
        qd = np.asarray(sd.GetODE2Coordinates_t())[self.idx]
        return np.ascontiguousarray(q), np.ascontiguousarray(qd)

    def sample(self, t_state, q, qd):
        s = self.sys
        gen, patch, rec, vrec, _, _ = s.evaluate(q, qd)
        if vrec[VK.VR_FINITE] == 0.0:
            fail_non_finite(s.failure, s.t0 + t_state, q, qd)
        if self.row >= self.nt:
            return
        nb = len(s.nodes)
        qq = q[:6 * nb].reshape(nb, 6)
        vv = qd[:6 * nb].reshape(nb, 6)
        m = s.masses
        ke = 0.5 * float(np.sum(m * np.sum(vv[:, 0:3] ** 2, axis=1)) + np.sum(s.inertias * vv[:, 3:6] ** 2))
        vt = qd[6 * nb:].reshape(-1, 3)  # rail pairs (no weight: carried at rest)
        ke += 0.5 * (s.track_mass * float(np.sum(vt[:, 0] ** 2 + vt[:, 2] ** 2))
                     + s.track_mass_lateral * float(np.sum(vt[:, 1] ** 2)))
        pos = s.ref + qq[:, 0:3]
        pe = -float(np.sum(m * np.sum(pos * self.body_load, axis=1))) + vrec[VK.VR_E_SPRING]
        led = s.ledger
        r = self.row
        self.scalars[r] = (t_state, pos[s.i_guide, 0], vrec[VK.VR_P_TOW], vrec[VK.VR_P_PATCH], ke + pe,
                           led[K.L_E_TOW], led[K.L_E_PATCH], led[K.L_E_DAMP], led[K.L_E_FRAME] + self.load_work)
        self.patch[r] = patch
        self.rec[r] = rec
        self.pos[r] = pos
        self.rot[r] = qq[:, 3:6]
        self.vel[r] = vv[:, 0:3]
        self.row += 1

    def _store(self, t_state):
        """The row's time and running energies (before the step's calls and ``follow_line``); its index, or
        None when the rows are full."""
        r = self.row
        if r >= self.nt:
            return None
        led = self.sys.ledger
        aux = self.aux[r]
        aux[0] = t_state
        aux[1] = led[K.L_E_TOW]
        aux[2] = led[K.L_E_PATCH]
        aux[3] = led[K.L_E_DAMP]
        aux[4] = led[K.L_E_FRAME] + self.load_work
        self.load_rows[r] = self.body_load
        self.row += 1
        return r

    def _evaluate_into(self, r, q, qd, t_state):
        """One recording kernel call at (q, qd) (no ledger, no deposit) into row ``r`` (None: only the
        finiteness check), as :meth:`sample`."""
        s = self.sys
        s.evaluate(q, qd)
        if s.out[self.record_slice.stop - VK.NVREC + VK.VR_FINITE] == 0.0:
            fail_non_finite(s.failure, s.t0 + t_state, q, qd)
        if r is not None:
            self.q_rows[r] = q
            self.qd_rows[r] = qd
            self.out_rows[r] = s.out[self.record_slice]

    def record(self, t_state, q, qd):
        """A row at (q, qd) of time t_state with a recording call (the final row)."""
        if self.reevaluate:
            self.sample(t_state, q, qd)
        else:
            self._evaluate_into(self._store(t_state), q, qd, t_state)

    def finish(self):
        """The stored rows' scalars, body positions, rotations, velocities, patch outputs and records
        (tap path; the columns and formulas of :meth:`sample`, vectorised over the rows)."""
        if self.reevaluate:
            return
        s = self.sys
        n = self.row
        nb, nw = len(s.nodes), s.n_wheelsets
        q, qd = self.q_rows[:n], self.qd_rows[:n]
        o = self.out_rows[:n]
        n_patch = nw * 4 * K.NPOUT
        self.patch[:n] = o[:, :n_patch].reshape(n, nw, 2, 2, K.NPOUT)
        self.rec[:n] = o[:, n_patch:n_patch + nw * K.NREC].reshape(n, nw, K.NREC)
        self.rec[:n, :, K.R_WEAR_RATE] = 0.0  # a stage call evaluates the wear rate; a recording call leaves 0
        vrec = o[:, n_patch + nw * K.NREC:]
        qq = q[:, :6 * nb].reshape(n, nb, 6)
        vv = qd[:, :6 * nb].reshape(n, nb, 6)
        m = s.masses
        ke = 0.5 * (np.sum(m * np.sum(vv[:, :, 0:3] ** 2, axis=2), axis=1)
                    + np.sum(s.inertias * vv[:, :, 3:6] ** 2, axis=(1, 2)))
        vt = qd[:, 6 * nb:].reshape(n, -1, 3)  # rail pairs (no weight: carried at rest)
        ke += 0.5 * (s.track_mass * np.sum(vt[:, :, 0] ** 2 + vt[:, :, 2] ** 2, axis=1)
                     + s.track_mass_lateral * np.sum(vt[:, :, 1] ** 2, axis=1))
        pos = s.ref + qq[:, :, 0:3]
        pe = -np.sum(m * np.sum(pos * self.load_rows[:n], axis=2), axis=1) + vrec[:, VK.VR_E_SPRING]
        a = self.aux[:n]
        sc = self.scalars[:n]
        sc[:, 0] = a[:, 0]
        sc[:, 1] = pos[:, s.i_guide, 0]
        sc[:, 2] = vrec[:, VK.VR_P_TOW]
        sc[:, 3] = vrec[:, VK.VR_P_PATCH]
        sc[:, 4] = ke + pe
        sc[:, 5:9] = a[:, 1:5]
        self.pos[:n] = pos
        self.rot[:n] = qq[:, :, 3:6]
        self.vel[:n] = vv[:, :, 0:3]

    def follow_line(self, t_state):
        """Each body at its own distance along the design line for the coming step (mid-step distance):
        κ per wheelset into the kernel's parameters, the specific load per body into its Exudyn load."""
        s = self.sys
        if s.plan.variable_speed:
            v_mid, s_guide = self.follow_speed()
            s_now = s_guide + self.s_ref
        else:
            v_mid = s.speed
            s_now = s.s_start + s.speed * (t_state + 0.5 * self.h) + self.s_ref
        # one kernel call for κ, the specific load and the widening of every body (wheelsets first)
        kappa, b, widening = s.plan.kappa_load_widening(v_mid, s_now)
        b = b[:s.i_guide]
        s.params[self.i_kappa] = kappa[:s.n_wheelsets]
        if s.plan.line is not None:  # issue 9 item 5: the gauge widening at each wheelset into the contact lookup
            s.params[self.i_kappa + (K.P_WIDENING - K.P_KAPPA)] = widening[:s.n_wheelsets]
        q = None
        if len(self.c_sel) and not (self.last_kappa is not None and np.array_equal(kappa, self.last_kappa)):
            # the offsets are a function of κ alone: where no body's κ changed since the last step, neither
            # did they (on tangents and curve bodies: most steps; the evaluation cost ≈ 0.2 ms per step)
            q = self.follow_offsets(kappa)
        self.last_kappa = kappa
        old = self.body_load[:s.i_guide, 1:]
        if np.array_equal(b, old):
            return
        if q is None:
            q = np.asarray(s.mbs.systemData.GetODE2Coordinates())[self.idx]
        nb = len(s.nodes)
        pos = s.ref + q[:6 * nb].reshape(nb, 6)[:, 0:3]
        m = s.masses[:s.i_guide]
        self.load_work += -float(np.sum(m * np.sum(pos[:s.i_guide, 1:] * (b - old), axis=1)))
        loads = s.load_numbers
        n_loads = len(loads)
        for i in np.nonzero(np.any(b[:n_loads] != old[:n_loads], axis=1))[0].tolist():  # the loads that changed
            s.mbs.SetLoadParameter(loads[i], "loadVector", [0.0, float(b[i, 0]), float(b[i, 1])])
        self.body_load[:s.i_guide, 1:] = b

    def _tap_row(self, t_state, calls):
        """Store the row of this output step and let the step's first force call fill its coordinates and
        outputs. With ``follow`` the kernel's parameters may change for the step: where they did, the row
        is evaluated with the parameters before the change (a recording call, as :meth:`sample`)."""
        r = self._store(t_state)
        if not self.follow:
            if r is not None:
                self.tap[0] = (self.q_rows[r], self.qd_rows[r], self.out_rows[r], calls + 1)
            return
        params = self.sys.params
        before = params.copy()
        self.follow_line(t_state)
        if r is None:
            return
        if np.array_equal(params, before):  # the stage call has the row's inputs
            self.tap[0] = (self.q_rows[r], self.qd_rows[r], self.out_rows[r], calls + 1)
            return
        after = params.copy()
        params[:] = before
        try:
            self._evaluate_into(r, *self.state(), t_state)
        finally:
            params[:] = after

    def follow_speed(self):
        """Speed per section (railwear/vehicle/line.py): the guide frame's force for the coming step,
        m_guide (V V'(s) + (V(s) - v)/SPEED_TIME_CONSTANT_S) at its mid-step distance, and the mid-step
        speed into every wheelset's P_SPEED (creepages, turning rate). Returns (v_mid, s_guide_mid)."""
        s = self.sys
        sd = s.mbs.systemData
        ig = s.ode2_index[s.i_guide]
        xg = float(sd.GetODE2Coordinates()[ig])
        vg = float(sd.GetODE2Coordinates_t()[ig])
        s_mid = xg + 0.5 * self.h * vg
        v_target = float(s.plan.speed_at([s_mid])[0])
        a = v_target * float(s.plan.speed_gradient([s_mid])[0]) + (v_target - vg) / SPEED_TIME_CONSTANT_S
        s.mbs.SetLoadParameter(s.guide_load, "loadVector", [s.guide_mass * a, 0.0, 0.0])
        v_mid = vg + 0.5 * self.h * a
        s.params[self.i_speed] = v_mid
        return v_mid, s_mid

    def follow_offsets(self, kappa):
        """The suspension connectors' curve offsets at κ of their bodies now: Exudyn's ``offset`` and the
        kernel's C_OFF where they changed, the spring energy change at the present state booked as work
        (one compiled call, railwear/vehicle/_line_kernels.py). Returns the present coordinates q (read from
        Exudyn for the offsets' spring energy)."""
        s = self.sys
        rows = self.c_rows
        if self.c_q is None:
            n = len(self.c_sel)
            self.c_new, self.c_changed, self.c_scratch = np.empty((n, 3)), np.empty(n), np.empty(15)
            self.c_ref = np.ascontiguousarray(s.ref, dtype=float)
        q = np.asarray(s.mbs.systemData.GetODE2Coordinates())[self.idx]
        self.c_q = q
        de = offset_update(np.ascontiguousarray(kappa, dtype=float), self.c_ia, self.c_ib, self.c_d, self.c_base,
                           rows, q, self.c_ref, self.c_new, self.c_changed, self.c_scratch)
        changed = np.nonzero(self.c_changed)[0]
        if not changed.size:
            return q
        new = self.c_new
        self.load_work += de
        objects = s.conn_objects
        for c, off in zip(self.c_sel[changed].tolist(), new[changed].tolist()):
            s.mbs.SetObjectParameter(objects[c], "offset", off)
        s.params[self.c_off_index[changed]] = new[changed]
        self.c_rows[changed, VK.C_OFF:VK.C_OFF + 3] = new[changed]
        self.offset_updates += 1
        return q

    def prestep(self, mbs, t):
        t_state = t - self.h
        ledger = self.sys.ledger
        try:
            calls = int(ledger[K.L_CALLS])
            if calls != K.RK44_STAGES * self.k:
                raise RuntimeError(f"unexpected RK44 stage sequence: {calls} force calls before step {self.k}, "
                                   f"expected {K.RK44_STAGES * self.k} (4 per step)")
            if self.k % self.every == 0:
                if self.reevaluate or ledger[K.L_OUT_OF_TABLE] != 0.0:  # (the solver stops: no stage call)
                    self.record(t_state, *self.state())
                    if self.follow:
                        self.follow_line(t_state)
                else:
                    self._tap_row(t_state, calls)
            elif self.follow:
                self.follow_line(t_state)
            self.k += 1
        except BaseException as exc:
            if not self.sys.failure:
                self.sys.failure.update(time=self.sys.t0 + t_state, q=None, qd=None, error=exc)
            raise
        if ledger[K.L_OUT_OF_TABLE] != 0.0:
            self.stop_reason = f"a wheelset left the contact table range at t = {self.sys.t0 + t_state:.6g} s"
            return False
        return True
