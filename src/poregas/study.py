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
from dataclasses import asdict, dataclass, field, fields, replace
from numbers import Integral, Real
from typing import Any

import numpy as np
from tqdm.auto import tqdm

from .drainage import drain
from .network import extract_network
from .network.geometry import critical_curvature
from .packing import generate_packing, make_distribution
from .packing.distributions import TABLE1
from .packing.generate import JammingLimitError

#: relative difference from the paper above which a comparison is flagged
FLAG_RELATIVE = 0.10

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
}


@dataclass(frozen=True)
class PaperClaim:
    """One number the paper publishes, where it says so, and why poregas may differ.

    Attributes
    ----------
    key : str
        Identifier used by :func:`compare_with_paper`.
    quantity : str
        What is compared, in words (with the symbol).
    applies_to : str
        Which sediments the paper means.
    value : float or tuple of (float, float)
        The published number, or a published band ``(low, high)``.
    source : str
        Where the paper states it.
    reason_high, reason_low : str
        The likely reason when poregas is above / below the paper by more than
        :data:`FLAG_RELATIVE`.
    """

    key: str
    quantity: str
    applies_to: str
    value: float | tuple[float, float]
    source: str
    reason_high: str
    reason_low: str


_SMALL_THROATS = (
    "poregas's throats are smaller than the paper's (pack 57: median throat r/R_avg 0.51 in the paper); "
    "an independent drainage code reproduces poregas's networks and thresholds on the same packs, so the "
    "difference is most likely on the paper's side (its cooperative-rearrangement packs or its throat sizes), "
    "not a bug; looser packs drain at lower C (see the porosity table)"
)
_SCATTER = (
    "realisation scatter of a small periodic cell: the threshold of one 2,000-grain pack has a standard "
    "deviation of 0.10-0.13 in C over seeds (measured over 6 seeds each for equal spheres, S0 1.02, 1.45 "
    "and pack 57); the paper used 5,000-7,000 grains"
)
_BRYANT = (
    "50 % is the empirical drainage threshold of equal-sphere packs (Bryant et al. 1996), not an exact "
    "lattice constant (bond percolation on a 4-coordinated, diamond-like network sets in at about 0.39, "
    "diamond lattice 0.388); the paper says it is only approximately valid for wider sorting"
)
_RINGS_HIGH = (
    "pendular-ring water grows as the endpoint curvature falls; the paper does not state its endpoint "
    "curvature (poregas evaluates rings at the stated c_irreducible)"
)
_PORES_LOW = "pore water alone leaves out the pendular-ring water held at grain contacts"
_TRAPPING = (
    "trapped pore water depends on the trapping rule (here: a wet cluster escapes only if it wraps the "
    "periodic cell) and on how the pore volume is shared between small and large pores; the paper states "
    "neither its trapping rule nor its endpoint curvature"
)

