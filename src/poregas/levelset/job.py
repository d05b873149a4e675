"""The ``pqs`` command as a job: a plain config in, a picklable result out (for the CLI and for sweeps).

``pqs_job(config)`` builds the input (a built-in geometry, a packing or a
segmented image), resolves the curvature ladder (the per-input default of
:func:`~poregas.levelset.policy.default_ladder`, overridden by the config),
runs :class:`~poregas.levelset.PQSSimulation` and returns a
:class:`PQSJobResult`. The config's field names are the CLI's option names
(``--kappa-max`` is ``kappa_max``), and errors name the options the same way.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..packing.job import (_choice, _finite, _int_at_least, _nonneg, _numbers, _path, _positive, option,
                           option_fields)
from .geometries import Geometry
from .morphological import MorphologicalDrainage
from .policy import MSP_TOUCHING, default_ladder, default_snapshot_every
from .pqs import PQSSimulation, min_cells_along_flow
from .result import PQSResult
from .warmstart import WarmStart, warm_start, warm_start_point

__all__ = ["GEOMETRIES", "METHODS", "OPTION_USERS", "RUN_OPTIONS", "PQSConfig", "PQSJobResult", "PQSPlan", "WarmStart",
           "check_option_users", "pqs_job", "plan_pqs", "run_plan", "warm_start", "warm_start_point"]

#: The built-in geometries of ``--geometry`` (the command offers exactly these).
GEOMETRIES = ("gap2d", "slit2d", "tube3d", "throat3", "fracture2d", "finney75")

#: Input options and the inputs that use them (a geometry name, ``--packing``, ``--image`` or
#: ``--throats``); any other input would ignore them, so they are refused there.
OPTION_USERS = {
    "gap": ("gap2d", "throat3"), "radius": ("gap2d", "slit2d", "tube3d", "throat3", "fracture2d"),
    "width": ("slit2d",), "gaps": ("fracture2d",), "sub_box": ("--packing", "--throats"), "shape": ("--image",),
    "dtype": ("--image",), "grain_value": ("--image",), "length_scale": ("--image",), "sample": ("--throats",),
    "seed": ("--throats",),
}

#: Options of a PQS run (ladder, faces, snapshots) that ``--throats`` does not use (its ladders are per throat).
RUN_OPTIONS = ("dkappa", "curvature_start", "kappa_max", "kappa_min", "inlet", "outlet", "open_faces",
               "snapshot_every", "warm_start", "warm_fraction", "max_stride")


def check_option_users(options: Mapping[str, Any]) -> None:
    """Refuse input options that the chosen input ignores (:data:`OPTION_USERS`), in one line.

    Parameters
    ----------
    options : mapping
        Option names (fields) to values, None for an option not given; the
        input is the first of ``geometry`` (its name), ``packing``, ``image``,
        ``throats`` that is set. Without any input nothing is checked.

    Raises
    ------
    ValueError
        ``--gap is not used by --geometry tube3d (only by gap2d, throat3); drop --gap``;
        a ladder, face or snapshot option (:data:`RUN_OPTIONS`) with ``--throats``;
        ``--dtype`` without ``--shape`` for an image.
    """
    geometry = options.get("geometry")
    src = geometry or next((f"--{k}" for k in ("packing", "image", "throats") if options.get(k)), None)
    if src is None:
        return
    for name, users in OPTION_USERS.items():
        if options.get(name) is not None and src not in users:
            flag = "--" + name.replace("_", "-")
            raise ValueError(f"{flag} is not used by {'--geometry ' * bool(geometry)}{src} "
                             f"(only by {', '.join(users)}); drop {flag}")
    if src == "--throats":
        if options.get("method") not in (None, "pqs"):
            raise ValueError(f"--method {options['method']} is not used by --throats (each throat's entry is a PQS "
                             "run); drop --method")
        for name in RUN_OPTIONS:
            if options.get(name):
                flag = "--" + name.replace("_", "-")
                raise ValueError(f"{flag} is not used by --throats (each throat's ladder is its own; only by a PQS "
                                 f"run of --geometry, --packing or --image); drop {flag}")
    if src == "--image" and options.get("dtype") is not None and not options.get("shape"):
        raise ValueError("--dtype is used only with --shape (raw --image files); drop --dtype")


@dataclass(frozen=True)
class PQSConfig:
    """The options of one PQS run, named as the ``poregas pqs`` options (None: the input's default).

    Exactly one of ``geometry`` (a name of :data:`GEOMETRIES`), ``packing`` (a
    packing file) or ``image`` (a segmented image file) is the input.
    ``checkpoint_dir`` resumes and checkpoints the run; ``progress`` shows a bar.
    ``method`` is ``"pqs"`` (the level-set PQS) or ``"morphological"`` (inscribed
    spheres, :mod:`~poregas.levelset.morphological`: drainage only, seconds for a
    whole curve, not checkpointed); ``warm_start`` runs the morphological pass
    first and starts PQS from its invaded region below its entry
    (:func:`warm_start_point`; ``warm_fraction`` the fraction of the
    morphological entry to start below, default 1 in 2-D and 1/2 in 3-D).

    Raises
    ------
    TypeError, ValueError
        On construction, for a value the command refuses (a type or range),
        in one line naming the option (``--dx: must be a positive number, got
        -1``); combinations and files are checked by :func:`plan_pqs`.
    """

    geometry: str | None = None
    packing: str | None = None
    image: str | None = None
    gap: float | None = None
    radius: float | None = None
    width: float | None = None
    gaps: tuple[float, ...] | None = None
    sub_box: tuple[float, ...] | None = None
    shape: tuple[int, ...] | None = None
    dtype: str | None = None
    grain_value: float | None = None
    length_scale: float | None = None
    dx: float | None = None
    cycle: str = "drainage"
    dkappa: float | None = None
    curvature_start: float | None = None
    kappa_max: float | None = None
    kappa_min: float | None = None
    max_steps: int = 400
    inlet: str | None = None
    outlet: str | None = None
    open_faces: bool = False
    sw_tol: float = 1e-4
    window: int = 60
    creep_tol: float | None = None
    max_stride: int | None = None
    stages: int | None = None
    snapshot_every: int | None = None
    method: str = "pqs"
    warm_start: bool = False
    warm_fraction: float | None = None
    checkpoint_dir: str | None = None
    progress: bool = False

    def __post_init__(self) -> None:
        for name, value in _checked_fields(self).items():
            object.__setattr__(self, name, value)

    @classmethod
    def from_options(cls, options) -> PQSConfig:
        """The config from a mapping of option names (strict: an unknown name is refused) or an object's attributes."""
        values = option_fields(cls, options, "pqs")
        return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in values.items()})


