"""Isochoric pressurization (the paper's Fig. 15-16): fixed boundaries, the pore pressure ramped in stages.

The sample is a periodic cell consolidated dry to ``confining`` on every axis
and then held fixed (isochoric: no boundary moves). The pore pressure is set
in ``stages`` equal steps up to ``max_pressure``, the same in every pore (a
pump on every pore, :class:`poregas.dem.fluid_dem.FluidStep`), and held for
``records_per_stage`` records at each stage. The grains are compressible
(Eq. 7, applied to the DEM's contact radii: ``r = r0 (1 - p / (3 K_s))``), and
a uniform pressure exerts no net force on a grain, so what the pore pressure
does to the skeleton is to shrink the grains: the contacts relax.

"Wall" stress is the total stress on the loaded axis (the last one): the
contacts' Love-Weber stress plus the pore pressure (what a rigid wall of the
cell would carry). Two materials:

* ``tension``: every touching pair bonded (``bond_tensile`` = ``bond_strength``
  times ``r_mean`` in 2D (per unit thickness) or ``r_mean^2`` in 3D), so the
  relaxing contacts go into tension until their bonds break;
* ``no-tension``: the same grains unbonded, so a contact that relaxes to zero
  opens and the skeleton's stress stops falling.

Expected initial slope (the grain-compressibility correction). A uniform
shrink ``e = dp / (3 K_s)`` of every radius at fixed positions changes every
overlap by ``-e (r_i + r_j)``, as an isotropic dilation ``e`` of the cell at
fixed radii does to first order, so the contact stress on the loaded axis
falls by ``B e`` with ``B = -d sigma_yy / d e`` the skeleton's (drained)
response to an isotropic dilation, and

    d sigma_total / d p = 1 - B / (3 K_s).

``B`` is measured INDEPENDENTLY on the same consolidated sample, dry: the
cell is dilated by ``e`` of the first stage and let come to rest
(``slope_predicted``). While every contact still carries compression both
materials follow that slope; the no-tension material departs once its
contacts open (back to slope 1: the wall carries the fluid alone), the
bonded one keeps it until its bonds break.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .control import Control
from .fluid_dem import FluidDEM, FluidStep
from .fluid_lab import (
    FluidFrames,
    LabConfig,
    ValueSchedule,
    check_options,
    config_record,
    consolidate,
    fluid_summary,
    lab_fluid,
    lab_material,
    lab_options,
    lab_packing,
)
from .material import Material, critical_time_step
from .simulation import DEMSimulation

__all__ = ["IsochoricConfig", "IsochoricResult", "MATERIALS", "isochoric_job"]

#: the two materials of Fig. 16, in the order they are run
MATERIALS = ("tension", "no-tension")


@lab_options
@dataclass(frozen=True)
class IsochoricConfig(LabConfig):
    """The options of ``poregas dem isochoric`` (SI units), validated on construction naming the option.

    Attributes
    ----------
    confining : float
        Dry consolidation stress on every axis before the cell is fixed (Pa).
    max_pressure : float
        Pore pressure of the last stage (Pa).
    stages : int
        Pressure stages after the first at 0 (>= 2).
    records_per_stage : int
        Records held at each stage (the last is the stage's value), >= 1.
    steps_per_record : int
        DEM time steps of a record.
    grain_bulk_modulus : float
        ``K_s`` of Eq. 7 (Pa).
    bond_strength : float
        Tensile bond force of the tension material over ``r_mean^(d-1)`` (Pa).
    young, density, friction, damping : float
        Grain material (``damping`` Cundall's local damping, quasi-static stages).
    bulk_modulus : float
        Fluid K_f (Pa): every pore is pumped, so it sets the fluid's mass only.
    """

    _command = "dem isochoric"

    dim: int = 2
    n: int = 200
    packing: str | None = None
    mean_radius: float = 5e-4
    seed: int = 0
    confining: float = 1e5
    max_pressure: float = 1e6
    stages: int = 10
    records_per_stage: int = 4
    steps_per_record: int = 200
    grain_bulk_modulus: float = 2e8
    bond_strength: float = 1.2e5
    young: float = 1e8
    density: float = 2650.0
    friction: float = 0.5
    damping: float = 0.7
    bulk_modulus: float = 2.2e9
    vtk_dir: str | None = None
    checkpoint_dir: str | None = None
    progress: bool = False

    def __post_init__(self) -> None:
        check_options(self, positive=("confining", "max_pressure"), nonneg=("bond_strength",),
                      at_least={"stages": 2, "records_per_stage": 1, "steps_per_record": 1})



@dataclass
class IsochoricResult:
    """``table``: the columns of ``isochoric.csv`` (``fluid_pressure, wall_stress, broken_bonds, material`` and
    ``effective_stress, coordination, stage``); ``info``: the summary."""

    table: dict[str, np.ndarray]
    info: dict

    def summary(self) -> dict:
        """``mass_balance_error, n_grains, n_domains, steps, seconds, pressure_update, slope_tension,
        slope_no_tension, slope_predicted, dilation_modulus`` ..."""
        return dict(self.info)


def _material(config: IsochoricConfig, rmean: float, bonded: bool) -> Material:
    bond = config.bond_strength * rmean ** (config.dim - 1) if bonded else None
    return lab_material(config, bond_tensile=bond)


def consolidated_cell(config, pack) -> tuple[np.ndarray, np.ndarray, object, float]:
    """The pack consolidated dry to ``config.confining`` on every axis of its periodic cell: (x, r, box, dt)."""
    from ..packing.box import Box

    d = pack.dim
    material = _material(config, float(pack.radii.mean()), False)
    dt = 0.2 * critical_time_step(pack.radii, material, d)
    sim = DEMSimulation(pack, material, dt=dt, steps_per_record=config.steps_per_record)
    axes = "xyz"[:d]
    control = Control(cell_stress={a: config.confining for a in axes})
    consolidate(sim, control, {f"stress_{a}{a}": config.confining for a in axes})
    s = sim.state
    return s.x.copy(), sim.r.copy(), Box(s.lengths.copy(), periodic=True, origin=s.origin.copy()), dt


def dilation_modulus(config, x, r, box, dt, strain: float) -> float:
    """``B = -d sigma_yy / d e``: the dry, bonded sample's response to an isotropic dilation ``strain`` of its
    fixed cell, after coming to rest (the loaded axis is the last). Cost: two DEM rests."""
    d = box.dim
    material = _material(config, float(r.mean()), True)
    sim = DEMSimulation((x, r, box), material, dt=dt, bonds=True, steps_per_record=config.steps_per_record)
    yy = f"stress_{'xyz'[d - 1]}{'xyz'[d - 1]}"
    before = consolidate(sim, Control(), {}, max_records=400)[yy]
    n = config.steps_per_record
    rate = -math.log1p(strain) / (n * dt)  # true extension rate reaching `strain` in one record
    sim.step(Control(n_steps=n, strain_rate={a: rate for a in "xyz"[:d]}))
    after = consolidate(sim, Control(), {}, max_records=400)[yy]
    return float(-(after - before) / strain)


def isochoric_job(config: IsochoricConfig | Mapping[str, Any]) -> IsochoricResult:
    """Run the isochoric pressurization test of these options for both materials (pure unless ``vtk_dir``).

    Cost: the consolidation, the dilation measurement, and per material ``(stages + 1) records_per_stage``
    records of ``steps_per_record`` DEM steps with one geometry and force update every 10 DEM steps.
    """
    if not isinstance(config, IsochoricConfig):
        config = IsochoricConfig.from_options(config)
    pack = lab_packing(config, "isochoric")
    d = pack.dim
    yy = f"{'xyz'[d - 1]}{'xyz'[d - 1]}"
    x, r, box, dt = consolidated_cell(config, pack)
    rmean = float(r.mean())
    dp = config.max_pressure / config.stages
    pressures = [k * dp for k in range(config.stages + 1)]
    b = dilation_modulus(config, x, r, box, dt, dp / (3.0 * config.grain_bulk_modulus))
    fluid = lab_fluid(config, rmean)
    grain_steps = 10
    per_record = max(1, config.steps_per_record // grain_steps)
    cols: dict[str, list] = {k: [] for k in ("material", "stage", "fluid_pressure", "wall_stress",
                                             "effective_stress", "broken_bonds", "coordination")}
    slopes, mb, seconds, steps, n_domains = {}, [], 0.0, 0, 0
    for name in MATERIALS:
        bonded = name == "tension"
        sim = DEMSimulation((x, r, box), _material(config, rmean, bonded), dt=dt, bonds=bonded)
        model = FluidDEM(sim, fluid, grain_steps=grain_steps, steps_per_record=per_record,
                         compressible_grains=True, pumped=True)
        values = [FluidStep(Control(), p) for p in pressures for _ in range(config.records_per_stage)]
        ck = None if config.checkpoint_dir is None else f"{config.checkpoint_dir}/{name}"
        frames = None if config.vtk_dir is None else FluidFrames(config.vtk_dir, prefix=f"{name}_")
        for _ in model.iterate(ValueSchedule(values), checkpoint=ck):
            if frames is not None and len(model.state.rows) % config.records_per_stage == 0:
                frames.add(model)
        res = model.conclude()
        rows = model.state.rows  # every row, those of a resumed run's earlier part too
        last = [rows[k] for k in range(config.records_per_stage - 1, len(rows), config.records_per_stage)]
        broken_before = 0
        for k, row in enumerate(last):
            cols["material"].append(name)
            cols["stage"].append(k)
            cols["fluid_pressure"].append(pressures[k])
            cols["wall_stress"].append(row[f"total_stress_{yy}"])
            cols["effective_stress"].append(row[f"stress_{yy}"])
            cols["broken_bonds"].append(int(row["broken_bonds"]) - broken_before)
            broken_before = int(row["broken_bonds"])
            cols["coordination"].append(row["coordination"])
        ws = np.array([row[f"total_stress_{yy}"] for row in last])
        slopes[name] = float((ws[1] - ws[0]) / (pressures[1] - pressures[0]))
        s = res.summary()
        mb.append(abs(s["mass_balance_error"]))
        seconds += s["seconds"]
        steps += s["steps"]
        n_domains = s["n_domains"]
    table = {k: np.array(v) for k, v in cols.items()}
    # every pore is held at its stage pressure (pumped): neither pressure update runs
    info = fluid_summary({"mass_balance_error": max(mb), "n_domains": n_domains}, len(x), steps, seconds, "pumped")
    info.update({"dim": d, "slope_tension": slopes["tension"], "slope_no_tension": slopes["no-tension"],
                 "slope_predicted": 1.0 - b / (3.0 * config.grain_bulk_modulus), "dilation_modulus": b,
                 "confining": config.confining, "max_pressure": config.max_pressure,
                 "grain_bulk_modulus": config.grain_bulk_modulus,
                 "total_broken_bonds": int(table["broken_bonds"][table["material"] == "tension"].sum()),
                 "config": config_record(config)})
    return IsochoricResult(table=table, info=info)
