"""Numba kernels of :mod:`poregas.analysis` (called only from :mod:`poregas.analysis.observables`)."""

from __future__ import annotations

import numba as nb
import numpy as np


@nb.njit(cache=True, nogil=True)
def ring_events(cptr, cpores, drain_step, until, n_steps, share):
    """Events of the ring sums, bucketed by step (counting sort, O(M + steps)).

    A contact's share in a pore becomes ring water when the pore drains
    (``drain_step``, sources at step 0); the shares drained while the contact
    still has a connected wet pore (``until`` > step) are connected ring water
    until step ``T_k = max(until)`` over the contact's pores. Returns ``ptr``
    (events of step ``s`` at ``ptr[s]:ptr[s + 1]``), ``contact``, ``w`` (change
    of the drained-pore count), ``wc`` (change of the connected count), and
    ``wv``, ``wvc``: the same changes with each contact-pore incidence ``i``
    weighted by ``share[i]`` (the volume factor of that pore's share).
    """
    nc = cptr.size - 1
    t_k = np.zeros(nc, np.int64)
    n_conn = np.zeros(nc, np.int64)
    s_conn = np.zeros(nc)
    count = np.zeros(n_steps + 1, np.int64)
    for k in range(nc):
        t = 0
        for i in range(cptr[k], cptr[k + 1]):
            u = until[cpores[i]]
            t = max(t, u)
        t_k[k] = t
        for i in range(cptr[k], cptr[k + 1]):
            d = max(drain_step[cpores[i]], 0)
            if d < n_steps:
                count[d + 1] += 1
                if d < t:
                    n_conn[k] += 1
                    s_conn[k] += share[i]
        if t < n_steps and n_conn[k] > 0:
            count[t + 1] += 1
    for s in range(n_steps):
        count[s + 1] += count[s]
    m = count[n_steps]
    contact = np.empty(m, np.int64)
    w = np.empty(m)
    wc = np.empty(m)
    wv = np.empty(m)
    wvc = np.empty(m)
    fill = count[:-1].copy()
    for k in range(nc):
        t = t_k[k]
        for i in range(cptr[k], cptr[k + 1]):
            d = max(drain_step[cpores[i]], 0)
            if d < n_steps:
                e = fill[d]
                fill[d] += 1
                contact[e] = k
                w[e] = 1.0
                wc[e] = 1.0 if d < t else 0.0
                wv[e] = share[i]
                wvc[e] = share[i] if d < t else 0.0
        if t < n_steps and n_conn[k] > 0:
            e = fill[t]
            fill[t] += 1
            contact[e] = k
            w[e] = 0.0
            wc[e] = -float(n_conn[k])
            wv[e] = 0.0
            wvc[e] = -s_conn[k]
    return count, contact, w, wc, wv, wvc


@nb.njit(cache=True)
def _node_sum(w, tab, imin, imax, jj):
    """``sum_{g, i} w[g, i] * tab[g, i + jj]`` over the used columns ``imin..imax`` (fixed order)."""
    total = 0.0
    for g in range(w.shape[0]):
        for i in range(imin, imax + 1):
            total += w[g, i] * tab[g, i + jj]
    return total


@nb.njit(cache=True)
def _monotone_between(a, b, u):
    """Value between node sums ``a`` (lower curvature) and ``b`` (next node), ``u`` node spacings below ``b``.

    Geometric (log-log linear) interpolation, exact for a local power law
    ``V ~ C^-p`` (and for a constant), written as ``b + w(u) (a - b)`` with
    ``w(u) = (e^(L u) - 1) / (e^L - 1)``, ``L = ln(a / b)`` (``p`` times the node spacing), summed
    as its power series by Horner: every coefficient is positive and ``u >= 0``,
    so each floating-point operation is monotone in ``u`` and the value never
    rises as the curvature does (``u`` falls). Where ``L > 0.5`` (a bridge
    snapping between the nodes) the weight is linear, ``w = u``. The result is
    clamped to ``[min(a, b), max(a, b)]`` so consecutive node intervals join
    without a rise of one unit in the last place.
    """
    lo = min(a, b)
    hi = max(a, b)
    if not (b > 0.0 and a > b):
        return min(max(b + u * (a - b), lo), hi)
    big_l = np.log(a / b)
    if big_l > 0.5:
        w = u
    else:
        norm = np.expm1(big_l)
        w = 0.0
        for n in range(16, 0, -1):  # w = sum_n L^n u^n / (n! (e^L - 1)), truncation < 1e-19
            w = u * (big_l / n) * (1.0 + w)
        w = w / norm
    v = b + w * (a - b)
    return min(max(v, lo), hi)


