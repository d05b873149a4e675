"""The triaxial (3D) / biaxial (2D) compression test: isotropic consolidation, then axial loading at constant s3.

The test (compression positive throughout; the axial axis is the last one, z
in 3D and y in 2D):

1. **Consolidation.** Every boundary is servo-controlled to the confining
   stress ``s3``: the six (four) rigid walls of a wall sample, or every axis of
   a stress-controlled periodic cell. The grains may consolidate with a lower
   friction than they are tested with (``consolidation_friction``; a wall
   sample by default without friction, YADE's and PFC's way to a dense sample:
   a pack cut out of a periodic one is loose at its walls, porosity 0.42-0.49 at
   500 spheres when consolidated with mu = 0.5); grain-wall contacts take the
   lower of that and the wall friction. The loading runs with the material's
   friction: the switch is part of each record's :class:`Control`, so a resumed
   run replays it. It ends at the first record where every
   boundary stress is within ``stress_tol`` (1 %) of ``s3`` and the unbalanced
   force ratio (mean net force before local damping / mean contact force, YADE's
   ``unbalancedForce()``; :meth:`~poregas.dem.simulation.DEMSimulation.net_forces`) is below
   ``unbalanced_tol`` (:data:`UNBALANCED_TOL`: 0.01 between walls, YADE's usual
   threshold; 0.05 in a periodic cell, whose servo keeps a floor near 0.035).
2. **Axial loading.** The two axial walls move inward at the constant speed
   ``rate L0 / 2`` each (``L0`` the axial length at the end of consolidation,
   so the engineering axial strain grows at ``rate``), while the lateral walls
   stay servo-controlled to ``s3``; a periodic cell is shortened at the
   compressive true strain rate ``rate`` on the axial axis with the lateral axes
   stress-controlled to ``s3``. The default rate keeps the inertial number
   ``I = rate d_mean sqrt(density / s3)`` at 1e-3 (quasi-static: below ~1e-3
   the stress-strain curve of a dense pack no longer depends on the rate, GDR
   MiDi 2004, da Cruz et al. 2005). It ends at the axial strain ``axial_strain``.

The schedule (:class:`TriaxialSchedule`) is a pure function of the run's rows,
so a resumed run replays it. Servo walls follow YADE's ``TriaxialStressController`` (:class:`Control` with
``gain`` 0.75 and ``memory`` 0.8, :data:`WALL_SERVO`): the lateral walls of a
dilating sample must keep moving, and the plain PFC rule (gain 0.5) let s3 drift
1.7-1.9 % below its target during loading against YADE's 0.3 %. The periodic
cell keeps the plain rule (gain 0.5). Measured quantities: ``s1`` and ``s3`` are the
mean normal stresses of the axial and the lateral walls (the boundary stresses
a laboratory measures), or the diagonal of the Love–Weber stress in a
periodic cell; the deviator is ``q = s1 - s3``; the mobilised friction angle
(Mohr–Coulomb, cohesionless) is ``sin(phi) = (s1 - s3) / (s1 + s3)``; strains
are measured from the end of consolidation. The peak friction angle is that of
the largest ``q``; the residual one is the mean over the last fifth of the
loading (records with axial strain at least 80 % of the final one). The strains
at the peak are those of :func:`peak`: the vertex of a parabola fitted to the
top of the curve (every record within :data:`PEAK_WINDOW`, 5 %, of the largest
``q``), not of the single largest record, whose position on a flat top is set
by noise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..io.checkpoint import Checkpointer, run_identity
from ..packing.box import Box, face_names
from ..packing.packing import Packing
from .control import Control
from .material import Material
from .simulation import DEMResult, DEMSimulation

__all__ = ["CELL_SERVO", "CURVE_COLUMNS", "PEAK_WINDOW", "RESIDUAL_FRACTION", "UNBALANCED_TOL", "VTK_EVERY", "WALL_SERVO", "Frame",
           "TriaxialResult",
           "TriaxialSchedule", "boundary_sample", "frame_of", "friction_angle_deg",
           "peak", "peak_and_residual", "run_triaxial", "sample_packing", "wall_sample"]

#: The leading columns of ``triaxial.csv``, in order (more follow them).
CURVE_COLUMNS = ("axial_strain", "deviator_stress", "volumetric_strain", "confining_stress", "coordination")
#: The residual friction angle is the mean over the records with axial strain >= (1 - this) x the final one.
RESIDUAL_FRACTION = 0.2
#: The top of the curve :func:`peak` fits: the records around the largest deviator within this fraction of it.
PEAK_WINDOW = 0.05
_AX = "xyz"
#: Unbalanced-force ratio that ends consolidation: YADE's usual 0.01 between walls; 0.05 in a stress-controlled
#: periodic cell, whose servo keeps a floor of 0.03-0.04 there (measured: 150 equal spheres, mu = 0.5, s3 / E = 1e-3,
#: the cell stress within 0.05 % of its target and the kinetic energy ~1e-8 J for 30,000 steps).
UNBALANCED_TOL = {"walls": 0.01, "periodic": 0.05}
#: Records between two VTK frames.
VTK_EVERY = 20
#: Servo of the walls (``Control`` gain and memory): YADE's TriaxialStressController (stressDamping 0.25, 0.8).
WALL_SERVO = {"gain": 0.75, "memory": 0.8}
#: Servo of a stress-controlled periodic cell: the plain rule.
CELL_SERVO = {"gain": 0.5, "memory": 0.0}


def friction_angle_deg(s1, s3) -> np.ndarray:
    """Mobilised Mohr–Coulomb friction angle ``asin((s1 - s3) / (s1 + s3))`` in degrees (compression positive).

    Examples
    --------
    >>> float(np.round(friction_angle_deg(3.0, 1.0), 6))   # s1/s3 = 3: sin(phi) = 1/2
    30.0
    """
    s1, s3 = np.asarray(s1, float), np.asarray(s3, float)
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = np.where(s1 + s3 > 0, (s1 - s3) / (s1 + s3), np.nan)
    return np.degrees(np.arcsin(np.clip(ratio, -1.0, 1.0)))


def wall_sample(pack: Packing) -> Packing:
    """The grains of ``pack`` inside rigid walls: a finite box just enclosing every grain (no wall overlap).

    A periodic pack loses its periodic neighbours across the faces, so the
    layers at the walls are looser until consolidation closes them. O(n).
    """
    lo = (pack.centers - pack.radii[:, None]).min(axis=0)
    hi = (pack.centers + pack.radii[:, None]).max(axis=0)
    return Packing(pack.centers.copy(), pack.radii.copy(), Box(hi - lo, periodic=False, origin=lo))


def sample_packing(config) -> Packing:
    """The test's starting grains: the configuration's packing file, or a jammed pack of ``n`` grains.

    A generated pack is :func:`~poregas.packing.generate_packing`'s jammed
    frictionless pack (dense: porosity 0.355 for equal spheres) of mean radius
    ``config.mean_radius``. Raises ValueError naming ``--packing`` for a file
    that cannot be read.
    """
    from ..packing import generate_packing, read_packing

    if config.packing is not None:
        try:
            pack = read_packing(config.packing)
        except FileNotFoundError:
            raise ValueError(f"--packing: file not found: {config.packing}") from None
        except (OSError, ValueError) as exc:
            raise ValueError(f"--packing: {exc}") from None
        low = 16 if pack.dim == 2 else 64
        if pack.n < low:
            raise ValueError(f"--packing {config.packing}: {pack.n} grains; a sample needs at least {low}")
        return pack
    return generate_packing(config.n, dim=config.dim, mean_radius=config.mean_radius, seed=config.seed)


class TriaxialSchedule:
    """Consolidation to ``confining`` on every boundary, then axial loading at ``rate`` to ``axial_strain``.

    ``next(model, done)`` reads only the model's rows (``model.state.rows``):
    the loading starts after the first row that meets the consolidation
    criterion, so a resumed run makes the same choices. Cost: O(1) per call
    (the start row is found once and remembered, as derived data).

    Parameters
    ----------
    confining : float
        s3 (Pa, > 0).
    axis : int
        The axial axis.
    rate : float
        Axial strain rate (1/s, > 0).
    axial_strain : float
        Final axial strain.
    periodic : bool
        A stress-controlled periodic cell instead of walls.
    dim : int
    steps_per_record : int
        Time steps of a record.
    wall_speed_cap : float
        Largest servo-wall speed (m/s).
    cell_rate_cap : float
        Largest strain rate (1/s) of a servo-controlled cell axis during consolidation.
    stress_tol, unbalanced_tol : float
        Consolidation criterion (relative stress error, unbalanced force ratio;
        default :data:`UNBALANCED_TOL`).
    max_consolidation_records : int
        Records after which a consolidation that has not converged is an error.
    consolidation_friction : float, optional
        Grain friction during consolidation (grain-wall: the lower of this and the
        material's wall friction); None: the material's, unchanged.
    servo : dict, optional
        ``gain`` and ``memory`` of the servo (default :data:`WALL_SERVO` between walls,
        :data:`CELL_SERVO` in a periodic cell).
    """

    def __init__(self, confining: float, axis: int, rate: float, axial_strain: float, *, periodic: bool, dim: int,
                 steps_per_record: int, wall_speed_cap: float | None = None, cell_rate_cap: float | None = None,
                 stress_tol: float = 0.01,
                 unbalanced_tol: float | None = None, max_consolidation_records: int = 2000,
                 consolidation_friction: float | None = None, wall_friction: float | None = None,
                 servo: dict | None = None) -> None:
        self.confining, self.axis, self.rate, self.axial_strain = float(confining), int(axis), float(rate), \
            float(axial_strain)
        self.periodic, self.dim, self.steps_per_record = bool(periodic), int(dim), int(steps_per_record)
        self.wall_speed_cap, self.cell_rate_cap = wall_speed_cap, cell_rate_cap
        if unbalanced_tol is None:
            unbalanced_tol = UNBALANCED_TOL["periodic" if periodic else "walls"]
        self.stress_tol, self.unbalanced_tol = float(stress_tol), float(unbalanced_tol)
        self.max_consolidation_records = int(max_consolidation_records)
        self.consolidation_friction = None if consolidation_friction is None else float(consolidation_friction)
        self.wall_friction = None if wall_friction is None else float(wall_friction)
        self.servo = dict(servo if servo is not None else (CELL_SERVO if periodic else WALL_SERVO))
        self._start: int | None = None

    def params(self) -> dict:
        """The schedule's parameters (part of the run's checkpoint identity)."""
        return {"confining": self.confining, "axis": self.axis, "rate": self.rate, "axial_strain": self.axial_strain,
                "periodic": self.periodic, "steps_per_record": self.steps_per_record,
                "wall_speed_cap": self.wall_speed_cap, "cell_rate_cap": self.cell_rate_cap,
                "stress_tol": self.stress_tol,
                "unbalanced_tol": self.unbalanced_tol, "max_consolidation_records": self.max_consolidation_records,
                **({} if self.consolidation_friction is None else
                   {"consolidation_friction": self.consolidation_friction, "wall_friction": self.wall_friction}),
                **({} if self.servo == CELL_SERVO else {"servo": self.servo})}

    def total(self) -> None:
        """Unknown in advance (consolidation ends when converged)."""

    # ------------------------------------------------------------ the boundaries
    def boundary_stresses(self, row: dict) -> dict[str, float]:
        """The normal stress on each boundary of ``row``: walls by face, or periodic axes (Love–Weber)."""
        if self.periodic:
            return {a: row[f"stress_{a}{a}"] for a in _AX[: self.dim]}
        return {f: row[f"wall_stress_{f}"] for f in face_names(self.dim)}

    def consolidated(self, row: dict) -> bool:
        """Every boundary stress within ``stress_tol`` of s3 and the unbalanced force below ``unbalanced_tol``."""
        s = self.boundary_stresses(row)
        ok = all(abs(v - self.confining) <= self.stress_tol * self.confining for v in s.values())
        return ok and row["unbalanced_force"] <= self.unbalanced_tol

    def start_row(self, rows: list) -> int | None:
        """Index of the row that ends consolidation (the loading's reference), or None while consolidating."""
        if self._start is not None and self._start < len(rows) and self.consolidated(rows[self._start]):
            return self._start
        self._start = next((k for k, row in enumerate(rows) if self.consolidated(row)), None)
        return self._start

    def _friction(self) -> dict:
        """The Control's friction overrides of the consolidation (none without ``consolidation_friction``)."""
        mu = self.consolidation_friction
        if mu is None:
            return {}
        wall = mu if self.wall_friction is None else min(mu, self.wall_friction)
        return {"friction": mu, "wall_friction": wall}

    def _consolidation(self) -> Control:
        if self.periodic:
            return Control(n_steps=self.steps_per_record, cell_stress={a: self.confining for a in _AX[: self.dim]},
                           max_strain_rate=self.cell_rate_cap, **self.servo, **self._friction())
        return Control(n_steps=self.steps_per_record, wall_stress={f: self.confining for f in face_names(self.dim)},
                       max_wall_velocity=self.wall_speed_cap, **self.servo, **self._friction())

    def _loading(self, length0: float) -> Control:
        a = _AX[self.axis]
        if self.periodic:
            lateral = {b: self.confining for b in _AX[: self.dim] if b != a}
            return Control(n_steps=self.steps_per_record, strain_rate={a: self.rate}, cell_stress=lateral,
                           max_strain_rate=10.0 * self.rate, **self.servo)
        speed = 0.5 * self.rate * length0
        lateral = {f: self.confining for f in face_names(self.dim) if f[0] != a}
        return Control(n_steps=self.steps_per_record, wall_velocity={f"{a}-": speed, f"{a}+": speed},
                       wall_stress=lateral, max_wall_velocity=self.wall_speed_cap, **self.servo)

    def next(self, model: DEMSimulation, done: int) -> Control | None:
        """The Control of the next record, or None once the axial strain is reached.

        Raises
        ------
        ValueError
            If consolidation has not converged within ``max_consolidation_records`` records.
        """
        rows = model.state.rows
        k = self.start_row(rows)
        if k is None:
            if len(rows) >= self.max_consolidation_records:
                last = rows[-1]
                s = self.boundary_stresses(last)
                worst = max(s, key=lambda f: abs(s[f] - self.confining))
                raise ValueError(
                    f"consolidation to --confining {self.confining:g} Pa did not converge in {len(rows)} records "
                    f"(boundary {worst}: {s[worst]:.4g} Pa, unbalanced force {last['unbalanced_force']:.3g}); "
                    "raise --damping (local damping) or use more grains")
            return self._consolidation()
        length0 = rows[k][f"length_{_AX[self.axis]}"]
        if 1.0 - rows[-1][f"length_{_AX[self.axis]}"] / length0 >= self.axial_strain:
            return None
        return self._loading(length0)


@dataclass
class Frame:
    """One VTK frame of the grains: time, centres, radii, velocities, net forces, and the contacts as lines.

    ``lines`` holds the grain pairs in contact whose branch does not cross a
    periodic face (those would draw across the cell), with their ``normal_force``.
    """

    time: float
    x: np.ndarray
    r: np.ndarray
    v: np.ndarray
    f: np.ndarray
    lines: np.ndarray
    normal_force: np.ndarray


def frame_of(sim: DEMSimulation) -> Frame:
    """The current state of ``sim`` as a :class:`Frame`. O(n + contacts)."""
    s = sim.state
    c = sim.contacts()
    inside = np.all(np.abs(s.x[c.j] - s.x[c.i] - c.branch) <= 1e-9 * np.max(s.lengths), axis=1)
    return Frame(float(s.time), s.x.copy(), sim.r.copy(), s.v.copy(), s.f.copy(),
                 np.stack([c.i[inside], c.j[inside]], axis=1).astype(np.int64), c.normal_force[inside].copy())


class _Recorder:
    """A schedule that keeps a :class:`Frame` every ``every`` records (and the last) and defers to ``schedule``."""

    def __init__(self, schedule: TriaxialSchedule, every: int | None) -> None:
        self.schedule, self.every, self.frames = schedule, every, []

    def total(self) -> None:
        return self.schedule.total()

    def next(self, model: DEMSimulation, done: int):
        value = self.schedule.next(model, done)
        if self.every is not None and (value is None or done % self.every == 0):
            self.frames.append(frame_of(model))
        return value


@dataclass
class TriaxialResult:
    """The outcome of a triaxial / biaxial test.

    Attributes
    ----------
    curve : dict of str -> ndarray
        The loading curve, one entry per record from the end of consolidation:
        :data:`CURVE_COLUMNS` then ``axial_stress, mean_stress, friction_angle_deg,
        porosity, unbalanced_force, kinetic_energy, step, time``.
    consolidation : dict of str -> ndarray
        The DEM rows of the consolidation phase.
    summary_values : dict
        ``summary.json``'s keys (see :meth:`summary`).
    dem : DEMResult
        The simulation's own result (final grains, contacts, the full table).
    frames : list of Frame
        VTK frames (``config.vtk``): every :data:`VTK_EVERY` records of this process's run and the last.
    """

    curve: dict[str, np.ndarray]
    consolidation: dict[str, np.ndarray]
    summary_values: dict
    dem: DEMResult = field(repr=False)
    frames: list = field(default_factory=list, repr=False)

    def summary(self) -> dict:
        """``peak_friction_angle_deg, residual_friction_angle_deg, peak_deviator_stress,
        axial_strain_at_peak, volumetric_strain_at_peak, n_grains, steps, seconds`` (stepping alone), ``dt``,
        ``inertial_number`` and the parameters."""
        return dict(self.summary_values)


def _curve(rows: list, start: int, schedule: TriaxialSchedule) -> dict[str, np.ndarray]:
    """The loading curve from the rows (the start row is its first point, at zero strain)."""
    a = _AX[schedule.axis]
    ref = rows[start]
    load = rows[start:]
    length0 = ref[f"length_{a}"]
    vol0 = float(np.prod([ref[f"length_{b}"] for b in _AX[: schedule.dim]]))

    def col(name):
        return np.array([r[name] for r in load], dtype=float)

    if schedule.periodic:
        s1 = col(f"stress_{a}{a}")
        lateral = [col(f"stress_{b}{b}") for b in _AX[: schedule.dim] if b != a]
    else:
        s1 = 0.5 * (col(f"wall_stress_{a}-") + col(f"wall_stress_{a}+"))
        lateral = [col(f"wall_stress_{f}") for f in face_names(schedule.dim) if f[0] != a]
    s3 = np.mean(lateral, axis=0)
    vol = np.prod([col(f"length_{b}") for b in _AX[: schedule.dim]], axis=0)
    mean = (s1 + (schedule.dim - 1) * s3) / schedule.dim
    return {
        "axial_strain": 1.0 - col(f"length_{a}") / length0,
        "deviator_stress": s1 - s3,
        "volumetric_strain": (vol0 - vol) / vol0,
        "confining_stress": s3,
        "coordination": col("coordination"),
        "axial_stress": s1,
        "mean_stress": mean,
        "friction_angle_deg": friction_angle_deg(s1, s3),
        "porosity": col("porosity"),
        "unbalanced_force": col("unbalanced_force"),
        "kinetic_energy": col("kinetic_energy"),
        "step": np.array([r["step"] for r in load], dtype=np.int64),
        "time": col("time"),
    }


def peak(axial_strain, deviator_stress, volumetric_strain, window: float = PEAK_WINDOW) -> dict:
    """The peak of a stress-strain curve: the largest deviator and the strains at the top of the curve.

    The top is the contiguous run of records around the largest ``q`` whose
    ``q`` is at least ``(1 - window) max q``. A parabola fitted to it by least
    squares gives the peak's axial strain (its vertex, kept inside the top; the
    largest record's if the fit is not concave) and the volumetric strain there
    (linear interpolation between records). The largest record alone is
    ill-conditioned where the top is flat: a dense sample keeps ``q`` within 1 %
    of its maximum over 0.3-1.7 % of axial strain while it dilates at 0.6-1.2
    volumetric per axial, so noise (or round-off) moves that record from one end
    of the plateau to the other and its volumetric strain by a factor 2 (see
    ``benchmarks/README.md``, DEM against YADE); the parabola is set by every record
    of the top and by its flanks. The same function reads YADE's curve in
    ``benchmarks/dem_vs_yade.py``. O(n).

    Parameters
    ----------
    axial_strain, deviator_stress, volumetric_strain : array_like, shape (n,)
        The curve, axial strain increasing.
    window : float
        Depth of the top, a fraction of the largest ``q`` in (0, 1).

    Returns
    -------
    dict
        ``peak_deviator_stress`` (the largest ``q``), ``axial_strain_at_peak`` and
        ``volumetric_strain_at_peak`` (the parabola's), ``peak_index`` (the largest
        record), ``axial_strain_at_max`` and ``volumetric_strain_at_max`` (that
        record's), ``peak_top`` (the top's first and last axial strain) and
        ``peak_window``.

    Examples
    --------
    >>> ea = np.linspace(0.0, 0.1, 101)
    >>> q = 1.0 - 100.0 * (ea - 0.0437) ** 2          # a parabola with its vertex between records
    >>> p = peak(ea, q, -ea)
    >>> round(p["axial_strain_at_peak"], 12), round(p["volumetric_strain_at_peak"], 12), p["axial_strain_at_max"]
    (0.0437, -0.0437, 0.044)
    """
    ea, q, ev = (np.asarray(a, dtype=float).reshape(-1) for a in (axial_strain, deviator_stress, volumetric_strain))
    if not ea.size or ea.shape != q.shape or ea.shape != ev.shape:
        raise ValueError("peak: axial_strain, deviator_stress and volumetric_strain must be non-empty and equally long")
    if isinstance(window, bool) or not np.isfinite(window) or not 0.0 < window < 1.0:
        raise ValueError(f"peak: window must be in (0, 1), got {window!r}")
    k = int(np.argmax(q))
    level = q[k] - window * abs(q[k])
    below = np.flatnonzero(q < level)
    lo = int(below[below < k].max()) + 1 if np.any(below < k) else 0
    hi = int(below[below > k].min()) if np.any(below > k) else ea.size
    e, top = ea[lo:hi], q[lo:hi]
    at = float(ea[k])
    if e.size >= 3 and e[-1] > e[0]:
        mid, half = 0.5 * (e[0] + e[-1]), 0.5 * (e[-1] - e[0])
        c2, c1, _ = np.polyfit((e - mid) / half, top, 2)
        if c2 < 0:
            at = float(np.clip(mid - half * c1 / (2.0 * c2), e[0], e[-1]))
    return {"peak_deviator_stress": float(q[k]), "axial_strain_at_peak": at,
            "volumetric_strain_at_peak": float(np.interp(at, e, ev[lo:hi])), "peak_index": k,
            "axial_strain_at_max": float(ea[k]), "volumetric_strain_at_max": float(ev[k]),
            "peak_top": [float(e[0]), float(e[-1])], "peak_window": float(window)}


def peak_and_residual(curve: dict[str, np.ndarray], confining: float | None = None) -> dict:
    """:func:`peak` and the friction angle of the largest deviator, the residual angle of the last fifth, and the
    largest relative departure of s3 from ``confining`` (default: its first value)."""
    phi, ea = curve["friction_angle_deg"], curve["axial_strain"]
    top = peak(ea, curve["deviator_stress"], curve["volumetric_strain"])
    tail = ea >= (1.0 - RESIDUAL_FRACTION) * ea[-1]
    ref = curve["confining_stress"][0] if confining is None else confining
    return {**top, "peak_friction_angle_deg": float(phi[top["peak_index"]]),
            "residual_friction_angle_deg": float(np.mean(phi[tail])),
            "residual_from_axial_strain": float((1.0 - RESIDUAL_FRACTION) * ea[-1]),
            "max_confining_error": float(np.max(np.abs(curve["confining_stress"] / ref - 1.0)))}


def boundary_sample(pack: Packing, periodic: bool) -> Packing:
    """The grains in the test's boundaries: as given for a periodic cell, inside :func:`wall_sample`'s walls else."""
    if periodic:
        if not pack.periodic or not np.all(pack.box.periodic):
            raise ValueError("--cell periodic needs a periodic packing (a '# box:' line); use --cell walls")
        return pack
    return wall_sample(pack)


def run_triaxial(pack: Packing, config, *, steps_per_record: int | None = None) -> TriaxialResult:
    """Run the test of ``config`` (a :class:`~poregas.dem.job.TriaxialConfig`) on the grains of ``pack``.

    Parameters
    ----------
    pack : Packing
        The grains (radii in metres); walls enclose them (``cell="walls"``) or
        its periodic box becomes the stress-controlled cell.
    config : TriaxialConfig
    steps_per_record : int, optional
        Time steps per record (default: the number that strains the sample by
        1e-3 / 4 per record during loading, at least 50, so the curve has about
        4000 points per unit strain).

    Returns
    -------
    TriaxialResult

    Notes
    -----
    Cost: O(n) per time step; the loading takes about
    ``axial_strain / (rate dt)`` time steps (``dt = 0.2`` times the critical
    step), ``0.2 I sqrt(s3 / E)`` strain per step for equal spheres at inertial
    number I: with the defaults (I = 1e-3, s3 / E = 1e-3) about 16,000 steps to
    10 % axial strain, plus consolidation.
    """
    periodic = config.cell == "periodic"
    sample = boundary_sample(pack, periodic)
    dim = sample.dim
    material = Material(density=config.density, young=config.young, stiffness_ratio=config.stiffness_ratio,
                        friction=config.friction, local_damping=config.damping, wall_friction=config.wall_friction)
    rate = config.rate_for(2.0 * sample.mean_radius)
    probe = DEMSimulation(sample, material, steps_per_record=1)
    if steps_per_record is None:
        steps_per_record = max(50, round(2.5e-4 / (rate * probe.dt)))
    sim = DEMSimulation(sample, material, steps_per_record=steps_per_record)
    axis = dim - 1
    length = float(sample.box.lengths[axis])
    cap = max(10.0 * 0.5 * rate * length, 1e-3 * sample.mean_radius / sim.dt)
    schedule = TriaxialSchedule(config.confining, axis, rate, config.axial_strain, periodic=periodic, dim=dim,
                                steps_per_record=steps_per_record, wall_speed_cap=None if periodic else cap,
                                cell_rate_cap=1e-5 / sim.dt if periodic else None,
                                consolidation_friction=config.consolidation_for(periodic),
                                wall_friction=material.wall_friction if material.wall_friction is not None
                                else material.friction)
    ckpt = None
    if config.checkpoint_dir is not None:
        params, arrays = sim.identity()
        ident = run_identity({"run": "dem triaxial", **params, "schedule": schedule.params()}, arrays)
        ckpt = Checkpointer(config.checkpoint_dir, ident, option="--out")
    recorder = _Recorder(schedule, VTK_EVERY if config.vtk else None)
    sim.run(recorder, progress=config.progress, checkpoint=ckpt, checkpoint_every=50)
    rows = sim.state.rows
    start = schedule.start_row(rows)
    curve = _curve(rows, start, schedule)
    dem = sim.result
    table = dem.table
    consolidation = {k: v[:start + 1] for k, v in table.items()}
    values = peak_and_residual(curve, config.confining) | {
        "n_grains": sim.n, "dim": dim, "steps": int(sim.state.step), "consolidation_steps": int(rows[start]["step"]),
        "seconds": float(sim.seconds), "dt": sim.dt, "dt_critical": sim.dt_critical,
        "strain_rate": rate, "inertial_number": rate * 2.0 * sample.mean_radius
        * math.sqrt(config.density / config.confining),
        "steps_per_record": steps_per_record, "porosity_start": float(curve["porosity"][0]),
        "cell": config.cell, "confining": config.confining, "friction": config.friction,
        "axial_strain_end": config.axial_strain, "young": config.young, "density": config.density,
        "stiffness_ratio": config.stiffness_ratio, "damping": config.damping, "seed": config.seed,
        "wall_friction": material.friction if config.wall_friction is None else config.wall_friction,
        "consolidation_friction": config.friction if schedule.consolidation_friction is None
        else schedule.consolidation_friction, "servo_gain": schedule.servo["gain"],
        "servo_memory": schedule.servo["memory"], "wall_speed_cap": schedule.wall_speed_cap,
        "packing": config.packing, "mean_radius": float(sample.mean_radius),
        "residual_fraction": RESIDUAL_FRACTION,
    }
    return TriaxialResult(curve, consolidation, values, dem, recorder.frames)
