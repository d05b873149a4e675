"""Numba kernels of :mod:`poregas.analysis` (called only from :mod:`poregas.analysis.observables`)."""

from __future__ import annotations

import numba as nb
import numpy as np


@nb.njit(cache=True)
def ring_sums(pos, ceff, ev_ptr, ev_contact, ev_w, ev_wc, i0, frac, ig, wg, scale_v, scale_a,
              tab_v, tab_a, node_c):
    """Ring water volume and ring gas/water area at every step, total and connected.

    Ring values of a contact at the curvature nodes ``node_c`` (log-spaced with
    the same spacing as the table's log-curvature axis) are table look-ups with a
    per-contact fixed index offset ``i0 + j`` and weights ``frac`` (curvature)
    and ``wg`` (gap row ``ig``). Each event (a change of a contact's drained
    share, ``ev_w``, or of its connected drained share, ``ev_wc``) adds its
    node values, scaled by ``C^2`` (volume) and ``C^1.5`` (area), to running
    node sums; a step reads the sums at its two bracketing nodes. Cost
    O(events x nodes + steps).
    """
    n_steps = pos.size
    nj = node_c.size
    bv = np.zeros(nj)
    ba = np.zeros(nj)
    bvc = np.zeros(nj)
    bac = np.zeros(nj)
    cv = node_c**2
    ca = node_c**1.5
    vol = np.zeros(n_steps)
    area = np.zeros(n_steps)
    volc = np.zeros(n_steps)
    areac = np.zeros(n_steps)
    for s in range(n_steps):
        for e in range(ev_ptr[s], ev_ptr[s + 1]):
            k = ev_contact[e]
            w = ev_w[e]
            wc = ev_wc[e]
            a0 = i0[k]
            f = frac[k]
            g0 = ig[k]
            u = wg[k]
            for j in range(nj):
                i = a0 + j
                tv = (1 - u) * ((1 - f) * tab_v[g0, i] + f * tab_v[g0, i + 1]) + u * (
                    (1 - f) * tab_v[g0 + 1, i] + f * tab_v[g0 + 1, i + 1])
                ta = (1 - u) * ((1 - f) * tab_a[g0, i] + f * tab_a[g0, i + 1]) + u * (
                    (1 - f) * tab_a[g0 + 1, i] + f * tab_a[g0 + 1, i + 1])
                tv *= scale_v[k] * cv[j]
                ta *= scale_a[k] * ca[j]
                bv[j] += w * tv
                ba[j] += w * ta
                bvc[j] += wc * tv
                bac[j] += wc * ta
        q = pos[s]
        j = int(np.floor(q))
        if j > nj - 2:
            j = nj - 2
        if j < 0:
            j = 0
        t = q - j
        if nj == 1:
            j, t = 0, 0.0
            vol[s] = bv[0] / cv[0]
            area[s] = ba[0] / ca[0]
            volc[s] = bvc[0] / cv[0]
            areac[s] = bac[0] / ca[0]
            continue
        c2 = ceff[s] ** 2
        c15 = ceff[s] ** 1.5
        vol[s] = ((1 - t) * bv[j] + t * bv[j + 1]) / c2
        area[s] = ((1 - t) * ba[j] + t * ba[j + 1]) / c15
        volc[s] = ((1 - t) * bvc[j] + t * bvc[j + 1]) / c2
        areac[s] = ((1 - t) * bac[j] + t * bac[j + 1]) / c15
    return vol, area, volc, areac
