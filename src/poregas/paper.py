"""The paper's published numbers and how a study's numbers compare with them.

:data:`PAPER_CLAIMS` holds each number the paper publishes that a study can be
checked against (Table 1 itself is :data:`poregas.packing.distributions.TABLE1`),
each with where the paper says it and the likely reason for a difference either
way. :func:`compare_with_paper` turns a study table (:class:`poregas.study.StudyResult`
``.table``) into paper / poregas / difference rows and flags those more than
:data:`FLAG_RELATIVE` apart; :func:`porosity_effect` sets packs of one distribution
at different porosities side by side.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .network.geometry import critical_curvature


def significant(x, digits: int = 6):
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

#: relative difference from the paper above which a comparison is flagged
FLAG_RELATIVE = 0.10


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
    return significant(diff, 4), significant(rel, 3)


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
        "poregas": significant(poregas, 4),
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
