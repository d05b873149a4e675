"""Grains and pore fluid advanced together on the shared stepping driver: :class:`FluidDEM`.

One coupled step: the DEM advances ``grain_steps`` time steps with the
current fluid forces as external forces
(:meth:`poregas.dem.DEMSimulation.advance`); the domains' geometry is
re-evaluated at the new grain positions (so a fast compaction raises the
pressure through the ``-dVp`` term of Eq. 8: the mass of each domain is kept
and its pressure follows from the smaller volume); then the fluid flows for
the same time (explicit or implicit, :mod:`poregas.dem.fluid_network`) and the
new pressures give the next fluid forces (:mod:`poregas.dem.fluid_forces`).
One driver step (one row) is ``steps_per_record`` coupled steps.

Remeshing: when a domain inverts (its signed volume changes sign) or every
``remesh_every`` coupled steps, the grains are re-tessellated and the fluid
MASS is carried over (:func:`poregas.dem.fluid_network.mass_transfer`), so
remeshing conserves mass to round-off.

Throat updates: the throats (gaps, apertures, lengths, conductances), the
fluid-force weights and the implicit matrix are evaluated every
``throat_update_every = K`` coupled steps (default 10; 1: every step) and at
each remesh (0: at each remesh only, as YADE's FlowEngine keeps its
conductances, its facet-force cache and its CHOLMOD factor from one
triangulation to the next); the pore volumes, and so the ``-dVp`` term of
Eq. 8, the mass balance and the inversion check, follow the grains every
step. Between updates the implicit matrix and its storage term ``V/K_f`` are
those of the last update: with K = 0 factorised then, so a coupled step costs
one direct solve; with K > 1 solved by conjugate gradients preconditioned
with the factor of the mesh (two factor solves a step, no factorisation
until the mesh changes or the iterations stall). An update also comes as soon as a
domain's storage volume is more than :data:`STORAGE_DRIFT` away from the one
in that matrix (a domain squeezed shut would otherwise drain more than it
holds), as YADE re-triangulates past a volumetric strain ``defTolerance``.

Mass balance of a run: ``mass_balance_error = (M_in - dM_stored) / throughput``
with ``M_in`` the net mass given by the reservoir domains (prescribed-pressure
faces), ``throughput`` the sum of its magnitudes step by step, and
``M_stored`` the mass of the other domains (the scale of a closed sample,
which has no throughput).

The state, step value and result records are in :mod:`poregas.dem.fluid_dem_state`, the rows and the
summary in :mod:`poregas.dem.fluid_dem_records`.
"""

from __future__ import annotations

import dataclasses
import math
import time as _time
from collections.abc import Mapping

import numpy as np

from ..driver import SteppingModel
from ..packing.box import Box
from .control import Control
from .fluid import Fluid
from .fluid_dem_records import FluidDEMRecords
from .fluid_dem_state import DEM_FIELDS as _DEM_FIELDS
from .fluid_dem_state import (
    FluidDEMResult,
    FluidDEMState,
    FluidStep,
    load_mesh,
    store_mesh,
)
from .fluid_forces import fluid_stiffness, force_weights, forces_from_weights
from .fluid_mesh import AXES, FluidMesh, build_fluid_mesh
from .fluid_network import (
    PRESSURE_UPDATES,
    VOLUME_FLOOR,
    FluidGeometry,
    FluidLinearSolver,
    explicit_update,
    fluid_geometry,
    grain_mean_pressure,
    implicit_update,
    mass_transfer,
)
from .simulation import DEMSimulation, DEMState

__all__ = ["STORAGE_DRIFT", "FluidDEM", "FluidDEMResult", "FluidDEMState", "FluidStep"]

#: With frozen throats (``throat_update_every != 1``): update them once a domain's storage volume is this
#: fraction away from the one of the last update (the volume in the factorised matrix).
STORAGE_DRIFT = 0.1


