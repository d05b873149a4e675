"""``poregas pack`` as a job: a validated configuration in, a packing and its statistics out.

:class:`PackConfig` holds the command's options under the command line's own
names (``n``, ``dim``, ``distribution``, ``mean_radius``, ``std``,
``sorting``, ``radii``, ``fractions``, ``table``, ``basis``, ``porosity``,
``seed``, ``aspect``) and refuses, on construction, everything the command refuses, with
the command's one-line messages (they name the command-line option, e.g.
``--std does not apply to --distribution mono``). :func:`pack_job` is a plain
module-level function of that configuration, so
``functools.partial(pack_job, config)`` pickles and runs in another process
(a Dask worker of a sweep) with the same result as in this one; it writes no
file and prints nothing. The command line's ``write`` turns the
:class:`PackJobResult` into the command's files.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from numbers import Integral, Real
from typing import Any

import numpy as np

from .checks import METHODS
from .generate import JammingLimitError, check_memory, generate_packing
from .packing import Packing

#: The distributions the command knows (``--distribution``).
DISTRIBUTIONS = ("mono", "normal", "lognormal", "mixture", "table")
#: ``--basis`` of a table distribution.
BASES = ("number", "mass")
_FRACTION_SUM_TOL = 1e-6  # --fractions must sum to 1 within this

#: Options that apply only to some distributions: field -> distributions it applies to.
_APPLIES_TO = {
    "mean_radius": ("mono", "normal", "lognormal"),
    "std": ("normal", "lognormal"),
    "sorting": ("normal", "lognormal"),
    "radii": ("mixture",),
    "fractions": ("mixture",),
    "table": ("table",),
    "basis": ("table",),
}


def option(name: str) -> str:
    """The command-line spelling of a configuration field: ``mean_radius`` -> ``--mean-radius``."""
    return "--" + name.replace("_", "-")


def _is_int(value: Any) -> bool:
    return isinstance(value, Integral) and not isinstance(value, bool)


def _is_real(value: Any) -> bool:
    return isinstance(value, Real) and not isinstance(value, bool)


def _int_at_least(name: str, value: Any, low: int, why: str = "") -> int:
    """``value`` as an int >= ``low``; TypeError/ValueError naming the option otherwise."""
    if not _is_int(value):
        raise TypeError(f"{option(name)}: must be an integer, got {type(value).__name__} {value!r}")
    if value < low:
        raise ValueError(f"{option(name)}: must be >= {low}{why}, got {value}")
    return int(value)


def _finite(name: str, value: Any) -> float:
    """``value`` as a finite float; TypeError/ValueError naming the option otherwise."""
    if not _is_real(value):
        raise TypeError(f"{option(name)}: must be a number, got {type(value).__name__} {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{option(name)}: must be finite, got {value}")
    return v


def _positive(name: str, value: Any) -> float:
    v = _finite(name, value)
    if v <= 0:
        raise ValueError(f"{option(name)}: must be a positive number, got {value}")
    return v


def _nonneg(name: str, value: Any) -> float:
    v = _finite(name, value)
    if v < 0:
        raise ValueError(f"{option(name)}: must be a number >= 0, got {value}")
    return v


def _numbers(name: str, value: Any, check) -> tuple[float, ...]:
    """A non-empty list of numbers, each passing ``check``, as a tuple."""
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__"):
        raise TypeError(f"{option(name)}: must be a list of numbers, got {type(value).__name__} {value!r}")
    if len(value) == 0:
        raise ValueError(f"{option(name)}: must list at least one number")
    return tuple(check(name, v) for v in value)


def _choice(name: str, value: Any, choices: tuple[str, ...]) -> str:
    if value not in choices or not isinstance(value, str):
        raise ValueError(f"{option(name)}: must be one of {', '.join(choices)}, got {value!r}")
    return value


def read_table(path: str) -> tuple[np.ndarray, np.ndarray]:
    """The ``radius, cumulative_fraction`` rows of a sieve-curve file (``--table``).

    Rows are comma- or blank-separated; ``#`` starts a comment; one header line
    is allowed before the first row. Cost: one pass over the file.

    Returns
    -------
    radii, cdf : ndarray
        The two columns, in file order.

    Raises
    ------
    ValueError
        A missing or unreadable file, a malformed line (``--table FILE:LINE``)
        or fewer than two rows.
    """
    rows = []
    try:
        with open(path) as fh:
            for lineno, line in enumerate(fh, 1):
                line = line.split("#")[0].strip()
                if not line:
                    continue
                parts = line.replace(",", " ").split()
                try:
                    rows.append([float(parts[0]), float(parts[1])])
                except (ValueError, IndexError):
                    if rows:  # a header line is allowed only first
                        raise ValueError(f"--table {path}:{lineno}: expected 'radius,cumulative_fraction'") from None
    except FileNotFoundError:
        raise ValueError(f"--table: file not found: {path}") from None
    except UnicodeDecodeError:
        raise ValueError(f"--table {path}: not a text file (not UTF-8)") from None
    except OSError as exc:
        raise ValueError(f"--table {path}: cannot read it: {exc.strerror or exc}") from None
    if len(rows) < 2:
        raise ValueError(f"--table {path}: need at least two rows")
    a = np.asarray(rows)
    return a[:, 0], a[:, 1]


@dataclass(frozen=True)
class PackConfig:
    """The options of ``poregas pack``, validated as the command validates them.

    Attributes
    ----------
    n : int
        Number of grains, >= 1 (and within this machine's memory).
    dim : {2, 3}
        Disks (2) or spheres (3).
    distribution : str, optional
        One of :data:`DISTRIBUTIONS`; None: the generator's default (equal
        spheres in 3D, a 50:50 bidisperse mix of radius ratio 1.4 in 2D).
    mean_radius : float, optional
        Mean radius (mono, normal, lognormal); None: 1.
    std, sorting : float, optional
        Radius standard deviation, or Trask S0 instead (normal, lognormal; not both).
    radii, fractions : tuple of float, optional
        Mixture components and their number fractions (summing to 1).
    table : str, optional
        Sieve-curve file of the table distribution (read on validation and
        again by the job, so it must be readable where the job runs).
    basis : {"number", "mass"}, optional
        Basis of the table's fractions; None: number.
    porosity : float, optional
        Target porosity in (0, 1) of a looser, not jammed, pack; None: jam.
    seed : int
        Random seed, >= 0.
    method : {"jam", "dem"}
        Frictionless jamming (default) or frictional DEM compaction.
    friction : float, optional
        Grain friction coefficient of ``method="dem"`` (>= 0; needed there, refused otherwise).
    aspect : tuple of float, optional
        Relative lengths of the periodic box, one per axis (``dim`` numbers > 0); None: a cube.

    Raises
    ------
    TypeError, ValueError
        On construction, for anything ``poregas pack`` refuses; the one-line
        message names the command-line option.

    Examples
    --------
    >>> PackConfig(n=300, distribution="normal", std=0.2, seed=3).distribution
    'normal'
    >>> PackConfig(n=300, std=0.2)
    Traceback (most recent call last):
    ...
    ValueError: --std given without --distribution: need --distribution normal or lognormal
    """

    n: int = 2000
    dim: int = 3
    distribution: str | None = None
    mean_radius: float | None = None
    std: float | None = None
    sorting: float | None = None
    radii: tuple[float, ...] | None = None
    fractions: tuple[float, ...] | None = None
    table: str | None = None
    basis: str | None = None
    porosity: float | None = None
    seed: int = 0
    method: str = "jam"
    friction: float | None = None
    aspect: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        for name, value in self._checked_values().items():
            object.__setattr__(self, name, value)
        self._check_combination()
        check_memory(self.n, name="--n")
        self.make_distribution()  # the distribution's own refusals (S0 < 1, a bad table file, ...)

    def _checked_values(self) -> dict[str, Any]:
        """Each field checked on its own (type and range) and normalised (lists to tuples, ints to floats)."""
        out: dict[str, Any] = {
            "n": _int_at_least("n", self.n, 1),
            "seed": _int_at_least("seed", self.seed, 0, " (seeds are non-negative integers)"),
        }
        if not _is_int(self.dim) or self.dim not in (2, 3):
            raise ValueError(f"--dim: must be 2 or 3, got {self.dim!r}")
        out["dim"] = int(self.dim)
        out["method"] = _choice("method", self.method, METHODS)
        optional = {
            "distribution": lambda n, v: _choice(n, v, DISTRIBUTIONS),
            "mean_radius": _positive,
            "std": _nonneg,
            "sorting": _finite,
            "radii": lambda n, v: _numbers(n, v, _positive),
            "fractions": lambda n, v: _numbers(n, v, _nonneg),
            "table": _path,
            "basis": lambda n, v: _choice(n, v, BASES),
            "porosity": _porosity,
            "friction": _nonneg,
            "aspect": lambda n, v: _numbers(n, v, _positive),
        }
        for name, check in optional.items():
            value = getattr(self, name)
            out[name] = None if value is None else check(name, value)
        return out

    def _check_combination(self) -> None:
        """Refuse options that the distribution would ignore, or that contradict each other."""
        if self.std is not None and self.sorting is not None:
            raise ValueError("--sorting: not allowed with --std (give one of them)")
        kind = self.distribution
        for name, kinds in _APPLIES_TO.items():
            if getattr(self, name) is None:
                continue
            if kind is None and name != "mean_radius":
                raise ValueError(
                    f"{option(name)} given without --distribution: need --distribution {' or '.join(kinds)}"
                )
            if kind is not None and kind not in kinds:
                raise ValueError(
                    f"{option(name)} does not apply to --distribution {kind} (only to {', '.join(kinds)}); remove it"
                )
        if kind == "mixture":
            if not self.radii or not self.fractions:
                raise ValueError("--distribution mixture needs --radii and --fractions")
            if len(self.radii) != len(self.fractions):
                raise ValueError(
                    f"--radii has {len(self.radii)} values but --fractions has {len(self.fractions)}; "
                    "give one fraction per radius"
                )
            total = float(np.sum(self.fractions))
            if abs(total - 1.0) > _FRACTION_SUM_TOL:
                raise ValueError(f"--fractions must sum to 1 (number fractions of --radii), they sum to {total:g}")
        if self.aspect is not None and len(self.aspect) != self.dim:
            raise ValueError(
                f"--aspect: give {self.dim} relative box lengths (one per axis of --dim {self.dim}), "
                f"got {len(self.aspect)}"
            )
        if kind == "table" and not self.table:
            raise ValueError("--distribution table needs --table CSV")
        if self.method == "dem":
            if self.friction is None:
                raise ValueError("--method dem needs --friction MU (the grain friction coefficient, >= 0)")
            if self.porosity is not None:
                raise ValueError("--porosity does not apply to --method dem (friction sets the porosity); remove it")
        elif self.friction is not None:
            raise ValueError("--friction applies to --method dem only (the jammed pack is frictionless); remove it")

    @classmethod
    def from_options(cls, options: Mapping[str, Any] | object) -> PackConfig:
        """A configuration from a mapping of option names, or from any object carrying them as attributes.

        A mapping (a sweep's TOML table) may spell names either way
        (``mean_radius`` or ``mean-radius``); an unknown name is refused,
        naming the known ones. Another object (the command's argparse
        namespace) gives the attributes named as the fields, the field's
        default where it has none.
        """
        return cls(**option_fields(cls, options, "pack"))

    @property
    def mean_radius_or_default(self) -> float:
        """The mean radius the generator is given (1 when not set)."""
        return 1.0 if self.mean_radius is None else self.mean_radius

    @property
    def distribution_name(self) -> str:
        """The distribution in words, as ``stats.json`` and the file header state it."""
        return self.distribution or ("mono" if self.dim == 3 else "bidisperse 1:1.4")

    def make_distribution(self):
        """The distribution object the options ask for, or None for the generator's default.

        Reads the ``table`` file for a table distribution (one pass over it).

        Raises
        ------
        ValueError
            The distribution's own refusals (e.g. ``S0`` below 1) and a bad
            table file, in one line.
        """
        from .distributions import make_distribution

        if self.distribution is None:
            return None
        kw: dict = {"mean_radius": self.mean_radius_or_default}
        if self.distribution in ("normal", "lognormal"):
            kw |= {"std": self.std, "sorting": self.sorting}
        elif self.distribution == "mixture":
            kw |= {"radii": list(self.radii), "fractions": list(self.fractions)}
        elif self.distribution == "table":
            r, c = read_table(self.table)
            kw |= {"radii": r, "cdf": c, "basis": self.basis or "number"}
        return make_distribution(self.distribution, **kw)


def option_fields(cls, options: Mapping[str, Any] | object, command: str) -> dict[str, Any]:
    """The keyword arguments of ``cls`` (a config dataclass) from a mapping (strict) or an object's attributes."""
    known = [f.name for f in dataclasses.fields(cls)]
    if not isinstance(options, Mapping):
        return {name: getattr(options, name) for name in known if hasattr(options, name)}
    kw = {}
    for key, value in options.items():
        name = str(key).replace("-", "_")
        if name not in known:
            raise ValueError(f"{command}: unknown option {key!r} (known: {', '.join(sorted(known))})")
        kw[name] = value
    return kw


def _path(name: str, value: Any) -> str:
    if not isinstance(value, str) or not value:
        raise TypeError(f"{option(name)}: must be a file name, got {type(value).__name__} {value!r}")
    return value


def _porosity(name: str, value: Any) -> float:
    v = _positive(name, value)
    if v >= 1:
        raise ValueError(f"{option(name)}: must be between 0 and 1, got {value}")
    return v


@dataclass(frozen=True)
class PackJobResult:
    """What :func:`pack_job` makes: the configuration and the pack.

    Attributes
    ----------
    config : PackConfig
        The job's configuration.
    packing : Packing
        The periodic pack.
    """

    config: PackConfig
    packing: Packing

    @property
    def jammed(self) -> bool:
        """True for a jammed pack (no ``porosity`` target)."""
        return self.config.porosity is None

    def summary(self) -> dict:
        """The pack's statistics and the job's parameters: the keys and values of ``stats.json``.

        Keys: those of :meth:`Packing.stats` (``n``, ``dim``, ``mean_radius``,
        ``std_radius``, ``porosity``, ``trask_sorting``, ``max_overlap``) plus
        ``distribution`` (in words), ``seed``, ``box`` (side lengths),
        ``jammed`` and ``porosity_target`` (None when jammed), ``method`` (``jam`` or ``dem``), and for
        ``dem`` ``friction`` and ``coordination`` (mean contacts per non-rattler,
        :func:`poregas.dem.compaction.coordination_number`; None for the other methods, whose grains are
        left apart by the final overlap removal).
        """
        pack = self.packing
        out = pack.stats() | {
            "distribution": self.config.distribution_name,
            "seed": self.config.seed,
            "box": [float(x) for x in pack.box.lengths],
            "jammed": self.jammed,
            "porosity_target": self.config.porosity,
            "method": self.config.method,
        }
        if self.config.method == "dem":
            from ..dem.compaction import coordination_number

            out |= {"friction": self.config.friction, "coordination": coordination_number(pack)}
        else:
            out["coordination"] = None
        return out


def pack_job(config: PackConfig | Mapping[str, Any], *, progress: bool = False) -> PackJobResult:
    """Generate the pack that ``poregas pack`` would make for these options.

    A pure function of ``config`` (the same configuration gives the same pack
    bit for bit, in any process and for any numba thread count); it writes no
    file and prints nothing, so ``functools.partial(pack_job, config)`` can be
    sent to a worker process.

    Parameters
    ----------
    config : PackConfig or mapping
        The options; a mapping is validated by :meth:`PackConfig.from_options`.
    progress : bool
        Show the generator's progress bar.

    Returns
    -------
    PackJobResult

    Raises
    ------
    JammingLimitError
        A ``porosity`` below what these grains jam at; the message starts with
        ``--porosity`` and gives the jammed porosity.
    TypeError, ValueError
        A configuration ``poregas pack`` refuses (see :class:`PackConfig`).

    Notes
    -----
    Cost: one :func:`~poregas.packing.generate_packing` (see its memory and
    time figures; about 1 kB per grain).
    """
    if not isinstance(config, PackConfig):
        config = PackConfig.from_options(config)
    try:
        pack = generate_packing(
            config.n,
            distribution=config.make_distribution(),
            mean_radius=config.mean_radius_or_default,
            dim=config.dim,
            seed=config.seed,
            porosity=config.porosity,
            progress=progress,
            method=config.method,
            friction=config.friction,
            aspect=config.aspect,
        )
    except JammingLimitError as exc:
        raise JammingLimitError(f"--{exc}", exc.porosity, exc.jammed_porosity) from None
    return PackJobResult(config, pack)
