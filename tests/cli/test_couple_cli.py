"""``poregas couple``: the files it promises, their columns, resume, and one-line refusals."""

import json

import numpy as np
import pytest

from poregas.cli.main import main
from poregas.io import read_csv

SMALL = ["--geometry", "triangular-offset", "--nx", "3", "--ny", "3", "--dx", "0.08", "--curvature-start", "4",
         "--dkappa", "1.5", "--kappa-max", "10", "--quiet"]


def test_couple_writes_curve_grains_summary_plots_animation_and_snapshots(tmp_path):
    out = tmp_path / "run"
    assert main(["couple", *SMALL, "--c-move", "0.05", "--out", str(out)]) == 0
    curve = read_csv(out / "couple.csv")
    assert list(curve.columns[:8]) == ["step", "curvature", "sw", "area_fluid_fluid", "area_fluid_solid", "components_w",
                                 "components_nw", "event"]
    assert np.allclose(curve["curvature"], [4.0, 5.5, 7.0, 8.5, 10.0])
    grains = read_csv(out / "grains.csv")
    assert list(grains.columns) == ["step", "grain", "x", "y", "moved"]
    s = json.loads((out / "summary.json").read_text())
    n = s["n_grains"]
    assert len(grains) == n * len(curve)
    assert s["grains_moved"] == len(set(grains["grain"][grains["moved"] == 1]))
    assert s["grains_moved"] > 0 and s["mean_displacement"] > 0
    assert {"entry_curvature", "sw_irreducible"} <= set(s)
    # no move exceeds C (4 r (1 - r) <= 1)
    assert np.all(np.asarray(curve["max_displacement"]) <= 0.05 + 1e-12)
    for name in ("couple_curve.png", "snapshots.png", "couple.gif", "psi.vti", "snapshots/phi_0000.vti"):
        assert (out / name).stat().st_size > 1000, name


def test_couple_stationary_moves_nothing_and_a_rerun_resumes_to_the_same_files(tmp_path):
    out = tmp_path / "still"
    args = ["couple", *SMALL, "--stationary", "--no-plots", "--no-vtk", "--out", str(out)]
    assert main(args) == 0
    first = (out / "couple.csv").read_bytes()
    assert json.loads((out / "summary.json").read_text())["grains_moved"] == 0
    assert main(args) == 0
    assert (out / "couple.csv").read_bytes() == first


@pytest.mark.parametrize("extra, words", [
    (["--c-move", "-1"], "--c-move"),
    (["--sub-box", "0", "1", "0", "1"], "--sub-box"),
    (["--curvature-start", "20"], "--kappa-max"),
])
def test_couple_refuses_bad_options_in_one_line(extra, words, tmp_path, capsys):
    try:
        code = main(["couple", *SMALL, *extra, "--out", str(tmp_path / "x")])
    except SystemExit as exc:  # refused by the option parser (after its usage lines)
        code = exc.code
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert code == 2 and err.startswith("poregas couple: error:") and words in err


def test_a_fresh_couple_run_removes_what_an_earlier_run_left_and_nothing_else(tmp_path, capsys):
    import shutil

    out = tmp_path / "run"
    base = ["couple", *SMALL[:-3], "--stationary", "--no-plots", "--out", str(out)]   # SMALL without --kappa-max
    assert main([*base, "--kappa-max", "10", "--quiet"]) == 0                      # 5 steps, snapshots 0..4
    assert (out / "snapshots" / "phi_0004.vti").is_file()
    shutil.rmtree(out / "checkpoint")                                            # as the refusal message suggests
    (out / "snapshots" / "mine.vti").write_bytes(b"mine")
    capsys.readouterr()
    assert main([*base, "--kappa-max", "7"]) == 0                                # 3 steps, afresh
    said = capsys.readouterr().out
    assert "a fresh run: removed" in said and "earlier couple run" in said
    snaps = sorted(p.name for p in (out / "snapshots").iterdir())
    assert snaps == ["mine.vti", "phi_0000.vti", "phi_0001.vti", "phi_0002.vti"]   # no stale phi_0003..4
    assert len(read_csv(out / "couple.csv")["step"]) == 3
