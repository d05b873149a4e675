"""Slow, obviously correct drainage: the paper's rules applied literally, clusters recomputed each time.

At each curvature step: list the candidates (wet pore, drained neighbour, throat
``C_crit <= C``), take the one reached first by the rising curvature (lowest
``C_crit``, ties by throat index), label the wet clusters from scratch by
breadth-first search with periodic positions, drain it if its cluster wraps
(or holds an outlet pore), and start over; the step ends when no candidate
can drain. O(N^2) per step: for small networks only.
"""

from __future__ import annotations

from collections import deque

import numpy as np


def wet_edges(net, wet, rings):
    """Edges (u, v, shift) of the wetting-phase graph among the wet pores."""
    edges = []
    for t, (a, b) in enumerate(np.asarray(net.throat_conns)):
        if wet[a] and wet[b]:
            edges.append((int(a), int(b), np.asarray(net.throat_shift[t], int)))
    if rings:
        ptr = net.contact_pore_ptr
        for k in range(net.n_contacts):
            ps = net.contact_pores[ptr[k]:ptr[k + 1]]
            ss = net.contact_pore_shift[ptr[k]:ptr[k + 1]]
            w = [i for i in range(len(ps)) if wet[ps[i]]]
            for i in w[1:]:
                edges.append((int(ps[w[0]]), int(ps[i]), np.asarray(ss[i] - ss[w[0]], int)))
    return edges


def escaping(net, wet, rings, outlet):
    """Boolean per pore: wet and in a cluster that wraps (or holds an outlet pore)."""
    n = net.n_pores
    adj = [[] for _ in range(n)]
    for a, b, s in wet_edges(net, wet, rings):
        adj[a].append((b, s))
        adj[b].append((a, -s))
    label = np.full(n, -1)
    pos = np.zeros((n, 3), int)
    good = np.zeros(n, bool)
    comp = 0
    for start in range(n):
        if not wet[start] or label[start] >= 0:
            continue
        label[start] = comp
        members = [start]
        queue = deque([start])
        wraps = False
        while queue:
            u = queue.popleft()
            for v, s in adj[u]:
                if label[v] < 0:
                    label[v] = comp
                    pos[v] = pos[u] + s
                    members.append(v)
                    queue.append(v)
                elif np.any(pos[v] != pos[u] + s):
                    wraps = True
        if wraps or (outlet is not None and np.any(outlet[members])):
            good[members] = True
        comp += 1
    return good


def reference_drain(net, sources, schedule, rings=True, outlet=None):
    """Drained mask and connected-water mask after every step (lists of bool arrays)."""
    n = net.n_pores
    conns = np.asarray(net.throat_conns)
    c = np.asarray(net.throat_c_crit)
    drained = np.zeros(n, bool)
    drained[sources] = True
    out_drained, out_conn = [], []
    for C in schedule:
        while True:
            cand = []
            for t, (a, b) in enumerate(conns):
                if c[t] <= C:
                    if drained[a] and not drained[b]:
                        cand.append((c[t], t, b))
                    elif drained[b] and not drained[a]:
                        cand.append((c[t], t, a))
            cand.sort()
            moved = False
            esc = escaping(net, ~drained, rings, outlet)
            for _, _, p in cand:
                if esc[p]:
                    drained[p] = True
                    moved = True
                    break
            if not moved:
                break
        out_drained.append(drained.copy())
        out_conn.append(escaping(net, ~drained, rings, outlet))
    return out_drained, out_conn
