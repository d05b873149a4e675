"""Packing by DEM: frictional compaction of a dilute random set under a small isotropic stress, then rest.

Without friction (``friction == 0``) the DEM does not start from the dilute set but from
the FIRE jammed pack of the same radii (:func:`poregas.packing.generate_packing`'s
``method="jam"``, seeded by the dilute start's coordinates, so one start gives one pack),
compressed to the same stress and brought to rest by the same two phases below. A
frictional compaction is the wrong tool for a frictionless pack's final approach to
jamming: at constant stress the grains keep sliding into denser arrangements at a rate
that vanishes as the pack nears jamming (see the end of the next paragraphs), which FIRE's
energy minimisation does in a fraction of the time. Measured (500 grains, seed 1, one
thread, load 13-15 on 2 cores): Table 1's S0 1.25 (pack 48) at porosity 0.3364 in 45,500
time steps (53 s) against 0.3418 in 1861 s from the dilute start; S0 1.64 (pack 56) 0.3162
in 54,500 steps against 0.3264 in 142,000; equal spheres (200) 0.3588 in 4,500 steps
against 0.3658 in 54,000. The DEM pack is its FIRE start squeezed: 0.0008-0.0016 denser
(300 and 500 equal spheres, 18 seeds). Small samples of equal spheres can crystallise on
this path: 2 of 11 at 150 spheres, whose FIRE packs were partly ordered already (porosity
0.324, 0.336), came out at 0.287-0.293 (the dilute start gave 0.367, 0.368); none of 12 at
300 spheres nor of 6 at 500 did.

Real sediments are frictional: compaction with friction gives mechanically
stable packs anywhere from random close packing (mu = 0, porosity ~0.36 for
equal spheres) to random loose packing (large mu, ~0.45; Silbert 2010, Soft
Matter 6, 2918; Song, Wang & Makse 2008, Nature 453, 629). The protocol
(:func:`dem_compaction`), in units of the mean radius ``R``, grain density 1 and
contact modulus ``E = 1`` (the result is scaled back; only the ratios matter):

1. the start is a dilute random set of the requested radii at packing fraction
   :data:`START_FRACTION` (0.40 in 3D, 0.60 in 2D), made without overlap by
   ``generate_packing(porosity=...)``'s own route (grains placed uniformly at
   random, overlaps removed by FIRE);
2. **compaction**: a stress-controlled periodic cell (servo on each axis to the
   Love–Weber stress ``p = pressure E``, default ``pressure`` 1e-4, so contact
   overlaps are ~1e-4 R, in 2D as in 3D: disks of thickness ``t`` have
   ``kn = 2 E t min(r1, r2) / (r1 + r2)`` ~ ``E t`` for any size, see
   :mod:`poregas.dem.material`, so the pack does not depend on the unit of length;
   strain capped at :data:`MAX_STRAIN_PER_STEP` = 3e-5 per time step) with
   Coulomb friction ``mu`` between grains and local damping 0.1,
   until the mean stress has stayed within 2 % of ``p`` for five records of 500
   steps with the unbalanced force ratio below 0.1 at the last (the cell servo
   keeps a floor of a few hundredths there), or for twenty records whatever that
   ratio (wide frictionless distributions stay above 0.1 under the servo);
3. **rest**: the servo goes on with its strain capped at
   :data:`REST_STRAIN_PER_STEP` (1e-6 per step, so its jitter no longer shakes the
   grains and a pack that had jammed only transiently is still brought back to
   ``p``) until the mean stress is within 5 % of ``p`` and, over the non-rattlers
   (grains with at least d contacts), the unbalanced force ratio is below
   :data:`REST_UNBALANCED` (0.01) and the kinetic energy below :data:`REST_KINETIC` (1e-4) times the elastic energy stored
   in the contacts (rattlers, which carry no load, are left out: local damping
   acts on the net force and cannot slow a grain flying free in its cage). If
   that has not happened within 50,000 steps (wide frictionless distributions),
   the rest goes on from the same state with local damping :data:`REST_DAMPING` (0.7)
   and kinetic damping (every grain's velocity zeroed just past each peak of the
   kinetic energy, checked every :data:`KINETIC_CHECK` steps; Cundall's kinetic damping
   of dynamic relaxation), the rest then confirmed over one record without it. Local damping takes a fraction of each grain's net force,
   so it hardly slows the soft collective modes of a frictionless pack near
   isostaticity, whose net forces are small: measured on Table 1's S0 1.64 at mu = 0
   (500 grains), the pack was in force balance (unbalanced 0.004) with its porosity
   settled (0.3247 over the last 50,000 steps) but kept a kinetic energy 1-3e-3 of the
   elastic one for 100,000 steps at damping 0.7, 90 % of it in grains of 4 or more
   contacts (not rattlers, not the density-scaled grains: 1e-6 of it); with kinetic
   damping the pack comes to rest in 142,000 steps in all (porosity 0.3264). Frictionless
   packs are slow to rest because the rest phase is also the end of their compaction:
   at the end of the compaction phase such a pack is not yet jammed (held at that
   volume, its stress fell to 1e-4 of the target), and at constant stress frictionless
   grains keep sliding into denser arrangements at a rate that vanishes as the pack
   approaches jamming (S0 1.64: porosity 0.339 -> 0.325 over 150,000 steps), where a
   frictional pack jams as it is compacted.

Throughout, grains smaller than :data:`MASS_SCALING` (half) the mean radius are
density-scaled (:func:`poregas.dem.material.scaled_masses`): their masses are
raised until their stability time step is that of a grain of half the mean
radius. Without it the smallest grains of Table 1's widest distributions
(r_min = 0.05 R_mean, S0 1.42-1.64) set a time step ten times below the one the
load-bearing grains need, so the skeleton of large grains (up to 3 R_mean)
oscillates over thousands of steps and neither phase ended within its 200,000
steps (measured, 500 grains, S0 1.64, mu = 0.5: porosity still falling from
0.53 to 0.42 under the rest servo, kinetic / elastic energy 0.06-0.4). Only the
path to rest depends on the masses, not the equilibrium; packs with no grain
below half the mean radius (equal spheres, S0 1.02) are unchanged bit for bit.

The pack keeps the small contact overlaps of its stress (~``pressure`` R, far
below the 5 % a packing file allows); its porosity counts each overlap lens once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..packing.box import Box
from ..packing.packing import Packing
from .control import Control
from .grains import pair_overlaps
from .material import Material, grain_inertia, grain_mass
from .simulation import DEMSimulation

__all__ = ["KINETIC_CHECK", "MAX_STRAIN_PER_STEP", "REST_DAMPING", "REST_KINETIC", "REST_STRAIN_PER_STEP", "REST_STRESS_TOL",
           "REST_UNBALANCED", "START_FRACTION", "CompactionResult", "coordination_number", "dem_compaction",
           "jammed_start"]

#: Packing fraction of the dilute random start, per dimension (below random loose packing: 0.55 / 0.77).
START_FRACTION = {3: 0.40, 2: 0.60}
#: Rest: the unbalanced force ratio of the non-rattlers (mean |net force| / mean contact normal force) below this ...
REST_UNBALANCED = 0.01
#: ... and the kinetic energy of the non-rattlers below this fraction of the elastic energy of the contacts.
REST_KINETIC = 1e-4
_STRESS_TOL = 0.02
_SERVO_UNBALANCED = 0.1
_DAMPING = 0.1  # local damping: 0.5 leaves frictionless packs looser (porosity 0.371-0.379 at 200 spheres)
_RECORD = 500  # time steps per record
_SETTLED = 5  # records the stress must stay at its target before the rest phase
_SETTLED_LONG = 20
_REST_FIRST = 100  # records of rest at the compaction's damping before the strongly damped rest
#: Local damping of the rest phase when the compaction's (0.1) has not brought the pack to rest in 50,000 steps
#: (measured: frictionless S0 1.25 packs of 500 grains kept an unbalanced force ratio of 0.15).
REST_DAMPING = 0.7
#: Time steps between two checks of the kinetic energy under kinetic damping (the strongly damped rest): velocities
#: and angular velocities are zeroed when it has fallen since the last check.
KINETIC_CHECK = 25
#: ... with the mean stress within this fraction of the target ...
REST_STRESS_TOL = 0.05
#: Cap on the cell's strain per time step while the pack comes to rest: the servo still holds the stress, but its
#: jitter (which keeps the unbalanced force ratio near 0.035 at the compaction cap) is 10 times smaller.
REST_STRAIN_PER_STEP = 1e-6
#: Cap on the cell's compressive strain per time step during compaction. Measured for 150-200 equal spheres at
#: mu = 0 (porosity): 0.366, 0.361, 0.369 (3 seeds) at 3e-5 with local damping 0.1; 0.371-0.381 at 1e-6-3e-5 with
#: damping 0.5 (slower is not denser); mu = 0.5 gives 0.433-0.441 at all of these.
MAX_STRAIN_PER_STEP = 3e-5
#: Density scaling (:func:`poregas.dem.material.scaled_masses`): grains below this fraction of the mean radius get
#: the mass that gives them the time step of a grain of that size, so dt follows the load-bearing grains.
MASS_SCALING = 0.5


@dataclass
class CompactionResult:
    """A DEM-compacted pack and how it was reached.

    Attributes
    ----------
    packing : Packing
        The pack at rest, in the caller's units (periodic, origin 0).
    coordination : float
        Mean contacts per non-rattler grain (:func:`coordination_number`).
    pressure : float
        Mean normal stress at rest, in units of E.
    steps, compaction_steps : int
        Time steps in all and of the compaction phase.
    unbalanced_force, kinetic_ratio : float
        The rest criterion's values at the end (of the non-rattlers).
    seconds : float
        Stepping time alone.
    """

    packing: Packing
    coordination: float
    pressure: float
    steps: int
    compaction_steps: int
    unbalanced_force: float
    kinetic_ratio: float
    seconds: float


def coordination_number(packing: Packing) -> float:
    """Mean number of touching neighbours (``d_ij < r_i + r_j``) per non-rattler grain.

    A rattler has fewer than ``d`` contacts (2 in 2D, 3 in 3D), the rule of
    the DEM's ``coordination`` row, applied once. O(n) by the shared neighbour
    list. 0 when every grain is a rattler (e.g. an overlap-free FIRE pack, whose
    grains are left gaps of ~1e-4 R).
    """
    a, b, ov = pair_overlaps(packing.centers, packing.radii, packing.box)
    touch = ov > 0
    count = np.bincount(a[touch], minlength=packing.n) + np.bincount(b[touch], minlength=packing.n)
    live = count >= packing.dim
    return float(count[live].mean()) if live.any() else 0.0


def _loaded_balance(sim: DEMSimulation) -> tuple[float, float]:
    """(kinetic energy, unbalanced force ratio) of the non-rattlers (grains with at least d contacts).

    The kinetic energy is translational + rotational, with the grains' real masses
    (under density scaling the light grains' scaled masses would count their motion
    up to 100 times over); the ratio is the mean |net
    force| over the non-rattlers / the mean contact normal force. Rattlers are left
    out: they carry no load, local damping (which acts on the net force) cannot
    slow a grain flying free in its cage, and a small grain of a wide distribution
    touching one or two neighbours is pushed by them until it leaves. O(n + m).
    """
    c = sim.contacts()
    count = np.bincount(c.i, minlength=sim.n) + np.bincount(c.j, minlength=sim.n)
    live = count >= sim.dim
    s = sim.state
    w = s.w if sim.dim == 3 else s.w[:, 2:3]
    mass = grain_mass(sim.r, sim.material.density, sim.dim)  # the real grains' (density scaling is the path's)
    inertia = grain_inertia(sim.r, mass, sim.dim)
    kinetic = float(0.5 * np.sum(mass[live] * np.einsum("ij,ij->i", s.v[live], s.v[live]))
                    + 0.5 * np.sum(inertia[live] * np.einsum("ij,ij->i", w[live], w[live])))
    fn = np.abs(c.normal_force)
    net = np.sqrt(np.einsum("ij,ij->i", s.f[live], s.f[live]))
    ratio = float(net.mean() / fn.mean()) if live.any() and fn.size and fn.mean() > 0 else np.inf
    return kinetic, ratio


def _stresses(row: dict, dim: int) -> np.ndarray:
    return np.array([row[f"stress_{a}{a}"] for a in "xyz"[:dim]])


def _damped(sim: DEMSimulation, grains, material: Material) -> DEMSimulation:
    """The same run (its whole state: positions, velocities, contacts with their shear springs, cell) with local
    damping :data:`REST_DAMPING` instead of the compaction's."""
    strong = DEMSimulation(grains, Material(**(material.to_dict() | {"local_damping": REST_DAMPING})),
                           steps_per_record=_RECORD, mass_scaling=MASS_SCALING)
    strong.state = sim.state
    strong.seconds = sim.seconds
    strong.restore()
    return strong


