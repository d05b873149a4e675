"""Dense random packings of spheres (3D) and disks (2D) in a periodic box: the one entry point.

:func:`generate_packing` checks its arguments, draws the radii and runs the jamming walk of
:mod:`poregas.packing.jamming` (the algorithm, what it reaches and its cost are described there),
or makes a pack at a prescribed porosity from the same parts, or a frictional DEM pack.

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
from typing import Any

import numpy as np

from ..progress import compile_notice
from . import _kernels as K
from .box import Box
from .checks import (
    as_aspect,
    as_radii,
    check_arguments,
    check_memory,
    check_method,
    memory_estimate,
)
from .distributions import make_distribution
from .jamming import (
    EARLY_FTOL_FACTOR,
    PHI0,
    SKIN,
    SKIN_EARLY,
    Grains,
    Minimiser,
    Progress,
    place_grains,
    walk_to_jamming,
)
from .packing import Packing

__all__ = ["JammingLimitError", "check_memory", "generate_packing", "memory_estimate"]

# The polish at a porosity target minimises with radii inflated by 1 + _POLISH_INFLATE until no overlap of the
# inflated grains exceeds _POLISH_RESIDUAL of the margin 2 _POLISH_INFLATE r_min: the true radii are then
# overlap-free, far above round-off (positions are resolved to ~1e-15 of the box, margins are ~1e-10).
_POLISH_INFLATE = 1e-9
_POLISH_RESIDUAL = 0.2
_BIDISPERSE_RATIO = 1.4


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


def _relax_at_fraction(g: Grains, fire: Minimiser, bar: Progress, force_tol: float, max_steps: int) -> bool:
    """Relax grains placed at the target fraction to no overlap at all; False if they jam instead.

    The first minimisation is the default path's first stage (it tells a jam from
    a zero-energy state); the second starts from its end with radii inflated by
    ``1e-9`` and runs until no inflated overlap exceeds ``0.4e-9 r_min``, so the
    true radii keep a gap of at least ``1.6e-9 r_min`` and the box stays the one
    that gives the target exactly.
    """
    skin = SKIN_EARLY if g.edge > 2.0 * (g.two_largest + SKIN_EARLY) else SKIN
    status, mean_ov = fire.minimise(g, 1.0, max_steps, force_tol * EARLY_FTOL_FACTOR, bar.on_steps, skin)
    g.resort()
    bar.stage(0, g.phi(), mean_ov)
    if status != K.RELAXED:
        return False
    residual = _POLISH_RESIDUAL * 2.0 * _POLISH_INFLATE * float(g.r.min())  # largest overlap left, inflated radii
    u_tol = 0.5 * residual**2 / g.r.size  # total energy below 0.5 residual^2: no single overlap above residual
    fire.minimise(g, 1.0 + _POLISH_INFLATE, max_steps, 0.0, bar.on_steps, SKIN, u_tol=u_tol)
    q = fire.min_contact_ratio(g.x, g.r, g.box)
    if q < 1.0:  # the polish ran out of steps: remove the last overlaps (the target is then missed by ~3 (1 - q))
        g.s *= q * (1.0 - 1e-12)
    return True


def _jam_then_expand(
    r: np.ndarray,
    u: np.ndarray,
    rbar: float,
    fire: Minimiser,
    bar: Progress,
    target: float,
    asked: str,
    force_tol: float,
    overlap_tol: float,
    max_steps: int,
    aspect: np.ndarray | None,
) -> Grains:
    """Grains that jam at the target: the default jammed pack of the same grains and start, expanded to it.

    The grains are placed as the default path places them (fraction 0.80, the
    same uniform draws ``u``) and jammed, so the pack is the default one for this
    seed, expanded uniformly. Raises :class:`JammingLimitError` when that pack is
    denser than the target; its message starts with ``asked`` (the target as the
    caller gave it) and gives the jammed porosity, which a new call may ask for.
    """
    g = place_grains(r, u.shape[1], PHI0[u.shape[1]], u, rbar, aspect)
    walk_to_jamming(g, fire, bar, force_tol, overlap_tol, max_steps)
    reached = g.phi()
    if target > reached:
        jammed = 1.0 - reached
        raise JammingLimitError(
            f"{asked} is below what this pack jams at ({jammed:.4f} for these {r.size} grains and seed, "
            "the porosity of the jammed pack made without a target, the densest the generator makes): ask for "
            f"a porosity of at least {math.ceil(jammed * 1e4) / 1e4:.4f}, or none for the jammed pack",
            1.0 - target,
            jammed,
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
    aspect: Any = None,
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
    """Generate a dense random packing in a periodic box, a cube (square in 2D) or of any ``aspect``: jammed,
    or at a given porosity.

    ``aspect=(1, 1, 4)`` makes a rectangular periodic box of those relative lengths (a tall sample: many
    grain layers along z for few grains) at the same packing fraction targets as a cube.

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
    aspect : sequence of ``dim`` floats, optional
        Relative lengths of the periodic box (x, y[, z]), each finite and > 0; the box
        keeps the volume the packing fraction sets. Default (and any equal lengths): a
        cube, the same pack bit for bit. Its shortest edge must exceed twice the sum of
        the two largest radii plus a skin (else refused: use more grains).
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
        Each FIRE minimisation stops when the rms net force (each grain's
        scaled by one over the square root of its inertia, ``max(1, r^2)`` in
        mean radii: per contact for large grains) falls below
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
    100,000 normal (std/mean 0.5; N^0.15; with the early-stage cap and the inertia-weighted jamming test
    of issue 16's session 8, 100,000 normal 51-54 s against 65-68 s for the code before, side by side,
    and 1,000,000 normal 615 s CPU on two threads at a load of 6-13, 0.76 GB, porosity 0.3260). From 20,000 grains the FIRE kernels run on numba's threads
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
    target = check_arguments(
        n,
        mean_radius,
        std,
        sorting,
        dim,
        seed,
        porosity,
        target_fraction,
        force_tol,
        overlap_tol,
        max_steps,
        distribution_options,
        progress,
    )
    check_method(method, friction, target)
    box_aspect = as_aspect(aspect, dim)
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
    g = place_grains(radii_out / rbar, dim, PHI0[dim] if target is None else target, u, rbar, box_aspect)
    fire = Minimiser(radii_out.size, dim)
    bar = Progress(progress, overlap_tol)
    try:
        with compile_notice(bar.bar, enabled=bool(progress)):
            if target is None:
                walk_to_jamming(g, fire, bar, force_tol, overlap_tol, int(max_steps))
            elif not _relax_at_fraction(g, fire, bar, force_tol, int(max_steps)):
                asked = (
                    f"porosity {porosity:g}"
                    if porosity is not None
                    else f"target_fraction {target_fraction:g}, i.e. porosity {1.0 - target:.4g},"
                )
                g = _jam_then_expand(
                    radii_out / rbar,
                    u,
                    rbar,
                    fire,
                    bar,
                    target,
                    asked,
                    force_tol,
                    overlap_tol,
                    int(max_steps),
                    box_aspect,
                )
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
