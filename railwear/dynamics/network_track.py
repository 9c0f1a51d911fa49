"""The distributed vertical track as Exudyn items: a passive receptance network under the wheelset (issue 11).

``simulate(..., vertical_track=ReceptanceNetwork)`` (railwear.track.receptance_network; preset
``NETWORK_60E1_MPE2017``, the fit of the Timoshenko rail on discrete supports) builds, for the rail pair
under the single wheelset, one ``Node1D`` + ``ObjectMass1D`` per network coordinate (the contact node
first, then the branch masses) and one ``ObjectConnectorCoordinateSpringDamper`` per spring–dashpot
pair of the network, every parameter doubled (two wheels, two rails in parallel: the in-phase bounce,
as railwear.dynamics.surface_system.add_vertical_track does for the lumped track). The contact node is
the "rail" coordinate of the wheelset's generic object (``P_TRACK_Z``, ``P_TRACK_VZ``); the network is
started at its static deflection under the wheelset's load. The RK44 step takes the largest
|eigenvalue| of the damped network with the wheel mass on the Hertz spring.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

_ABSENT = 0.0  # a spring or dashpot of exactly zero is not built (no Exudyn item)


def network_rate(network, wheel_mass_kg: float, contact_stiffness_N_per_m: float) -> float:
    """Largest |λ| [1/s] of the damped network with the wheel mass on the Hertz spring (per rail; the
    doubled pair has the same eigenvalues): the first-order system matrix of (M, C, K)."""
    M, C, K = network.matrices()
    n = M.shape[0] + 1
    M2, C2, K2 = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
    M2[0, 0], M2[1:, 1:], C2[1:, 1:], K2[1:, 1:] = wheel_mass_kg, M, C, K
    K2[:2, :2] += contact_stiffness_N_per_m * np.array([[1.0, -1.0], [-1.0, 1.0]])
    minv = np.diag(1.0 / np.diag(M2))
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-minv @ K2, -minv @ C2]])
    return float(np.max(np.abs(scipy.linalg.eigvals(A))))


def add_network_track(mbs, network, load_N: float, state=None):
    """Add the network (rail pair: parameters doubled) to ``mbs``; start at the static deflection under
    ``load_N`` [N] or from ``state`` = (coordinates..., velocities...) of a previous run. Returns the node
    numbers, the contact node first."""
    import exudyn.utilities as eu

    net = network.validated("vertical_track")
    M, _, _ = net.matrices()
    n = M.shape[0]
    if state is None:
        q0, v0 = net.static_deflection(load_N / 2.0), np.zeros(n)  # per rail: half the load
    else:
        st = np.asarray(state, dtype=float)
        if st.shape != (2 * n,):
            raise ValueError(f"state.track: expected {2 * n} values for this network, got {st.shape}")
        q0, v0 = st[:n], st[n:]
    hide = eu.VObjectConnectorCoordinateSpringDamper(show=False)
    nodes, markers = [], []
    for j in range(n):
        nd = mbs.AddNode(eu.Node1D(referenceCoordinates=[0.0], initialCoordinates=[float(q0[j])],
                                   initialVelocities=[float(v0[j])]))
        mbs.AddObject(eu.ObjectMass1D(nodeNumber=nd, mass=2.0 * float(M[j, j]),
                                      visualization=eu.VObjectMass1D(show=False)))
        nodes.append(nd)
        markers.append(mbs.AddMarker(eu.MarkerNodeCoordinate(nodeNumber=nd, coordinate=0)))
    n_ground = mbs.AddNode(eu.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    m_ground = mbs.AddMarker(eu.MarkerNodeCoordinate(nodeNumber=n_ground, coordinate=0))

    def connect(ma, mb, k, c):
        if k != _ABSENT or c != _ABSENT:
            mbs.AddObject(eu.ObjectConnectorCoordinateSpringDamper(
                markerNumbers=[ma, mb], stiffness=2.0 * float(k), damping=2.0 * float(c), visualization=hide))

    connect(m_ground, markers[0], net.ground_stiffness_N_per_m, net.ground_damping_Ns_per_m)
    k, c, _, g, d = net._arrays()
    for j in range(net.n_branches):
        connect(markers[0], markers[j + 1], k[j], c[j])
        connect(m_ground, markers[j + 1], g[j], d[j])
    return nodes


def attach_network(system, mbs, n_body: int, network, contact_stiffness_N_per_m: float, state=None,
                   safety: float = 0.4):
    """The network branch of railwear.dynamics.surface_system.attach: build it, register its nodes and
    the step's rate. Returns (generic object's nodes, static contact-node displacement [m])."""
    from . import _kernels as K
    from .stepsize import choose_time_step

    b = system.buffers
    track_state = getattr(state, "track", None) if state is not None else None
    nodes = add_network_track(mbs, network, system.params[K.P_WEIGHT], track_state)
    b["track_nodes"] = tuple(nodes)
    b["vertical_track"] = network
    rates = dict(system.step.rates)  # a user's step keeps its h, and the guard's static check sees the network
    rates["vertical track network (largest |eigenvalue|)"] = network_rate(network, 0.5 * system.mass,
                                                                         contact_stiffness_N_per_m)
    system.step = (choose_time_step(rates, system.output_interval, safety=safety)
                   if system.step.limiting_mode != "user" else system.step._replace(rates=rates))
    dz = float(network.static_deflection(system.params[K.P_WEIGHT] / 2.0)[0]) if state is None else 0.0
    return [n_body, nodes[0]], dz
