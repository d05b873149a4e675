"""Multistep inflow/outflow (the paper's Fig. 17): the top pores pressurised in stages, an interior pore recorded.

The sample is a periodic grain pack whose fluid is sealed along the last axis
(y in 2D, z in 3D; :mod:`poregas.dem.fluid_mesh`), saturated at 0 Pa. The
domains touching the ``+`` face are reservoirs whose pressure is raised in
``stages`` equal steps of ``stage_pressure``, each held ``stage_duration``
diffusion times ``H^2 / D``; the ``-`` face is impermeable. The grains move
(:class:`poregas.dem.fluid_dem.FluidDEM`, fixed cell, local damping): the
transient pressure gradient pushes them, and they are compressible (Eq. 7,
``grain_bulk_modulus``, applied to the fluid geometry), so a pore's volume
grows with its pressure.

Recorded at an interior pore (the domain nearest mid-depth, ``H/2`` from the
pressurised layer) and at a deep pore (``0.9 H``), every record:

* ``pore_pressure``: its pressure; it follows the boundary pressure with a lag
  (diffusion through the throats) and tends to it at the end of each stage
  (the impermeable bottom makes the steady state uniform);
* ``net_inflow``: the mass flow rate into it through its throats over the
  record's last fluid step, ``sum_j rho(p_mean) C_ij (p_j - p_i)`` of the solved
  pressures (kg/s; per unit thickness in 2D; with water it is a small
  difference of large throat flows, so it is taken from the mass the step
  moved, not recomputed): it rises after each stage's onset and decays to zero;
* ``volume_inflow``: the part of that inflow that fills the pore's volume change at its density,
  ``rho(p) dVp / dt`` over the same step (the rest, ``rho Vp / K_f dp/dt``, raises its pressure). With
  moving grains the pore breathes as its grains rearrange, and the stiff water follows it: at a stage's
  end the inflow is this part alone (the periodic sample's grains, locally damped, still move then);
* ``pore_volume``: its pore volume, growing stage by stage: at a uniform
  pressure p, ``Vp(p) = V_simplex - S (1 - p / (3 K_s))^d`` with S the grain
  sectors in the domain (Eq. 7), plus what the grains' motion gives.

Two samples (``sample``):

* ``periodic`` (default): the grains periodic on every axis, the fluid sealed on the last one, the
  cell fixed. Its total pore volume is the cell's minus the grains' (Eq. 7 alone changes it), so a
  pore can only grow where another shrinks; and the sealed face runs through the pack: the
  reservoir layer's pressure pushes the grains on that face into the impermeable far end (the
  open part of the face's pressure jump acts on nothing), which squeezes it at each stage's onset
  (the interior pore overshoots the boundary pressure) and leaves the recorded pore compacted.
* ``walled``: the paper's set-up. Rigid walls on the last axis, the lower one fixed and
  impermeable, the upper one drained (its domains are the reservoirs) and servo'd at the constant
  TOTAL stress ``confining`` (the sample consolidated dry to it first and let rest drained,
  :mod:`poregas.dem.consolidation`'s sample). Each stage lowers the effective stress by
  ``stage_pressure``: the skeleton swells and the pore volume grows stage by stage while the
  seepage pushes the grains towards the fixed wall. Its storage includes the skeleton's
  ``1 / M`` (M measured by a dry load step of ``stage_pressure``), and with ``viscosity`` left
  out the viscosity is the one that makes a stage last ``steps`` DEM steps.

``layer_pore_volume`` is the storage volume of the free domains within a tenth of the depth of
the recorded pore's (a layer across the sample: one pore's volume follows its few grains'
rearrangements, a layer's the skeleton's strain).

What physics fixes (the tests): the pressure at each stage's end equals the
boundary pressure; the inflow's time integral equals the pore's mass change;
the time to reach half a stage's increment grows with depth as 1D diffusion
with a sealed far face predicts (the ratio between two depths does not depend
on D: :func:`half_rise_time`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any

import numpy as np
from scipy.optimize import brentq

from ..packing.job import _int_at_least
from .control import Control
from .fluid import Fluid
from .fluid_dem import FluidDEM, FluidStep
from .fluid_lab import (
    LabConfig,
    ValueSchedule,
    _set,
    check_options,
    config_record,
    fluid_summary,
    lab_fluid,
    lab_material,
    lab_options,
    lab_packing,
)
from .fluid_mesh import AXES, build_fluid_mesh
from .fluid_network import fluid_geometry, permeability
from .material import critical_time_step
from .simulation import DEMSimulation
from .uniaxial import diffusion_profile

__all__ = ["InflowOutflowConfig", "InflowOutflowResult", "half_rise_time", "inflow_outflow_job", "layer_volume",
           "storage"]

#: Columns of ``inflow_outflow.csv``.
COLUMNS = ("time", "boundary_pressure", "pore_pressure", "net_inflow", "pore_volume", "pore_mass",
           "deep_pore_pressure", "deep_net_inflow", "layer_pore_volume", "volume_inflow", "deep_volume_inflow")
#: The two samples of the test.
SAMPLES = ("periodic", "walled")


@lab_options
@dataclass(frozen=True)
class InflowOutflowConfig(LabConfig):
    """The options of ``poregas dem inflow-outflow`` (SI units), validated on construction naming the option.

    Attributes
    ----------
    bulk_modulus : float
        Fluid K_f (Pa); default water.
    viscosity : float, optional
        Fluid mu (Pa s); default water (1e-3) for the periodic sample, for the walled one the viscosity
        that makes a stage last ``steps`` DEM steps.
    a0, aperture_multiplier : float
        Eq. 9: aperture at zero gap (fraction of the mean radius) and multiplier f.
    grain_bulk_modulus : float
        K_s of Eq. 7 (Pa; quartz 3.6e10).
    stages : int
        Pressure stages (>= 1).
    stage_pressure : float
        Boundary-pressure increment of a stage (Pa, > 0).
    stage_duration : float
        Length of a stage in units of ``H^2 / D`` (D predicted from the measured permeability), > 0.
    steps : int
        Fluid time steps per stage at least (>= records); more when the DEM time step (below the dry and the
        fluid-stiffened limits, :meth:`FluidDEM.fluid_time_step`) needs them: the grains move, so the fluid
        is updated every DEM step.
    records : int
        Records per stage (>= 2).
    young, density, friction, local_damping : float
        Grain material.
    fixed_grains : bool
        Hold the grains (a rigid skeleton): the pore volumes then change by Eq. 7 alone, and the fluid step
        may span many DEM steps.
    sample : {"periodic", "walled"}
        The fixed periodic cell, or the walled sample under a constant total stress (module docstring).
    confining : float
        Walled sample: the total stress on the upper wall (Pa), the dry consolidation's too.
    """

    _command = "dem inflow-outflow"

    dim: int = 2
    n: int = 200
    packing: str | None = None
    mean_radius: float = 5e-4
    seed: int = 0
    bulk_modulus: float = 2.2e9
    viscosity: float | None = None
    a0: float = 0.02
    aperture_multiplier: float = 1.0
    conductance: str = "lubrication"
    kappa: float = 1.0
    grain_bulk_modulus: float = 3.6e10
    stages: int = 3
    stage_pressure: float = 1e6
    stage_duration: float = 3.0
    steps: int = 300
    records: int = 60
    pressure_update: str = "implicit"
    young: float = 1e8
    density: float = 2650.0
    friction: float = 0.5
    local_damping: float = 0.2
    fixed_grains: bool = False
    sample: str = "periodic"
    confining: float = 1e5
    checkpoint_dir: str | None = None
    progress: bool = False

    def __post_init__(self) -> None:
        check_options(self, positive=("stage_pressure", "stage_duration", "confining"),
                      at_least={"stages": 1, "records": 2})
        if self.sample not in SAMPLES:
            raise ValueError(f"--sample: must be one of {', '.join(SAMPLES)}, got {self.sample!r}")
        _set(self, "steps", _int_at_least("steps", self.steps, self.records, " (at least one fluid step per record)"))



@dataclass
class InflowOutflowResult:
    """``table``: the columns of ``inflow_outflow.csv`` (:data:`COLUMNS`); ``info``: the summary."""

    table: dict[str, np.ndarray]
    info: dict

    def summary(self) -> dict:
        """``mass_balance_error, n_grains, n_domains, steps, seconds, pressure_update``, the pores' depths,
        the diffusivity and the stage times."""
        return dict(self.info)


def storage(porosity: float, fluid: Fluid, dim: int) -> float:
    """Storage (1/Pa) of a fixed skeleton of compressible grains: ``phi / K_f + (1 - phi) (d / 3) / K_s``.

    Eq. 7 shrinks a grain's radius by ``p / (3 K_s)``, so its volume (area in 2D) by ``d p / (3 K_s)``; the
    pores gain it. The diffusivity of the 1D solution is ``k / (mu storage)``.
    """
    return porosity / fluid.bulk_modulus + (1.0 - porosity) * (dim / 3.0) / fluid.grain_bulk_modulus


def half_rise_time(depth: float, length: float, diffusivity: float) -> float:
    """Time for the pressure at ``depth`` below a suddenly pressurised face to reach half the step, the far
    face (at ``length``) impermeable (:func:`poregas.dem.uniaxial.diffusion_profile`). ``t D / H^2`` depends
    on ``depth / length`` only, so the ratio of two depths' times does not depend on D."""
    if not 0 < depth <= length:
        raise ValueError(f"half_rise_time: depth must be in (0, {length}], got {depth}")
    scale = length**2 / diffusivity

    def excess(tau: float) -> float:
        return float(diffusion_profile(np.array([depth]), tau * scale, length, diffusivity, 1.0)[0]) - 0.5

    return brentq(excess, 1e-8, 10.0, xtol=1e-12) * scale