#: ``--cycle`` of a PQS run.
CYCLES = ("drainage", "imbibition", "both")

#: ``--method``: the level-set PQS or morphological (inscribed-sphere) drainage.
METHODS = ("pqs", "morphological")


def _flag(name: str, value: Any) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{option(name)}: must be true or false, got {type(value).__name__} {value!r}")
    return bool(value)


def _checked_fields(c: PQSConfig) -> dict[str, Any]:
    """Each field of ``c`` checked on its own (type and range, messages naming the option) and normalised.

    Combinations (one input, options the input ignores, a ladder that ends
    before it starts) and the files are checked by :func:`plan_pqs`.
    """
    from ..packing.box import FACES
    from .images import RAW_DTYPES

    def geometry(name, v):
        if v not in GEOMETRIES or not isinstance(v, str):
            raise ValueError(f"--geometry {v!r}: not a built-in geometry; use one of {', '.join(GEOMETRIES)}")
        return v

    def raw_dtype(name, v):
        if v not in RAW_DTYPES or not isinstance(v, str):
            raise ValueError(f"--dtype {v}: not a raw image type; use one of {', '.join(RAW_DTYPES)}")
        return v

    def face(name, v):
        return _choice(name, v, tuple(FACES))

    def numbers(check):
        return lambda name, v: _numbers(name, v, check)

    def ints(low):
        return lambda name, v: tuple(_int_at_least(name, x, low) for x in _numbers(name, v, lambda n, x: x))

    checks = {
        "geometry": geometry,
        "packing": _path, "image": _path, "checkpoint_dir": _path,
        "gap": _nonneg, "radius": _positive, "width": _positive, "gaps": numbers(_positive),
        "sub_box": numbers(_finite), "shape": ints(1), "dtype": raw_dtype,
        "grain_value": _finite, "length_scale": _positive, "dx": _positive, "dkappa": _positive,
        "curvature_start": _positive, "kappa_max": _positive, "kappa_min": _nonneg,
        "inlet": face, "outlet": face, "snapshot_every": lambda n, v: _int_at_least(n, v, 1),
        "creep_tol": _positive, "max_stride": lambda n, v: _int_at_least(n, v, 1),
        "stages": lambda n, v: _int_at_least(n, v, 1),
    }
    out = {name: None if getattr(c, name) is None else check(name, getattr(c, name)) for name, check in checks.items()}
    out |= {
        "cycle": _choice("cycle", c.cycle, CYCLES), "max_steps": _int_at_least("max_steps", c.max_steps, 1),
        "open_faces": _flag("open_faces", c.open_faces), "progress": _flag("progress", c.progress),
        "sw_tol": _positive("sw_tol", c.sw_tol), "window": _int_at_least("window", c.window, 1),
        "method": _choice("method", c.method, METHODS), "warm_start": _flag("warm_start", c.warm_start),
        "warm_fraction": None if c.warm_fraction is None else _fraction("warm_fraction", c.warm_fraction),
    }
    return out


