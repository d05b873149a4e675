"""``extract_network``: the pore network of a packing, periodic (infinite-acting) or finite, 3D or 2D.

One function and one :class:`PoreNetwork` for both dimensions (d-simplices):
tetrahedra of sphere centres in 3D, triangles of disk centres in 2D. The 3D
path is unchanged by the 2D one; 2D geometry is exact (module
:mod:`poregas.network.geometry`).
"""

from __future__ import annotations

import numpy as np
from tqdm.auto import tqdm

from ..packing.box import Box
from ..packing.packing import OVERLAP_TOLERANCE, Packing
from ..progress import compile_notice
from . import geometry
from .network import PoreNetwork, compact_index, face_names
from .tessellation import Cells, face_vertices, finite_cells, periodic_cells
from .topology import Edges, Faces, cell_edges, finite_faces, periodic_faces, planar_edges

#: Default gap tolerance for grain contacts / near-contacts, as a fraction of R_avg.
DEFAULT_CONTACT_GAP = 0.01
TESSELLATIONS = ("delaunay", "regular")


def _bounds(pack: Packing, sub_box) -> np.ndarray:
    """Bounds (d, 2) of the network: ``sub_box`` checked by the shared rule, or the periodic cell.

    :meth:`Packing.check_sub_box`: a finite pack needs a sub-box inside the hull
    of its centres; a periodic pack's sub-box must intersect the cell.
    ValueError naming ``sub_box``.
    """
    try:
        b = pack.check_sub_box(sub_box, "sub_box")
    except ValueError as exc:
        raise ValueError(f"extract_network: {exc}") from None
    return np.column_stack([pack.box.origin, pack.box.upper]) if b is None else b


def _grain_porosity(pack: Packing, points: np.ndarray, grain: np.ndarray, bounds: np.ndarray) -> float:
    """Porosity of a sub-box from the grains (or images) whose centres lie in it, each overlap counted once.

    Each grain sheds half the lens of each of its overlapping pairs (none in generated packs).
    """
    inside = np.all((points >= bounds[:, 0]) & (points <= bounds[:, 1]), axis=1)
    volume = pack.grain_volumes()[grain[inside]].sum()
    pairs, _ = pack.overlapping_pairs()
    if pairs.size:
        count = np.bincount(grain[inside], minlength=pack.n)
        volume = volume - 0.5 * float(pack.pair_lens_volumes() @ (count[pairs[:, 0]] + count[pairs[:, 1]]))
    return float(1.0 - volume / np.prod(bounds[:, 1] - bounds[:, 0]))


def _finite_points(pack: Packing, bounds: np.ndarray):
    """Points to triangulate for a finite network: the grains, or their periodic copies around ``bounds``.

    On periodic axes (:meth:`Box.images`) the sub-box is first moved next to the
    primary cell and only copies within a pad of it are kept; wall axes keep
    every grain, as a finite pack does.
    """
    box = pack.box
    if not box.periodic.any():
        n = pack.n
        return pack.centers, pack.radii, np.arange(n), np.zeros((n, pack.dim), dtype=np.int64)
    L, per = box.lengths, box.periodic
    spacing = (box.volume / pack.n) ** (1.0 / pack.dim)
    pad = 3.0 * spacing + 4.0 * float(pack.radii.max())
    # a periodic axis fills all space: move the sub-box next to the primary cell first
    cell = np.where(per, np.floor((bounds[:, 0] - box.origin) / L), 0).astype(np.int64)
    local = bounds - (box.origin + cell * L)[:, None]
    reach = max(0.0, float(np.max(np.where(per, local[:, 1] - L, 0.0)))) + pad
    pts, grain, shift = box.images(pack.centers, reach)
    rel = pts - box.origin
    near = np.all(((rel >= local[:, 0] - pad) & (rel <= local[:, 1] + pad)) | ~per, axis=1)
    return pts[near] + cell * L, pack.radii[grain[near]], grain[near], shift[near] + cell


