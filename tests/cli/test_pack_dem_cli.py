"""``poregas pack --method dem --friction MU``: a DEM-compacted pack whose stats name the method and coordination."""

from __future__ import annotations

import json

import pytest

from poregas.cli.main import main
from poregas.packing import read_packing


def _run(argv) -> int:
    try:
        return main(["pack", *argv])
    except SystemExit as e:
        return e.code


def test_dem_method_writes_a_frictional_pack_with_its_coordination(tmp_path, seed):
    out = tmp_path / "p"
    assert _run(["--n", "80", "--method", "dem", "--friction", "0.5", "--seed", str(seed(2)), "--out", str(out),
                 "--quiet"]) == 0
    stats = json.loads((out / "stats.json").read_text())
    assert stats["method"] == "dem" and stats["friction"] == 0.5
    assert 3.0 <= stats["coordination"] <= 6.0 and stats["porosity"] > 0.37
    pack = read_packing(out / "packing.xyzr")  # overlaps of ~1e-4 R pass the file's 5 % rule
    assert pack.n == 80 and pack.porosity == pytest.approx(stats["porosity"], abs=1e-9)
    assert "DEM-compacted" in (out / "packing.xyzr").read_text().splitlines()[0]


def test_default_method_is_jam_and_reports_no_coordination(tmp_path):
    out = tmp_path / "j"
    assert _run(["--n", "60", "--out", str(out), "--quiet"]) == 0
    stats = json.loads((out / "stats.json").read_text())
    assert stats["method"] == "jam" and stats["coordination"] is None


@pytest.mark.parametrize("argv, message", [
    (["--method", "dem"], "--method dem needs --friction MU"),
    (["--friction", "0.5"], "--friction applies to --method dem only"),
    (["--method", "dem", "--friction", "0.5", "--porosity", "0.4"], "--porosity does not apply to --method dem"),
])
def test_method_options_that_conflict_are_refused_in_one_line(tmp_path, capsys, argv, message):
    assert _run(["--n", "60", *argv, "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err
