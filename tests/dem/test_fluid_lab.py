"""The options the DEM-fluid lab tests share: one check, one Fluid, one Material, one docstring entry each."""

import math
import re
from dataclasses import fields

import pytest

from poregas.dem.consolidation import ConsolidationConfig
from poregas.dem.fluid import Fluid
from poregas.dem.fluid_lab import OPTION_DOCS, config_record, lab_fluid, lab_material
from poregas.dem.inflow_outflow import InflowOutflowConfig
from poregas.dem.isochoric import IsochoricConfig
from poregas.dem.material import Material
from poregas.dem.uniaxial import UniaxialConfig

CONFIGS = (UniaxialConfig, IsochoricConfig, ConsolidationConfig, InflowOutflowConfig)
R = 4e-4


def test_lab_fluid_is_each_tests_own_fluid():
    u = UniaxialConfig(a0=0.03, aperture_multiplier=2.0, conductance="paper", kappa=3.0, viscosity=2e-3)
    assert lab_fluid(u, R) == Fluid(bulk_modulus=2.2e9, viscosity=2e-3, kappa=3.0, a0=0.03 * R, f=2.0,
                                    conductance="paper")
    assert lab_fluid(InflowOutflowConfig(), R) == Fluid(bulk_modulus=2.2e9, viscosity=1e-3, kappa=1.0, a0=0.02 * R,
                                                        f=1.0, conductance="lubrication", grain_bulk_modulus=3.6e10)
    # isochoric has no a0 option: the lab default 0.02 mean radii, lubrication throats, Fluid's viscosity
    assert lab_fluid(IsochoricConfig(), R) == Fluid(bulk_modulus=2.2e9, a0=0.02 * R, conductance="lubrication",
                                                    grain_bulk_modulus=2e8)
    c = ConsolidationConfig(viscosity=5.0)
    assert lab_fluid(c, R, viscosity=None).viscosity == Fluid().viscosity  # None: Fluid's default
    assert lab_fluid(c, R, viscosity=7.0) == Fluid(bulk_modulus=2e7, viscosity=7.0, a0=0.02 * R,
                                                   conductance="lubrication")
    assert math.isinf(lab_fluid(UniaxialConfig(), R).grain_bulk_modulus)


def test_lab_material_takes_the_options_a_test_has():
    assert lab_material(UniaxialConfig(young=2e8)) == Material(density=2650.0, young=2e8)
    assert lab_material(IsochoricConfig(damping=0.3), bond_tensile=5.0) == Material(
        density=2650.0, young=1e8, friction=0.5, local_damping=0.3, bond_tensile=5.0)
    assert lab_material(InflowOutflowConfig()) == Material(density=2650.0, young=1e8, friction=0.5,
                                                           local_damping=0.2)


@pytest.mark.parametrize("cls", CONFIGS)
def test_every_option_is_documented_once_and_shared_ones_by_the_shared_text(cls):
    names = [n for m in re.finditer(r"^    (\w+(?:, \w+)*) :", cls.__doc__, re.MULTILINE) for n in m.group(1).split(", ")]
    assert sorted(names) == sorted(f.name for f in fields(cls))
    for name in set(names) & set(OPTION_DOCS):
        entry = "\n".join("    " + line for line in OPTION_DOCS[name].split("\n"))
        assert entry in cls.__doc__


@pytest.mark.parametrize("cls", CONFIGS)
@pytest.mark.parametrize(("options", "message"), [
    ({"young": 0.0}, "--young: must be a positive number, got 0.0"),
    ({"dim": 4}, "--dim: must be 2 or 3, got 4"),
    ({"n": 10}, "--n: must be >= 16, got 10"),
    ({"seed": -1}, "--seed: must be >= 0 (seeds are non-negative integers), got -1"),
    ({"packing": ""}, "--packing: must be a file name, got ''"),
    ({"progress": 1}, "--progress: must be true or false, got 1"),
])
def test_shared_options_are_refused_alike_by_every_test(cls, options, message):
    with pytest.raises((TypeError, ValueError), match=re.escape(message)):
        cls.from_options(options)


def test_summary_config_keeps_the_field_order_without_run_options():
    rec = config_record(UniaxialConfig(vtk_dir="v", checkpoint_dir="c", progress=True))
    assert list(rec) == [f.name for f in fields(UniaxialConfig) if f.name not in ("vtk_dir", "checkpoint_dir",
                                                                                  "progress")]
