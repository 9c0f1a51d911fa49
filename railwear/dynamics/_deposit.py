"""Line-energy deposit of one FASTSIM patch onto the wheel-profile nodes (private; docs/dynamics.md).

Called by ``railwear.dynamics._kernels.wheelset_force_kernel`` and ``railwear.dynamics._reduced_kernels``
(listed in ``_cache_guard.DEPENDENCIES``: Numba's cache of the caller does not notice changes here; the
package-wide key of ``railwear._cache_guard`` covers this private module).
"""

from __future__ import annotations

import numba
import numpy as np

ONE = np.uint64(1)  # the walks' unsigned index step


@numba.njit(cache=True, inline="always")
def interval_of(s_nodes, lo, i0):
    """The interval i of the non-decreasing nodes with s_i <= lo < s_i+1 (s_first <= lo < s_last): a binary
    search when ``i0`` < 0 (the first strip of a patch), else a walk from the previous strip's ``i0`` (the
    next strip lies next to it, a strip being a few node spacings wide: a step or a few; as a binary search
    per strip it was half of the deposit's cost, issue 13, tests/dynamics/test_deposit_search.py)."""
    n = s_nodes.shape[0]
    if i0 < 0:
        i0 = 0
        i1 = n - 1
        while i1 - i0 > 1:
            mid = (i0 + i1) // 2
            if s_nodes[mid] <= lo:
                i0 = mid
            else:
                i1 = mid
        return i0
    while i0 > 0 and s_nodes[i0] > lo:
        i0 -= 1
    while i0 < n - 2 and s_nodes[i0 + 1] <= lo:
        i0 += 1
    return i0


@numba.njit(cache=True, error_model="numpy")
def deposit_line_energy(s_nodes, s_c, sigma, b, nyc, strip_power, power, dt, dep):
    """Book the strip energies (strip_power·Δy·dt [J]) onto the arc-length nodes.

    Strip j covers s_c + σ·y_j ± Δy/2 along the wheel profile (docs/conventions.md). Its energy is spread
    uniformly over that width and integrated against the nodes' hat functions (a conservative remap:
    the booked energies add up to the patch energy and keep its first moment), so that neither a fine
    nor a coarse node spacing aliases the strips. Parts beyond the profile ends go to the end nodes.
    The strip powers are scaled so that they add up to the patch power P booked from the creep forces,
    so that the wear driver sees exactly the dissipated energy. With the current FASTSIM kernel the scale
    is 1 to round-off, spin included (docs/interfaces.md; checked 2026-12: |Σ strip − P|/P < 5e-16);
    it guards against a kernel whose strip sum and force work differ.
    Dividing by the nodes' dual lengths later gives the line energy [J/m].

    Parameters
    ----------
    s_nodes : (n,) increasing wheel arc-length nodes [m]. s_c : patch centre as arc length [m].
    sigma : side sign (+1 left, -1 right). b : lateral semi-axis [m]. nyc : number of strips.
    strip_power : (nyc,) FASTSIM strip powers [W/m]. power : patch power P [W]. dt : time weight [s].
    dep : (n,) in/out, energy booked onto the nodes [J].
    """
    n = s_nodes.shape[0]
    dy = 2.0 * b / nyc
    total = 0.0
    for j in range(nyc):
        total += strip_power[j] * dy
    if total <= 0.0 or power <= 0.0:
        return
    scale = power / total
    s_first = s_nodes[0]
    s_last = s_nodes[n - 1]
    i0 = -1  # the interval of the previous strip's lo: the next strip's starts next to it (-1: none yet)
    for j in range(nyc):
        e = strip_power[j] * scale * dy * dt
        if e == 0.0:
            continue
        centre = s_c + sigma * (-b + (j + 0.5) * dy)
        lo = centre - 0.5 * dy
        hi = centre + 0.5 * dy
        rho = e / dy  # energy per unit arc length [J/m]
        if lo < s_first:
            part = min(hi, s_first) - lo
            dep[0] += rho * part
            lo = s_first
        if hi > s_last:
            part = hi - max(lo, s_last)
            dep[n - 1] += rho * part
            hi = s_last
        if hi <= lo:
            continue
        i0 = interval_of(s_nodes, lo, i0)  # the interval [s_i0, s_i0+1) containing lo (s_first <= lo < s_last)
        # the walk over the node intervals under the strip. An unsigned index: Numba compiles no negative-index
        # wrap-around for it (a signed one costs a test and an add per access and spills registers), and
        # error_model="numpy" drops the zero-divisor test of h (h > 0 wherever right > left); together ≈ 25 %
        # of a walk (issue 13), the same operations in the same order
        i = np.uint64(i0)
        last = np.uint64(n - 1)
        while i < last and s_nodes[i] < hi:
            ip = i + ONE
            sa = s_nodes[i]
            sb = s_nodes[ip]
            left = max(lo, sa)
            right = min(hi, sb)
            if right > left:
                h = sb - sa
                # ∫ (sb - s)/h ds and ∫ (s - sa)/h ds over [left, right]
                w_hi = ((right - sa) ** 2 - (left - sa) ** 2) / (2.0 * h)
                w_lo = (right - left) - w_hi
                dep[i] += rho * w_lo
                dep[ip] += rho * w_hi
            i = ip


