"""Test and study geometries for the level-set PQS model: grain level set ψ on a grid.

Each builder returns a :class:`Geometry`: the grain level set ``psi`` (ψ > 0 in
grain space, ψ < 0 in pore space, a signed distance in the pore), the
:class:`~poregas.levelset.Grid` it lives on, the faces where the non-wetting
phase enters and the wetting phase leaves, the length ``length_scale`` that
makes curvature dimensionless (``C = kappa * length_scale``, the grain radius),
and, where one exists, the exact entry curvature.

Closed sides are modelled as grain space ("extending grain space"): walls are
part of ψ, so they are perfectly wetting like the grains, and the domain faces
other than inlet and outlet touch only grain. Unions of grain pieces are taken
with ``max`` of their level sets, which keeps ψ the exact signed distance in the
pore space wherever the nearest grain piece is unique.

Exact entry curvatures (zero contact angle):

- two disks of radius R with a surface gap g (2D): the meniscus passes the gap
  when its radius falls to the inscribed radius g/2, so ``kappa = 2/g``;
- a slit of width w entered from a wider channel (2D): ``kappa = 2/w``;
- a cylindrical tube of radius R entered from a wider tube (3D): a
  hemispherical meniscus, ``kappa = 2/R``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..packing.box import Box
from ..network.geometry import critical_curvature
from ..packing.packing import Packing
from .grid import Grid
from .memory import check_grid_memory
from .solid import grain_levelset, image_levelset

__all__ = [
    "Geometry",
    "cell_centres",
    "finney75",
    "fracture2d",
    "gap2d",
    "grid_for_bounds",
    "image_geometry",
    "packing_geometry",
    "packing_subbox",
    "polygon_signed_distance",
    "slit2d",
    "throat3",
    "tube3d",
]


@dataclass
class Geometry:
    """A pore geometry ready for :func:`~poregas.levelset.run_pqs`.

    Attributes
    ----------
    name : str
        Builder name (``"gap2d"``, ...).
    psi : ndarray, shape ``grid.shape``
        Grain level set, > 0 in grains (and walls), < 0 in pore space.
    grid : Grid
    length_scale : float
        Grain radius R used for the dimensionless curvature ``C = kappa * R``.
    inlet : str
        Face where the non-wetting phase enters (``"x-"``, ...).
    outlet : str or None
        Face where the wetting phase leaves; None with ``open_faces``.
    open_faces : bool
        All faces open to flow (the paper's Fig. 14 case).
    packing : Packing or None
        The grains, when the geometry is a packing.
    exact_entry_curvature : float or None
        Exact (analytic) entry curvature kappa where one exists.
    params : dict
        The builder's parameters, for ``summary.json``.
    """

    name: str
    psi: np.ndarray
    grid: Grid
    length_scale: float = 1.0
    inlet: str = "x-"
    outlet: str | None = "x+"
    open_faces: bool = False
    packing: Packing | None = None
    exact_entry_curvature: float | None = None
    params: dict = field(default_factory=dict)

    @property
    def dim(self) -> int:
        """2 or 3."""
        return self.psi.ndim

    @property
    def porosity(self) -> float:
        """Fraction of grid cells in pore space (ψ < 0)."""
        return float(np.mean(self.psi < 0))

    def pqs_kwargs(self) -> dict:
        """Boundary keywords for :func:`~poregas.levelset.run_pqs`."""
        if self.open_faces:
            return {"inlet": self.inlet, "outlet": None, "open_faces": True}
        return {"inlet": self.inlet, "outlet": self.outlet}


# -- grids -----------------------------------------------------------------
def grid_for_bounds(lo, hi, dx: float) -> Grid:
    """The cell-centred grid of spacing ``dx`` covering the box ``[lo, hi]``.

    The number of cells per axis is ``round((hi - lo) / dx)`` (at least 1) and
    the grid is centred on the box, so it covers it to within dx/2 per side.

    Raises
    ------
    GridTooLarge
        If a PQS run on that grid would not fit in the machine's memory
        (:func:`~poregas.levelset.memory.check_grid_memory`), before anything is allocated.
    """
    lo = np.asarray(lo, float)
    hi = np.asarray(hi, float)
    if not np.isfinite(dx) or dx <= 0:
        raise ValueError(f"dx must be a finite number > 0, got {dx}")
    if np.any(hi <= lo):
        raise ValueError(f"empty box: lo = {lo.tolist()}, hi = {hi.tolist()}")
    shape = np.maximum(np.round((hi - lo) / dx), 1.0)
    check_grid_memory(shape)
    shape = shape.astype(int)
    origin = 0.5 * (lo + hi) - 0.5 * shape * dx
    return Grid(shape=tuple(int(n) for n in shape), dx=float(dx), origin=tuple(float(o) for o in origin))


def cell_centres(grid: Grid) -> list[np.ndarray]:
    """1-D coordinate arrays of the cell centres along each axis of ``grid``."""
    origin = np.asarray(grid.origin, float)
    return [origin[a] + (np.arange(n) + 0.5) * grid.dx for a, n in enumerate(grid.shape)]


def _mesh(grid: Grid) -> list[np.ndarray]:
    return np.meshgrid(*cell_centres(grid), indexing="ij", sparse=True)


def _check_positive(name: str, value: float, allow_zero: bool = False) -> float:
    value = float(value)
    if not np.isfinite(value) or value < 0 or (value == 0 and not allow_zero):
        raise ValueError(f"{name} must be a finite number {'>=' if allow_zero else '>'} 0, got {value}")
    return value


def _resolution(name: str, feature: float, dx: float, cells: float = 4.0) -> None:
    if feature / dx < cells:
        raise ValueError(f"dx = {dx} resolves the {name} ({feature}) with fewer than {cells:g} cells; use dx <= {feature / cells:.4g}")


# -- signed distances of simple shapes -----------------------------------------
def _box_outside_distance(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Signed distance to the quadrant {u < 0, v < 0}: > 0 outside it, < 0 inside."""
    return np.where((u < 0) & (v < 0), np.maximum(u, v), np.hypot(np.maximum(u, 0), np.maximum(v, 0)))


def _quadrant_depth(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Signed distance to the quadrant {u > 0, v > 0}: > 0 inside it, < 0 outside."""
    return -_box_outside_distance(-u, -v)


def polygon_signed_distance(points: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    """Signed distance of 2-D points to a convex polygon, > 0 outside.

    Parameters
    ----------
    points : ndarray, shape (..., 2)
    vertices : ndarray, shape (m, 2)
        Polygon corners in order (either orientation), m >= 3, convex.

    Returns
    -------
    ndarray, shape (...)
        Exact Euclidean signed distance (negative inside).

    Examples
    --------
    >>> sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    >>> polygon_signed_distance(np.array([[0.5, 0.5], [2.0, 0.5], [2.0, 2.0]]), sq).round(4).tolist()
    [-0.5, 1.0, 1.4142]
    """
    p = np.asarray(points, float)
    v = np.asarray(vertices, float)
    if v.ndim != 2 or v.shape[1] != 2 or v.shape[0] < 3:
        raise ValueError(f"polygon_signed_distance: vertices must have shape (m >= 3, 2), got {v.shape}")
    area2 = np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1])
    if area2 < 0:
        v = v[::-1]
    seg = np.inf
    line = -np.inf
    for k in range(v.shape[0]):
        a, b = v[k], v[(k + 1) % v.shape[0]]
        e = b - a
        length = np.hypot(*e)
        rel = p - a
        # outward normal of a counter-clockwise polygon
        line = np.maximum(line, (rel[..., 0] * e[1] - rel[..., 1] * e[0]) / length)
        t = np.clip((rel[..., 0] * e[0] + rel[..., 1] * e[1]) / length**2, 0.0, 1.0)
        seg = np.minimum(seg, np.hypot(rel[..., 0] - t * e[0], rel[..., 1] - t * e[1]))
    return np.where(line > 0, seg, line)


# -- 2D and 3D exact-solution geometries -------------------------------------------
def gap2d(gap: float = 0.5, radius: float = 1.0, *, dx: float | None = None, margin: float | None = None) -> Geometry:
    """Two disks of radius R with a surface gap g between them (2D).

    The disks sit at ``(0, ±(R + g/2))``; grain-space walls along ``|y| = R + g/2``
    close the channel outside the disks, so the non-wetting phase coming from
    ``x-`` must pass the gap to reach ``x+``. Exact entry curvature ``kappa = 2/g``.

    Parameters
    ----------
    gap : float
        Surface separation g of the two disks, > 0.
    radius : float
        Disk radius R (the length scale of ``C = kappa R``).
    dx : float, optional
        Grid spacing; default ``g / 20``.
    margin : float, optional
        Length of the channel before and after the disks; default R/2.

    Examples
    --------
    >>> g = gap2d(0.5)
    >>> g.exact_entry_curvature, g.grid.dx
    (4.0, 0.025)
    """
    g = _check_positive("gap", gap)
    r = _check_positive("radius", radius)
    dx = g / 20 if dx is None else _check_positive("dx", dx)
    _resolution("gap", g, dx)
    m = 0.5 * r if margin is None else _check_positive("margin", margin)
    h = r + g / 2
    grid = grid_for_bounds((-r - m, -h - 2 * dx), (r + m, h + 2 * dx), dx)
    pack = Packing.finite(np.array([[0.0, h], [0.0, -h]]), np.array([r, r]))
    _, y = _mesh(grid)
    psi = np.maximum(grain_levelset(pack, grid), np.abs(y) - h)
    return Geometry("gap2d", psi, grid, r, packing=pack, exact_entry_curvature=2.0 / g,
                    params={"gap": g, "radius": r, "dx": dx})


def slit2d(width: float = 0.5, radius: float = 1.0, *, dx: float | None = None, length: float | None = None) -> Geometry:
    """A 2D slit of width w entered from a channel of width 2.5 w (2D).

    The wide channel spans ``x`` in ``[0, length/2)``, the slit
    ``[length/2, length]``; walls are grain space. Exact entry curvature
    ``kappa = 2/w``.

    Parameters
    ----------
    width : float
        Slit aperture w, > 0.
    radius : float
        Length scale of ``C = kappa R`` (no grains here; default 1).
    dx : float, optional
        Default ``w / 20``.
    length : float, optional
        Total length; default ``6 w``.
    """
    w = _check_positive("width", width)
    r = _check_positive("radius", radius)
    dx = w / 20 if dx is None else _check_positive("dx", dx)
    _resolution("slit width", w, dx)
    L = 6 * w if length is None else _check_positive("length", length)
    wide = 2.5 * w
    grid = grid_for_bounds((0.0, -wide / 2 - 3 * dx), (L, wide / 2 + 3 * dx), dx)
    x, y = _mesh(grid)
    # grain = outer walls {|y| > 2.5w/2}  U  slit walls {x > L/2, |y| > w/2}
    psi = np.maximum(np.abs(y) - wide / 2, _quadrant_depth(x - L / 2, np.abs(y) - w / 2))
    return Geometry("slit2d", psi, grid, r, exact_entry_curvature=2.0 / w,
                    params={"width": w, "radius": r, "dx": dx, "length": L})


def tube3d(radius: float = 1.0, *, dx: float | None = None, length: float | None = None) -> Geometry:
    """A cylindrical tube of radius R along x, entered from a tube of radius 1.8 R (3D).

    Exact entry curvature ``kappa = 2/R`` (hemispherical meniscus), ``C = 2``.

    Parameters
    ----------
    radius : float
        Tube radius R, > 0 (also the length scale).
    dx : float, optional
        Default ``R / 10``.
    length : float, optional
        Total length (wide part is the first half); default ``4 R``.
    """
    r = _check_positive("radius", radius)
    dx = r / 10 if dx is None else _check_positive("dx", dx)
    _resolution("tube radius", r, dx)
    L = 4 * r if length is None else _check_positive("length", length)
    wide = 1.8 * r
    a = wide + 2 * dx
    grid = grid_for_bounds((0.0, -a, -a), (L, a, a), dx)
    x, y, z = _mesh(grid)
    rho = np.sqrt(y**2 + z**2)
    psi = np.maximum(rho - wide, _quadrant_depth(x - L / 2, rho - r))
    return Geometry("tube3d", psi, grid, r, exact_entry_curvature=2.0 / r,
                    params={"radius": r, "dx": dx, "length": L})


# -- the throat of three spheres ------------------------------------------------
def throat3(gap: float = 0.0, radius: float = 1.0, *, dx: float | None = None, half_length: float | None = None) -> Geometry:
    """Three equal spheres with a gap G between each pair: one pore throat (3D).

    The sphere centres form an equilateral triangle of side ``2R + G`` in the plane
    ``x = 0``. Grain space is extended outside the triangular prism over that
    triangle (walls through the three centres, normal to the plane), so the
    throat is the only opening between the pore on the ``x-`` side and the pore
    on the ``x+`` side; the non-wetting phase enters at ``x-``.

    The inscribed circle of the throat has radius ``(2R + G)/sqrt(3) - R``; for
    touching spheres (G = 0) that is ``R (2/sqrt(3) - 1)`` and
    ``2R/r = 12.93``, Eq. 1 gives C = 11.33, Mayer-Stowe-Princen 11.32.

    Parameters
    ----------
    gap : float
        Surface gap G between each pair of spheres, >= 0 (0: touching).
    radius : float
        Sphere radius R.
    dx : float, optional
        Default ``r_inscribed / 6``.
    half_length : float, optional
        Extent of the pores either side of the throat plane; default 0.8 R.
    """
    G = _check_positive("gap", gap, allow_zero=True)
    R = _check_positive("radius", radius)
    d = (2 * R + G) / np.sqrt(3.0)  # centre distance from the axis
    r_in = d - R
    dx = r_in / 6 if dx is None else _check_positive("dx", dx)
    _resolution("throat inscribed radius", r_in, dx, cells=2.0)
    hl = 0.8 * R if half_length is None else _check_positive("half_length", half_length)
    ang = np.pi / 2 + 2 * np.pi * np.arange(3) / 3
    tri = d * np.column_stack([np.cos(ang), np.sin(ang)])
    centers = np.column_stack([np.zeros(3), tri])
    pack = Packing.finite(centers, np.full(3, R))
    pad = 2 * dx
    lo = (-hl, tri[:, 0].min() - pad, tri[:, 1].min() - pad)
    hi = (hl, tri[:, 0].max() + pad, tri[:, 1].max() + pad)
    grid = grid_for_bounds(lo, hi, dx)
    _, y, z = _mesh(grid)
    yy, zz = np.broadcast_arrays(y, z)
    wall = polygon_signed_distance(np.stack([yy[0], zz[0]], axis=-1), tri)[None, :, :]
    psi = np.maximum(grain_levelset(pack, grid), wall)
    r_avg = R
    return Geometry(
        "throat3", psi, grid, r_avg, packing=pack,
        params={
            "gap": G, "radius": R, "dx": dx, "half_length": hl, "r_inscribed": r_in,
            "c_inscribed": 2 * R / r_in, "c_eq1": float(critical_curvature(r_in, R)),
        },
    )


# -- the 2D model fracture of Fig. 11 ---------------------------------------------
def fracture2d(
    gaps: tuple[float, ...] = (0.6, 0.45, 0.3),
    radius: float = 1.0,
    *,
    pore_length: float | tuple[float, ...] = (0.9, 0.6, 0.4),
    closing_gap: float | None = 0.15,
    dx: float | None = None,
) -> Geometry:
    """The 2D model fracture of the paper's Fig. 11: pores and throats in a row.

    Disk pairs (A, B), (C, D), (E, F), ... of radius R face each other across the
    fracture axis ``y = 0``; pair k leaves a throat of aperture ``gaps[k]``
    (entered at ``kappa = 2/gaps[k]``) and consecutive pairs, ``pore_length``
    apart surface to surface, bound a pore. Grain-space walls along
    ``|y| = R + max(gaps)/2`` close the fracture outside the disks.

    The default apertures shrink downstream, so drainage shows one Haines jump
    per throat (at C = 3.33, 4.44, 6.67). A last pair with the narrow
    ``closing_gap`` (entered only at ``2/closing_gap``, C = 13.3) keeps the
    wetting phase connected to the outlet through its throat, so imbibition
    withdraws the non-wetting phase pore by pore from the right, each pore when
    its menisci meet on a disk (Melrose); the pores shrink downstream so that
    happens at distinct curvatures.

    Parameters
    ----------
    gaps : tuple of float
        Throat apertures in flow order, each in (0, 2R).
    radius : float
        Disk radius R.
    pore_length : float or tuple of float
        Surface-to-surface distance of consecutive pairs along x (one value, or
        one per pore: ``len(gaps) - 1`` values, plus one for the closing pair).
    closing_gap : float or None
        Aperture of the closing pair; None for no closing pair (the non-wetting
        phase then reaches the outlet after the last Haines jump).
    dx : float, optional
        Default ``min(gaps) / 12``.
    """
    R = _check_positive("radius", radius)
    gaps = tuple(_check_positive("gaps", g) for g in gaps)
    if not gaps:
        raise ValueError("gaps: need at least one throat")
    all_gaps = gaps + ((_check_positive("closing_gap", closing_gap),) if closing_gap is not None else ())
    if max(all_gaps) - min(all_gaps) >= 2 * R:
        raise ValueError("gaps: apertures must differ by less than 2R so that the walls meet every disk")
    pl = np.atleast_1d(np.asarray(pore_length, float))
    npores = len(all_gaps) - 1
    if pl.size == 1 or npores == 0:
        lengths = np.full(npores, pl[0])
    elif pl.size >= npores:
        lengths = pl[:npores]
    else:
        raise ValueError(f"pore_length: need one value or {npores} (one per pore), got {pl.size}")
    lengths = np.array([_check_positive("pore_length", v) for v in lengths])
    dx = min(gaps) / 12 if dx is None else _check_positive("dx", dx)
    _resolution("narrowest throat", min(gaps), dx)
    if closing_gap is not None:
        _resolution("closing gap", closing_gap, dx, cells=2.0)
    xs = np.concatenate([[0.0], np.cumsum(2 * R + lengths)])
    hs = R + np.asarray(all_gaps) / 2
    centers = np.column_stack([np.repeat(xs, 2), np.ravel(np.column_stack([hs, -hs]))])
    pack = Packing.finite(centers, np.full(len(centers), R))
    H = hs.max()
    m = R / 2
    grid = grid_for_bounds((-R - m, -H - 2 * dx), (xs[-1] + R + m, H + 2 * dx), dx)
    _, y = _mesh(grid)
    psi = np.maximum(grain_levelset(pack, grid), np.abs(y) - H)
    labels = [f"({chr(65 + 2 * k)},{chr(66 + 2 * k)})" for k in range(len(all_gaps))]
    decreasing = list(all_gaps) == sorted(all_gaps, reverse=True)
    return Geometry(
        "fracture2d", psi, grid, R, packing=pack,
        exact_entry_curvature=2.0 / min(all_gaps) if decreasing else None,
        params={"gaps": list(gaps), "closing_gap": closing_gap, "radius": R, "pore_length": lengths.tolist(),
                "dx": dx, "pairs": labels, "throat_x": xs.tolist(), "throat_curvatures": [2.0 / g for g in gaps]},
    )


# -- packs and images ------------------------------------------------------------
def packing_geometry(
    packing: Packing,
    grid: Grid,
    *,
    name: str = "packing",
    inlet: str = "x-",
    outlet: str | None = "x+",
    open_faces: bool = False,
    params: dict | None = None,
) -> Geometry:
    """The grain level set of ``packing`` on ``grid`` (grains cut by the grid edge stay cut).

    Refuses (:class:`~poregas.levelset.memory.GridTooLarge`) a grid whose PQS run would not fit in memory.
    """
    check_grid_memory(grid.shape)
    psi = grain_levelset(packing, grid)
    if not np.any(psi < 0):
        raise ValueError("packing_geometry: the grid holds no pore space")
    return Geometry(name, psi, grid, packing.mean_radius, inlet=inlet, outlet=outlet, open_faces=open_faces,
                    packing=packing, params=dict(params or {}))


def _grains_touching(packing: Packing, lo: np.ndarray, hi: np.ndarray) -> Packing:
    """Every grain (and periodic image) that intersects the box [lo, hi], as a finite pack."""
    cc, index, _ = packing.box.images(packing.centers, float(packing.radii.max()), lower=lo, upper=hi)
    r = packing.radii[index]
    hit = np.linalg.norm(cc - np.clip(cc, lo, hi), axis=1) < r
    cs, rs = cc[hit], r[hit]
    if cs.shape[0] == 0:
        raise ValueError(f"no grain intersects the box {np.column_stack([lo, hi]).ravel().tolist()}")
    return Packing(cs, rs, Box(hi - lo, periodic=False, origin=lo))


def packing_subbox(
    packing: Packing,
    bounds,
    *,
    dx: float | None = None,
    inlet: str = "x-",
    outlet: str | None = "x+",
    open_faces: bool = False,
) -> Geometry:
    """A box cut from a pack: every grain (or periodic image) that intersects it, on a grid.

    Parameters
    ----------
    packing : Packing
        2D or 3D, finite or periodic.
    bounds : sequence of 2*dim floats
        ``(xmin, xmax, ymin, ymax[, zmin, zmax])``.
    dx : float, optional
        Default ``mean_radius / 12.5`` (the paper's 0.08 R).
    """
    if packing.periodic:
        # the rule network and drain apply: a periodic sub-box must meet the cell (it may reach beyond it)
        packing.box.check_sub_box(bounds, "sub-box")
    b = np.asarray(bounds, float).reshape(-1)
    if b.size != 2 * packing.dim:
        raise ValueError(f"sub-box: need {2 * packing.dim} numbers (min max per axis), got {b.size}")
    lo, hi = b[0::2], b[1::2]
    if np.any(hi <= lo):
        raise ValueError(f"sub-box: each max must exceed its min, got {b.tolist()}")
    dx = packing.mean_radius / 12.5 if dx is None else _check_positive("dx", dx)
    sub = _grains_touching(packing, lo, hi)
    grid = grid_for_bounds(lo, hi, dx)
    geo = packing_geometry(sub, grid, name="sub-box", inlet=inlet, outlet=outlet, open_faces=open_faces,
                           params={"bounds": b.tolist(), "dx": dx, "n_grains": sub.n})
    geo.length_scale = packing.mean_radius
    return geo


def finney75(*, n: int = 75, dx: float = 0.08, cells: int = 100, open_faces: bool = True,
             selection: str = "cube") -> Geometry:
    """The paper's Fig. 13 sample: 75 spheres of the Finney pack (R = 1) on a 100^3 grid, dx = 0.08.

    The grid is ``cells^3`` (a cube of side 8 by default) centred on the pack's
    centroid. ``selection="cube"`` (default) keeps, among the spheres whose
    centres lie in that cube (76 for the defaults), the ``n`` nearest the centre;
    ``"nearest"`` keeps the ``n`` spheres nearest the centre wherever they are,
    which leaves the cube's edges and corners empty (porosity 0.51 instead of
    0.45), so the non-wetting phase percolates along them far earlier (the
    largest sphere that passes from x- to x+ has radius 1.24 instead of 0.52).
    Drainage enters at ``x-`` and, as in the paper's Fig. 14, every face is open
    to flow by default.

    Percolation curvature: drainage of this sample on the default 100^3 grid
    (dx = 0.08) breaks through at C = 2.90, entry curvature C = 2.75 (the first
    step of the unconverged chain that reached the far face), as measured by
    ``benchmarks/bench_levelset.py --only finney`` (the 76 spheres with centres
    in the cube, x- to x+, steps of 0.05 from C = 1.4); the full run of
    ``examples/pqs_finney75.py`` (open faces, steps of 0.1) percolates at the
    same C = 2.9.
    """
    from ..packing.known import central_spheres, finney_pack

    if int(cells) < 8:
        raise ValueError(f"cells must be >= 8, got {cells}")
    if selection not in ("cube", "nearest"):
        raise ValueError(f"selection must be 'cube' or 'nearest', got {selection!r}")
    full = finney_pack()
    centre = full.centers.mean(axis=0)
    dx = _check_positive("dx", dx)
    half = 0.5 * int(cells) * dx
    pool = full
    if selection == "cube":
        inside = np.all(np.abs(full.centers - centre) <= half, axis=1)
        if inside.sum() < int(n):
            raise ValueError(f"only {int(inside.sum())} sphere centres lie in the {2 * half:g} cube; lower n or enlarge it")
        pool = Packing.finite(full.centers[inside], full.radii[inside])
    pack = central_spheres(pool, int(n), center=centre)
    grid = grid_for_bounds(centre - half, centre + half, dx)
    return packing_geometry(pack, grid, name="finney75", outlet=None if open_faces else "x+", open_faces=open_faces,
                            params={"n_spheres": pack.n, "dx": dx, "cells": int(cells), "centre": centre.tolist(),
                                    "selection": selection})


def image_geometry(mask: np.ndarray, *, dx: float = 1.0, length_scale: float | None = None,
                   inlet: str = "x-", outlet: str | None = "x+", open_faces: bool = False) -> Geometry:
    """A binary image (True = grain) as a geometry; ψ from :func:`~poregas.levelset.image_levelset`.

    An image carries no grain radius: give ``length_scale`` (the mean grain radius
    in the units of ``dx``) to get meaningful ``C = kappa * length_scale``; the
    default is ``dx``.
    """
    m = np.asarray(mask)
    if m.dtype != bool:
        raise ValueError(f"image must be boolean (True = grain), got dtype {m.dtype}")
    if m.all():
        raise ValueError("image has no pore voxel")
    psi = image_levelset(m, dx=dx)
    grid = Grid(shape=m.shape, dx=float(dx), origin=tuple(0.0 for _ in m.shape))
    return Geometry("image", psi, grid, float(dx if length_scale is None else length_scale), inlet=inlet,
                    outlet=outlet, open_faces=open_faces, params={"shape": list(m.shape), "dx": dx})
