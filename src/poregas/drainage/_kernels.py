"""Numba kernels of the drainage model (called only from :mod:`poregas.drainage.drain`).

Union-find with periodic shift vectors
--------------------------------------
Every union-find node ``x`` stores ``parent[x]`` and ``off[x]``: the integer
image-cell position of ``x`` minus that of its parent. ``find`` returns the root
and the position of ``x`` relative to the root. Uniting two nodes that are
already in one cluster through a connection of shift ``s`` closes a loop whose
net shift is ``off(a) + s - off(b)``; a non-zero net shift means the cluster
wraps around the periodic cell (it percolates in the infinite-acting network).
``flag[root]`` records "wraps" (periodic) or "contains an outlet pore" (finite).
"""

from __future__ import annotations

import numba as nb
import numpy as np

# ----------------------------------------------------------------------------
# binary heap of throat entries, ordered by (key, throat index)
# ----------------------------------------------------------------------------


@nb.njit(cache=True, inline="always")
def _before(k1, t1, k2, t2):
    return k1 < k2 or (k1 == k2 and t1 < t2)


@nb.njit(cache=True)
def _heap_push(hk, ht, hp, size, k, t, p):
    i = size
    while i > 0:
        parent = (i - 1) >> 1
        if _before(k, t, hk[parent], ht[parent]):
            hk[i] = hk[parent]
            ht[i] = ht[parent]
            hp[i] = hp[parent]
            i = parent
        else:
            break
    hk[i] = k
    ht[i] = t
    hp[i] = p
    return size + 1


@nb.njit(cache=True)
def _heap_pop(hk, ht, hp, size):
    k0 = hk[0]
    t0 = ht[0]
    p0 = hp[0]
    size -= 1
    k = hk[size]
    t = ht[size]
    p = hp[size]
    i = 0
    while True:
        child = 2 * i + 1
        if child >= size:
            break
        if child + 1 < size and _before(hk[child + 1], ht[child + 1], hk[child], ht[child]):
            child += 1
        if _before(hk[child], ht[child], k, t):
            hk[i] = hk[child]
            ht[i] = ht[child]
            hp[i] = hp[child]
            i = child
        else:
            break
    if size > 0:
        hk[i] = k
        ht[i] = t
        hp[i] = p
    return k0, t0, p0, size


@nb.njit(cache=True)
def invasion_order(ptr, adj_throat, adj_pore, c_crit, is_source):
    """Invasion percolation without trapping from the source pores.

    Returns ``order`` (pores in the order they are invaded, sources excluded),
    ``c_inv`` (running maximum of the popped throat curvature: the applied
    curvature at which each pore is reached in a continuous ramp; inf if never).
    The heap is keyed by ``(C_crit, throat index)``. Cost O(Nt log Nt).
    """
    n = is_source.size
    nt = c_crit.size
    popped = is_source.copy()
    c_inv = np.full(n, np.inf)
    order = np.empty(n, np.int64)
    hk = np.empty(nt + 1)
    ht = np.empty(nt + 1, np.int32)
    hp = np.empty(nt + 1, np.int32)
    size = 0
    for s in range(n):
        if is_source[s]:
            c_inv[s] = -np.inf
            for j in range(ptr[s], ptr[s + 1]):
                q = adj_pore[j]
                if not popped[q]:
                    t = adj_throat[j]
                    size = _heap_push(hk, ht, hp, size, c_crit[t], t, q)
    k = 0
    running = -np.inf
    while size > 0:
        key, _, p, size = _heap_pop(hk, ht, hp, size)
        if popped[p]:
            continue
        popped[p] = True
        if key > running:
            running = key
        c_inv[p] = running
        order[k] = p
        k += 1
        for j in range(ptr[p], ptr[p + 1]):
            q = adj_pore[j]
            if not popped[q]:
                tt = adj_throat[j]
                size = _heap_push(hk, ht, hp, size, c_crit[tt], tt, q)
    return order[:k], c_inv


