"""What the coupled DEM-fluid lab tests share: their common options, sample, fluid, summary and VTK frames.

* :class:`LabConfig`: the base of the lab-test configs (``from_options``,
  ``fluid``; no fields: each config declares its own in its contract's order).
* :func:`check_options`: the one validation of the options the lab-test
  configs share (``dim, n, packing, mean_radius, seed, bulk_modulus,
  viscosity, a0, aperture_multiplier, conductance, kappa, grain_bulk_modulus,
  pressure_update, young, density, friction, damping / local_damping``, the
  true/false flags), each checked where the config has it, plus a test's own
  positive / non-negative / integer options; errors name the CLI option.
* :func:`lab_packing`, :func:`lab_fluid`, :func:`lab_material`: the periodic
  starting pack, the :class:`~poregas.dem.fluid.Fluid` and the
  :class:`~poregas.dem.material.Material` of a config's options.
* :func:`config_record`: the ``config`` entry of a summary.
* :func:`lab_options`: the class decorator that writes the shared options'
  entries (:data:`OPTION_DOCS`, one text each) into a config's docstring.
* :func:`consolidate`: a dry DEM assembly brought to a confining stress by the
  servo boundaries (periodic cell axes and/or the upper wall), run until it is
  at rest (unbalanced force and stress error below a tolerance); the grains
  and box it ends in are the sample of the test.
* :func:`walled_sample`: a periodic pack with rigid walls on one axis
  enclosing it (the lateral axes stay periodic), its lower wall at 0.
* :func:`fluid_summary`: the keys every fluid test writes (``mass_balance_error,
  n_grains, n_domains, steps, seconds, pressure_update``).
* :class:`FluidFrames`: VTK frames of the fluid domains (one point a domain at
  its centroid, with its pressure and pore volume) and of the grains, as
  ``.pvd`` time series (:class:`poregas.io.vtk.VTKSeries`).
"""

from __future__ import annotations

import dataclasses
import re
import textwrap
from pathlib import Path

import numpy as np

from ..packing.box import Box
from ..packing.job import (
    _choice,
    _int_at_least,
    _is_int,
    _nonneg,
    _positive,
    option_fields,
)
from ..packing.packing import Packing
from .control import Control
from .fluid import CONDUCTANCES, Fluid
from .fluid_network import PRESSURE_UPDATES
from .material import Material
from .simulation import DEMSimulation

__all__ = ["FluidFrames", "LabConfig", "ValueSchedule", "check_options", "config_record", "consolidate", "fluid_summary",
           "lab_fluid", "lab_material", "lab_options", "lab_packing", "walled_sample"]

#: Eq. 9's aperture at zero gap, in mean radii, of a test without an ``a0`` option.
DEFAULT_A0 = 0.02
#: Shared options that must be positive / non-negative numbers (where a config has them; None allowed where
#: the config's default is None).
POSITIVE = ("mean_radius", "bulk_modulus", "viscosity", "kappa", "grain_bulk_modulus", "young", "density")
NONNEGATIVE = ("a0", "aperture_multiplier", "friction")
#: Cundall's local damping, in [0, 1), under either name.
DAMPING = ("damping", "local_damping")
#: Shared choices.
CHOICES = {"conductance": CONDUCTANCES, "pressure_update": PRESSURE_UPDATES}
#: Run options left out of a summary's ``config`` entry.
RUN_OPTIONS = ("checkpoint_dir", "progress", "vtk_dir")


