"""``poregas pqs --throats`` as a job: PQS entry curvatures of sampled network throats beside Eq. 1.

:class:`ThroatsConfig` holds the mode's options under the command line's own
names (``throats`` is the packing file of ``--throats PACKING``; ``sample``,
``seed``, ``dx``, ``sub_box``, ``sw_tol``, ``window``) and refuses, on
construction, every value the command refuses, naming the option.
:func:`throats_job` networks the pack (:func:`~poregas.network.extract_network`,
in the sub-box a finite pack needs), draws ``sample`` open throats with
``seed`` and runs the two-ladder PQS search of
:func:`~poregas.levelset.throats.throat_entry_curvatures` on each; it writes
no file and prints nothing (besides optional progress bars), so
``functools.partial(throats_job, config)`` pickles and runs in a worker
process. It is a job of its own beside :func:`~poregas.levelset.job.pqs_job`
(not a mode of :class:`~poregas.levelset.job.PQSConfig`): it shares none of a
PQS run's input, ladder or snapshot options, returns a table rather than a
curve, and is the one part of ``levelset`` that networks a pack.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..packing.job import _int_at_least, _positive, option_fields

if TYPE_CHECKING:
    from .throats import ThroatTable

__all__ = ["DEFAULT_SAMPLE", "ThroatsConfig", "ThroatsJobResult", "throats_job"]

#: Throats drawn when ``--sample`` is not given.
DEFAULT_SAMPLE = 10


@dataclass(frozen=True)
class ThroatsConfig:
    """The options of ``poregas pqs --throats PACKING``, validated as the command validates them.

    Attributes
    ----------
    throats : str
        The packing file (3D spheres) whose network's throats are sampled.
    sample : int
        Throats drawn without replacement among the open ones, >= 1.
    seed : int
        Seed of the draw, >= 0.
    dx : float, optional
        Grid spacing; None: ``r_inscribed / 6`` per throat.
    sub_box : tuple of float, optional
        The network's sub-box ``XMIN XMAX YMIN YMAX ZMIN ZMAX`` (a finite pack needs one).
    sw_tol : float
        Steady-state tolerance of each PQS step (> 0).
    window : int
        Iterations between steady-state checks, >= 1.

    Raises
    ------
    TypeError, ValueError
        On construction, for a value the command refuses; the one-line
        message names the command-line option.

    Examples
    --------
    >>> ThroatsConfig("pack.xyzr", sample=3).seed
    0
    >>> ThroatsConfig("pack.xyzr", sample=0)
    Traceback (most recent call last):
    ...
    ValueError: --sample: must be >= 1, got 0
    """

    throats: str
    sample: int = DEFAULT_SAMPLE
    seed: int = 0
    dx: float | None = None
    sub_box: tuple[float, ...] | None = None
    sw_tol: float = 1e-4
    window: int = 60

    def __post_init__(self) -> None:
        from ..network.job import packing_path, sub_box_option

        try:
            path = packing_path(self.throats)
        except TypeError as exc:
            raise TypeError(str(exc).replace("PACKING", "--throats", 1)) from None
        values = {
            "throats": path,
            "sample": _int_at_least("sample", self.sample, 1),
            "seed": _int_at_least("seed", self.seed, 0, " (seeds are non-negative integers)"),
            "dx": None if self.dx is None else _positive("dx", self.dx),
            "sub_box": sub_box_option(self.sub_box),
            "sw_tol": _positive("sw_tol", self.sw_tol),
            "window": _int_at_least("window", self.window, 1),
        }
        for name, value in values.items():
            object.__setattr__(self, name, value)

    @classmethod
    def from_options(cls, options: Mapping[str, Any] | object) -> ThroatsConfig:
        """A configuration from a mapping of option names (unknown ones refused), or an object's attributes.

        See :meth:`poregas.packing.job.PackConfig.from_options`; an attribute
        that is None (an option not given) takes the field's default.
        """
        kw = option_fields(cls, options, "pqs --throats")
        return cls(**{k: v for k, v in kw.items() if v is not None})


@dataclass
class ThroatsJobResult:
    """What :func:`throats_job` makes: the configuration, the throat table and the time taken.

    Attributes
    ----------
    config : ThroatsConfig
    table : ThroatTable
        The ``throats.csv`` columns, the fitted Eq. 1 constant and its RMS.
    r_avg : float
        Mean grain radius of the network (the length scale of C).
    seconds : float
        Wall time of the extraction and the PQS runs (the only value that differs between runs).
    """

    config: ThroatsConfig
    table: ThroatTable
    r_avg: float
    seconds: float

    def summary(self) -> dict:
        """The keys and values of the mode's ``summary.json``.

        ``n_throats``, ``n_entered`` (throats the non-wetting phase passed),
        ``fitted_constant``, ``fit_rms``, ``eq1_constant`` (1.6),
        ``mean_c_pqs`` (None when none entered), ``mean_c_eq1``, ``dx``,
        ``seed``, ``sample``, ``r_avg``, ``seconds``.
        """
        c, table = self.table.columns, self.table
        ok = np.isfinite(c["c_pqs"])
        return {
            "n_throats": int(c["throat"].size), "n_entered": int(ok.sum()),
            "fitted_constant": table.fitted_constant, "fit_rms": table.fit_rms, "eq1_constant": 1.6,
            "mean_c_pqs": float(np.mean(c["c_pqs"][ok])) if ok.any() else None,
            "mean_c_eq1": float(np.mean(c["c_eq1"])), "dx": table.dx, "seed": self.config.seed,
            "sample": self.config.sample, "r_avg": self.r_avg, "seconds": self.seconds,
        }


def read_throats_packing(config: ThroatsConfig):
    """The 3D pack of ``config.throats`` (cost: one read of the file).

    Raises
    ------
    ValueError
        A missing or bad file, or a 2D pack, in one line starting ``--throats``.
    """
    from ..packing.io import read_packing

    try:
        pack = read_packing(config.throats)
    except (OSError, ValueError) as exc:
        raise ValueError(f"--throats: {exc}") from None
    if pack.dim != 3:
        raise ValueError("--throats: needs a 3D sphere pack")
    return pack


def throats_job(config: ThroatsConfig | Mapping[str, Any], *, progress: bool = False) -> ThroatsJobResult:
    """The PQS entry curvatures of ``config.sample`` throats of the pack's network, as ``pqs --throats`` computes them.

    A pure function of ``config`` apart from the timings (``seconds``); it
    writes no file and prints nothing, so ``functools.partial(throats_job,
    config)`` can be sent to a worker process.

    Parameters
    ----------
    config : ThroatsConfig or mapping
        The options; a mapping is validated by :meth:`ThroatsConfig.from_options`.
    progress : bool
        Show the extraction's and the throats' progress bars.

    Returns
    -------
    ThroatsJobResult

    Raises
    ------
    TypeError, ValueError
        A configuration or pack the command refuses (a 2D pack, a finite
        pack without a good ``--sub-box``), in one line starting ``--throats``.

    Notes
    -----
    Cost: one network extraction, then two PQS ladders (about 25 curvature
    steps) per throat on a grid of about ``(2.5 R / dx)^3`` cells: seconds
    per throat at ``dx = 0.06 R``, a minute or more at the default
    ``r_inscribed / 6``.
    """
    from ..network import extract_network
    from .throats import throat_entry_curvatures

    if not isinstance(config, ThroatsConfig):
        config = ThroatsConfig.from_options(config)
    pack = read_throats_packing(config)
    t0 = time.perf_counter()
    sub_box = None if config.sub_box is None else list(config.sub_box)
    try:
        pack.check_sub_box(sub_box, "--sub-box")     # the one sub-box rule, named as the option, before any work
    except ValueError as exc:
        raise ValueError(f"--throats {config.throats}: {exc}") from None
    try:
        net = extract_network(pack, sub_box=sub_box, progress=progress)
    except ValueError as exc:
        raise ValueError(f"--throats {config.throats}: {str(exc).replace('sub_box=', '--sub-box ')}") from None
    table = throat_entry_curvatures(net, pack, sample=config.sample, seed=config.seed, dx=config.dx,
                                    progress=progress, sw_tol=config.sw_tol, window=config.window)
    return ThroatsJobResult(config, table, float(net.r_avg), time.perf_counter() - t0)
