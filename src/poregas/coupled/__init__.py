"""PQS drainage coupled with grain displacement (the paper's fifth model, Fig. 6 and 22-25).

After every converged PQS drainage step the grains touching the gas are pushed
along the integral of the gas phase's normal over their gas-wetted surface,
``s = 4 r (1 - r) C f`` (steps 1-3), unless they would come closer to another
grain than 0.8 of the radii sum (step 4); psi is rebuilt around the moved
grains and the PQS carries on from the current interface.
"""

from .displacement import GrainForces, apply_moves, gas_forces, surface_normals
from .job import COUPLE_GEOMETRIES, CoupleConfig, CoupleJobResult, couple_job, finney_section, triangular_offset
from .model import CoupledPQS, CoupledState
from .result import CoupledResult, throat_gaps

__all__ = ["COUPLE_GEOMETRIES", "CoupleConfig", "CoupleJobResult", "CoupledPQS", "CoupledResult", "CoupledState", "GrainForces", "apply_moves", "couple_job", "finney_section", "gas_forces",
           "surface_normals", "throat_gaps", "triangular_offset"]
