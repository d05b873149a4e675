"""Numba kernels of the fluid network's linear solves: the L D L^T factor by fundamental supernodes and the
preconditioned conjugate gradients (called by dem.fluid_network).

Every kernel is serial and sums in a fixed order, so its bytes do not depend on the thread count.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ._kernels_fluid import matvec


@numba.njit(cache=True)
def supernodes(ptr, row):
    """The fundamental supernodes of a unit lower triangular CSC factor (``ptr``, ``row``, each column's first
    entry its diagonal, rows sorted): runs of columns j whose rows below the diagonal are column j + 1's rows.

    Returns ``first`` (S + 1,) the first column of each supernode (and n), ``rptr`` (S + 1,) and ``rows`` the
    rows below each supernode's diagonal block, and ``vptr`` (S + 1,) where each supernode's values start in
    the packed storage of :func:`supernode_values`. O(nnz).
    """
    n = ptr.shape[0] - 1
    mark = np.zeros(n + 1, np.int64)
    mark[0] = 1
    mark[n] = 1
    for j in range(n - 1):
        a0, a1, b0 = ptr[j] + 1, ptr[j + 1], ptr[j + 1]
        if a1 - a0 != ptr[j + 2] - b0:
            mark[j + 1] = 1
            continue
        for k in range(a1 - a0):
            if row[a0 + k] != row[b0 + k]:
                mark[j + 1] = 1
                break
    first = np.flatnonzero(mark)
    ns = first.shape[0] - 1
    rptr = np.zeros(ns + 1, np.int64)
    vptr = np.zeros(ns + 1, np.int64)
    for s in range(ns):
        f = first[s]
        w = first[s + 1] - f
        below = ptr[f + 1] - ptr[f] - w
        rptr[s + 1] = rptr[s] + below
        vptr[s + 1] = vptr[s] + (w * (w - 1)) // 2 + below * w
    rows = np.empty(rptr[ns], np.int64)
    for s in range(ns):
        f = first[s]
        w = first[s + 1] - f
        for i in range(rptr[s + 1] - rptr[s]):
            rows[rptr[s] + i] = row[ptr[f] + w + i]
    return first, rptr, rows, vptr


@numba.njit(cache=True)
def supernode_values(ptr, val, first, rptr, vptr):
    """The entries below the diagonal of the factor packed by supernode (:func:`supernodes`): for supernode s of
    width w, its diagonal block's strict lower triangle by rows (row i's i entries), then the rows below it as a
    dense row-major (below, w) block. O(nnz)."""
    ns = first.shape[0] - 1
    out = np.empty(vptr[ns])
    for s in range(ns):
        f = first[s]
        w = first[s + 1] - f
        tri = vptr[s]
        rect = tri + (w * (w - 1)) // 2
        for k in range(w):
            c0 = ptr[f + k]
            for i in range(k + 1, w):
                out[tri + (i * (i - 1)) // 2 + k] = val[c0 + i - k]
            for i in range(rptr[s + 1] - rptr[s]):
                out[rect + i * w + k] = val[c0 + w - k + i]
    return out


@numba.njit(cache=True, fastmath={"reassoc"})
def supernodal_solve(first, rptr, rows, vptr, val, diag, perm, b):
    """``x = P^T L^-T D^-1 L^-1 P b``: the solve with a sparse ``L D L^T`` factor of ``P A P^T`` packed by
    supernode (:func:`supernode_values`; ``diag`` (n,) D, ``perm`` (n,) the symmetric permutation, row
    ``perm[i]`` of the factor row i of A).

    Forward: a supernode's triangle, then a dense product of its rows below, each a dot product of w
    contiguous entries; backward: their transposed product accumulated over contiguous entries, then the
    triangle. O(nnz(L)), serial; the contiguous loops are vectorised with reassociated sums (the fixed order
    the compiled code gives: the same bytes every run on a machine), twice the speed of one entry at a time.
    """
    n = diag.shape[0]
    ns = first.shape[0] - 1
    y = np.empty(n)
    for i in range(n):
        y[perm[i]] = b[i]
    for s in range(ns):
        f = first[s]
        w = first[s + 1] - f
        tri = vptr[s]
        if w == 1:  # a single column (most supernodes, few entries): no block to set up
            yf = y[f]
            for i in range(rptr[s + 1] - rptr[s]):
                y[rows[rptr[s] + i]] -= val[tri + i] * yf
            continue
        ys = y[f : f + w]
        for i in range(1, w):
            vv = val[tri + (i * (i - 1)) // 2 : tri + (i * (i + 1)) // 2]
            t = 0.0
            for k in range(i):
                t += vv[k] * ys[k]
            ys[i] -= t
        rect = tri + (w * (w - 1)) // 2
        rr = rows[rptr[s] : rptr[s + 1]]
        for i in range(rr.shape[0]):
            vv = val[rect + i * w : rect + (i + 1) * w]
            t = 0.0
            for k in range(w):
                t += vv[k] * ys[k]
            y[rr[i]] -= t
    for j in range(n):
        y[j] /= diag[j]
    acc = np.empty(n)
    for s in range(ns - 1, -1, -1):
        f = first[s]
        w = first[s + 1] - f
        tri = vptr[s]
        if w == 1:
            t = 0.0
            for i in range(rptr[s + 1] - rptr[s]):
                t += val[tri + i] * y[rows[rptr[s] + i]]
            y[f] -= t
            continue
        ys = y[f : f + w]
        aa = acc[:w]
        aa[:] = 0.0
        rect = tri + (w * (w - 1)) // 2
        rr = rows[rptr[s] : rptr[s + 1]]
        for i in range(rr.shape[0]):
            vv = val[rect + i * w : rect + (i + 1) * w]
            yr = y[rr[i]]
            for k in range(w):
                aa[k] += vv[k] * yr
        for k in range(w):
            ys[k] -= aa[k]
        for i in range(w - 1, 0, -1):
            vv = val[tri + (i * (i - 1)) // 2 : tri + (i * (i + 1)) // 2]
            yi = ys[i]
            for k in range(i):
                ys[k] -= vv[k] * yi
    x = np.empty(n)
    for i in range(n):
        x[i] = y[perm[i]]
    return x


@numba.njit(cache=True)
def _dot(a, b):
    s = 0.0
    for i in range(a.shape[0]):
        s += a[i] * b[i]
    return s


@numba.njit(cache=True)
def preconditioned_cg(
    diag, off, ptr, col, rhs, x0, first, rptr, rows, vptr, val, ldiag, perm, tolerance, max_iterations
):
    """Conjugate gradients on the matrix of :func:`assemble` (``diag``, ``off``, ``ptr``, ``col``) from ``x0``,
    preconditioned by a supernodal ``L D L^T`` factor (:func:`supernodal_solve`).

    Stops when the estimated error of the solution, the last update's largest entry times ``q / (1 - q)``
    with q the ratio of the last two updates (q < 0.5), is at most ``tolerance`` times the solution's
    largest magnitude. Returns ``(x, iterations, converged)``; one factor solve and one product a
    iteration, O(nnz(L) + nnz(A)) each, serial, sums in index order.
    """
    n = x0.shape[0]
    x = x0.copy()
    q = np.empty(n)
    matvec(diag, off, ptr, col, x, q)
    r = rhs - q
    if not np.any(r):
        return x, 0, True
    z = supernodal_solve(first, rptr, rows, vptr, val, ldiag, perm, r)
    d = z.copy()
    rz = _dot(r, z)
    last = math.inf
    for k in range(1, max_iterations + 1):
        matvec(diag, off, ptr, col, d, q)
        alpha = rz / _dot(d, q)
        dmax = 0.0
        xmax = 0.0
        for i in range(n):
            x[i] += alpha * d[i]
            r[i] -= alpha * q[i]
            dmax = max(dmax, abs(d[i]))
            xmax = max(xmax, abs(x[i]))
        step = abs(alpha) * dmax
        ratio = step / last
        last = step
        if step == 0.0 or (k > 1 and ratio < 0.5 and step * ratio / (1.0 - ratio) <= tolerance * xmax):
            return x, k, True
        z = supernodal_solve(first, rptr, rows, vptr, val, ldiag, perm, r)
        rz_new = _dot(r, z)
        beta = rz_new / rz
        for i in range(n):
            d[i] = z[i] + beta * d[i]
        rz = rz_new
    return x, max_iterations, False
