"""The ``couple`` command as a job: a plain config in, a picklable :class:`CoupleJobResult` out.

Inputs: the paper's two packs (``triangular-offset``, Fig. 22-23;
``finney-section``, Fig. 24-25) or any 2-D/3-D packing file with a sub-box.
The ladder defaults to the packing ladder of ``poregas pqs`` (Eq. 3 first, then
steps of 0.1 / R) up to ``kappa_max``; ``stationary`` runs the same model with
C = 0 (equal, bit for bit, to the plain PQS run).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..levelset.geometries import Geometry, packing_subbox
from ..packing.job import _choice, _finite, _int_at_least, _nonneg, _numbers, _path, _positive, option_fields
from ..packing.known import cross_section, finney_pack, triangular_disks
from ..packing.packing import Packing
from .model import CoupledPQS
from .result import CoupledResult

__all__ = ["COUPLE_GEOMETRIES", "CoupleConfig", "CoupleJobResult", "couple_job", "finney_section",
           "triangular_offset"]

#: The built-in inputs of ``--geometry``.
COUPLE_GEOMETRIES = ("triangular-offset", "finney-section")


def triangular_offset(nx: int = 8, ny: int = 7, *, gap: float = 0.18, offset: float = 0.1,
                      dx: float = 0.04) -> Geometry:
    """The Fig. 22 pack: a triangular lattice of unit disks with surface gap ``gap``, one disk offset.

    The disk of the first column of the middle row (``ny // 2``, odd so that it
    sits half a spacing in) is moved by ``offset`` R towards the row above. The grid
    runs in y from the centres of the first to those of the last row (mirror planes
    through a row of centres continue the lattice exactly) and in x over the whole
    lattice plus one gap on each side. Lattice throats are entered at the exact 2-D
    curvature C = 2 R / gap (11.1 for 0.18); ``dx`` is rounded so that the y extent is
    a whole number of cells.
    """
    if ny < 3 or nx < 2:
        raise ValueError(f"triangular_offset: needs nx >= 2 and ny >= 3, got {nx}, {ny}")
    row = ny // 2
    pack = triangular_disks(nx, ny, gap=gap, offset_disk=row, offset=(0.0, offset))
    c = pack.centers
    y0, y1 = float(c[:nx, 1].min()), float(c[-nx:, 1].max())
    dx = (y1 - y0) / max(1, round((y1 - y0) / dx))
    x0, x1 = pack.box.origin[0], pack.box.origin[0] + pack.box.lengths[0]
    x1 = x0 + dx * round((x1 - x0) / dx)
    geo = packing_subbox(pack, [x0, x1, y0, y1], dx=dx)
    geo.name = "triangular-offset"
    a = (2.0 + gap)
    h = a * np.sqrt(3) / 2
    wide = np.hypot(a / 2, h + offset) - 2.0
    geo.params = {"nx": nx, "ny": ny, "gap": gap, "offset": offset, "offset_disk": row * nx, "dx": dx,
                  "c_lattice": 2.0 / gap, "gap_widened": float(wide), "c_widened": float(2.0 / wide),
                  "n_grains": geo.packing.n}
    geo.exact_entry_curvature = 2.0 / gap
    return geo


def finney_section(width: float = 16.0, height: float = 12.0, *, remove: int = 3, dx: float = 0.08) -> Geometry:
    """The Fig. 24 pack: the mid-plane cross-section of the Finney pack, a ``width`` x ``height`` window
    around its centre, with the ``remove`` disks nearest the middle of the inlet face (x-) taken out.

    Its length scale is the sphere radius R = 1 (the disks are smaller: mean radius about 0.79),
    so C = kappa R = kappa as in the paper's Fig. 24-25.
    """
    section = cross_section(finney_pack(), axis=2, position=0.0)
    c = section.centers
    mid = np.median(c, axis=0)
    lo, hi = mid - [width / 2, height / 2], mid + [width / 2, height / 2]
    inside = np.all((c > lo - 1.0) & (c < hi + 1.0), axis=1)
    entrance = np.array([lo[0] + 1.0, mid[1]])
    d = np.linalg.norm(c - entrance, axis=1)
    drop = np.argsort(np.where(inside, d, np.inf), kind="stable")[:remove]
    keep = np.setdiff1d(np.arange(section.n), drop)
    pack = Packing.finite(c[keep], section.radii[keep])
    geo = packing_subbox(pack, [lo[0], hi[0], lo[1], hi[1]], dx=dx)
    geo.name = "finney-section"
    geo.length_scale = 1.0
    geo.params = {"width": width, "height": height, "removed": int(remove), "dx": dx,
                  "n_grains": geo.packing.n, "removed_centres": c[drop].tolist()}
    return geo


@dataclass(frozen=True)
class CoupleConfig:
    """The options of ``poregas couple`` (None: the input's default).

    One of ``geometry`` (:data:`COUPLE_GEOMETRIES`) or ``packing`` (a file, with
    ``sub_box``) is the input. ``c_move`` is C of s = 4 r (1 - r) C f in units of the
    input's length scale R (the mean grain radius; the sphere radius 1 for ``finney-section``); ``stationary`` forces C = 0. Curvatures are 1/length
    (C = kappa R for the unit disks of the built-in packs).
    """

    geometry: str | None = None
    packing: str | None = None
    sub_box: tuple[float, ...] | None = None
    c_move: float = 0.02
    stationary: bool = False
    dx: float | None = None
    nx: int = 8
    ny: int = 7
    gap: float = 0.18
    dkappa: float | None = None
    curvature_start: float | None = None
    kappa_max: float | None = None
    max_steps: int = 400
    snapshot_every: int | None = None
    sw_tol: float = 1e-4
    window: int = 60
    checkpoint_dir: str | None = None
    progress: bool = False

    def __post_init__(self) -> None:
        def flag(name):
            v = getattr(self, name)
            if not isinstance(v, (bool, np.bool_)):
                raise TypeError(f"--{name.replace('_', '-')}: must be true or false, got {v!r}")
            return bool(v)

        checks = {"packing": _path, "checkpoint_dir": _path, "sub_box": lambda n, v: _numbers(n, v, _finite),
                  "dx": _positive, "dkappa": _positive, "curvature_start": _positive, "kappa_max": _positive,
                  "snapshot_every": lambda n, v: _int_at_least(n, v, 1),
                  "geometry": lambda n, v: _choice(n, v, COUPLE_GEOMETRIES)}
        for name, check in checks.items():
            if getattr(self, name) is not None:
                object.__setattr__(self, name, check(name, getattr(self, name)))
        object.__setattr__(self, "c_move", _nonneg("c_move", self.c_move))
        object.__setattr__(self, "gap", _positive("gap", self.gap))
        for name, low in (("nx", 2), ("ny", 3), ("max_steps", 1), ("window", 1)):
            object.__setattr__(self, name, _int_at_least(name, getattr(self, name), low))
        object.__setattr__(self, "sw_tol", _positive("sw_tol", self.sw_tol))
        for name in ("stationary", "progress"):
            object.__setattr__(self, name, flag(name))

    @classmethod
    def from_options(cls, options) -> CoupleConfig:
        """The config from a mapping of option names (strict) or an object's attributes."""
        values = option_fields(cls, options, "couple")
        return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in values.items()})


