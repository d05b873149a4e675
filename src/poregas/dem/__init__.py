"""Discrete element grain mechanics: 2D disks and 3D spheres, contacts, bonds, walls, periodic cell, stress.

>>> from poregas.dem import Material, DEMSimulation, Control
"""

from .contacts import BrokenBonds, Contacts
from .control import Control
from .grains import MAX_OVERLAP, Grains, as_grains, spatial_order
from .material import Material, critical_time_step, grain_inertia, grain_mass
from .simulation import DEMInstability, DEMResult, DEMSimulation, DEMState
from .stress import love_weber_stress

__all__ = [
    "MAX_OVERLAP",
    "BrokenBonds",
    "Contacts",
    "Control",
    "DEMInstability",
    "DEMResult",
    "DEMSimulation",
    "DEMState",
    "Grains",
    "Material",
    "as_grains",
    "critical_time_step",
    "grain_inertia",
    "grain_mass",
    "love_weber_stress",
    "spatial_order",
]
