"""``poregas sweep``: one-line refusals before any work, and a real sweep on the embedded cluster's processes."""

from __future__ import annotations

import json

import pytest

from poregas.cli.main import main
from poregas.io import read_csv


def _write(path, text):
    path.write_text(text)
    return str(path)


def test_sweep_refuses_a_key_that_is_no_option_in_one_line_before_any_work(tmp_path, capsys):
    cfg = _write(tmp_path / "s.toml", "[sweep]\ncommand = 'drain'\n[sweep.grid]\nsorces = [3]\n")
    out = tmp_path / "out"
    assert main(["sweep", cfg, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"poregas sweep: error: {cfg}: [sweep.grid] 'sorces' is not an option of poregas drain")
    assert "sources" in err and err.count("\n") == 1 and not out.exists()


def test_sweep_refuses_workers_with_a_scheduler_before_any_work(tmp_path, capsys):
    cfg = _write(tmp_path / "s.toml", "[sweep]\ncommand = 'pack'\n[sweep.grid]\nseed = [1]\n")
    assert main(["sweep", cfg, "--scheduler", "tcp://127.0.0.1:8786", "--workers", "2", "--out",
                 str(tmp_path / "o")]) == 2
    assert "--workers applies to the embedded local cluster only" in capsys.readouterr().err


@pytest.mark.slow  # 101 s measured under load average 17 on 2 cores: two worker processes start and load numba's cache
def test_sweep_command_runs_on_worker_processes_and_a_rerun_skips_every_run(tmp_path, capsys, seed_shift):
    cfg = _write(tmp_path / "s.toml", "[sweep]\ncommand = 'pack'\n[sweep.grid]\nn = 100\n"
                 f"seed = [{1 + seed_shift}, {2 + seed_shift}]\n")
    out = tmp_path / "out"
    assert main(["sweep", cfg, "--workers", "2", "--out", str(out), "--quiet"]) == 0
    table = read_csv(out / "runs.csv")
    assert list(table["status"]) == ["done", "done"]
    assert {"runs.csv", "results.csv", "spread.csv", "report.html"} <= {p.name for p in out.iterdir()}
    for folder in table["folder"]:
        assert json.loads((out / folder / "run.json").read_text())["status"] == "done"
    assert main(["sweep", cfg, "--out", str(out)]) == 0
    assert list(read_csv(out / "runs.csv")["status"]) == ["skipped", "skipped"]
    assert "2 runs of poregas pack: 0 done, 2 skipped" in capsys.readouterr().out