#: The paper's published numbers (Prodanovic & Bryant, gas-hydrate grain-scale models), each with its source.
PAPER_CLAIMS: tuple[PaperClaim, ...] = (
    PaperClaim(
        "threshold_well_sorted", "threshold curvature C = κR̄", "S0 < 1.1", (5.0, 6.0),
        "Results, text after Table 1: 'extremely well sorted sediments (S0 < 1.1) drain at a dimensionless "
        "capillary pressure between 5 and 6'",
        _SCATTER, _SCATTER),
    PaperClaim(
        "threshold_sorted", "threshold curvature C = κR̄", "S0 > 1.2", (2.0, 3.0),
        "Results, text after Table 1: 'moderately and well sorted sediments (S0 > 1.2) drain at a "
        "dimensionless curvature ... between 2 and 3'",
        _SMALL_THROATS, _SCATTER),
    PaperClaim(
        "open_fraction", "fraction of throats with C_crit <= C at the threshold", "every sediment", 0.50,
        "Results, Effect of Sorting on Drainage Curve, and Fig. 8 caption: 'Percolation threshold for "
        "drainage in packings of monodisperse spheres is known to be 50% (Bryant et al, 1996)'",
        _BRYANT, _BRYANT),
    PaperClaim(
        "sw_irr_mono", "irreducible water saturation Sw_irr", "equal spheres", 0.1675,
        "Results, Effect of Sorting on Irreducible Wetting Phase Saturation: '16.75% for monodisperse packing'",
        _RINGS_HIGH, _PORES_LOW),
    PaperClaim(
        "sw_irr_sorted", "irreducible water saturation Sw_irr", "average over the sorted sediments", 0.19,
        "Results, Effect of Sorting on Irreducible Wetting Phase Saturation: 'The average value is 19%'",
        _RINGS_HIGH, _PORES_LOW),
    PaperClaim(
        "pack4_median_throat", "median throat radius r/R̄ (50 % mark of Fig. 8)",
        "pack 4 (not in Table 1: its sorting is not given, so no study sediment is compared with it)", 0.28,
        "Results, Effect of Sorting on Drainage Curve: 'In pack 4, the 50% mark ... occurs at "
        "r_throat/R_avg = 0.28. The dimensionless critical curvature to invade this throat is 5.6'",
        "", ""),
    PaperClaim(
        "pack57_median_throat", "median throat radius r/R̄ (50 % mark of Fig. 8)", "pack 57", 0.51,
        "Results, Effect of Sorting on Drainage Curve: 'Pack 57 ... the threshold throat size is "
        "r_throat/R_avg = 0.51'",
        "poregas's pack is denser or its throats larger than assumed", _SMALL_THROATS),
    PaperClaim(
        "pack57_median_c", "Eq. 1 curvature of the median throat, 2/(r/R̄) − 1.6", "pack 57", 2.3,
        "Results, Effect of Sorting on Drainage Curve: 'The corresponding dimensionless critical curvature "
        "is 2.3'",
        "follows from poregas's smaller median throat through Eq. 1 (see the median throat radius)",
        "follows from poregas's larger median throat through Eq. 1 (see the median throat radius)"),
    PaperClaim(
        "pack57_threshold", "threshold curvature C = κR̄", "pack 57", 2.3,
        "Results, Effect of Sorting on Drainage Curve: pack 57's threshold 2.3, 'consistent with the "
        "drainage curve in Figure 7'",
        _SMALL_THROATS, _SCATTER),
)

_TABLE1_REASON = {
    "porosity": (
        "a jammed pack is the densest this generator makes; a target porosity below it cannot be reached "
        "and the jammed pack is used instead",
        "the generator loosened the pack further than asked",
    ),
    "trask_sorting": (
        "the truncated normal with the row's mean and std has quartiles slightly wider than published "
        "(+0.2 to +2.6 %), and a finite sample scatters about them",
        "a finite sample scatters about the distribution's quartiles",
    ),
}


def paper_claim(key: str) -> PaperClaim:
    """The entry of :data:`PAPER_CLAIMS` named ``key`` (KeyError if there is none)."""
    for claim in PAPER_CLAIMS:
        if claim.key == key:
            return claim
    raise KeyError(f"no paper claim {key!r}; known: {', '.join(c.key for c in PAPER_CLAIMS)}")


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
    full : bool
        Whether the sediments are the paper's full Table 1 (``--full``).
    seconds : float
        Wall time of the study (:func:`study_job`; NaN from :func:`run_study`).
    """

    table: dict[str, list] = field(default_factory=dict)
    curves: dict[str, dict] = field(default_factory=dict)
    curves_no_rings: dict[str, dict] = field(default_factory=dict)
    throat_radii: dict[str, np.ndarray] = field(default_factory=dict)
    finite_curve: dict = field(default_factory=dict)
    finite_summary: dict = field(default_factory=dict)
    periodic_summary_first: dict = field(default_factory=dict)
    comparisons: list[dict] = field(default_factory=list)
    porosity_effect: list[dict] = field(default_factory=list)
    sediments: list[Sediment] = field(default_factory=list)
    seed: int = 0
    full: bool = False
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
        ``sediments`` (as dicts), ``full`` and ``seed``.
        """
        return {
            "table": self.table, "columns": {k: TABLE_COLUMNS[k] for k in self.table if k in TABLE_COLUMNS},
            "comparisons": self.comparisons, "porosity_effect": self.porosity_effect,
            "paper_claims": [asdict(c) for c in PAPER_CLAIMS],
            "finite_subbox": self.finite_summary, "sediments": [asdict(s) for s in self.sediments],
            "full": self.full, "seed": self.seed,
        }


def _sig(x, digits: int = 6):
    """A float ``x`` rounded to ``digits`` significant digits (anything else, NaN and inf unchanged)."""
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if not isinstance(x, (float, np.floating)):
        return x
    x = float(x)
    if not np.isfinite(x) or x == 0:
        return x
    return float(f"{x:.{digits}g}")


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
        "row": {k: _sig(v) for k, v in row.items()},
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