def _servo_to(sim: DEMSimulation, servo: Control, pressure: float, max_records: int) -> None:
    """Servo the cell until the mean stress has stayed within 2 % of ``pressure`` for :data:`_SETTLED` records
    with the unbalanced force ratio below 0.1 at the last, or for :data:`_SETTLED_LONG` records whatever it is
    (wide frictionless distributions keep it above 0.1 under the servo; the rest phase checks equilibrium)."""
    settled = 0
    for _ in range(max_records):
        row = sim.advance(_RECORD, servo)
        s = _stresses(row, sim.dim)
        settled = settled + 1 if abs(s.mean() / pressure - 1.0) <= _STRESS_TOL else 0
        if (settled >= _SETTLED and row["unbalanced_force"] <= _SERVO_UNBALANCED) or settled >= _SETTLED_LONG:
            return
    raise ValueError(f"DEM packing: the compaction did not reach the stress {pressure:g} E within "
                     f"{max_records * _RECORD} time steps (stresses {s.tolist()})")


def _kinetic_energy(sim: DEMSimulation) -> float:
    """Kinetic energy of every grain with the masses and inertias it moves with (density-scaled ones). O(n)."""
    s = sim.state
    return float(np.sum(sim.mass * np.einsum("ij,ij->i", s.v, s.v))
                 + np.sum(sim.inertia * np.einsum("ij,ij->i", s.w, s.w)))