@numba.njit(cache=True, error_model="numpy")
def deposit_line_pair(s_nodes, s_c, sigma, b, nyc, strip_power, power, strip_wear, wear_rate, dt, dep, dep_wear):
    """Book one patch's strip energies AND strip wear onto the same arc-length nodes in one walk.

    The same remap as :func:`deposit_line_energy` for both quantities, bit for bit: booked into ``dep``
    what ``deposit_line_energy(..., strip_power, power, dt, dep)`` books, and into ``dep_wear`` what
    ``deposit_line_energy(..., strip_wear, wear_rate, dt, dep_wear)`` books when wear_rate > 0 (nothing
    otherwise), with the same operations in the same order for every node (tests/dynamics/test_deposit_pair.py).
    Both quantities cover the same strips on the same nodes, so the interval search, the strips' edges and
    the hat-function weights of each node interval are computed once and applied to both (issue 13: the
    two walks were half of a patch's deposit cost). A strip is skipped when both its energy and its wear
    are zero; where only one is, the other adds exact zeros (the sums are unchanged).

    Parameters
    ----------
    s_nodes, s_c, sigma, b, nyc, strip_power, power, dt : as :func:`deposit_line_energy`.
    strip_wear : (nyc,) the wear law's strip rates [m²/s]; wear_rate : their patch total [m³/s] (≤ 0: no
        wear booked, ``dep_wear`` keeps its values).
    dep : (n,) in/out, energy booked onto the nodes [J]. dep_wear : (n,) in/out, wear volume [m³] (or the
        wheel's wear volume per unit circumference, as the caller's). ``dep`` and ``dep_wear`` must be
        different arrays.
    """
    n = s_nodes.shape[0]
    dy = 2.0 * b / nyc
    total = 0.0
    for j in range(nyc):
        total += strip_power[j] * dy
    book_e = not (total <= 0.0 or power <= 0.0)  # NaN totals book (NaN), as deposit_line_energy
    scale = power / total if book_e else 0.0
    book_w = False
    scale_w = 0.0
    if wear_rate > 0.0:
        total_w = 0.0
        for j in range(nyc):
            total_w += strip_wear[j] * dy
        if not total_w <= 0.0:
            book_w = True
            scale_w = wear_rate / total_w
    if not (book_e or book_w):
        return
    s_first = s_nodes[0]
    s_last = s_nodes[n - 1]
    i0 = -1  # the interval of the previous strip's lo (-1: none yet), as deposit_line_energy
    for j in range(nyc):
        e = strip_power[j] * scale * dy * dt if book_e else 0.0
        e_w = strip_wear[j] * scale_w * dy * dt if book_w else 0.0
        if e == 0.0 and e_w == 0.0:
            continue
        centre = s_c + sigma * (-b + (j + 0.5) * dy)
        lo = centre - 0.5 * dy
        hi = centre + 0.5 * dy
        rho = e / dy  # per unit arc length [J/m]
        rho_w = e_w / dy
        if lo < s_first:
            part = min(hi, s_first) - lo
            dep[0] += rho * part
            dep_wear[0] += rho_w * part
            lo = s_first
        if hi > s_last:
            part = hi - max(lo, s_last)
            dep[n - 1] += rho * part
            dep_wear[n - 1] += rho_w * part
            hi = s_last
        if hi <= lo:
            continue
        i0 = interval_of(s_nodes, lo, i0)  # the interval containing lo, as deposit_line_energy
        # the walk of deposit_line_energy (same operations, same order), booking both quantities; an
        # unsigned index (see there)
        i = np.uint64(i0)
        last = np.uint64(n - 1)
        while i < last and s_nodes[i] < hi:
            ip = i + ONE
            sa = s_nodes[i]
            sb = s_nodes[ip]
            left = max(lo, sa)
            right = min(hi, sb)
            if right > left:
                h = sb - sa
                w_hi = ((right - sa) ** 2 - (left - sa) ** 2) / (2.0 * h)
                w_lo = (right - left) - w_hi
                dep[i] += rho * w_lo
                dep_wear[i] += rho_w * w_lo
                dep[ip] += rho * w_hi
                dep_wear[ip] += rho_w * w_hi
            i = ip