def _fraction(name: str, value: Any) -> float:
    v = _positive(name, value)
    if v > 1:
        raise ValueError(f"{option(name)}: must be in (0, 1], got {v:g}")
    return v


@dataclass
class PQSPlan:
    """A resolved run: the geometry, the ladder, the faces and the snapshot choice (cheap to build, no stepping).

    With ``config.warm_start`` the morphological pass runs when the simulation is
    first built (:attr:`warm`, seconds on a 100^3 grid).
    """

    config: PQSConfig
    geometry: Geometry
    ladder: tuple[float | None, float, float | None, float]
    bounds: dict
    snapshot_every: int
    warnings: list[str] = field(default_factory=list)
    warm: WarmStart | None = None

    def simulation(self, *, cold: bool = False) -> PQSSimulation | MorphologicalDrainage:
        """The simulation of the plan (checks its arguments; allocates nothing grid-sized but psi).

        ``config.method == "morphological"``: a :class:`MorphologicalDrainage`
        (not checkpointed). With ``config.warm_start`` (and not ``cold``), the PQS
        run starts at the warm start's curvature from its region (:func:`warm_start`;
        its checkpoint is that of the warm run); ``cold`` gives the cold run, checkpointed in
        ``checkpoint_dir/cold``. The step cap, ``config.max_steps``, is given to its
        ``run`` by :func:`run_plan`.
        """
        c, geo = self.config, self.geometry
        k_start, dk, k_max, k_min = self.ladder
        if c.method == "morphological":
            faces = {k: self.bounds[k] for k in ("inlet", "outlet", "open_faces") if k in self.bounds}
            return MorphologicalDrainage(geo.psi, geo.grid, curvature_start=k_start, dkappa=dk, kappa_max=k_max,
                                         snapshot_every=self.snapshot_every, progress=c.progress, **faces)
        seed, ckpt = None, c.checkpoint_dir
        if c.warm_start and not cold:
            if self.warm is None:
                self.warm = warm_start(self)
            if self.warm.start is not None:
                k_start, seed = self.warm.start, self.warm.seed
        elif c.warm_start and ckpt is not None:
            ckpt = str(Path(ckpt) / "cold")
        return PQSSimulation(geo.psi, geo.grid, cycle=c.cycle, curvature_start=k_start, dkappa=dk, kappa_max=k_max,
                             kappa_min=k_min, checkpoint_dir=ckpt, nw_seed_mask=seed,
                             progress=c.progress, snapshot_every=self.snapshot_every, sw_tol=c.sw_tol,
                             window=c.window, **self.numerics, **self.bounds)

    @property
    def numerics(self) -> dict:
        """The steady test's creep tolerance, the ladder's stride and the RKL2 stages, where the config sets them."""
        c = self.config
        return {k: v for k, v in (("creep_tol", c.creep_tol), ("max_stride", c.max_stride), ("stages", c.stages))
                if v is not None}