@nb.njit(cache=True, nogil=True)
def ring_sums(pos, ceff, ev_ptr, ev_contact, ev_w, ev_wc, ev_wv, ev_wvc, i0, frac, fv, ig, wg, scale_v,
              scale_a, tab_v, tab_a, node_c):
    """Ring water volume and ring gas/water area at every step, total and connected.

    The ring of contact ``k`` at curvature node ``j`` (nodes log-spaced with the
    spacing of the table's log-curvature axis) is the table entry at index
    ``i0[k] + j`` (weights along curvature ``frac`` for area, ``fv`` for
    volume; ``wg`` between gap rows ``ig, ig + 1``). So the sum over contacts at
    node ``j`` is a correlation ``sum_{g,i} W[g, i] T[g, i + j]`` of a weight
    array ``W`` that each event (a change ``ev_w`` / ``ev_wv`` of a contact's
    drained share, ``ev_wc`` / ``ev_wvc`` of its connected drained share, for
    area / volume) updates in O(1).

    Area: a step evaluates the three nodes nearest its curvature and
    interpolates quadratically in log C (after scaling by ``C^1.5``).
    Volume: a step evaluates the two nodes bracketing its curvature and
    interpolates geometrically with :func:`_monotone_between` (exact for a
    local power law in C). The table falls along curvature and
    the weights are non-negative, so the node sums fall from node to node and
    the volume at a fixed set of rings never rises with C, also in floating
    point. Cost O(events + steps x table).
    """
    n_steps = pos.size
    nj = node_c.size
    ng, nx = tab_v.shape
    wv = np.zeros((ng, nx))
    wa = np.zeros((ng, nx))
    wvc = np.zeros((ng, nx))
    wac = np.zeros((ng, nx))
    vol = np.zeros(n_steps)
    area = np.zeros(n_steps)
    volc = np.zeros(n_steps)
    areac = np.zeros(n_steps)
    imin = nx
    imax = -1
    node = np.zeros(3, np.int64)
    wts = np.zeros(3)
    for s in range(n_steps):
        for e in range(ev_ptr[s], ev_ptr[s + 1]):
            k = ev_contact[e]
            a0 = i0[k]
            g0 = ig[k]
            u = wg[k]
            imin = min(imin, a0)
            imax = max(imax, a0 + 1)
            for gg in range(2):
                gw = (1.0 - u) if gg == 0 else u
                if gw == 0.0:
                    continue
                for ii in range(2):
                    fw = (1.0 - frac[k]) if ii == 0 else frac[k]
                    x = gw * fw
                    xv = gw * ((1.0 - fv[k]) if ii == 0 else fv[k])
                    wv[g0 + gg, a0 + ii] += ev_wv[e] * scale_v[k] * xv
                    wa[g0 + gg, a0 + ii] += ev_w[e] * scale_a[k] * x
                    wvc[g0 + gg, a0 + ii] += ev_wvc[e] * scale_v[k] * xv
                    wac[g0 + gg, a0 + ii] += ev_wc[e] * scale_a[k] * x
        if imax < 0:
            continue
        # volume: the two bracketing nodes, monotone interpolation
        jv = int(np.floor(pos[s]))
        jv = min(max(jv, 0), nj - 2)
        uv = min(max(jv + 1.0 - pos[s], 0.0), 1.0)
        a_tot = _node_sum(wv, tab_v, imin, imax, jv)
        b_tot = _node_sum(wv, tab_v, imin, imax, jv + 1)
        a_con = _node_sum(wvc, tab_v, imin, imax, jv)
        b_con = _node_sum(wvc, tab_v, imin, imax, jv + 1)
        vol[s] = _monotone_between(a_tot, b_tot, uv)
        volc[s] = _monotone_between(a_con, b_con, uv)
        # area: three nearest nodes, quadratic in log C
        if nj < 3:
            nn = 1
            node[0] = 0 if nj == 1 else int(min(max(np.rint(pos[s]), 0), 1))
            wts[0] = 1.0
        else:
            nn = 3
            j = int(np.rint(pos[s]))
            j = max(j, 1)
            j = min(j, nj - 2)
            t = pos[s] - j
            node[0], node[1], node[2] = j - 1, j, j + 1
            wts[0] = 0.5 * t * (t - 1.0)
            wts[1] = 1.0 - t * t
            wts[2] = 0.5 * t * (t + 1.0)
        a = 0.0
        ac = 0.0
        for q in range(nn):
            jj = node[q]
            sa = 0.0
            sac = 0.0
            for g in range(ng):
                for i in range(imin, imax + 1):
                    ta = tab_a[g, i + jj]
                    sa += wa[g, i] * ta
                    sac += wac[g, i] * ta
            cj = node_c[jj]
            a += wts[q] * sa * cj ** 1.5
            ac += wts[q] * sac * cj ** 1.5
        c15 = ceff[s] ** 1.5
        if nn == 1:
            c15 = node_c[node[0]] ** 1.5
        area[s] = a / c15
        areac[s] = ac / c15
    return vol, area, volc, areac


