"""Quasi-static drainage with wetting-phase trapping in infinite-acting (periodic) and finite networks, 3D or 2D.

The same ``drain`` serves 3D and 2D :class:`~poregas.network.PoreNetwork`
objects (one network type generalised to d-simplices, ``net.dim``): it reads
only connections, d-component image shifts, critical curvatures and per-pore
volumes. The union-find kernels carry shifts as 3-vectors; a 2D shift
``(sx, sy)`` enters them as ``(sx, sy, 0)``, so a loop wraps the 2-torus
exactly when its net 2D shift is non-zero. Finite 2D networks drain between
the faces ``x-``, ``x+``, ``y-``, ``y+``.

In 2D, breakthrough is a finite-network observable. On the 2-torus a gas
loop and a water loop of crossing directions cannot coexist, and water,
connected only through wet pores, is cut by drained pores even where the
throats between those pores are still closed; so the water usually loses its
wrap, and drainage ends, before the gas wraps (measured on honeycomb networks
with uniform random throats, :func:`poregas.drainage.testing.honeycomb_network`:
gas wrapped in 0 of 50 realisations at 20 x 22 disks and in 1 of 50 at 40 x 46
and at 80 x 92). Between an inlet and an outlet face the water ahead of the
front stays connected to the outlet, and the open-throat fraction at gas
breakthrough tends to the bond-percolation threshold (tests/drainage/test_drain2d.py).
"""

from __future__ import annotations

import numbers
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..analysis.observables import drainage_curve, ring_water, step_index, throat_invasion_step
from ..analysis.regimes import hydrate_regimes
from ..network.network import PoreNetwork, face_names
from ..network.threadpool import map_threads
from ..progress import compile_notice
from . import _kernels as K
from .locality import morton_order
from .result import DrainageResult

_THRESHOLD_DC = 0.05  # grid on which the steepest fall is found in the infinitesimal-step limit
_MIN_STEPS = 4  # a default schedule needs at least this many steps of dc across the drainage range
_DIGITS = 12  # schedule curvatures are k * dc rounded to this many significant digits
#: default curvature (R_avg / length) of the irreducible saturation with rings: past the last drainage
#: event of every pack measured (periodic jammed packs end at C 3.9-7.3, finite sub-boxes at 9.9-14.5)
C_IRREDUCIBLE = 15.0


def _type_name(x: object) -> str:
    return type(x).__name__


def _check_arguments(net, sources, seed, schedule, dc, rings, inlet, outlet, progress, c_irreducible) -> None:
    """Types and ranges of drain's arguments, checked before any work (one-line TypeError / ValueError)."""
    if not isinstance(net, PoreNetwork):
        hint = "; call extract_network(packing) first" if _type_name(net) == "Packing" else ""
        raise TypeError(f"drain: expected a PoreNetwork (from extract_network), got {_type_name(net)}{hint}")
    if sources is not None and not isinstance(sources, (numbers.Integral, Sequence, np.ndarray)) \
            or isinstance(sources, (bool, np.bool_, str, bytes)):
        raise TypeError(f"drain: sources must be a number of pores or a list of pore indices, got {_type_name(sources)}")
    if isinstance(sources, (Sequence, np.ndarray)):
        arr = np.asarray(sources)
        if arr.size and not np.issubdtype(arr.dtype, np.integer):
            raise TypeError(f"drain: sources must be integer pore indices, got dtype {arr.dtype}")
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (numbers.Integral, np.random.Generator)):
        raise TypeError(f"drain: seed must be an int or a numpy.random.Generator, got {_type_name(seed)}")
    if isinstance(seed, numbers.Integral) and seed < 0:
        raise ValueError(f"drain: seed must be >= 0, got {seed}")
    if schedule is not None:
        if isinstance(schedule, (str, bytes)) or not isinstance(schedule, (Sequence, np.ndarray)):
            raise TypeError(f"drain: schedule must be an array of curvatures, got {_type_name(schedule)}")
        arr = np.asarray(schedule)
        if arr.size and not (np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.floating)):
            raise TypeError(f"drain: schedule must hold numbers, got dtype {arr.dtype}")
    for name, value in (("dc", dc), ("c_irreducible", c_irreducible)):
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
            raise TypeError(f"drain: {name} must be a number, got {_type_name(value)}")
    if not (np.isfinite(c_irreducible) and c_irreducible > 0):
        raise ValueError(f"drain: c_irreducible must be finite and > 0, got {c_irreducible}")
    for name, value in (("rings", rings), ("progress", progress)):
        if not isinstance(value, (bool, np.bool_)):
            raise TypeError(f"drain: {name} must be True or False, got {_type_name(value)}")
    for name, value in (("inlet", inlet), ("outlet", outlet)):
        if value is not None and not isinstance(value, str):
            raise TypeError(f"drain: {name} must be a face name such as 'x-', got {_type_name(value)}")


