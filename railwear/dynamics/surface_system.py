"""The single wheelset on a vertical track, seeing the wheel surfaces r(s, τ) (issue 11; docs/roundness.md).

Hooks of ``railwear.dynamics.system.build_system(..., surface=..., vertical_track=...)``:

- :func:`surface_buffers` packs the radius deviation Δr(s, τ) of both wheels (``WheelSurface``) on the
  kernel's arc-length nodes, plus the (s, τ) deposits, into the ``surface`` tuple of
  ``wheelset_force_kernel`` (railwear.dynamics._surface);
- :func:`add_vertical_track` adds the lumped vertical track of ``railwear.track.vertical`` under the
  wheelset as Exudyn items: a rail-pair mass and a sleeper-pair mass (``Node1D`` + ``ObjectMass1D``), the
  pads and the ballast as ``ObjectConnectorCoordinateSpringDamper`` (rail–sleeper, sleeper–ground). The
  per-wheel parameters are doubled (two wheels, two rails in parallel; the in-phase "bounce" of the pair:
  both wheels see the same rail displacement). The rail mass moves with the wheelset along x (a point
  receptance, as the lumped model is);
- :func:`make_force_function`: the Exudyn force user function of the ``ObjectGenericODE2`` over the
  wheelset node and the rail node: it hands the rail's displacement and velocity to the kernel
  (``P_TRACK_Z``, ``P_TRACK_VZ``) and returns the wheel–rail force's reaction on the rail.

Damping of the time-domain track: the viscous dampings of the ``VerticalTrack`` plus its loss factors
turned into viscous ones at a reference frequency f_ref, c = c_v + η k/(2π f_ref) (equal dissipation per
cycle at f_ref; :func:`viscous_track`), by default at the track's P2 frequency with the wheelset.
Energy check: the work done on the track is not in the kernel's ledger (the track items are Exudyn's),
so ``energy_balance`` of a run on the vertical track is not closed; it is not used there.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from . import _kernels as K

GRID_MATCH_TOL_M = 1e-9  # surface s nodes must equal the kernel's profile nodes to this [m]


def _surfaces_pair(surface):
    from railwear.roundness.surface import WheelSurface

    pair = (surface, surface) if isinstance(surface, WheelSurface) else tuple(surface)
    if len(pair) != 2 or not all(isinstance(w, WheelSurface) for w in pair):
        raise ValueError("surface: expected a railwear.roundness.WheelSurface or a (left, right) pair of them")
    if pair[0].n_tau != pair[1].n_tau:
        raise ValueError(f"surface: the left and right wheels have {pair[0].n_tau} and {pair[1].n_tau} τ nodes; "
                         "expected the same grid")
    return pair


def surface_buffers(surface, profile_s: np.ndarray):
    """The kernel's ``surface`` tuple (dev, dep_energy, dep_wear, line_tmp) for ``surface`` (a WheelSurface
    for both wheels or a (left, right) pair) on the kernel's nodes ``profile_s`` (2, n_s) [m].
    ValueError naming ``surface`` when a wheel's s grid does not match the profile nodes."""
    pair = _surfaces_pair(surface)
    n_s = profile_s.shape[1]
    for side, w in zip(("left", "right"), pair):
        s = np.asarray(w.s, dtype=float)
        k = 0 if side == "left" else 1
        if s.size != n_s:
            raise ValueError(f"surface ({side} wheel): {s.size} profile nodes, the dynamics' wheel profile has "
                             f"{n_s}; build the surface on the same profile")
        off = float(np.max(np.abs(s - profile_s[k])))
        if off > GRID_MATCH_TOL_M:
            raise ValueError(f"surface ({side} wheel): its arc-length nodes differ from the wheel profile's by "
                             f"up to {off:.3g} m (> {GRID_MATCH_TOL_M:g} m); build the surface on the same profile")
    n_t = pair[0].n_tau
    dev = np.ascontiguousarray(np.stack([w.radius_deviation() for w in pair]), dtype=float)
    return (dev, np.zeros((2, n_s, n_t)), np.zeros((2, n_s, n_t)), np.zeros(n_s))


def viscous_track(track, pad_frequency_Hz: float, ballast_frequency_Hz: float):
    """The VerticalTrack with its loss factors η turned into viscous dampings, each at its own reference
    frequency [Hz]: c = c_v + η·k/(2π f_ref), η → 0 (the same dissipation per cycle at f_ref)."""
    for name, f in (("pad_frequency_Hz", pad_frequency_Hz), ("ballast_frequency_Hz", ballast_frequency_Hz)):
        if not (math.isfinite(f) and f > 0):
            raise ValueError(f"{name}: expected > 0, got {f!r}")
    wp, wb = 2.0 * math.pi * pad_frequency_Hz, 2.0 * math.pi * ballast_frequency_Hz
    return replace(track, pad_loss_factor=0.0, ballast_loss_factor=0.0,
                   pad_damping_Ns_per_m=track.pad_damping_Ns_per_m + track.pad_loss_factor
                   * track.pad_stiffness_N_per_m / wp,
                   ballast_damping_Ns_per_m=track.ballast_damping_Ns_per_m + track.ballast_loss_factor
                   * track.ballast_stiffness_N_per_m / wb)