#: The numpydoc entry of every option documented once for all the lab-test configs.
OPTION_DOCS = {
    "dim": "dim : {2, 3}",
    "n": "n : int\n    Grains of the generated periodic pack (>= 16 in 2D, 64 in 3D); ignored with ``packing``.",
    "packing": "packing : str, optional\n    A periodic packing file instead (radii in metres).",
    "mean_radius": "mean_radius : float\n    Mean grain radius (m) of the generated pack.",
    "seed": "seed : int\n    Seed of the generated pack.",
    "conductance": 'conductance : {"lubrication", "paper"}\n    Throat law: Poiseuille of the Eq. 9 aperture, or Eq. 6.',
    "kappa": 'kappa : float\n    Eq. 6\'s constant for ``conductance="paper"``.',
    "pressure_update": 'pressure_update : {"implicit", "explicit"}\n    Backward Euler (one sparse solve a step) or '
                       "explicit sub-steps.",
    "vtk_dir": "vtk_dir : str, optional\n    Write VTK frames of the domains and grains there "
               "(:class:`~poregas.dem.fluid_lab.FluidFrames`).",
    "checkpoint_dir": "checkpoint_dir : str, optional\n    Checkpoint there; a rerun of the same options resumes.",
    "progress": "progress : bool\n    Print a progress line.",
}


class LabConfig:
    """Base of the lab-test config dataclasses: what they do alike. It has no fields (a subclass declares all
    of its own, in order) and names its command in ``_command`` (e.g. ``"dem uniaxial"``)."""

    _command = "dem"

    @classmethod
    def from_options(cls, options):
        """A configuration from a mapping of option names (strict; ``-`` or ``_``) or an object's attributes."""
        return cls(**option_fields(cls, options, cls._command))

    def fluid(self, mean_radius: float) -> Fluid:
        """The :class:`Fluid` of these options for grains of this mean radius (:func:`lab_fluid`)."""
        return lab_fluid(self, mean_radius)


def lab_options(cls):
    """Class decorator: insert the :data:`OPTION_DOCS` entries of ``cls``'s fields at the head of its
    docstring's ``Attributes`` section (the class documents its own options there). Returns ``cls``."""
    doc = cls.__doc__ or ""
    head = "Attributes\n    ----------\n"
    if head not in doc:
        raise ValueError(f"lab_options: {cls.__name__}'s docstring has no Attributes section")
    names = [f.name for f in dataclasses.fields(cls) if f.name in OPTION_DOCS]
    if any(re.search(rf"^    {n}\b.* :", doc, re.MULTILINE) for n in names):
        raise ValueError(f"lab_options: {cls.__name__} documents a shared option itself")
    shared = textwrap.indent("\n".join(OPTION_DOCS[n] for n in names), "    ") + "\n"
    cls.__doc__ = doc.replace(head, head + shared, 1)
    return cls


def _set(config, name: str, value) -> None:
    object.__setattr__(config, name, value)


def check_options(config, *, positive: tuple[str, ...] = (), nonneg: tuple[str, ...] = (),
                  at_least: dict[str, int] | None = None) -> None:
    """Validate (and normalise in place) a frozen lab-test config's options, naming the CLI option.

    The shared options (module lists above) are checked where ``config`` has them; ``positive``, ``nonneg``
    and ``at_least`` (name -> least integer, checked in order) add the test's own. Raises ValueError or
    TypeError with the one-line message of the option. O(options).
    """
    fields = {f.name: f for f in dataclasses.fields(config)}

    def optional(name: str) -> bool:
        return fields[name].default is None and getattr(config, name) is None

    if not _is_int(config.dim) or config.dim not in (2, 3):
        raise ValueError(f"--dim: must be 2 or 3, got {config.dim!r}")
    _set(config, "n", _int_at_least("n", config.n, 16 if config.dim == 2 else 64))
    _set(config, "seed", _int_at_least("seed", config.seed, 0, " (seeds are non-negative integers)"))
    for name in POSITIVE + tuple(positive):
        if name in fields and not optional(name):
            _set(config, name, _positive(name, getattr(config, name)))
    for name in NONNEGATIVE + tuple(nonneg):
        if name in fields and name not in positive and not optional(name):
            _set(config, name, _nonneg(name, getattr(config, name)))
    if "aperture_multiplier" in fields and config.a0 == 0 and config.aperture_multiplier == 0:
        raise ValueError("--a0, --aperture-multiplier: both 0 close every throat; give --a0 > 0")
    for name in DAMPING:
        if name in fields:
            value = _nonneg(name, getattr(config, name))
            if value >= 1:
                raise ValueError(f"--{name.replace('_', '-')}: must be in [0, 1), got {value}")
            _set(config, name, value)
    for name, low in (at_least or {}).items():
        _set(config, name, _int_at_least(name, getattr(config, name), low))
    for name, choices in CHOICES.items():
        if name in fields:
            _choice(name, getattr(config, name), choices)
    if config.packing is not None and (not isinstance(config.packing, str) or not config.packing):
        raise TypeError(f"--packing: must be a file name, got {config.packing!r}")
    for name, f in fields.items():
        if f.type in (bool, "bool") and not isinstance(getattr(config, name), bool):
            raise TypeError(f"--{name.replace('_', '-')}: must be true or false, got {getattr(config, name)!r}")


