"""The pack's figures: axes labelled with units, a title that names the pack."""

from __future__ import annotations

import pytest

from poregas.packing.generate import generate_packing
from poregas.plots.packing import packing_view_figure


@pytest.mark.parametrize("dim", [2, 3])
def test_packing_view_has_axis_labels_with_units_and_a_title_with_n_porosity_and_sorting(dim):
    pack = generate_packing(150, dim=dim, seed=1)
    ax = packing_view_figure(pack).axes[0]
    assert ax.get_xlabel() == "x (length unit of the radii)"
    assert ax.get_ylabel() == "y (length unit of the radii)"
    title = ax.get_title()
    assert f"N = {pack.n}" in title and f"porosity = {pack.porosity:.4f}" in title
    assert f"S0 = {pack.trask_sorting:.3f}" in title


def _drawn(fig):
    """Centres and radii of the circles drawn, sorted."""
    paths = fig.axes[0].collections[0].get_paths()
    lo = [p.vertices.min(axis=0) for p in paths]
    hi = [p.vertices.max(axis=0) for p in paths]
    rows = [(*(0.5 * (a + b)).tolist(), float(b[0] - a[0]) / 2) for a, b in zip(lo, hi)]
    return sorted((round(x, 9), round(y, 9), round(r, 9)) for x, y, r in rows)


@pytest.mark.parametrize("periodic, copies", [([True, True], [(4.1, 2.0), (2.0, 4.1)]), ([True, False], [(4.1, 2.0)]),
                                              ([False, False], [])])
def test_packing_view_draws_the_copies_that_reach_into_the_cell_along_periodic_axes_only(periodic, copies):
    from poregas.packing import Box, Packing

    grains = [(0.1, 2.0), (2.0, 0.1)]
    pack = Packing(grains, [0.3, 0.3], Box([4.0, 4.0], periodic=periodic))
    want = sorted((x, y, 0.3) for x, y in grains + copies)
    assert _drawn(packing_view_figure(pack)) == want
