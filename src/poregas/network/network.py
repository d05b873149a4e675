"""The ``PoreNetwork``: pores (Delaunay cells), throats (faces) and grain contacts (edges), in 3D or 2D.

This dataclass is the contract between network extraction and every consumer
(drainage, analysis, OpenPNM export). Array names follow DESIGN.md.

One class for both dimensions, generalised to d-simplices (``dim = box.dim``):
pores are tetrahedra (d = 3) or triangles (d = 2), ``pore_grains`` is
(Np, d + 1), ``throat_grains`` (Nt, d), every shift and coordinate has d
components. A separate 2D class behind a protocol was not chosen: drainage
and analysis only read counts, connections, d-vector shifts and per-pore /
per-throat scalars, which mean the same in both dimensions, so one type keeps
one save/load, one ``summary`` and one set of checks; the few dimensional
differences (critical curvature, ring water) are decided by ``dim``. In 2D a
"volume" is an area and a throat "area" the open gap length.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field, fields
from pathlib import Path

import numpy as np

from ..io.results import load_result, register_result, save_result
from ..packing.box import FACES, Box, face_names

#: Box faces of a finite network, in the order used by ``boundary_face`` (2D: the first four): the Box's faces.
FACE_NAMES = tuple(FACES)

#: Each face as a word (OpenPNM's labels ``pore.xmin`` ..., the ``open_xmin`` ... columns of ``pores.csv``).
FACE_WORDS = {"x-": "xmin", "x+": "xmax", "y-": "ymin", "y+": "ymax", "z-": "zmin", "z+": "zmax"}


#: Integer dtype of a network's index and image-shift arrays wherever their values fit (else int64).
INDEX_DTYPE = np.int32


def compact_index(a: np.ndarray) -> np.ndarray:
    """An integer array as :data:`INDEX_DTYPE` (int32) when every entry fits, else unchanged; other arrays as given.

    Network indices (pores, throats, grains, contact incidences) fit int32 up
    to 2^31 - 1 entries (about 3.5 x 10^8 grains) and image shifts always do;
    int32 halves their memory (at 10^6 grains 2.5 GB of int64 become 1.24 GB).
    Costs one min/max pass and one copy.
    """
    a = np.asarray(a)
    if a.dtype.kind not in "iu" or a.dtype == INDEX_DTYPE:
        return a
    info = np.iinfo(INDEX_DTYPE)
    if a.size and (a.min() < info.min or a.max() > info.max):
        return a
    return a.astype(INDEX_DTYPE)


def _empty(*shape: int, dtype=float):
    return field(default_factory=lambda: np.zeros(shape, dtype=dtype))


@register_result(kind="network", version=1)
@dataclass
class PoreNetwork:
    """A pore network of a packing, periodic (infinite-acting) or finite, 3D or 2D.

    Shapes below are for 3D; in 2D (``dim == 2``) every 3 (coordinates,
    shifts, face grains) is 2 and every 4 (cell vertices) is 3: pores are
    triangles, throats their edges (gap width ``g``, ``r_inscribed = g / 2``,
    ``c_crit = 2 r_avg / g`` exactly, ``area`` = open length ``g``), volumes
    are areas, and a contact's pores are the two triangles of its edge.

    Attributes
    ----------
    box : Box
        Cell of the packing the network was extracted from.
    periodic : bool
        True for an infinite-acting network on the torus.
    r_avg : float
        Mean grain radius; dimensionless curvature is ``C = kappa * r_avg``.
    grain_radii : ndarray (Ng,)
        Radii of the packing's grains (indices used by ``*_grains``).
    pore_coords : ndarray (Np, 3)
        A point inside each pore (tetrahedron centroid), wrapped into the box.
    pore_grains : ndarray of int (Np, 4)
        The four grains at the vertices of each Delaunay cell.
    pore_volume : ndarray (Np,)
        Pore volume: tetrahedron minus grain sectors (may be negative in plain
        Delaunay of polydisperse packs; the total is exact).
    pore_r_inscribed : ndarray (Np,)
        Radius of the largest sphere in the pore clearing its four grains.
    throat_conns : ndarray of int (Nt, 2)
        Pores on either side of each throat (face).
    throat_shift : ndarray of int (Nt, 3)
        Periodic image of ``throat_conns[:, 1]`` as seen from ``throat_conns[:, 0]``.
    throat_grains : ndarray of int (Nt, 3)
        The three grains of each face.
    throat_r_inscribed : ndarray (Nt,)
        Throat radius (largest circle in the face plane clearing its grains).
    throat_c_crit : ndarray (Nt,)
        Dimensionless critical curvature, 3D Eq. 1: ``2 r_avg / r - 1.6``; 2D
        exact: ``2 r_avg / g = r_avg / r``.
    throat_area : ndarray (Nt,)
        Open (pore-space) area of the face.
    contact_grains : ndarray of int (Nc, 2)
        Grain pairs (Delaunay edges) that touch or lie within the gap tolerance.
    contact_gap : ndarray (Nc,)
        Surface separation of each pair (<= 0 touching or overlapping).
    contact_pore_ptr : ndarray of int (Nc + 1,)
        CSR pointer: the pores around contact k are
        ``contact_pores[contact_pore_ptr[k]:contact_pore_ptr[k + 1]]``.
    contact_pores : ndarray of int (M,)
        Pores around each contact edge (the ring of cells sharing that edge).
    contact_pore_shift : ndarray of int (M, 3)
        Periodic image of each listed pore relative to the first pore of its contact.
    pore_faces : dict of str -> ndarray of bool (Np,)
        Finite networks: pores open to each box face (``"x-"``, ``"x+"``, ...).
        Empty for periodic networks.
    tessellation : str
        ``"delaunay"`` or ``"regular"``.
    contact_tolerance : float
        Gap tolerance of the contacts, as a fraction of ``r_avg``.
    bulk_volume : float
        Volume tessellated: the box (periodic) or the sum of the cells (finite).
    porosity_grains : float
        Porosity from the grains alone (periodic: ``Packing.porosity``; finite:
        grains or periodic images with centres in the sub-box over the sub-box
        volume). Each overlap is counted once (half its lens to each grain).
    pore_cell_volume : ndarray (Np,)
        Volume of each tetrahedron.
    pore_grain_shift : ndarray of int (Np, 4, 3)
        Periodic image of each vertex grain in the pore's frame: vertex k of pore
        p is at ``centers[pore_grains[p, k]] + pore_grain_shift[p, k] * L``.
    pore_throats : ndarray of int (Np, 4)
        Throat across the face opposite vertex k of each pore (-1: finite boundary).
    throat_centered : ndarray of bool (Nt,)
        True where the circle tangent to the three grains is centred inside the
        face; False where the throat is the constrained circle on an edge.
    contact_shift : ndarray of int (Nc, 3)
        Periodic image of ``contact_grains[:, 1]`` seen from ``contact_grains[:, 0]``.
    n_edges : int
        Number of distinct grain edges of the tessellation (contacts are a subset).
    boundary_pores, boundary_face : ndarray of int (Nb,)
        Finite networks: pore and box face (index into ``FACE_NAMES``) of each
        boundary face, i.e. each throat leading out of the network.
    boundary_r_inscribed, boundary_c_crit, boundary_area : ndarray (Nb,)
        Geometry of those boundary throats (as for ``throat_*``).
    domain : Box or None
        The region the network covers: the periodic cell (``box``) for a periodic
        network, the sub-box it was cut from (walls on every axis) for a finite
        one; None where not recorded (networks built by hand, earlier files).
    """

    box: Box
    periodic: bool
    r_avg: float
    grain_radii: np.ndarray
    pore_coords: np.ndarray
    pore_grains: np.ndarray
    pore_volume: np.ndarray
    pore_r_inscribed: np.ndarray
    throat_conns: np.ndarray
    throat_shift: np.ndarray
    throat_grains: np.ndarray
    throat_r_inscribed: np.ndarray
    throat_c_crit: np.ndarray
    throat_area: np.ndarray
    contact_grains: np.ndarray
    contact_gap: np.ndarray
    contact_pore_ptr: np.ndarray
    contact_pores: np.ndarray
    contact_pore_shift: np.ndarray
    pore_faces: dict[str, np.ndarray] = field(default_factory=dict)
    tessellation: str = "delaunay"
    contact_tolerance: float = 0.0
    bulk_volume: float = float("nan")
    porosity_grains: float = float("nan")
    pore_cell_volume: np.ndarray = _empty(0)
    pore_grain_shift: np.ndarray = _empty(0, 4, 3, dtype=INDEX_DTYPE)
    pore_throats: np.ndarray = _empty(0, 4, dtype=INDEX_DTYPE)
    throat_centered: np.ndarray = _empty(0, dtype=bool)
    contact_shift: np.ndarray = _empty(0, 3, dtype=INDEX_DTYPE)
    n_edges: int = 0
    boundary_pores: np.ndarray = _empty(0, dtype=INDEX_DTYPE)
    boundary_face: np.ndarray = _empty(0, dtype=INDEX_DTYPE)
    boundary_r_inscribed: np.ndarray = _empty(0)
    boundary_c_crit: np.ndarray = _empty(0)
    boundary_area: np.ndarray = _empty(0)
    domain: Box | None = None

    def __repr__(self) -> str:
        """Counts and scales only (the arrays of a network run to megabytes)."""
        kind = "periodic" if self.periodic else "finite"
        lengths = " x ".join(f"{v:.6g}" for v in self.box.lengths)
        return (
            f"PoreNetwork({kind}, {self.tessellation}, {self.grain_radii.size} grains, {self.n_pores} pores, "
            f"{self.n_throats} throats, {self.n_contacts} contacts, box {lengths}, r_avg {self.r_avg:.6g})"
        )

    @property
    def dim(self) -> int:
        """Spatial dimension, 2 or 3 (that of the box)."""
        return self.box.dim

    @property
    def n_pores(self) -> int:
        """Number of pores."""
        return int(self.pore_volume.size)

    @property
    def n_throats(self) -> int:
        """Number of throats."""
        return int(self.throat_conns.shape[0])

    @property
    def n_contacts(self) -> int:
        """Number of grain contacts and near-contacts."""
        return int(self.contact_grains.shape[0])

    @property
    def n_negative_pores(self) -> int:
        """Pores of negative volume (a grain sector larger than its cell; plain Delaunay of polydisperse packs)."""
        return int(np.count_nonzero(self.pore_volume < 0))

    @property
    def porosity(self) -> float:
        """Porosity from the pores: ``sum(pore_volume) / bulk_volume``."""
        return float(self.pore_volume.sum() / self.bulk_volume)

    def coordination(self) -> np.ndarray:
        """Number of throats of each pore (d + 1 everywhere in a periodic network)."""
        return np.bincount(self.throat_conns.ravel(), minlength=self.n_pores)

    def contact_ring(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """Pores around contact ``k`` (cyclic order about the edge) and their image shifts."""
        a, b = self.contact_pore_ptr[k], self.contact_pore_ptr[k + 1]
        return self.contact_pores[a:b], self.contact_pore_shift[a:b]

    def summary(self) -> dict:
        """Scalar description, a flat dict of JSON scalars: the keys of ``network.json``.

        Finite networks add ``pores_open_to_face_<face>`` (``x-``, ...) and ``n_boundary_throats``.
        """
        coord = self.coordination()
        r = self.throat_r_inscribed / self.r_avg
        finite_c = self.throat_c_crit[np.isfinite(self.throat_c_crit)]
        out = {
            "periodic": self.periodic,
            "tessellation": self.tessellation,
            "n_grains": int(self.grain_radii.size),
            "r_avg": self.r_avg,
            "n_pores": self.n_pores,
            "n_throats": self.n_throats,
            "n_edges": self.n_edges,
            "n_contacts": self.n_contacts,
            "contact_gap_tolerance": self.contact_tolerance,
            "porosity_from_pores": self.porosity,
            "porosity_from_grains": self.porosity_grains,
            "bulk_volume": self.bulk_volume,
            "neighbours_min": int(coord.min()) if coord.size else 0,
            "neighbours_max": int(coord.max()) if coord.size else 0,
            "n_negative_pores": self.n_negative_pores,
            "negative_pore_fraction": self.n_negative_pores / max(self.n_pores, 1),
            "n_closed_throats": int(np.count_nonzero(self.throat_r_inscribed <= 0)),
            "throat_off_center_fraction": float(1.0 - self.throat_centered.mean()) if self.throat_centered.size else 0.0,
            "throat_r_mean": float(r.mean()) if r.size else float("nan"),
            "throat_r_median": float(np.median(r)) if r.size else float("nan"),
            "throat_c_crit_median": float(np.median(finite_c)) if finite_c.size else float("nan"),
            "pore_r_mean": float(self.pore_r_inscribed.mean() / self.r_avg) if self.n_pores else float("nan"),
        }
        if not self.periodic:
            out.update({f"pores_open_to_face_{k}": int(v.sum()) for k, v in self.pore_faces.items()})
            out["n_boundary_throats"] = int(self.boundary_pores.size)
        return out

    def array_fields(self) -> dict[str, np.ndarray]:
        """All array attributes by name (for saving)."""
        return {f.name: getattr(self, f.name) for f in fields(self) if isinstance(getattr(self, f.name), np.ndarray)}

    def to_dict(self) -> dict:
        """Plain-Python metadata plus every array (arrays stay numpy)."""
        d: dict = {f.name: getattr(self, f.name) for f in fields(self)}
        d["box"] = self.box.to_dict()
        d["domain"] = None if self.domain is None else self.domain.to_dict()
        d["pore_faces"] = dict(self.pore_faces)
        return d

    def to_record(self) -> tuple[dict, dict[str, np.ndarray]]:
        """The network as a result record (:func:`poregas.io.save_result`): scalars and boxes as JSON, the arrays.

        Every field is kept: arrays by name, ``pore_faces`` as ``pore_faces/<face>``,
        a :class:`Box` field as its ``to_dict`` (named in ``meta["boxes"]``), the rest as JSON.
        """
        meta: dict = {"boxes": []}
        arrays: dict[str, np.ndarray] = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, np.ndarray):
                arrays[f.name] = value
            elif isinstance(value, Box):
                meta[f.name] = value.to_dict()
                meta["boxes"].append(f.name)
            elif f.name == "pore_faces":
                meta["pore_faces"] = list(value)
                arrays.update({f"pore_faces/{k}": v for k, v in value.items()})
            else:
                meta[f.name] = value
        return meta, arrays

    @classmethod
    def from_record(cls, meta: dict, arrays: dict, version: int = 1) -> PoreNetwork:
        """Inverse of :meth:`to_record`."""
        meta = dict(meta)
        for name in meta.pop("boxes", ["box"]):
            if meta.get(name) is not None:
                meta[name] = Box.from_dict(meta[name])
        faces = {k: arrays[f"pore_faces/{k}"] for k in meta.pop("pore_faces", [])}
        kw = {k: v for k, v in arrays.items() if not k.startswith("pore_faces/")}
        return cls(pore_faces=faces, **meta, **kw)

    @classmethod
    def from_legacy(cls, z) -> PoreNetwork | None:
        """A network file of the layout before result files (``__meta__`` JSON beside the arrays); None otherwise."""
        if "__meta__" not in z.files:
            return None
        meta = json.loads(str(z["__meta__"]))
        return cls.from_record(meta, {k: z[k] for k in z.files if k != "__meta__"})

    def save(self, path: str | os.PathLike) -> Path:
        """Write the network to ``path`` as a result file (:func:`poregas.io.save_result`); read with :meth:`load`."""
        return save_result(self, path)

    @classmethod
    def load(cls, path: str | os.PathLike) -> PoreNetwork:
        """Read a network result file (:func:`poregas.io.load_result`; files of earlier poregas too)."""
        return load_result(path, cls)

    def to_openpnm(self, inlet: str | None = None, outlet: str | None = None) -> dict[str, np.ndarray]:
        """The network as a plain dict of OpenPNM-named arrays (no OpenPNM import needed).

        Load it in OpenPNM 3 with::

            d = net.to_openpnm(inlet="x-", outlet="x+")
            pn = openpnm.network.Network(conns=d["throat.conns"], coords=d["pore.coords"])
            pn.update(d)

        :func:`poregas.io.write_openpnm` saves it as an ``.npz`` file OpenPNM
        loads the same way. ``throat.conns`` is upper triangular (OpenPNM's
        convention: first pore < second); a throat listed the other way round
        here has its ends swapped and its shift negated. Periodic throats carry
        ``throat.periodic_shift``, the image of the second pore seen from the
        first (OpenPNM has no notion of images: its coordinates of a wrapped
        throat's far pore are the wrapped ones). OpenPNM coordinates have three
        columns: a 2D network's pores get z = 0 (its shifts keep two).

        Parameters
        ----------
        inlet, outlet : str, optional
            Finite networks: box faces (``"x-"``, ...) labelled ``pore.inlet`` and
            ``pore.outlet``.

        Returns
        -------
        dict
            ``pore.coords``, ``pore.volume``, ``pore.diameter`` (inscribed),
            ``throat.conns``, ``throat.diameter`` (inscribed),
            ``throat.cross_sectional_area``, ``throat.critical_curvature``,
            ``throat.periodic_shift``, ``pore.all``, ``throat.all``, face labels
            ``pore.xmin`` ... ``pore.zmax`` and ``pore.inlet``/``pore.outlet``.
        """
        coords = self.pore_coords.copy()
        if self.dim == 2:
            coords = np.column_stack([coords, np.zeros(len(coords))])
        conns, shift = self.throat_conns.copy(), self.throat_shift.copy()
        flip = conns[:, 0] > conns[:, 1]
        conns[flip] = conns[flip, ::-1]
        shift[flip] = -shift[flip]
        d = {
            "pore.coords": coords,
            "pore.volume": self.pore_volume.copy(),
            "pore.diameter": 2.0 * self.pore_r_inscribed,
            "pore.all": np.ones(self.n_pores, dtype=bool),
            "throat.conns": conns,
            "throat.diameter": 2.0 * self.throat_r_inscribed,
            "throat.cross_sectional_area": self.throat_area.copy(),
            "throat.critical_curvature": self.throat_c_crit.copy(),
            "throat.periodic_shift": shift,
            "throat.all": np.ones(self.n_throats, dtype=bool),
        }
        for face, mask in self.pore_faces.items():
            d[f"pore.{FACE_WORDS[face]}"] = mask.copy()
        for label, face in (("inlet", inlet), ("outlet", outlet)):
            if face is None:
                continue
            if face not in self.pore_faces:
                known = ", ".join(self.pore_faces) or "none: the network is periodic"
                raise ValueError(f"to_openpnm: {label} must be a box face of a finite network ({known}), got {face!r}")
            d[f"pore.{label}"] = self.pore_faces[face].copy()
        return d
