"""The reduced wheelset's constraint functions from the contact table (railwear/dynamics/reduced_constraints.py):
the static balance at every node, the lateral force of the normal contacts and its potential, the node slopes.

Checked against the weight and roll-moment balance (exact), the elastic kernel's normal forces (sign and frame:
tests/dynamics/test_reduced.py's seam test) and exact slopes of a quadratic.
"""

from __future__ import annotations

import numpy as np
import pytest

from railwear.dynamics import _reduced_kernels as R
from railwear.dynamics.reduced_constraints import extend_valid_range, node_slopes, static_loads, valid_range
from railwear.geometry._layout import ANGLE

WEIGHT = 1813 * 9.81 + 1e5  # conftest's wheelset: m g + axle load [N]
E_STAR = 2.1e11 / (2 * (1 - 0.3**2))


def test_static_loads_balance_weight_and_roll_moment(s1002_table):
    st = static_loads(s1002_table, WEIGHT, E_STAR)
    lo, hi = valid_range(s1002_table, st)
    assert lo < -6e-3 and hi > 6e-3  # measured ±6.2 mm on S1002/60E1 1:40 (flange contact beyond)
    y = s1002_table.y_start + s1002_table.y_step * np.arange(st.shape[0])
    inside = (y >= lo - 1e-12) & (y <= hi + 1e-12)
    assert np.max(st[inside, R.S_RESIDUAL]) < 1e-9
    st = st[inside]
    data = np.asarray(s1002_table.data)[inside]
    n = st[:, R.S_N:R.S_N + 4].reshape(-1, 2, 2)
    pen = st[:, R.S_PEN:R.S_PEN + 4].reshape(-1, 2, 2)
    cos_d = np.cos(data[..., 7])
    np.testing.assert_allclose(np.sum(n * cos_d, axis=(1, 2)), WEIGHT, rtol=1e-9)
    # Hertz: a patch carries load exactly where it penetrates
    assert np.all((n > 0) == (pen > 0))
    # mirror symmetry of the symmetric wheelset: node k and node ny-1-k swap the wheels
    np.testing.assert_allclose(n[::-1, ::-1], n, rtol=1e-6, atol=1e-6 * WEIGHT)
    np.testing.assert_allclose(st[::-1, R.S_Z], st[:, R.S_Z], atol=1e-11)


def test_lateral_potential_is_the_normal_forces_and_has_no_well_at_the_contact_jump(s1002_table):
    st = static_loads(s1002_table, WEIGHT, E_STAR)
    data = np.asarray(s1002_table.data)
    sigma = np.array([1.0, -1.0])[None, :, None]
    # the definition (its sign and frame are checked against the elastic kernel in the seam test below)
    f_y = np.sum(st[:, R.S_N:R.S_N + 4].reshape(-1, 2, 2) * (-sigma * np.sin(data[..., ANGLE])), axis=(1, 2))
    np.testing.assert_allclose(st[:, R.S_DU], -f_y, rtol=1e-12, atol=1e-9)
    # U is -∫ F_y dy (trapezoid): the kernel's Hermite force is then the linear interpolation of F_y
    np.testing.assert_allclose(np.diff(st[:, R.S_U]), 0.5 * s1002_table.y_step * (st[1:, R.S_DU] + st[:-1, R.S_DU]),
                               rtol=1e-9, atol=1e-12)
    # the normal forces centre the wheelset: U rises from the centre node to both sides over the valid range
    # (the static energy W z_c + Σ 2/5 N δ falls by 0.9 J across the contact jump at y ≈ 0.25 mm)
    lo, hi = valid_range(s1002_table, st)
    y = s1002_table.y_start + s1002_table.y_step * np.arange(st.shape[0])
    k0 = int(np.argmin(np.abs(y)))
    inside = np.flatnonzero((y >= lo - 1e-12) & (y <= hi + 1e-12))
    assert np.all(np.diff(st[k0:inside[-1] + 1, R.S_U]) > 0.0)
    assert np.all(np.diff(st[inside[0]:k0 + 1, R.S_U]) < 0.0)


