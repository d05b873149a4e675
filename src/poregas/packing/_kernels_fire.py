"""Numba kernels of the packing generator's FIRE minimisation, threaded over fixed blocks of grains.

Private: :mod:`poregas.packing.generate` (``_Minimiser``) sizes the arrays and
documents the algorithm; the neighbour-list scan and the minimum image come from
:mod:`poregas.packing._kernels`.

Determinism. Every threaded loop runs over a fixed partition of the grains
(blocks of ``BLOCK`` consecutive grains, or the runs below; never one per
thread); each block writes only its own rows and its own slot of the partial
sums, and the partial sums are added in block order. So the result is bit for
bit the same for any number of threads, and the serial compilation
(``parallel=False``, used with one thread) does the same arithmetic in the same
order. A pack of fewer than ``SPLIT_MIN`` grains is one block and one run: its
sums are the plain serial ones, in the order of the former serial kernels, so
such packs keep their bytes.

Pair list (rebuilt when a grain moved more than half the skin): the half list of
:func:`poregas.packing._kernels.build_pairs` (the same pairs in the same order),
kept as CSR rows ``start`` (pairs ``start[i]:start[i + 1]`` are those found from
grain ``i``). The force sweep scatters each pair's force onto both grains, as a
serial sweep would, but in phases that no two threads can collide in: the grains
are cut into ``SUPERBLOCKS`` runs of consecutive indices (``sb`` grains each);
a pair ``(i, j)`` with ``|i - j| < sb`` is *local* and is swept with the run of
``i``, which then writes only rows of its own run and the two next to it; runs
``c, c + 3, c + 6, ...`` share phase ``c`` (0, 1, 2), so the runs of one phase
never write the same row and run in parallel. The other pairs (``|i - j| >= sb``:
pairs across the periodic faces, or of grains that moved far since the generator
last sorted them by cell) are swept serially, in pair order, in a fourth phase.
The generator keeps grains sorted by cell (x-major), so a run is a slab of the box
and nearly every pair is local: at 10^6 grains a run holds about four cell layers.
"""

from __future__ import annotations

import types

import numpy as np
from numba import njit, prange

from ._kernels import _cell_grid, _scan, minimum_image, wrap

#: Grains per block of the threaded per-grain loops (the partition, and so the result, does not depend on the thread
#: count).
BLOCK = 1024
#: Runs of consecutive grains of the force sweep's phases (8 a phase: both threads busy, little idle time at its end).
SUPERBLOCKS = 24
#: Fewest grains split into blocks and runs; a smaller pack is one block and one run, whose sums are the plain serial
#: ones in the serial order (the bytes of the former serial kernels).
SPLIT_MIN = 20_000

# FIRE parameters: the values recommended by Bitzek et al. 2006, PRL 97, 170201.
_N_MIN = 5
_F_INC = 1.1
_F_DEC = 0.5
ALPHA0 = 0.1
_F_ALPHA = 0.99

# status codes of fire_minimize
RELAXED = 0  # energy reached ~0: no overlap left (unjammed)
JAMMED = 1  # forces balanced with overlaps left (jammed)
MAX_STEPS = 2  # step budget exhausted (or an array too small: see fire_minimize)
OUTSIDE = 3  # a grain reached a non-finite position

# columns of the per-block partial sums
_U, _NCO, _SOV, _PW, _VV, _FF, _MOVED = range(7)


@njit(cache=True)
def _n_scan_blocks(n):
    """Number of blocks of ``BLOCK`` grains of the pair-list scan that cover ``n`` grains."""
    return (n + BLOCK - 1) // BLOCK


@njit(cache=True)
def block_length(n):
    """Grains per block of the per-grain loops: ``BLOCK`` from ``SPLIT_MIN`` grains on, else all ``n`` in one."""
    return BLOCK if n >= SPLIT_MIN else max(n, 1)


