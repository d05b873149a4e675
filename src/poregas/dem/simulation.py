"""The DEM time loop on the shared stepping driver: :class:`DEMSimulation`, its state and its result.

One driver step is one record: ``control.n_steps`` (default
``steps_per_record``) velocity-Verlet time steps run inside one numba call
(:func:`poregas.dem._kernels.run_steps`: neighbour-list rebuild check and
rebuild, contact and wall forces, bonds, servo walls, periodic cell, damping,
integration), then one row of macroscopic quantities. The contact law is in
:mod:`poregas.dem.material`, the boundary driving in :mod:`poregas.dem.control`,
the stress measure in :mod:`poregas.dem.stress`.

Rows (``DEMResult.table``): ``step, time``; ``stress_xx, stress_yy[, stress_zz],
stress_xy[, stress_xz, stress_yz]`` (Love–Weber of grain and wall contacts, the
symmetric part, compression positive); ``strain_xx, ...`` (compressive
engineering strain ``(L0 - L) / L0`` of the box length on periodic axes, of the
wall distance on wall axes), ``volumetric_strain`` (``(V0 - V) / V0``),
``porosity`` (``1 - sum grain volume / V``, overlaps not subtracted);
``coordination`` (contacts, grain or wall, per non-rattler grain; a rattler has
fewer than ``d`` contacts: 2 in 2D, 3 in 3D, one pass), ``n_contacts``,
``kinetic_energy`` (translation about the cell's affine field plus rotation),
``elastic_energy``, ``unbalanced_force`` (mean |net force| over free grains, before local damping
(:meth:`DEMSimulation.net_forces`), / mean contact normal force), ``broken_bonds``, ``wall_stress_<face>`` (normal
force on the wall / its area, 2D per unit thickness) and ``length_<axis>``.
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, field, fields
from pathlib import Path

import numba
import numpy as np

from ..driver import SteppingModel
from ..io.results import load_result, register_result, save_result
from ..io.table import Table
from ..packing.box import Box, face_names
from . import _kernels as K
from .contacts import BrokenBonds, Contacts, broken_bonds, contacts_of
from .control import Control
from .grains import MAX_OVERLAP, as_grains, pair_overlaps
from .material import Material, critical_time_step, grain_inertia, grain_mass, grain_time_steps, scaled_masses
from .stress import love_weber_stress

__all__ = ["DEMInstability", "DEMResult", "DEMSimulation", "DEMState"]


class DEMInstability(ValueError):
    """The run blew up numerically (non-finite values, or a grain driven through another or a wall)."""


@dataclass
class DEMState:
    """Everything a resumed DEM run needs (arrays: see :mod:`poregas.dem._kernels` for their layout)."""

    x: np.ndarray
    v: np.ndarray
    w: np.ndarray
    f: np.ndarray
    t: np.ndarray
    lengths: np.ndarray
    origin: np.ndarray
    wall_pos: np.ndarray
    wall_vel: np.ndarray
    wall_force: np.ndarray
    wall_stiff: np.ndarray
    wfs: np.ndarray
    wfn: np.ndarray
    wov: np.ndarray
    cell_rate: np.ndarray
    pint: np.ndarray
    pflt: np.ndarray
    xref: np.ndarray
    bij: np.ndarray
    bstate: np.ndarray
    bfloat: np.ndarray
    step: int = 0
    time: float = 0.0
    cap: int = 64
    rows: list = field(default_factory=list)


@register_result(kind="dem", version=1)
@dataclass
class DEMResult:
    """The outcome of a DEM run: the per-record table, final grains, contacts and broken bonds."""

    table: dict[str, np.ndarray]
    x: np.ndarray
    v: np.ndarray
    w: np.ndarray
    r: np.ndarray
    box: Box
    contacts: Contacts
    broken: BrokenBonds
    info: dict

    def summary(self) -> dict:
        """A flat dict of JSON scalars: ``n_grains, dim, steps, time, dt, dt_critical, seconds`` (stepping alone),
        ``particle_steps_per_second, n_bonds, threading_layer, n_contacts, broken_bonds`` and the last row's
        columns as ``final_<column>``."""
        last = {f"final_{k}": (v[-1].item() if len(v) else None) for k, v in self.table.items()}
        return {**self.info, "n_contacts": self.contacts.n, "broken_bonds": self.broken.n, **last}

    def to_record(self) -> tuple[dict, dict]:
        """The result as a record of :func:`poregas.io.save_result`: the table, grains, contacts, broken bonds."""
        arrays: dict = {"table": Table(self.table), "x": self.x, "v": self.v, "w": self.w, "r": self.r}
        for prefix, obj in (("contacts", self.contacts), ("broken", self.broken)):
            arrays.update({f"{prefix}/{f.name}": getattr(obj, f.name) for f in fields(obj)})
        return {"box": self.box.to_dict(), "info": self.info}, arrays

    @classmethod
    def from_record(cls, meta: dict, arrays: dict, version: int = 1) -> DEMResult:
        """Inverse of :meth:`to_record`."""
        parts = {prefix: {f.name: arrays[f"{prefix}/{f.name}"] for f in fields(kind)}
                 for prefix, kind in (("contacts", Contacts), ("broken", BrokenBonds))}
        return cls(table=arrays["table"].to_dict(), x=arrays["x"], v=arrays["v"], w=arrays["w"], r=arrays["r"],
                   box=Box.from_dict(meta["box"]), contacts=Contacts(**parts["contacts"]),
                   broken=BrokenBonds(**parts["broken"]), info=dict(meta["info"]))

    def save(self, path) -> Path:
        """Write the result to one file (:func:`poregas.io.save_result`)."""
        return save_result(self, path)

    @classmethod
    def load(cls, path) -> DEMResult:
        """Read a file written by :meth:`save` (:func:`poregas.io.load_result`)."""
        return load_result(path, cls)


class DEMSimulation(SteppingModel):
    """Dry DEM of disks (2D) or spheres (3D) in a box with periodic and wall axes.

    Parameters
    ----------
    grains : Packing or (x, r, box)
        Starting assembly; overlaps beyond ``max_overlap`` of the smaller radius are refused.
    material : Material
    dt : float, optional
        Time step; default ``dt_safety * critical_time_step``; a given dt above
        :func:`~poregas.dem.material.critical_time_step` is refused.
    dt_safety : float
        In (0, 1].
    gravity : array_like (d,), optional
        m/s^2.
    skin : float, optional
        Verlet skin (default 0.2 mean radii).
    fixed : bool array (n,), optional
        Grains that never move.
    driven : (indices, velocities (k, d)), optional
        Grains moved at a constant prescribed velocity (their rotation held).
    velocities, angular_velocities : arrays (n, d) and (n, 3), optional
        Initial values (2D: angular velocity about z in column 2).
    fixed_rotation : bool or bool array (n,), optional
        Grains that translate but never rotate (True: all).
    bonds : bool
        Bond every pair that touches or whose gap is below ``bond_tolerance`` mean radii.
    bond_tolerance : float
        >= 0.
    steps_per_record : int
        Time steps of one driver step unless its Control says.
    max_overlap : float
        Largest starting overlap (fraction of the smaller radius); default 0.05.
    parallel : bool, optional
        Kernel form (same bytes either way); default: parallel when numba has more than one thread.
    mass_scaling : float, optional
        Density scaling for quasi-static runs (:func:`~poregas.dem.material.scaled_masses`): grains whose
        stability time step is below that of a grain of ``mass_scaling`` mean radii (in (0, 1]) get the mass
        and inertia that bring them up to it, so ``dt`` follows the load-bearing grains rather than the
        smallest ones; porosity and stresses use the real volumes, kinetic energies and damping the scaled
        masses. None (default): real masses.
    """

    name = "dem"
    state_class = DEMState

    def __init__(self, grains, material: Material, *, dt: float | None = None, dt_safety: float = 0.2,
                 gravity=None, skin: float | None = None, fixed=None, driven=None, velocities=None,
                 angular_velocities=None, fixed_rotation=None, bonds: bool = False, bond_tolerance: float = 0.01,
                 steps_per_record: int = 100, max_overlap: float = MAX_OVERLAP, parallel: bool | None = None,
                 mass_scaling: float | None = None):
        if not isinstance(material, Material):
            raise TypeError(f"DEMSimulation: material must be a Material, got {type(material).__name__}")
        g = as_grains(grains, max_overlap=max_overlap)
        self.grains, self.material = g, material
        self.box, self.dim, self.n = g.box, g.dim, g.n
        d, n = self.dim, self.n
        self.r = g.r
        self.mass_scaling = self._mass_scaling(mass_scaling)
        if self.mass_scaling is None:
            self.mass = grain_mass(g.r, material.density, d)
            self.inertia = grain_inertia(g.r, self.mass, d)
            self.dt_critical = critical_time_step(g.r, material, d)
        else:
            self.mass, self.inertia = scaled_masses(g.r, material, d, self.mass_scaling * float(g.r.mean()))
            self.dt_critical = float(np.min(grain_time_steps(g.r, material, d, self.mass, self.inertia)))
        if isinstance(dt_safety, bool) or not isinstance(dt_safety, (int, float)) or not 0 < dt_safety <= 1:
            raise ValueError(f"DEMSimulation: dt_safety must be in (0, 1], got {dt_safety!r}")
        if dt is None:
            self.dt = float(dt_safety * self.dt_critical)
        else:
            if isinstance(dt, bool) or not isinstance(dt, (int, float)) or not math.isfinite(dt) or dt <= 0:
                raise ValueError(f"DEMSimulation: dt must be a finite number > 0, got {dt!r}")
            if dt > self.dt_critical:
                raise ValueError(f"DEMSimulation: dt = {dt:.6g} s is above the stability limit "
                                 f"{self.dt_critical:.6g} s (critical_time_step); give dt <= {self.dt_critical:.6g}")
            self.dt = float(dt)
        self.gravity = self._vector("gravity", gravity, d)
        self._external = None  # the external force of the last step (advance)
        rmean = float(g.r.mean())
        self.skin = 0.2 * rmean if skin is None else float(skin)
        if not math.isfinite(self.skin) or self.skin <= 0:
            raise ValueError(f"DEMSimulation: skin must be finite and > 0, got {skin!r}")
        self.held = np.zeros(n, bool)
        self.v0 = self._array("velocities", velocities, (n, d))
        self.w0 = self._array("angular_velocities", angular_velocities, (n, 3))
        if fixed is not None:
            fixed = np.asarray(fixed)
            if fixed.dtype != bool or fixed.shape != (n,):
                raise ValueError(f"DEMSimulation: fixed must be a bool mask of shape ({n},), got {fixed.dtype} "
                                 f"{fixed.shape}")
            self.held |= fixed
            self.v0[fixed] = 0.0
            self.w0[fixed] = 0.0
        if driven is not None:
            idx, vel = driven
            idx = np.asarray(idx, np.int64).reshape(-1)
            vel = np.broadcast_to(np.asarray(vel, float), (idx.size, d))
            if idx.size and (idx.min() < 0 or idx.max() >= n) or not np.all(np.isfinite(vel)):
                raise ValueError(f"DEMSimulation: driven must be (indices in [0, {n}), finite velocities (k, {d}))")
            self.held[idx] = True
            self.v0[idx] = vel
            self.w0[idx] = 0.0
        self.no_rotation = np.zeros(n, bool)
        if fixed_rotation is not None:
            fr = np.broadcast_to(np.asarray(fixed_rotation), (n,)) if np.ndim(fixed_rotation) == 0 else \
                np.asarray(fixed_rotation)
            if fr.dtype != bool or fr.shape != (n,):
                raise ValueError(f"DEMSimulation: fixed_rotation must be True/False or a bool mask of shape ({n},)")
            self.no_rotation = fr.copy()
            self.w0[fr] = 0.0
        self.bonds = bool(bonds)
        if isinstance(bond_tolerance, bool) or not isinstance(bond_tolerance, (int, float)) or \
                not math.isfinite(bond_tolerance) or bond_tolerance < 0:
            raise ValueError(f"DEMSimulation: bond_tolerance must be a finite number >= 0, got {bond_tolerance!r}")
        self.bond_tolerance = float(bond_tolerance)
        if isinstance(steps_per_record, bool) or not isinstance(steps_per_record, (int, np.integer)) or \
                steps_per_record < 1:
            raise ValueError(f"DEMSimulation: steps_per_record must be an integer >= 1, got {steps_per_record!r}")
        self.steps_per_record = int(steps_per_record)
        self.parallel = parallel
        self.mp = material.kernel_form()
        self.inv_m = np.where(self.held, 0.0, 1.0 / self.mass)
        self.inv_i = np.where(self.held | self.no_rotation, 0.0, 1.0 / self.inertia)
        self.seconds = 0.0
        self.grain_volume = float(grain_mass(g.r, material.density, d).sum() / material.density)
        self.lengths0 = self.box.lengths.copy()
        self.volume0 = float(np.prod(self.lengths0))
        self._control = Control()
        self.state = None

    # ------------------------------------------------------------ inputs
    @staticmethod
    def _mass_scaling(value) -> float | None:
        if value is None:
            return None
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) or \
                not math.isfinite(value) or not 0 < value <= 1:
            raise ValueError(f"DEMSimulation: mass_scaling must be in (0, 1] (a fraction of the mean radius) "
                             f"or None, got {value!r}")
        return float(value)

    @staticmethod
    def _vector(name, value, d) -> np.ndarray:
        if value is None:
            return np.zeros(d)
        a = np.asarray(value, dtype=float).reshape(-1)
        if a.shape != (d,) or not np.all(np.isfinite(a)):
            raise ValueError(f"DEMSimulation: {name} must be {d} finite numbers, got {value!r}")
        return a

    @staticmethod
    def _array(name, value, shape) -> np.ndarray:
        if value is None:
            return np.zeros(shape)
        a = np.array(value, dtype=float)
        if a.shape != shape or not np.all(np.isfinite(a)):
            raise ValueError(f"DEMSimulation: {name} must be finite with shape {shape}, got shape {a.shape}")
        return a

    # ------------------------------------------------------------ driver hooks
    def identity(self) -> tuple[dict, dict]:
        """Material, dt, gravity, skin, record length, bonds, box; grains, initial velocities, held mask."""
        params = {"material": self.material.to_dict(), "dt": self.dt, "gravity": self.gravity.tolist(),
                  "skin": self.skin, "steps_per_record": self.steps_per_record, "bonds": self.bonds,
                  "bond_tolerance": self.bond_tolerance, "box": self.box.to_dict()}
        if self.mass_scaling is not None:
            params["mass_scaling"] = self.mass_scaling
        return params, {"x": self.grains.x, "r": self.r, "v0": self.v0, "w0": self.w0, "held": self.held,
                        "no_rotation": self.no_rotation}

    def prepare(self) -> None:
        """Fresh state: the starting grains, their bonds, the pair list and the forces at time 0."""
        d, n = self.dim, self.n
        box = self.box
        wall_pos = np.stack([box.origin, box.upper], axis=1).astype(np.float64)
        if self.bonds:
            a, b, ov = pair_overlaps(self.grains.x, self.r, box, skin=self.bond_tolerance * float(self.r.mean()))
            keep = ov > -self.bond_tolerance * float(self.r.mean())
            bij = np.stack([a[keep], b[keep]], axis=1).astype(np.int64)
        else:
            bij = np.zeros((0, 2), np.int64)
        nb = len(bij)
        bstate = np.zeros((nb, 3), np.int64)
        bstate[:, 0] = 1
        bstate[:, 1] = -1
        self.state = DEMState(
            x=self.grains.x.copy(), v=self.v0.copy(), w=self.w0.copy(), f=np.zeros((n, d)), t=np.zeros((n, 3)),
            lengths=box.lengths.copy(), origin=box.origin.copy(), wall_pos=wall_pos, wall_vel=np.zeros((d, 2)),
            wall_force=np.zeros((d, 2)), wall_stiff=np.zeros((d, 2)), wfs=np.zeros((n, 2 * d, 3)),
            wfn=np.zeros((n, 2 * d)), wov=np.zeros((n, 2 * d)), cell_rate=np.zeros(d),
            pint=np.zeros((0, 3), np.int64), pflt=np.zeros((0, K.NPF)), xref=self.grains.x.copy(), bij=bij,
            bstate=bstate, bfloat=np.zeros((nb, 5)), cap=max(64, (12 if d == 3 else 6) * n))
        self._kernel(0, self._control, None, init=True)

    def step(self, value) -> dict:
        """One record under ``value`` (a :class:`Control`; an integer, as from :class:`~poregas.driver.Steps`,
        means ``Control()``); appends and returns its row."""
        control = value if isinstance(value, Control) else Control()
        n_steps = control.n_steps or self.steps_per_record
        row = self.advance(n_steps, control)
        self.state.rows.append(row)
        return row

    def conclude(self) -> DEMResult:
        """The :class:`DEMResult` of the state."""
        s = self.state
        names = list(s.rows[0]) if s.rows else []
        table = {k: np.array([row[k] for row in s.rows],
                             dtype=np.int64 if k in ("step", "broken_bonds", "n_contacts") else np.float64)
                 for k in names}
        info = {"n_grains": self.n, "dim": self.dim, "steps": int(s.step), "time": float(s.time), "dt": self.dt,
                "dt_critical": self.dt_critical, "seconds": self.seconds,
                "particle_steps_per_second": (self.n * self._stepped / self.seconds) if self.seconds > 0 else None,
                "n_bonds": int(len(s.bij)), "threading_layer": _threading_layer()}
        box = Box(s.lengths.copy(), self.box.periodic, s.origin.copy())
        return DEMResult(table=table, x=s.x.copy(), v=s.v.copy(), w=s.w.copy(), r=self.r.copy(), box=box,
                         contacts=self.contacts(), broken=self.broken_bonds(), info=info)

    def progress_postfix(self, row: dict) -> dict[str, str]:
        """Time, kinetic energy and unbalanced force."""
        return {"t": f"{row['time']:.3g}", "Ek": f"{row['kinetic_energy']:.3g}",
                "unbal": f"{row['unbalanced_force']:.2g}"}

    # ------------------------------------------------------------ stepping
    _stepped = 0

    def advance(self, n_steps: int, control: Control | None = None, external_force=None, *,
                return_row: bool = True) -> dict | None:
        """Run ``n_steps`` time steps under ``control`` with a constant ``external_force (n, d)`` added to the
        grains; returns the row of the new state (not appended to the table; None with ``return_row=False``,
        which skips its O(n + m) measures). Cost: O(n_steps (n + m)).

        Raises
        ------
        DEMInstability
            Non-finite values, or a grain passed into another or a wall by more than its radius (names the
            step; the state is left at that step, not to be continued).
        """
        if self.state is None:
            self.prepare()
        if isinstance(n_steps, bool) or not isinstance(n_steps, (int, np.integer)) or n_steps < 0:
            raise ValueError(f"DEMSimulation.advance: n_steps must be an integer >= 0, got {n_steps!r}")
        control = Control() if control is None else control
        if not isinstance(control, Control):
            raise TypeError(f"DEMSimulation: a schedule value must be a Control, got {type(control).__name__}")
        control.check_box(self.box.periodic)
        ext = None
        if external_force is not None:
            ext = self._array("external_force", external_force, (self.n, self.dim))
        t0 = _time.perf_counter()
        self._kernel(int(n_steps), control, ext, init=False)
        self.seconds += _time.perf_counter() - t0
        self._stepped += int(n_steps)
        return self.row() if return_row else None

    def _kernel(self, n_steps: int, control: Control, ext, *, init: bool) -> None:
        s = self.state
        d = self.dim
        wmode, wtarget, wvel_set, cmode, ctarget, crate_set = control.kernel_form(d)
        # prescribed walls and cell axes take the control's values; servo ones keep their current velocity/rate
        s.wall_vel[:] = np.where(wmode == 1, wvel_set, np.where(wmode == 2, s.wall_vel, 0.0))
        s.cell_rate[:] = np.where(cmode == 1, crate_set, np.where(cmode == 2, s.cell_rate, 0.0))
        rmean = float(self.r.mean())
        vmax = control.max_wall_velocity or 1e-3 * rmean / self.dt
        ratemax = control.max_strain_rate or 1e-4 / self.dt
        sp = np.array([control.gain, vmax, ratemax, control.memory])
        mp = self.mp
        if control.friction is not None or control.wall_friction is not None:
            mp = mp.copy()
            if control.friction is not None:
                mp[K.MU_] = control.friction
            if control.wall_friction is not None:
                mp[K.WMU_] = control.wall_friction
        parallel = self.parallel if self.parallel is not None else numba.get_num_threads() > 1
        self._external = ext  # the force the last step added, part of the net force of row()
        ext = np.zeros((self.n, d)) if ext is None else ext
        status, info, done, s.pint, s.pflt, s.cap = K.run_steps(
            s.x, s.v, s.w, s.f, s.t, self.r, self.mass, self.inv_m, self.inv_i, self.held, ext, self.gravity,
            mp, self.dt, n_steps, s.step, s.time, s.lengths, self.box.periodic.copy(), s.origin, wmode, wtarget,
            s.wall_pos, s.wall_vel, s.wall_force, s.wall_stiff, s.wfs, s.wfn, s.wov, cmode, ctarget, s.cell_rate,
            sp, s.pint, s.pflt, s.xref, self.skin, s.bij, s.bstate, s.bfloat, bool(parallel), bool(init),
            int(s.cap))
        s.step = int(s.step + done)
        s.time = float(s.step * self.dt)
        if status != K.OK:
            at = s.step + 1
            if status == K.OUTSIDE:
                raise DEMInstability(f"DEM blew up at step {at}: grain {info} left the box through a wall")
            what = "non-finite positions or velocities" if status == K.NONFINITE else \
                "a grain passed into another grain or a wall by more than its radius"
            raise DEMInstability(f"DEM blew up at step {at}: {what} (reduce dt or the loading rate)")

    # ------------------------------------------------------------ measures
    def contacts(self) -> Contacts:
        """The current contacts (grain pairs touching or bonded, grain-wall contacts) as plain arrays."""
        s = self.state
        return contacts_of(s.x, self.r, s.pint, s.pflt, s.bstate, s.wfs, s.wfn, s.wov, self.dim)

    def broken_bonds(self) -> BrokenBonds:
        """The bonds broken so far (pair, step, time, point, mode, force)."""
        s = self.state
        return broken_bonds(s.bij, s.bstate, s.bfloat, self.dim)

    @property
    def volume(self) -> float:
        """Current volume (2D: area x unit thickness) of the box: lengths on periodic axes, wall distances else."""
        return float(np.prod(self.state.lengths))

    def stress(self, contacts: Contacts | None = None) -> np.ndarray:
        """Love–Weber stress (d, d) of grain and wall contacts, compression positive."""
        c = self.contacts() if contacts is None else contacts
        forces = np.concatenate([c.forces(), c.wall_forces()])
        branches = np.concatenate([c.branch, (c.wall_point - self.state.x[c.wall_grain])])
        return love_weber_stress(forces, branches, self.volume)

    def net_forces(self, contacts: Contacts | None = None) -> np.ndarray:
        """Net force (n, d) on each grain before local damping: its grain and wall contact forces, gravity and the
        external force of the last step.

        The force the grains are out of balance by (YADE's ``O.forces``, PFC's unbalanced force): local damping
        (``F - alpha |F| sign(v)``, in the state's ``f``) is the integrator's, not a force on the grain. O(n + m).
        """
        c = self.contacts() if contacts is None else contacts
        fc, fw = c.forces(), c.wall_forces()
        net = self.mass[:, None] * self.gravity[None, :]
        for k in range(self.dim):
            net[:, k] += np.bincount(c.j, fc[:, k], self.n) - np.bincount(c.i, fc[:, k], self.n) \
                - np.bincount(c.wall_grain, fw[:, k], self.n)
        if self._external is not None:
            net += self._external
        return net

    def row(self) -> dict:
        """The macroscopic quantities of the current state (see the module docstring). O(n + m)."""
        s, d = self.state, self.dim
        c = self.contacts()
        sig = self.stress(c)
        sig = 0.5 * (sig + sig.T)
        ax = "xyz"
        row = {"step": int(s.step), "time": float(s.time)}
        for a in range(d):
            row[f"stress_{ax[a]}{ax[a]}"] = float(sig[a, a])
        for a in range(d):
            for b in range(a + 1, d):
                row[f"stress_{ax[a]}{ax[b]}"] = float(sig[a, b])
        for a in range(d):
            row[f"strain_{ax[a]}{ax[a]}"] = float((self.lengths0[a] - s.lengths[a]) / self.lengths0[a])
        vol = self.volume
        row["volumetric_strain"] = float((self.volume0 - vol) / self.volume0)
        row["porosity"] = float(1.0 - self.grain_volume / vol)
        count = np.bincount(c.i, minlength=self.n) + np.bincount(c.j, minlength=self.n) + \
            np.bincount(c.wall_grain, minlength=self.n)
        live = count >= d
        row["coordination"] = float(count[live].mean()) if live.any() else 0.0
        row["n_contacts"] = int(c.n + c.wall_grain.size)
        ekt, ekr, el = K.energies(s.v, s.w, self.mass, self.inertia, self.r, s.pint, s.pflt, s.bstate, s.wfs,
                                  s.wov, self.mp)
        row["kinetic_energy"] = float(ekt + ekr)
        row["elastic_energy"] = float(el)
        fn = np.concatenate([np.abs(c.normal_force), np.abs(c.wall_normal_force)])
        free = ~self.held
        f = self.net_forces(c)[free]
        net = np.sqrt(np.einsum("ij,ij->i", f, f)).mean() if free.any() else 0.0
        row["unbalanced_force"] = float(net / fn.mean()) if fn.size and fn.mean() > 0 else 0.0
        row["broken_bonds"] = int(np.count_nonzero(s.bstate[:, 0] == 0)) if len(s.bstate) else 0
        for face in face_names(d):
            k, side = {"x": 0, "y": 1, "z": 2}[face[0]], 0 if face[1] == "-" else 1
            if self.box.periodic[k]:
                continue
            area = float(np.prod(np.delete(s.lengths, k)))
            row[f"wall_stress_{face}"] = float(s.wall_force[k, side] / area)
        for a in range(d):
            row[f"length_{ax[a]}"] = float(s.lengths[a])
        return row


def _threading_layer() -> str | None:
    try:
        return numba.threading_layer()
    except ValueError:  # no parallel kernel has run yet
        return None