def _check_network(net: PoreNetwork) -> None:
    nt = net.n_throats
    conns = np.asarray(net.throat_conns)
    if conns.ndim != 2 or conns.shape[1] != 2:
        raise ValueError(f"drain: network throat_conns must have shape (Nt, 2), got {conns.shape}")
    if nt and (conns.min() < 0 or conns.max() >= net.n_pores):
        raise ValueError(f"drain: throat_conns refer to pores outside 0..{net.n_pores - 1}")
    dim = net.dim
    if np.asarray(net.throat_shift).shape != (nt, dim):
        raise ValueError(f"drain: throat_shift must have shape ({nt}, {dim}) for a {dim}D network, "
                         f"got {np.asarray(net.throat_shift).shape}")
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


def _shift3(shift: np.ndarray, dim: int, dtype) -> np.ndarray:
    """Image shifts (n, dim) as contiguous (n, 3) arrays for the kernels: 2D shifts get a zero z component."""
    a = np.asarray(shift, dtype=dtype).reshape(-1, dim)
    if dim < 3:
        a = np.concatenate([a, np.zeros((a.shape[0], 3 - dim), dtype)], axis=1)
    return np.ascontiguousarray(a)


@dataclass
class Invasion:
    """The serial core of :func:`drain`: invasion percolation from the sources, then trapping.

    ``order`` the pores in invasion order (sources excluded), ``c_inv`` each pore's invasion curvature (the
    running maximum of the throat curvatures popped), ``escapes`` whether ``order[k]``'s water had escaped when
    it was invaded (else it is trapped), ``initial`` whether the water escapes before any invasion,
    ``escape_at`` per renumbered pore the position in ``order`` at which its cluster starts to escape
    (:func:`~poregas.drainage._kernels.connected_until`), ``rank`` the Morton renumbering (old -> new).
    """

    order: np.ndarray
    c_inv: np.ndarray
    escapes: np.ndarray
    initial: bool
    escape_at: np.ndarray
    rank: np.ndarray


def invade_and_trap(net: PoreNetwork, is_source: np.ndarray, outlet: np.ndarray, rings: bool,
                    bar: Any = None) -> Invasion:
    """Invasion percolation from the ``is_source`` pores and the reverse union-find trapping pass towards the
    ``outlet`` pores (mask; a periodic network's water escapes by wrapping), with pendular-ring connectivity if
    ``rings``. The passes run on the pores renumbered along a Morton curve (cache locality); their answers do not
    depend on the numbering and are mapped back (:mod:`~poregas.drainage.locality`). ``bar`` (a tqdm bar or None)
    is advanced twice. Cost: O(Nt log Nt) for the throat ranks (two threads beside the renumbering), then
    O(Nt alpha(N)) serial.
    """
    c_crit = np.ascontiguousarray(net.throat_c_crit, dtype=float)
    (perm, rank), (throat_rank, c_sorted) = map_threads(lambda job: job(), [
        lambda: _renumbering(net), lambda: K.throat_ranks(c_crit)])
    g = _graph(net, rank, throat_rank)
    del throat_rank
    source_r, outlet_r = is_source[perm], outlet[perm]
    if bar is not None:
        bar.update()
    order_r, c_inv = K.invasion_order(g["ptr"], g["adj_rank"], g["adj_pore"], c_sorted, source_r)
    del c_sorted
    if bar is not None:
        bar.update()
    ring_args = (bool(rings), g["occ_ptr"], g["occ_pos"], g["contact_of_pos"], g["contact_pores"],
                 g["contact_shift"], net.n_contacts)
    escapes, initial, escape_at = K.trapping_pass(order_r, source_r, outlet_r, g["ptr"], g["adj_pore"],
                                                  g["adj_shift"], *ring_args)
    return Invasion(perm[order_r], c_inv[rank], escapes, bool(initial), escape_at, rank)


