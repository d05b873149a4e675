"""Pore networks of sphere and disk packings: periodic (infinite-acting) and finite Delaunay networks.

Pores are the tetrahedra (3D) or triangles (2D) of the Delaunay (or regular)
tessellation of the grain centres, throats their faces (triangles in 3D, edges
in 2D), grain contacts their edges. One :class:`PoreNetwork` and one
``extract_network`` serve both dimensions (d-simplices, ``net.dim``); the
2D geometry is exact (gap throats entered at ``C = 2 R_avg / g``, not Eq. 1).

Conventions
-----------
- Periodic networks: every pore has exactly d + 1 throats; ``throat_shift[t]``
  is the integer image of ``throat_conns[t, 1]`` seen from ``throat_conns[t, 0]``
  (``pore_coords[b] + shift * L`` is next to ``pore_coords[a]``); no pore is
  duplicated; each pore's coordinates lie in the box.
- Throat radius: the largest circle centred in the face clearing its three
  grains (exact; the tangent circle when its centre is in the face). A face the
  grains close completely has radius 0 and critical curvature ``+inf``.
- Pore volumes: tetrahedron minus grain sectors; periodic totals are exact
  (overlaps counted as in ``Packing.porosity``); plain Delaunay of polydisperse
  packs has some negative pores, the regular tessellation avoids them.
- Contacts: cell edges whose grain gap is at most ``contact_gap * R_avg``
  (default 0.01), with the ring of pores around each edge and their images.
"""

from .extract import DEFAULT_CONTACT_GAP, TESSELLATIONS, extract_network
from .geometry import (
    critical_curvature,
    eq1_throat_radius,
    gap_critical_curvature,
    pore_area,
    pore_inscribed_circle,
    face_open_area,
    pore_inscribed_sphere,
    pore_volume,
    solid_angles,
    throat_inscribed_circle,
)
from .network import FACE_NAMES, PoreNetwork, face_names
from .job import NetworkConfig, NetworkJobResult, network_job
from .tessellation import TessellationError

__all__ = [
    "DEFAULT_CONTACT_GAP",
    "FACE_NAMES",
    "NetworkConfig",
    "NetworkJobResult",
    "PoreNetwork",
    "TESSELLATIONS",
    "TessellationError",
    "critical_curvature",
    "eq1_throat_radius",
    "extract_network",
    "face_names",
    "face_open_area",
    "gap_critical_curvature",
    "network_job",
    "pore_area",
    "pore_inscribed_circle",
    "pore_inscribed_sphere",
    "pore_volume",
    "solid_angles",
    "throat_inscribed_circle",
]
