"""The default main job (``poregas study``): sorting versus drainage, as in the paper's Table 1 and Fig. 7-10.

A study packs a set of model sediments of increasing sorting, extracts the
periodic (infinite-acting) network of each, drains it with and without
pendular-ring connectivity and, for the first sediment, also drains a finite
sub-box network so the boundary effect shows. Everything a report needs is
returned as plain tables; :mod:`poregas.plots.study` draws the figures.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from tqdm.auto import tqdm

from .drainage import drain
from .network import extract_network
from .packing import generate_packing, make_distribution


@dataclass(frozen=True)
class Sediment:
    """One model sediment of a study: a name, a grain-size distribution and a size."""

    name: str
    n: int
    distribution: str
    mean_radius: float
    std: float


def default_sediments(full: bool = False) -> list[Sediment]:
    """The sediments of the default study.

    The quick set (``full=False``) uses 2,000 grains a pack so the whole study runs
    in a few minutes on two cores; ``full=True`` uses the paper's 5,000-7,000 grains
    and its Table 1 distributions (truncated normal, mean radius and standard deviation
    as published).
    """
    if full:
        rows = [("mono", 5000, 2.0, 0.0), ("39", 5000, 2.19, 0.07), ("48", 6000, 2.01, 0.66),
                ("52", 6000, 1.85, 0.91), ("61", 7000, 1.77, 1.00)]
    else:
        rows = [("mono", 2000, 1.0, 0.0), ("S0~1.02", 2000, 1.0, 0.032), ("S0~1.11", 2000, 1.0, 0.15),
                ("S0~1.25", 2000, 1.0, 0.33), ("S0~1.45", 2000, 1.0, 0.49)]
    return [Sediment(name, n, "mono" if s == 0 else "normal", m, s) for name, n, m, s in rows]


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
    """

    table: dict[str, list] = field(default_factory=dict)
    curves: dict[str, dict] = field(default_factory=dict)
    curves_no_rings: dict[str, dict] = field(default_factory=dict)
    throat_radii: dict[str, np.ndarray] = field(default_factory=dict)
    regimes: dict[str, np.ndarray] = field(default_factory=dict)
    finite_curve: dict = field(default_factory=dict)
    finite_summary: dict = field(default_factory=dict)
    periodic_summary_first: dict = field(default_factory=dict)

    def add_row(self, row: dict) -> None:
        for k, v in row.items():
            self.table.setdefault(k, []).append(v)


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
        Seeds every pack (``seed + i``) and the drainage sources.
    sources : int
        Gas source pores per drainage.
    dc : float
        Dimensionless curvature step of the drainage schedule.
    progress : bool
        Show a progress bar over the sediments.
    """
    sediments = default_sediments() if sediments is None else sediments
    out = StudyResult()
    bar = tqdm(sediments, desc="study", unit="sediment", disable=not progress)
    for i, sed in enumerate(bar):
        bar.set_postfix_str(f"{sed.name}: pack")
        dist = make_distribution(sed.distribution, mean_radius=sed.mean_radius, std=sed.std if sed.std else None)
        rng = np.random.default_rng(seed + i)
        pack = generate_packing(sed.n, radii=dist.sample(sed.n, rng), seed=seed + i)
        bar.set_postfix_str(f"{sed.name}: network")
        net = extract_network(pack)
        bar.set_postfix_str(f"{sed.name}: drain")
        res = drain(net, sources=sources, seed=seed, dc=dc)
        dry = drain(net, sources=sources, seed=seed, dc=dc, rings=False)
        stats = pack.stats()
        out.add_row(
            {
                "sediment": sed.name,
                "n": stats["n"],
                "mean_radius": stats["mean_radius"],
                "std_radius": stats["std_radius"],
                "porosity": stats["porosity"],
                "trask_sorting": stats["trask_sorting"],
                "max_overlap": stats["max_overlap"],
                "n_pores": net.n_pores,
                "negative_pores": int(np.count_nonzero(net.pore_volume < 0)),
                "threshold_curvature": res.threshold_curvature,
                "wrap_curvature": res.wrap_curvature,
                "median_throat_c_crit": float(np.median(net.throat_c_crit)),
                "throats_open_at_threshold": res.throats_open_at_threshold,
                "throats_invaded_at_threshold": res.throats_invaded_at_threshold,
                "sw_irreducible": res.sw_irreducible,
                "sw_irreducible_no_rings": dry.sw_irreducible,
            }
        )
        out.curves[sed.name] = res.curve
        out.curves_no_rings[sed.name] = dry.curve
        out.throat_radii[sed.name] = net.throat_r_inscribed / net.r_avg
        if i == 0:
            out.periodic_summary_first = res.summary()
            half = pack.box.lengths / 2
            quarter = pack.box.lengths * 0.35
            bounds = np.column_stack([half - quarter, half + quarter]).reshape(-1)
            fin = extract_network(pack, sub_box=tuple(bounds))
            fres = drain(fin, inlet="x-", outlet="x+", dc=dc)
            out.finite_curve = fres.curve
            out.finite_summary = fres.summary()
    return out