def _renumbering(net: PoreNetwork) -> tuple[np.ndarray, np.ndarray]:
    """Pores along a Morton curve of their centres: ``perm`` (new -> old) and ``rank`` (old -> new).

    Networks without usable centres (hand-built, all zero) keep their order.
    """
    n = net.n_pores
    coords = np.asarray(net.pore_coords, dtype=float)
    if coords.shape in ((n, 2), (n, 3)) and np.all(np.isfinite(coords)):
        perm = morton_order(coords)
    else:
        perm = np.arange(n, dtype=np.int64)
    rank = np.empty(n, dtype=np.int32)  # _check_network: n < 2**31
    rank[perm] = np.arange(n, dtype=np.int32)
    return perm, rank


def _graph(net: PoreNetwork, rank: np.ndarray, throat_rank: np.ndarray) -> dict[str, np.ndarray]:
    """CSR adjacency (with shifts and throat ranks) and pore -> contact-occurrence lists, pores renumbered by
    ``rank`` (old -> new); the two are built in two threads."""

    def throats():
        conns = np.ascontiguousarray(rank[np.asarray(net.throat_conns)])  # int32, as the network's indices
        return K.throat_adjacency(net.n_pores, conns, _shift3(net.throat_shift, net.dim, np.int32), throat_rank)

    def contacts():
        cpores = np.ascontiguousarray(rank[np.asarray(net.contact_pores)])
        cptr = np.ascontiguousarray(net.contact_pore_ptr, dtype=np.int64)
        return cpores, K.contact_occurrences(net.n_pores, cptr, cpores)

    (ptr, adj_pore, adj_rank, adj_shift), (cpores, (occ_ptr, occ_pos, contact_of_pos)) = map_threads(
        lambda job: job(), [throats, contacts])
    return {
        "ptr": ptr, "adj_pore": adj_pore, "adj_rank": adj_rank, "adj_shift": adj_shift, "occ_ptr": occ_ptr,
        "occ_pos": occ_pos, "contact_of_pos": contact_of_pos, "contact_pores": cpores,
        "contact_shift": _shift3(net.contact_pore_shift, net.dim, np.int8),
    }