# ----------------------------------------------------------------------------
# union-find with shifts
# ----------------------------------------------------------------------------


@nb.njit(cache=True, inline="always")
def _find(parent, off, x, out):
    """Root of ``x`` (path halving); writes the position of ``x`` relative to the root into ``out``."""
    o0 = 0
    o1 = 0
    o2 = 0
    while parent[x] != x:
        p = parent[x]
        gp = parent[p]
        if gp != p:  # halve: x now points to its grandparent
            off[x, 0] += off[p, 0]
            off[x, 1] += off[p, 1]
            off[x, 2] += off[p, 2]
            parent[x] = gp
        o0 += off[x, 0]
        o1 += off[x, 1]
        o2 += off[x, 2]
        x = parent[x]
    out[0] = o0
    out[1] = o1
    out[2] = o2
    return x


@nb.njit(cache=True, inline="always")
def _link(parent, off, size, flag, ra, rb, d0, d1, d2):
    """Join roots ``ra`` and ``rb`` where pos(rb) - pos(ra) = d (a loop if ra == rb). Returns the root."""
    if ra == rb:
        if d0 != 0 or d1 != 0 or d2 != 0:
            flag[ra] = True
        return ra
    if size[ra] < size[rb]:
        parent[ra] = rb
        off[ra, 0] = -d0
        off[ra, 1] = -d1
        off[ra, 2] = -d2
        size[rb] += size[ra]
        flag[rb] = flag[rb] or flag[ra]
        return rb
    parent[rb] = ra
    off[rb, 0] = d0
    off[rb, 1] = d1
    off[rb, 2] = d2
    size[ra] += size[rb]
    flag[ra] = flag[ra] or flag[rb]
    return ra


@nb.njit(cache=True)
def _union(parent, off, size, flag, a, b, s0, s1, s2, oa, ob):
    """Unite ``a`` and ``b`` where pos(b) = pos(a) + s. Returns the new root.

    Sets ``flag`` of the root when a loop with a non-zero net shift closes, and
    ORs the flags of two merged roots.
    """
    ra = _find(parent, off, a, oa)
    rb = _find(parent, off, b, ob)
    return _link(parent, off, size, flag, ra, rb, oa[0] + s0 - ob[0], oa[1] + s1 - ob[1], oa[2] + s2 - ob[2])


@nb.njit(cache=True)
def _add_pore(p, parent, off, size, flag, wet, ptr, adj_pore, adj_shift, use_rings,
              occ_ptr, occ_pos, contact_of_pos, contact_pores, contact_shift, rep, oa, ob):
    """Make pore ``p`` wet and unite it with its wet neighbours (throats and, optionally, rings)."""
    wet[p] = True
    for j in range(ptr[p], ptr[p + 1]):
        q = adj_pore[j]
        if wet[q]:
            _union(parent, off, size, flag, p, q, adj_shift[j, 0], adj_shift[j, 1], adj_shift[j, 2], oa, ob)
    if use_rings:
        for i in range(occ_ptr[p], occ_ptr[p + 1]):
            pos = occ_pos[i]
            k = contact_of_pos[pos]
            r = rep[k]
            if r < 0:
                rep[k] = pos
            else:
                # pos(p) - pos(rep pore) in the frame of the contact's first pore
                _union(parent, off, size, flag, contact_pores[r], p,
                       contact_shift[pos, 0] - contact_shift[r, 0],
                       contact_shift[pos, 1] - contact_shift[r, 1],
                       contact_shift[pos, 2] - contact_shift[r, 2], oa, ob)