def lab_packing(config, test: str) -> Packing:
    """The test's periodic starting pack (:func:`~poregas.dem.triaxial.sample_packing`); ValueError naming
    ``--packing`` for a pack without a periodic box. Cost: the pack's generation or reading."""
    from .triaxial import sample_packing

    pack = sample_packing(config)
    if not pack.box.periodic.all():
        raise ValueError(f"--packing: the {test} test needs a periodic packing (a '# box:' line)")
    return pack


def lab_fluid(config, mean_radius: float, **overrides) -> Fluid:
    """The :class:`Fluid` of a config's fluid options for grains of ``mean_radius`` (``a0`` in mean radii).

    Options the config does not have take the lab default (``a0`` :data:`DEFAULT_A0`, ``conductance``
    "lubrication") or Fluid's; ``overrides`` replace options, None meaning Fluid's default. O(1).
    """
    names = {"bulk_modulus": "bulk_modulus", "viscosity": "viscosity", "kappa": "kappa",
             "aperture_multiplier": "f", "conductance": "conductance", "grain_bulk_modulus": "grain_bulk_modulus"}
    opts = {"conductance": "lubrication", "a0": DEFAULT_A0}
    opts.update({k: getattr(config, k) for k in names if hasattr(config, k)})
    if hasattr(config, "a0"):
        opts["a0"] = config.a0
    opts.update(overrides)
    kw = {names.get(k, k): v for k, v in opts.items() if v is not None}
    kw["a0"] = kw["a0"] * mean_radius
    return Fluid(**kw)


def lab_material(config, **extra) -> Material:
    """The grains' :class:`Material` of a config's ``density, young`` and (where it has them) ``friction`` and
    ``damping`` / ``local_damping``; ``extra`` Material keywords (e.g. ``bond_tensile``). O(1)."""
    kw = {"density": config.density, "young": config.young}
    if hasattr(config, "friction"):
        kw["friction"] = config.friction
    for name in DAMPING:
        if hasattr(config, name):
            kw["local_damping"] = getattr(config, name)
    return Material(**kw, **extra)


def config_record(config) -> dict:
    """A summary's ``config`` entry: the config's fields without the run options (:data:`RUN_OPTIONS`)."""
    return {k: v for k, v in dataclasses.asdict(config).items() if k not in RUN_OPTIONS}


def walled_sample(pack: Packing, axis: int) -> Packing:
    """The grains of a periodic ``pack`` between rigid walls on ``axis`` just enclosing them (lower wall at 0).

    The lateral axes stay periodic. A periodic pack loses its neighbours across the walled faces, so
    the layers at the walls are looser until consolidation closes them. O(n).
    """
    x = pack.centers.copy()
    r = pack.radii.copy()
    lo = float((x[:, axis] - r).min())
    hi = float((x[:, axis] + r).max())
    x[:, axis] -= lo
    lengths = pack.box.lengths.copy()
    lengths[axis] = hi - lo
    periodic = np.ones(pack.dim, bool)
    periodic[axis] = False
    return Packing(x, r, Box(lengths, periodic=periodic))


