"""Quasi-static drainage with wetting-phase trapping in infinite-acting (periodic) and finite networks."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..analysis.observables import drainage_curve, step_index
from ..analysis.regimes import hydrate_regimes
from ..network.network import PoreNetwork
from . import _kernels as K
from .result import DrainageResult

_FACES = ("x-", "x+", "y-", "y+", "z-", "z+")
_THRESHOLD_DC = 0.05  # grid on which the steepest fall is found in the infinitesimal-step limit


def _check_network(net: PoreNetwork) -> None:
    nt = net.n_throats
    conns = np.asarray(net.throat_conns)
    if conns.ndim != 2 or conns.shape[1] != 2:
        raise ValueError(f"drain: network throat_conns must have shape (Nt, 2), got {conns.shape}")
    if nt and (conns.min() < 0 or conns.max() >= net.n_pores):
        raise ValueError(f"drain: throat_conns refer to pores outside 0..{net.n_pores - 1}")
    if np.asarray(net.throat_shift).shape != (nt, 3):
        raise ValueError(f"drain: throat_shift must have shape ({nt}, 3), got {np.asarray(net.throat_shift).shape}")
    for name in ("throat_r_inscribed", "throat_c_crit", "throat_area"):
        a = np.asarray(getattr(net, name), float)
        if a.shape != (nt,):
            raise ValueError(f"drain: network {name} must have shape ({nt},), got {a.shape}")
        bad = np.flatnonzero(np.isnan(a))
        if bad.size:
            raise ValueError(f"drain: network {name} is NaN at {bad.size} throat(s), first throat {bad[0]}")
    vp = np.asarray(net.pore_volume, float)
    bad = np.flatnonzero(~np.isfinite(vp))
    if bad.size:
        raise ValueError(f"drain: network pore_volume is not finite at pore {bad[0]}")
    if vp.sum() <= 0:
        raise ValueError("drain: network pore volumes sum to <= 0")
    if not (np.isfinite(net.r_avg) and net.r_avg > 0):
        raise ValueError(f"drain: network r_avg must be finite and > 0, got {net.r_avg}")
    if net.n_pores >= 2**31 - 1 or 2 * nt >= 2**31 - 1:
        raise ValueError("drain: networks of 2**31 pores or 2**30 throats and more are not supported")
    for name in ("throat_shift", "contact_pore_shift"):
        a = np.asarray(getattr(net, name))
        if a.size and np.abs(a).max() > 127:
            raise ValueError(f"drain: network {name} has entries beyond +-127 image cells")
    ptr = np.asarray(net.contact_pore_ptr)
    if ptr.size != net.n_contacts + 1 or (ptr.size and ptr[-1] != np.asarray(net.contact_pores).size):
        raise ValueError("drain: contact_pore_ptr must have n_contacts + 1 entries ending at len(contact_pores)")


def _graph(net: PoreNetwork) -> dict[str, np.ndarray]:
    """CSR adjacency (with shifts) and pore -> contact-occurrence lists."""
    conns = np.ascontiguousarray(net.throat_conns, dtype=np.int64)
    shift = np.ascontiguousarray(net.throat_shift, dtype=np.int64)
    cptr = np.ascontiguousarray(net.contact_pore_ptr, dtype=np.int64)
    cpores = np.ascontiguousarray(net.contact_pores, dtype=np.int32)
    cshift = np.ascontiguousarray(np.asarray(net.contact_pore_shift, dtype=np.int8).reshape(-1, 3))
    ptr, adj_pore, adj_throat, adj_shift, occ_ptr, occ_pos, contact_of_pos = K.build_graph(
        net.n_pores, conns, shift, cptr, cpores)
    return {
        "ptr": ptr, "adj_pore": adj_pore, "adj_throat": adj_throat, "adj_shift": adj_shift, "occ_ptr": occ_ptr,
        "occ_pos": occ_pos, "contact_of_pos": contact_of_pos, "contact_pores": cpores, "contact_shift": cshift,
    }


def _face(net: PoreNetwork, name: str, what: str) -> np.ndarray:
    if name not in _FACES:
        raise ValueError(f"drain: {what} must be one of {', '.join(_FACES)}, got {name!r}")
    mask = net.pore_faces.get(name)
    if mask is None or not np.any(mask):
        raise ValueError(f"drain: the network has no pores on face {name!r} ({what})")
    return np.asarray(mask, bool)


def _sources(net: PoreNetwork, sources: int | Sequence[int] | np.ndarray, rng: np.random.Generator) -> np.ndarray:
    n = net.n_pores
    if np.isscalar(sources):
        k = int(sources)
        if k != sources or k < 1:
            raise ValueError(f"drain: sources must be a positive number of pores or a list of pores, got {sources!r}")
        if k >= n:
            raise ValueError(f"drain: sources={k} leaves no wet pore (network has {n} pores)")
        return np.sort(rng.choice(n, size=k, replace=False)).astype(np.int64)
    idx = np.unique(np.asarray(sources, dtype=np.int64).reshape(-1))
    if idx.size == 0:
        raise ValueError("drain: sources is empty: at least one pore must hold gas at the start")
    if idx.min() < 0 or idx.max() >= n:
        raise ValueError(f"drain: source pores must be in 0..{n - 1}")
    return idx


def _schedule(schedule, dc: float, c_drain: np.ndarray) -> np.ndarray:
    if schedule is not None:
        c = np.asarray(schedule, dtype=float).reshape(-1)
        if c.size == 0 or not np.all(np.isfinite(c)):
            raise ValueError("drain: schedule must be a non-empty array of finite curvatures")
        if np.any(np.diff(c) <= 0):
            i = int(np.flatnonzero(np.diff(c) <= 0)[0])
            raise ValueError(f"drain: schedule must be strictly increasing (step {i + 1}: {c[i + 1]} after {c[i]})")
        return c
    if not (np.isfinite(dc) and dc >= 0):
        raise ValueError(f"drain: dc must be >= 0 (0 = infinitesimal steps), got {dc}")
    fin = c_drain[np.isfinite(c_drain)]
    if fin.size == 0:
        raise ValueError("drain: no pore can drain (every candidate is trapped)")
    if dc == 0:
        return np.unique(fin)
    lo = dc * (np.floor(fin.min() / dc) - 1)
    hi = dc * np.ceil(fin.max() / dc)
    return lo + dc * np.arange(int(round((hi - lo) / dc)) + 1)


def _threshold(c: np.ndarray, sw: np.ndarray, infinitesimal: bool) -> tuple[float, int]:
    """Curvature of steepest fall of Sw, and the curve row at (or just before) it."""
    if c.size < 2:
        return float("nan"), 0
    if infinitesimal:
        grid = _THRESHOLD_DC * np.arange(np.floor(c[0] / _THRESHOLD_DC), np.ceil(c[-1] / _THRESHOLD_DC) + 1)
        row = np.searchsorted(c, grid, side="right") - 1
        swg = np.where(row >= 0, sw[np.maximum(row, 0)], sw[0])
        k = int(np.argmax(-np.diff(swg)))
        return float(grid[k + 1]), int(max(row[k + 1], 0))
    k = int(np.argmax(-np.diff(sw) / np.diff(c)))
    return float(c[k + 1]), k + 1


def drain(net: PoreNetwork, *, sources: int | Sequence[int] | np.ndarray = 5, seed: int | np.random.Generator = 0,
          schedule: np.ndarray | Sequence[float] | None = None, dc: float = 0.05, rings: bool = True,
          inlet: str | None = None, outlet: str | None = None, progress: bool = False) -> DrainageResult:
    """Quasi-static drainage with trapping of the wetting phase.

    The pore space starts full of water; the ``sources`` hold gas. The applied
    dimensionless curvature ``C`` rises through ``schedule``. At each step a
    pore is a *candidate* if a neighbour holds gas and the throat between them
    has ``C_crit <= C`` (Eq. 1); a candidate drains only if its water can
    *escape*: its wet cluster wraps around the periodic cell (a loop of wet
    connections with non-zero net periodic shift) or, in a finite network,
    holds an outlet pore. Wet pores are connected through wet throats and,
    with ``rings=True``, through the partial pendular rings of grain contacts
    (all wet pores around one contact are joined). The rules are applied until
    nothing changes, then ``C`` takes its next value. Within a step candidates
    are taken one at a time in the order the rising curvature reaches them
    (lowest ``C_crit`` first, ties by throat index), the escape test made just
    before each drains; so the state after each step is the continuous-ramp
    (infinitesimal-step) process observed at that curvature, and ``dc=0``
    reports that limit at every distinct curvature at which a pore drains.

    Algorithm (exact, O(Nt log Nt + N alpha(N))): invasion percolation without
    trapping gives the invasion order with a heap; a reverse-time union-find
    carrying integer shift vectors then adds wet pores back in reverse order
    and marks a pore trapped when its cluster does not wrap (does not reach
    the outlet). This is exact with trapping feedback because a trapped
    cluster is surrounded by gas: invading it in the trap-free order reaches
    only its own pores and never lowers the curvature at which any other pore
    is reached. A second reverse pass over the steps gives the connected water
    at every step, from which :func:`poregas.analysis.drainage_curve` computes
    all observables without a steps x N loop.

    Parameters
    ----------
    net : PoreNetwork
        Periodic (infinite-acting) or finite network.
    sources : int or sequence of int
        Number of random source pores (seeded), or the pores themselves.
        Ignored when ``inlet`` is given (the inlet-face pores are the sources).
    seed : int or numpy.random.Generator
        Seed for the random sources.
    schedule : array_like, optional
        Strictly increasing applied curvatures. Default: steps of ``dc`` from
        just below the first drainage to the last pore drained.
    dc : float
        Curvature step of the default schedule; 0 = infinitesimal steps.
    rings : bool
        Connect wet pores through partial pendular rings at grain contacts.
    inlet, outlet : str, optional
        Finite networks only: faces ``"x-"``, ``"x+"``, ... (default ``x-``, ``x+``).
    progress : bool
        Show a progress bar over the stages.

    Returns
    -------
    DrainageResult

    Raises
    ------
    ValueError
        NaN throat radii or curvatures, no sources, a schedule that is not
        increasing, a network with no wrapping (outlet-connected) wet cluster,
        faces given for a periodic network.

    Notes
    -----
    Memory: about 300 bytes per pore at peak beyond the network (CSR graph
    with int32 indices and int8 shifts, union-find arrays, per-pore steps,
    the observables' temporaries): measured 0.33 GB extra resident memory at
    1.16 M pores, 0.8x the network itself; no arrays of size steps x pores.

    Examples
    --------
    >>> from poregas.drainage.testing import cubic_lattice
    >>> res = drain(cubic_lattice(6, seed=1), sources=2, seed=0, dc=0.5)
    >>> 0 < res.sw_irreducible < 1
    True
    """
    from tqdm.auto import tqdm

    _check_network(net)
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    n = net.n_pores
    bar = tqdm(total=5, desc="drain", disable=not progress, leave=False)
    outlet_mask = np.zeros(n, bool)
    if net.periodic:
        if inlet is not None or outlet is not None:
            raise ValueError("drain: inlet/outlet faces apply to finite networks; this network is periodic")
        src = _sources(net, sources, rng)
    else:
        inlet = "x-" if inlet is None and outlet is None else inlet
        outlet = "x+" if outlet is None else outlet
        outlet_mask = _face(net, outlet, "outlet")
        if inlet is not None:
            if inlet == outlet:
                raise ValueError(f"drain: inlet and outlet are the same face {inlet!r}")
            src = np.flatnonzero(_face(net, inlet, "inlet")).astype(np.int64)
        else:
            src = _sources(net, sources, rng)
        outlet_mask &= ~np.isin(np.arange(n), src)
        if not outlet_mask.any():
            raise ValueError("drain: every outlet pore is a source; no water can escape")
    is_source = np.zeros(n, bool)
    is_source[src] = True
    g = _graph(net)
    c_crit = np.ascontiguousarray(net.throat_c_crit, dtype=float)
    bar.update()
    order, c_inv = K.invasion_order(g["ptr"], g["adj_throat"], g["adj_pore"], c_crit, is_source)
    bar.update()
    ring_args = (bool(rings), g["occ_ptr"], g["occ_pos"], g["contact_of_pos"], g["contact_pores"],
                 g["contact_shift"], net.n_contacts)
    escapes, initial = K.trapping_pass(order, is_source, outlet_mask, g["ptr"], g["adj_pore"], g["adj_shift"],
                                       *ring_args)
    if not initial:
        what = "wraps around the periodic cell" if net.periodic else f"reaches the outlet face {outlet!r}"
        raise ValueError(f"drain: no wetting cluster {what}: water can never escape, nothing can drain")
    bar.update()
    c_drain = np.full(n, np.inf)
    c_drain[order[escapes]] = c_inv[order[escapes]]
    trapped = np.zeros(n, bool)
    trapped[order[~escapes]] = True
    sched = _schedule(schedule, dc, c_drain)
    n_steps = sched.size
    step = step_index(sched, c_drain)
    step[~np.isfinite(c_drain)] = n_steps
    step[is_source] = -1
    until = K.connection_pass(step, n_steps, outlet_mask, g["ptr"], g["adj_pore"], g["adj_shift"], *ring_args)
    bar.update()
    curve = drainage_curve(net, sched, step, until)
    infinitesimal = schedule is None and dc == 0
    thr, row = _threshold(sched, curve["sw"], infinitesimal)
    curve["regime"] = hydrate_regimes(sched, curve["interface_area_connected_fraction"], thr)
    # first gas wrap / outlet breakthrough
    if net.periodic:
        conns = np.asarray(net.throat_conns, np.int64)
        sa, sb = step[conns[:, 0]], step[conns[:, 1]]
        inv = np.maximum(np.maximum(np.maximum(sa, sb), 0), step_index(sched, c_crit))
        ok = np.flatnonzero(inv < n_steps)
        order_t = ok[np.argsort(inv[ok], kind="stable")]
        ws = K.gas_wrap_step(conns, np.asarray(net.throat_shift, np.int64), inv, order_t, n)
    else:
        hit = step[outlet_mask]
        ws = int(hit.min()) if hit.size and hit.min() < n_steps else -1
    bar.update()
    bar.close()
    c_inv_out = np.where(np.isfinite(c_drain), c_drain, np.inf)
    c_inv_out[is_source] = -np.inf
    return DrainageResult(
        curve=curve,
        threshold_curvature=thr,
        wrap_curvature=float(sched[max(ws, 0)]) if ws >= 0 else float("nan"),
        sw_irreducible=float(curve["sw"][-1]),
        throats_open_at_threshold=float(np.mean(c_crit <= thr)) if np.isfinite(thr) else float("nan"),
        throats_invaded_at_threshold=float(curve["throats_invaded_fraction"][row]),
        periodic=bool(net.periodic),
        rings=bool(rings),
        sources=src,
        drain_step=step,
        connected_until=until,
        invasion_curvature=c_inv_out,
        trapped=trapped,
        info={
            "n_pores": n,
            "n_throats": net.n_throats,
            "n_sources": int(src.size),
            "n_steps": int(n_steps),
            "n_trapped_candidates": int(trapped.sum()),
            "sw_pores_irreducible": float(curve["sw"][-1] - curve["sw_rings"][-1]),
        },
    )