def _face_labels(cells: Cells, boundary: np.ndarray, bounds: np.ndarray) -> np.ndarray:
    """Index into FACE_NAMES of the box face each boundary face opens to (largest excess)."""
    x = cells.exterior[boundary[:, 0], boundary[:, 1]]
    lo, hi = bounds[:, 0], bounds[:, 1]
    excess = np.empty((len(x), 2 * len(bounds)))
    excess[:, 0::2] = lo - x
    excess[:, 1::2] = x - hi
    return np.argmax(excess, axis=1).astype(np.int64)


def _contacts(edges: Edges, radii: np.ndarray, tolerance: float) -> dict:
    """Contact fields of a network: the edges whose grain gap is at most ``tolerance`` (a length), with their rings."""
    gap = np.linalg.norm(edges.vector, axis=1) - radii[edges.grains].sum(axis=1)
    is_contact = gap <= tolerance
    sizes = np.diff(edges.ring_ptr)
    take = np.repeat(is_contact, sizes)
    return dict(
        contact_grains=edges.grains[is_contact],
        contact_gap=gap[is_contact],
        contact_pore_ptr=np.concatenate([[0], np.cumsum(sizes[is_contact])]).astype(np.int64),
        contact_pores=edges.ring_pores[take],
        contact_pore_shift=edges.ring_shift[take].astype(np.int64),
        contact_shift=edges.shift[is_contact],
        n_edges=int(len(edges.grains)),
    )