def consolidate(sim: DEMSimulation, control: Control, targets: dict[str, float], *, tolerance: float = 0.005,
                force_tolerance: float = 1e-4, strain_tolerance: float = 1e-6, max_records: int = 400) -> dict:
    """Run ``sim`` under ``control`` until at rest at ``targets`` (row column -> stress, Pa); returns the last row.

    At rest: every target column within ``tolerance`` of its value and the unbalanced force (mean net force
    over mean contact force) below ``force_tolerance`` and every box length changed by less than
    ``strain_tolerance`` of itself over the record, on two records in a row (the force and stress criteria
    alone stop a frictional pack while it still creeps: 30 % of a load step's settlement was missing at
    200 disks). Raises ValueError after ``max_records`` records (naming the worst column). Cost: the DEM's,
    ``control.n_steps`` a record.
    """
    calm = 0
    row = None
    if sim.state is None:
        sim.prepare()
    before = sim.state.lengths.copy()
    for _ in range(max_records):
        row = sim.step(control)
        err = max((abs(row[k] / v - 1.0) for k, v in targets.items()), default=0.0)
        now = sim.state.lengths.copy()
        creep = float(np.max(np.abs(now - before) / now))
        before = now
        calm = calm + 1 if err < tolerance and row["unbalanced_force"] < force_tolerance and \
            creep < strain_tolerance else 0
        if calm >= 2:
            return row
    worst = max(targets, key=lambda k: abs(row[k] / targets[k] - 1.0))
    raise ValueError(f"consolidation did not come to rest in {max_records} records: {worst} = {row[worst]:.4g} "
                     f"(target {targets[worst]:.4g}), unbalanced force {row['unbalanced_force']:.3g}")


def fluid_summary(info: dict, n_grains: int, steps: int, seconds: float, pressure_update: str) -> dict:
    """The summary keys every fluid test writes, from a :class:`~poregas.dem.fluid_dem.FluidDEMResult`'s info."""
    return {"mass_balance_error": float(info["mass_balance_error"]), "n_grains": int(n_grains),
            "n_domains": int(info["n_domains"]), "steps": int(steps), "seconds": float(seconds),
            "pressure_update": pressure_update}


class FluidFrames:
    """VTK time series of a coupled run: ``<prefix>domains.pvd`` (every domain a triangle/tetrahedron cell, its
    vertices at the grain centres in its own frame, with cell data ``pressure`` and ``pore_volume``) and
    ``<prefix>grains.pvd`` (points at the grain centres: ``radius``, ``fluid_force``).

    ``add(model)`` writes one frame of a :class:`~poregas.dem.fluid_dem.FluidDEM` at its current state (the
    ``.pvd`` files are rewritten with every frame). Cost per frame O(T + N) and two files.
    """

    def __init__(self, folder: str | Path, prefix: str = "") -> None:
        from ..io.vtk_series import VTKSeries

        self.folder = Path(folder)
        self.domains = VTKSeries(self.folder, f"{prefix}domains", kind="vtu")
        self.grains = VTKSeries(self.folder, f"{prefix}grains")

    def add(self, model) -> None:
        """One frame of ``model`` (a FluidDEM) at its time."""
        st, ds = model.state, model.dem.state
        geo = model._geometry(model._mesh, ds.x, ds.lengths, st.pressure)
        t = float(ds.time)
        k = geo.pos.shape[1]
        pts = geo.pos.reshape(-1, model.dim)
        kind = "triangle" if model.dim == 2 else "tetra"
        cells = {kind: np.arange(len(pts), dtype=np.int64).reshape(-1, k)}
        self.domains.write(t, _points3(pts), cells=cells,
                           cell_data={"pressure": np.asarray(st.pressure, float), "pore_volume": geo.pore_volume})
        force = np.zeros((model.dem.n, 3))
        force[:, :model.dim] = st.force
        self.grains.write(t, _points3(ds.x), radius=np.asarray(model.dem.r, float),
                          point_data={"fluid_force": force})


class ValueSchedule:
    """A driver schedule of given values, one a step (a lab test's stages, replayed as they are on resume)."""

    def __init__(self, values) -> None:
        self.values = tuple(values)

    def next(self, model, done: int):
        """The value of step ``done``, None after the last."""
        return self.values[done] if done < len(self.values) else None

    def total(self) -> int:
        """The number of values."""
        return len(self.values)


def _points3(x: np.ndarray) -> np.ndarray:
    out = np.zeros((len(x), 3))
    out[:, :x.shape[1]] = x
    return out
