"""Every script in ``examples/`` runs end to end in its ``--quick`` mode and writes plausible outputs.

Each example is loaded from its file and its ``main(["--quick", "--out", tmp])``
called in-process, so the scripts cannot rot; the checks are the outputs the
docstring promises plus bounds that hold for any realisation of the quick case.
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

from poregas.io import read_csv

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _run(name: str, out: Path, *extra: str):
    """Load ``examples/<name>.py`` as a module and call its ``main`` in quick mode."""
    spec = importlib.util.spec_from_file_location(f"example_{name}", EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.main(["--quick", "--out", str(out), *extra])


def _figures_written(out: Path, names: list[str]) -> None:
    for name in names:
        assert (out / name).stat().st_size > 1000, name


def test_every_example_script_has_a_test_here():
    tested = {"make_packing", "drainage_sorting", "drainage_boundary", "drainage_rings", "pqs_fracture2d",
              "pqs_finney75", "pqs_throat3", "couple_triangular", "couple_finney"}
    assert {p.stem for p in EXAMPLES.glob("*.py")} == tested


def test_make_packing_quick_writes_two_jammed_packs_and_their_figure(tmp_path):
    stats = _run("make_packing", tmp_path)
    assert (tmp_path / "packing.png").stat().st_size > 10_000  # 150 disks drawn, and a histogram
    assert (tmp_path / "disks.xyr").exists() and (tmp_path / "spheres.xyzr").exists()
    assert json.loads((tmp_path / "stats.json").read_text())["spheres_3d"]["n"] == 200
    assert stats["disks_2d"]["n"] == 150 and stats["spheres_3d"]["n"] == 200
    for st in stats.values():
        assert st["max_overlap"] < 1e-3
    # a jammed random pack lies between random loose and random close packing: sphere fractions 0.55-0.70
    # (a narrow lognormal packs a little denser than equal spheres), disks 0.80-0.90
    assert 0.30 < stats["spheres_3d"]["porosity"] < 0.45
    assert 0.10 < stats["disks_2d"]["porosity"] < 0.20


@pytest.mark.parametrize("name, figures", [
    ("drainage_sorting", ["fig7_drainage_curves.png", "fig8_throat_cdf.png", "fig9_interfaces.png"]),
    ("drainage_boundary", ["boundary_effect.png"]),
    ("drainage_rings", ["rings_drainage.png", "rings_interfaces.png"]),
])
def test_drainage_example_quick_writes_its_figures_and_finite_thresholds(name, figures, tmp_path):
    results = _run(name, tmp_path)
    _figures_written(tmp_path, figures)
    for res in results.values():
        assert np.isfinite(res.threshold_curvature) and res.threshold_curvature > 0
        assert 0 < res.sw_irreducible < 1
        assert np.all(np.diff(res.curve["sw"]) <= 0)  # drainage never adds water


def test_pqs_fracture2d_quick_has_one_haines_jump_per_throat_past_two_over_g(tmp_path):
    assert _run("pqs_fracture2d", tmp_path) == 0
    _figures_written(tmp_path, ["fig11_drainage.png", "fig11_imbibition.png", "fig12_curve.png"])
    curve = read_csv(tmp_path / "pqs.csv")
    drainage = curve["cycle"] == "drainage"
    jumps = curve["curvature"][drainage & (np.char.find(curve["event"], "haines") >= 0)]
    assert len(jumps) == 3
    # --quick: dx = 0.05, steps of 0.5; each jump at the first step past the throat's exact entry 2R/g,
    # late by at most the level set's one-cell narrowing (1.5 dx / g) and one step
    for c, g in zip(jumps, (0.6, 0.45, 0.3), strict=True):
        assert 2 / g <= c <= 2 / (g - 1.5 * 0.05) + 0.5
    assert np.all((curve["sw"] >= 0) & (curve["sw"] <= 1))


def test_pqs_finney75_quick_percolates_and_writes_figures_and_vtk(tmp_path):
    assert _run("pqs_finney75", tmp_path) == 0
    _figures_written(tmp_path, ["fig13a.png", "fig13c.png", "fig14_curve.png"])
    assert (tmp_path / "psi.vti").stat().st_size > 25**3
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["grid"] == [25, 25, 25] and s["dx"] == pytest.approx(0.32)
    # drainage ends at C = 4 (--quick), past percolation; gas leaves water behind and imbibition refills
    assert 1.5 <= s["entry_curvature"] <= 4.0
    assert 0 < s["sw_end_drainage"] < s["sw_final"] <= 1


def test_pqs_throat3_quick_brackets_the_entry_of_three_touching_spheres_near_mayer_stowe_princen(tmp_path):
    assert _run("pqs_throat3", tmp_path) == 0
    _figures_written(tmp_path, ["throat3_convergence.png"])
    row = read_csv(tmp_path / "throat3_convergence.csv")
    assert list(row["cells"]) == [4.0]
    # MS-P (a prism of three touching cylinders) 11.32, inscribed circle 2R/r = 12.93. At 4 cells per
    # inscribed radius (measured bracket (11.12, 11.38] with fine steps of 2 %) the entry is within 5 % of
    # MS-P and below the inscribed-circle bound, as tests/levelset/test_throats.py asserts at 1 % steps
    c_below, c_pqs, c_ins = row["c_below"][0], row["c_pqs"][0], row["c_inscribed"][0]
    assert c_ins == pytest.approx(2 / (2 / np.sqrt(3) - 1), rel=1e-9)  # the CSV keeps 10 digits
    assert c_below < c_pqs < c_ins
    assert c_pqs == pytest.approx(11.32, rel=0.05)


@pytest.mark.parametrize("name, figures", [("couple_triangular", ["fig22_snapshots.png", "fig23_curves.png"]),
                                           ("couple_finney", ["fig24_snapshots.png", "fig25_curves.png"])])
def test_couple_example_quick_writes_both_runs_and_only_the_coupled_grains_move(name, figures, tmp_path):
    assert _run(name, tmp_path) == 0
    _figures_written(tmp_path, figures + ["coupled/couple.gif", "coupled/couple_curve.png"])
    table = json.loads((tmp_path / "comparison.json").read_text())
    assert table["stationary"]["grains_moved"] == 0 and table["stationary"]["max_displacement"] == 0
    assert table["coupled"]["grains_moved"] > 0
    for run in ("stationary", "coupled"):
        curve = read_csv(tmp_path / run / "couple.csv")
        assert np.all((curve["sw"] >= 0) & (curve["sw"] <= 1))
        # no grain moves more than C_move R per step (4 r (1 - r) <= 1; R = 1)
        c_move = 0.2 if name == "couple_triangular" else 0.1
        assert np.all(curve["max_displacement"] <= c_move + 1e-12)
    if name == "couple_triangular":
        # stationary lattice throats (g = 0.18 R) are entered no earlier than the exact 2R/g and, at dx = 0.06,
        # no later than the level set's one-cell narrowing allows (2R/(g - 1.5 dx)) plus one step of 1.5
        c = json.loads((tmp_path / "stationary" / "summary.json").read_text())["entry_c"]
        assert c is not None and 2 / 0.18 <= c <= 2 / (0.18 - 1.5 * 0.06) + 1.5