class _StagedModel(FluidDEM):
    """:class:`FluidDEM` whose schedule value is the ``+`` face's pressure, recording two chosen pores."""

    def __init__(self, *args, pores: tuple[int, int], targets: np.ndarray, layer: float,
                 control: Control | None = None, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.pores = tuple(int(p) for p in pores)
        self.targets = np.asarray(targets, dtype=float)
        self.layer = float(layer)
        self.control = control or Control()
        self.face = f"{AXES[self.sealed_axis]}+"

    def step(self, value) -> dict:
        """``steps_per_record`` coupled steps with the ``+`` face held at ``value`` (Pa), or a
        :class:`FluidStep` as it is (the drained rest before the stages)."""
        if isinstance(value, FluidStep):
            return super().step(value)
        self.boundary_pressure[self.face] = float(value)
        return super().step(self.control)

    def _pore_now(self, k: int, geo) -> int:
        """The recorded pore k: its first index while the mesh is the first one, else the domain nearest it."""
        if self.state.remeshes == 0:
            return self.pores[k]
        lengths = self.dem.state.lengths
        d = geo.centroid - self.targets[k]
        d -= np.rint(d / lengths) * lengths
        return int(np.argmin(np.einsum("ij,ij->i", d, d)))

    def _step_volumes(self) -> np.ndarray:
        """The recorded pores' volumes in the last coupled step's mass-to-pressure conversion (the grains now, the
        Eq. 7 radii of the pressures before that step; of the pressures now before the first step). O(T) unless
        cached."""
        st, ds = self.state, self.dem.state
        p = st.pressure if st.pressure_prev is None else st.pressure_prev
        return self._geometry(self._mesh, ds.x, ds.lengths, p).volume[list(self.pores)]

    def _coupled_step(self, *args, **kwargs) -> None:
        """FluidDEM's coupled step, keeping the mass each recorded pore gained in it (through its throats) and the
        part of it that fills the pore's volume change at its density."""
        st = self.state
        before, remeshes, v0 = st.mass.copy(), st.remeshes, self._step_volumes()
        super()._coupled_step(*args, **kwargs)
        if st.remeshes == remeshes:
            self._gain = [float(st.mass[i] - before[i]) / self.dt for i in self.pores]
            rho = self.fluid.rho(st.pressure[list(self.pores)])
            self._volume_gain = [float(g) for g in rho * (self._step_volumes() - v0) / self.dt]
        else:  # the pores were renumbered: no rate for this step
            self._gain = self._volume_gain = [math.nan, math.nan]

    def row(self) -> dict:
        """FluidDEM's row plus the boundary pressure and the two pores' pressure, inflow (and its volume part),
        volume and mass (the inflows are NaN once a remesh renumbered the domains: the pores are then followed by
        position)."""
        row = super().row()
        st, ds = self.state, self.dem.state
        geo = self._geometry(self._mesh, ds.x, ds.lengths, st.pressure)
        row["boundary_pressure"] = self.boundary_pressure[self.face]
        for k, prefix in enumerate(("", "deep_")):
            i = self._pore_now(k, geo)
            row[f"{prefix}pore_pressure"] = float(st.pressure[i])
            row[f"{prefix}net_inflow"] = self._gain[k] if st.remeshes == 0 else math.nan
            row[f"{prefix}volume_inflow"] = self._volume_gain[k] if st.remeshes == 0 else math.nan
            if not prefix:
                row["pore_volume"] = float(geo.volume[i])
                row["pore_mass"] = float(st.mass[i])
        row["layer_pore_volume"] = self._layer_volume(geo)
        return row

    def _layer_volume(self, geo) -> float:
        """:func:`layer_volume` of the recorded pore's layer now. O(T)."""
        ax = self.sealed_axis
        fixed, _ = self._reservoirs(self._mesh)
        return layer_volume(geo.centroid[:, ax], geo.volume, ~fixed, self.targets[0][ax], self.layer,
                            None if self.walled else float(self.dem.state.lengths[ax]))


def layer_volume(position: np.ndarray, volume: np.ndarray, free: np.ndarray, centre: float, half_width: float,
                 period: float | None) -> float:
    """Total ``volume`` of the ``free`` domains whose ``position`` (along the sealed axis) is within
    ``half_width`` of ``centre`` (distance taken modulo ``period`` when given). O(T)."""
    d = position - centre
    if period is not None:
        d = d - np.rint(d / period) * period
    return float(volume[(np.abs(d) <= half_width) & free].sum())


def _pick_pore(depth: np.ndarray, volume: np.ndarray, free: np.ndarray, target: float) -> int:
    """The free domain of at least half the median pore volume whose depth is nearest ``target``."""
    ok = free & (volume >= 0.5 * np.median(volume[free]))
    cand = np.flatnonzero(ok)
    return int(cand[np.argmin(np.abs(depth[cand] - target))])


def _walled_sample(config: InflowOutflowConfig, pack) -> tuple[tuple, float, float, int]:
    """The walled sample consolidated dry to ``confining`` (:func:`poregas.dem.consolidation.consolidated_sample`),
    its drained constrained modulus under a step of ``stage_pressure`` and the records of 200 DEM steps a fresh
    simulation of it takes to come to rest: ``((x, r, box), dt, M, rest)``. Cost: three DEM rests."""
    from .consolidation import consolidated_sample, constrained_modulus

    probe = SimpleNamespace(confining=config.confining, load=config.stage_pressure, preload=0.0, young=config.young,
                            density=config.density, friction=config.friction, local_damping=config.local_damping,
                            gauge=0.0)  # no interior strain gauge
    grains, dt = consolidated_sample(probe, pack)  # no overconsolidation cycle
    modulus, rest = constrained_modulus(probe, grains, dt)[:2]
    return grains, dt, modulus, rest


def inflow_outflow_job(config: InflowOutflowConfig | Mapping[str, Any]) -> InflowOutflowResult:
    """Run the multistep inflow/outflow test of these options (pure: writes no file, prints nothing).

    Cost: the pack (walled: its dry consolidation and modulus, three DEM rests), one tessellation and one
    steady solve for the prediction, then ``stages * steps`` coupled steps (the DEM's steps and one implicit
    solve each).
    """
    if not isinstance(config, InflowOutflowConfig):
        config = InflowOutflowConfig.from_options(config)
    pack = lab_packing(config, "inflow-outflow")
    d = pack.dim
    ax = d - 1
    walled = config.sample == "walled"
    material = lab_material(config)
    if walled:
        (x, r, box), dry, modulus, rest = _walled_sample(config, pack)
    else:
        x, r, box = pack.centers, pack.radii, pack.box
        dry, modulus, rest = 0.2 * critical_time_step(pack.radii, material, d), math.inf, 0
    rmean = float(r.mean())
    fluid = config.fluid(rmean)
    L = box.lengths
    # the time scale: steady-flow permeability of the same network and the storage of the skeleton
    mesh = build_fluid_mesh(x, r, box, sealed_axis=ax)
    xa, ra = mesh.points(x, r, L, box.origin) if walled else (x, r)
    geo = fluid_geometry(mesh, xa, L, ra, fluid)
    k = permeability(mesh, geo, L, fluid)["permeability"]
    phi = float(geo.volume.sum() / np.prod(L))
    store = storage(phi, fluid, d) + (0.0 if config.fixed_grains else 1.0 / modulus)
    top = mesh.face_domains[f"{AXES[ax]}+"]
    cy = geo.centroid[:, ax] - box.origin[ax] if walled else np.mod(geo.centroid[:, ax], L[ax])
    h = float(cy[top].mean())  # pressurised layer to the impermeable plane
    depth = h - cy
    free = np.ones(mesh.n_domains, bool)
    free[top] = False
    pores = (_pick_pore(depth, geo.volume, free, 0.5 * h), _pick_pore(depth, geo.volume, free, 0.9 * h))
    probe = FluidDEM(DEMSimulation((x, r, box), material, dt=dry), fluid, sealed_axis=ax, pumped=True)
    probe.prepare()
    limit = min(dry, probe.dt_fluid_limit)
    if walled and config.viscosity is None:
        # the viscosity that makes a stage last `steps` DEM steps of the fluid-limited time step
        fluid = lab_fluid(config, rmean, viscosity=k * config.steps * limit / (config.stage_duration * h**2 * store))
    diff = k / (fluid.viscosity * store)
    t_stage = config.stage_duration * h**2 / diff
    if config.fixed_grains:
        per_record = max(1, math.ceil(config.steps / config.records))
        steps = per_record * config.records
        dt_fluid = t_stage / steps
        grain_steps = max(1, math.ceil(dt_fluid / dry))
        sim = DEMSimulation((x, r, box), material, dt=dt_fluid / grain_steps, fixed=np.ones(len(x), bool))
    else:
        # moving grains feel the undrained fluid spring: one fluid update every DEM step, below both limits
        per_record = max(1, math.ceil(max(config.steps, t_stage / limit) / config.records))
        steps = per_record * config.records
        dt_fluid = t_stage / steps
        grain_steps = 1
        sim = DEMSimulation((x, r, box), material, dt=dt_fluid)
    a = AXES[ax]
    control = Control(wall_stress={f"{a}+": config.confining}) if walled else Control()
    model = _StagedModel(sim, fluid, sealed_axis=ax, boundary_pressure={f"{a}+": 0.0},
                         pressure_update=config.pressure_update, grain_steps=grain_steps,
                         steps_per_record=per_record, pores=pores, targets=geo.centroid[list(pores)],
                         layer=0.1 * h, control=control, total_stress=walled)
    # walled: the fresh simulation's re-settling, drained (every pore at 0: no fluid force), then the stages
    settle = [FluidStep(control, pore_pressure=0.0, coupled_steps=200)] * (rest if not config.fixed_grains else 0)
    values = settle + [config.stage_pressure * (s + 1) for s in range(config.stages) for _ in range(config.records)]
    model.run(ValueSchedule(values), progress=config.progress, checkpoint=config.checkpoint_dir)
    res = model.result
    n0 = len(settle)
    table = {c: np.asarray(res.table[c], dtype=float)[n0:] for c in COLUMNS}
    if n0:
        table["time"] = table["time"] - float(res.table["time"][n0 - 1])
    s = res.summary()
    info = fluid_summary(s, len(x), s["steps"], s["seconds"], config.pressure_update)
    info.update({"dim": d, "coupled_steps": int(s["coupled_steps"]), "grain_steps": grain_steps,
                 "dt": float(sim.dt), "dt_fluid": dt_fluid, "stage_time": t_stage, "stages": config.stages,
                 "stage_pressure": config.stage_pressure, "length": h, "pore": pores[0], "deep_pore": pores[1],
                 "pore_depth": float(depth[pores[0]]), "deep_pore_depth": float(depth[pores[1]]),
                 "diffusivity_predicted": diff, "permeability": k, "porosity": phi, "remeshes": s["remeshes"],
                 "viscosity": fluid.viscosity, "sample": config.sample,
                 "constrained_modulus": modulus if walled else None, "settle_records": n0,
                 "pore_volume_initial": float(geo.volume[pores[0]]),
                 "layer_pore_volume_initial": float(res.table["layer_pore_volume"][n0 - 1]) if n0 else
                 layer_volume(geo.centroid[:, ax], geo.volume, free, float(geo.centroid[pores[0], ax]), 0.1 * h,
                              None if walled else float(L[ax])),
                 "pore_mass_initial": float(fluid.rho(0.0) * geo.volume[pores[0]]),
                 "pore_sector_volume": float(abs(geo.signed_volume[pores[0]]) - geo.pore_volume[pores[0]]),
                 "fixed_grains": config.fixed_grains,
                 "config": config_record(config)})
    return InflowOutflowResult(table=table, info=info)
