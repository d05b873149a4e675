"""The drainage examples run end to end on small packs (so they cannot rot)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _load(name: str):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize("name, n, figures", [
    ("drainage_sorting", 600, ["fig7_drainage_curves.png", "fig8_throat_cdf.png", "fig9_interfaces.png"]),
    ("drainage_boundary", 300, ["boundary_effect.png"]),
    ("drainage_rings", 300, ["rings_drainage.png", "rings_interfaces.png"]),
])
def test_example_runs_and_writes_its_figures(name, n, figures, tmp_path):
    # (a wide lognormal pack needs a few hundred grains for its largest grains to fit the periodic cell)
    results = _load(name).main(["--n", str(n), "--out", str(tmp_path)])
    for fig in figures:
        assert (tmp_path / fig).stat().st_size > 1000
    for res in results.values():
        assert np.isfinite(res.threshold_curvature) and 0 < res.sw_irreducible < 1