def _kinetically_damped(sim: DEMSimulation, control: Control, n_steps: int, check: int = KINETIC_CHECK) -> dict:
    """``n_steps`` under ``control`` with kinetic damping: every ``check`` steps, if the kinetic energy has fallen
    since the last check (a peak has passed), every velocity and angular velocity is set to zero. The row of the
    end. Only removes energy; the static equilibria are those of the undamped system. Cost: that of the steps
    plus O(n) per check."""
    last = _kinetic_energy(sim)
    for done in range(0, n_steps, check):
        sim.advance(min(check, n_steps - done), control, return_row=False)
        energy = _kinetic_energy(sim)
        if energy < last:
            sim.state.v[:] = 0.0
            sim.state.w[:] = 0.0
            energy = 0.0
        last = energy
    return sim.row()


def _rest(sim: DEMSimulation, rest: Control, pressure: float, max_records: int,
          kinetic_damping: bool = False) -> tuple[dict, float]:
    """Relax under the slow servo until at rest (:data:`REST_UNBALANCED`, :data:`REST_KINETIC`, the mean stress
    within :data:`REST_STRESS_TOL` of ``pressure``), with :func:`_kinetically_damped` records if
    ``kinetic_damping``; the last row and its kinetic ratio. A record under kinetic damping that meets the
    criterion (its velocities may have just been zeroed) is confirmed by one record without it."""
    kinetic = np.inf
    confirm = False
    for _ in range(max_records):
        quench = kinetic_damping and not confirm
        row = _kinetically_damped(sim, rest, _RECORD) if quench else sim.advance(_RECORD, rest)
        elastic = row["elastic_energy"]
        kinetic, unbalanced = _loaded_balance(sim)
        kinetic = kinetic / elastic if elastic > 0 else np.inf
        row["unbalanced_force_loaded"] = unbalanced
        near = abs(_stresses(row, sim.dim).mean() / pressure - 1.0) <= REST_STRESS_TOL
        if near and unbalanced <= REST_UNBALANCED and kinetic <= REST_KINETIC:
            if not quench:
                return row, kinetic
            confirm = True
        else:
            confirm = False
    raise ValueError(f"DEM packing: the pack did not come to rest within {max_records * _RECORD} time steps "
                     f"(unbalanced force of the non-rattlers {unbalanced:.3g}, kinetic / elastic energy {kinetic:.3g})")


