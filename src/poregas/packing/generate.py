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
3. The radii are shrunk by a fraction of the mean remaining overlap and FIRE
   minimises again; repeated, this walks the pack down its own jamming branch
   until the mean overlap is below ``overlap_tol`` (1e-4 mean radii): the pack is
   then within about 1e-4 of its jamming point.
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

What it reaches (default settings): packing fraction 0.6447 +- 0.0006 for
1,000 equal spheres (8 seeds), 0.6455 for 5,000 and for 100,000; 0.669 for a
lognormal pack with std/mean 0.3, 0.676 for a truncated normal with std/mean
0.5; no overlap left (``max_overlap`` = 0), and the equal-sphere packs are
isostatic, ~6.03 contacts per non-rattler with ~2 % rattlers, as jammed
frictionless spheres must be (z = 2d).

Speed (measured on this shared 2-core machine, under a load average of 4-8 from
other jobs, so wall times are inflated and noisy)
-----------------------------------------------------------------------
About half of a FIRE minimisation is spent rebuilding the Verlet list (0.85 us
per grain per build against 0.06 us per force sweep); far above jamming the grains
move far and the list is rebuilt every other step. Changes, each measured on
runs of ``generate_packing(20_000, seed=1)`` (``benchmarks/bench_packing.py --only N``):

* threaded Verlet-list build (``_kernels.build_pairs_parallel``: same pairs in
  the same order as the serial build, so packs are bit-identical for any thread
  count): build of 100,000 grains 73-92 ms wall with 2 threads against 106-116 ms
  serial;
* shrink factor 0.8 of the mean overlap per stage instead of 0.5: 6,540 FIRE
  steps instead of 8,563 (20,000 equal spheres, fraction 0.6454 vs 0.6455) and
  8,018 instead of 10,962 (10,000 lognormal std/mean 0.3, 0.6685 vs 0.6687);
  0.95 gives 6,381 steps but risks overshooting jamming for wide distributions;
* Verlet skin 0.6 instead of 0.3 while the mean overlap is above 0.01:
  21.7 s CPU instead of 24.7 s (20,000, shrink 0.5); skin 1.0 gave no gain;
* starting fraction 0.70 instead of 0.80: 2 % fewer steps but a looser pack
  (0.6435), not adopted.

With all of it, 20,000 equal spheres: 6,928 steps, 40.9 s wall / 23.1 s CPU
(before: 8,563 steps, 55 s wall / 21 s CPU single-threaded), fraction 0.6455;
100,000 equal spheres (``benchmarks/bench_packing.py --only 100000``): 125.6 s
wall, 137.6 s CPU (2 threads, CPU includes thread spin-wait), peak RSS 0.32 GB,
fraction 0.6454 (before: 317 s wall / 132 s CPU under load). The list build
stays the bottleneck, most of all in the first stage, where the largest
displacement among more grains crosses the skin sooner (measured 0.25 us per
grain-step at 20,000 against 0.6 at 100,000 in that stage, under load).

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

from typing import Any

import numpy as np
from tqdm.auto import tqdm

from . import _kernels as K
from .box import Box
from .distributions import make_distribution
from .packing import Packing

__all__ = ["generate_packing"]