@dataclass
class PQSJobResult:
    """What a PQS job returns: its plan, the :class:`PQSResult`, the curvature step and the stepping time."""

    plan: PQSPlan
    result: PQSResult
    dkappa: float
    seconds: float

    @property
    def geometry(self) -> Geometry:
        """The input geometry."""
        return self.plan.geometry

    def summary(self) -> dict:
        """The run's scalars (``summary.json`` of the command, without its file lists)."""
        res, geo, c = self.result, self.plan.geometry, self.plan.config
        k_start, _, k_max, k_min = self.plan.ladder
        R = geo.length_scale
        exact = geo.exact_entry_curvature
        ev = [str(e) for e in res.curve["event"]]
        entered = bool(np.isfinite(res.entry_curvature))
        out = {
            "entry_curvature": res.entry_curvature, "entry_c": res.entry_curvature * R, "dx": geo.grid.dx,
            "length_scale": R, "geometry": geo.name, "params": geo.params, "grid_shape": list(geo.grid.shape),
            "porosity_grid": geo.porosity, "cycle": c.cycle,
            "inlet": self.plan.bounds.get("inlet"), "outlet": self.plan.bounds.get("outlet"),
            "open_faces": bool(self.plan.bounds.get("open_faces", False)),
            "dkappa": self.dkappa, "curvature_start": k_start, "kappa_max": k_max, "kappa_min": k_min,
            "n_steps": res.n_steps,
            "sw_final": float(res.curve["sw"][-1]) if res.n_steps else None,
            "sw_min": float(np.min(res.curve["sw"])) if res.n_steps else None,
            "haines_jumps": sum("haines" in e for e in ev),
            "melrose_events": sum("melrose" in e for e in ev),
            "snap_off_events": sum("snap-off" in e for e in ev),
            "unconverged_steps": sum("unconverged" in e for e in ev),
            "exact_entry_curvature": exact,
            "entry_relative_error": (res.entry_curvature / exact - 1.0) if exact and entered else None,
            "method": c.method, "warm_start": c.warm_start,
        }
        if self.plan.warm is not None:
            out |= self.plan.warm.summary()
        if geo.name == "throat3":
            out |= {"c_eq1": geo.params["c_eq1"], "c_inscribed": geo.params["c_inscribed"],
                    "c_msp": MSP_TOUCHING if geo.params["gap"] == 0 else None}
        return out