@dataclass
class CoupleJobResult:
    """A couple job: the config, the input geometry, the :class:`CoupledResult`, the ladder and the run time."""

    config: CoupleConfig
    geometry: Geometry
    result: CoupledResult
    ladder: tuple
    seconds: float

    def summary(self) -> dict:
        """:meth:`CoupledResult.summary` plus the input and the ladder (``summary.json``)."""
        k_start, dk, k_max = self.ladder
        return self.result.summary() | {
            "geometry": self.geometry.name, "params": self.geometry.params, "dx": self.geometry.grid.dx,
            "grid_shape": list(self.geometry.grid.shape), "stationary": self.config.stationary,
            "curvature_start": k_start, "dkappa": dk, "kappa_max": k_max, "seconds": self.seconds,
            "exact_entry_curvature": self.geometry.exact_entry_curvature}


def _input(c: CoupleConfig) -> Geometry:
    if c.geometry == "triangular-offset":
        return triangular_offset(c.nx, c.ny, gap=c.gap, **({} if c.dx is None else {"dx": c.dx}))
    if c.geometry == "finney-section":
        return finney_section(**({} if c.dx is None else {"dx": c.dx}))
    from ..packing.io import read_packing

    try:
        pack = read_packing(c.packing)
    except (OSError, ValueError) as exc:
        raise ValueError(f"--packing: {exc}") from None
    if not c.sub_box:
        b = pack.box
        sub = np.column_stack([b.origin, b.origin + b.lengths]).ravel().tolist()
    else:
        sub = list(c.sub_box)
    geo = packing_subbox(pack, sub, dx=c.dx)
    geo.name = "packing"
    return geo


def plan_couple(config: CoupleConfig | dict) -> tuple[Geometry, CoupledPQS, tuple]:
    """The input geometry, the :class:`CoupledPQS` and the ladder ``(start, dkappa, kappa_max)`` of a config."""
    c = config if isinstance(config, CoupleConfig) else CoupleConfig.from_options(config)
    if bool(c.geometry) == bool(c.packing):
        raise ValueError("give one of --geometry or --packing")
    if c.geometry and c.sub_box:
        raise ValueError(f"--sub-box is used only with --packing, not --geometry {c.geometry}; drop --sub-box")
    geo = _input(c)
    R = geo.length_scale
    k_max = c.kappa_max if c.kappa_max is not None else (14.0 / R if geo.name == "triangular-offset" else 10.0 / R)
    dk = c.dkappa or 0.1 / R
    if c.curvature_start is not None and c.curvature_start > k_max:
        raise ValueError(f"--kappa-max {k_max:g} is below --curvature-start {c.curvature_start:g}: drainage would "
                         "stop after its first step; raise --kappa-max or lower --curvature-start")
    c_move = 0.0 if c.stationary else c.c_move * R
    model = CoupledPQS(geo.packing, geo.grid, c_move=c_move, psi=geo.psi, curvature_start=c.curvature_start,
                       dkappa=dk, kappa_max=k_max, checkpoint_dir=c.checkpoint_dir, progress=c.progress,
                       snapshot_every=c.snapshot_every or 1, sw_tol=c.sw_tol, window=c.window, **geo.pqs_kwargs())
    return geo, model, (c.curvature_start, dk, k_max)


def couple_job(config: CoupleConfig | dict, *, on_fresh_run: Callable[[], None] | None = None) -> CoupleJobResult:
    """One coupled (or ``stationary``) PQS drainage run from a plain config; picklable in and out.

    ``on_fresh_run()``, if given, is called once before stepping when the run
    does not resume a checkpoint of ``config.checkpoint_dir`` (the command
    clears an earlier run's outputs there).
    """
    c = config if isinstance(config, CoupleConfig) else CoupleConfig.from_options(config)
    t0 = time.perf_counter()
    geo, model, ladder = plan_couple(c)
    if on_fresh_run is not None and not model.resumes():
        on_fresh_run()
    res = model.run(max_steps=c.max_steps).result
    res.length_scale = geo.length_scale
    return CoupleJobResult(c, geo, res, ladder, time.perf_counter() - t0)