_PHI0 = {3: 0.80, 2: 0.92}  # starting packing fraction, well above jamming
_SKIN = 0.3  # Verlet skin, in mean radii (0.1-0.5 all cost about the same near jamming)
_SKIN_EARLY = 0.6  # Verlet skin of the stages far above jamming, where grains move far between steps
_DT0 = 0.05  # initial FIRE step (unit mass, unit stiffness, lengths in mean radii)
_U_TOL = 1e-14  # energy per grain below which a minimisation counts as overlap-free
_MAX_STAGES = 400
_CHUNK = 1000  # FIRE steps per kernel call (progress-bar granularity)
_EARLY_FTOL_FACTOR = 0.5  # force_tol factor of the stages far above jamming
_EARLY_OVERLAP = 1e-2  # mean overlap (mean radii) above which a stage counts as far above jamming
_SHRINK = 0.8  # fraction of the mean overlap removed per stage (0.5: 24 % more FIRE steps, same density)
_BIDISPERSE_RATIO = 1.4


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
        r = np.asarray(radii, dtype=float).reshape(-1)
        if n is not None and int(n) != r.size:
            raise ValueError(f"n = {n} but {r.size} radii were given; give one or make them agree")
        if r.size < 1:
            raise ValueError("radii: need at least one radius")
        if not np.all(np.isfinite(r)) or np.any(r <= 0):
            bad = int(np.flatnonzero(~np.isfinite(r) | (r <= 0))[0])
            raise ValueError(f"radii must be finite and > 0 (radii[{bad}] = {r[bad]})")
        return r
    if n is None:
        raise ValueError("give n (the number of grains) or radii")
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
        raise ValueError(f"n must be an integer, got {n!r}")
    if n < 1:
        raise ValueError(f"n must be >= 1, got {n}")
    if not np.isfinite(mean_radius) or mean_radius <= 0:
        raise ValueError(f"mean_radius must be > 0, got {mean_radius}")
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
    """Runs FIRE minimisations in chunks of ``_CHUNK`` steps (for the progress bar),
    growing the pair-list arrays on demand."""

    def __init__(self, n: int, dim: int) -> None:
        self.pi, self.pj = K.new_pair_arrays(n, dim)

    def _grow(self, needed: int) -> None:
        cap = int(needed * 1.25) + 64
        self.pi, self.pj = np.empty(cap, np.int64), np.empty(cap, np.int64)

    def minimise(self, x, r, inv_mass, box, max_steps, f_tol, on_steps, skin=_SKIN) -> tuple[int, float]:
        """One minimisation from rest; returns (status, mean overlap)."""
        v = np.zeros_like(x)
        state = np.array([_DT0, K.ALPHA0, 0.0, 10.0 * _DT0])
        done = 0
        while True:
            chunk = min(_CHUNK, max_steps - done)
            status, steps, _u, _nco, mean_ov, m = K.fire_minimize(
                x, v, state, r, inv_mass, box, skin, chunk, _U_TOL, f_tol, self.pi, self.pj
            )
            done += steps
            on_steps(steps)
            if m > self.pi.shape[0]:
                self._grow(m)
                continue
            if status != K.MAX_STEPS or done >= max_steps:
                return status, mean_ov

    def min_contact_ratio(self, x, r, box) -> float:
        while True:
            m = K.build_pairs(x, r, _SKIN, box, self.pi, self.pj)
            if m <= self.pi.shape[0]:
                return float(K.contact_ratio_min(x, r, box, self.pi, self.pj, m))
            self._grow(m)


