"""The public names of :mod:`poregas.dem`."""

import importlib

import poregas.dem as dem

LAB_AND_FLUID = ("TriaxialConfig", "TriaxialResult", "TriaxialSchedule", "triaxial_job", "run_triaxial",
                 "friction_angle_deg", "dem_compaction", "coordination_number", "CompactionResult", "Fluid",
                 "FluidDEM", "FluidDEMResult", "FluidDEMState", "FluidMesh", "build_fluid_mesh", "fluid_geometry",
                 "fluid_forces", "permeability", "UniaxialConfig", "UniaxialResult", "uniaxial_job")


def test_package_exports_the_lab_test_and_fluid_names():
    for name in LAB_AND_FLUID:
        assert name in dem.__all__, name
        assert getattr(dem, name) is not None


def test_every_exported_name_is_defined_in_a_dem_module():
    for name in dem.__all__:
        obj = getattr(dem, name)
        module = getattr(obj, "__module__", None)
        if module is not None:  # constants (MAX_OVERLAP) have none
            assert module.startswith("poregas.dem."), (name, module)
            assert getattr(importlib.import_module(module), name) is obj
