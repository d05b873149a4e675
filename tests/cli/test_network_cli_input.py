"""``poregas network`` / ``poregas drain`` input rules: finite packs, sub-boxes outside the cell, overlaps, degenerate grains."""

from __future__ import annotations

import numpy as np
import pytest

from poregas.cli.main import main
from poregas.packing import Packing, generate_packing, write_packing
from poregas.packing.known import finney_pack


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("packs")
    write_packing(d / "finney.xyzr", finney_pack())
    write_packing(d / "mono.xyzr", generate_packing(n=250, distribution="mono", seed=3))
    grid = np.stack(np.meshgrid(np.arange(8.0), np.arange(5.0), indexing="ij"), -1).reshape(-1, 2) * 1.5
    flat = Packing.finite(np.column_stack([grid, np.zeros(40)]), np.full(40, 0.3))
    write_packing(d / "flat.xyzr", flat)
    (d / "overlap.xyzr").write_text("# box: 10 10 10\n1 1 1 1\n5 5 5 1\n1.3 1 1 1\n")
    return d


def _run(capsys, *argv) -> tuple[int, str]:
    code = main(list(argv) + ["--quiet", "--no-plots"])
    return code, capsys.readouterr().err


@pytest.mark.parametrize("command", ["network", "drain"])
def test_a_finite_pack_without_sub_box_is_refused_with_a_sub_box_to_use(files, tmp_path, capsys, command):
    code, err = _run(capsys, command, str(files / "finney.xyzr"), "--out", str(tmp_path / "o"))
    assert code == 2 and err.count("\n") == 1
    assert "finney.xyzr: a finite pack (no periodic box) needs --sub-box inside it" in err
    assert "e.g. --sub-box -8.19 8.12 -8 7.74 -8.12 8.03" in err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("command", ["network", "drain"])
def test_a_sub_box_wholly_outside_the_periodic_cell_is_refused(files, tmp_path, capsys, command):
    code, err = _run(capsys, command, str(files / "mono.xyzr"), "--sub-box", "40", "45", "1", "6", "1", "6",
                     "--out", str(tmp_path / "o"))
    assert code == 2 and err.count("\n") == 1
    assert "mono.xyzr: --sub-box 40 45 1 6 1 6 lies outside the periodic cell [0, " in err
    assert "a sub-box must intersect the cell (it may reach beyond it), e.g. --sub-box " in err


def test_a_sub_box_reaching_past_a_finite_pack_is_refused(files, tmp_path, capsys):
    code, err = _run(capsys, "drain", str(files / "finney.xyzr"), "--sub-box", "-12", "12", "-12", "12", "-12", "12",
                     "--out", str(tmp_path / "o"))
    assert code == 2 and "--sub-box -12 12 -12 12 -12 12 reaches outside the pack: its corner" in err


def test_overlapping_grains_are_refused_with_their_lines(files, tmp_path, capsys):
    code, err = _run(capsys, "network", str(files / "overlap.xyzr"), "--out", str(tmp_path / "o"))
    assert code == 2 and err.count("\n") == 1
    assert "overlap.xyzr: line 2 and line 4 overlap by 170.0% of the smaller radius" in err


def test_coplanar_grains_are_one_line(files, tmp_path, capsys):
    code, err = _run(capsys, "network", str(files / "flat.xyzr"), "--sub-box", "2", "8", "2", "5", "-1", "1",
                     "--out", str(tmp_path / "o"))
    assert code == 2 and err.count("\n") == 1
    assert "flat.xyzr: the 40 grain centres are degenerate (all on a plane or a line, or too few); Qhull says: QH" in err