def _face(net: PoreNetwork, name: str, what: str) -> np.ndarray:
    faces = face_names(net.dim)
    if name not in faces:
        raise ValueError(f"drain: {what} must be one of {', '.join(faces)} for a {net.dim}D network, got {name!r}")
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
    """The applied curvatures: the user's schedule, or multiples of ``dc`` across the drainage range.

    The default runs from one step below the first drainage curvature (never
    below 0: pores that drain at a curvature <= 0 drain at the first step,
    C = 0) to the first multiple of ``dc`` at or above the last; each value is
    ``k * dc`` rounded to 12 significant digits (6.05, not 6.050000000000001).
    """
    if schedule is not None:
        c = np.asarray(schedule, dtype=float).reshape(-1)
        if c.size == 0 or not np.all(np.isfinite(c)):
            raise ValueError("drain: schedule must be a non-empty array of finite curvatures")
        if np.any(np.diff(c) <= 0):
            i = int(np.flatnonzero(np.diff(c) <= 0)[0])
            raise ValueError(f"drain: schedule must be strictly increasing (step {i + 1}: {c[i + 1]} after {c[i]})")
        if c[0] < 0:
            raise ValueError(f"drain: schedule starts at a negative curvature ({c[0]}); drainage curvatures are >= 0")
        return c
    if not (np.isfinite(dc) and dc >= 0):
        raise ValueError(f"drain: dc must be >= 0 (0 = infinitesimal steps), got {dc}")
    fin = c_drain[np.isfinite(c_drain)]
    if fin.size == 0:
        raise ValueError("drain: no pore can drain (every candidate is trapped)")
    first, last = max(float(fin.min()), 0.0), max(float(fin.max()), 0.0)
    if dc == 0:
        return np.unique(np.maximum(fin, 0.0))
    if last > first and dc > (last - first) / _MIN_STEPS:
        raise ValueError(
            f"drain: dc = {dc:g} is coarser than the drainage curve: pores drain between C = {first:.4g} and "
            f"{last:.4g}, fewer than {_MIN_STEPS} steps; use dc <= {(last - first) / _MIN_STEPS:.3g} (0 = one step per "
            "drainage curvature)")
    k = np.arange(max(np.floor(first / dc) - 1, 0), np.ceil(last / dc) + 1)
    return np.array([float(f"{v:.{_DIGITS}g}") for v in k * dc])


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


def _irreducible(net: PoreNetwork, step: np.ndarray, n_steps: int, c_irr: float) -> tuple[float, float]:
    """Water left in undrained pores, and that plus the ring water of every drained pore at ``c_irr``.

    Both as fractions of the pore volume, for the final drained set; the ring
    water is the same model as the curve's (:func:`poregas.analysis.ring_water`).
    """
    vp = np.asarray(net.pore_volume, float)
    total = vp.sum()
    wet = step >= n_steps
    pores = float(np.clip(vp[wet].sum() / total, 0.0, 1.0))
    final = np.where(wet, 1, 0).astype(np.int64)  # a one-step curve: drained pores at step 0
    ring = ring_water(net, np.array([float(c_irr)]), final, np.zeros_like(final))["volume"][0]
    return pores, float(np.clip(pores + ring / total, 0.0, 1.0))


def _wrap_step(net: PoreNetwork, sched: np.ndarray, step: np.ndarray, outlet_mask: np.ndarray) -> int:
    """First step at which the gas wraps the periodic cell, or reaches the outlet of a finite network (-1 never)."""
    n_steps = sched.size
    if net.periodic:
        inv = throat_invasion_step(net, sched, step)
        return int(K.gas_wrap_step(np.ascontiguousarray(net.throat_conns), _shift3(net.throat_shift, net.dim, np.int32),
                                   inv, n_steps, net.n_pores))
    hit = step[outlet_mask]
    return int(hit.min()) if hit.size and hit.min() < n_steps else -1