def time_domain_track(track, mass_per_wheel_kg: float, contact_stiffness_N_per_m: float):
    """The track of the Exudyn model: loss factors made viscous where each element works — the ballast's
    at the P2 mode (first coupled mode), the pad's at the wheel-and-rail-on-pad mode (second), both from
    railwear.track.vertical.coupled_natural_frequencies with the wheel mass per wheel on the Hertz spring."""
    from railwear.track.vertical import coupled_natural_frequencies

    tr = track.validated("vertical_track")
    if tr.pad_loss_factor == 0.0 and tr.ballast_loss_factor == 0.0:
        return tr
    f = coupled_natural_frequencies(tr, mass_per_wheel_kg, contact_stiffness_N_per_m)
    return viscous_track(tr, float(f[min(1, f.size - 1)]), float(f[0]))


def track_rates(track, mass_per_wheel_kg: float, contact_stiffness_N_per_m: float) -> dict:
    """|λ| [1/s] of the track for the RK44 step (railwear.dynamics.stepsize): the highest coupled mode
    and the damper rates c/m of the rail and the sleeper."""
    from railwear.track.vertical import coupled_natural_frequencies

    f = coupled_natural_frequencies(track, mass_per_wheel_kg, contact_stiffness_N_per_m)
    rates = {"vertical track (highest coupled mode)": 2.0 * math.pi * float(f[-1]),
             "rail pad damper": (track.pad_damping_Ns_per_m) / track.rail_mass_kg}
    if track.sleeper_mass_kg > 0:
        rates["ballast damper"] = (track.pad_damping_Ns_per_m + track.ballast_damping_Ns_per_m) / track.sleeper_mass_kg
    return rates


def static_track_deflection(track, load_N: float):
    """(rail, sleeper) static displacements [m] (< 0, down) of the PAIR track under the wheelset load [N]
    (per wheel parameters doubled): −W/(2k_p) − W/(2k_b), −W/(2k_b)."""
    zs = -load_N / (2.0 * track.ballast_stiffness_N_per_m)
    return zs - load_N / (2.0 * track.pad_stiffness_N_per_m), zs