def test_node_slopes_do_not_difference_across_a_contact_jump(s1002_table):
    from railwear.dynamics._reduced_static import interval_jumps

    # a quadratic: central differences are exact inside, and between two jumps; next to one jump one-sided
    # (the exact slope at the smooth interval's midpoint); the end nodes one-sided
    h = 0.1e-3
    y = h * np.arange(9)
    v = 3.0 * y**2 - 2.0 * y
    jumps = np.array([False, False, True, True, False, False, True, False])  # intervals 2-3, 3-4, 6-7
    d = node_slopes(v, h, jumps)
    exact = 6.0 * y - 2.0
    np.testing.assert_allclose(d[[1, 3, 5]], exact[[1, 3, 5]], rtol=1e-12)
    np.testing.assert_allclose(d[[0, 2, 4, 6, 7, 8]], 6.0 * h * np.array([0.5, 1.5, 4.5, 5.5, 7.5, 7.5]) - 2.0,
                               rtol=1e-12)
    np.testing.assert_allclose(node_slopes(v, h, np.zeros(8, dtype=bool)), np.gradient(v, h), rtol=1e-13)
    with pytest.raises(ValueError, match="jumps"):
        node_slopes(v, h, jumps[:-1])
    # never into a node whose static balance is unsolved (beyond the valid range: the last valid node took a
    # slope of -28 from it on a worn profile), whether or not the intervals jump
    solved = np.ones(9, dtype=bool)
    solved[[0, 8]] = False
    e = node_slopes(v, h, np.array([True] * 8), solved)
    np.testing.assert_allclose(e[[1, 7]], 6.0 * h * np.array([1.5, 6.5]) - 2.0, rtol=1e-12)
    np.testing.assert_allclose(e[2:7], exact[2:7], rtol=1e-12)  # between two jumps: central
    assert e[0] == 0.0 and e[8] == 0.0
    with pytest.raises(ValueError, match="solved"):
        node_slopes(v, h, jumps, solved[:-1])
    with pytest.raises(ValueError, match="boolean"):
        node_slopes(v, h, jumps, solved.astype(float))
    # a lone usable interval is taken whether it jumps or not; an isolated solved node and a pair with one
    # unsolved node get zero
    lone = np.array([True, True, False, True, True, True, True, True, True])
    f = node_slopes(v, h, np.array([True, True] + [False] * 6), lone)  # node 1: its one usable interval jumps
    assert f[1] == pytest.approx(6.0 * 0.5 * h - 2.0) and f[3] == pytest.approx(6.0 * 3.5 * h - 2.0)
    assert f[0] == pytest.approx(6.0 * 0.5 * h - 2.0)
    isolated = np.array([True, False, True, False, True, True, True, True, True])
    assert node_slopes(v, h, np.zeros(8, dtype=bool), isolated)[2] == 0.0
    np.testing.assert_array_equal(node_slopes(v[:2], h, np.zeros(1, dtype=bool), np.array([True, False])), [0, 0])
    # new S1002/60E1 1:40: the left contact jumps between 0.2 and 0.3 mm, the right one between -0.3 and -0.2 mm
    st = static_loads(s1002_table, WEIGHT, E_STAR)
    out = np.zeros(st.shape[0] - 1, dtype=bool)
    interval_jumps(np.ascontiguousarray(s1002_table.data), st, out)
    mid = s1002_table.y_start + s1002_table.y_step * (np.arange(out.size) + 0.5)
    near = np.abs(mid) < 1e-3
    assert sorted(np.round(mid[near & out] * 1e3, 6)) == [-0.25, 0.25]
    # the valid range's edge nodes (±6.2 mm) take their slopes from inside: 0.324 against 0.301 at ±6.1 mm
    # (a central difference into the unsolved node at ±6.3 mm gave ∓38.6)
    lo, hi = valid_range(s1002_table, st)
    y = s1002_table.y_start + s1002_table.y_step * np.arange(st.shape[0])
    for edge, inner in ((hi, hi - s1002_table.y_step), (lo, lo + s1002_table.y_step)):
        ke, ki = (int(np.argmin(np.abs(y - v))) for v in (edge, inner))
        for field in (R.S_DZ, R.S_DROLL):
            assert 0.5 < st[ke, field] / st[ki, field] < 2.0, (edge, field, st[ke, field], st[ki, field])


