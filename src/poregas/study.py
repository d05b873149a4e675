"""The default main job (``poregas study``): sorting versus drainage, as in the paper's Table 1 and Fig. 7-10.

A study packs a set of model sediments of increasing sorting, extracts the
periodic (infinite-acting) network of each, drains it with and without
pendular-ring connectivity and, for the first sediment, also drains a finite
sub-box network so the boundary effect shows. :func:`study_sediment` does one
sediment (a pure function of the sediment and its seed); :func:`run_study`
maps it over the sediments with independent seeds from
``numpy.random.SeedSequence(seed).spawn(n)``. :func:`study_job` is the
command as a job: a :class:`StudyConfig` (the command's options, validated
as the command validates them) in, a :class:`StudyResult` out, no files and
no printing, picklable for a worker process.

The paper's published numbers that a study can be checked against live in one
place, :data:`PAPER_CLAIMS` (Table 1 itself is
:data:`poregas.packing.distributions.TABLE1`); :func:`compare_with_paper` turns
a study table into paper / poregas / difference rows and flags those more than
:data:`FLAG_RELATIVE` apart. Everything a report needs is returned as plain
tables; :mod:`poregas.plots.study` draws the figures.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, replace
from numbers import Integral, Real
from typing import Any

import numpy as np
from tqdm.auto import tqdm

from .drainage import drain
from .network import extract_network
from .packing import generate_packing, make_distribution
from .packing.distributions import TABLE1
from .packing.generate import JammingLimitError
from .paper import (  # noqa: F401  (FLAG_RELATIVE, PaperClaim, compare_value, paper_claim: re-exported)
    FLAG_RELATIVE,
    PAPER_CLAIMS,
    PaperClaim,
    compare_value,
    compare_with_paper,
    paper_claim,
    porosity_effect,
    significant,
)
from .realisations import SPREAD_COLUMNS, curve_spread, mean_row

#: Human headers (with symbols and units) of the study table's columns; lengths are in the pack's unit.
TABLE_COLUMNS: dict[str, str] = {
    "sediment": "Sediment",
    "paper_pack": "Table 1 pack",
    "n": "Grains N",
    "mean_radius_target": "Distribution mean radius",
    "std_target": "Distribution std. dev.",
    "mean_radius": "Mean radius R̄",
    "std_radius": "Std. dev. σ_R",
    "porosity_target": "Target porosity",
    "porosity": "Porosity φ",
    "jammed": "Jammed",
    "paper_porosity": "Paper φ",
    "trask_sorting": "Trask S0",
    "paper_sorting": "Paper S0",
    "max_overlap": "Max. overlap / R̄",
    "n_pores": "Pores",
    "negative_pores": "Pores of volume < 0",
    "median_throat_radius": "Median throat r/R̄",
    "median_throat_c_crit": "Median throat C_crit",
    "threshold_curvature": "Threshold C = κR̄",
    "wrap_curvature": "Gas wraps the cell at C",
    "throats_open_at_threshold": "Throats with C_crit ≤ C at threshold",
    "throats_invaded_at_threshold": "Throats invaded at threshold",
    "sw_irreducible_pores": "Sw,irr pore water",
    "sw_irreducible_with_rings": "Sw,irr with rings",
    "c_irreducible": "C of Sw,irr",
    "sw_irreducible_no_rings": "Sw,irr with rings, drained with rings not connecting water",
    "realisations": "Realisations",
}

TABLE_COLUMNS.update({f"{k}_sd": f"{TABLE_COLUMNS[k]} (std. dev.)" for k in SPREAD_COLUMNS})


@dataclass(frozen=True)
class Sediment:
    """One model sediment of a study.

    Attributes
    ----------
    name : str
        Label in tables, legends and file names.
    n : int
        Number of grains in the periodic cell.
    distribution : str
        ``"mono"`` or ``"normal"`` (truncated normal, as in Table 1).
    mean_radius, std : float
        Mean and standard deviation of the grain radius.
    porosity : float, optional
        Target porosity (``generate_packing(porosity=...)``); None = jammed.
    paper_pack : int, optional
        The Table 1 packing number this sediment models (its published porosity
        and S0 are then compared with the pack's).
    """

    name: str
    n: int
    distribution: str
    mean_radius: float
    std: float
    porosity: float | None = None
    paper_pack: int | None = None


def _table1_row(packing: int):
    for row in TABLE1:
        if row.packing == packing:
            return row
    raise KeyError(f"Table 1 has no packing {packing}")


def default_sediments(full: bool = False) -> list[Sediment]:
    """The sediments of the default study.

    The quick set (``full=False``, 2,000 grains a pack, about a minute on two
    cores) spans S0 1.0-1.65: equal spheres, four truncated normals of mean 1
    and std/mean 0.032, 0.15, 0.33, 0.49, and the distribution of the paper's
    packs 56/57 (mean 1.71, std 1.05, S0 1.65) jammed ("56") and at pack 57's
    porosity 0.35 ("57"). ``full=True`` is the paper's Table 1: equal spheres
    plus its twelve rows by mean radius and std (truncated normal) at each
    row's porosity, 5,000 grains for S0 < 1.1, 6,000 up to 1.45, 7,000 beyond.
    A row whose porosity is below the jammed porosity of its distribution
    cannot be packed at that porosity (jammed is the densest pack the
    generator makes); :func:`study_sediment` then packs it jammed.
    """
    if full:
        out = [Sediment("mono", 5000, "mono", 2.0, 0.0)]
        for row in TABLE1:
            n = 5000 if row.sorting < 1.1 else 6000 if row.sorting < 1.5 else 7000
            out.append(Sediment(str(row.packing), n, "normal", row.mean_radius, row.std, row.porosity, row.packing))
        return out
    rows = [("mono", 1.0, 0.0), ("S0~1.02", 1.0, 0.032), ("S0~1.11", 1.0, 0.15),
            ("S0~1.25", 1.0, 0.33), ("S0~1.45", 1.0, 0.49)]
    out = [Sediment(name, 2000, "mono" if s == 0 else "normal", m, s) for name, m, s in rows]
    p57 = _table1_row(57)
    out.append(Sediment("56", 2000, "normal", p57.mean_radius, p57.std, None, 56))
    out.append(Sediment("57", 2000, "normal", p57.mean_radius, p57.std, p57.porosity, 57))
    return out


@dataclass
class StudyResult:
    """Everything a study report shows.

    Attributes
    ----------
    table : dict of str -> list
        One row per sediment: Table 1's columns plus the drainage summary.
    curves : dict of str -> dict
        Drainage curve (columns of ``drainage.csv``) per sediment name, rings on.
    curves_no_rings : dict of str -> dict
        The same with ring connectivity off.
    throat_radii : dict of str -> ndarray
        Throat radii / R_avg per sediment (Fig. 8).
    curve_spread : dict of str -> dict
        With several realisations: per sediment, ``curvature`` (the union of
        the realisations' schedules) and ``sw_mean``, ``sw_std`` over their
        curves (:func:`curve_spread`); empty for one realisation.
    finite_curve, finite_summary : dict
        Drainage of a finite sub-box network of the first sediment (boundary effect).
    periodic_summary_first : dict
        ``DrainageResult.summary()`` of the first sediment's periodic drainage.
    comparisons : list of dict
        :func:`compare_with_paper` of ``table``.
    porosity_effect : list of dict
        :func:`porosity_effect` of ``table``.
    sediments : list of Sediment
        The sediments, in table order.
    seed : int
        The study's root seed.
    sources : int
        Gas source pores per drainage.
    dc : float
        Dimensionless curvature step of the drainage schedule.
    full : bool
        Whether the sediments are the paper's full Table 1 (``--full``).
    realisations : int
        Packs per sediment (each its own seed); the table holds their means
        and the ``_sd`` columns of :data:`SPREAD_COLUMNS`, the curves and
        throat radii are the first realisation's.
    seconds : float
        Wall time of the study (:func:`study_job`; NaN from :func:`run_study`).
    """

    table: dict[str, list] = field(default_factory=dict)
    curves: dict[str, dict] = field(default_factory=dict)
    curves_no_rings: dict[str, dict] = field(default_factory=dict)
    throat_radii: dict[str, np.ndarray] = field(default_factory=dict)
    curve_spread: dict[str, dict] = field(default_factory=dict)
    finite_curve: dict = field(default_factory=dict)
    finite_summary: dict = field(default_factory=dict)
    periodic_summary_first: dict = field(default_factory=dict)
    comparisons: list[dict] = field(default_factory=list)
    porosity_effect: list[dict] = field(default_factory=list)
    sediments: list[Sediment] = field(default_factory=list)
    seed: int = 0
    sources: int = 5
    dc: float = 0.05
    full: bool = False
    realisations: int = 1
    seconds: float = float("nan")

    def add_row(self, row: dict) -> None:
        """Append one sediment's row to :attr:`table`."""
        for k, v in row.items():
            self.table.setdefault(k, []).append(v)

    def summary(self) -> dict:
        """The study as plain data: the keys and values of ``summary.json``.

        Keys ``table``, ``columns`` (human headers of the table's columns),
        ``comparisons``, ``porosity_effect``, ``paper_claims``,
        ``finite_subbox`` (the finite network's drainage summary),
        ``sediments`` (as dicts), ``full``, ``seed`` and ``realisations``.
        """
        return {
            "table": self.table, "columns": {k: TABLE_COLUMNS[k] for k in self.table if k in TABLE_COLUMNS},
            "comparisons": self.comparisons, "porosity_effect": self.porosity_effect,
            "paper_claims": [asdict(c) for c in PAPER_CLAIMS],
            "finite_subbox": self.finite_summary, "sediments": [asdict(s) for s in self.sediments],
            "full": self.full, "seed": self.seed, "realisations": self.realisations,
        }


def _seed_child(seed: int | np.random.SeedSequence, k: int) -> np.random.SeedSequence:
    """The ``k``-th child of ``seed`` without mutating it (``spawn`` would count calls)."""
    ss = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
    return np.random.SeedSequence(ss.entropy, spawn_key=tuple(ss.spawn_key) + (k,))


def _pack(sed: Sediment, seed: np.random.SeedSequence):
    """Pack ``sed`` at its target porosity, or jammed (no target, or one denser than jamming).

    Returns
    -------
    pack : Packing
    jammed : bool
        Whether the pack is jammed (its porosity is then what these grains jam at).
    """
    dist = make_distribution(sed.distribution, mean_radius=sed.mean_radius, std=sed.std if sed.std else None)
    if sed.porosity is not None:
        try:
            return generate_packing(sed.n, distribution=dist, seed=np.random.default_rng(seed),
                                    porosity=sed.porosity), False
        except JammingLimitError:
            pass  # denser than these grains jam at: the jammed pack of the same grains is the closest
    return generate_packing(sed.n, distribution=dist, seed=np.random.default_rng(seed)), True


def _sw_columns(res, dry) -> dict:
    """Irreducible water saturations of a drainage, named for what they hold."""
    return {
        "sw_irreducible_pores": res.sw_irreducible_pores,
        "sw_irreducible_with_rings": res.sw_irreducible_with_rings,
        "c_irreducible": res.c_irreducible,
        "sw_irreducible_no_rings": dry.sw_irreducible_with_rings,
    }


def study_sediment(
    sediment: Sediment,
    seed: int | np.random.SeedSequence,
    *,
    sources: int = 5,
    dc: float = 0.05,
    finite: bool = False,
) -> dict:
    """Pack, network and drain one sediment (a pure function of its arguments).

    Parameters
    ----------
    sediment : Sediment
    seed : int or numpy.random.SeedSequence
        Its first child seeds the pack (radii and positions), its second the
        drainage sources (the same sources with and without rings).
    sources : int
        Gas source pores per drainage.
    dc : float
        Dimensionless curvature step of the drainage schedule.
    finite : bool
        Also drain a finite sub-box network (the central 70 % of the cell along
        each axis, inlet x-, outlet x+) to show the boundary effect.

    Returns
    -------
    dict
        ``row`` (the Table 1 row: the sediment's targets, the pack's statistics,
        the drainage summary; floats to 6 significant digits), ``curve`` and
        ``curve_no_rings`` (drainage curves), ``throat_radii`` (r / R_avg),
        ``summary`` (``DrainageResult.summary()``) and, with ``finite``,
        ``finite_curve`` and ``finite_summary``.

    Notes
    -----
    Cost: one :func:`~poregas.packing.generate_packing` (two when a target
    porosity is denser than jamming: the refused attempt jams first), one
    network and two (three with ``finite``) drainages; about 5-10 s CPU for
    2,000 grains on one core.
    """
    drain_ss = _seed_child(seed, 1)
    pack, jammed = _pack(sediment, _seed_child(seed, 0))
    net = extract_network(pack)
    res = drain(net, sources=sources, seed=np.random.default_rng(drain_ss), dc=dc)
    dry = drain(net, sources=sources, seed=np.random.default_rng(drain_ss), dc=dc, rings=False)
    stats = pack.stats()
    median_throat = float(np.median(net.throat_r_inscribed / net.r_avg))
    paper = _table1_row(sediment.paper_pack) if sediment.paper_pack is not None else None
    row = {
        "sediment": sediment.name,
        "paper_pack": "" if paper is None else str(paper.packing),
        "n": stats["n"],
        "mean_radius_target": sediment.mean_radius,
        "std_target": sediment.std,
        "mean_radius": stats["mean_radius"],
        "std_radius": stats["std_radius"],
        "porosity_target": np.nan if sediment.porosity is None else sediment.porosity,
        "porosity": stats["porosity"],
        "jammed": jammed,
        "paper_porosity": np.nan if paper is None else paper.porosity,
        "trask_sorting": stats["trask_sorting"],
        "paper_sorting": np.nan if paper is None else paper.sorting,
        "max_overlap": stats["max_overlap"],
        "n_pores": net.n_pores,
        "negative_pores": int(np.count_nonzero(net.pore_volume < 0)),
        "median_throat_radius": median_throat,
        "median_throat_c_crit": float(np.median(net.throat_c_crit)),
        "threshold_curvature": res.threshold_curvature,
        "wrap_curvature": res.wrap_curvature,
        "throats_open_at_threshold": res.throats_open_at_threshold,
        "throats_invaded_at_threshold": res.throats_invaded_at_threshold,
        **_sw_columns(res, dry),
    }
    out = {
        "row": {k: significant(v) for k, v in row.items()},
        "curve": res.curve,
        "curve_no_rings": dry.curve,
        "throat_radii": net.throat_r_inscribed / net.r_avg,
        "summary": res.summary(),
    }
    if finite:
        half = pack.box.lengths / 2
        quarter = pack.box.lengths * 0.35
        bounds = np.column_stack([half - quarter, half + quarter]).reshape(-1)
        fin = extract_network(pack, sub_box=tuple(bounds))
        fres = drain(fin, inlet="x-", outlet="x+", dc=dc)
        out["finite_curve"] = fres.curve
        out["finite_summary"] = fres.summary()
    return out


def _study_one(task: tuple) -> dict:
    """One realisation of one sediment as an engine task: ``(index, sediment, seed, sources, dc, finite)`` -> its
    results.

    A ValueError (a sediment these settings cannot make) is raised with the
    sediment's name and size first, as :func:`run_study` states it.
    """
    _, sed, ss, sources, dc, finite = task
    try:
        return study_sediment(sed, ss, sources=sources, dc=dc, finite=finite)
    except ValueError as exc:  # e.g. too few grains for a wide distribution's largest ones
        raise ValueError(f"sediment {sed.name} ({sed.n} grains): {exc}") from exc


def realisation_seed(seed: np.random.SeedSequence, k: int) -> np.random.SeedSequence:
    """The seed of a sediment's ``k``-th realisation: ``seed`` itself for ``k = 0`` (a one-realisation study is
    unchanged), else its child ``k + 1`` (children 0 and 1 seed the first realisation's pack and drainage)."""
    return seed if k == 0 else _seed_child(seed, k + 1)


def run_study(
    sediments: list[Sediment] | None = None,
    *,
    seed: int = 0,
    sources: int = 5,
    dc: float = 0.05,
    realisations: int = 1,
    progress: bool = False,
    engine=None,
) -> StudyResult:
    """Pack, network and drain every sediment; return the report's tables.

    Parameters
    ----------
    sediments : list of Sediment, optional
        Default: :func:`default_sediments`.
    seed : int
        Root of ``numpy.random.SeedSequence(seed).spawn(len(sediments))``: one
        independent seed per sediment; the ``i``-th sediment's seed depends only
        on ``seed`` and ``i``, not on the other sediments.
    sources : int
        Gas source pores per drainage.
    dc : float
        Dimensionless curvature step of the drainage schedule.
    realisations : int
        Packs per sediment, each with its own seed (:func:`realisation_seed`
        of the sediment's); with more than one the table holds their means and
        spreads (:func:`mean_row`) and :attr:`StudyResult.curve_spread` the
        spread of the curves. Every realisation is a task of the engine.
    progress : bool
        Show a progress bar over the realisations.
    engine : poregas.sweep.Engine, optional
        An entered engine (Dask: a local cluster or a scheduler) that runs the
        sediments as parallel tasks; None: one after the other here. The
        result is the same either way (each sediment is a pure function of
        itself and its seed).

    Returns
    -------
    StudyResult
        The first sediment is also drained as a finite sub-box network.

    Raises
    ------
    ValueError
        A sediment that cannot be packed, networked or drained with these
        settings (e.g. too few grains for the largest grains of a wide
        distribution: a periodic cell must be wider than twice its two largest
        radii); the one-line message starts with the sediment's name and size
        (with an engine: the first such sediment in table order).
    """
    realisations = _study_int("realisations", realisations, 1)
    sediments = default_sediments() if sediments is None else list(sediments)
    seeds = np.random.SeedSequence(seed).spawn(len(sediments))
    tasks = [(len(sediments) * k + i, sed, realisation_seed(ss, k), sources, dc, i == 0 and k == 0)
             for k in range(realisations) for i, (sed, ss) in enumerate(zip(sediments, seeds))]
    bar = tqdm(total=len(tasks), desc="study", unit="pack", disable=not progress)
    results: list = [None] * len(tasks)
    if engine is None:
        for task in tasks:
            bar.set_postfix_str(task[1].name)
            results[task[0]] = _study_one(task)
            bar.update(1)
    else:
        errors: dict[int, BaseException] = {}
        for j, value, error in engine.map(_study_one, tasks, name="poregas-study"):
            if error is None:
                results[j] = value
            else:
                errors[j] = error
            bar.update(1)
        if errors:
            bar.close()
            raise errors[min(errors)]
    bar.close()
    out = StudyResult(sediments=sediments, seed=seed, sources=sources, dc=dc, realisations=realisations)
    for i, sed in enumerate(sediments):
        ones = results[i::len(sediments)]
        first = ones[0]
        out.add_row(first["row"] if realisations == 1 else mean_row([one["row"] for one in ones]))
        out.curves[sed.name] = first["curve"]
        out.curves_no_rings[sed.name] = first["curve_no_rings"]
        out.throat_radii[sed.name] = first["throat_radii"]
        if realisations > 1:
            out.curve_spread[sed.name] = curve_spread([one["curve"] for one in ones])
        if i == 0:
            out.periodic_summary_first = first["summary"]
            out.finite_curve = first["finite_curve"]
            out.finite_summary = first["finite_summary"]
    out.comparisons = compare_with_paper(out.table)
    out.porosity_effect = porosity_effect(out.table)
    return out


# -- the command as a job -------------------------------------------------------------------------

#: fewest grains per sediment of a study (a smaller periodic cell has too few pores for a network)
MIN_GRAINS = 100


def _study_int(name: str, value: Any, low: int, why: str = "") -> int:
    if not isinstance(value, Integral) or isinstance(value, bool):
        raise TypeError(f"--{name} must be an integer, got {type(value).__name__} {value!r}")
    if value < low:
        raise ValueError(f"--{name} must be >= {low}{why}, got {value}")
    return int(value)


@dataclass(frozen=True)
class StudyConfig:
    """The options of ``poregas study``, validated as the command validates them.

    Attributes
    ----------
    full : bool
        The paper's Table 1 (:func:`default_sediments` with ``full=True``)
        instead of the quick set.
    n : int, optional
        Grains per sediment, >= :data:`MIN_GRAINS`, overriding the default sizes.
    seed : int
        Root seed, >= 0 (see :func:`run_study`).
    sources : int
        Gas source pores per drainage, >= 1.
    dc : float
        Dimensionless curvature step, finite and > 0.
    realisations : int
        Packs per sediment, >= 1 (see :func:`run_study`).

    Raises
    ------
    TypeError, ValueError
        On construction, for anything ``poregas study`` refuses; the one-line
        message names the command-line option (e.g. ``--n must be >= 100 for
        a meaningful network, got 10``).

    Examples
    --------
    >>> [s.n for s in StudyConfig(n=300).sediments()][:2]
    [300, 300]
    """

    full: bool = False
    n: int | None = None
    seed: int = 0
    sources: int = 5
    dc: float = 0.05
    realisations: int = 1

    def __post_init__(self) -> None:
        if not isinstance(self.full, (bool, np.bool_)):
            raise TypeError(f"--full must be true or false, got {type(self.full).__name__} {self.full!r}")
        object.__setattr__(self, "full", bool(self.full))
        object.__setattr__(self, "seed", _study_int("seed", self.seed, 0, " (seeds are non-negative integers)"))
        object.__setattr__(self, "sources", _study_int("sources", self.sources, 1))
        object.__setattr__(self, "realisations", _study_int("realisations", self.realisations, 1))
        if self.n is not None:
            object.__setattr__(self, "n", _study_int("n", self.n, MIN_GRAINS, " for a meaningful network"))
        if not isinstance(self.dc, Real) or isinstance(self.dc, bool):
            raise TypeError(f"--dc must be a number, got {type(self.dc).__name__} {self.dc!r}")
        if not (math.isfinite(self.dc) and self.dc > 0):
            raise ValueError(f"--dc must be > 0 and finite, got {self.dc}")
        object.__setattr__(self, "dc", float(self.dc))

    @classmethod
    def from_options(cls, options: Mapping[str, Any] | object) -> StudyConfig:
        """A configuration from a mapping of option names (unknown ones refused), or an object's attributes.

        See :meth:`poregas.packing.job.PackConfig.from_options`.
        """
        from .packing.job import option_fields

        return cls(**option_fields(cls, options, "study"))

    def sediments(self) -> list[Sediment]:
        """The study's sediments: :func:`default_sediments` of ``full``, each of ``n`` grains if set."""
        out = default_sediments(self.full)
        return out if self.n is None else [replace(s, n=self.n) for s in out]


def study_job(config: StudyConfig | Mapping[str, Any], *, progress: bool = False, engine=None) -> StudyResult:
    """Run the study that ``poregas study`` would run for these options.

    A pure function of ``config`` apart from :attr:`StudyResult.seconds` (the
    same configuration gives the same tables and curves in any process and for
    any numba thread count); it writes no file and prints nothing, so
    ``functools.partial(study_job, config)`` can be sent to a worker process.

    Parameters
    ----------
    config : StudyConfig or mapping
        The options; a mapping is validated by :meth:`StudyConfig.from_options`.
    progress : bool
        Show a progress bar over the sediments.
    engine : poregas.sweep.Engine, optional
        Run the sediments as parallel Dask tasks on this entered engine (the
        same result; see :func:`run_study`).

    Returns
    -------
    StudyResult

    Notes
    -----
    Cost: :func:`run_study` of :meth:`StudyConfig.sediments`, about 5-10 s CPU
    per 2,000-grain sediment and realisation (about a minute for the quick set on two cores).
    """
    if not isinstance(config, StudyConfig):
        config = StudyConfig.from_options(config)
    t0 = time.perf_counter()
    out = run_study(config.sediments(), seed=config.seed, sources=config.sources, dc=config.dc,
                    realisations=config.realisations, progress=progress, engine=engine)
    out.full = config.full
    out.seconds = time.perf_counter() - t0
    return out


# -- comparison with the paper ------------------------------------------------------------------
