"""Numba kernels of the drainage model (called only from :mod:`poregas.drainage.drain`).

Union-find with periodic shift vectors
--------------------------------------
Every union-find node ``x`` stores, in one row ``uf[x] = (parent, off_x, off_y,
off_z)`` of an int32 (n, 4) array (one cache line holds four nodes, so a
``find`` step touches one line), its parent and the integer image-cell
position of ``x`` minus that of its parent. ``find`` returns the root
and the position of ``x`` relative to the root. Uniting two nodes that are
already in one cluster through a connection of shift ``s`` closes a loop whose
net shift is ``off(a) + s - off(b)``; a non-zero net shift means the cluster
wraps around the periodic cell (it percolates in the infinite-acting network).
``flag[root]`` records "wraps" (periodic) or "contains an outlet pore" (finite).
"""

from __future__ import annotations

import numba as nb
import numpy as np
from numba.cpython.unsafe.numbers import trailing_zeros

from ..network.threadpool import stable_lexsort

# ----------------------------------------------------------------------------
# invasion order: a bitset priority queue over throat ranks
# ----------------------------------------------------------------------------


def _queue_levels(n: int) -> np.ndarray:
    """Word offsets of the levels of a hierarchical bitset over ``n`` keys (level 0 = one bit per key).

    Level l + 1 has one bit per word of level l; the last level is one word.
    The last entry is the total number of words (about n / 63).
    """
    offs = [0]
    words = max(1, (n + 63) // 64)
    while True:
        offs.append(offs[-1] + words)
        if words == 1:
            return np.array(offs, dtype=np.int64)
        words = (words + 63) // 64


@nb.njit(cache=True, inline="always")
def _queue_push(bits, offs, r):
    """Insert key ``r``: set its bit and, where a word was empty, the bit of that word one level up."""
    for lev in range(offs.size - 1):
        i = offs[lev] + (r >> 6)
        old = bits[i]
        bits[i] = old | (np.uint64(1) << np.uint64(r & 63))
        if old != 0:
            return
        r >>= 6


@nb.njit(cache=True, inline="always")
def _queue_pop(bits, offs):
    """Remove and return the smallest key (the queue must not be empty): one word per level down and up."""
    top = offs.size - 2
    r = 0
    for lev in range(top, -1, -1):
        r = (r << 6) + np.int64(trailing_zeros(bits[offs[lev] + r]))
    key = r
    for lev in range(top + 1):
        i = offs[lev] + (r >> 6)
        bits[i] &= ~(np.uint64(1) << np.uint64(r & 63))
        if bits[i] != 0:
            break
        r >>= 6
    return key


def throat_ranks(c_crit: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rank of each throat in the order ``(C_crit, throat index)`` (int32) and ``c_crit`` in that order.

    One stable sort of ``c_crit`` in threads (:func:`poregas.network.threadpool.stable_lexsort`).
    """
    by_rank = stable_lexsort((c_crit,))
    rank = np.empty(c_crit.size, np.int32)
    rank[by_rank] = np.arange(c_crit.size, dtype=np.int32)
    return rank, np.ascontiguousarray(c_crit[by_rank])


def invasion_order(ptr, adj_rank, adj_pore, c_sorted, is_source):
    """Invasion percolation without trapping from the source pores.

    ``adj_rank`` is the rank (:func:`throat_ranks`) of the throat of each
    adjacency entry, ``c_sorted`` the critical curvatures in rank order.
    Returns ``order`` (pores in the order they are invaded, sources excluded),
    ``c_inv`` (running maximum of the popped throat curvature: the applied
    curvature at which each pore is reached in a continuous ramp; inf if never).
    Throats are reached in the order ``(C_crit, throat index)``. Each throat
    enters the queue at most once (from the first of its pores invaded), so
    the queue is a set of throat ranks in that order: a hierarchical bitset
    (Nt / 8 bytes, cache-resident) whose push and pop-minimum touch one word
    per level (4 levels at 10^7 throats). Cost: O(Nt) queue operations.
    """
    return _invasion(ptr, adj_rank, adj_pore, c_sorted, is_source, _queue_levels(c_sorted.size))


@nb.njit(cache=True, nogil=True)
def _invasion(ptr, adj_rank, adj_pore, c_sorted, is_source, offs):
    """:func:`invasion_order` on throat ranks: ``adj_rank`` per adjacency entry, ``c_sorted`` by rank."""
    n = is_source.size
    popped = is_source.copy()
    c_inv = np.full(n, np.inf)
    order = np.empty(n, np.int64)
    bits = np.zeros(offs[-1], np.uint64)
    target = np.empty(c_sorted.size, np.int32)  # pore a queued throat leads to
    queued = 0
    for s in range(n):
        if is_source[s]:
            c_inv[s] = -np.inf
            for j in range(ptr[s], ptr[s + 1]):
                q = adj_pore[j]
                if not popped[q]:
                    r = adj_rank[j]
                    target[r] = q
                    _queue_push(bits, offs, r)
                    queued += 1
    k = 0
    running = -np.inf
    while queued > 0:
        r = _queue_pop(bits, offs)
        queued -= 1
        p = target[r]
        if popped[p]:
            continue
        popped[p] = True
        key = c_sorted[r]
        running = max(running, key)
        c_inv[p] = running
        order[k] = p
        k += 1
        for j in range(ptr[p], ptr[p + 1]):
            q = adj_pore[j]
            if not popped[q]:
                rr = adj_rank[j]
                target[rr] = q
                _queue_push(bits, offs, rr)
                queued += 1
    return order[:k], c_inv


# ----------------------------------------------------------------------------
# union-find with shifts
# ----------------------------------------------------------------------------


@nb.njit(cache=True)
def _new_forest(n):
    """Union-find rows (n, 4) int32: every node its own root, offsets 0."""
    uf = np.zeros((n, 4), np.int32)
    for x in range(n):
        uf[x, 0] = x
    return uf


@nb.njit(cache=True, inline="always")
def _find(uf, x, out):
    """Root of ``x`` (path halving); writes the position of ``x`` relative to the root into ``out``."""
    o0 = 0
    o1 = 0
    o2 = 0
    while uf[x, 0] != x:
        p = uf[x, 0]
        gp = uf[p, 0]
        if gp != p:  # halve: x now points to its grandparent
            uf[x, 1] += uf[p, 1]
            uf[x, 2] += uf[p, 2]
            uf[x, 3] += uf[p, 3]
            uf[x, 0] = gp
        o0 += uf[x, 1]
        o1 += uf[x, 2]
        o2 += uf[x, 3]
        x = uf[x, 0]
    out[0] = o0
    out[1] = o1
    out[2] = o2
    return x


@nb.njit(cache=True, inline="always")
def _link(uf, size, flag, ra, rb, d0, d1, d2):
    """Join roots ``ra`` and ``rb`` where pos(rb) - pos(ra) = d (a loop if ra == rb). Returns the root."""
    if ra == rb:
        if d0 != 0 or d1 != 0 or d2 != 0:
            flag[ra] = True
        return ra
    if size[ra] < size[rb]:
        uf[ra, 0] = rb
        uf[ra, 1] = -d0
        uf[ra, 2] = -d1
        uf[ra, 3] = -d2
        size[rb] += size[ra]
        flag[rb] = flag[rb] or flag[ra]
        return rb
    uf[rb, 0] = ra
    uf[rb, 1] = d0
    uf[rb, 2] = d1
    uf[rb, 3] = d2
    size[ra] += size[rb]
    flag[ra] = flag[ra] or flag[rb]
    return ra


@nb.njit(cache=True)
def _union(uf, size, flag, a, b, s0, s1, s2, oa, ob):
    """Unite ``a`` and ``b`` where pos(b) = pos(a) + s. Returns the new root.

    Sets ``flag`` of the root when a loop with a non-zero net shift closes, and
    ORs the flags of two merged roots.
    """
    ra = _find(uf, a, oa)
    rb = _find(uf, b, ob)
    return _link(uf, size, flag, ra, rb, oa[0] + s0 - ob[0], oa[1] + s1 - ob[1], oa[2] + s2 - ob[2])


@nb.njit(cache=True, inline="always")
def _join(uf, size, flag, rp, op, q, s0, s1, s2, oq):
    """Unite root ``rp`` (holding pore p at offset ``op`` from it) with pore ``q`` at pos(p) + s.

    Returns ``(root, rq, flag_q)``: the new root, q's former root and that
    root's flag before the union; ``op`` becomes p's offset from the new root,
    so a pore joined to several neighbours is found once, not once a union.
    """
    rq = _find(uf, q, oq)
    fq = flag[rq]
    d0 = op[0] + s0 - oq[0]
    d1 = op[1] + s1 - oq[1]
    d2 = op[2] + s2 - oq[2]
    root = _link(uf, size, flag, rp, rq, d0, d1, d2)
    if root != rp:
        op[0] -= d0
        op[1] -= d1
        op[2] -= d2
    return root, rq, fq


@nb.njit(cache=True)
def _add_pore(
    p,
    value,
    uf,
    size,
    flag,
    wet,
    nxt,
    since,
    ptr,
    adj_pore,
    adj_shift,
    use_rings,
    occ_ptr,
    occ_pos,
    contact_of_pos,
    contact_pores,
    contact_shift,
    rep,
    op,
    oq,
):
    """Make pore ``p`` (a lone root) wet, unite it with its wet neighbours (throats and, optionally,
    rings) and return its root; the members of a cluster that starts to escape get ``since = value``."""
    wet[p] = True
    if flag[p]:
        since[p] = value
    rp = p
    op[:] = 0
    for j in range(ptr[p], ptr[p + 1]):
        q = adj_pore[j]
        if wet[q]:
            rp = _join_listed(
                uf, size, flag, nxt, since, value, rp, op, q, adj_shift[j, 0], adj_shift[j, 1], adj_shift[j, 2], oq
            )
    if use_rings:
        for i in range(occ_ptr[p], occ_ptr[p + 1]):
            pos = occ_pos[i]
            k = contact_of_pos[pos]
            r = rep[k]
            if r < 0:
                rep[k] = pos
            else:
                # pos(rep pore) - pos(p) in the frame of the contact's first pore
                rp = _join_listed(
                    uf,
                    size,
                    flag,
                    nxt,
                    since,
                    value,
                    rp,
                    op,
                    contact_pores[r],
                    contact_shift[r, 0] - contact_shift[pos, 0],
                    contact_shift[r, 1] - contact_shift[pos, 1],
                    contact_shift[r, 2] - contact_shift[pos, 2],
                    oq,
                )
    return rp


@nb.njit(cache=True, nogil=True)
def trapping_pass(
    order,
    is_source,
    outlet,
    ptr,
    adj_pore,
    adj_shift,
    use_rings,
    occ_ptr,
    occ_pos,
    contact_of_pos,
    contact_pores,
    contact_shift,
    n_contacts,
):
    """Reverse-time union-find: which invaded pores had an escaping wetting cluster, and since when.

    Pores never invaded are added first, then the invaded pores in reverse
    invasion order; a pore escapes if, once added, its cluster wraps (or holds
    an outlet pore). Returns ``escapes`` (bool per entry of ``order``),
    ``initial_escape`` (whether the initial wet set, all but the sources, has
    any escaping cluster) and ``escape_at`` (int32 per pore): the entry of
    ``order`` being added when the pore's cluster started to escape
    (``order.size`` while the never-invaded pores were added; -1 never, and for
    the sources). Escaping clusters stay escaping as pores are added, so every
    pore is stamped once (circular member lists merged with the roots):
    O(N alpha(N)) in all.

    ``escape_at`` gives the connected water at every step from this one pass
    (:func:`connected_until`). Trapped pores, which stay wet, join the
    clusters here only at their invasion time, not from the start; but any
    cluster holding a trapped pore after that time lies inside the pore's
    non-escaping cluster of its own time (the earliest trapped pore of a
    cluster sees all its other pores wet), so it does not escape either way,
    and every escape time is the one of the wet set with the trapped pores.
    """
    n = is_source.size
    uf = _new_forest(n)
    size = np.ones(n, np.int32)
    flag = outlet.copy()
    wet = np.zeros(n, np.bool_)
    rep = np.full(n_contacts, -1, np.int32)
    oa = np.zeros(3, np.int64)
    ob = np.zeros(3, np.int64)
    nxt = np.arange(n).astype(np.int32)
    since = np.full(n, -1, np.int32)
    in_order = np.zeros(n, np.bool_)
    for i in range(order.size):
        in_order[order[i]] = True
    never = np.nonzero(~is_source & ~in_order)[0]  # wet throughout: added first
    m = never.size
    escapes = np.zeros(order.size, np.bool_)
    for i in range(m + order.size):
        k = order.size - 1 - (i - m)  # then the invaded pores, last invaded first
        p = never[i] if i < m else order[k]
        value = order.size if i < m else k
        rp = _add_pore(
            p,
            value,
            uf,
            size,
            flag,
            wet,
            nxt,
            since,
            ptr,
            adj_pore,
            adj_shift,
            use_rings,
            occ_ptr,
            occ_pos,
            contact_of_pos,
            contact_pores,
            contact_shift,
            rep,
            oa,
            ob,
        )
        if i >= m:
            escapes[k] = flag[rp]
    initial_escape = False
    for p in range(n):
        if wet[p] and uf[p, 0] == p and flag[p]:
            initial_escape = True
            break
    return escapes, initial_escape, since


@nb.njit(cache=True, nogil=True)
def connected_until(escape_at, order_step, n_steps):
    """``connected_until`` per pore from :func:`trapping_pass`'s ``escape_at``, in O(N).

    ``order_step[k]`` is the schedule step of the invasion curvature of
    ``order[k]`` (non-decreasing in ``k``: the reverse pass meets the steps in
    decreasing order). Pore ``p`` is wet and on an escaping cluster at step
    ``s`` exactly when ``s < order_step[escape_at[p]]`` (``n_steps`` for
    ``escape_at = order.size``, never for -1).
    """
    n = escape_at.size
    until = np.zeros(n, np.int64)
    m = order_step.size
    for p in range(n):
        e = escape_at[p]
        if e >= m:
            until[p] = n_steps
        elif e >= 0:
            until[p] = order_step[e]
    return until


@nb.njit(cache=True)
def _mark_members(r, nxt, until, value):
    x = r
    while True:
        until[x] = value
        x = nxt[x]
        if x == r:
            break


@nb.njit(cache=True)
def _join_listed(uf, size, flag, nxt, until, value, rp, op, q, s0, s1, s2, oq):
    """:func:`_join` that also keeps circular member lists and stamps ``until`` on the members of a
    cluster at the moment it starts to escape. Returns the new root."""
    fp = flag[rp]
    root, rq, fq = _join(uf, size, flag, rp, op, q, s0, s1, s2, oq)
    if rp == rq:
        if flag[root] and not fp:
            _mark_members(root, nxt, until, value)
        return root
    if fp and not fq:
        _mark_members(rq, nxt, until, value)
    elif fq and not fp:
        _mark_members(rp, nxt, until, value)
    t = nxt[rp]
    nxt[rp] = nxt[rq]
    nxt[rq] = t
    return root


@nb.njit(cache=True, nogil=True)
def gas_wrap_step(conns, shift, invaded_step, n_steps, n_pores):
    """First step at which the gas (drained pores joined by invaded throats) wraps the cell.

    Throats are united in the order of ``invaded_step`` (ties by throat index,
    a counting sort; steps >= ``n_steps``, never invaded, left out). Returns
    the step, or -1 if the gas never wraps. O(Nt + steps + N alpha(N)).
    """
    nt = invaded_step.size
    count = np.zeros(n_steps + 1, np.int64)
    for t in range(nt):
        if invaded_step[t] < n_steps:
            count[invaded_step[t] + 1] += 1
    for s in range(n_steps):
        count[s + 1] += count[s]
    order_t = np.empty(count[n_steps], np.int64)
    for t in range(nt):
        g = invaded_step[t]
        if g < n_steps:
            order_t[count[g]] = t
            count[g] += 1
    uf = _new_forest(n_pores)
    size = np.ones(n_pores, np.int32)
    flag = np.zeros(n_pores, np.bool_)
    oa = np.zeros(3, np.int64)
    ob = np.zeros(3, np.int64)
    for i in range(order_t.size):
        t = order_t[i]
        r = _union(uf, size, flag, conns[t, 0], conns[t, 1], shift[t, 0], shift[t, 1], shift[t, 2], oa, ob)
        if flag[r]:
            return invaded_step[t]
    return -1


@nb.njit(cache=True, nogil=True)
def throat_adjacency(n, conns, shift, throat_rank):
    """CSR adjacency of the throat graph, both directions: ``ptr, adj_pore, adj_rank, adj_shift``.

    ``adj_rank`` holds the rank (:func:`throat_ranks`) of each entry's throat.
    Counting sort, O(N + Nt); indices int32 and shifts int8 to halve the
    memory traffic of the serial passes (the wrapper checks the ranges).
    """
    nt = conns.shape[0]
    ptr = np.zeros(n + 1, np.int64)
    for t in range(nt):
        ptr[conns[t, 0] + 1] += 1
        ptr[conns[t, 1] + 1] += 1
    for i in range(n):
        ptr[i + 1] += ptr[i]
    fill = ptr[:-1].copy()
    adj_pore = np.empty(2 * nt, np.int32)
    adj_rank = np.empty(2 * nt, np.int32)
    adj_shift = np.empty((2 * nt, 3), np.int8)
    for t in range(nt):
        a = conns[t, 0]
        b = conns[t, 1]
        j = fill[a]
        fill[a] += 1
        adj_pore[j] = b
        adj_rank[j] = throat_rank[t]
        adj_shift[j, 0] = shift[t, 0]
        adj_shift[j, 1] = shift[t, 1]
        adj_shift[j, 2] = shift[t, 2]
        j = fill[b]
        fill[b] += 1
        adj_pore[j] = a
        adj_rank[j] = throat_rank[t]
        adj_shift[j, 0] = -shift[t, 0]
        adj_shift[j, 1] = -shift[t, 1]
        adj_shift[j, 2] = -shift[t, 2]
    return ptr, adj_pore, adj_rank, adj_shift


@nb.njit(cache=True, nogil=True)
def contact_occurrences(n, contact_ptr, contact_pores):
    """Pore -> contact-occurrence lists: ``occ_ptr, occ_pos, contact_of_pos`` (counting sort, O(N + M), int32)."""
    m = contact_pores.size
    nc = contact_ptr.size - 1
    contact_of_pos = np.empty(m, np.int32)
    for k in range(nc):
        for i in range(contact_ptr[k], contact_ptr[k + 1]):
            contact_of_pos[i] = k
    occ_ptr = np.zeros(n + 1, np.int64)
    for i in range(m):
        occ_ptr[contact_pores[i] + 1] += 1
    for i in range(n):
        occ_ptr[i + 1] += occ_ptr[i]
    fill = occ_ptr[:-1].copy()
    occ_pos = np.empty(m, np.int32)
    for i in range(m):
        p = contact_pores[i]
        occ_pos[fill[p]] = i
        fill[p] += 1
    return occ_ptr, occ_pos, contact_of_pos