@njit(cache=True)
def run_length(n):
    """Grains per run of the force sweep's phases: ``SUPERBLOCKS`` runs from ``SPLIT_MIN`` grains on, else one
    run of all ``n`` (the sweep is then the plain serial one, in pair order)."""
    return max(1, (n + SUPERBLOCKS - 1) // SUPERBLOCKS) if n >= SPLIT_MIN else max(n, 1)


@njit(cache=True)
def _n_blocks(n):
    """Number of blocks of :func:`block_length` grains that cover ``n`` grains."""
    bl = block_length(n)
    return (n + bl - 1) // bl


def _scan_blocks_py(x, r, xw, skin, lengths, periodic, nc, hc, count, order, xs, rs, start, buf, bcount):
    """Scan every grain's cells, block by block, into the block's slot of ``buf``; row lengths into ``start[1:]``."""
    n = x.shape[0]
    nb = _n_scan_blocks(n)
    capb = buf.shape[0] // nb
    for b in prange(nb):
        o = b * capb
        m = 0
        for i in range(b * BLOCK, min(n, (b + 1) * BLOCK)):
            k = _scan(i, x, r, xw, skin, lengths, periodic, nc, hc, count, order, xs, rs, buf, o + m, o + capb)
            start[i + 1] = k
            m += k
        bcount[b] = m


def _gather_blocks_py(start, buf, pi, pj):
    """Copy each block's slot of ``buf`` to its place in ``pj`` (CSR ``start``), and fill ``pi``."""
    n = start.shape[0] - 1
    nb = _n_scan_blocks(n)
    capb = buf.shape[0] // nb
    for b in prange(nb):
        lo = b * BLOCK
        hi = min(n, lo + BLOCK)
        o = b * capb - start[lo]
        for i in range(lo, hi):
            for p in range(start[i], start[i + 1]):
                pj[p] = buf[o + p]
                pi[p] = i


def _copy_wrap_py(x, x0, lengths, periodic, origin):
    """Wrap ``x`` into the box (as :func:`poregas.packing._kernels.wrap`) and copy it to ``x0``, block by block."""
    n, d = x.shape
    bl = block_length(n)
    for b in prange(_n_blocks(n)):
        lo = b * bl
        hi = min(n, lo + bl)
        wrap(x[lo:hi], lengths, periodic, origin)
        for i in range(lo, hi):
            for k in range(d):
                x0[i, k] = x[i, k]


def _zero_py(f):
    """Zero the force rows, block by block."""
    n, d = f.shape
    bl = block_length(n)
    for b in prange(_n_blocks(n)):
        for i in range(b * bl, min(n, (b + 1) * bl)):
            for k in range(d):
                f[i, k] = 0.0


@njit(cache=True)
def _pair_force(x, r, i, j, lengths, periodic, f, acc):
    """Add the overlap force of pair ``(i, j)`` to both grains; energy, contacts, overlap into ``acc``."""
    d = x.shape[1]
    dx = minimum_image(x[j, 0] - x[i, 0], lengths[0], periodic[0])
    dy = minimum_image(x[j, 1] - x[i, 1], lengths[1], periodic[1])
    dz = minimum_image(x[j, d - 1] - x[i, d - 1], lengths[d - 1], periodic[d - 1]) if d == 3 else 0.0
    s = dx * dx + dy * dy + dz * dz
    sig = r[i] + r[j]
    if s < sig * sig and s > 0.0:
        dist = np.sqrt(s)
        ov = sig - dist
        acc[0] += 0.5 * ov * ov
        acc[1] += 1.0
        acc[2] += ov
        g = ov / dist
        f[i, 0] -= g * dx
        f[j, 0] += g * dx
        f[i, 1] -= g * dy
        f[j, 1] += g * dy
        if d == 3:
            f[i, 2] -= g * dz
            f[j, 2] += g * dz


def _phase_py(x, r, lengths, periodic, start, pj, f, part, sb, phase):
    """Sweep the local pairs of the runs ``phase, phase + 3, ...`` (in parallel: they write disjoint rows);
    per-run energy, contacts and summed overlap into ``part``."""
    n = x.shape[0]
    nrun = (n + sb - 1) // sb
    for q in prange((nrun - phase + 2) // 3):
        run = phase + 3 * q
        acc = np.zeros(3)
        for i in range(run * sb, min(n, (run + 1) * sb)):
            for p in range(start[i], start[i + 1]):
                j = pj[p]
                if j - i < sb and i - j < sb:
                    _pair_force(x, r, i, j, lengths, periodic, f, acc)
        part[run, _U] = acc[0]
        part[run, _NCO] = acc[1]
        part[run, _SOV] = acc[2]


def _fire_sums_py(f, v, part):
    """Per-block sums of ``f.v``, ``v.v`` and ``f.f`` (into ``part``)."""
    n, d = f.shape
    bl = block_length(n)
    for b in prange(_n_blocks(n)):
        pw = 0.0
        vv = 0.0
        ff = 0.0
        for i in range(b * bl, min(n, (b + 1) * bl)):
            for k in range(d):
                pw += f[i, k] * v[i, k]
                vv += v[i, k] * v[i, k]
                ff += f[i, k] * f[i, k]
        part[b, _PW] = pw
        part[b, _VV] = vv
        part[b, _FF] = ff


def _move_py(x, v, f, x0, inv_mass, dt, a1, c, lengths, periodic, part):
    """FIRE's velocity mix and semi-implicit Euler step of every grain; per-block largest squared
    minimum-image displacement since ``x0`` (into ``part``)."""
    n, d = x.shape
    bl = block_length(n)
    for b in prange(_n_blocks(n)):
        moved = 0.0
        for i in range(b * bl, min(n, (b + 1) * bl)):
            s = 0.0
            w = dt * inv_mass[i]
            for k in range(d):
                vk = a1 * v[i, k] + c * f[i, k] + w * f[i, k]
                v[i, k] = vk
                x[i, k] += dt * vk
                t = minimum_image(x[i, k] - x0[i, k], lengths[k], periodic[k])
                s += t * t
            moved = max(moved, s)
        part[b, _MOVED] = moved


def _compiled_twice(body):
    """``(serial, threaded)`` compilations of one loop body: a plain loop (no threading layer) and prange.

    The same arithmetic in the same order, so the same bytes. Each has its own
    name, so numba's cache (keyed by name and line) keeps them apart.
    """
    out = []
    for kind, parallel in (("serial", False), ("threaded", True)):
        fn = types.FunctionType(body.__code__, body.__globals__, f"{body.__name__}_{kind}", body.__defaults__,
                                body.__closure__)
        fn.__qualname__ = fn.__name__
        out.append(njit(cache=True, parallel=parallel)(fn))
    return tuple(out)


_scan_blocks_serial, _scan_blocks_threaded = _compiled_twice(_scan_blocks_py)
_gather_blocks_serial, _gather_blocks_threaded = _compiled_twice(_gather_blocks_py)
_copy_wrap_serial, _copy_wrap_threaded = _compiled_twice(_copy_wrap_py)
_zero_serial, _zero_threaded = _compiled_twice(_zero_py)
_phase_serial, _phase_threaded = _compiled_twice(_phase_py)
_fire_sums_serial, _fire_sums_threaded = _compiled_twice(_fire_sums_py)
_move_serial, _move_threaded = _compiled_twice(_move_py)


@njit(cache=True)
def far_pairs(start, pi, pj, sb, far):
    """Fill ``far`` with the pairs (ascending) whose grains are ``sb`` or more indices apart; returns their number.

    ``far`` must hold ``start[-1]`` entries. O(m).
    """
    nf = 0
    for p in range(start[start.shape[0] - 1]):
        if pj[p] - pi[p] >= sb or pi[p] - pj[p] >= sb:
            far[nf] = p
            nf += 1
    return nf


@njit(cache=True)
def build_rows(x, r, skin, lengths, periodic, origin, start, pi, pj, buf, threaded):
    """The half list of :func:`poregas.packing._kernels.build_pairs` (same pairs, same order) as CSR rows.

    Fills ``start`` (n + 1), ``pi`` and ``pj``; the scan is threaded over blocks
    of grains when ``threaded``, each block writing into its own slot of the
    scratch array ``buf`` (then copied into place). Returns ``(m, need_buf)``:
    ``m`` pairs (``-1 - i`` for a grain ``i`` with a non-finite coordinate);
    ``m > len(pi)`` or ``need_buf > len(buf)`` means an array was too small and
    nothing was filled: the caller retries with larger arrays. O(n) for a dense pack.
    """
    n = x.shape[0]
    bad, nc, hc, count, order, xw, xs, rs = _cell_grid(x, r, skin, lengths, periodic, origin)
    if bad >= 0:
        return -1 - bad, 0
    nb = _n_scan_blocks(n)
    bcount = np.zeros(nb, np.int64)
    if threaded:
        _scan_blocks_threaded(x, r, xw, skin, lengths, periodic, nc, hc, count, order, xs, rs, start, buf, bcount)
    else:
        _scan_blocks_serial(x, r, xw, skin, lengths, periodic, nc, hc, count, order, xs, rs, start, buf, bcount)
    need_buf = nb * bcount.max()
    start[0] = 0
    for i in range(n):
        start[i + 1] += start[i]
    m = start[n]
    if need_buf > buf.shape[0] or m > pi.shape[0]:
        return m, need_buf
    if threaded:
        _gather_blocks_threaded(start, buf, pi, pj)
    else:
        _gather_blocks_serial(start, buf, pi, pj)
    return m, need_buf


@njit(cache=True)
def _column_sums(part, col):
    s = 0.0
    for b in range(part.shape[0]):
        s += part[b, col]
    return s


@njit(cache=True)
def _forces(x, v, r, lengths, periodic, start, pi, pj, far, nf, f, part, runs, threaded):
    """A force sweep (phases 0-2 of the local pairs, then the far pairs serially) and the FIRE sums;
    returns (energy, contacts, summed overlap, f.v, v.v, f.f). O(n + m)."""
    n = x.shape[0]
    sb = run_length(n)
    if threaded:
        _zero_threaded(f)
    else:
        _zero_serial(f)
    for phase in range(3):
        if threaded:
            _phase_threaded(x, r, lengths, periodic, start, pj, f, runs, sb, phase)
        else:
            _phase_serial(x, r, lengths, periodic, start, pj, f, runs, sb, phase)
    acc = np.zeros(3)
    for q in range(nf):
        p = far[q]
        _pair_force(x, r, pi[p], pj[p], lengths, periodic, f, acc)
    if threaded:
        _fire_sums_threaded(f, v, part)
    else:
        _fire_sums_serial(f, v, part)
    u = _column_sums(runs, _U) + acc[0]
    nco = int(_column_sums(runs, _NCO) + acc[1])
    sov = _column_sums(runs, _SOV) + acc[2]
    return u, nco, sov, _column_sums(part, _PW), _column_sums(part, _VV), _column_sums(part, _FF)


@njit(cache=True)
def fire_minimize(x, v, state, r, inv_mass, lengths, periodic, origin, skin, max_steps, u_tol, f_tol,
                  start, pi, pj, buf, far, threaded):
    """Minimise the overlap energy of grains ``x`` (modified in place) with FIRE.

    Stops when the energy per grain falls below ``u_tol`` (RELAXED), when the
    root-mean-square net force falls below ``f_tol`` times the mean contact
    overlap while overlaps remain (JAMMED), or after ``max_steps`` (MAX_STEPS).
    The pair list is rebuilt whenever a grain moved more than ``skin/2``.
    ``inv_mass`` holds the inverse inertia of each grain (FIRE only needs the
    right order of magnitude: it sets the stable time step of grains with many
    contacts). The box is periodic on every axis (kernel form
    ``lengths, periodic, origin``).

    The FIRE state lives in ``v`` (velocities) and ``state`` = ``[dt, alpha,
    n_positive, dt_max, list builds so far]``, both updated in place, so a minimisation can be run
    in chunks of ``max_steps``: consecutive calls continue one minimisation
    (start a new one with ``v = 0`` and ``state = [dt0, 0.1, 0, 10 dt0, 0]``).
    Each call starts with a fresh pair list and ends with the grains wrapped
    into the box, so the chunk length is part of the (deterministic) result.
    Work arrays: ``start`` (n + 1), ``pi, pj, far`` (pair capacity), ``buf``
    (scan scratch, see :func:`build_rows`).
    ``threaded`` runs the block loops on numba's threads (the same bytes).
    O(n) per step, O(n) per rebuild.

    Returns
    -------
    status, steps, energy, n_contacts, mean_overlap, n_pairs_needed, buf_needed
        ``n_pairs_needed > len(pi)`` or ``buf_needed > len(buf)`` means an array
        was too small: the call stopped early with its state saved, and the caller
        continues it with larger arrays. With status OUTSIDE, ``n_pairs_needed``
        is ``-1 - i`` for the grain ``i`` that reached a non-finite position.
    """
    n, d = x.shape
    f = np.zeros((n, d))
    x0 = np.empty_like(x)
    part = np.zeros((_n_blocks(n), 7))
    runs = np.zeros(((n + run_length(n) - 1) // run_length(n), 3))
    if threaded:
        _copy_wrap_threaded(x, x0, lengths, periodic, origin)
    else:
        _copy_wrap_serial(x, x0, lengths, periodic, origin)
    m, nbuf = build_rows(x, r, skin, lengths, periodic, origin, start, pi, pj, buf, threaded)
    state[4] += 1
    if m < 0:
        return OUTSIDE, 0, 0.0, 0, 0.0, m, nbuf
    if m > pi.shape[0] or nbuf > buf.shape[0]:
        return MAX_STEPS, 0, 0.0, 0, 0.0, m, nbuf
    nf = far_pairs(start, pi, pj, run_length(n), far)
    u, nco, sov, pw, vv, ff = _forces(x, v, r, lengths, periodic, start, pi, pj, far, nf, f, part, runs, threaded)
    dt = state[0]
    alpha = state[1]
    npos = int(state[2])
    dtmax = state[3]
    half2 = 0.25 * skin * skin
    status = MAX_STEPS
    step = 0
    while step < max_steps:
        if u < u_tol * n:
            status = RELAXED
            break
        if nco > 0 and np.sqrt(ff / n) < f_tol * sov / nco:
            status = JAMMED
            break
        # FIRE: mix the velocity towards the force, adapt the time step
        if pw > 0.0:
            a1 = 1.0 - alpha
            c = alpha * np.sqrt(vv / ff) if ff > 0.0 else 0.0
            npos += 1
            if npos > _N_MIN:
                dt = min(dt * _F_INC, dtmax)
                alpha *= _F_ALPHA
        else:
            npos = 0
            dt *= _F_DEC
            alpha = ALPHA0
            a1 = 0.0
            c = 0.0
        if threaded:
            _move_threaded(x, v, f, x0, inv_mass, dt, a1, c, lengths, periodic, part)
        else:
            _move_serial(x, v, f, x0, inv_mass, dt, a1, c, lengths, periodic, part)
        moved = 0.0
        for b in range(part.shape[0]):
            moved = max(moved, part[b, _MOVED])
        step += 1
        if moved > half2:
            if threaded:
                _copy_wrap_threaded(x, x0, lengths, periodic, origin)
            else:
                _copy_wrap_serial(x, x0, lengths, periodic, origin)
            m, nbuf = build_rows(x, r, skin, lengths, periodic, origin, start, pi, pj, buf, threaded)
            state[4] += 1
            if m < 0 or m > pi.shape[0] or nbuf > buf.shape[0]:
                state[0] = dt
                state[1] = alpha
                state[2] = npos
                return (OUTSIDE if m < 0 else MAX_STEPS), step, u, nco, 0.0, m, nbuf
            nf = far_pairs(start, pi, pj, run_length(n), far)
        u, nco, sov, pw, vv, ff = _forces(x, v, r, lengths, periodic, start, pi, pj, far, nf, f, part, runs, threaded)
    if threaded:
        _copy_wrap_threaded(x, x0, lengths, periodic, origin)
    else:
        _copy_wrap_serial(x, x0, lengths, periodic, origin)
    state[0] = dt
    state[1] = alpha
    state[2] = npos
    mean_ov = sov / nco if nco > 0 else 0.0
    return status, step, u, nco, mean_ov, m, nbuf


@njit(cache=True)
def contact_ratio_min(x, r, lengths, periodic, start, pj):
    """Smallest ``|x_i - x_j| / (r_i + r_j)`` over the pairs of the CSR rows ``start, pj`` (1e300 if none). O(m)."""
    n, d = x.shape
    best = 1e300
    for i in range(n):
        for p in range(start[i], start[i + 1]):
            j = pj[p]
            s = 0.0
            for k in range(d):
                t = minimum_image(x[j, k] - x[i, k], lengths[k], periodic[k])
                s += t * t
            q = np.sqrt(s) / (r[i] + r[j])
            best = min(best, q)
    return best
