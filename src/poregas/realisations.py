"""Statistics over the realisations of a study's sediment: one table row of means and spreads, one C-Sw band."""

from __future__ import annotations

import numpy as np

from .paper import significant

__all__ = ["SPREAD_COLUMNS", "curve_spread", "mean_row"]

#: columns that a study of several realisations per sediment also gives as a sample standard deviation
#: (``<column>_sd``); the other numeric columns are realisation means, flags true only if true in all
SPREAD_COLUMNS = ("porosity", "trask_sorting", "threshold_curvature", "wrap_curvature", "sw_irreducible_pores",
                  "sw_irreducible_with_rings", "c_irreducible", "sw_irreducible_no_rings")


def mean_row(rows: list[dict]) -> dict:
    """One table row of several realisations of a sediment.

    Numeric columns are means (NaN if any realisation's is NaN), with the
    sample standard deviation (ddof 1) of :data:`SPREAD_COLUMNS` as
    ``<column>_sd`` beside them; flags are true only if true in every row;
    text is the first row's; ``realisations`` counts the rows. Floats to 6
    significant digits, as :func:`study_sediment`'s rows.

    Examples
    --------
    >>> row = mean_row([{"sediment": "a", "jammed": True, "porosity": 0.36},
    ...                 {"sediment": "a", "jammed": False, "porosity": 0.38}])
    >>> row["sediment"], row["jammed"], row["porosity"], row["porosity_sd"], row["realisations"]
    ('a', False, 0.37, 0.0141421, 2)
    """
    out: dict = {}
    for key in rows[0]:
        values = [r[key] for r in rows]
        if isinstance(values[0], (bool, np.bool_)):
            out[key] = all(bool(v) for v in values)
        elif isinstance(values[0], str):
            out[key] = values[0]
        else:
            x = np.asarray(values, float)
            out[key] = significant(float(np.mean(x)))
            if key in SPREAD_COLUMNS:
                out[f"{key}_sd"] = significant(float(np.std(x, ddof=1)))
    out["realisations"] = len(rows)
    return out


def curve_spread(curves: list[dict]) -> dict:
    """Mean and sample standard deviation of Sw over drainage curves: :func:`poregas.sweep.aggregate.band` (the
    sweeps' band) as the columns ``curvature, sw_mean, sw_std``."""
    from .sweep.aggregate import band

    c, mean, std = band(curves)
    return {"curvature": c, "sw_mean": mean, "sw_std": std}
