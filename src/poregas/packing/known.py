"""Known packs: the Finney pack, the triangular disk pack of Fig. 22, cross-sections, sub-boxes."""

from __future__ import annotations

from importlib import resources

import numpy as np

from .box import Box
from .packing import Packing


def finney_pack() -> Packing:
    """Finney's (1970) measured dense random packing of 4,021 equal spheres, R = 1.

    A finite, non-periodic pack filling a roughly spherical region of radius about
    18.5 around the origin (solid fraction about 0.64 in its interior). Shipped
    with poregas; source and citation in ``poregas/data/README.md``: J. L. Finney,
    Proc. R. Soc. Lond. A 319, 479-493 (1970), and Digital Rocks Portal project 47.
    """
    from .io import read_packing

    with resources.as_file(resources.files("poregas") / "data" / "finney_pack_4021.xyzr") as path:
        return read_packing(path)


def central_spheres(packing: Packing, n: int, center=None) -> Packing:
    """The ``n`` grains whose centres lie nearest ``center`` (default: the pack's centroid).

    Used for the paper's Fig. 13 (75 central spheres of the Finney pack).
    """
    if not 1 <= n <= packing.n:
        raise ValueError(f"central_spheres: n must be in [1, {packing.n}], got {n}")
    c = packing.centers.mean(axis=0) if center is None else np.asarray(center, float)
    order = np.argsort(np.linalg.norm(packing.centers - c, axis=1), kind="stable")[:n]
    return Packing.finite(packing.centers[order], packing.radii[order])


def cubic_sub_box(packing: Packing, side: float, center=None) -> Packing:
    """Grains whose centres lie in a cube of edge ``side`` around ``center`` (default centroid)."""
    c = packing.centers.mean(axis=0) if center is None else np.asarray(center, float)
    half = side / 2.0
    return packing.sub_box(np.column_stack([c - half, c + half]).reshape(-1))


def triangular_disks(
    nx: int = 8,
    ny: int = 7,
    *,
    radius: float = 1.0,
    gap: float = 0.18,
    offset_disk: int | None = 0,
    offset: tuple[float, float] = (0.12, 0.0),
) -> Packing:
    """A 2D triangular lattice of equal disks with one disk offset (the paper's Fig. 22).

    Parameters
    ----------
    nx, ny : int
        Disks per row and number of rows.
    radius : float
        Disk radius R.
    gap : float
        Surface gap between lattice neighbours (in units of R). The throat of two
        disks is entered at C = kappa R = 2 R / gap; 0.18 gives C ≈ 11, the
        curvature at which the stationary pack of Fig. 23 drains.
    offset_disk : int or None
        Index of the disk in the first column (row number) that is moved; None for a
        perfect lattice.
    offset : (float, float)
        Displacement of that disk, in units of R.

    Returns
    -------
    Packing
        Finite 2D pack whose box spans the lattice with a margin of one gap.
    """
    if nx < 1 or ny < 1:
        raise ValueError("triangular_disks: nx and ny must be >= 1")
    if gap < 0:
        raise ValueError(f"triangular_disks: gap must be >= 0, got {gap}")
    a = (2.0 + gap) * radius  # lattice spacing
    j, i = np.meshgrid(np.arange(ny), np.arange(nx), indexing="ij")
    x = (i + 0.5 * (j % 2)) * a
    y = j * a * np.sqrt(3) / 2
    centers = np.column_stack([x.ravel(), y.ravel()])
    if offset_disk is not None:
        if not 0 <= offset_disk < ny:
            raise ValueError(f"triangular_disks: offset_disk must be a row in [0, {ny}), got {offset_disk}")
        k = offset_disk * nx  # first column of that row
        centers[k] += np.asarray(offset, float) * radius
    radii = np.full(len(centers), float(radius))
    lo = centers.min(axis=0) - radius - gap * radius
    hi = centers.max(axis=0) + radius + gap * radius
    return Packing(centers, radii, Box(hi - lo, periodic=False, origin=lo))


def cross_section(packing: Packing, axis: int = 2, position: float | None = None) -> Packing:
    """The 2D disk pack cut from a 3D sphere pack by a plane (the paper's Fig. 24).

    A sphere of radius R whose centre lies at distance d < R from the plane gives a
    disk of radius sqrt(R^2 - d^2) <= R. Periodic packs are cut through the
    minimum image and stay periodic in the two remaining axes.

    Parameters
    ----------
    packing : Packing
        A 3D pack.
    axis : int
        Normal of the cutting plane (0, 1, 2 for x, y, z).
    position : float, optional
        Plane coordinate along ``axis``; default the middle of the box.
    """
    if packing.dim != 3:
        raise ValueError("cross_section: needs a 3D pack")
    if axis not in (0, 1, 2):
        raise ValueError(f"cross_section: axis must be 0, 1 or 2, got {axis}")
    box = packing.box
    z0 = box.origin[axis] + box.lengths[axis] / 2 if position is None else float(position)
    plane = np.zeros(3)
    plane[axis] = z0
    d = box.minimum_image(packing.centers - plane)[:, axis]  # signed distance to the plane
    cut = np.abs(d) < packing.radii
    if not cut.any():
        raise ValueError(f"cross_section: no grain is cut by the plane {'xyz'[axis]} = {z0}")
    keep = [k for k in range(3) if k != axis]
    radii = np.sqrt(packing.radii[cut] ** 2 - d[cut] ** 2)
    centers = packing.centers[cut][:, keep]
    sub = Box(box.lengths[keep], periodic=box.periodic[keep], origin=box.origin[keep])
    if not sub.is_periodic:
        return Packing.finite(centers, radii) if not box.periodic.any() else Packing(centers, radii, sub)
    return Packing(centers, radii, sub)
