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