def drain(net: PoreNetwork, *, sources: int | Sequence[int] | np.ndarray | None = None,
          seed: int | np.random.Generator = 0, schedule: np.ndarray | Sequence[float] | None = None,
          dc: float = 0.05, rings: bool = True, inlet: str | None = None, outlet: str | None = None,
          c_irreducible: float = C_IRREDUCIBLE, progress: bool = False) -> DrainageResult:
    """Quasi-static drainage with trapping of the wetting phase.

    The pore space starts full of water; the ``sources`` hold gas. The applied
    dimensionless curvature ``C`` rises through ``schedule``. At each step a
    pore is a *candidate* if a neighbour holds gas and the throat between them
    has ``C_crit <= C`` (Eq. 1 in 3D, ``2 R_avg / g`` in 2D); a candidate drains only if its water can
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
    trapping gives the invasion order with a priority queue of throat ranks
    (a hierarchical bitset, :func:`poregas.drainage._kernels.invasion_order`); a reverse-time union-find
    carrying integer shift vectors then adds wet pores back in reverse order
    and marks a pore trapped when its cluster does not wrap (does not reach
    the outlet). This is exact with trapping feedback because a trapped
    cluster is surrounded by gas: invading it in the trap-free order reaches
    only its own pores and never lowers the curvature at which any other pore
    is reached. The same pass stamps each pore with the moment its cluster
    starts to escape, which gives the connected water at every step (the
    trapped pores, wet throughout, join the pass only at their invasion time,
    but any cluster holding one afterwards lies inside its non-escaping
    cluster of that time, so no escape time changes:
    :func:`poregas.drainage._kernels.trapping_pass`); from it
    :func:`poregas.analysis.drainage_curve` computes all observables without a
    steps x N loop.

    Parameters
    ----------
    net : PoreNetwork
        Periodic (infinite-acting) or finite network, 3D or 2D (from
        :func:`poregas.network.extract_network`).
    sources : int or sequence of int, optional
        Periodic networks: number of random source pores (seeded), or the
        pores themselves; default 5. Finite networks: the pores themselves,
        instead of an inlet face (giving both ``sources`` and ``inlet`` is an
        error); default: the inlet face.
    seed : int or numpy.random.Generator
        Seed for the random sources.
    schedule : array_like, optional
        Strictly increasing applied curvatures, >= 0. Default: multiples of
        ``dc`` from one step below the first drainage (never below 0; pores
        that drain at C <= 0 drain at the first step, C = 0) to the first
        multiple at or above the last pore drained, rounded to 12 significant
        digits.
    dc : float
        Curvature step of the default schedule; 0 = one step per distinct
        drainage curvature (infinitesimal steps). A step coarser than a
        quarter of the drainage range (fewer than 4 steps) is refused.
    rings : bool
        Connect wet pores through partial pendular rings at grain contacts.
    inlet, outlet : str, optional
        Finite networks only: faces ``"x-"``, ``"x+"``, ... (``z-``/``z+`` in 3D
        only; default ``x-``, ``x+``).
    c_irreducible : float
        Curvature (units of 1 / R_avg) at which ``sw_irreducible_with_rings``
        evaluates the ring water of the final drained pores. The default, 15,
        lies past the last drainage event of every pack measured (N = 2000,
        3 packs each of S0 = 1 and 1.45: periodic networks end at C = 3.9 to
        7.3, whole-box and half-edge finite sub-boxes, whose face pores drain
        late, at 9.9 to 14.5), so it is the end of drainage for any of them
        and one curvature for all packs. A warning says when pores drain past
        it (a finite network's face pores can, up to their largest throat
        curvature).
    progress : bool
        Show a progress bar over the stages.

    Returns
    -------
    DrainageResult

    Raises
    ------
    TypeError
        ``net`` is not a PoreNetwork (a Packing: call ``extract_network``
        first), or another argument has the wrong type.
    ValueError
        NaN throat radii or curvatures, no sources, a schedule that is not
        increasing or starts below 0, a ``dc`` too coarse for the drainage
        range, a network with no wrapping (outlet-connected) wet cluster,
        faces given for a periodic network, both ``sources`` and ``inlet``
        for a finite one.

    Notes
    -----
    Memory: about 340 bytes per pore at peak beyond the network (CSR graph
    with int32 indices and int8 shifts, union-find arrays, per-pore steps,
    the observables' temporaries, the renumbering): measured 0.33 GB extra
    resident memory at 1.16 M pores before the renumbering (which adds two
    int32 per pore and a renumbered copy of the throat and contact indices);
    no arrays of size steps x pores. At 6.11 M pores the whole process
    (network of int32 indices loaded, drained) peaks at 5.59 GB against
    6.09 GB with the int64 network and the code before.

    Cost: the invasion queue and the union-find pass are serial; they run on
    the pores renumbered along a Morton curve of their centres
    (:mod:`poregas.drainage.locality`; the same result, bit for bit), while
    two pairs of stages share the two threads (the renumbering beside the
    sort of the throat ranks; the curve beside the gas wrap and the
    irreducible saturation). At 6.11 M pores (the real 10^6-grain pack),
    the code before and this one at once in fresh processes, 2 threads,
    load 9-11.5: 41.4 s CPU, 289 s wall before, 35.4 s CPU, 226 s wall now
    (34.1 s, 166 s on a second run), identical results; of the CPU now
    the trapping pass with the connection stamps 10.2 s (trapping 8.2 plus
    connection 6.0 before), the invasion 3.6-4.0 (7.8 with its sort before),
    the graph 2.9, the observables and the rest in the two threads.

    Examples
    --------
    >>> from poregas.drainage.testing import cubic_lattice
    >>> res = drain(cubic_lattice(6, seed=1), sources=2, seed=0, dc=0.1)
    >>> 0 < res.sw_irreducible_pores <= res.sw_irreducible_with_rings < 1
    True
    """
    from tqdm.auto import tqdm

    _check_arguments(net, sources, seed, schedule, dc, rings, inlet, outlet, progress, c_irreducible)
    _check_network(net)
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    n = net.n_pores
    with tqdm(total=5, desc="drain", disable=not progress, leave=False) as bar, \
            compile_notice(bar, enabled=bool(progress)):  # the bar is closed on errors too
        outlet_mask = np.zeros(n, bool)
        if net.periodic:
            if inlet is not None or outlet is not None:
                raise ValueError("drain: inlet/outlet faces apply to finite networks; this network is periodic")
            src = _sources(net, 5 if sources is None else sources, rng)
        else:
            if sources is not None and inlet is not None:
                raise ValueError("drain: a finite network drains from its inlet face; give sources or inlet, not both")
            if sources is not None and np.isscalar(sources):
                raise ValueError(f"drain: sources={sources!r}: a finite network drains from its inlet face "
                                 "(inlet='x-' by default); give the source pores as a list to start elsewhere")
            inlet = "x-" if sources is None and inlet is None else inlet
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
        c_crit = np.ascontiguousarray(net.throat_c_crit, dtype=float)
        core = invade_and_trap(net, is_source, outlet_mask, rings, bar)
        order, c_inv, escapes, escape_at, rank = core.order, core.c_inv, core.escapes, core.escape_at, core.rank
        initial = core.initial
        del core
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
        until = K.connected_until(escape_at, step_index(sched, c_inv[order]), n_steps)[rank]
        del escape_at
        bar.update()
        # the curve in one thread, the gas wrap and the irreducible saturation in another (nogil kernels)
        curve, (ws, (sw_pores, sw_rings)) = map_threads(lambda job: job(), [
            lambda: drainage_curve(net, sched, step, until),
            lambda: (_wrap_step(net, sched, step, outlet_mask),
                     _irreducible(net, step, n_steps, c_irreducible))])
        infinitesimal = schedule is None and dc == 0
        thr, row = _threshold(sched, curve["sw"], infinitesimal)
        curve["regime"] = hydrate_regimes(sched, curve["interface_area_connected_fraction"], thr)
        bar.update()
        c_inv_out = np.where(np.isfinite(c_drain), c_drain, np.inf)
        c_inv_out[is_source] = -np.inf
        last = float(np.max(c_drain[np.isfinite(c_drain)], initial=0.0))
        if last > c_irreducible:
            warnings.warn(f"drain: pores drain up to C = {last:.4g}, past c_irreducible = {c_irreducible:g}; "
                          "sw_irreducible_with_rings takes the rings of the final drained pores at c_irreducible",
                          stacklevel=2)
        return DrainageResult(
            curve=curve,
            threshold_curvature=thr,
            wrap_curvature=float(sched[max(ws, 0)]) if ws >= 0 else float("nan"),
            sw_irreducible=sw_rings,
            sw_irreducible_pores=sw_pores,
            sw_irreducible_with_rings=sw_rings,
            c_irreducible=float(c_irreducible),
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
                "c_last_drainage": last,
                "sw_end_of_schedule": float(curve["sw"][-1]),
            },
        )