def run_study(
    sediments: list[Sediment] | None = None,
    *,
    seed: int = 0,
    sources: int = 5,
    dc: float = 0.05,
    progress: bool = False,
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
    progress : bool
        Show a progress bar over the sediments.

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
        radii); the one-line message starts with the sediment's name and size.
    """
    sediments = default_sediments() if sediments is None else list(sediments)
    seeds = np.random.SeedSequence(seed).spawn(len(sediments))
    out = StudyResult(sediments=sediments, seed=seed)
    bar = tqdm(sediments, desc="study", unit="sediment", disable=not progress)
    for i, (sed, ss) in enumerate(zip(bar, seeds)):
        bar.set_postfix_str(sed.name)
        try:
            one = study_sediment(sed, ss, sources=sources, dc=dc, finite=i == 0)
        except ValueError as exc:  # e.g. too few grains for a wide distribution's largest ones
            raise ValueError(f"sediment {sed.name} ({sed.n} grains): {exc}") from exc
        out.add_row(one["row"])
        out.curves[sed.name] = one["curve"]
        out.curves_no_rings[sed.name] = one["curve_no_rings"]
        out.throat_radii[sed.name] = one["throat_radii"]
        if i == 0:
            out.periodic_summary_first = one["summary"]
            out.finite_curve = one["finite_curve"]
            out.finite_summary = one["finite_summary"]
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

    def __post_init__(self) -> None:
        if not isinstance(self.full, (bool, np.bool_)):
            raise TypeError(f"--full must be true or false, got {type(self.full).__name__} {self.full!r}")
        object.__setattr__(self, "full", bool(self.full))
        object.__setattr__(self, "seed", _study_int("seed", self.seed, 0, " (seeds are non-negative integers)"))
        object.__setattr__(self, "sources", _study_int("sources", self.sources, 1))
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


def study_job(config: StudyConfig | Mapping[str, Any], *, progress: bool = False) -> StudyResult:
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

    Returns
    -------
    StudyResult

    Notes
    -----
    Cost: :func:`run_study` of :meth:`StudyConfig.sediments`, about 5-10 s CPU
    per 2,000-grain sediment (about a minute for the quick set on two cores).
    """
    if not isinstance(config, StudyConfig):
        config = StudyConfig.from_options(config)
    t0 = time.perf_counter()
    out = run_study(config.sediments(), seed=config.seed, sources=config.sources, dc=config.dc, progress=progress)
    out.full = config.full
    out.seconds = time.perf_counter() - t0
    return out


# -- comparison with the paper ------------------------------------------------------------------


def compare_value(poregas: float, paper: float | tuple[float, float]) -> tuple[float, float]:
    """Difference and relative difference of ``poregas`` from a published value or band.

    For a band ``(low, high)`` the difference is measured from the nearer edge
    (zero inside the band) and made relative to that edge.

    Returns
    -------
    difference, relative_difference : float
        ``poregas - paper`` and that over ``paper`` (NaN if ``poregas`` is NaN).

    Examples
    --------
    >>> compare_value(2.4, 2.0)
    (0.4, 0.2)
    >>> compare_value(3.6, (2.0, 3.0))
    (0.6, 0.2)
    >>> compare_value(2.5, (2.0, 3.0))
    (0.0, 0.0)
    """
    x = float(poregas)
    if isinstance(paper, tuple):
        low, high = paper
        ref = low if x < low else high if x > high else x
    else:
        ref = float(paper)
    diff = x - ref
    rel = diff / ref if ref != 0 else (0.0 if diff == 0 else np.inf)
    return _sig(diff, 4), _sig(rel, 3)


def _comparison(claim: PaperClaim, sediment: str, poregas: float, quantity: str | None = None,
                paper=None, source: str | None = None, reasons: tuple[str, str] | None = None) -> dict:
    """One comparison row (the keys of :func:`compare_with_paper`)."""
    paper = claim.value if paper is None else paper
    diff, rel = compare_value(poregas, paper)
    flagged = bool(np.isfinite(rel) and abs(rel) > FLAG_RELATIVE) or not np.isfinite(poregas)
    high, low = reasons if reasons is not None else (claim.reason_high, claim.reason_low)
    reason = ""
    if not np.isfinite(poregas):
        reason = "poregas did not reach it (no threshold in the schedule)"
    elif flagged:
        reason = high if diff > 0 else low
    return {
        "quantity": quantity or claim.quantity,
        "sediment": sediment,
        "paper": list(paper) if isinstance(paper, tuple) else paper,
        "poregas": _sig(poregas, 4),
        "difference": diff,
        "relative_difference": rel,
        "flagged": flagged,
        "likely_reason": reason,
        "source": source or claim.source,
    }


