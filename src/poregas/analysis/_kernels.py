"""Numba kernels of :mod:`poregas.analysis` (called only from :mod:`poregas.analysis.observables`)."""

from __future__ import annotations

import numba as nb
import numpy as np


@nb.njit(cache=True)
def ring_events(cptr, cpores, drain_step, until, n_steps):
    """Events of the ring sums, bucketed by step (counting sort, O(M + steps)).

    A contact's share in a pore becomes ring water when the pore drains
    (``drain_step``, sources at step 0); the shares drained while the contact
    still has a connected wet pore (``until`` > step) are connected ring water
    until step ``T_k = max(until)`` over the contact's pores. Returns ``ptr``
    (events of step ``s`` at ``ptr[s]:ptr[s + 1]``), ``contact``, ``w`` (change
    of the drained-pore count) and ``wc`` (change of the connected count).
    """
    nc = cptr.size - 1
    t_k = np.zeros(nc, np.int64)
    n_conn = np.zeros(nc, np.int64)
    count = np.zeros(n_steps + 1, np.int64)
    for k in range(nc):
        t = 0
        for i in range(cptr[k], cptr[k + 1]):
            u = until[cpores[i]]
            if u > t:
                t = u
        t_k[k] = t
        for i in range(cptr[k], cptr[k + 1]):
            d = max(drain_step[cpores[i]], 0)
            if d < n_steps:
                count[d + 1] += 1
                if d < t:
                    n_conn[k] += 1
        if t < n_steps and n_conn[k] > 0:
            count[t + 1] += 1
    for s in range(n_steps):
        count[s + 1] += count[s]
    m = count[n_steps]
    contact = np.empty(m, np.int64)
    w = np.empty(m)
    wc = np.empty(m)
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
        if t < n_steps and n_conn[k] > 0:
            e = fill[t]
            fill[t] += 1
            contact[e] = k
            w[e] = 0.0
            wc[e] = -float(n_conn[k])
    return count, contact, w, wc


@nb.njit(cache=True)
def ring_sums(pos, ceff, ev_ptr, ev_contact, ev_w, ev_wc, i0, frac, ig, wg, scale_v, scale_a,
              tab_v, tab_a, node_c):
    """Ring water volume and ring gas/water area at every step, total and connected.

    The ring of contact ``k`` at curvature node ``j`` (nodes log-spaced with the
    spacing of the table's log-curvature axis) is the table entry at index
    ``i0[k] + j`` (weights ``frac`` along curvature, ``wg`` between gap rows
    ``ig, ig + 1``). So the sum over contacts at node ``j`` is a correlation
    ``sum_{g,i} W[g, i] T[g, i + j]`` of a weight array ``W`` that each event
    (a change ``ev_w`` of a contact's drained share, ``ev_wc`` of its connected
    drained share) updates in O(1). A step evaluates the three nodes nearest its
    curvature and interpolates quadratically in log C (after scaling by
    ``C^2`` for volume, ``C^1.5`` for area). Cost O(events + steps x table).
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
            f = frac[k]
            g0 = ig[k]
            u = wg[k]
            if a0 < imin:
                imin = a0
            if a0 + 1 > imax:
                imax = a0 + 1
            for gg in range(2):
                gw = (1.0 - u) if gg == 0 else u
                if gw == 0.0:
                    continue
                for ii in range(2):
                    fw = (1.0 - f) if ii == 0 else f
                    x = gw * fw
                    wv[g0 + gg, a0 + ii] += ev_w[e] * scale_v[k] * x
                    wa[g0 + gg, a0 + ii] += ev_w[e] * scale_a[k] * x
                    wvc[g0 + gg, a0 + ii] += ev_wc[e] * scale_v[k] * x
                    wac[g0 + gg, a0 + ii] += ev_wc[e] * scale_a[k] * x
        if imax < 0:
            continue
        if nj < 3:
            nn = 1
            node[0] = 0 if nj == 1 else int(min(max(np.rint(pos[s]), 0), 1))
            wts[0] = 1.0
        else:
            nn = 3
            j = int(np.rint(pos[s]))
            if j < 1:
                j = 1
            if j > nj - 2:
                j = nj - 2
            t = pos[s] - j
            node[0], node[1], node[2] = j - 1, j, j + 1
            wts[0] = 0.5 * t * (t - 1.0)
            wts[1] = 1.0 - t * t
            wts[2] = 0.5 * t * (t + 1.0)
        v = 0.0
        a = 0.0
        vc = 0.0
        ac = 0.0
        for q in range(nn):
            jj = node[q]
            sv = 0.0
            sa = 0.0
            svc = 0.0
            sac = 0.0
            for g in range(ng):
                for i in range(imin, imax + 1):
                    tv = tab_v[g, i + jj]
                    ta = tab_a[g, i + jj]
                    sv += wv[g, i] * tv
                    sa += wa[g, i] * ta
                    svc += wvc[g, i] * tv
                    sac += wac[g, i] * ta
            cj = node_c[jj]
            v += wts[q] * sv * cj * cj
            a += wts[q] * sa * cj ** 1.5
            vc += wts[q] * svc * cj * cj
            ac += wts[q] * sac * cj ** 1.5
        c2 = ceff[s] ** 2
        c15 = ceff[s] ** 1.5
        if nn == 1:
            c2 = node_c[node[0]] ** 2
            c15 = node_c[node[0]] ** 1.5
        vol[s] = v / c2
        area[s] = a / c15
        volc[s] = vc / c2
        areac[s] = ac / c15
    return vol, area, volc, areac


@nb.njit(cache=True)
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
