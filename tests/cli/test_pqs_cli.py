"""``poregas pqs``: contract files, exact entry curvature on a coarse case, resume after Ctrl-C, clear errors."""

import json

import numpy as np
import pytest

from poregas.cli.main import main
from poregas.io import read_csv
from poregas.io.vtk import read_vti

CONTRACT_COLUMNS = ["step", "curvature", "sw", "area_fluid_fluid", "area_fluid_solid", "components_w",
                    "components_nw", "event"]
# a coarse two-disk gap: g = 0.5, 8 cells across it
GAP_ARGS = ["pqs", "--geometry", "gap2d", "--gap", "0.5", "--dx", "0.0625", "--curvature-start", "3.4",
            "--quiet"]


def test_gap2d_writes_the_contract_files_and_enters_near_two_over_g(tmp_path):
    out = tmp_path / "gap"
    assert main(GAP_ARGS + ["--dkappa", "0.2", "--out", str(out)]) == 0
    curve = read_csv(out / "pqs.csv")
    assert list(curve)[:8] == CONTRACT_COLUMNS
    summary = json.loads((out / "summary.json").read_text())
    assert summary["dx"] == pytest.approx(0.0625)
    # exact entry 2/g = 4; the level set sees the gap narrowed by about one cell (first-order
    # error), so 8 cells across the gap may enter up to 2/(g - 1.5 dx) = 4.8, plus one curvature step
    assert 4.0 <= summary["entry_curvature"] <= 2 / (0.5 - 1.5 * 0.0625) + 0.2
    assert summary["exact_entry_curvature"] == pytest.approx(4.0)
    # saturation falls through the Haines jump into the far pore, flagged as an event
    assert curve["sw"][-1] < 0.2 < curve["sw"][0]
    assert "haines" in curve["event"][-1] and "breakthrough" in curve["event"][-1]
    for name in ("pqs_curve.png", "interfaces_drainage.png", "psi.vti", "result.npz"):
        assert (out / name).stat().st_size > 0
    last = int(curve["step"][-1])
    img = read_vti(out / "snapshots" / f"phi_{last:04d}.vti")
    snap = np.load(out / "snapshots" / f"phi_{last:04d}.npz")["phi"]
    np.testing.assert_array_equal(img.fields["phi"], snap)
    assert img.fields["nonwetting"].sum() == np.sum((snap < 0) & (read_vti(out / "psi.vti").fields["psi"] < 0))


def _checkpoint_steps(path) -> int:
    try:
        with np.load(path, allow_pickle=False) as z:
            return len(json.loads(str(z["__checkpoint__"]))["state"]["rows"])
    except Exception:  # not written yet or being replaced
        return 0


def test_image_input_from_npy_enters_a_slit_at_two_over_w(tmp_path):
    # a channel of 12 pore voxels between grain walls, 2 voxels of grain each side
    img = np.ones((24, 16), dtype=np.uint8)
    img[:, 2:14] = 0
    np.save(tmp_path / "slit.npy", img)
    out = tmp_path / "img"
    assert main(["pqs", "--image", str(tmp_path / "slit.npy"), "--curvature-start", "0.12", "--dkappa", "0.01",
                 "--out", str(out), "--quiet", "--no-vtk"]) == 0
    s = json.loads((out / "summary.json").read_text())
    # straight slit of width w = 12 voxels: kappa = 2/w = 0.1667 per voxel; the level set narrows
    # the aperture by about one voxel at most (first-order error), plus one curvature step
    assert 2 / 12 <= s["entry_curvature"] <= 2 / (12 - 1.5) + 0.01
    assert s["dx"] == 1.0


@pytest.mark.parametrize("argv, message", [
    (["--geometry", "gap2d", "--gap", "0"], "gap"),
    (["--geometry", "gap2d", "--gap", "0.5", "--dx", "0.4"], "dx"),
    (["--packing", "/nonexistent/pack.xyzr"], "--packing"),
    (["--geometry", "slit2d", "--inlet", "q+"], "inlet"),
])
def test_bad_input_exits_2_with_a_message_naming_it(tmp_path, capsys, argv, message):
    rc = main(["pqs", *argv, "--out", str(tmp_path / "x"), "--quiet"])
    assert rc == 2
    assert message in capsys.readouterr().err


def test_grey_level_image_is_refused(tmp_path, capsys):
    np.save(tmp_path / "grey.npy", np.arange(16).reshape(4, 4))
    assert main(["pqs", "--image", str(tmp_path / "grey.npy"), "--out", str(tmp_path / "x"), "--quiet"]) == 2
    assert "not binary" in capsys.readouterr().err