def _label(table: dict, i: int) -> str:
    return f"{table['sediment'][i]} (S0 {float(table['trask_sorting'][i]):.2f})"


_SW_LABELS = {
    "sw_irreducible_pores": "pore water only",
    "sw_irreducible_with_rings": "with pendular rings",
}
#: likely reasons (poregas above, below the paper) per Sw column
_SW_REASONS = {
    "sw_irreducible_pores": (_TRAPPING, _PORES_LOW),
    "sw_irreducible_with_rings": (_RINGS_HIGH, _TRAPPING),
}


def _sw_comparisons(table: dict, rows: range) -> list[dict]:
    """Sw_irr of the equal-sphere pack against 16.75 % and of the sorted ones (mean) against 19 %."""
    out = []
    std = np.asarray(table["std_radius"], float)
    mono = [i for i in rows if std[i] == 0]
    sorted_ = [i for i in rows if std[i] > 0]
    for col, label in _SW_LABELS.items():
        if col not in table:
            continue
        sw = np.asarray(table[col], float)
        at = ""
        if col == "sw_irreducible_with_rings" and "c_irreducible" in table:
            at = f" at C = {float(table['c_irreducible'][0]):g}"
        quantity = f"irreducible water saturation Sw_irr, {label}{at}"
        for i in mono:
            out.append(_comparison(paper_claim("sw_irr_mono"), _label(table, i), sw[i], quantity,
                                   reasons=_SW_REASONS[col]))
        if sorted_:
            names = ", ".join(table["sediment"][i] for i in sorted_)
            out.append(_comparison(paper_claim("sw_irr_sorted"), f"mean of {names}",
                                   float(np.mean(sw[sorted_])), quantity, reasons=_SW_REASONS[col]))
    return out


def _table1_comparisons(table: dict, i: int) -> list[dict]:
    """A Table 1 row's published porosity and S0 against the pack's."""
    out = []
    pack = table["paper_pack"][i]
    jammed_target = bool(table.get("jammed", [False] * (i + 1))[i]) and np.isfinite(
        float(table.get("porosity_target", [np.nan] * (i + 1))[i]))
    porosity = "porosity (jammed: the target is denser than these grains jam)" if jammed_target else "porosity"
    for col, paper_col, quantity in (("porosity", "paper_porosity", porosity),
                                     ("trask_sorting", "paper_sorting", "Trask sorting S0 = sqrt(d75/d25)")):
        claim = PaperClaim(col, quantity, f"pack {pack}", float(table[paper_col][i]), "Table 1",
                           *_TABLE1_REASON[col])
        out.append(_comparison(claim, _label(table, i), float(table[col][i])))
    return out


def _pack57_comparisons(table: dict, i: int) -> list[dict]:
    med = float(table["median_throat_radius"][i])
    return [
        _comparison(paper_claim("pack57_median_throat"), _label(table, i), med),
        _comparison(paper_claim("pack57_median_c"), _label(table, i), float(critical_curvature(med, 1.0))),
        _comparison(paper_claim("pack57_threshold"), _label(table, i), float(table["threshold_curvature"][i])),
    ]


