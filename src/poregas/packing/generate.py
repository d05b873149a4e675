"""Dense random packings of spheres (3D) and disks (2D) in a periodic box.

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
   (a jammed, overlapping state).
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
0.3269 +- 0.0016 for a truncated normal with std/mean 0.5 and 0.3072 +- 0.0037
for a lognormal with std/mean 0.5 (1,000 grains, 20 seeds); 0.8434 +- 0.0010 for
2-D bidisperse disks (before issue 16's ``force_tol`` of 3e-2: 0.6450, 0.6455 at
100,000, 0.3258, 0.3054, 0.8447); no overlap left (``max_overlap`` = 0), and the equal-sphere packs are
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
10^6 about 600 s CPU, 0.8 GB. The measurements behind these choices, and what was
tried and not kept, are in ``benchmarks/README.md`` ("Packing cost against N").

Packs at a prescribed porosity
------------------------------
``porosity=P`` (packing fraction ``phi = 1 - P`` below jamming): the grains are
placed at random in the box that gives ``phi`` exactly, FIRE minimises the same
overlap energy (first as in stage 1, which tells a jam from a zero-energy
state), then polishes with radii inflated by 1e-9 until no overlap is left. The
box never changes, so the porosity is exact to round-off and no pair overlaps.
If the grains jam at ``phi`` (a target within ~0.005-0.01 of the jammed
fraction), the default jammed pack of the same seed is made and expanded
uniformly to ``phi``; a ``phi`` above its fraction is refused with its porosity
(so the refusal names exactly what ``porosity=None`` gives, and asking for that
porosity or more always succeeds).

Why not stop the compression schedule at the target? It walks down to jamming
from above; below jamming it could only expand the jammed pack uniformly, which
leaves every pair apart: a jammed pack expanded to porosity 0.38 or looser
has no pair within 0.01 R, so the network would see no contacts and drainage no
pendular rings. The relaxation stops as soon as the overlaps vanish and leaves
grains touching. Measured for 2,000 grains, seeds 1 and 2 (CPU s, pairs per
grain within 1e-6 R / within 0.01 R, the network's default contact gap;
max overlap 0 and |porosity - P| < 1e-15 in every case;
``python benchmarks/bench_packing.py --porosity``)::

    equal spheres   jammed (0.3552, 0.3551)  1.1-1.3 s   0 / 6.4 (gaps ~1e-4 R from the final scaling)
                    P = 0.36 (jams, expanded) 1.9-2.3 s   0 / 6.2
                    P = 0.38                  0.3-0.4 s   5.1-5.2 / 6.0-6.1
                    P = 0.40                  0.2 s       4.3-4.4 / 5.5
                    P = 0.45                  0.1 s       0.5-1.4 / 4.3-4.4
    normal std/mean 0.5  jammed (0.3274, 0.3247) 1.3-2.4 s   0 / 4.8
                    P = 0.36                  0.3 s       2.9-3.0 / 4.3-4.4
                    P = 0.38                  0.2-0.3 s   1.7-1.9 / 3.8-3.9
                    P = 0.40                  0.2 s       0.6-0.7 / 3.2
    (a jammed pack expanded uniformly to any of these P >= 0.38: 0 / 0)

(One numba thread; the expanded-pack row from scaling the jammed packs by
hand.) Such packs
are not jammed and not mechanically stable; a physical route to loose stable
packs is frictional DEM compaction.

Two-dimensional packs
---------------------
Equal disks crystallise into hexagonal patches, so in 2D the default
(``distribution=None``) is the standard bidisperse glass former: half the disks
of radius ``r_s`` and half of ``1.4 r_s`` (number fractions 50:50), scaled to
the requested mean radius; it jams at a packing fraction near 0.84. Ask for
``distribution="mono"`` explicitly to get equal disks (then expect a partly
crystalline pack, packing fraction 0.84–0.88).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from tqdm.auto import tqdm

from ..progress import compile_notice
from . import _kernels as K
from . import _kernels_fire as KF
from .box import Box
from .checks import (
    as_radii,
    check_arguments,
    check_memory,
    check_method,
    memory_estimate,
)
from .distributions import make_distribution
from .packing import Packing

__all__ = ["JammingLimitError", "check_memory", "generate_packing", "memory_estimate"]

_PHI0 = {3: 0.80, 2: 0.92}  # starting packing fraction, well above jamming
_SKIN = 0.3  # Verlet skin, in mean radii (0.1-0.5 all cost about the same near jamming)
_SKIN_EARLY = 0.6  # Verlet skin of the stages far above jamming, where grains move far between steps
_DT0 = 0.05  # initial FIRE step (unit mass, unit stiffness, lengths in mean radii)
_U_TOL = 1e-14  # energy per grain below which a minimisation counts as overlap-free
# The polish at a porosity target minimises with radii inflated by 1 + _POLISH_INFLATE until no overlap of the
# inflated grains exceeds _POLISH_RESIDUAL of the margin 2 _POLISH_INFLATE r_min: the true radii are then
# overlap-free, far above round-off (positions are resolved to ~1e-15 of the box, margins are ~1e-10).
_POLISH_INFLATE = 1e-9
_POLISH_RESIDUAL = 0.2
_MAX_STAGES = 400
_CHUNK = 1000  # FIRE steps per kernel call (progress-bar granularity)
_EARLY_FTOL_FACTOR = 0.5  # force_tol factor of the stages far above jamming
_EARLY_OVERLAP = 1e-2  # mean overlap (mean radii) above which a stage counts as far above jamming
_SHRINK = 0.8  # fraction of the mean overlap removed per stage (0.5: 24 % more FIRE steps, same density)
_GOAL_RATIO = 0.2  # the secant step aims the next stage's mean overlap at this fraction of the current
_BIDISPERSE_RATIO = 1.4
_START_OVERLAP = 1.0  # mean overlap (mean radii) the progress bar counts from: random grains overlap by ~R
class JammingLimitError(ValueError):
    """A porosity target denser than the jammed pack of the same grains.

    Attributes
    ----------
    porosity : float
        The porosity asked for.
    jammed_porosity : float
        The porosity of the jammed pack of the same grains and seed (what ``porosity=None``
        gives); asking for it or more succeeds.
    """

    def __init__(self, message: str, porosity: float, jammed_porosity: float) -> None:
        super().__init__(message)
        self.porosity = porosity
        self.jammed_porosity = jammed_porosity


def _grain_volume(r: np.ndarray, dim: int) -> float:
    return float((4.0 / 3.0 * np.pi * r**3).sum() if dim == 3 else (np.pi * r**2).sum())


def _draw_radii(
    n: int | None,
    distribution: Any,
    mean_radius: float,
    std: float | None,
    sorting: float | None,
    radii: np.ndarray | None,
    dim: int,
    distribution_options: dict | None,
    rng: np.random.Generator,
) -> np.ndarray:
    if radii is not None:
        r = as_radii(radii)
        if n is not None and int(n) != r.size:
            raise ValueError(f"n = {n} but {r.size} radii were given; give one or make them agree")
        return r
    if n is None:
        raise ValueError("give n (the number of grains) or radii")
    if distribution is None:
        if std is not None or sorting is not None:
            raise ValueError("std/sorting given without a distribution: pass distribution='normal' or 'lognormal'")
        if dim == 2:
            r_small = mean_radius / (0.5 * (1.0 + _BIDISPERSE_RATIO))
            distribution = make_distribution(
                "mixture", radii=(r_small, _BIDISPERSE_RATIO * r_small), fractions=(0.5, 0.5)
            )
        else:
            distribution = "mono"
    if isinstance(distribution, str):
        opts = dict(distribution_options or {})
        distribution = make_distribution(distribution, mean_radius=mean_radius, std=std, sorting=sorting, **opts)
    elif not hasattr(distribution, "sample"):
        raise ValueError(f"distribution must be a name or an object with .sample(n, rng), got {distribution!r}")
    elif std is not None or sorting is not None or distribution_options:
        raise ValueError("std/sorting/distribution_options apply to a distribution given by name, not to an object")
    r = np.asarray(distribution.sample(int(n), rng), dtype=float).reshape(-1)
    if r.size != n or not np.all(np.isfinite(r)) or np.any(r <= 0):
        raise ValueError("distribution: sample() must return n finite radii > 0")
    return r


class _Minimiser:
    """Runs FIRE minimisations in chunks of ``_CHUNK`` steps (for the progress bar), growing the pair-list
    arrays and the build's scratch on demand: the threaded kernels of :mod:`._kernels_fire` from
    ``KF.SPLIT_FROM`` grains on, the serial ones (the same bytes, no thread wake-ups) below."""

    def __init__(self, n: int, dim: int) -> None:
        self.pi, self.pj = K.new_pair_arrays(n, dim)
        self.threaded = n >= KF.SPLIT_FROM
        self.scratch, self.counts, self.fb = KF.workspace(n, dim) if self.threaded else (None, None, None)

    def _grow(self, needed: int) -> None:
        cap = int(needed * 1.25) + 64
        self.pi, self.pj = np.empty(cap, np.int64), np.empty(cap, np.int64)

    def minimise(self, x, r, inv_mass, box, max_steps, f_tol, on_steps, skin=_SKIN, u_tol=_U_TOL) -> tuple[int, float]:
        """One minimisation from rest in the periodic box of lengths ``box``; returns (status, mean overlap)."""
        lengths, periodic, origin = Box(box, periodic=True).kernel_form()
        v = np.zeros_like(x)
        state = np.array([_DT0, K.ALPHA0, 0.0, 10.0 * _DT0])
        done = 0
        while True:
            chunk = min(_CHUNK, max_steps - done)
            args = (x, v, state, r, inv_mass, lengths, periodic, origin, skin, chunk, u_tol, f_tol, self.pi, self.pj)
            if self.threaded:
                status, steps, _u, _nco, mean_ov, m = KF.fire_minimize(*args, self.scratch, self.counts, self.fb)
            else:
                status, steps, _u, _nco, mean_ov, m = K.fire_minimize(*args)
            done += steps
            on_steps(steps)
            if status == K.OUTSIDE:  # a periodic box has no outside: only a non-finite position gets here
                raise RuntimeError(f"packing: grain {-1 - m} reached a non-finite position during FIRE")
            if m < -1:
                self.scratch = KF.grow_scratch(x.shape[0], -2 - m)
                continue
            if m > self.pi.shape[0]:
                self._grow(m)
                continue
            if status != K.MAX_STEPS or done >= max_steps:
                return status, mean_ov

    def min_contact_ratio(self, x, r, box) -> float:
        """Smallest ``d_ij / (r_i + r_j)`` over the pairs within the skin, periodic box of lengths ``box``."""
        lengths, periodic, origin = Box(box, periodic=True).kernel_form()
        while True:
            m = K.build_pairs(x, r, _SKIN, lengths, periodic, origin, self.pi, self.pj)
            if m < 0:
                raise RuntimeError(f"packing: grain {-1 - m} has a non-finite position")
            if m <= self.pi.shape[0]:
                return float(K.contact_ratio_min(x, r, lengths, periodic, self.pi, self.pj, m))
            self._grow(m)


def _cell_order(x: np.ndarray, box: np.ndarray) -> np.ndarray:
    """Permutation sorting grains by cell of a ~2-radius grid, so neighbours sit close in memory."""
    nc = np.maximum(1, np.floor(box / (2.0 + _SKIN))).astype(np.int64)
    c = np.minimum((x / box * nc).astype(np.int64), nc - 1)
    return np.argsort(np.ravel_multi_index(tuple(c.T), tuple(nc)), kind="stable")


@dataclass
class _Grains:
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
        return float(self.box[0])

    def phi(self, scale: float | None = None) -> float:
        """Packing fraction at radii ``r * scale`` (default: the current ``s``)."""
        return _grain_volume(self.r * (self.s if scale is None else scale), self.dim) / self.edge**self.dim

    def grow(self, factor: float) -> None:
        """Scale the radii by ``factor``, refusing a pack whose largest grains would span half the box."""
        if 2.0 * (self.two_largest * self.s * factor + _SKIN) >= self.edge:
            n = self.r.size
            raise ValueError(
                f"n = {n} grains are too few: at jamming the largest grains would span half the box; use more grains"
            )
        self.s *= factor

    def resort(self) -> None:
        """Restore memory locality after the grains moved far (cell order)."""
        k = _cell_order(self.x, self.box)
        self.x, self.r, self.inv_mass, self.order = (
            np.ascontiguousarray(self.x[k]), self.r[k], self.inv_mass[k], self.order[k]
        )


def _place_grains(r: np.ndarray, dim: int, phi0: float, u: np.ndarray, rbar: float) -> _Grains:
    """Grains of radii ``r`` (mean 1) at ``u * edge`` (``u`` uniform in [0, 1)^dim) in the periodic cube
    that holds them at packing fraction ``phi0``."""
    n = r.size
    edge = (_grain_volume(r, dim) / phi0) ** (1.0 / dim)
    two_largest = float(np.sort(r)[-2:].sum()) if n > 1 else 2.0 * float(r[0])
    if edge <= 2.0 * (two_largest + _SKIN):
        raise ValueError(
            f"n = {n} grains are too few for a periodic {'cube' if dim == 3 else 'square'}: the box edge "
            f"({edge * rbar:.3g}) must exceed twice the two largest radii ({2 * two_largest * rbar:.3g}); "
            "use more grains"
        )
    box = np.full(dim, edge)
    x = u * edge
    # grains are kept in cell order for memory locality
    order = _cell_order(x, box)
    x, r = np.ascontiguousarray(x[order]), r[order]
    # inertia ~ number of contacts (~ r^2 for grains larger than the mean), for a stable FIRE step
    inv_mass = 1.0 / np.maximum(1.0, r**2)
    return _Grains(x, r, inv_mass, order, box, two_largest, dim)


class _Progress:
    """The progress bar: percent of the walk of the mean overlap from ~R down to ``overlap_tol``
    (log scale), with the FIRE steps, the stage and the packing fraction as postfix."""

    def __init__(self, enabled: bool, overlap_tol: float) -> None:
        self.bar = tqdm(total=100, desc="packing", unit="%", disable=not enabled, leave=False,
                        bar_format="{desc}: {percentage:3.0f}%|{bar}| [{elapsed}<{remaining}{postfix}]")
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


def _shrink_factor(previous: tuple[float, float] | None, s: float, mean_ov: float, overlap_tol: float) -> float:
    """Factor of the radius scale ``s`` for the next stage, from the jammed stage just done (``mean_ov``).

    Near jamming the mean overlap is linear in the radius scale, so the secant
    through the last two jammed stages (``previous = (s, mean overlap)``) gives
    the scale at which the mean overlap falls to ``_GOAL_RATIO`` of the current
    one (never below ``overlap_tol / 2``); the step is capped at
    ``2 _SHRINK`` of the mean overlap. Without a usable secant (the first
    jammed stage, or a slope <= 0): ``_SHRINK`` of the mean overlap. O(1).
    """
    plain = 1.0 - _SHRINK * mean_ov / 2.0
    if previous is None or previous[0] <= s:
        return plain
    slope = (previous[1] - mean_ov) / (previous[0] - s)  # d(mean overlap) / d(scale) on the jamming branch
    if slope <= 0.0:
        return plain
    goal = max(0.5 * overlap_tol, _GOAL_RATIO * mean_ov)
    return max(1.0 - (mean_ov - goal) / (slope * s), 1.0 - _SHRINK * mean_ov)


def _walk_to_jamming(g: _Grains, fire: _Minimiser, bar: _Progress, force_tol: float, overlap_tol: float,
                     max_steps: int) -> None:
    """Minimise, shrink by a fraction of the mean overlap, repeat until the mean overlap is below
    ``overlap_tol``; then remove every overlap by one uniform scaling of the radii (``g.s``)."""
    jammed_once = False
    last_ov = np.inf
    previous = None
    for stage in range(_MAX_STAGES):
        early = last_ov > _EARLY_OVERLAP
        tol = force_tol * (_EARLY_FTOL_FACTOR if early else 1.0)
        skin = _SKIN_EARLY if early and g.edge > 2.0 * (g.two_largest * g.s + _SKIN_EARLY) else _SKIN
        status, mean_ov = fire.minimise(g.x, g.r * g.s, g.inv_mass, g.box, max_steps, tol, bar.on_steps, skin)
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
        factor = _shrink_factor(previous, g.s, mean_ov, overlap_tol)
        previous = (g.s, mean_ov)
        g.s *= factor
    else:
        raise RuntimeError(f"packing did not converge in {_MAX_STAGES} stages (phi = {g.phi():.4f})")
    q = fire.min_contact_ratio(g.x, g.r * g.s, g.box)
    if q < 1.0:
        g.s *= q * (1.0 - 1e-12)


def _relax_at_fraction(g: _Grains, fire: _Minimiser, bar: _Progress, force_tol: float, max_steps: int) -> bool:
    """Relax grains placed at the target fraction to no overlap at all; False if they jam instead.

    The first minimisation is the default path's first stage (it tells a jam from
    a zero-energy state); the second starts from its end with radii inflated by
    ``1e-9`` and runs until no inflated overlap exceeds ``0.4e-9 r_min``, so the
    true radii keep a gap of at least ``1.6e-9 r_min`` and the box stays the one
    that gives the target exactly.
    """
    skin = _SKIN_EARLY if g.edge > 2.0 * (g.two_largest + _SKIN_EARLY) else _SKIN
    status, mean_ov = fire.minimise(g.x, g.r, g.inv_mass, g.box, max_steps, force_tol * _EARLY_FTOL_FACTOR,
                                    bar.on_steps, skin)
    g.resort()
    bar.stage(0, g.phi(), mean_ov)
    if status != K.RELAXED:
        return False
    residual = _POLISH_RESIDUAL * 2.0 * _POLISH_INFLATE * float(g.r.min())  # largest overlap left, inflated radii
    u_tol = 0.5 * residual**2 / g.r.size  # total energy below 0.5 residual^2: no single overlap above residual
    fire.minimise(g.x, g.r * (1.0 + _POLISH_INFLATE), g.inv_mass, g.box, max_steps, 0.0, bar.on_steps, _SKIN,
                  u_tol=u_tol)
    q = fire.min_contact_ratio(g.x, g.r, g.box)
    if q < 1.0:  # the polish ran out of steps: remove the last overlaps (the target is then missed by ~3 (1 - q))
        g.s *= q * (1.0 - 1e-12)
    return True


def _jam_then_expand(r: np.ndarray, u: np.ndarray, rbar: float, fire: _Minimiser, bar: _Progress, target: float,
                     asked: str, force_tol: float, overlap_tol: float, max_steps: int) -> _Grains:
    """Grains that jam at the target: the default jammed pack of the same grains and start, expanded to it.

    The grains are placed as the default path places them (fraction 0.80, the
    same uniform draws ``u``) and jammed, so the pack is the default one for this
    seed, expanded uniformly. Raises :class:`JammingLimitError` when that pack is
    denser than the target; its message starts with ``asked`` (the target as the
    caller gave it) and gives the jammed porosity, which a new call may ask for.
    """
    g = _place_grains(r, u.shape[1], _PHI0[u.shape[1]], u, rbar)
    _walk_to_jamming(g, fire, bar, force_tol, overlap_tol, max_steps)
    reached = g.phi()
    if target > reached:
        jammed = 1.0 - reached
        raise JammingLimitError(
            f"{asked} is below what this pack jams at ({jammed:.4f} for these {r.size} grains and seed, "
            "the porosity of the jammed pack made without a target, the densest the generator makes): ask for "
            f"a porosity of at least {math.ceil(jammed * 1e4) / 1e4:.4f}, or none for the jammed pack",
            1.0 - target, jammed,
        )
    g.s *= (target / reached) ** (1.0 / g.dim)
    return g


def generate_packing(
    n: int | None = None,
    *,
    distribution: Any = None,
    mean_radius: float = 1.0,
    std: float | None = None,
    sorting: float | None = None,
    radii: np.ndarray | None = None,
    dim: int = 3,
    seed: int | np.random.Generator | None = None,
    porosity: float | None = None,
    target_fraction: float | None = None,
    force_tol: float = 3e-2,
    overlap_tol: float = 1e-4,
    max_steps: int = 50_000,
    distribution_options: dict | None = None,
    progress: bool = False,
    method: str = "jam",
    friction: float | None = None,
) -> Packing:
    """Generate a dense random packing in a periodic cube (square in 2D): jammed, or at a given porosity.

    Parameters
    ----------
    n : int, optional
        Number of grains, >= 1 (needed unless ``radii`` is given).
    distribution : str or distribution object, optional
        ``"mono"``, ``"normal"``, ``"lognormal"``, ``"mixture"`` or ``"table"``
        (see :func:`poregas.packing.distributions.make_distribution`), or any
        object with ``sample(n, rng)``. Default: ``"mono"`` in 3D and a 50:50
        bidisperse mixture with radius ratio 1.4 in 2D (equal disks crystallise).
    mean_radius : float
        Mean grain radius of the distribution (finite, > 0).
    std, sorting : float, optional
        Standard deviation of the radius (>= 0), or the Trask sorting ``S0 >= 1``
        instead (normal and lognormal).
    radii : array_like, optional
        The grain radii themselves; overrides the distribution.
    dim : {2, 3}
        Disks (2) or spheres (3).
    seed : int >= 0 or numpy.random.Generator, optional
        Seed of the radii sample and the initial positions; the same seed gives
        the same pack bit for bit.
    porosity : float, optional
        Make a looser pack of exactly this porosity (0 < porosity < 1) instead
        of a jammed one; see Notes. A porosity below what these grains jam at
        raises :class:`JammingLimitError` (a ``ValueError``) giving the jammed
        porosity. Default: jam.
    target_fraction : float, optional
        The same target given as the packing fraction ``1 - porosity``; give one
        of the two.
    force_tol : float
        Each FIRE minimisation stops when the rms net force falls below
        ``force_tol`` times the mean overlap (half that while the mean overlap
        is above 0.01 mean radii: the rearrangement far above jamming sets the
        final density). Smaller: denser, slower (1e-2: packing fraction 0.0015
        higher at 2.4x the FIRE steps).
    overlap_tol : float
        The walk down the jamming branch stops when the mean overlap (in mean
        radii) is below this; the final relaxation then removes all overlaps.
    max_steps : int
        FIRE step budget of one minimisation.
    distribution_options : dict, optional
        Extra keywords of ``make_distribution`` (``radii``/``fractions`` of a
        mixture, ``radii``/``cdf``/``basis`` of a table).
    progress : bool
        Show a tqdm progress bar: percent of the walk of the mean overlap from
        ~R down to ``overlap_tol`` (log scale), with the FIRE steps so far; the
        first call in a fresh environment says that it is compiling the kernels.
    method : {"jam", "dem"}
        ``"jam"`` (default): frictionless jamming by FIRE, as described here.
        ``"dem"``: a mechanically stable frictional pack, compacted by DEM from a
        dilute random set of the same radii under a small isotropic stress and
        relaxed to rest (:func:`poregas.dem.compaction.dem_compaction`); looser
        the larger ``friction`` (equal spheres: porosity ~0.36 at mu = 0, ~0.41 at
        mu = 0.5). Not with ``porosity``/``target_fraction``.
    friction : float, optional
        Grain friction coefficient mu >= 0 of ``method="dem"`` (needed there, refused otherwise).

    Returns
    -------
    Packing
        Periodic pack (origin 0) of exactly the sampled radii, no overlap above
        round-off (``max_overlap`` ~ 1e-12).

    Raises
    ------
    TypeError, ValueError
        An argument of the wrong type or out of range (the message names it), or
        more grains than this machine's memory holds (see :func:`check_memory`).

    Notes
    -----
    **Packs at a porosity.** With ``porosity`` the grains are placed at random
    at exactly that packing fraction (the box size fixes it) and FIRE removes
    their overlaps: below jamming a state of zero overlap energy exists, and the
    minimisation runs until no overlap is left (radii inflated by 1e-9 during
    it, so touching grains keep gaps of ~1e-9 R). The box is never changed, so
    the porosity is the target to round-off (~1e-15), with no overlap. Such a pack is **not jammed**: it is
    not mechanically stable, grains need not touch, and the rearrangement stops
    as soon as overlaps vanish, so grains are left touching or nearly touching
    the neighbours they were pushed away from, fewer the looser the target
    (2,000 equal spheres at porosity 0.40: 4.3-4.4 pairs per grain within
    1e-6 R and 5.5 within 0.01 R, against 6.4 within 0.01 R jammed). Grain
    contacts, and the pendular rings that the drainage places at them, are then
    those of the network: Delaunay edges whose surface gap is at most
    ``contact_gap * R_avg`` (:func:`poregas.network.extract_network`, default
    0.01 R_avg), i.e. contacts and near-contacts. If the grains jam at the
    target instead (a target near the jammed fraction), the jammed pack that
    ``porosity=None`` gives for this seed is expanded uniformly to the target:
    its grains keep gaps of ``((phi_J / phi)^(1/d) - 1)(r_i + r_j)``. A target
    below that pack's porosity is refused with its porosity, after the cost of
    the jamming run. Physically stable
    loose packs need friction: ``method="dem"``.

    Memory: about 1 kB per grain (measured peak 1.06 kB for 10^4 equal
    spheres, 1.10 kB for 10^5; 0.80 kB at std/mean 0.5); requests larger than
    the machine holds are refused before anything is allocated
    (:func:`memory_estimate` adds a margin). Time: O(n) per FIRE step, about 6 stages of a few hundred
    to a thousand steps each (2,400-2,500 steps in all for 10^4-10^5 equal spheres); measured on a shared
    2-core machine, one thread (CPU seconds, ``benchmarks/bench_packing.py --scaling 10000 100000``):
    4.9 s for 10,000 equal spheres, 53 s for 100,000 (peak RSS 0.25 GB), 648 s for 1,000,000 (peak RSS
    0.60 GB, porosity 0.3562; CPU per grain grows as N^0.06 from 10^4), 7.9 s and 112 s for 10,000 and
    100,000 normal (std/mean 0.5; N^0.15). From 20,000 grains the FIRE kernels run on numba's threads
    (:mod:`poregas.packing._kernels_fire`), below that serially; the result does not depend on the number
    of threads. The algorithm and the measured speed-ups are described in the
    module docstring.

    Examples
    --------
    >>> pack = generate_packing(300, seed=1)
    >>> pack.n, pack.periodic, pack.max_overlap < 1e-3
    (300, True, True)
    >>> loose = generate_packing(300, seed=1, porosity=0.40)
    >>> round(loose.porosity, 12), loose.max_overlap
    (0.4, 0.0)
    """
    target = check_arguments(n, mean_radius, std, sorting, dim, seed, porosity, target_fraction, force_tol,
                              overlap_tol, max_steps, distribution_options, progress)
    check_method(method, friction, target)
    if method == "dem":
        from ..dem.compaction import START_FRACTION

        target = START_FRACTION[dim]  # the dilute random start, compacted by DEM below
    if n is not None:
        check_memory(int(n))
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    radii_out = _draw_radii(n, distribution, mean_radius, std, sorting, radii, dim, distribution_options, rng)
    if n is None:
        check_memory(radii_out.size)

    # internal units: mean radius 1; box fixed, radii scaled by g.s
    rbar = float(radii_out.mean())
    u = rng.random((radii_out.size, dim))  # the start: uniform positions, scaled to the box
    g = _place_grains(radii_out / rbar, dim, _PHI0[dim] if target is None else target, u, rbar)
    fire = _Minimiser(radii_out.size, dim)
    bar = _Progress(progress, overlap_tol)
    try:
        with compile_notice(bar.bar, enabled=bool(progress)):
            if target is None:
                _walk_to_jamming(g, fire, bar, force_tol, overlap_tol, int(max_steps))
            elif not _relax_at_fraction(g, fire, bar, force_tol, int(max_steps)):
                asked = f"porosity {porosity:g}" if porosity is not None else \
                    f"target_fraction {target_fraction:g}, i.e. porosity {1.0 - target:.4g},"
                g = _jam_then_expand(radii_out / rbar, u, rbar, fire, bar, target, asked, force_tol, overlap_tol,
                                     int(max_steps))
        bar.finish()
    finally:
        bar.close()
    # physical units: radii exactly as drawn, box and positions scaled to match
    scale = rbar / g.s
    centers = np.empty_like(g.x)
    centers[g.order] = g.x
    pack = Packing(centers * scale, radii_out, Box(g.box * scale, periodic=True))
    if method == "dem":
        from ..dem.compaction import dem_compaction

        pack = dem_compaction(pack, float(friction)).packing
    return pack
