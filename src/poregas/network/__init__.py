"""Pore networks of sphere packings: periodic (infinite-acting) and finite Delaunay networks.

Pores are the tetrahedra of the Delaunay (or regular) tessellation of the grain
centres, throats their faces, grain contacts their edges.
"""

from .extract import DEFAULT_CONTACT_GAP, TESSELLATIONS, extract_network
from .geometry import (
    critical_curvature,
    face_open_area,
    pore_inscribed_sphere,
    pore_volume,
    solid_angles,
    throat_inscribed_circle,
)
from .network import FACE_NAMES, PoreNetwork
from .tessellation import TessellationError

__all__ = [
    "DEFAULT_CONTACT_GAP",
    "FACE_NAMES",
    "PoreNetwork",
    "TESSELLATIONS",
    "TessellationError",
    "critical_curvature",
    "extract_network",
    "face_open_area",
    "pore_inscribed_sphere",
    "pore_volume",
    "solid_angles",
    "throat_inscribed_circle",
]
