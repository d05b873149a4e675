"""Drained consolidation (the paper's Fig. 19): a load step on a saturated sample drained at the top.

The sample: a periodic pack walled on its last axis (y in 2D, z in 3D; the
lateral axes stay periodic, :func:`poregas.dem.fluid_lab.walled_sample`),
consolidated dry to ``confining`` (servo on the upper wall and the lateral
cell), then held laterally (oedometric: the lateral length is fixed) and
overconsolidated as a lab sample is: taken dry to ``confining + preload *
load`` and back to ``confining``, so that the test's step is a reload (a
first loading rearranges the grains, plastic and path-dependent; on the
reload a slow dry ramp and the sudden step give the same modulus to 0.5 % at
100 disks, Terzaghi's elastic skeleton). The
fluid domains are closed against the walls (:mod:`poregas.dem.fluid_mesh`);
the upper wall is drained (its domains held at 0), the lower one
impermeable. At time 0 the TOTAL stress on the upper wall steps from
``confining`` to ``confining + load`` (a servo on contacts plus the fluid's
push on the wall, :class:`poregas.dem.fluid_dem.FluidDEM` ``total_stress``)
and is held; the excess pore pressure the step raises drains out through the
top while the sample settles. The settlement is that of the grains touching
the upper wall (their mean height above the lower wall): the wall's own
contacts lie in the drained layer and settle at once, 10-20 % of the wall's
settlement at 100 disks (the lab's bedding error; the wall's settlement is
the table's ``wall_settlement``).

Terzaghi's 1D theory with a compressible fluid and incompressible grains:
the excess pressure obeys ``du/dt = c_v d2u/dz2`` with

    c_v = k / (mu (1/M + n/K_f)),

``k`` the permeability, ``M`` the drained constrained modulus and ``n`` the
porosity; the undrained (instant) strain is ``load / (M + K_f/n)`` and the
final one ``load / M``, so the degree of consolidation from the settlement s,

    U = (s - s_0) / (s_inf - s_0),   s_0 = H load / (M + K_f / n),   s_inf = H load / M,

follows ``U(T_v) = 1 - sum_m 2/M_m^2 exp(-M_m^2 T_v)``, ``M_m = (2m + 1) pi / 2``,
``T_v = c_v t / H_dr^2`` (``T_v50 = 0.197``, ``T_v90 = 0.848``). Every input is
measured INDEPENDENTLY of the transient on the same consolidated sample:
``k`` by steady-flow solves between the two walls (both drained,
:func:`poregas.dem.fluid_network.permeability`) on the dry sample before and
after the step (their geometric mean: compaction closes throats), ``M`` by the
same load step on the dry sample (``load / strain`` once at rest, the strain of the same grains), ``n`` from
the pore volumes, and ``H_dr`` is the distance from the drained layer (the domains on
the upper wall) to the impermeable wall.

The fluid forces on the grains are held over a fluid step (``grain_steps``
DEM steps), a lagged spring of stiffness about ``K_f A^2 / V``: the fluid
step is kept within :meth:`~poregas.dem.fluid_dem.FluidDEM.fluid_time_step`
(``grain_steps`` lowered to fit; at the default ``bulk_modulus`` it is 1).
Beyond it the grains jiggle and the sample creeps on (100 disks with a fluid
step 9x the limit settled 2-10x its drained settlement). Within the limit a sample whose dry contact network
carries the step only in a fragile state still settles on (2-D seed 2 of 100 disks: 14x): the fluid forces
disturb it and it gives way; :func:`poregas.dem.consolidation_kick.carries_load` tells such a sample from one
that carries its load. The first
``T_v`` after the step is inertial: the load crosses the sample as a damped
wave (a period ``4 H / sqrt((M + K_f / n) / (rho_s (1 - n)))``, the summary's
``wave_period``, about 300 DEM steps at 100 disks), so Terzaghi's curve is followed once that is short against ``t``.

Where a small sample departs from this homogeneous Terzaghi (``ConsolidationConfig(profile_bins=...)`` records
the isochrones, :attr:`ConsolidationResult.isochrones`, beside :func:`terzaghi_excess_pressure`): the grain layer
next to the flat drained wall is looser than the bulk (its pore volume per slab about twice the interior's),
its throats wider (Eq. 9, the conductance growing as ``a^3`` or ``a^4``), so the domains down to about one grain
diameter below the drained layer stay near zero excess pressure from the first wave transit on: the effective
drained face lies ``delta`` below the drained domains' centroids (least-squares ``delta`` of the isochrones
over ``0.05 < T_v < 0.5``: 0.13-0.21 ``H_dr`` for 3-D 100 spheres, 4.6 layers; -0.01-0.06 for 2-D 64 disks;
0.01-0.08 for 256 disks), and the skeleton above that face settles at once. ``U`` so runs ahead of Terzaghi by
about that layer's share of the settlement until the consolidation front has passed it. In 2-D the offset falls
with the number of grain rows (the issue's 0.10 met at 16 rows); in 3-D it does not: a tall sample (``aspect``
4, 300 spheres, 16 layers, 48,000 steps) gives 0.162-0.286 over seeds 1-4 against 0.155-0.196 at 100 spheres
(4.6 layers). There the skeleton is not homogeneous: in the dry load step the three slabs of sixteen next to
each wall take 27-58 % (top, with the gauge grains) and 23-52 % (bottom) of the gauge's settlement, the ten
interior slabs 19-34 % (their strain 0.30-0.53 of the sample's mean: the interior is 2-3 times stiffer than
``M``), and the larger the top zone's share the larger the seed's error. ``U`` gains most of its lead during
the load's first wave transit (from 0.05-0.13 at ``T_v`` 0.0045 to 0.29-0.39 by 0.014, the impermeable wall's
total stress overshooting to 1.035-1.047 of the applied) and then closes in; the late (``0.3 < T_v < 1.2``) mean
excess pressure decays at 1.21, 1.10, 0.91, 0.94 times Terzaghi's first-mode rate. A fluid stiff enough for Skempton's ``B`` near 1 does not remove it (3-D 100 spheres, seed
2: ``K_f`` 2e7, ``B`` 0.82, largest ``|U - U_T|`` 0.196; ``K_f`` 2e8, ``B`` 0.98, 0.153), so it is not the
compressible fluid's undrained settlement, which ``s_0`` accounts for: just after the first transit
(``T_v = 0.02``) the deepest slab's excess pressure over the lower wall's total-stress increment is ``B`` to
0.2-2 % (2-D 64 and 256 disks, 3-D 100 spheres, ``B`` 0.78-0.98).

The interior gauge (``gauge``, :mod:`poregas.dem.consolidation_gauge`) measures as a laboratory's internal strain
gauge does: the strain between two grain layers away from the walls, its own ``M_g`` (the same dry step), ``k_g``
and ``n_g`` (the same steady solves), against Terzaghi's series averaged over the gauge's depths, ``H_dr`` the
whole layer's. On the tall 3-D sample (``gauge=0.2``: layers at 0.2 and 0.8 of the height, 15-21 grains each,
depths 0.19-0.80 ``H_dr``) it does not meet the issue's 0.10 either: 0.306, 0.106, 0.224, 0.115 on seeds 1-4
(over ``T_v > 0.05``: 0.306, 0.069, 0.224, 0.040). ``M_g`` is 1.50-2.45 times ``M`` (``k_g`` 0.91-0.94 of ``k``),
but the interior's strain in the coupled run is not the dry step's: at ``T_v = 1.5`` ``U_g`` is 0.70, 0.92, 0.83,
0.97 against Terzaghi's 0.98, while the whole sample's strain ends where the dry step's does (its final ``U``
within 0.09 of Terzaghi's). The grains' rearrangements move strain between the wall zones and the interior with
the loading path (the dry step's sudden load against the fluid's gradual transfer), so a sub-layer's dry modulus
does not carry over at 16 layers; other gauge heights (0.1-0.35, and a least-squares strain over every grain
between them, post hoc from the same runs) give 0.10-0.92, none within 0.10 on all four seeds.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..packing.box import Box
from ..packing.job import _int_at_least
from .consolidation_gauge import gauge_fields, gauge_layers, gauge_length, gauge_properties
from .control import Control
from .fluid_dem import FluidDEM, FluidStep
from .fluid_lab import (
    FluidFrames,
    LabConfig,
    ValueSchedule,
    _set,
    check_options,
    config_record,
    consolidate,
    fluid_summary,
    lab_fluid,
    lab_material,
    lab_options,
    lab_packing,
    walled_sample,
)
from .fluid_mesh import AXES, build_fluid_mesh
from .fluid_network import fluid_geometry, permeability
from .material import Material, critical_time_step
from .simulation import DEMSimulation

__all__ = [
    "ConsolidationConfig",
    "ConsolidationResult",
    "consolidation_job",
    "terzaghi_degree",
    "terzaghi_excess_pressure",
]

#: Largest grain-grain or grain-wall overlap (fraction of the smaller radius) accepted when a DEM state of this test
#: is carried into a fresh simulation: the state came to rest under the confining stress, where a grain on a strong
#: force chain at the wall overlaps it by more than a starting pack may (0.055 at 1,000 spheres under 1e5 Pa).
CARRIED_OVERLAP = 0.2


def terzaghi_degree(tv: np.ndarray, terms: int = 200) -> np.ndarray:
    """Terzaghi's average degree of consolidation ``U(T_v)`` (series of ``terms``; exact to 1e-12 for
    ``T_v >= 1e-4``)."""
    tv = np.atleast_1d(np.asarray(tv, dtype=float))
    m = (2 * np.arange(terms) + 1) * math.pi / 2
    return 1.0 - (2.0 / m**2 * np.exp(-np.outer(tv, m**2))).sum(axis=1)


def terzaghi_excess_pressure(depth: np.ndarray, tv: float, terms: int = 400) -> np.ndarray:
    """Terzaghi's isochrone: excess pressure over its initial value at ``depth`` (fractions of the drainage length
    below the drained face, 0 to 1: the impermeable face) and time factor ``tv`` > 0,
    ``sum_m 2 / M_m sin(M_m depth) exp(-M_m^2 T_v)``. Its depth average is ``1 - U(T_v)``. O(terms len(depth))."""
    m = (2 * np.arange(terms) + 1) * math.pi / 2
    z = np.atleast_1d(np.asarray(depth, dtype=float))
    return (2.0 / m * np.sin(np.outer(z, m)) * np.exp(-(m**2) * tv)).sum(axis=1)


@lab_options
@dataclass(frozen=True)
class ConsolidationConfig(LabConfig):
    """The options of ``poregas dem consolidation`` (SI units), validated on construction naming the option.

    Attributes
    ----------
    confining : float
        Dry consolidation stress (Pa) before the load step.
    load : float
        Total-stress step on the upper wall (Pa).
    preload : float
        Overconsolidation: the dry sample is first loaded oedometrically to ``confining + preload * load`` and
        unloaded to ``confining`` (>= 0; 0: no cycle), so the test's step is a reload of an overconsolidated
        sample (overconsolidation ratio ``1 + preload * load / confining``).
    bulk_modulus : float
        Fluid K_f (Pa); default 2e7, a compressible pore fluid, so the fluid's undrained stiffening of the
        grains leaves the DEM's time step about the dry one.
    viscosity : float, optional
        Fluid viscosity (Pa s); default: the one that makes ``T_v = duration`` in ``steps`` DEM steps.
    a0 : float
        Eq. 9 aperture at zero gap, in mean radii.
    duration : float
        Run length as ``T_v`` (> 0).
    steps : int
        DEM time steps to ``T_v = duration`` when ``viscosity`` is not given.
    records : int
        Records, spaced logarithmically in time from ``T_v = 1e-3`` (>= 4).
    grain_steps : int
        DEM steps per fluid step at most: fewer when the fluid step would pass the fluid's time-step limit.
    throat_update_every : int
        Coupled steps between evaluations of the throats' conductances, the fluid-force weights and the
        implicit factor (:class:`~poregas.dem.fluid_dem.FluidDEM`; 1: every step, 0: at a remesh only).
    profile_bins : int
        Slabs of the width-averaged excess-pressure isochrones recorded with every record
        (:attr:`ConsolidationResult.isochrones`; 0: none).
    gauge : float
        Interior strain gauge (:mod:`poregas.dem.consolidation_gauge`): the grain layers at heights ``gauge`` and
        ``1 - gauge`` of the wall spacing (0: none; ``0 < gauge < 0.5``); the summary's and table's ``gauge_``
        fields hold its ``U_g`` against Terzaghi's sub-layer series with its own ``c_v``, and ``duration`` and
        ``steps`` then count in the gauge's ``T_v``. Not with ``checkpoint_dir`` resumed mid-run.
    aspect : float
        Height (loaded axis) over the lateral width of the generated periodic pack (> 0; 1: a cube): a tall
        sample has many grain layers for few grains (:func:`~poregas.packing.generate_packing`'s ``aspect``).
        Not with ``packing`` (a file keeps its box).
    young, density, friction, damping : float
        Grain material (``damping`` Cundall's local damping).
    """

    _command = "dem consolidation"

    dim: int = 2
    n: int = 200
    packing: str | None = None
    mean_radius: float = 5e-4
    seed: int = 0
    confining: float = 1e5
    load: float = 2e4
    preload: float = 2.0
    bulk_modulus: float = 2e7
    viscosity: float | None = None
    a0: float = 0.02
    duration: float = 1.5
    steps: int = 40_000
    records: int = 40
    grain_steps: int = 4
    throat_update_every: int = 1
    pressure_update: str = "implicit"
    profile_bins: int = 0
    gauge: float = 0.0
    aspect: float = 1.0
    young: float = 1e8
    density: float = 2650.0
    friction: float = 0.5
    damping: float = 0.7
    vtk_dir: str | None = None
    checkpoint_dir: str | None = None
    progress: bool = False

    def __post_init__(self) -> None:
        check_options(
            self,
            positive=("confining", "load", "a0", "duration", "aspect"),
            nonneg=("preload",),
            at_least={"records": 4, "grain_steps": 1, "throat_update_every": 0, "profile_bins": 0},
        )
        _set(
            self,
            "steps",
            _int_at_least("steps", self.steps, self.records * self.grain_steps, " (a fluid step per record at least)"),
        )
        if not 0 <= self.gauge < 0.5:
            raise ValueError(
                f"--gauge: must be 0 (none) or between 0 and 0.5 (a fraction of the height), got {self.gauge!r}"
            )
        if self.aspect != 1 and self.packing is not None:
            raise ValueError(f"--aspect: shapes a generated pack; --packing {self.packing} keeps its own box")


@dataclass
class ConsolidationResult:
    """``table``: the columns of ``consolidation.csv`` (``time, degree_of_consolidation, settlement,
    total_stress, effective_stress, mean_excess_pressure`` and ``strain, bottom_total_stress, time_factor,
    terzaghi``); ``info``: the summary. ``effective_stress`` is the contacts' Love-Weber stress on the loaded
    axis (the sample's mean), ``mean_excess_pressure`` the volume-weighted mean pore pressure, so that
    ``effective_stress + mean_excess_pressure`` is the total stress of the sample (equilibrium).
    ``isochrones`` (with ``profile_bins``): ``time_factor`` (records,), ``depth`` and ``excess_pressure``
    (records, bins): each slab's volume-weighted mean distance below the drained layer (the upper wall's domains)
    in drainage lengths and its mean excess pressure over the load (NaN for an empty slab); else None."""

    table: dict[str, np.ndarray]
    info: dict
    isochrones: dict[str, np.ndarray] | None = None

    def summary(self) -> dict:
        """``mass_balance_error, n_grains, n_domains, steps, seconds, pressure_update, cv_predicted,
        drainage_length, permeability, constrained_modulus, porosity, max_u_error`` ..."""
        return dict(self.info)


def _material(config: ConsolidationConfig) -> Material:
    return lab_material(config)


def _carried(grains: tuple, material: Material, dt: float, **options) -> DEMSimulation:
    """A DEM simulation of a state this test brought to rest (overlaps up to :data:`CARRIED_OVERLAP`)."""
    return DEMSimulation(grains, material, dt=dt, max_overlap=CARRIED_OVERLAP, **options)


def consolidation_packing(config: ConsolidationConfig):
    """The test's periodic starting pack: :func:`~poregas.dem.fluid_lab.lab_packing`, or with ``aspect != 1`` a
    jammed pack of ``n`` grains in a box ``aspect`` times taller (loaded axis) than wide; ValueError naming
    ``--aspect`` for a box too narrow for its grains. Cost: the pack's generation or reading."""
    if config.aspect == 1:
        return lab_packing(config, "consolidation")
    from ..packing import generate_packing

    shape = (1.0,) * (config.dim - 1) + (float(config.aspect),)
    try:
        return generate_packing(
            config.n, dim=config.dim, mean_radius=config.mean_radius, seed=config.seed, aspect=shape
        )
    except ValueError as exc:
        raise ValueError(f"--aspect: {exc}") from None


def consolidated_sample(config: ConsolidationConfig, pack) -> tuple[tuple, float]:
    """The walled sample consolidated dry to ``confining`` and let come to rest with its lateral length held,
    then (``preload > 0``) loaded oedometrically to ``confining + preload * load`` and unloaded to ``confining``:
    ``((x, r, box), dt)``. Cost: two DEM rests, two more with the preload."""
    d = pack.dim
    ax = d - 1
    sample = walled_sample(pack, ax)
    material = _material(config)
    dt = 0.2 * critical_time_step(sample.radii, material, d)
    top = f"{AXES[ax]}+"
    sim = DEMSimulation(sample, material, dt=dt, steps_per_record=200)
    lateral = {AXES[a]: config.confining for a in range(d) if a != ax}
    consolidate(
        sim,
        Control(wall_stress={top: config.confining}, cell_stress=lateral),
        {f"wall_stress_{top}": config.confining, **{f"stress_{a}{a}": v for a, v in lateral.items()}},
    )
    s = sim.state
    box = Box(s.lengths.copy(), periodic=sim.box.periodic.copy(), origin=s.origin.copy())
    rest = _carried((s.x.copy(), sim.r.copy(), box), material, dt, steps_per_record=200)
    consolidate(rest, Control(wall_stress={top: config.confining}), {f"wall_stress_{top}": config.confining})
    if config.preload > 0:
        peak = config.confining + config.preload * config.load
        consolidate(rest, Control(wall_stress={top: peak}), {f"wall_stress_{top}": peak})
        consolidate(rest, Control(wall_stress={top: config.confining}), {f"wall_stress_{top}": config.confining})
    s = rest.state
    return (s.x.copy(), rest.r.copy(), Box(s.lengths.copy(), periodic=box.periodic, origin=s.origin.copy())), dt


def top_grains(x: np.ndarray, r: np.ndarray, box) -> np.ndarray:
    """Indices of the grains touching (overlapping) the upper wall of a walled sample (``box`` a Box or a DEM
    state). O(N)."""
    ax = x.shape[1] - 1
    ids = np.flatnonzero(x[:, ax] + r > box.origin[ax] + box.lengths[ax])
    if not len(ids):
        raise ValueError("consolidation: no grain touches the upper wall")
    return ids


def level(x: np.ndarray, ids: np.ndarray, box) -> float:
    """Mean height of grains ``ids`` above the lower wall (``box`` a Box or a DEM state). O(len(ids))."""
    ax = x.shape[1] - 1
    return float(x[ids, ax].mean() - box.origin[ax])


def dry_rest(config: ConsolidationConfig, grains: tuple, dt: float) -> tuple[DEMSimulation, np.ndarray, float]:
    """A fresh dry simulation of the sample ``(x, r, box)`` brought to rest at ``confining`` (records of 200
    steps): ``(sim, the grains touching the upper wall, their mean height above the lower wall)``. Cost: one DEM
    rest."""
    x, r, box = grains
    top = f"{AXES[box.dim - 1]}+"
    sim = _carried((x, r, box), _material(config), dt, steps_per_record=200)
    consolidate(sim, Control(wall_stress={top: config.confining}), {f"wall_stress_{top}": config.confining})
    s = sim.state
    ids = top_grains(s.x, r, s)
    return sim, ids, level(s.x, ids, s)


def constrained_modulus(
    config: ConsolidationConfig, grains: tuple, dt: float
) -> tuple[float, int, tuple, np.ndarray, dict | None]:
    """Drained constrained modulus ``M = load / strain`` of the dry sample under the test's load step.

    A fresh simulation of the sample first comes to rest at ``confining`` (it re-settles a little: the
    contacts' shear history is not carried over), then takes the step and comes to rest again. The strain
    is that of the layer below the grains touching the upper wall (their mean height above the lower wall,
    :func:`level`), as the coupled run's settlement: the upper wall's own contacts, in the drained layer,
    take 10-20 % of the wall's settlement at 100 disks. Returns ``(M, records of 200 steps the first rest
    took, (x, r, box) at the end, those grains, gauge)``, the coupled run repeating that first rest drained so it
    starts from the same state; ``gauge`` (with ``config.gauge``, else None): the gauge's ``layers``
    (:func:`~poregas.dem.consolidation_gauge.gauge_layers` at the rest), ``modulus`` ``M_g`` and the layers'
    heights above the lower wall ``before`` and ``after`` the step.
    """
    _, r, box = grains
    ax = box.dim - 1
    top = f"{AXES[ax]}+"
    sim, ids, h0 = dry_rest(config, grains, dt)
    s = sim.state
    layers = gauge_layers(s.x, r, s, config.gauge) if config.gauge else None
    before = None if layers is None else _layer_heights(s.x, layers, s)
    rest = len(s.rows)
    target = config.confining + config.load
    consolidate(sim, Control(wall_stress={top: target}), {f"wall_stress_{top}": target})
    s = sim.state
    loaded = (s.x.copy(), r, Box(s.lengths.copy(), periodic=box.periodic.copy(), origin=s.origin.copy()))
    gauge = None
    if layers is not None:
        after = _layer_heights(s.x, layers, s)
        strain = 1.0 - (after[1] - after[0]) / (before[1] - before[0])
        gauge = {"layers": layers, "modulus": float(config.load / strain), "before": before, "after": after}
    return float(config.load / ((h0 - level(s.x, ids, s)) / h0)), rest, loaded, ids, gauge


def _layer_heights(x: np.ndarray, layers: tuple[np.ndarray, np.ndarray], box) -> tuple[float, float]:
    """Mean heights above the lower wall of the gauge's two layers. O(len(layers))."""
    return level(x, layers[0], box), level(x, layers[1], box)


def sample_permeability(
    config: ConsolidationConfig, grains: tuple, bounds: tuple[float, float] | None = None
) -> tuple[float, float, float, tuple[float, float] | None]:
    """``(k, porosity, H_dr, gauge)`` of the walled sample: one steady solve between its walls, both drained;
    ``gauge``: ``(k_g, n_g)`` of the slab between ``bounds`` (heights above the lower wall,
    :func:`~poregas.dem.consolidation_gauge.gauge_properties`) from the same solve, or None without ``bounds``."""
    x, r, box = grains
    ax = box.dim - 1
    fluid = lab_fluid(config, float(r.mean()), viscosity=None)  # k does not depend on the viscosity
    mesh = build_fluid_mesh(x, r, box)
    xa, ra = mesh.points(x, r, box.lengths, box.origin)
    geo = fluid_geometry(mesh, xa, box.lengths, ra, fluid)
    solve = permeability(mesh, geo, box.lengths, fluid)
    top = mesh.face_domains[f"{AXES[ax]}+"]
    height = geo.centroid[:, ax] - box.origin[ax]
    gauge = None if bounds is None else gauge_properties(solve, height, geo.volume, bounds, fluid.viscosity)
    return (
        solve["permeability"],
        float(geo.volume.sum() / np.prod(box.lengths)),
        float(height[top].mean()),
        gauge,
    )


def _record_steps(total: int, records: int, first_fraction: float) -> list[int]:
    """Coupled steps of each record: record ends spaced logarithmically from ``first_fraction`` of ``total``."""
    ends = np.unique(np.rint(np.geomspace(max(1.0, first_fraction * total), total, records)).astype(np.int64))
    return np.diff(np.concatenate([[0], ends])).tolist()


def consolidation_job(config: ConsolidationConfig | Mapping[str, Any]) -> ConsolidationResult:
    """Run the drained consolidation test of these options (pure unless ``vtk_dir``).

    Cost: the dry consolidation and modulus measurement (DEM rests), one steady solve, and the coupled run:
    about ``steps`` DEM steps and ``steps / grain_steps`` fluid steps (geometry, forces and one implicit
    solve each).
    """
    if not isinstance(config, ConsolidationConfig):
        config = ConsolidationConfig.from_options(config)
    pack = consolidation_packing(config)
    d = pack.dim
    ax = d - 1
    grains, dt = consolidated_sample(config, pack)
    x, r, box = grains
    rmean = float(r.mean())
    ref = lab_fluid(config, rmean, viscosity=None)  # Fluid's default viscosity: the time-step probe
    material = _material(config)
    probe = _carried((x, r, box), material, dt)
    probe_model = FluidDEM(probe, ref, boundary_pressure={f"{AXES[ax]}+": 0.0}, pumped=True)
    probe_model.prepare()  # pumped: reports the fluid's time-step limit without refusing the dry dt
    dt_dem = min(dt, 0.9 * probe_model.dt_fluid_limit)
    # the fluid forces are held over a fluid step: it must stay within the fluid springs' limit too
    grain_steps = max(1, min(config.grain_steps, int(0.9 * probe_model.dt_fluid_limit // dt_dem)))
    modulus, rest, loaded, ids, gauge = constrained_modulus(config, grains, dt_dem)
    # the step's permeability: the geometric mean of the dry sample's before and after the step (compaction
    # closes the throats: 27 % less after a step of half the confining stress at 100 disks)
    k0, porosity, h_dr, g0 = sample_permeability(config, grains, None if gauge is None else gauge["before"])
    k1, _, _, g1 = sample_permeability(config, loaded, None if gauge is None else gauge["after"])
    k = math.sqrt(k0 * k1)
    storage = 1.0 / modulus + porosity / config.bulk_modulus
    if gauge is not None:
        gauge.update(permeability=math.sqrt(g0[0] * g1[0]), porosity=g0[1])
        gauge["storage"] = 1.0 / gauge["modulus"] + gauge["porosity"] / config.bulk_modulus
    # the run's T_v: the gauge's with a gauge, else the sample's
    k_run, storage_run = (k, storage) if gauge is None else (gauge["permeability"], gauge["storage"])
    if config.viscosity is None:
        viscosity = k_run * config.steps * dt_dem / (config.duration * h_dr**2 * storage_run)
    else:
        viscosity = config.viscosity
    cv = k / (viscosity * storage)
    t_end = config.duration * h_dr**2 / (k_run / (viscosity * storage_run))
    coupled = max(config.records, round(t_end / (dt_dem * grain_steps)))
    if coupled * grain_steps > 10**8:
        raise ValueError(
            f"--viscosity: {viscosity:g} Pa s makes T_v = {config.duration:g} take "
            f"{coupled * grain_steps:.3g} DEM steps of {dt_dem:.3g} s (more than 1e8); give a "
            "smaller viscosity or leave it out (it then follows --steps)"
        )
    fluid = lab_fluid(config, rmean, viscosity=viscosity)
    sim = _carried((x, r, box), material, dt_dem)
    model = FluidDEM(
        sim,
        fluid,
        boundary_pressure={f"{AXES[ax]}+": 0.0},
        pressure_update=config.pressure_update,
        grain_steps=grain_steps,
        total_stress=True,
        throat_update_every=config.throat_update_every,
        gauge_grains=ids,
        profile_bins=config.profile_bins,
    )
    a = AXES[ax]
    # the dry rest of the modulus run, repeated with every pore drained (p = 0: no fluid force), then the step
    values = [
        FluidStep(Control(wall_stress={f"{a}+": config.confining}), pore_pressure=0.0, coupled_steps=200 // grain_steps)
    ] * rest
    target = config.confining + config.load
    per = _record_steps(coupled, config.records, 1e-3 / config.duration)
    values += [FluidStep(Control(wall_stress={f"{a}+": target}), coupled_steps=n) for n in per]
    frames = None if config.vtk_dir is None else FluidFrames(config.vtk_dir)
    lengths = []  # the gauge's length at the records from the step's start on
    for _ in model.iterate(ValueSchedule(values), checkpoint=config.checkpoint_dir):
        if frames is not None and len(model.state.rows) >= rest:
            frames.add(model)
        if gauge is not None and len(model.state.rows) >= rest:
            lengths.append(gauge_length(model.dem.state.x, gauge["layers"], ax))
    if gauge is not None and len(lengths) != len(model.state.rows) - rest + 1:
        raise ValueError(
            f"--gauge: the run resumed from {config.checkpoint_dir} after the step began: its gauge records are "
            "lost; rerun it from the start (remove the checkpoint)"
        )
    res = model.conclude()
    rows = model.state.rows  # every row, those of a resumed run's earlier part too
    start = rows[rest - 1]
    height = start["gauge_level"]
    rows = rows[rest:]
    time = np.array([row["time"] for row in rows]) - start["time"]
    settlement = height - np.array([row["gauge_level"] for row in rows])
    s0 = height * config.load / (modulus + config.bulk_modulus / porosity)
    s_inf = height * config.load / modulus
    u = (settlement - s0) / (s_inf - s0)
    tv = cv * time / h_dr**2
    u_t = terzaghi_degree(tv)
    window = (tv > 0.005) & (tv < 1.5)
    wall = float(start[f"length_{a}"]) - np.array([row[f"length_{a}"] for row in rows])
    table = {
        "time": time,
        "degree_of_consolidation": u,
        "settlement": settlement,
        "strain": settlement / height,
        "wall_settlement": wall,
        "total_stress": np.array([row[f"total_wall_stress_{a}+"] for row in rows]),
        "effective_stress": np.array([row[f"stress_{a}{a}"] for row in rows]),
        "mean_excess_pressure": np.array([row["mean_pressure"] for row in rows]),
        "bottom_total_stress": np.array([row[f"total_wall_stress_{a}-"] for row in rows]),
        "time_factor": tv,
        "terzaghi": u_t,
    }
    s = res.summary()
    info = fluid_summary(s, len(x), s["steps"], s["seconds"], config.pressure_update)
    info.update(
        {
            "dim": d,
            "cv_predicted": cv,
            "drainage_length": h_dr,
            "height": height,
            "permeability": k,
            "permeability_before": k0,
            "permeability_after": k1,
            "constrained_modulus": modulus,
            "porosity": porosity,
            "grain_steps": grain_steps,
            "wall_settlement": float(wall[-1]),
            "viscosity": viscosity,
            "bulk_modulus": config.bulk_modulus,
            "load": config.load,
            "confining": config.confining,
            "settlement_undrained": s0,
            "settlement_final": s_inf,
            "wave_period": 4.0
            * height
            / math.sqrt((modulus + config.bulk_modulus / porosity) / (config.density * (1.0 - porosity))),
            "duration": t_end,
            "dt": dt_dem,
            "max_u_error": float(np.max(np.abs(u - u_t)[window])) if window.any() else None,
            "remeshes": s["remeshes"],
            "factorisations": s["factorisations"],
            "config": config_record(config),
        }
    )
    if gauge is not None:
        gauge_fields(table, info, gauge, np.array(lengths), config, viscosity, h_dr)
    return ConsolidationResult(table=table, info=info, isochrones=_isochrones(rows, tv, config, start, h_dr))


def _isochrones(
    rows: list[dict], tv: np.ndarray, config: ConsolidationConfig, start: dict, h_dr: float
) -> dict[str, np.ndarray] | None:
    """The records' width-averaged excess pressures over the load against depth below the drained layer, in
    drainage lengths (:attr:`ConsolidationResult.isochrones`); None without ``profile_bins``. O(records bins)."""
    if not config.profile_bins:
        return None
    drained = float(start[f"length_{AXES[config.dim - 1]}"]) - h_dr  # the drained layer below the upper wall

    def column(key: str) -> np.ndarray:
        return np.array([[np.nan if v is None else v for v in row[key]] for row in rows], dtype=float)

    return {
        "time_factor": tv,
        "depth": (column("profile_position") - drained) / h_dr,
        "excess_pressure": column("profile") / config.load,
    }