def add_vertical_track(mbs, track, load_N: float, state=None):
    """Add the rail-pair and sleeper-pair masses with pads and ballast (Exudyn items) to ``mbs``.
    ``track``: a VerticalTrack per wheel with viscous damping only (:func:`viscous_track`). Starts at the
    static deflection under ``load_N`` [N] at rest, or from ``state`` (rail z, sleeper z, rail v, sleeper v).
    Returns the rail and sleeper node numbers."""
    import exudyn.utilities as eu

    tr = track.validated("vertical_track")
    if tr.pad_loss_factor != 0.0 or tr.ballast_loss_factor != 0.0:
        raise ValueError("vertical_track: expected viscous damping only (railwear.dynamics.surface_system."
                         "viscous_track turns loss factors into dampings)")
    if state is None:
        zr, zs = static_track_deflection(tr, load_N)
        vr = vs = 0.0
    else:
        zr, zs, vr, vs = (float(v) for v in state)
    hide_c = eu.VObjectConnectorCoordinateSpringDamper(show=False)
    n_rail = mbs.AddNode(eu.Node1D(referenceCoordinates=[0.0], initialCoordinates=[zr], initialVelocities=[vr]))
    n_sleeper = mbs.AddNode(eu.Node1D(referenceCoordinates=[0.0], initialCoordinates=[zs], initialVelocities=[vs]))
    mbs.AddObject(eu.ObjectMass1D(nodeNumber=n_rail, mass=2.0 * tr.rail_mass_kg,
                                  visualization=eu.VObjectMass1D(show=False)))
    # a massless sleeper (m_s = 0) would make the system singular: Exudyn needs a mass on every coordinate
    m_s = max(2.0 * tr.sleeper_mass_kg, 1e-6 * 2.0 * tr.rail_mass_kg)
    mbs.AddObject(eu.ObjectMass1D(nodeNumber=n_sleeper, mass=m_s, visualization=eu.VObjectMass1D(show=False)))
    n_ground = mbs.AddNode(eu.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    m_ground = mbs.AddMarker(eu.MarkerNodeCoordinate(nodeNumber=n_ground, coordinate=0))
    m_rail = mbs.AddMarker(eu.MarkerNodeCoordinate(nodeNumber=n_rail, coordinate=0))
    m_sleeper = mbs.AddMarker(eu.MarkerNodeCoordinate(nodeNumber=n_sleeper, coordinate=0))
    mbs.AddObject(eu.ObjectConnectorCoordinateSpringDamper(
        markerNumbers=[m_sleeper, m_rail], stiffness=2.0 * tr.pad_stiffness_N_per_m,
        damping=2.0 * tr.pad_damping_Ns_per_m, visualization=hide_c))
    mbs.AddObject(eu.ObjectConnectorCoordinateSpringDamper(
        markerNumbers=[m_ground, m_sleeper], stiffness=2.0 * tr.ballast_stiffness_N_per_m,
        damping=2.0 * tr.ballast_damping_Ns_per_m, visualization=hide_c))
    return n_rail, n_sleeper


def track_coordinates(system):
    """(rail z, sleeper z, rail v, sleeper v) of the vertical track now [m, m/s] (None without track)."""
    nodes = system.buffers.get("track_nodes")
    if nodes is None:
        return None
    sd = system.mbs.systemData
    q = np.asarray(sd.GetODE2Coordinates())
    qd = np.asarray(sd.GetODE2Coordinates_t())
    idx = [system.mbs.GetNodeODE2Index(n) for n in nodes]  # rail, sleeper (or a network's nodes, issue 11)
    return np.array([q[i] for i in idx] + [qd[i] for i in idx])


def evaluate(system, q, qd, dt_deposit: float = 0.0):
    """``WheelsetSystem.evaluate`` with the surface and the current rail displacement (output rows)."""
    b = system.buffers
    params = system.params
    tc = track_coordinates(system)
    if tc is not None:
        params[K.P_TRACK_Z], params[K.P_TRACK_VZ] = tc[0], tc[2]
    K.wheelset_force_kernel(q, qd, 0.0, b["idle_ledger"], params, b["y_start"], b["y_step"], b["roll"],
                            b["elev"], b["data"], b["irr"], system.profile_s, b["work"], b["rot"], b["pats"],
                            b["px"], b["py"], b["pd"], b["strip"], b["gen"], b["patch"], b["rec"],
                            b["deposit"], b["strip_wear"], b["deposit_wear"], dt_deposit,
                            b["rail_nodes"], b["rail_dep"],
                            b.get("surface"))
    return b["gen"], b["patch"], b["rec"]


def make_force_function(system):
    """The Exudyn force user function of the wheelset (and rail node, when the vertical track is there)
    with the surface: as ``system._make_force_function`` plus the rail coordinate (force on it: minus the
    vertical wheel–rail force in track axes, gen_z + weight)."""
    b = system.buffers
    params, prof = system.params, system.profile_s
    kernel = K.wheelset_force_kernel
    gen, patch, rec = b["gen"], b["patch"], b["rec"]
    t0 = system.t0
    extra = system.extra_force
    fail = system.failure
    surface = b.get("surface")
    with_track = b.get("track_nodes") is not None
    args_head = (params, b["y_start"], b["y_step"], b["roll"], b["elev"], b["data"], b["irr"], prof, b["work"],
                 b["rot"], b["pats"], b["px"], b["py"], b["pd"], b["strip"], gen, patch, rec,
                 b["deposit"], b["strip_wear"], b["deposit_wear"])
    rail_n, rail_d = b["rail_nodes"], b["rail_dep"]
    ledger = b["ledger"]
    r_finite, l_calls, l_bad, l_active, l_h = K.R_FINITE, K.L_CALLS, K.L_BAD_STAGE, K.L_ACTIVE, K.L_H
    p_tz, p_tvz, p_w = K.P_TRACK_Z, K.P_TRACK_VZ, K.P_WEIGHT
    weights = K.RK44_B
    out = np.zeros(7 if with_track else 6)

    def force(mbs, t, itemIndex, q, q_t):
        qall = np.asarray(q, dtype=float)
        qdall = np.asarray(q_t, dtype=float)
        qa = np.ascontiguousarray(qall[0:6])
        qda = np.ascontiguousarray(qdall[0:6])
        try:
            if with_track:
                params[p_tz] = qall[6]
                params[p_tvz] = qdall[6]
            kernel(qa, qda, t, ledger, *args_head, 0.0, rail_n, rail_d, surface)
            if rec[r_finite] == 0.0:
                raise FloatingPointError("non-finite state or wheel-rail force")
            if ledger[l_bad] != 0.0:
                raise RuntimeError(f"unexpected RK44 stage sequence: force call {int(ledger[l_calls]) - 1} "
                                   f"at t = {t!r} s does not match the step {ledger[l_h]!r} s")
            out[0:6] = gen
            if with_track:
                out[6] = -(gen[2] + params[p_w])  # reaction of the vertical wheel-rail force on the rail
            if extra is not None:
                f = np.asarray(extra(t0 + t, qa, qda), dtype=float)
                if f.shape != (6,) or not np.all(np.isfinite(f)):
                    raise FloatingPointError(f"extra_force returned {f!r}, expected 6 finite numbers")
                if ledger[l_active] != 0.0:
                    stage = (int(ledger[l_calls]) - 1) & 3
                    system.external_energy += (weights[stage] * ledger[l_h]
                                               * float(f[0:3] @ qda[0:3] + f[3:6] @ qda[3:6]))
                out[0:6] += f
            return out
        except BaseException as exc:
            if not fail:
                fail.update(time=t0 + t, q=qa.copy(), qd=qda.copy(), error=exc)
            raise

    return force


def surface_deposits(system):
    """((2, n_s, n_τ) energy [J/m], wear [m³/m]) per (s, τ) cell, divided by the nodes' dual lengths as
    ``line_energy`` (Σ over τ = ``line_energy``, ``line_wear`` to round-off); None without a surface."""
    surface = system.buffers.get("surface")
    if surface is None:
        return None, None
    from .inputs import dual_lengths

    w = dual_lengths(system.profile_s)[:, :, None]
    return surface[1] / w, surface[2] / w


DEFAULT_TRACK_REFERENCE = "p2"  # loss factors → viscous at the track's undamped P2 frequency with the wheelset


def default_vertical_track(mass_per_wheel_kg: float, contact_stiffness_N_per_m: float):
    """The published lumped track (railwear.track.vertical.BALLASTED_60E1_MPE2017, lumped per wheel) as
    :func:`time_domain_track` makes it."""
    from railwear.track.vertical import BALLASTED_60E1_MPE2017, lumped_from_discrete

    return time_domain_track(lumped_from_discrete(BALLASTED_60E1_MPE2017), mass_per_wheel_kg,
                             contact_stiffness_N_per_m)


def attach(system, mbs, n_body: int, surface, vertical_track, contact_stiffness_N_per_m: float, state=None,
           safety: float = 0.4):
    """Hook of ``build_system``: add the surface buffers and the vertical track. ``vertical_track``: a
    VerticalTrack per wheel (loss factors made viscous at its P2 with the wheelset), None for the default
    published track, False for rigid rails. Returns (the generic object's node list, the force function,
    the static rail displacement to add to a fresh run's axle height [m])."""
    from railwear.track.vertical import VerticalTrack

    from .stepsize import choose_time_step

    b = system.buffers
    b["surface_mode"] = True
    if surface is not None:
        b["surface"] = surface_buffers(surface, system.profile_s)
        from .surface_graphics import show_surface  # a system built with graphics draws the surface (Fig. 14)

        show_surface(system, surface)
    nodes, dz = [n_body], 0.0
    from railwear.track.receptance_network import ReceptanceNetwork

    if isinstance(vertical_track, ReceptanceNetwork):  # the distributed track's network fit (network_track.py)
        from .network_track import attach_network

        nodes, dz = attach_network(system, mbs, n_body, vertical_track, contact_stiffness_N_per_m, state, safety)
        return nodes, make_force_function(system), dz
    if vertical_track is not False:
        m_wheel = 0.5 * system.mass
        if vertical_track is None:
            tr = default_vertical_track(m_wheel, contact_stiffness_N_per_m)
        elif isinstance(vertical_track, VerticalTrack):
            tr = time_domain_track(vertical_track, m_wheel, contact_stiffness_N_per_m)
        else:
            raise ValueError("vertical_track: expected a railwear.track.vertical.VerticalTrack, a railwear.track."
                             "receptance_network.ReceptanceNetwork, None (the published default) or False (rigid "
                             f"rails), got {type(vertical_track).__name__}")
        track_state = getattr(state, "track", None) if state is not None else None
        n_rail, n_sleeper = add_vertical_track(mbs, tr, system.params[K.P_WEIGHT], track_state)
        b["track_nodes"] = (n_rail, n_sleeper)
        b["vertical_track"] = tr
        nodes = [n_body, n_rail]
        rates = dict(system.step.rates)  # the track's modes may be stiffer than the wheelset's
        rates.update(track_rates(tr, m_wheel, contact_stiffness_N_per_m))
        system.step = (choose_time_step(rates, system.output_interval, safety=safety)
                       if system.step.limiting_mode != "user" else system.step._replace(rates=rates))
        if state is None:
            dz = static_track_deflection(tr, system.params[K.P_WEIGHT])[0]
    return nodes, make_force_function(system), dz