def _geometry(c: PQSConfig) -> Geometry:
    from . import geometries as G

    kw = {} if c.dx is None else {"dx": c.dx}
    name = c.geometry
    radius = 1.0 if c.radius is None else c.radius
    if name == "gap2d":
        return G.gap2d(0.5 if c.gap is None else c.gap, radius, **kw)
    if name == "slit2d":
        return G.slit2d(0.5 if c.width is None else c.width, radius, **kw)
    if name == "tube3d":
        return G.tube3d(radius, **kw)
    if name == "throat3":
        return G.throat3(0.0 if c.gap is None else c.gap, radius, **kw)
    if name == "fracture2d":
        return G.fracture2d(tuple(c.gaps) if c.gaps else (0.6, 0.45, 0.3), radius, **kw)
    if name == "finney75":
        return G.finney75(**kw) if kw else G.finney75()
    raise ValueError(f"--geometry {name!r}: not a built-in geometry; use one of {', '.join(GEOMETRIES)}")


def _from_packing(c: PQSConfig) -> tuple[Geometry, float]:
    from ..packing.io import read_packing
    from .geometries import packing_geometry, packing_subbox
    from .grid import Grid

    try:
        pack = read_packing(c.packing)
    except (OSError, ValueError) as exc:
        raise ValueError(f"--packing: {exc}") from None
    if c.sub_box:
        geo = packing_subbox(pack, list(c.sub_box), dx=c.dx)
    else:
        dx = c.dx or pack.mean_radius / 12.5
        geo = packing_geometry(pack, Grid.covering(pack.box, dx), name="packing", params={"dx": dx})
    return geo, pack.mean_radius


def _from_image(c: PQSConfig, warn) -> Geometry:
    from .geometries import image_geometry
    from .images import pore_face_warning, read_binary_image

    try:
        mask = read_binary_image(c.image, shape=None if c.shape is None else list(c.shape), dtype=c.dtype,
                                 grain_value=c.grain_value)
    except ValueError as exc:
        raise ValueError(f"--image: {exc}") from None
    need = min_cells_along_flow()
    inlet = c.inlet or "x-"
    ax = "xyz".index(inlet[0]) if inlet[0] in "xyz" else 0
    if ax < mask.ndim and mask.shape[ax] < need:
        raise ValueError(f"--image {c.image}: {mask.shape[ax]} voxels along {inlet[0]} (shape "
                         f"{list(mask.shape)}); PQS needs at least {need} from inlet to outlet (reservoir "
                         "layers, the interface 3 voxels in, the breakthrough layer 3 voxels before the outlet)")
    geo = image_geometry(mask, dx=c.dx or 1.0, length_scale=c.length_scale)
    outlet = None if c.open_faces else (c.outlet or geo.outlet)
    warning = pore_face_warning(mask, inlet, outlet)
    if warning:
        warn(f"--image {c.image}: {warning}")
    return geo


def _check_ladder(c: PQSConfig, k_start, k_max, k_min) -> None:
    """Refuse --kappa-max below the first curvature and --kappa-min above it (one line naming both options)."""
    def named(opt, value):
        given = getattr(c, opt.lstrip("-").replace("-", "_")) is not None
        return f"{opt} {value:g}" + ("" if given else " (the default here)")

    if c.cycle == "imbibition" and k_start is None and k_max is None:
        raise ValueError("--cycle imbibition needs --curvature-start or --kappa-max")
    if c.cycle != "imbibition" and k_start is not None and k_max is not None and k_max < k_start:
        raise ValueError(f"{named('--kappa-max', k_max)} is below {named('--curvature-start', k_start)}: "
                         "drainage would stop after its first step; raise --kappa-max or lower --curvature-start")
    top = k_max if c.cycle != "imbibition" or k_start is None else k_start
    if c.cycle != "drainage" and top is not None and k_min is not None and k_min >= top:
        opt = "--kappa-max" if top is k_max else "--curvature-start"
        raise ValueError(f"{named('--kappa-min', k_min)} is not below {named(opt, top)}: imbibition "
                         f"would have no step; lower --kappa-min")