class FluidDEM(FluidDEMRecords, SteppingModel):
    """A DEM assembly in a periodic cell with a single pore fluid in its Delaunay domains.

    Parameters
    ----------
    dem : DEMSimulation
        The grains, not yet run: a periodic box on every axis, or walls on one axis (a walled sample:
        the domains are closed against the walls, :mod:`poregas.dem.fluid_mesh`; its wall axis is the
        sealed axis, each wall a face ``<axis>-`` / ``<axis>+``, drained when given a
        ``boundary_pressure``, else impermeable).
    fluid : Fluid
    sealed_axis : int, optional
        Axis the fluid may not cross (the sample's two faces ``<axis>-`` / ``<axis>+``).
    boundary_pressure : mapping face -> float, optional
        Prescribed pressure (Pa) of the domains touching a sealed face; faces not named are impermeable.
    initial_pressure : float
        Uniform starting pressure of the free domains (Pa).
    pressure_update : {"implicit", "explicit"}
    grain_steps : int
        DEM time steps per fluid step (>= 1); the fluid step is ``grain_steps * dem.dt``.
    steps_per_record : int
        Coupled steps per driver step (row).
    remesh_every : int
        Re-tessellate every this many coupled steps (0: only when a domain inverts).
    throat_update_every : int
        Evaluate the throats (conductances), the fluid-force weights and the implicit matrix every this many
        coupled steps, at each remesh and once a domain's storage volume has drifted by :data:`STORAGE_DRIFT`
        (10, the default; 1: every step; 0: no scheduled update, YADE FlowEngine's choice, each update then
        refactorising the matrix, 0.4-0.6 s for 6,100 domains). The lab tests of inflow-outflow, uniaxial and
        isochoric pressurisation (default and slow) pass with 1 and 10 alike, and the consolidation tests
        (default and slow) with 10 in place of the consolidation job's own default, 1.
    volume_floor : float
        Smallest storage volume of a domain, a fraction of the mean pore volume.
    profile_bins : int
        With a sealed axis, add to each row the width-averaged pressure profile: ``profile`` (volume-weighted
        mean pressure of the domains in each of this many equal slabs, by distance of their centroid from the
        ``+`` face) and ``profile_position`` (the slabs' volume-weighted mean distance); 0: none.
    total_stress : bool
        Walled sample: the ``wall_stress`` targets of the schedule's controls are total stresses (see
        :class:`FluidStep`).
    compressible_grains : bool
        Apply Eq. 7 to the DEM's contact radii as well as to the fluid geometry (with a finite
        ``Fluid.grain_bulk_modulus``): grains shrink by ``p / (3 K_s)`` of their radius under the mean
        pressure of their domains, so a pore pressure relaxes the contacts (the isochoric test).
    pumped : bool
        Every record is a :class:`FluidStep` with a ``pore_pressure``: every pore is held at it, so the fluid
        has no undrained stiffness and the DEM time step is not bounded by :meth:`fluid_time_step`; a
        record without one is refused.
    gauge_grains : array of int, optional
        Walled sample: grains whose mean height above the lower wall is written to each row as
        ``gauge_level`` (a settlement gauge, e.g. the grains touching the loaded wall).

    Notes
    -----
    The fluid stiffens the grains by about ``K_f A^2 / V``: :meth:`prepare` refuses a
    fluid step (``grain_steps`` DEM steps) above :meth:`fluid_time_step` (with water and 0.5 mm sand
    about 9x below the dry limit in 3D). The fluid forces of a coupled step are those of the
    previous fluid update (a one-step lag), held over its ``grain_steps`` DEM steps: a lagged, held
    spring, unstable when the fluid step passes the limit (a consolidation sample of 100 disks, fluid
    step 9x the limit, crept to 10x its drained settlement; within the limit it settles to it).
    Cost per coupled step: the DEM's, the domain geometry O(T) (and the throats O(M) at a throat
    update), the force weights O(T + M) at a throat update (reused between; the throats' face
    topology is computed once a mesh, :attr:`FluidMesh.throat_faces`) and their forces O(T + M), and
    one implicit solve (LU reused with fixed grains; with moving grains a few conjugate-gradient
    iterations preconditioned by the mesh's LU, started from the last two pressures extrapolated;
    with ``throat_update_every=0`` one direct solve with the factor of the last update; the factor is
    solved by supernodes, its float32 copy as the preconditioner). Measured with
    ``benchmarks/fluid_dem_speed.py --dim 3 --n 1000 --steps 100 --yade`` (one thread, CPU time, omp layer,
    old code beside new in one run, a machine loaded 10.8-11.8 on 2 cores), 1,000 spheres (6,112 domains)
    in water, moving grains, CPU ms a coupled step (:attr:`cpu`): the default (K = 10) 202,000-208,000
    particle-steps per CPU-second (grains 0.65, domains 0.92-0.94, two preconditioner solves with the
    rest of the pressure update 2.2-2.3, forces 0.65-0.68, throat updates 0.34-0.37); K = 0
    238,000-260,000 (one direct solve with the update 1.7-1.9); YADE's PeriodicFlowEngine in the same runs
    87,000-121,000 (d77701c's default 106,000-122,000).
    """

    name = "fluid_dem"
    state_class = FluidDEMState

    def __init__(self, dem: DEMSimulation, fluid: Fluid, *, sealed_axis: int | None = None,
                 boundary_pressure: Mapping[str, float] | None = None, initial_pressure: float = 0.0,
                 pressure_update: str = "implicit", grain_steps: int = 1, steps_per_record: int = 10,
                 remesh_every: int = 0, volume_floor: float = VOLUME_FLOOR, profile_bins: int = 0,
                 total_stress: bool = False, compressible_grains: bool = False, pumped: bool = False,
                 throat_update_every: int = 10, gauge_grains: np.ndarray | None = None):
        if not isinstance(dem, DEMSimulation):
            raise TypeError(f"FluidDEM: dem must be a DEMSimulation, got {type(dem).__name__}")
        if not isinstance(fluid, Fluid):
            raise TypeError(f"FluidDEM: fluid must be a Fluid, got {type(fluid).__name__}")
        walls = np.flatnonzero(~dem.box.periodic)
        if len(walls) > 1:
            raise ValueError("FluidDEM: the grains' box must be periodic on every axis or have walls on one axis "
                             f"(the loaded axis); it has walls on {len(walls)} axes")
        if len(walls) == 1:
            if sealed_axis is not None and sealed_axis != walls[0]:
                raise ValueError(f"FluidDEM: sealed_axis {sealed_axis!r} is not the wall axis {int(walls[0])}")
            sealed_axis = int(walls[0])
        if not all(isinstance(v, bool) for v in (total_stress, compressible_grains, pumped)):
            raise TypeError("FluidDEM: total_stress, compressible_grains and pumped must be True or False")
        if total_stress and not len(walls):
            raise ValueError("FluidDEM: total_stress=True needs walls (a walled sample)")
        if compressible_grains and math.isinf(fluid.grain_bulk_modulus):
            raise ValueError("FluidDEM: compressible_grains=True needs a finite Fluid.grain_bulk_modulus")
        if pressure_update not in PRESSURE_UPDATES:
            raise ValueError(f"FluidDEM: pressure_update must be one of {PRESSURE_UPDATES}, got {pressure_update!r}")
        for name, v, low in (("grain_steps", grain_steps, 1), ("steps_per_record", steps_per_record, 1),
                             ("remesh_every", remesh_every, 0), ("profile_bins", profile_bins, 0),
                             ("throat_update_every", throat_update_every, 0)):
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < low:
                raise ValueError(f"FluidDEM: {name} must be an integer >= {low}, got {v!r}")
        d = dem.dim
        gauge = None if gauge_grains is None else np.asarray(gauge_grains)
        if gauge is not None and not len(walls):
            raise ValueError("FluidDEM: gauge_grains needs a walled sample (the gauge measures along the wall axis)")
        if gauge is not None and (gauge.ndim != 1 or not len(gauge) or not np.issubdtype(gauge.dtype, np.integer)
                                  or gauge.min() < 0 or gauge.max() >= dem.n):
            raise ValueError(f"FluidDEM: gauge_grains must be a non-empty 1-D array of grain indices in [0, {dem.n})")
        if profile_bins and sealed_axis is None:
            raise ValueError("FluidDEM: profile_bins needs a sealed_axis (the profile runs along it)")
        if sealed_axis is not None and not (isinstance(sealed_axis, (int, np.integer)) and 0 <= sealed_axis < d):
            raise ValueError(f"FluidDEM: sealed_axis must be an axis in [0, {d}), got {sealed_axis!r}")
        bp = dict(boundary_pressure or {})
        faces = () if sealed_axis is None else (f"{AXES[sealed_axis]}-", f"{AXES[sealed_axis]}+")
        for face, p in bp.items():
            if face not in faces:
                raise ValueError(f"FluidDEM: boundary_pressure face {face!r} is not a sealed face; allowed: {faces} "
                                 "(give sealed_axis=)")
            if isinstance(p, bool) or not isinstance(p, (int, float)) or not math.isfinite(p):
                raise ValueError(f"FluidDEM: boundary_pressure[{face!r}] must be a finite number, got {p!r}")
        if not math.isfinite(initial_pressure):
            raise ValueError(f"FluidDEM: initial_pressure must be finite, got {initial_pressure!r}")
        self.dem, self.fluid, self.dim = dem, fluid, d
        self.sealed_axis = sealed_axis
        self.boundary_pressure = {k: float(v) for k, v in bp.items()}
        self.initial_pressure = float(initial_pressure)
        self.pressure_update = pressure_update
        self.grain_steps, self.steps_per_record, self.remesh_every = int(grain_steps), int(steps_per_record), \
            int(remesh_every)
        self.volume_floor = float(volume_floor)
        self.profile_bins = int(profile_bins)
        self.walled = len(walls) == 1
        self.total_stress, self.compressible_grains = bool(total_stress), bool(compressible_grains)
        self.pumped = bool(pumped)
        self.r0 = np.array(self.dem.r, copy=True)
        self.dt = self.dem.dt * self.grain_steps
        self.throat_update_every = int(throat_update_every)
        self.gauge_grains = None if gauge is None else gauge.astype(np.int64)
        self.solver = FluidLinearSolver()
        self._retired_factorisations = 0  # those of the solvers before the last remesh
        self.seconds = {"grains": 0.0, "fluid": 0.0, "remesh": 0.0}
        #: CPU seconds of the coupled steps' parts: the DEM, the domain geometry, the pressure update, the fluid
        #: forces, and remeshing with the throat updates
        self.cpu = {"grains": 0.0, "geometry": 0.0, "solve": 0.0, "forces": 0.0, "remesh": 0.0}
        self._frozen = None  # (mesh, geometry) of the last throat update, with throat_update_every != 1
        self.state = None
        self._mesh = None
        self._ref_volume = None

    # ------------------------------------------------------------ driver hooks
    def identity(self) -> tuple[dict, dict]:
        """The DEM's identity plus the fluid, boundary conditions and coupling options."""
        params, arrays = self.dem.identity()
        params = {"dem": params, "fluid": self.fluid.to_dict(), "sealed_axis": self.sealed_axis,
                  "boundary_pressure": self.boundary_pressure, "initial_pressure": self.initial_pressure,
                  "pressure_update": self.pressure_update, "grain_steps": self.grain_steps,
                  "steps_per_record": self.steps_per_record, "remesh_every": self.remesh_every,
                  "volume_floor": self.volume_floor, "profile_bins": self.profile_bins,
                  "total_stress": self.total_stress, "compressible_grains": self.compressible_grains,
                  "pumped": self.pumped, "throat_update_every": self.throat_update_every}
        if self.gauge_grains is not None:
            arrays = {**arrays, "gauge_grains": self.gauge_grains}
        return params, arrays

    def prepare(self) -> None:
        """Fresh state: the DEM's, the mesh of the starting grains, masses at the initial and boundary pressures."""
        self.dem.prepare()
        ds = self.dem.state
        mesh = self._build(ds.x, ds.lengths, ds.origin)
        geo = self._geometry(mesh, ds.x, ds.lengths, np.full(mesh.n_domains, self.initial_pressure))
        fixed, fp = self._reservoirs(mesh)
        p = np.where(fixed, fp, self.initial_pressure)
        mass = self.fluid.rho(p) * geo.volume
        st = FluidDEMState(**{f"dem_{k}": getattr(ds, k) for k in _DEM_FIELDS})
        self.state = st
        store_mesh(st, mesh)
        st.mass, st.pressure = mass, p
        self._refresh_throats(mesh)
        st.force = self._forces(mesh, geo, p)
        st.mass0 = float(mass[~fixed].sum())
        st.wall_fluid_force = mesh.wall_force(geo.pos, p)
        self._mesh = mesh
        self.dt_fluid_limit = self.fluid_time_step(mesh, geo)
        if self.dt > self.dt_fluid_limit and not self.pumped:
            raise ValueError(
                f"FluidDEM: the fluid step grain_steps * dt = {self.dt:.3g} s is above the limit "
                f"{self.dt_fluid_limit:.3g} s of the fluid's stiffening of the grains (0.5 sqrt(m / (K_f A^2 / V)): "
                f"the fluid forces are held over a fluid step); give grain_steps * dt <= {self.dt_fluid_limit:.3g} "
                "or a smaller Fluid.bulk_modulus")

    @property
    def factorisations(self) -> int:
        """Factorisations of the implicit matrix by this model's solvers (a remesh starts a new one)."""
        return self._retired_factorisations + self.solver.factorisations

    def fluid_time_step(self, mesh: FluidMesh, geo: FluidGeometry) -> float:
        """``0.5 min_i sqrt(m_i / k_f,i)``: the fluid step the undrained fluid springs allow
        (:func:`~poregas.dem.fluid_forces.fluid_stiffness`; stable for ``omega dt < 2``, halved for the one-step
        lag of the fluid forces and the contact springs beside them)."""
        k = fluid_stiffness(geo.pos, geo.radii, mesh.cell_grains, geo.volume, self.fluid.bulk_modulus,
                            self._n_vertices(mesh))[:self.dem.n]
        free = (~self.dem.held) & (k > 0)
        if not free.any():
            return math.inf
        return float(0.5 * np.min(np.sqrt(self.dem.mass[free] / k[free])))

    def restore(self) -> None:
        """Rebuild the DEM state object and the mesh from the loaded flat state."""
        st = self.state
        self.dem.state = DEMState(**{k: getattr(st, f"dem_{k}") for k in _DEM_FIELDS})
        self._mesh = load_mesh(st, self.sealed_axis, self.dem.n if self.walled else -1)
        if self.compressible_grains:
            self.dem.r = self._radii(self._mesh, st.pressure)
        self.solver = FluidLinearSolver()
        self._frozen = None
        if self.throat_update_every != 1 and st.throat_x is not None:
            # the throats of the last update, evaluated again at the grains they were evaluated at then
            geo = self._geometry_at(self._mesh, st.throat_x, st.throat_lengths, st.throat_origin, st.throat_radii)
            self._frozen = (self._mesh, geo)
        if st.factor_volume is not None and len(st.factor_volume) == self._mesh.n_domains:
            # the LU the interrupted run was using (its preconditioner), rebuilt from the same inputs
            fixed, _ = self._reservoirs(self._mesh)
            self.solver.prime(self._mesh, st.factor_volume, st.factor_conductance, self.fluid, self.dt, fixed)

    def step(self, value) -> dict:
        """``steps_per_record`` coupled steps under ``value`` (a :class:`FluidStep` or a Control; an integer
        means ``Control()``)."""
        if self.state is None:
            self.prepare()
        if isinstance(value, FluidStep):
            fstep = value
        else:
            fstep = FluidStep(control=value if isinstance(value, Control) else Control())
        if self.pumped and fstep.pore_pressure is None:
            raise ValueError("FluidDEM(pumped=True): every record needs a FluidStep with a pore_pressure")
        for _ in range(fstep.coupled_steps or self.steps_per_record):
            self._coupled_step(fstep.control, fstep.pore_pressure)
        self._sync_dem()
        row = self.row()
        self.state.rows.append(row)
        return row

    # ------------------------------------------------------------ mesh
    def _build(self, x: np.ndarray, lengths: np.ndarray, origin: np.ndarray) -> FluidMesh:
        t0 = _time.perf_counter()
        box = Box(lengths.copy(), periodic=self.dem.box.periodic.copy(), origin=origin.copy())
        mesh = build_fluid_mesh(x, self.dem.r, box, sealed_axis=self.sealed_axis)
        self.seconds["remesh"] += _time.perf_counter() - t0
        return mesh

    def _reservoirs(self, mesh: FluidMesh) -> tuple[np.ndarray, np.ndarray]:
        fixed = np.zeros(mesh.n_domains, bool)
        fp = np.zeros(mesh.n_domains)
        for face, p in self.boundary_pressure.items():
            idx = mesh.face_domains[face]
            fixed[idx] = True
            fp[idx] = p
        return fixed, fp

    def _n_vertices(self, mesh: FluidMesh) -> int:
        """Grains plus wall ghosts: the vertex count of the mesh's index space."""
        return self.dem.n + (len(mesh.ghost_frac) if mesh.walled else 0)

    def _radii(self, mesh: FluidMesh, pressure: np.ndarray) -> np.ndarray:
        """Eq. 7 radii (n,) of the grains under the mean pressure of their domains (``r0`` for rigid grains)."""
        if math.isinf(self.fluid.grain_bulk_modulus):
            return self.r0
        pm = grain_mean_pressure(mesh, pressure, self._n_vertices(mesh))[:self.dem.n]
        return self.fluid.compressed_radii(self.r0, pm)

    def _geometry(self, mesh: FluidMesh, x: np.ndarray, lengths: np.ndarray, pressure: np.ndarray) -> FluidGeometry:
        """The domains' geometry at grains ``x`` under domain pressures ``pressure`` (Eq. 7 radii), the throats
        those of the last throat update (every step by default)."""
        return self._geometry_at(mesh, x, lengths, self.dem.state.origin, self._radii(mesh, pressure))

    def _geometry_at(self, mesh: FluidMesh, x: np.ndarray, lengths: np.ndarray, origin: np.ndarray,
                     r: np.ndarray) -> FluidGeometry:
        """The geometry at grains ``x`` of radii ``r``; reused while the mesh, grains, box, radii and frozen throats
        are the same (fixed grains). The throats are evaluated here unless frozen for this mesh."""
        if mesh.walled:
            x, r = mesh.points(x, r, lengths, origin)
        frozen = self._frozen[1] if self._frozen is not None and self._frozen[0] is mesh else None
        c = self.__dict__.get("_geo_cache")
        if c is not None and c[0] is mesh and c[5] is frozen and np.array_equal(c[1], x) and \
                np.array_equal(c[2], lengths) and np.array_equal(c[3], r):
            return c[4]
        geo = fluid_geometry(mesh, x, lengths, r, self.fluid, volume_floor=self.volume_floor, throats=frozen)
        self._geo_cache = (mesh, x.copy(), lengths.copy(), np.array(r, copy=True), geo, frozen)
        return geo

    def _refresh_throats(self, mesh: FluidMesh) -> None:
        """With ``throat_update_every != 1``: evaluate the throats at the current grains and keep them (and the
        grains, for a resume). The implicit matrix of their conductances and storage volumes is factorised
        when the solver has no factor yet (a new mesh) or with ``throat_update_every=0`` (rare updates, each
        then followed by one direct solve a step); otherwise it is solved by conjugate gradients
        preconditioned with the factor the solver has (two factor solves a step instead of a factorisation,
        0.4-0.6 s for 6,100 domains, every K steps). Its time counts as remeshing (``seconds["remesh"]``)."""
        if self.throat_update_every == 1:
            return
        t0 = _time.perf_counter()
        st, ds = self.state, self.dem.state
        self._frozen = None
        r = self._radii(mesh, st.pressure)
        geo = self._geometry_at(mesh, ds.x, ds.lengths, ds.origin, r)
        self._frozen = (mesh, geo)
        # at these grains the geometry with these frozen throats is geo itself: no second evaluation of the domains
        self._geo_cache = (*self._geo_cache[:5], geo)
        st.throat_x, st.throat_lengths = ds.x.copy(), ds.lengths.copy()
        st.throat_origin, st.throat_radii = ds.origin.copy(), np.array(r, copy=True)
        st.throat_step = int(st.coupled_steps)
        if self.pressure_update == "implicit" and not self.pumped and \
                (self.solver.factorisations == 0 or self.throat_update_every == 0):
            fixed, _ = self._reservoirs(mesh)
            self.solver.prime(mesh, geo.volume, geo.conductance, self.fluid, self.dt, fixed)
            st.factor_volume, st.factor_conductance = self.solver.factor_volume, self.solver.factor_conductance
        self.seconds["remesh"] += _time.perf_counter() - t0

    # ------------------------------------------------------------ stepping
    def _dem_control(self, control: Control) -> Control:
        """The control the DEM gets: total wall-stress targets less the fluid's push on each wall."""
        if not (self.total_stress and control.wall_stress):
            return control
        ax = self._mesh.wall_axis
        area = float(np.prod(np.delete(self.dem.state.lengths, ax)))
        targets = {}
        for face, target in control.wall_stress.items():
            fluid = self.state.wall_fluid_force[0 if face[1] == "-" else 1] / area
            targets[face] = max(target - fluid, 1e-9 * target)
        return dataclasses.replace(control, wall_stress=targets)

    def _coupled_step(self, control: Control, pore_pressure: float | None = None) -> None:
        st = self.state
        t0, c0 = _time.perf_counter(), _time.process_time()
        self.dem.advance(self.grain_steps, self._dem_control(control), external_force=st.force, return_row=False)
        t1, c1 = _time.perf_counter(), _time.process_time()
        self.seconds["grains"] += t1 - t0
        self.cpu["grains"] += c1 - c0
        ds = self.dem.state
        mesh = self._mesh
        st.coupled_steps += 1
        t2 = _time.perf_counter()
        before, remesh_cpu = self.seconds["remesh"], 0.0
        if self.throat_update_every > 1 and st.coupled_steps - st.throat_step >= self.throat_update_every:
            remesh_cpu += self._timed(self._refresh_throats, mesh)
        geo = self._geometry(mesh, ds.x, ds.lengths, st.pressure)
        if self._frozen is not None and self._frozen[0] is mesh and self._drifted(geo):
            remesh_cpu += self._timed(self._refresh_throats, mesh)
        inverted = bool(np.any(np.sign(geo.signed_volume) != mesh.orientation))
        if inverted or (self.remesh_every > 0 and st.coupled_steps % self.remesh_every == 0):
            remesh_cpu += self._timed(self._remesh, ds)
            mesh = self._mesh
        geo = self._geometry(mesh, ds.x, ds.lengths, st.pressure)  # the same object when nothing changed
        t2 += self.seconds["remesh"] - before  # remeshing and throat updates are counted apart from the fluid
        c3 = _time.process_time()
        self.cpu["remesh"] += remesh_cpu
        self.cpu["geometry"] += c3 - c1 - remesh_cpu
        fixed, fp = self._reservoirs(mesh)
        if pore_pressure is not None:
            # a pump on every pore: the mass each free domain takes to be at pore_pressure is inflow
            target = self.fluid.rho(np.full(mesh.n_domains, float(pore_pressure))) * geo.volume
            inflow = float(np.sum(np.where(fixed, 0.0, target - st.mass)))
            st.mass = np.where(fixed, self.fluid.rho(fp) * geo.volume, target)
        elif self.pressure_update == "implicit":
            frozen = self._frozen[1].volume if self._frozen is not None else None
            inflow = implicit_update(mesh, geo, st.mass, self.fluid, self.dt, fixed, fp, self.solver,
                                     guess=self._guess(), storage_volume=frozen)
            st.factor_volume, st.factor_conductance = self.solver.factor_volume, self.solver.factor_conductance
            st.substeps += 1
        else:
            n, inflow = explicit_update(mesh, geo, st.mass, self.fluid, self.dt, fixed, fp)
            st.substeps += n
        st.inflow += inflow
        st.throughput += abs(inflow)
        p = self.fluid.pressure(st.mass, geo.volume)
        p[fixed] = fp[fixed]
        st.pressure_prev, st.pressure = st.pressure, p
        c4 = _time.process_time()
        self.cpu["solve"] += c4 - c3
        st.force = self._forces(mesh, geo, p)
        st.wall_fluid_force = mesh.wall_force(geo.pos, p)
        if self.compressible_grains:
            self.dem.r = self._radii(mesh, p)
        self.cpu["forces"] += _time.process_time() - c4
        self.seconds["fluid"] += _time.perf_counter() - t2

    @staticmethod
    def _timed(fn, *args) -> float:
        """Call ``fn(*args)``; its CPU seconds."""
        c = _time.process_time()
        fn(*args)
        return _time.process_time() - c

    def _drifted(self, geo: FluidGeometry) -> bool:
        """Whether a domain's storage volume is more than :data:`STORAGE_DRIFT` away from the frozen one. O(T)."""
        ref = self._frozen[1].volume
        return bool(np.any(np.abs(geo.volume - ref) > STORAGE_DRIFT * ref))

    def _guess(self) -> np.ndarray:
        """Start of the implicit solve: the last two pressures extrapolated linearly (the last one after a remesh
        or at the start), so that the conjugate gradients begin an O(dt^2) error away. O(T)."""
        st = self.state
        if st.pressure_prev is None or len(st.pressure_prev) != len(st.pressure):
            return st.pressure
        return 2.0 * st.pressure - st.pressure_prev

    def _forces(self, mesh: FluidMesh, geo: FluidGeometry, p: np.ndarray) -> np.ndarray:
        """Fluid forces on the grains (sector pressures plus throat drag, :mod:`poregas.dem.fluid_forces`); the
        weights are those of the geometry of the last throat update (``geo`` by default), reused while it is
        the same (fixed grains, or frozen throats), the face topology while the mesh is."""
        src = self._frozen[1] if self._frozen is not None and self._frozen[0] is mesh else geo
        c = self.__dict__.get("_w_cache")
        if c is None or c[0] is not src or c[3] is not mesh:
            c = (src, *force_weights(src.pos, src.radii, mesh.throat_conns, mesh.throat_local), mesh)
            self._w_cache = c
        out = forces_from_weights(c[1], c[2], mesh.cell_grains, mesh.throat_faces, mesh.throat_conns, p,
                                  self._n_vertices(mesh))
        return out[:self.dem.n]

    def _remesh(self, ds: DEMState) -> FluidMesh:
        """Re-tessellate at the current grains and carry the masses over; reservoir exchange counts as inflow."""
        st = self.state
        old = self._mesh
        fixed_old, _ = self._reservoirs(old)
        free_before = float(st.mass[~fixed_old].sum())
        new = self._build(ds.x, ds.lengths, ds.origin)
        t0 = _time.perf_counter()
        geo = self._geometry(new, ds.x, ds.lengths, np.zeros(new.n_domains))
        if self._n_vertices(new) != self._n_vertices(old):
            raise ValueError("FluidDEM: the wall ghosts changed in number at a remesh (the lateral box changed); "
                             "a walled sample keeps its lateral lengths")
        mass = mass_transfer(old, st.mass, new, geo.volume, self._n_vertices(new))
        fixed, fp = self._reservoirs(new)
        mass[fixed] = self.fluid.rho(fp[fixed]) * geo.volume[fixed]
        # with reservoirs, what the remesh moves between them and the free domains is an exchange with them
        exchange = float(mass[~fixed].sum()) - free_before if (fixed.any() or fixed_old.any()) else 0.0
        st.inflow += exchange
        st.throughput += abs(exchange)
        st.mass = mass
        p = self.fluid.pressure(mass, geo.volume)
        p[fixed] = fp[fixed]
        st.pressure, st.pressure_prev = p, None
        self._mesh = new
        store_mesh(st, new)
        st.remeshes += 1
        self._retired_factorisations += self.solver.factorisations
        self.solver = FluidLinearSolver()
        self.seconds["remesh"] += _time.perf_counter() - t0
        self._refresh_throats(new)  # counts its own time as remeshing
        return new

    def _sync_dem(self) -> None:
        """Point the coupled state's ``dem_*`` fields at the DEM state's values (after the coupled steps of a row)."""
        st, ds = self.state, self.dem.state
        for k in _DEM_FIELDS:
            setattr(st, f"dem_{k}", getattr(ds, k))
