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
    node sums; a step reads them by quadratic interpolation in log C. Cost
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
        # quadratic (3-node Lagrange) interpolation in log C around the nearest node
        if nj < 3:
            j = 0 if nj == 1 else int(min(max(np.rint(pos[s]), 0), 1))
            vol[s] = bv[j] / cv[j]
            area[s] = ba[j] / ca[j]
            volc[s] = bvc[j] / cv[j]
            areac[s] = bac[j] / ca[j]
            continue
        j = int(np.rint(pos[s]))
        if j < 1:
            j = 1
        if j > nj - 2:
            j = nj - 2
        t = pos[s] - j
        wm = 0.5 * t * (t - 1.0)
        w0 = 1.0 - t * t
        wp = 0.5 * t * (t + 1.0)
        c2 = ceff[s] ** 2
        c15 = ceff[s] ** 1.5
        vol[s] = (wm * bv[j - 1] + w0 * bv[j] + wp * bv[j + 1]) / c2
        area[s] = (wm * ba[j - 1] + w0 * ba[j] + wp * ba[j + 1]) / c15
        volc[s] = (wm * bvc[j - 1] + w0 * bvc[j] + wp * bvc[j + 1]) / c2
        areac[s] = (wm * bac[j - 1] + w0 * bac[j] + wp * bac[j + 1]) / c15
    return vol, area, volc, areac