@nb.njit(cache=True)
def trapping_pass(order, is_source, outlet, ptr, adj_pore, adj_shift, use_rings,
                  occ_ptr, occ_pos, contact_of_pos, contact_pores, contact_shift, n_contacts):
    """Reverse-time union-find: which invaded pores had an escaping wetting cluster.

    Pores never invaded are added first, then the invaded pores in reverse
    invasion order; a pore escapes if, once added, its cluster wraps (or holds
    an outlet pore). Returns ``escapes`` (bool per entry of ``order``) and
    ``initial_escape`` (whether the initial wet set, all but the sources, has any
    escaping cluster).
    """
    n = is_source.size
    parent = np.arange(n).astype(np.int32)
    off = np.zeros((n, 3), np.int32)
    size = np.ones(n, np.int32)
    flag = outlet.copy()
    wet = np.zeros(n, np.bool_)
    rep = np.full(n_contacts, -1, np.int32)
    oa = np.zeros(3, np.int64)
    ob = np.zeros(3, np.int64)
    in_order = np.zeros(n, np.bool_)
    for i in range(order.size):
        in_order[order[i]] = True
    for p in range(n):
        if not is_source[p] and not in_order[p]:
            _add_pore(p, parent, off, size, flag, wet, ptr, adj_pore, adj_shift, use_rings,
                      occ_ptr, occ_pos, contact_of_pos, contact_pores, contact_shift, rep, oa, ob)
    escapes = np.zeros(order.size, np.bool_)
    for i in range(order.size - 1, -1, -1):
        p = order[i]
        _add_pore(p, parent, off, size, flag, wet, ptr, adj_pore, adj_shift, use_rings,
                  occ_ptr, occ_pos, contact_of_pos, contact_pores, contact_shift, rep, oa, ob)
        escapes[i] = flag[_find(parent, off, p, oa)]
    initial_escape = False
    for p in range(n):
        if wet[p] and parent[p] == p and flag[p]:
            initial_escape = True
            break
    return escapes, initial_escape


@nb.njit(cache=True)
def connection_pass(drain_step, n_steps, outlet, ptr, adj_pore, adj_shift, use_rings,
                    occ_ptr, occ_pos, contact_of_pos, contact_pores, contact_shift, n_contacts):
    """Per-step connectivity of the wetting phase, by reverse-time union-find over steps.

    ``drain_step[p]`` is the first step at which pore ``p`` holds gas (-1 for
    sources, ``n_steps`` if it stays wet). Returns ``connected_until``: pore
    ``p`` belongs to an escaping (wrapping / outlet-connected) wet cluster at
    step ``s`` exactly when ``s < connected_until[p]``. Going back in time wet
    clusters only merge and escaping clusters stay escaping, so every pore is
    assigned once, when its cluster first escapes: cost O(N alpha(N)).
    """
    n = drain_step.size
    parent = np.arange(n).astype(np.int32)
    off = np.zeros((n, 3), np.int32)
    size = np.ones(n, np.int32)
    flag = outlet.copy()
    wet = np.zeros(n, np.bool_)
    rep = np.full(n_contacts, -1, np.int32)
    oa = np.zeros(3, np.int64)
    ob = np.zeros(3, np.int64)
    nxt = np.arange(n).astype(np.int32)  # circular member lists, merged with the roots
    until = np.zeros(n, np.int64)
    # bucket pores by drain step (0..n_steps); sources (-1) are never wet
    count = np.zeros(n_steps + 2, np.int64)
    for p in range(n):
        if drain_step[p] >= 0:
            count[drain_step[p] + 1] += 1
    for g in range(1, n_steps + 2):
        count[g] += count[g - 1]
    bucket = np.empty(count[n_steps + 1], np.int64)
    fill = count[:-1].copy()
    for p in range(n):
        g = drain_step[p]
        if g >= 0:
            bucket[fill[g]] = p
            fill[g] += 1
    for s in range(n_steps - 1, -1, -1):
        g = s + 1  # pores with drain_step == g are wet at steps <= s
        for i in range(count[g], count[g + 1]):
            p = bucket[i]
            if flag[p]:
                until[p] = s + 1
            wet[p] = True
            for j in range(ptr[p], ptr[p + 1]):
                q = adj_pore[j]
                if wet[q]:
                    _union_listed(parent, off, size, flag, nxt, until, s + 1, p, q,
                                  adj_shift[j, 0], adj_shift[j, 1], adj_shift[j, 2], oa, ob)
            if use_rings:
                for ii in range(occ_ptr[p], occ_ptr[p + 1]):
                    pos = occ_pos[ii]
                    k = contact_of_pos[pos]
                    r = rep[k]
                    if r < 0:
                        rep[k] = pos
                    else:
                        _union_listed(parent, off, size, flag, nxt, until, s + 1, contact_pores[r], p,
                                      contact_shift[pos, 0] - contact_shift[r, 0],
                                      contact_shift[pos, 1] - contact_shift[r, 1],
                                      contact_shift[pos, 2] - contact_shift[r, 2], oa, ob)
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
def _union_listed(parent, off, size, flag, nxt, until, value, a, b, s0, s1, s2, oa, ob):
    """``_union`` that also keeps circular member lists and stamps ``until`` on
    the members of a cluster at the moment it starts to escape."""
    ra = _find(parent, off, a, oa)
    rb = _find(parent, off, b, ob)
    fa = flag[ra]
    fb = flag[rb]
    r = _link(parent, off, size, flag, ra, rb, oa[0] + s0 - ob[0], oa[1] + s1 - ob[1], oa[2] + s2 - ob[2])
    if ra == rb:
        if flag[r] and not fa:
            _mark_members(r, nxt, until, value)
        return r
    if fa and not fb:
        _mark_members(rb, nxt, until, value)
    elif fb and not fa:
        _mark_members(ra, nxt, until, value)
    t = nxt[ra]
    nxt[ra] = nxt[rb]
    nxt[rb] = t
    return r