def _face_masks(cells: Cells, bnd: np.ndarray, bounds: np.ndarray) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Finite networks: pores open to each box face, and the face (index into FACE_NAMES) of each boundary face."""
    label = _face_labels(cells, bnd, bounds)
    masks: dict[str, np.ndarray] = {}
    for k, name in enumerate(face_names(len(bounds))):
        mask = np.zeros(len(cells.grains), dtype=bool)
        mask[bnd[label == k, 0]] = True
        masks[name] = mask
    return masks, label


def _assemble(pack: Packing, cells: Cells, faces: Faces, coords: np.ndarray, periodic: bool, tessellation: str,
              tolerance: float, bounds: np.ndarray, **fields) -> PoreNetwork:
    """The PoreNetwork from the tessellation's topology plus the per-dimension ``fields`` (geometry, contacts, faces).

    ``tolerance`` is the contact gap tolerance as a fraction of R_avg (``contact_tolerance``); ``bounds``
    (d, 2) the sub-box of a finite network, recorded as its ``domain``.
    """
    fields.update(pore_grains=cells.grains, throat_conns=faces.conns, throat_shift=faces.shift,
                  throat_grains=faces.grains, pore_grain_shift=cells.shifts, pore_throats=faces.pore_throats)
    return PoreNetwork(
        box=pack.box,
        domain=pack.box if periodic else Box(bounds[:, 1] - bounds[:, 0], periodic=False, origin=bounds[:, 0]),
        periodic=periodic,
        r_avg=pack.mean_radius,
        grain_radii=pack.radii.copy(),
        pore_coords=coords,
        tessellation=tessellation,
        contact_tolerance=tolerance,
        **{k: compact_index(v) if isinstance(v, np.ndarray) else v for k, v in fields.items()},
    )


def _planar_geometry(pack: Packing, cells: Cells, faces: Faces) -> dict[str, np.ndarray]:
    """2D pores and throats, exact: triangle minus disk sectors, gap throats entered at ``C = 2 R_avg / g``."""
    r_avg = pack.mean_radius
    rg = pack.radii[cells.grains]
    gap = geometry.disk_gaps(faces.positions, pack.radii[faces.grains])
    pore_r, _, _ = geometry.pore_inscribed_circle(cells.positions, rg)
    return dict(
        pore_cell_volume=geometry.simplex_volume(cells.positions),
        pore_volume=geometry.pore_area(cells.positions, rg),
        pore_r_inscribed=np.maximum(pore_r, 0.0),
        throat_r_inscribed=np.maximum(0.5 * gap, 0.0),
        throat_c_crit=geometry.gap_critical_curvature(gap, r_avg),
        throat_area=np.maximum(gap, 0.0),
        throat_centered=np.ones(len(gap), dtype=bool),
    )


def _planar_boundary(pack: Packing, cells: Cells, bnd: np.ndarray) -> dict[str, np.ndarray]:
    """2D finite networks: gap geometry of the boundary edges ``bnd`` (pore, local edge)."""
    local = face_vertices(2)[bnd[:, 1]]
    bpos = cells.positions[bnd[:, 0][:, None], local]
    gap = geometry.disk_gaps(bpos, pack.radii[cells.grains[bnd[:, 0][:, None], local]])
    return dict(
        boundary_r_inscribed=np.maximum(0.5 * gap, 0.0),
        boundary_c_crit=geometry.gap_critical_curvature(gap, pack.mean_radius),
        boundary_area=np.maximum(gap, 0.0),
    )


def extract_network(
    pack: Packing,
    *,
    sub_box: tuple[float, ...] | np.ndarray | None = None,
    tessellation: str = "delaunay",
    contact_gap: float = DEFAULT_CONTACT_GAP,
    max_overlap: float = OVERLAP_TOLERANCE,
    progress: bool = False,
) -> PoreNetwork:
    """Pore network of a sphere (or disk) packing: Delaunay cells are pores, their faces throats.

    Parameters
    ----------
    pack : Packing
        A 3D or 2D packing. Periodic packs give an infinite-acting network on the
        d-torus (every pore has exactly d + 1 neighbours; throats crossing the box
        carry an integer image shift) unless ``sub_box`` is given.
    sub_box : sequence of 2d floats, optional
        ``(xmin, xmax, ymin, ymax, zmin, zmax)`` (no z pair in 2D): a finite network of the cells
        whose centroids lie in this box, with ``pore_faces`` masks of the pores
        open to each box face. Required for a finite pack, and must lie inside
        the convex hull of its centres (:meth:`Packing.check_sub_box`; the
        refusal suggests :meth:`Packing.interior_box`). For a periodic pack it
        must intersect the cell and may reach beyond it (images fill it). A
        pack periodic on some axes only (walls on the others) needs one too: it
        is filled by copies along the periodic axes (:meth:`Box.images`) and
        must lie within the centres' extent along the wall axes. The sub-box is
        recorded as the network's ``domain``.
    tessellation : {"delaunay", "regular"}
        Plain Delaunay of the centres (the paper), or the regular (weighted,
        power) tessellation, whose faces do not cut through large grains.
    contact_gap : float
        Grain pairs joined by a cell edge whose surface gap is at most
        ``contact_gap * R_avg`` are contacts / near-contacts (pendular rings and
        liquid bridges). Default 0.01: touching grains of a generated pack (overlap
        < 0.1 % R) plus gaps narrow enough to hold a bridge at the curvatures of
        drainage (C ~ 5 gives a meniscus radius ~ 0.4 R_avg, far above 0.01 R_avg).
    max_overlap : float
        Largest grain overlap accepted, as a fraction of the smaller radius of the
        pair (default 5 %: Finney's measured pack reaches 3.4 %, generated packs 0).
    progress : bool
        Show a progress bar over the stages.

    Returns
    -------
    PoreNetwork

    Notes
    -----
    2D (disks), exact: pores are the Delaunay triangles of the disk centres
    (with periodic images), their area the triangle minus the three disk
    sectors (sector angles = triangle angles; periodic areas sum to the box
    minus the disks to round-off), ``pore_r_inscribed`` the largest circle
    in the triangle clearing its disks. A throat is a triangle edge between
    two disks: width the gap ``g = d - r1 - r2``, ``throat_r_inscribed = g/2``,
    ``throat_area`` the open length ``g``, and the exact critical curvature
    ``C_crit = 2 R_avg / g`` (a meniscus arc tangent to both disks is smallest
    when centred on the gap; Eq. 1 is a 3D fit and is not used); closed gaps
    (g <= 0) have ``r = 0``, ``C = +inf``. Contacts are the edges with
    ``g <= contact_gap * R_avg``; the pores around one are the two triangles
    of its edge (one at a finite boundary). Cost (2D): a periodic network of
    N disks has 2 N pores and 3 N throats; 118,400 jittered lattice disks
    took 2.4 s CPU and 0.46 GB peak (whole process) on the shared machine
    (:func:`poregas.drainage.testing.periodic_triangular_disks` with a
    0.05 R jitter).

    3D, per throat: the largest circle centred in the face that clears its three
    grains (:func:`poregas.network.geometry.throat_inscribed_circle`; exact), the
    critical curvature of Eq. 1 (``+inf`` for a closed face, whose radius is
    stored as 0) and the open area. Per pore: volume (tetrahedron minus grain
    sectors; periodic totals equal box minus the summed grain volumes to
    round-off, so the lens of an overlapping pair is subtracted twice, while
    ``porosity_grains`` counts it once), and the inscribed sphere.

    Cost: a periodic network of N grains has about 6.1-6.4 N pores and twice as
    many throats. Qhull on the grains plus their images in a shell of width
    ``2 sqrt(a^2 + r_max^2)`` (a = mean spacing) is half to two thirds of the
    CPU time; from 2^18 grains it runs as 2 slabs in concurrent threads
    (:mod:`poregas.network.tessellation`: 7 % more CPU, 0.59x the wall time at
    421,875 grains), below that single-threaded; the geometry (volumes, areas, circumcentres,
    inscribed circles and spheres) and the face/edge keys are parallel numba
    kernels over independent rows, and the face/edge sorts run in key bands on
    threads (:mod:`poregas.network.threadpool`); results do not depend on the
    thread count. Measured (fresh process per run, peak = VmHWM, 2 threads,
    OpenMP layer, a shared 2-core machine): 10^6 spheres (a 15,625-grain pack
    tiled 4 x 4 x 4, 6.16 M pores) 205.8 s CPU, 235 s wall at load 7, 5.86 GB
    peak, beside the former NumPy geometry's 223.7 s CPU, 278 s wall (load
    4-6.5), 5.84 GB; 208 s CPU, 1,364 s wall at load 14-22; Qhull alone 80-107
    s CPU of it, single-threaded. At 1.25 x 10^5 grains, side by side with the former NumPy geometry
    (one thread, load 11-17): 27.5-28.3 s CPU against 28.7-31.5, 0.92 GB peak
    against 1.03. A real random pack of 10^6 equal spheres (6.11 M pores, load
    11-18, 2 threads): 177.7 s CPU (825 s wall, load 5-11) in one piece, 238.6
    s CPU (1,211 s wall, load 17-18) in 2 slabs, 5.85-5.92 GB peak; the wall
    times on this machine measure its load, not the code. The same pack, the
    code before and this one at once (fresh processes, load 2.3-5.3): one
    piece 186.7 s CPU, 431 s wall, 5.71 GB; 2 slabs 203.9 s CPU, 358 s wall,
    5.63 GB; both 6,110,864 pores, 4 neighbours each, volumes summing to the
    box, V - E + F - T = 0. The input checks
    (overlapping pairs by KD-tree, cached on the Packing, done once by
    ``read_packing``) cost about 6 s for 10^6 equal spheres and 24 s for 10^6
    lognormal ones (S0 1.4), 1-2.5 s at 1.3 x 10^5.

    Examples
    --------
    >>> from poregas.packing.known import finney_pack
    >>> net = extract_network(finney_pack(), sub_box=(-8, 8, -8, 8, -8, 8))
    >>> net.periodic, int(net.pore_faces["x-"].sum()) > 0
    (False, True)
    """
    if not isinstance(pack, Packing):
        hint = " (read a file with poregas.packing.read_packing)" if isinstance(pack, (str, bytes)) else ""
        raise TypeError(f"extract_network: pack must be a Packing, got {type(pack).__name__}{hint}")
    if tessellation not in TESSELLATIONS:
        raise ValueError(f"extract_network: tessellation must be one of {TESSELLATIONS}, got {tessellation!r}")
    contact_gap = float(contact_gap)
    if not np.isfinite(contact_gap) or contact_gap < 0:
        raise ValueError(f"extract_network: contact_gap must be finite and >= 0, got {contact_gap}")
    max_overlap = float(max_overlap)
    if not max_overlap >= 0:
        raise ValueError(f"extract_network: max_overlap must be >= 0 (a fraction of the smaller radius), got {max_overlap}")
    bounds = _bounds(pack, sub_box)
    pack.check_overlaps(max_overlap, where="extract_network")
    regular = tessellation == "regular"
    periodic = pack.periodic and sub_box is None
    r_avg = pack.mean_radius
    L = pack.box.lengths
    with tqdm(total=5, desc="network", disable=not progress, leave=False) as bar, \
            compile_notice(bar, enabled=bool(progress)):  # the bar is closed on errors too

        bar.set_postfix_str("tessellation")
        if periodic:
            origin = pack.box.origin
            cells = periodic_cells(pack.centers - origin, pack.radii, L, regular=regular)
            cells.positions += origin
            bounds = np.column_stack([origin, origin + L])
        else:
            pts, rad, grain, shift = _finite_points(pack, bounds)
            cells = finite_cells(pts, rad, grain, shift, bounds, regular=regular)
        if cells.n_hidden:
            raise ValueError(
                f"extract_network: {cells.n_hidden} grain(s) are no vertex of the {tessellation} tessellation "
                "(duplicated centres, or grains buried inside their neighbours)"
            )
        bar.update()

        bar.set_postfix_str("throats")
        faces = periodic_faces(cells) if periodic else finite_faces(cells)
        # the network's own index arrays as int32 from here on (the peak memory is still to come)
        cells.grains, cells.shifts = compact_index(cells.grains), compact_index(cells.shifts)
        faces.conns, faces.shift = compact_index(faces.conns), compact_index(faces.shift)
        faces.grains, faces.pore_throats = compact_index(faces.grains), compact_index(faces.pore_throats)
        bar.update()

        if pack.dim == 2:
            return _planar_network(pack, cells, faces, bounds, periodic, tessellation, contact_gap, bar,
                                   None if periodic else (pts, grain))

        bar.set_postfix_str("geometry")
        rg = pack.radii[cells.grains]
        cell_volume, pore_volume = geometry.cell_volumes(cells.positions, rg)
        tr = pack.radii[faces.grains]
        throat_r, _, interior = geometry.throat_inscribed_circle(faces.positions, tr)
        # throat radii bound the clearance over each face: the pore kernel skips hopeless faces
        bound = np.where(faces.pore_throats >= 0, throat_r[np.maximum(faces.pore_throats, 0)], np.inf)
        pore_r, _, _ = geometry.pore_inscribed_sphere(cells.positions, rg, bound)
        del bound
        throat_area = geometry.face_open_area(faces.positions, tr)
        del tr, rg
        faces.positions = np.zeros((0, 3, 3))  # no longer needed: release (F, 3, 3) floats
        bar.update()

        bar.set_postfix_str("contacts")
        edges = cell_edges(cells)
        coords = cells.positions.mean(axis=1)
        if periodic:
            cells.positions = np.zeros((0, 4, 3))  # periodic assembly needs no vertex positions
        contacts = _contacts(edges, pack.radii, contact_gap * r_avg)
        del edges
        bar.update()

        bar.set_postfix_str("assemble")
        if periodic:
            coords = np.clip(coords, bounds[:, 0], np.nextafter(bounds[:, 1], bounds[:, 0]))
        pore_faces: dict[str, np.ndarray] = {}
        boundary = dict(
            boundary_pores=np.zeros(0, dtype=np.int64),
            boundary_face=np.zeros(0, dtype=np.int64),
            boundary_r_inscribed=np.zeros(0),
            boundary_c_crit=np.zeros(0),
            boundary_area=np.zeros(0),
        )
        if not periodic:
            bnd = faces.boundary
            pore_faces, label = _face_masks(cells, bnd, bounds)
            local = face_vertices(3)[bnd[:, 1]]
            bpos = cells.positions[bnd[:, 0][:, None], local]
            brad = pack.radii[cells.grains[bnd[:, 0][:, None], local]]
            br, _, _ = geometry.throat_inscribed_circle(bpos, brad)
            boundary = dict(
                boundary_pores=bnd[:, 0].copy(),
                boundary_face=label,
                boundary_r_inscribed=np.maximum(br, 0.0),
                boundary_c_crit=geometry.critical_curvature(br, r_avg),
                boundary_area=geometry.face_open_area(bpos, brad),
            )
        if periodic:
            bulk = pack.box.volume
            porosity_grains = pack.porosity
        else:
            bulk = float(cell_volume.sum())
            porosity_grains = _grain_porosity(pack, pts, grain, bounds)
        net = _assemble(
            pack, cells, faces, coords, periodic, tessellation, contact_gap, bounds,
            pore_volume=pore_volume,
            pore_r_inscribed=np.maximum(pore_r, 0.0),
            throat_r_inscribed=np.maximum(throat_r, 0.0),
            throat_c_crit=geometry.critical_curvature(throat_r, r_avg),
            throat_area=throat_area,
            pore_faces=pore_faces,
            bulk_volume=bulk,
            porosity_grains=porosity_grains,
            pore_cell_volume=cell_volume,
            throat_centered=interior,
            **contacts,
            **boundary,
        )
        bar.update()
        return net


def _planar_network(pack: Packing, cells: Cells, faces: Faces, bounds: np.ndarray, periodic: bool,
                    tessellation: str, contact_gap: float, bar, finite_points) -> PoreNetwork:
    """Geometry, contacts and assembly of a 2D network (the 2D branch of :func:`extract_network`)."""
    bar.set_postfix_str("geometry")
    geo = _planar_geometry(pack, cells, faces)
    bar.update()
    bar.set_postfix_str("contacts")
    contacts = _contacts(planar_edges(cells, faces), pack.radii, contact_gap * pack.mean_radius)
    coords = cells.positions.mean(axis=1)
    bar.update()
    bar.set_postfix_str("assemble")
    pore_faces: dict[str, np.ndarray] = {}
    boundary: dict[str, np.ndarray] = {}
    if periodic:
        coords = np.clip(coords, bounds[:, 0], np.nextafter(bounds[:, 1], bounds[:, 0]))
        bulk, porosity_grains = pack.box.volume, pack.porosity
    else:
        bnd = faces.boundary
        pore_faces, label = _face_masks(cells, bnd, bounds)
        boundary = dict(boundary_pores=bnd[:, 0].copy(), boundary_face=label, **_planar_boundary(pack, cells, bnd))
        bulk = float(geo["pore_cell_volume"].sum())
        porosity_grains = _grain_porosity(pack, finite_points[0], finite_points[1], bounds)
    net = _assemble(pack, cells, faces, coords, periodic, tessellation, contact_gap, bounds, pore_faces=pore_faces,
                    bulk_volume=bulk, porosity_grains=porosity_grains, **geo, **contacts, **boundary)
    bar.update()
    return net
