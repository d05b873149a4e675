"""Level-set PQS: capillarity-controlled drainage and imbibition on a grid (paper Eq. 2-4).

``psi > 0`` inside grains; ``phi < 0`` in the non-wetting phase (see ``pqs.py``).
"""

from .domain import Solid
from .grid import Grid
from .job import PQSConfig, PQSJobResult, pqs_job
from .ladder import CurvatureLadder
from .measures import phase_areas, region_volume, surface_area
from .morphological import MorphologicalDrainage, run_morphological
from .pqs import PQSParams, PQSSimulation, run_pqs
from .reinit import reinitialize
from .result import CURVE_COLUMNS, PQSResult
from .solid import grain_levelset, image_levelset
from .state import PQSState
from .throats_job import ThroatsConfig, ThroatsJobResult, throats_job

__all__ = [
    "CURVE_COLUMNS",
    "CurvatureLadder",
    "Grid",
    "MorphologicalDrainage",
    "PQSConfig",
    "PQSJobResult",
    "PQSParams",
    "PQSResult",
    "PQSSimulation",
    "PQSState",
    "Solid",
    "ThroatsConfig",
    "ThroatsJobResult",
    "grain_levelset",
    "image_levelset",
    "phase_areas",
    "pqs_job",
    "region_volume",
    "reinitialize",
    "run_morphological",
    "run_pqs",
    "surface_area",
    "throats_job",
]
