"""``poregas drain`` is config -> drain_job -> write: the command writes what the job and write give."""

from __future__ import annotations

import json

import pytest

from poregas.cli.main import main
from poregas.packing import generate_packing, write_packing


@pytest.fixture(scope="module")
def pack_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("pack") / "pack.xyzr"
    write_packing(path, generate_packing(120, seed=9))
    return str(path)


@pytest.mark.parametrize("argv, options", [
    (["--sources", "2", "--seed", "3", "--dc", "0.1", "--no-rings", "--vtk"],
     {"sources": 2, "seed": 3, "dc": 0.1, "no_rings": True}),
    (["--sub-box", "0", "5", "0", "5", "0", "5", "--inlet", "z-", "--outlet", "z+", "--c-irreducible", "12"],
     {"sub_box": [0, 5, 0, 5, 0, 5], "inlet": "z-", "outlet": "z+", "c_irreducible": 12}),
])
def test_the_command_writes_what_its_job_and_write_give(tmp_path, pack_file, argv, options):
    from poregas.cli.drain import write
    from poregas.drainage.job import drain_job

    assert main(["drain", pack_file, *argv, "--no-plots", "--quiet", "--out", str(tmp_path / "cli")]) == 0
    res = drain_job({"packing": pack_file, **options})
    (tmp_path / "job").mkdir()
    vtk = "--vtk" in argv
    summary = write(res, tmp_path / "job", plots=False, vtk=vtk)
    frames = sorted(p.name for p in (tmp_path / "job" / "vtk").iterdir()) if vtk else []
    assert not vtk or len(frames) > 5 and frames[0] == "drainage.pvd"
    for name in ("drainage.csv", "summary.json", *(f"vtk/{f}" for f in frames)):
        assert (tmp_path / "cli" / name).read_bytes() == (tmp_path / "job" / name).read_bytes(), name
    assert json.loads((tmp_path / "cli" / "summary.json").read_text())["dc"] == summary["dc"]
    assert sorted(p.name for p in (tmp_path / "cli").iterdir()) == ["drainage.csv", "summary.json"] + ["vtk"] * vtk


def test_drainage_warnings_are_printed_naming_the_option(tmp_path, pack_file, capsys):
    assert main(["drain", pack_file, "--c-irreducible", "3", "--no-plots", "--quiet", "--out", str(tmp_path)]) == 0
    err = capsys.readouterr().err
    assert err.startswith("warning: drain: pores drain up to C = ") and "past --c-irreducible 3;" in err