def jammed_start(start: Packing) -> Packing:
    """The frictionless FIRE jammed pack of ``start``'s radii (``generate_packing(radii=...)``), its random
    positions seeded by ``start``'s coordinates (the same start gives the same bytes). Cost: one jamming run,
    seconds at 500 grains."""
    from ..packing import generate_packing

    entropy = np.frombuffer(np.ascontiguousarray(start.centers, dtype=np.float64).tobytes(), dtype=np.uint32)
    return generate_packing(radii=start.radii, dim=start.dim, seed=np.random.default_rng(entropy))


def dem_compaction(start: Packing, friction: float, *, pressure: float = 1e-4, max_records: int = 400,
                   progress: bool = False) -> CompactionResult:
    """Compact the dilute periodic pack ``start`` with friction ``friction`` under ``pressure`` E; rest; return it.

    Parameters
    ----------
    start : Packing
        Periodic, without overlaps beyond 5 % (e.g. ``generate_packing(..., porosity=0.6)``).
    friction : float
        Coulomb coefficient mu >= 0 between grains; at 0 the compaction starts from
        :func:`jammed_start` instead.
    pressure : float
        Target isotropic stress in units of the contact modulus, in (0, 1e-2].
    max_records : int
        Records of 500 time steps allowed per phase.
    progress : bool
        Unused (the phases have no known length); kept for the generator's signature.

    Returns
    -------
    CompactionResult

    Raises
    ------
    ValueError
        Bad arguments (naming them), or a phase that did not converge within ``max_records``.

    Notes
    -----
    Cost: O(n) per time step; measured about 20,000-40,000 time steps for the
    compaction and a few thousand for the rest at 200-2,000 grains (see
    ``benchmarks/dem_packing_table.py``).
    """
    if not isinstance(start, Packing) or not start.periodic or not np.all(start.box.periodic):
        raise ValueError("dem_compaction: start must be a periodic Packing")
    if isinstance(friction, bool) or not np.isfinite(friction) or friction < 0:
        raise ValueError(f"friction must be a finite number >= 0, got {friction!r}")
    if isinstance(pressure, bool) or not np.isfinite(pressure) or not 0 < pressure <= 1e-2:
        raise ValueError(f"pressure must be in (0, 1e-2] (units of the contact modulus), got {pressure!r}")
    if friction == 0:
        start = jammed_start(start)
    dim = start.dim
    scale = start.mean_radius
    grains = (start.centers / scale, start.radii / scale, Box(start.box.lengths / scale, periodic=True))
    material = Material(density=1.0, young=1.0, stiffness_ratio=0.25, friction=float(friction),
                        local_damping=_DAMPING)
    sim = DEMSimulation(grains, material, steps_per_record=_RECORD, mass_scaling=MASS_SCALING)
    sim.prepare()
    servo = Control(n_steps=_RECORD, cell_stress={a: pressure for a in "xyz"[:dim]},
                    max_strain_rate=MAX_STRAIN_PER_STEP / sim.dt)
    rest = Control(n_steps=_RECORD, cell_stress={a: pressure for a in "xyz"[:dim]},
                   max_strain_rate=REST_STRAIN_PER_STEP / sim.dt)
    _servo_to(sim, servo, pressure, max_records)
    compaction_steps = int(sim.state.step)
    try:
        row, kinetic = _rest(sim, rest, pressure, _REST_FIRST)
    except ValueError:  # not at rest yet (wide frictionless distributions): go on with strong and kinetic damping
        sim = _damped(sim, grains, material)
        row, kinetic = _rest(sim, rest, pressure, max_records, kinetic_damping=True)
    s = sim.state
    box = Box(s.lengths * scale, periodic=True)
    pack = Packing(box.wrap(s.x * scale), start.radii.copy(), box)
    return CompactionResult(packing=pack, coordination=coordination_number(pack),
                            pressure=float(_stresses(row, dim).mean()), steps=int(s.step),
                            compaction_steps=compaction_steps, unbalanced_force=float(row["unbalanced_force_loaded"]),
                            kinetic_ratio=float(kinetic), seconds=float(sim.seconds))