@nb.njit(cache=True)
def gas_wrap_step(conns, shift, invaded_step, order_t, n_pores):
    """First step at which the gas (drained pores joined by invaded throats) wraps the cell.

    ``order_t`` lists throats by increasing ``invaded_step`` (throats never
    invaded excluded). Returns the step, or -1 if the gas never wraps.
    """
    parent = np.arange(n_pores).astype(np.int32)
    off = np.zeros((n_pores, 3), np.int32)
    size = np.ones(n_pores, np.int32)
    flag = np.zeros(n_pores, np.bool_)
    oa = np.zeros(3, np.int64)
    ob = np.zeros(3, np.int64)
    for i in range(order_t.size):
        t = order_t[i]
        r = _union(parent, off, size, flag, conns[t, 0], conns[t, 1], shift[t, 0], shift[t, 1], shift[t, 2], oa, ob)
        if flag[r]:
            return invaded_step[t]
    return -1


@nb.njit(cache=True)
def build_graph(n, conns, shift, contact_ptr, contact_pores):
    """CSR adjacency of the throat graph (both directions, with shifts) and pore -> contact occurrences.

    Counting sort, O(N + Nt + M). Returns ``ptr, adj_pore, adj_throat, adj_shift,
    occ_ptr, occ_pos, contact_of_pos``; indices are int32 and shifts int8 to
    halve the memory traffic of the union-find passes (the wrapper checks the
    ranges).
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
    adj_throat = np.empty(2 * nt, np.int32)
    adj_shift = np.empty((2 * nt, 3), np.int8)
    for t in range(nt):
        a = conns[t, 0]
        b = conns[t, 1]
        j = fill[a]
        fill[a] += 1
        adj_pore[j] = b
        adj_throat[j] = t
        adj_shift[j, 0] = shift[t, 0]
        adj_shift[j, 1] = shift[t, 1]
        adj_shift[j, 2] = shift[t, 2]
        j = fill[b]
        fill[b] += 1
        adj_pore[j] = a
        adj_throat[j] = t
        adj_shift[j, 0] = -shift[t, 0]
        adj_shift[j, 1] = -shift[t, 1]
        adj_shift[j, 2] = -shift[t, 2]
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
    return ptr, adj_pore, adj_throat, adj_shift, occ_ptr, occ_pos, contact_of_pos
