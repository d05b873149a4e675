"""Level-set PQS: capillarity-controlled drainage and imbibition on a grid (paper Eq. 2-4).

``psi > 0`` inside grains; ``phi < 0`` in the non-wetting phase (see ``pqs.py``).
"""

from .grid import Grid
from .measures import phase_areas, region_volume, surface_area
from .pqs import PQSParams, PQSSimulation, run_pqs
from .reinit import reinitialize
from .result import CURVE_COLUMNS, PQSResult
from .solid import grain_levelset, image_levelset

__all__ = [
    "CURVE_COLUMNS",
    "Grid",
    "PQSParams",
    "PQSResult",
    "PQSSimulation",
    "grain_levelset",
    "image_levelset",
    "phase_areas",
    "region_volume",
    "reinitialize",
    "run_pqs",
    "surface_area",
]