def _cell_order(x: np.ndarray, box: np.ndarray) -> np.ndarray:
    """Permutation sorting grains by cell of a ~2-radius grid, so neighbours sit close in memory."""
    nc = np.maximum(1, np.floor(box / (2.0 + _SKIN))).astype(np.int64)
    c = np.minimum((x / box * nc).astype(np.int64), nc - 1)
    return np.argsort(np.ravel_multi_index(tuple(c.T), tuple(nc)), kind="stable")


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
    target_fraction: float | None = None,
    force_tol: float = 1e-2,
    overlap_tol: float = 1e-4,
    max_steps: int = 50_000,
    distribution_options: dict | None = None,
    progress: bool = False,
) -> Packing:
    """Generate a dense random packing in a periodic cube (square in 2D).

    Parameters
    ----------
    n : int, optional
        Number of grains (needed unless ``radii`` is given).
    distribution : str or distribution object, optional
        ``"mono"``, ``"normal"``, ``"lognormal"``, ``"mixture"`` or ``"table"``
        (see :func:`poregas.packing.distributions.make_distribution`), or any
        object with ``sample(n, rng)``. Default: ``"mono"`` in 3D and a 50:50
        bidisperse mixture with radius ratio 1.4 in 2D (equal disks crystallise).
    mean_radius : float
        Mean grain radius of the distribution.
    std, sorting : float, optional
        Standard deviation of the radius, or the Trask sorting ``S0`` instead
        (normal and lognormal).
    radii : array_like, optional
        The grain radii themselves; overrides the distribution.
    dim : {2, 3}
        Disks (2) or spheres (3).
    seed : int or numpy.random.Generator, optional
        Seed of the radii sample and the initial positions; the same seed gives
        the same pack bit for bit.
    target_fraction : float, optional
        Ask for a looser pack at exactly this packing fraction: the grains are
        placed at random at that fraction and relaxed (the result is within a
        relative 1e-6 of it, below); if they jam before it is reached, they are
        jammed as usual and the jammed pack is expanded uniformly to it. A value above the
        jamming fraction reached raises ``ValueError``. Default: jam.
    force_tol : float
        Each FIRE minimisation stops when the rms net force falls below
        ``force_tol`` times the mean overlap (half that while the mean overlap
        is above 0.01 mean radii: the rearrangement far above jamming sets the
        final density). Smaller: denser, slower.
    overlap_tol : float
        The walk down the jamming branch stops when the mean overlap (in mean
        radii) is below this; the final relaxation then removes all overlaps.
    max_steps : int
        FIRE step budget of one minimisation.
    distribution_options : dict, optional
        Extra keywords of ``make_distribution`` (``radii``/``fractions`` of a
        mixture, ``radii``/``cdf``/``basis`` of a table).
    progress : bool
        Show a tqdm progress bar.

    Returns
    -------
    Packing
        Periodic pack (origin 0) of exactly the sampled radii, no overlap above
        round-off (``max_overlap`` ~ 1e-12).

    Notes
    -----
    Memory: about 0.4 kB per grain (positions, velocities, forces, cell and
    Verlet lists; 34 MB above the interpreter for 100,000 spheres). Time: O(n)
    per FIRE step, about 20 stages of a few hundred steps each; measured on a
    shared 2-core machine (CPU seconds): 4.2 s for 5,000 equal spheres, 6.3 s
    for 5,000 lognormal (std/mean 0.3), 12 s for 7,000 normal (std/mean 0.5),
    126 s wall / 138 s CPU for 100,000 equal spheres on 2 threads
    (``benchmarks/bench_packing.py --only 100000``). The Verlet-list build
    uses all numba threads; the result does not depend on their number. The
    algorithm and the measured speed-ups are described in the module docstring.

    Examples
    --------
    >>> pack = generate_packing(300, seed=1)
    >>> pack.n, pack.periodic, pack.max_overlap < 1e-3
    (300, True, True)
    """
    if dim not in (2, 3):
        raise ValueError(f"dim must be 2 or 3, got {dim!r}")
    for name, val in (("force_tol", force_tol), ("overlap_tol", overlap_tol)):
        if not np.isfinite(val) or val <= 0:
            raise ValueError(f"{name} must be > 0, got {val}")
    if isinstance(max_steps, bool) or not isinstance(max_steps, (int, np.integer)) or max_steps < 1:
        raise ValueError(f"max_steps must be a positive integer, got {max_steps!r}")
    if target_fraction is not None:
        if not np.isfinite(target_fraction) or not 0 < target_fraction < 1:
            raise ValueError(f"target_fraction must be in (0, 1), got {target_fraction}")
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    radii_out = _draw_radii(n, distribution, mean_radius, std, sorting, radii, dim, distribution_options, rng)
    n = radii_out.size

    # internal units: mean radius 1; box fixed, radii scaled by s
    rbar = float(radii_out.mean())
    r = radii_out / rbar
    phi0 = _PHI0[dim] if target_fraction is None else float(target_fraction)
    edge = (_grain_volume(r, dim) / phi0) ** (1.0 / dim)
    two_largest = float(np.sort(r)[-2:].sum()) if n > 1 else 2.0 * float(r[0])
    if edge <= 2.0 * (two_largest + _SKIN):
        raise ValueError(
            f"n = {n} grains are too few for a periodic {'cube' if dim == 3 else 'square'}: the box edge "
            f"({edge * rbar:.3g}) must exceed twice the two largest radii ({2 * two_largest * rbar:.3g}); "
            "use more grains"
        )
    box = np.full(dim, edge)
    x = rng.random((n, dim)) * edge
    # grains are kept in cell order for memory locality; order[k] is the caller's index of grain k
    order = _cell_order(x, box)
    x, r = np.ascontiguousarray(x[order]), r[order]
    # inertia ~ number of contacts (~ r^2 for grains larger than the mean), for a stable FIRE step
    inv_mass = 1.0 / np.maximum(1.0, r**2)
    fire = _Minimiser(n, dim)
    s = 1.0

    def phi(scale: float) -> float:
        return _grain_volume(r * scale, dim) / edge**dim

    def grow(factor: float) -> float:
        if 2.0 * (two_largest * s * factor + _SKIN) >= edge:
            raise ValueError(
                f"n = {n} grains are too few: at jamming the largest grains would span half the box; use more grains"
            )
        return s * factor

    bar = tqdm(total=None, desc="packing", unit=" FIRE steps", disable=not progress, leave=False)
    try:
        jammed_once = False
        relaxed_at_target = False
        last_ov = np.inf
        for _stage in range(_MAX_STAGES):
            early = last_ov > _EARLY_OVERLAP
            tol = force_tol * (_EARLY_FTOL_FACTOR if early else 1.0)
            skin = _SKIN_EARLY if early and edge > 2.0 * (two_largest * s + _SKIN_EARLY) else _SKIN
            bar.set_postfix(stage=_stage, phi=f"{phi(s):.4f}", overlap=f"{last_ov:.1e}")
            status, mean_ov = fire.minimise(x, r * s, inv_mass, box, int(max_steps), tol, bar.update, skin)
            last_ov = mean_ov
            if _stage == 0:  # the grains moved far in the first relaxation: restore memory locality
                resort = _cell_order(x, box)
                x, r, inv_mass, order = np.ascontiguousarray(x[resort]), r[resort], inv_mass[resort], order[resort]
            if target_fraction is not None and _stage == 0:
                if status == K.RELAXED:
                    relaxed_at_target = True
                    break  # force-free at the target; residual overlaps go in the final scaling
                # jammed below the target: compress well above jamming and walk down from there
                s = grow(max(1.0, (_PHI0[dim] / phi(s)) ** (1.0 / dim)))
                continue
            if status == K.RELAXED:
                if jammed_once:
                    break  # walked just past the jamming point: overlap-free and near-jammed
                s = grow(1.02)  # started below jamming (very wide distributions): grow
                continue
            jammed_once = True
            if mean_ov < overlap_tol:
                break
            s *= 1.0 - _SHRINK * mean_ov / 2.0
        else:
            raise RuntimeError(f"packing did not converge in {_MAX_STAGES} stages (phi = {phi(s):.4f})")
    finally:
        bar.close()

    # final relaxation: remove every overlap by one uniform scaling of the radii
    q = fire.min_contact_ratio(x, r * s, box)
    if q < 1.0:
        s *= q * (1.0 - 1e-12)
    if target_fraction is not None and not relaxed_at_target:
        reached = phi(s)
        if target_fraction > reached * (1.0 + 1e-6):
            raise ValueError(
                f"target_fraction = {target_fraction} is above the jamming fraction reached ({reached:.4f}) "
                "for this size distribution"
            )
        if target_fraction < reached:
            s *= (target_fraction / reached) ** (1.0 / dim)
    # physical units: radii exactly as drawn, box and positions scaled to match
    scale = rbar / s
    centers = np.empty_like(x)
    centers[order] = x
    return Packing(centers * scale, radii_out, Box(box * scale, periodic=True))