@numba.njit(cache=True)
def rail_arc_length(rail_s, rail_y, y_r):
    """Arc length [m] of the rail-frame lateral coordinate y_r on a graph rail profile (nodes rail_s with
    lateral coordinates rail_y, both increasing: a rail profile's arc length grows with y_r outwards,
    docs/conventions.md); linear between the nodes, clamped to the ends."""
    m = rail_s.shape[0]
    if y_r <= rail_y[0]:
        return rail_s[0]
    if y_r >= rail_y[m - 1]:
        return rail_s[m - 1]
    i0 = 0
    i1 = m - 1
    while i1 - i0 > 1:
        mid = (i0 + i1) // 2
        if rail_y[mid] <= y_r:
            i0 = mid
        else:
            i1 = mid
    w = (y_r - rail_y[i0]) / (rail_y[i1] - rail_y[i0])
    return rail_s[i0] + w * (rail_s[i1] - rail_s[i0])


@numba.njit(cache=True)
def deposit_rail_patch(rail_nodes, rail_dep, y_r, sigma, b, nyc, strip_power, power, strip_wear, wear_rate, dt):
    """Book one patch's energy and line wear onto the RAIL profile nodes of its side (docs/wear.md, "Rail wear").

    The rail dissipates the same energy as the wheel at the same contact (one frictional power P per
    patch, both surfaces), so the rail gets the same strip energies as the wheel: strip j sits at rail arc
    length s_r + σ·y_j, s_r the arc length of the table's RAIL_Y (the tangent t2 is common to both
    surfaces, and both profiles' arc lengths grow outwards), with the same hat-function remap as the
    wheel (:func:`deposit_line_energy`), hence Σ rail deposit = Σ wheel deposit to round-off. Energy and
    wear are booked in one walk (:func:`deposit_line_pair`).

    Parameters
    ----------
    rail_nodes : (2, m) this side's rail arc-length nodes [m] (row 0, increasing) and their rail-frame
        lateral coordinates y_r [m] (row 1, increasing); m < 2: no rail deposit.
    rail_dep : (2, m) in/out: energy [J] (row 0) and wear volume [m³] (row 1: the local wear law's depth
        rate integrated over the patch, times the time weight, as the wheel's ``deposit_wear``).
    y_r : contact point on the rail profile [m]. sigma, b, nyc, strip_power, power, dt: as
    :func:`deposit_line_energy`. strip_wear : (nyc,) the wear law's strip rates; wear_rate : their patch
    total [m³/s] (≤ 0: no wear booked).
    """
    if rail_nodes.shape[1] < 2:
        return
    s_r = rail_arc_length(rail_nodes[0], rail_nodes[1], y_r)
    # energy and wear in one walk (bit for bit the two deposit_line_energy calls of before, issue 13)
    deposit_line_pair(rail_nodes[0], s_r, sigma, b, nyc, strip_power, power, strip_wear, wear_rate, dt, rail_dep[0],
                      rail_dep[1])
