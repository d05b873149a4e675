"""Discrete element grain mechanics: 2D disks and 3D spheres, contacts, bonds, walls, periodic cell, stress.

The engine (material, grains, contacts, control, simulation, stress), the lab
tests built on it (triaxial / biaxial compression, packing by DEM compaction)
and the pore-fluid coupling (fluid mesh and network, fluid forces, the coupled
model, the uniaxial, isochoric and consolidation tests).

>>> from poregas.dem import Material, DEMSimulation, Control
"""

from .compaction import CompactionResult, coordination_number, dem_compaction
from .consolidation import ConsolidationConfig, ConsolidationResult, consolidation_job, terzaghi_degree
from .consolidation_gauge import terzaghi_gauge_degree
from .consolidation_kick import carries_load
from .contacts import BrokenBonds, Contacts
from .control import Control
from .fluid import Fluid
from .fluid_dem import FluidDEM, FluidDEMResult, FluidDEMState, FluidStep
from .fluid_forces import fluid_forces
from .fluid_mesh import FluidMesh, build_fluid_mesh
from .fluid_network import fluid_geometry, permeability
from .grains import MAX_OVERLAP, Grains, as_grains, spatial_order
from .isochoric import IsochoricConfig, IsochoricResult, isochoric_job
from .job import TriaxialConfig, triaxial_job
from .material import Material, critical_time_step, grain_inertia, grain_mass, grain_time_steps, scaled_masses
from .simulation import DEMInstability, DEMResult, DEMSimulation, DEMState
from .stress import love_weber_stress
from .triaxial import TriaxialResult, TriaxialSchedule, friction_angle_deg, peak, run_triaxial
from .uniaxial import UniaxialConfig, UniaxialResult, uniaxial_job

__all__ = [
    "MAX_OVERLAP",
    "BrokenBonds",
    "CompactionResult",
    "ConsolidationConfig",
    "ConsolidationResult",
    "Contacts",
    "Control",
    "DEMInstability",
    "DEMResult",
    "DEMSimulation",
    "DEMState",
    "Fluid",
    "FluidDEM",
    "FluidDEMResult",
    "FluidDEMState",
    "FluidMesh",
    "FluidStep",
    "Grains",
    "IsochoricConfig",
    "IsochoricResult",
    "Material",
    "TriaxialConfig",
    "TriaxialResult",
    "TriaxialSchedule",
    "UniaxialConfig",
    "UniaxialResult",
    "as_grains",
    "build_fluid_mesh",
    "carries_load",
    "consolidation_job",
    "coordination_number",
    "critical_time_step",
    "dem_compaction",
    "fluid_forces",
    "fluid_geometry",
    "friction_angle_deg",
    "grain_inertia",
    "grain_mass",
    "grain_time_steps",
    "isochoric_job",
    "love_weber_stress",
    "peak",
    "permeability",
    "run_triaxial",
    "scaled_masses",
    "spatial_order",
    "terzaghi_degree",
    "terzaghi_gauge_degree",
    "triaxial_job",
    "uniaxial_job",
]
