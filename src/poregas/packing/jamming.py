"""The jamming walk: soft-sphere jamming of grains in a periodic box by FIRE minimisations at shrinking radii.

Used by :func:`poregas.packing.generate.generate_packing` (method ``"jam"``, the default),
which checks the arguments, draws the radii and makes packs at a porosity from these parts.

Algorithm
---------
Soft-sphere jamming by energy minimisation (O'Hern, Silbert, Liu & Nagel 2003,
Phys. Rev. E 68, 011306), with the FIRE minimiser (Bitzek et al. 2006, Phys.
Rev. Lett. 97, 170201):

1. Grains are placed uniformly at random in a periodic cube (square) whose size
   puts them at a packing fraction ``phi0`` well above jamming (0.80 in 3D,
   0.92 in 2D), so they overlap heavily.
2. FIRE minimises the harmonic overlap energy ``U = 1/2 sum (r_i + r_j - d_ij)^2``:
   the grains rearrange collectively until the net force on each is balanced
   (a jammed, overlapping state: the rms of ``F_i / sqrt(m_i)`` below ``force_tol``
   times the mean overlap, with inertia ``m_i = max(1, r_i^2)``, about a grain's
   contacts, so a large grain's force counts per contact; for equal spheres the
   plain rms force).
3. The radii are shrunk and FIRE minimises again; repeated, this walks the
   pack down its own jamming branch until the mean overlap is below
   ``overlap_tol`` (1e-4 mean radii): the pack is then within about 1e-4 of its
   jamming point. The first shrink removes 0.8 of half the mean overlap from the
   radii; after that the mean overlap, linear in the radius scale near jamming,
   is extrapolated along the secant through the last two stages to the scale at
   which it would be a fifth of the current one (never below ``overlap_tol / 2``;
   a step at most twice the first rule's), so the walk takes about 6 stages
   instead of 12.
4. Final relaxation: all radii are scaled by the smallest ``d_ij / (r_i + r_j)``
   over all pairs, which removes every overlap exactly (to round-off). The box is
   then rescaled so that the radii are exactly the requested ones.

Why this algorithm: it is a collective-rearrangement method (like the paper's
cooperative rearrangement, Thane 2006) whose every step is a well-defined energy
minimisation, so it is deterministic for a seed, needs no event scheduling, is
O(n) per sweep with a cell/Verlet list, and is insensitive to the width of the
size distribution (event-driven Lubachevsky–Stillinger codes slow down sharply
for polydisperse packs and near jamming). Step 3 keeps the minimisation on the
overlapping side of jamming, where FIRE converges fast, and step 4 turns the
near-jammed state into an overlap-free one at a cost of about 3x the final mean
overlap in packing fraction. The relaxation depth per minimisation
(``force_tol``) trades speed for density: fuller relaxation lets the grains
rearrange more and gives a denser pack. It matters most in the first stages,
far above jamming, which therefore run at half the tolerance of the last ones
(3D equal spheres, N = 3000: 0.6456 with the default schedule; 0.6446 with a
uniform 1e-2; 0.6433 when the first stages are loosened instead).

What it reaches (default settings): packing fraction 0.6433 +- 0.0010 for
1,000 equal spheres (20 seeds), 0.6440 for 10,000 and for 100,000; a porosity of
0.3274 +- 0.0015 for a truncated normal with std/mean 0.5 and 0.3073 +- 0.0034
for a lognormal with std/mean 0.5 (1,000 grains, 20 seeds); 0.8434 +- 0.0010 for
2-D bidisperse disks (with the plain rms force as the jamming test, before issue 16's
session 8: 0.3269 +- 0.0016, 0.3072 +- 0.0037, 0.8434 +- 0.0010; before issue 16's
``force_tol`` of 3e-2: 0.6450, 0.6455 at 100,000, 0.3258, 0.3054, 0.8447); no overlap left (``max_overlap`` = 0), and the equal-sphere packs are
isostatic, ~6.03 contacts per non-rattler with ~2 % rattlers, as jammed
frictionless spheres must be (z = 2d).

Cost
----
About 2,500 FIRE steps for 10^5 equal spheres, each a force sweep (about 0.1 us a
grain) and, every few steps, a Verlet-list build (about 1 us a grain; the first
stage's builds are most of the time). From 20,000 grains (``_kernels_fire.SPLIT_FROM``)
each step is three parallel sweeps — the forces of two fixed halves of the pair
list into two arrays, their sum with the FIRE powers over fixed blocks of 8,192
grains, the step — and the build scans blocks of grains in threads, listing
exactly the serial build's pairs; every cut depends on the sizes only, so the
same bytes for any thread count (smaller packs use the serial kernels). 10^5
equal spheres on a quiet machine: 55 s CPU on one thread, 35 s wall on two;
10^6 about 600 s CPU, 0.8 GB. Two rules of the threaded path (from 20,000 grains;
smaller packs keep the serial path's bytes): in the stages far above jamming (those
run with the early skin and tolerance, mean overlap above ``EARLY_OVERLAP``) no grain
moves more than ``MAX_MOVE_EARLY`` (0.02 R) a step, so with the early skin of 0.6 R the
list lasts at least 15 steps (without it the builds grow with N: the largest of more
displacements crosses the skin sooner; 10^5 equal spheres, seed 0, the cap in the first
stage only: stage 0 13.7 s CPU against 24.8 s, 42.3 s against 50.0 s in all, packing
fraction 0.64416 against 0.64386; in every early stage: 10^5 normal std/mean 0.5, seed 0,
the later early stages' 141 builds fall to 70, 61.2 s CPU against 69.0 s, porosity
0.32560 against 0.32539; equal spheres 37.0 s against 38.7 s, 0.35577 against
0.35584, one thread at a load of 10); and the grains are re-sorted by cell every ``RESORT_STEPS`` (200) steps,
since in the first stage they travel far from their cell order (10^6: a build at the
end of stage 0 took 9.5 s on that order, 1.0 s re-sorted; stage 0 itself, 792
steps, took 207 s CPU with the re-sorts against 199 s without at a load of 17, no gain
shown: its steps, not its builds, are its cost). The measurements behind
these choices, and what was tried and not kept, are in ``benchmarks/README.md``
("Packing cost against N").
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from tqdm.auto import tqdm

from . import _kernels as K
from . import _kernels_fire as KF
from .box import Box
from .neighbours import cell_order

PHI0 = {3: 0.80, 2: 0.92}  # starting packing fraction, well above jamming
SKIN = 0.3  # Verlet skin, in mean radii (0.1-0.5 all cost about the same near jamming)
SKIN_EARLY = 0.6  # Verlet skin of the stages far above jamming, where grains move far between steps
DT0 = 0.05  # initial FIRE step (unit mass, unit stiffness, lengths in mean radii)
U_TOL = 1e-14  # energy per grain below which a minimisation counts as overlap-free
EARLY_FTOL_FACTOR = 0.5  # force_tol factor of the stages far above jamming
EARLY_OVERLAP = 1e-2  # mean overlap (mean radii) above which a stage counts as far above jamming
SHRINK = 0.8  # fraction of the mean overlap removed per stage (0.5: 24 % more FIRE steps, same density)
GOAL_RATIO = 0.2  # the secant step aims the next stage's mean overlap at this fraction of the current
MAX_MOVE_EARLY = 0.02  # a grain's largest move per FIRE step (mean radii) in the early stages (threaded path)
_MAX_STAGES = 400
_CHUNK = 1000  # FIRE steps per serial kernel call (progress-bar granularity)
RESORT_STEPS = 200  # FIRE steps per threaded kernel call, the grains re-sorted by cell after each
_START_OVERLAP = 1.0  # mean overlap (mean radii) the progress bar counts from: random grains overlap by ~R


def grain_volume(r: np.ndarray, dim: int) -> float:
    """Total volume (area in 2D) of grains of radii ``r``. O(n)."""
    return float((4.0 / 3.0 * np.pi * r**3).sum() if dim == 3 else (np.pi * r**2).sum())


class Minimiser:
    """Runs FIRE minimisations in chunks (for the progress bar), growing the pair-list arrays and the
    build's scratch on demand: the threaded kernels of :mod:`._kernels_fire` from ``KF.SPLIT_FROM``
    grains on, in chunks of ``RESORT_STEPS`` with the grains put back in cell order after each (far
    above jamming grains travel far, and a build over grains scattered in memory costs up to 9x one
    over grains in cell order at 10^6); the serial ones below (``_CHUNK`` steps, the order kept)."""

    def __init__(self, n: int, dim: int) -> None:
        self.pi, self.pj = K.new_pair_arrays(n, dim)
        self.threaded = n >= KF.SPLIT_FROM
        self.scratch, self.counts, self.fb = KF.workspace(n, dim) if self.threaded else (None, None, None)
        self.chunk = RESORT_STEPS if self.threaded else _CHUNK

    def _grow(self, needed: int) -> None:
        cap = int(needed * 1.25) + 64
        self.pi, self.pj = np.empty(cap, np.int64), np.empty(cap, np.int64)

    def minimise(
        self, g: Grains, scale, max_steps, f_tol, on_steps, skin=SKIN, u_tol=U_TOL, max_move=np.inf
    ) -> tuple[int, float]:
        """One minimisation of the grains ``g`` at radii ``g.r * scale`` from rest; returns (status, mean overlap).

        ``max_move`` caps a grain's move per step (threaded kernels only; the serial ones take no cap).
        Between the threaded kernels' chunks the grains are re-sorted by cell (:meth:`Grains.resort`).
        """
        lengths, periodic, origin = Box(g.box, periodic=True).kernel_form()
        r = g.r * scale
        v = np.zeros_like(g.x)
        state = np.array([DT0, K.ALPHA0, 0.0, 10.0 * DT0])
        done = 0
        while True:
            chunk = min(self.chunk, max_steps - done)
            args = (g.x, v, state, r, g.inv_mass, lengths, periodic, origin, skin, chunk, u_tol, f_tol)
            if self.threaded:
                status, steps, _u, _nco, mean_ov, m = KF.fire_minimize(
                    *args, self.pi, self.pj, self.scratch, self.counts, self.fb, max_move
                )
            else:
                status, steps, _u, _nco, mean_ov, m = K.fire_minimize(*args, self.pi, self.pj)
            done += steps
            on_steps(steps)
            if status == K.OUTSIDE:  # a periodic box has no outside: only a non-finite position gets here
                raise RuntimeError(f"packing: grain {-1 - m} reached a non-finite position during FIRE")
            if m < -1:
                self.scratch = KF.grow_scratch(g.x.shape[0], -2 - m)
                continue
            if m > self.pi.shape[0]:
                self._grow(m)
                continue
            if status != K.MAX_STEPS or done >= max_steps:
                return status, mean_ov
            if self.threaded:
                k = g.resort()
                v, r = np.ascontiguousarray(v[k]), g.r * scale

    def min_contact_ratio(self, x, r, box) -> float:
        """Smallest ``d_ij / (r_i + r_j)`` over the pairs within the skin, periodic box of lengths ``box``."""
        lengths, periodic, origin = Box(box, periodic=True).kernel_form()
        while True:
            m = K.build_pairs(x, r, SKIN, lengths, periodic, origin, self.pi, self.pj)
            if m < 0:
                raise RuntimeError(f"packing: grain {-1 - m} has a non-finite position")
            if m <= self.pi.shape[0]:
                return float(K.contact_ratio_min(x, r, lengths, periodic, self.pi, self.pj, m))
            self._grow(m)


def _cell_order(x: np.ndarray, box: np.ndarray) -> np.ndarray:
    """Permutation sorting grains by cell of a ~2-radius grid, so neighbours sit close in memory."""
    return cell_order(x, np.zeros(box.size), box, 2.0 + SKIN)


@dataclass
class Grains:
    """The grains being packed, in internal units (mean radius 1, fixed box ``box`` of edge ``edge``).

    ``r * s`` are the current radii; ``order[k]`` is the caller's index of grain ``k``.
    """

    x: np.ndarray
    r: np.ndarray
    inv_mass: np.ndarray
    order: np.ndarray
    box: np.ndarray
    two_largest: float
    dim: int
    s: float = 1.0

    @property
    def edge(self) -> float:
        """The shortest box length (the one that limits the largest grains and the skin)."""
        return float(self.box.min())

    def phi(self, scale: float | None = None) -> float:
        """Packing fraction at radii ``r * scale`` (default: the current ``s``)."""
        return grain_volume(self.r * (self.s if scale is None else scale), self.dim) / box_volume(self.box)

    def grow(self, factor: float) -> None:
        """Scale the radii by ``factor``, refusing a pack whose largest grains would span half the box."""
        if 2.0 * (self.two_largest * self.s * factor + SKIN) >= self.edge:
            n = self.r.size
            raise ValueError(
                f"n = {n} grains are too few: at jamming the largest grains would span half the box; use more grains"
            )
        self.s *= factor

    def resort(self) -> np.ndarray:
        """Restore memory locality after the grains moved far (cell order); returns the permutation. O(n log n)."""
        k = _cell_order(self.x, self.box)
        self.x, self.r, self.inv_mass, self.order = (
            np.ascontiguousarray(self.x[k]),
            self.r[k],
            self.inv_mass[k],
            self.order[k],
        )
        return k


def box_volume(box: np.ndarray) -> float:
    """Volume (area in 2D) of a box of lengths ``box``: ``edge**dim`` for a cube, bit for bit. O(dim)."""
    if np.all(box == box[0]):
        return float(box[0] ** box.size)
    return float(np.prod(box))


def box_lengths(volume: float, dim: int, aspect: np.ndarray | None) -> np.ndarray:
    """Lengths of the box of ``volume`` with relative lengths ``aspect`` (None: a cube). O(dim)."""
    if aspect is None:
        return np.full(dim, volume ** (1.0 / dim))
    return aspect * (volume / float(np.prod(aspect))) ** (1.0 / dim)


def place_grains(
    r: np.ndarray, dim: int, phi0: float, u: np.ndarray, rbar: float, aspect: np.ndarray | None = None
) -> Grains:
    """Grains of radii ``r`` (mean 1) at ``u * box`` (``u`` uniform in [0, 1)^dim) in the periodic box of
    relative lengths ``aspect`` (None: a cube) that holds them at packing fraction ``phi0``."""
    n = r.size
    box = box_lengths(grain_volume(r, dim) / phi0, dim, aspect)
    edge = float(box.min())
    two_largest = float(np.sort(r)[-2:].sum()) if n > 1 else 2.0 * float(r[0])
    if edge <= 2.0 * (two_largest + SKIN):
        shape = ("cube" if dim == 3 else "square") if aspect is None else f"box of aspect {tuple(aspect.tolist())}"
        raise ValueError(
            f"n = {n} grains are too few for a periodic {shape}: the shortest box edge "
            f"({edge * rbar:.3g}) must exceed twice the two largest radii ({2 * two_largest * rbar:.3g}); "
            "use more grains" + ("" if aspect is None else " or a less elongated aspect")
        )
    x = u * box[0] if aspect is None else u * box
    # grains are kept in cell order for memory locality
    order = _cell_order(x, box)
    x, r = np.ascontiguousarray(x[order]), r[order]
    # inertia ~ number of contacts (~ r^2 for grains larger than the mean), for a stable FIRE step
    inv_mass = 1.0 / np.maximum(1.0, r**2)
    return Grains(x, r, inv_mass, order, box, two_largest, dim)


class Progress:
    """The progress bar: percent of the walk of the mean overlap from ~R down to ``overlap_tol``
    (log scale), with the FIRE steps, the stage and the packing fraction as postfix."""

    def __init__(self, enabled: bool, overlap_tol: float) -> None:
        self.bar = tqdm(
            total=100,
            desc="packing",
            unit="%",
            disable=not enabled,
            leave=False,
            bar_format="{desc}: {percentage:3.0f}%|{bar}| [{elapsed}<{remaining}{postfix}]",
        )
        self.span = math.log(_START_OVERLAP / overlap_tol)
        self.steps = 0
        self.info = "stage 0"

    def on_steps(self, steps: int) -> None:
        self.steps += steps
        self.bar.set_postfix_str(f"{self.info}, {self.steps} FIRE steps")

    def stage(self, stage: int, phi: float, mean_overlap: float) -> None:
        """Report a finished stage."""
        done = 0.0 if not np.isfinite(mean_overlap) else math.log(_START_OVERLAP / max(mean_overlap, 1e-300))
        pct = int(min(100, max(0, round(100 * done / self.span))))
        self.bar.update(max(0, pct - self.bar.n))
        self.info = f"stage {stage + 1}, phi {phi:.4f}, overlap {mean_overlap:.1e} R"
        self.bar.set_postfix_str(f"{self.info}, {self.steps} FIRE steps")

    def finish(self) -> None:
        self.bar.update(100 - self.bar.n)

    def close(self) -> None:
        self.bar.close()


def shrink_factor(previous: tuple[float, float] | None, s: float, mean_ov: float, overlap_tol: float) -> float:
    """Factor of the radius scale ``s`` for the next stage, from the jammed stage just done (``mean_ov``).

    Near jamming the mean overlap is linear in the radius scale, so the secant
    through the last two jammed stages (``previous = (s, mean overlap)``) gives
    the scale at which the mean overlap falls to ``GOAL_RATIO`` of the current
    one (never below ``overlap_tol / 2``); the step is capped at
    ``2 SHRINK`` of the mean overlap. Without a usable secant (the first
    jammed stage, or a slope <= 0): ``SHRINK`` of the mean overlap. O(1).
    """
    plain = 1.0 - SHRINK * mean_ov / 2.0
    if previous is None or previous[0] <= s:
        return plain
    slope = (previous[1] - mean_ov) / (previous[0] - s)  # d(mean overlap) / d(scale) on the jamming branch
    if slope <= 0.0:
        return plain
    goal = max(0.5 * overlap_tol, GOAL_RATIO * mean_ov)
    return max(1.0 - (mean_ov - goal) / (slope * s), 1.0 - SHRINK * mean_ov)


def walk_to_jamming(
    g: Grains, fire: Minimiser, bar: Progress, force_tol: float, overlap_tol: float, max_steps: int
) -> None:
    """Minimise, shrink by a fraction of the mean overlap, repeat until the mean overlap is below
    ``overlap_tol``; then remove every overlap by one uniform scaling of the radii (``g.s``)."""
    jammed_once = False
    last_ov = np.inf
    previous = None
    for stage in range(_MAX_STAGES):
        early = last_ov > EARLY_OVERLAP
        tol = force_tol * (EARLY_FTOL_FACTOR if early else 1.0)
        skin = SKIN_EARLY if early and g.edge > 2.0 * (g.two_largest * g.s + SKIN_EARLY) else SKIN
        cap = MAX_MOVE_EARLY if early and fire.threaded else np.inf
        status, mean_ov = fire.minimise(g, g.s, max_steps, tol, bar.on_steps, skin, max_move=cap)
        last_ov = mean_ov
        if stage == 0:  # the grains moved far in the first relaxation: restore memory locality
            g.resort()
        if status == K.RELAXED:
            if jammed_once:
                break  # walked just past the jamming point: overlap-free and near-jammed
            g.grow(1.02)  # started below jamming (very wide distributions): grow
            continue
        jammed_once = True
        bar.stage(stage, g.phi(), mean_ov)
        if mean_ov < overlap_tol:
            break
        factor = shrink_factor(previous, g.s, mean_ov, overlap_tol)
        previous = (g.s, mean_ov)
        g.s *= factor
    else:
        raise RuntimeError(f"packing did not converge in {_MAX_STAGES} stages (phi = {g.phi():.4f})")
    q = fire.min_contact_ratio(g.x, g.r * g.s, g.box)
    if q < 1.0:
        g.s *= q * (1.0 - 1e-12)