def compare_with_paper(table: dict) -> list[dict]:
    """Each number the paper publishes against the study's, with the difference.

    A pure function of the study table (:attr:`StudyResult.table`, one list per
    column): for every sediment, its threshold curvature against the paper's
    band for its sorting class (S0 < 1.1: 5-6; S0 > 1.2: 2-3; none between) and
    its fraction of throats open at the threshold against 50 %; the equal-sphere
    pack's irreducible water saturation against 16.75 % and the mean of the
    sorted ones against 19 % (each Sw column present); for a sediment that
    models a Table 1 pack, its porosity and S0 against the published ones; for
    pack 57, its median throat radius (0.51), that throat's Eq. 1 curvature
    (2.3) and its threshold curvature (2.3).

    Parameters
    ----------
    table : dict of str -> sequence
        Columns ``sediment``, ``trask_sorting``, ``std_radius``,
        ``threshold_curvature``, ``throats_open_at_threshold``, one or both Sw
        columns (``sw_irreducible_pores``, ``sw_irreducible_with_rings`` with
        ``c_irreducible``) and, optionally, ``paper_pack`` with
        ``paper_porosity``, ``paper_sorting`` and ``median_throat_radius``.

    Returns
    -------
    list of dict
        Keys ``quantity``, ``sediment``, ``paper`` (a number, or ``[low, high]``
        for a band), ``poregas``, ``difference`` (poregas - paper, from the
        nearer edge of a band, 0 inside it), ``relative_difference``,
        ``flagged`` (``|relative_difference| >`` :data:`FLAG_RELATIVE`, or
        poregas has no value), ``likely_reason`` (empty unless flagged) and
        ``source`` (where the paper says it).
    """
    rows = range(len(table["sediment"]))
    s0 = np.asarray(table["trask_sorting"], float)
    ct = np.asarray(table["threshold_curvature"], float)
    out = []
    for i in rows:
        if s0[i] < 1.1:
            out.append(_comparison(paper_claim("threshold_well_sorted"), _label(table, i), ct[i]))
        elif s0[i] > 1.2:
            out.append(_comparison(paper_claim("threshold_sorted"), _label(table, i), ct[i]))
    for i in rows:
        out.append(_comparison(paper_claim("open_fraction"), _label(table, i),
                               float(table["throats_open_at_threshold"][i])))
    out += _sw_comparisons(table, rows)
    packs = [str(p) for p in table.get("paper_pack", [""] * len(rows))]
    for i in rows:
        if packs[i]:
            out += _table1_comparisons(table, i)
    for i in rows:
        if packs[i] == "57":
            out += _pack57_comparisons(table, i)
    return out


_SAME_DISTRIBUTION = 0.03  # relative tolerance on mean and std: Table 1's pairs (e.g. 52/53: std 0.91, 0.89)


def _distribution_groups(mean: np.ndarray, std: np.ndarray) -> list[list[int]]:
    """Rows whose distribution mean and std agree within :data:`_SAME_DISTRIBUTION` (first row of a group
    is its reference), in order of first appearance."""
    groups: list[list[int]] = []
    for i in range(mean.size):
        for g in groups:
            m0, s0 = mean[g[0]], std[g[0]]
            if abs(mean[i] - m0) <= _SAME_DISTRIBUTION * m0 and abs(std[i] - s0) <= _SAME_DISTRIBUTION * max(s0, 1e-12):
                g.append(i)
                break
        else:
            groups.append([i])
    return groups


def _span(values) -> str:
    lo, hi = float(min(values)), float(max(values))
    return f"{lo:g}" if lo == hi else f"{lo:g}-{hi:g}"


def porosity_effect(table: dict) -> list[dict]:
    """Sediments of one grain-size distribution packed at different porosities, side by side.

    Rows of ``table`` are grouped by the mean and std of the distribution they
    were drawn from (``mean_radius_target``, ``std_target``; the pack's own
    ``mean_radius``, ``std_radius`` when those are absent), equal within 3 %
    (Table 1's pairs such as 52/53 differ by that much); every group with more
    than one porosity gives its rows, sorted by porosity.

    Returns
    -------
    list of dict
        Keys ``group`` (the distribution and its Table 1 packs), ``sediment``,
        ``porosity_target`` (NaN: none), ``jammed``, ``porosity``,
        ``threshold_curvature`` and every Sw column of the table.
    """
    n = len(table["sediment"])
    mean = np.asarray(table.get("mean_radius_target", table["mean_radius"]), float)
    std = np.asarray(table.get("std_target", table["std_radius"]), float)
    packs = [str(p) for p in table.get("paper_pack", [""] * n)]
    jammed = table.get("jammed", [not np.isfinite(float(t)) for t in table["porosity_target"]])
    sw_cols = [c for c in (*_SW_LABELS, "c_irreducible", "sw_irreducible_no_rings") if c in table]
    out = []
    for idx in _distribution_groups(mean, std):
        if len({round(float(table["porosity"][i]), 3) for i in idx}) < 2:
            continue
        names = [packs[i] for i in idx if packs[i]]
        group = (f"truncated normal, mean {_span(mean[idx])}, std {_span(std[idx])}"
                 + (f" (Table 1 packs {', '.join(names)})" if names else ""))
        for i in sorted(idx, key=lambda k: float(table["porosity"][k])):
            out.append({
                "group": group,
                "sediment": table["sediment"][i],
                "porosity_target": table["porosity_target"][i],
                "jammed": bool(jammed[i]),
                "porosity": table["porosity"][i],
                "threshold_curvature": table["threshold_curvature"][i],
                **{c: table[c][i] for c in sw_cols},
            })
    return out