@nb.njit(cache=True, nogil=True)
def first_at_least(sched, x):
    """For each value, the index of the first schedule entry >= it (``searchsorted(..., 'left')``).

    O(1) per value on a uniform schedule (arithmetic guess, then exact fix-up by
    comparison), binary search otherwise.
    """
    n = sched.size
    out = np.empty(x.size, np.int64)
    uniform = n >= 2
    h = (sched[n - 1] - sched[0]) / (n - 1) if n >= 2 else 1.0
    if uniform:
        for i in range(1, n):
            if abs(sched[i] - sched[i - 1] - h) > 1e-9 * max(abs(h), 1e-300):
                uniform = False
                break
    for i in range(x.size):
        v = x[i]
        if not (v > sched[0]):
            out[i] = 0 if v <= sched[0] else n  # NaN -> n
            continue
        if v > sched[n - 1]:
            out[i] = n
            continue
        if uniform:
            g = int(np.ceil((v - sched[0]) / h))
            g = min(max(g, 0), n - 1)
            while g < n and sched[g] < v:
                g += 1
            while g > 0 and sched[g - 1] >= v:
                g -= 1
        else:
            lo = 0
            hi = n
            while lo < hi:
                mid = (lo + hi) >> 1
                if sched[mid] < v:
                    lo = mid + 1
                else:
                    hi = mid
            g = lo
        out[i] = g
    return out


@nb.njit(cache=True)
def _half_bridge(rho, r1, r2, d, lens_half):
    """Half-bridge area and meniscus length of two disks at meniscus radius ``rho`` (rings2d); ok = not snapped."""
    s1 = r1 + rho
    s2 = r2 + rho
    c1 = min(max((d * d + s1 * s1 - s2 * s2) / (2.0 * d * s1), -1.0), 1.0)
    c2 = min(max((d * d + s2 * s2 - s1 * s1) / (2.0 * d * s2), -1.0), 1.0)
    a1 = np.arccos(c1)
    a2 = np.arccos(c2)
    b = np.pi - a1 - a2
    h = s1 * np.sin(a1)
    if h < rho:
        return 0.0, 0.0, False
    area = 0.5 * d * h - 0.5 * (a1 * r1 * r1 + a2 * r2 * r2 + b * rho * rho) + lens_half
    return area, b * rho, True