def test_bad_input_names_the_argument(s1002_table):
    import types

    for kw, name in (({"weight": 0.0}, "weight"), ({"weight": float("nan")}, "weight"), ({"e_star": -1.0}, "e_star")):
        args = {"weight": WEIGHT, "e_star": E_STAR, **kw}
        with pytest.raises(ValueError, match=name):
            static_loads(s1002_table, args["weight"], args["e_star"])
    flat = types.SimpleNamespace(**{**vars(s1002_table), "y_step": 0.0})  # a table whose nodes coincide
    with pytest.raises(ValueError, match="table.y_step"):
        static_loads(flat, WEIGHT, E_STAR)
    with pytest.raises(ValueError, match="step"):
        node_slopes(np.zeros(3), 0.0, np.zeros(2, dtype=bool))



def test_rows_beyond_the_valid_range_continue_the_edge(s1002_table):
    """extend_valid_range: inside [y_lo, y_hi] every row as static_loads gave it; beyond, the edge node's loads,
    semi-axes, penetrations and slopes, and z_c, φ_c, U on the edge's tangent lines, so the valid range of the
    copy is the same. On new S1002/60E1 the unsolved rows beyond ±6.2 mm held z_c down to -7.4 mm and lateral
    forces up to 0.5 MN (static_loads' last Newton iterate)."""
    stat = static_loads(s1002_table, WEIGHT, E_STAR)
    y_lo, y_hi = valid_range(s1002_table, stat)
    out = extend_valid_range(stat, s1002_table.y_start, s1002_table.y_step, y_lo, y_hi)
    y = s1002_table.y_start + s1002_table.y_step * np.arange(stat.shape[0])
    inside = (y >= y_lo - 1e-12) & (y <= y_hi + 1e-12)
    assert 0 < inside.sum() < y.size and np.array_equal(out[inside], stat[inside])
    assert np.max(np.abs(stat[~inside, R.S_DU])) > 1e5  # the unsolved rows: what the kernel read before
    assert valid_range(s1002_table, out) == (y_lo, y_hi)
    for edge, beyond in ((int(np.flatnonzero(inside)[-1]), y > y_hi + 1e-12), (int(np.flatnonzero(inside)[0]),
                                                                                 y < y_lo - 1e-12)):
        d = y[beyond] - y[edge]
        for field in [R.S_N + i for i in range(4)] + [R.S_A + i for i in range(4)] + [R.S_B + i for i in range(4)] \
                + [R.S_PEN + i for i in range(4)] + [R.S_DZ, R.S_DROLL, R.S_DU]:
            assert np.all(out[beyond, field] == stat[edge, field])
        for value, slope in ((R.S_Z, R.S_DZ), (R.S_ROLL, R.S_DROLL), (R.S_U, R.S_DU)):
            assert np.allclose(out[beyond, value], stat[edge, value] + stat[edge, slope] * d, rtol=0, atol=1e-15)
        assert np.all(out[beyond, R.S_RESIDUAL] == stat[beyond, R.S_RESIDUAL])
    with pytest.raises(ValueError, match="y_lo, y_hi"):
        extend_valid_range(stat, s1002_table.y_start, s1002_table.y_step, y_lo + 0.3 * s1002_table.y_step, y_hi)
    with pytest.raises(ValueError, match="y_step"):
        extend_valid_range(stat, s1002_table.y_start, 0.0, y_lo, y_hi)
    with pytest.raises(ValueError, match="stat"):
        extend_valid_range(stat[:, :5], s1002_table.y_start, s1002_table.y_step, y_lo, y_hi)
