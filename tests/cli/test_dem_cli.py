"""``poregas dem triaxial``: the files it writes, their columns and keys, resume, and one-line refusals."""

from __future__ import annotations

import csv
import json

import pytest

from poregas.cli.main import main
from poregas.dem.triaxial import CURVE_COLUMNS
from poregas.io.vtk import read_pvd, read_vtp

_SMALL = ["--n", "70", "--axial-strain", "0.01", "--inertial-number", "5e-3", "--quiet"]


def _run(argv) -> int:
    try:
        return main(["dem", *argv])
    except SystemExit as e:
        return e.code


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory, seed_shift):
    out = tmp_path_factory.mktemp("dem") / "tri"
    code = _run(["triaxial", *_SMALL, "--seed", str(1 + seed_shift), "--vtk", "--out", str(out)])
    assert code == 0
    return out


def test_triaxial_writes_the_curve_summary_and_plots(run_dir):
    for name in ("triaxial.csv", "consolidation.csv", "summary.json", "deviator.png", "volumetric.png"):
        assert (run_dir / name).is_file(), name
    with open(run_dir / "triaxial.csv") as fh:
        rows = list(csv.reader(fh))
    assert tuple(rows[0][: len(CURVE_COLUMNS)]) == CURVE_COLUMNS
    assert len(rows) > 3 and float(rows[1][0]) == 0.0 and float(rows[-1][0]) >= 0.01
    s = json.loads((run_dir / "summary.json").read_text())
    for key in ("peak_friction_angle_deg", "residual_friction_angle_deg", "peak_deviator_stress", "n_grains", "steps",
                "seconds", "dt", "confining", "friction", "seed", "young", "density", "damping"):
        assert key in s, key
    assert s["n_grains"] == 70 and s["confining"] == 1e5 and s["friction"] == 0.5


def test_vtk_option_writes_a_grain_series_with_contacts(run_dir):
    frames = read_pvd(run_dir / "vtk" / "grains.pvd")
    assert len(frames) >= 2 and [t for t, _ in frames] == sorted(t for t, _ in frames)
    poly = read_vtp(frames[-1][1])
    assert poly.points.shape == (70, 3) and "radius" in poly.point_data and "normal_force" in poly.cell_data


def test_rerun_with_the_same_options_resumes_and_writes_the_same_curve(run_dir, seed_shift, capsys):
    before = (run_dir / "triaxial.csv").read_bytes()
    code = _run(["triaxial", *_SMALL[:-1], "--seed", str(1 + seed_shift), "--out", str(run_dir)])
    assert code == 0
    assert "resuming" in capsys.readouterr().out
    assert (run_dir / "triaxial.csv").read_bytes() == before


def test_other_options_on_the_same_out_are_refused_naming_out(run_dir, seed_shift, capsys):
    code = _run(["triaxial", *_SMALL, "--seed", str(1 + seed_shift), "--confining", "2e5", "--out", str(run_dir)])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and "--out" in err


@pytest.mark.parametrize("argv, message", [
    (["--confining", "0"], "--confining: must be a positive number, got 0.0"),
    (["--confining=-1e5"], "--confining: must be a positive number"),
    (["--friction=-0.1"], "--friction: must be a number >= 0, got -0.1"),
    (["--wall-friction=-0.1"], "--wall-friction: must be a number >= 0, got -0.1"),
    (["--consolidation-friction=-1"], "--consolidation-friction: must be a number >= 0, got -1.0"),
    (["--n", "10"], "--n: must be >= 64"),
    (["--dim", "2", "--n", "8"], "--n: must be >= 16"),
    (["--damping", "1"], "--damping: must be in [0, 1)"),
    (["--axial-strain", "0.9"], "--axial-strain: must be in (0, 0.5]"),
    (["--packing", "/no/such/file.xyzr"], "--packing: /no/such/file.xyzr"),
])
def test_bad_input_is_one_line_naming_the_option(tmp_path, capsys, argv, message):
    out = tmp_path / "bad"
    assert _run(["triaxial", *argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("poregas dem: error:") and message in err


def test_missing_test_name_is_refused_in_one_line(tmp_path, capsys):
    assert _run(["--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "triaxial" in err