@nb.njit(cache=True)
def bridge_sums(rho_step, ev_ptr, ev_k, ev_w, ev_wc, ev_wv, ev_wvc, r1, r2, d, rho_cap, lens_half):
    """2D bridge water and meniscus length per step from the ring events (exact closed form per contact).

    Contacts enter the active set at their first event and leave it once
    their bridge has snapped (the meniscus radius only shrinks along the
    schedule). O(steps x active contacts + events).
    """
    n_steps = rho_step.size
    nc = r1.size
    nw = np.zeros(nc)
    nwc = np.zeros(nc)
    nv = np.zeros(nc)
    nvc = np.zeros(nc)
    active = np.empty(nc, np.int64)
    listed = np.zeros(nc, np.bool_)
    dead = np.zeros(nc, np.bool_)
    n_act = 0
    vol = np.zeros(n_steps)
    area = np.zeros(n_steps)
    volc = np.zeros(n_steps)
    areac = np.zeros(n_steps)
    for s in range(n_steps):
        for e in range(ev_ptr[s], ev_ptr[s + 1]):
            k = ev_k[e]
            nw[k] += ev_w[e]
            nwc[k] += ev_wc[e]
            nv[k] += ev_wv[e]
            nvc[k] += ev_wvc[e]
            if not listed[k] and not dead[k]:
                listed[k] = True
                active[n_act] = k
                n_act += 1
        j = 0
        while j < n_act:
            k = active[j]
            rho = min(rho_step[s], rho_cap[k])
            a, length, ok = _half_bridge(rho, r1[k], r2[k], d[k], lens_half[k])
            if not ok:
                dead[k] = True
                n_act -= 1
                active[j] = active[n_act]
                continue
            vol[s] += nv[k] * a
            volc[s] += nvc[k] * a
            area[s] += nw[k] * length
            areac[s] += nwc[k] * length
            j += 1
    return vol, area, volc, areac


@nb.njit(cache=True, inline="always")
def _add_interval(start, end, row, lo, hi, w, n_steps):
    """Add weight ``w`` (to row ``row``) and a count of 1 (to row ``row + 2``) active for ``lo <= s < hi``."""
    if hi > lo:
        a = min(lo, n_steps)
        b = min(hi, n_steps)
        start[row, a] += w
        end[row, b] += w
        start[row + 2, a] += 1.0
        end[row + 2, b] += 1.0


@nb.njit(cache=True, nogil=True)
def throat_sums(conns, drain_step, until, area, open_step, n_steps):
    """Per-step sums of the throat observables in one pass over the throats (O(Nt + steps)).

    A throat holds a meniscus for ``lo <= s < hi`` (``lo`` the first, ``hi``
    the second drain step of its pores, ``lo >= 0``), on connected water for
    ``lo <= s < hi_c`` (``hi_c`` also bounded by the ``until`` of its wet pore);
    it is invaded from ``max(hi, 0, open_step)``. Returns ``(S + 1)`` arrays
    of the interval starts and ends of the meniscus area (total, connected)
    and count (total, connected), each summed in throat order (the sums of
    ``numpy.bincount``, bit for bit), and the counts of throats invaded and
    open at each step (``S``).
    """
    nt = conns.shape[0]
    m = n_steps + 1
    start = np.zeros((4, m))
    end = np.zeros((4, m))
    invaded = np.zeros(n_steps, np.int64)
    opened = np.zeros(n_steps, np.int64)
    for t in range(nt):
        a = conns[t, 0]
        b = conns[t, 1]
        da = drain_step[a]
        db = drain_step[b]
        hi = max(da, db)
        lo = max(min(da, db), 0)
        wet_end = a if da > db else b
        hi_c = max(lo, min(hi, until[wet_end]))
        _add_interval(start, end, 0, lo, hi, area[t], n_steps)
        _add_interval(start, end, 1, lo, hi_c, area[t], n_steps)
        o = open_step[t]
        if o < n_steps:
            opened[o] += 1
        inv = max(max(hi, 0), o)
        if inv < n_steps:
            invaded[inv] += 1
    return start, end, invaded, opened