def test_config_file_gives_the_same_options(tmp_path):
    cfg = tmp_path / "pqs.toml"
    cfg.write_text('geometry = "gap2d"\ngap = 0.5\ndx = 0.0625\ncurvature-start = 3.8\ndkappa = 0.4\nquiet = true\n')
    out = tmp_path / "cfg"
    assert main(["pqs", "--config", str(cfg), "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["params"]["gap"] == 0.5 and s["dkappa"] == pytest.approx(0.4)


@pytest.mark.slow  # the same runs as tests/test_examples.py, which runs by default
@pytest.mark.parametrize("script, outputs", [
    ("pqs_fracture2d.py", ["fig11_drainage.png", "fig12_curve.png", "pqs.csv"]),
    ("pqs_finney75.py", ["fig13a.png", "fig13c.png", "fig14_curve.png", "psi.vti", "summary.json"]),
])
def test_examples_run_and_make_their_figures(tmp_path, script, outputs):
    import pathlib
    import runpy

    path = pathlib.Path(__file__).resolve().parents[2] / "examples" / script
    module = runpy.run_path(str(path))
    assert module["main"](["--quick", "--out", str(tmp_path)]) == 0
    for name in outputs:
        assert (tmp_path / name).stat().st_size > 0


def test_fracture2d_drainage_shows_one_haines_jump_per_throat_near_two_over_g(tmp_path):
    out = tmp_path / "frac"
    assert main(["pqs", "--geometry", "fracture2d", "--dx", "0.025", "--dkappa", "0.1", "--curvature-start", "3.0",
                 "--kappa-max", "8.0", "--out", str(out), "--quiet", "--no-vtk"]) == 0
    curve = read_csv(out / "pqs.csv")
    jumps = [k for k, e in zip(curve["curvature"], curve["event"]) if "haines" in e]
    exact = [2 / 0.6, 2 / 0.45, 2 / 0.3]
    assert len(jumps) == 3
    # each jump at the first step past the throat's entry curvature, with the level set's
    # one-cell narrowing (<= 1.5 dx / g) and one step of 0.1
    for k, ke, g in zip(jumps, exact, (0.6, 0.45, 0.3)):
        assert ke <= k <= 2 / (g - 1.5 * 0.025) + 0.1


def test_packing_file_with_a_sub_box_is_the_two_disk_gap(tmp_path):
    from poregas.packing import Packing, write_packing

    write_packing(tmp_path / "disks.xyr", Packing.finite(np.array([[0.0, 1.25], [0.0, -1.25]]), np.ones(2)))
    out = tmp_path / "pack"
    assert main(["pqs", "--packing", str(tmp_path / "disks.xyr"), "--sub-box", "-1.5", "1.5", "-1.25", "1.25",
                 "--dx", "0.0625", "--curvature-start", "3.4", "--dkappa", "0.2", "--out", str(out), "--quiet",
                 "--no-vtk"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["geometry"] == "sub-box" and s["params"]["n_grains"] == 2
    assert 4.0 <= s["entry_curvature"] <= 2 / (0.5 - 1.5 * 0.0625) + 0.2


def _slit_image(tmp_path, name="slit.npy", bump=True):
    """A 12-voxel channel between grain walls; with ``bump``, a grain step near x- (not mirror-symmetric in x)."""
    img = np.ones((24, 16), dtype=np.uint8)
    img[:, 2:14] = 0
    if bump:
        img[3:7, 2:5] = 1
    np.save(tmp_path / name, img)
    return img


IMAGE_LADDER = ["--curvature-start", "0.12", "--dkappa", "0.01", "--no-vtk"]


def test_the_mirrored_image_into_the_same_out_is_refused_naming_out(tmp_path, capsys):
    img = _slit_image(tmp_path)
    np.save(tmp_path / "mirrored.npy", img[::-1])
    out = tmp_path / "run"
    base = IMAGE_LADDER + ["--kappa-max", "0.12", "--out", str(out), "--quiet"]
    assert main(["pqs", "--image", str(tmp_path / "slit.npy"), *base]) == 0
    before = (out / "pqs.csv").read_text()
    assert main(["pqs", "--image", str(tmp_path / "mirrored.npy"), *base]) == 2
    err = capsys.readouterr().err
    assert "belongs to another run" in err and f"use another --out or delete {out / 'checkpoint'}" in err
    assert len(err.strip().splitlines()) == 1
    assert (out / "pqs.csv").read_text() == before                 # the first run's outputs are untouched


def test_a_fresh_run_removes_what_an_earlier_pqs_run_left_and_a_resumed_one_keeps_it(tmp_path, capsys):
    import shutil

    _slit_image(tmp_path)
    out = tmp_path / "run"
    cmd = ["pqs", "--image", str(tmp_path / "slit.npy"), *IMAGE_LADDER, "--snapshot-every", "1", "--out", str(out)]
    assert main(cmd + ["--kappa-max", "0.16", "--quiet"]) == 0         # 5 steps
    assert (out / "snapshots" / "phi_0004.npz").is_file()
    shutil.rmtree(out / "checkpoint")                                  # as the refusal message suggests
    (out / "notes.txt").write_text("mine")
    (out / "snapshots" / "mine.npz").write_bytes(b"mine")
    capsys.readouterr()
    assert main(cmd + ["--kappa-max", "0.13"]) == 0                    # 2 steps, afresh
    said = capsys.readouterr().out
    assert "a fresh run: removed" in said and "earlier pqs run" in said
    snaps = sorted(p.name for p in (out / "snapshots").iterdir())
    assert snaps == ["mine.npz", "phi_0000.npz", "phi_0001.npz"]      # no stale phi_0002..4
    assert (out / "notes.txt").read_text() == "mine"
    assert len(read_csv(out / "pqs.csv")["step"]) == 2
    assert main(cmd + ["--kappa-max", "0.13"]) == 0                    # the same run again: resumes
    said = capsys.readouterr().out
    assert "resuming" in said and "removed" not in said
    assert sorted(p.name for p in (out / "snapshots").iterdir()) == snaps


def test_ctrl_c_exits_130_saying_rerun_and_the_rerun_ends_with_the_uninterrupted_table(tmp_path, capsys, monkeypatch):
    from poregas.levelset import pqs as pqs_module

    _slit_image(tmp_path)
    cmd = ["pqs", "--image", str(tmp_path / "slit.npy"), *IMAGE_LADDER, "--kappa-max", "0.15", "--quiet"]
    ref = tmp_path / "ref"
    assert main(cmd + ["--out", str(ref)]) == 0
    relax = pqs_module.relax
    calls = []

    def interrupted(*a, **k):
        calls.append(1)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return relax(*a, **k)

    out = tmp_path / "run"
    monkeypatch.setattr(pqs_module, "relax", interrupted)
    capsys.readouterr()
    assert main(cmd + ["--out", str(out)]) == 130
    err = capsys.readouterr().err
    assert err.strip().splitlines() == ["poregas pqs: interrupted; rerun the same command to resume"]
    assert _checkpoint_steps(out / "checkpoint" / "checkpoint.npz") == 2
    monkeypatch.setattr(pqs_module, "relax", relax)
    assert main(cmd + ["--out", str(out)]) == 0
    assert (out / "pqs.csv").read_text() == (ref / "pqs.csv").read_text()


@pytest.mark.parametrize("argv, words", [
    (["--geometry", "tube3d", "--dx", "1e-5"], ["--dx", "GiB", "this machine's"]),
    (["--geometry", "tube3d", "--gap", "0.2"], ["--gap", "tube3d", "gap2d, throat3"]),
    (["--geometry", "finney75", "--radius", "2"], ["--radius", "finney75"]),
    (["--geometry", "gap2d", "--width", "0.3"], ["--width", "slit2d"]),
    (["--geometry", "gap2d", "--curvature-start", "3", "--kappa-max", "2"], ["--kappa-max 2", "--curvature-start 3"]),
    (["--geometry", "gap2d", "--kappa-max", "2"], ["--kappa-max 2", "--curvature-start 3.6 (the default here)"]),
    (["--geometry", "fracture2d", "--cycle", "both", "--kappa-min", "9"], ["--kappa-min 9", "--kappa-max"]),
])
def test_huge_ignored_or_contradictory_options_are_refused_in_one_line(tmp_path, capsys, argv, words):
    assert main(["pqs", *argv, "--out", str(tmp_path / "x"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    for w in words:
        assert w in err, (w, err)


def test_raw_image_dtype_and_tiny_images_are_refused_in_one_line(tmp_path, capsys):
    np.zeros(64, np.uint8).tofile(tmp_path / "a.raw")
    assert main(["pqs", "--image", str(tmp_path / "a.raw"), "--shape", "8", "8", "--dtype", "foo",
                 "--out", str(tmp_path / "x"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "--dtype foo" in err and "uint8, int8, uint16, int16, uint32, int32, float32, float64" in err
    np.save(tmp_path / "tiny.npy", np.array([[0, 1], [0, 1]], np.uint8))
    assert main(["pqs", "--image", str(tmp_path / "tiny.npy"), "--out", str(tmp_path / "x"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "2 voxels along x" in err and "at least 8" in err and len(err.strip().splitlines()) == 1


def test_an_inverted_image_is_warned_about_and_grain_value_reads_it_right(tmp_path, capsys):
    img = np.ones((24, 16), dtype=np.uint8)             # PoreSpy's convention: 1 = pore, 0 = grain
    img[4:20, 3:13] = 0                                 # one grain inside; pore all along the faces
    np.save(tmp_path / "inv.npy", img)
    stop = ["--curvature-start", "0.2", "--kappa-max", "0.1"]   # refused after the geometry: no PQS run
    base = ["pqs", "--image", str(tmp_path / "inv.npy"), *stop, "--out", str(tmp_path / "x"), "--quiet"]
    assert main(base) == 2
    err = capsys.readouterr().err
    assert "warning" in err and "touches no voxel of the x- and x+ faces" in err and "--grain-value" in err
    assert main(base + ["--grain-value", "0"]) == 2
    assert "warning" not in capsys.readouterr().err


def test_help_says_which_image_value_is_grain(capsys):
    with pytest.raises(SystemExit):
        main(["pqs", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "the LARGER value is grain unless --grain-value" in text and "PoreSpy" in text


def test_the_command_writes_what_its_job_and_write_give(tmp_path):
    from poregas.cli.pqs import write
    from poregas.levelset.job import pqs_job

    argv = ["--geometry", "gap2d", "--gap", "0.5", "--dx", "0.0625", "--curvature-start", "3.4", "--dkappa", "0.1"]
    assert main(["pqs", *argv, "--no-vtk", "--quiet", "--out", str(tmp_path / "cli")]) == 0
    job = pqs_job({"geometry": "gap2d", "gap": 0.5, "dx": 0.0625, "curvature_start": 3.4, "dkappa": 0.1})
    (tmp_path / "job").mkdir()
    summary = write(job, tmp_path / "job", write_vtk=False)
    assert (tmp_path / "cli" / "pqs.csv").read_bytes() == (tmp_path / "job" / "pqs.csv").read_bytes()
    cli, mine = (json.loads((tmp_path / d / "summary.json").read_text()) for d in ("cli", "job"))
    assert cli.pop("seconds_this_run") >= 0 and mine.pop("seconds_this_run") == pytest.approx(summary["seconds_this_run"])
    assert cli == mine and mine["n_steps"] == summary["n_steps"]
    snaps = sorted(p.name for p in (tmp_path / "cli" / "snapshots").iterdir())
    assert snaps == sorted(p.name for p in (tmp_path / "job" / "snapshots").iterdir()) and len(snaps) == job.result.n_steps


def test_throats_of_a_finite_pack_without_a_sub_box_is_one_line_naming_sub_box(tmp_path, capsys):
    from poregas.packing import finney_pack, write_packing

    path = tmp_path / "finney.xyzr"
    write_packing(path, finney_pack())
    assert main(["pqs", "--throats", str(path), "--sample", "1", "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--sub-box" in err[0] and "Traceback" not in err[0]


def test_morphological_method_writes_the_pqs_files_and_the_snapshots_as_a_paraview_series(tmp_path):
    from poregas.io.vtk import read_pvd

    out = tmp_path / "morph"
    assert main(GAP_ARGS + ["--dkappa", "0.2", "--method", "morphological", "--out", str(out)]) == 0
    curve = read_csv(out / "pqs.csv")
    assert list(curve)[:8] == CONTRACT_COLUMNS and np.all(curve["iterations"] == 0)
    s = json.loads((out / "summary.json").read_text())
    assert s["method"] == "morphological" and s["exact_entry_curvature"] == pytest.approx(4.0)
    # the disk through the gap: 2/g = 4 in the continuum; cell centres reach it within half a cell diagonal
    assert 4.0 <= s["entry_curvature"] <= 1 / (0.25 - 0.5 * np.sqrt(2) * 0.0625) + 0.2
    assert "breakthrough" in curve["event"][-1]
    for name in ("pqs_curve.png", "interfaces_drainage.png", "psi.vti", "result.npz"):
        assert (out / name).stat().st_size > 0
    frames = read_pvd(out / "snapshots" / "phi.pvd")
    assert [t for t, _ in frames] == [float(k) for k in curve["step"]]
    assert [p.name for _, p in frames] == [f"phi_{int(k):04d}.vti" for k in curve["step"]]
    assert all(p.is_file() for _, p in frames)


def test_warm_start_and_method_refusals_name_the_options(tmp_path, capsys):
    assert main(GAP_ARGS + ["--method", "morphological", "--cycle", "both", "--out", str(tmp_path / "a")]) == 2
    assert "--method morphological does drainage only" in capsys.readouterr().err
    assert main(GAP_ARGS + ["--warm-fraction", "0.5", "--out", str(tmp_path / "b")]) == 2
    assert "--warm-fraction is used only with --warm-start" in capsys.readouterr().err
