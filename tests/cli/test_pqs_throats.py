"""``poregas pqs --throats`` is config -> throats_job -> write_throats: the command writes what they give."""

from __future__ import annotations

import json

import pytest

from poregas.cli.main import main
from poregas.packing import generate_packing, write_packing


def test_the_command_writes_what_its_job_and_write_give(tmp_path, seed):
    from poregas.cli.pqs import write_throats
    from poregas.levelset.throats_job import throats_job

    path = tmp_path / "pack.xyzr"
    write_packing(path, generate_packing(120, seed=6))
    # one throat on a coarse grid with a loose steady state: about 5 s a run
    argv = ["--throats", str(path), "--sample", "1", "--seed", str(seed(2)), "--dx", "0.1", "--sw-tol", "1e-3",
            "--window", "30"]
    assert main(["pqs", *argv, "--quiet", "--out", str(tmp_path / "cli")]) == 0
    res = throats_job({"throats": str(path), "sample": 1, "seed": seed(2), "dx": 0.1, "sw_tol": 1e-3, "window": 30})
    (tmp_path / "job").mkdir()
    summary = write_throats(res, tmp_path / "job")
    assert sorted(p.name for p in (tmp_path / "cli").iterdir()) == ["summary.json", "throats.csv", "throats.png"]
    rows = [(tmp_path / d / "throats.csv").read_text().splitlines() for d in ("cli", "job")]
    header = rows[0][0].split(",")
    assert rows[0][0] == rows[1][0] and len(rows[0]) == len(rows[1]) == 2
    drop = header.index("seconds")
    cli_row, job_row = (r[1].split(",") for r in rows)
    assert cli_row[:drop] + cli_row[drop + 1:] == job_row[:drop] + job_row[drop + 1:]
    cli, mine = (json.loads((tmp_path / d / "summary.json").read_text()) for d in ("cli", "job"))
    assert cli.pop("seconds") >= 0 and mine.pop("seconds") == pytest.approx(summary["seconds"])
    assert cli == mine and mine["n_throats"] == 1 and mine["sample"] == 1


def test_an_input_option_throats_ignores_is_refused_before_any_work(tmp_path, capsys):
    assert main(["pqs", "--throats", "any.xyzr", "--gap", "0.1", "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["poregas pqs: error: --gap is not used by --throats (only by gap2d, throat3); drop --gap"]
    assert not (tmp_path / "o").exists()