def _check_method(c: PQSConfig) -> None:
    """Refuse what the chosen method cannot do: morphological imbibition, a warm start of it, a lone --warm-fraction."""
    if c.method == "morphological" and c.cycle != "drainage":
        raise ValueError(f"--method morphological does drainage only, not --cycle {c.cycle}; use --cycle drainage "
                         "or --method pqs")
    if c.warm_start and c.method != "pqs":
        raise ValueError("--warm-start starts a PQS run from the morphological pass; it needs --method pqs")
    if c.warm_start and c.cycle == "imbibition":
        raise ValueError("--warm-start starts a drainage; it is not used by --cycle imbibition")
    if c.warm_fraction is not None and not c.warm_start:
        raise ValueError("--warm-fraction is used only with --warm-start")


def plan_pqs(config: PQSConfig | dict, *, on_warning=None) -> PQSPlan:
    """Build the input and resolve the run: geometry, curvature ladder, faces, snapshot interval.

    Warnings about the input (e.g. an image whose inlet and outlet faces hold no
    pore) are kept in ``PQSPlan.warnings`` and, as soon as found, passed to
    ``on_warning(text)`` if given (so they are seen even when a later check refuses the run).

    Raises
    ------
    ValueError
        With a one-line message naming the option (``--image``, ``--kappa-max``, ...).
    poregas.levelset.memory.GridTooLarge
        If the grid would not fit in memory.
    """
    c = config if isinstance(config, PQSConfig) else PQSConfig.from_options(config)
    sources = [k for k in ("geometry", "packing", "image") if getattr(c, k)]
    if len(sources) != 1:
        raise ValueError("give one of --geometry, --packing or --image")
    check_option_users(c.__dict__)
    warnings: list[str] = []

    def warn(text: str) -> None:
        warnings.append(text)
        if on_warning is not None:
            on_warning(text)

    if c.geometry:
        geo = _geometry(c)
        ladder = default_ladder(geo)
    elif c.packing:
        geo, mean_radius = _from_packing(c)
        ladder = default_ladder(geo, mean_radius=mean_radius)
    else:
        geo = _from_image(c, warn)
        ladder = default_ladder(geo)
    k_start, dk, k_max, k_min = ladder
    k_start = c.curvature_start if c.curvature_start is not None else k_start
    dk = c.dkappa or dk
    k_max = c.kappa_max if c.kappa_max is not None else k_max
    k_min = c.kappa_min if c.kappa_min is not None else k_min
    bounds = geo.pqs_kwargs()
    if c.inlet:
        bounds["inlet"] = c.inlet
    if c.outlet:
        bounds["outlet"] = c.outlet
    if c.open_faces:
        bounds.update(outlet=None, open_faces=True)
    _check_ladder(c, k_start, k_max, k_min)
    _check_method(c)
    snap = c.snapshot_every or default_snapshot_every(geo)
    return PQSPlan(c, geo, (k_start, dk, k_max, k_min), bounds, snap, warnings)


def run_plan(plan: PQSPlan, simulation: PQSSimulation | MorphologicalDrainage | None = None) -> PQSJobResult:
    """Run a plan (or its already built ``simulation``); ``seconds`` counts construction and stepping.

    A warm-started run whose first step already broke through (the PQS entry lies
    below the warm start) is repeated cold, and ``plan.warm.fallback`` says so.
    """
    t0 = time.perf_counter()
    sim = plan.simulation() if simulation is None else simulation
    res = sim.run(max_steps=plan.config.max_steps).result
    warm = plan.warm
    if (plan.config.method == "pqs" and warm is not None and warm.start is not None and res.n_steps
            and "breakthrough" in str(res.curve["event"][0])):
        warm.fallback = True
        sim = plan.simulation(cold=True)
        res = sim.run(max_steps=plan.config.max_steps).result
    return PQSJobResult(plan, res, sim.dkappa, time.perf_counter() - t0)


def pqs_job(config: PQSConfig | dict) -> PQSJobResult:
    """One PQS run from a plain config: :func:`plan_pqs` then :func:`run_plan`; picklable in and out.
    """
    return run_plan(plan_pqs(config))

