"""poregas.sweep.runs: small sweeps on a shared Dask cluster: runs.csv, failures, resume by hash, interruption.

The cluster is a ``LocalCluster`` of two worker threads in this process (``Engine(processes=False)``): the same
scheduler, task submission and ``as_completed`` gathering as the command's worker processes, without two seconds
of process start-up and numba cache loading per test module. What a thread worker skips is pickling: the
task's pickling is tested here by a round trip, and each job's result in a spawned process by its own tests
(``tests/test_study_job.py``, ``tests/cli/test_pack_cli.py``). Runs use ``plots=False`` for the drain figures
(mathtext is not thread-safe); the pack figures are drawn.
"""

from __future__ import annotations

import json
import pickle

import numpy as np
import pytest

from poregas.cli.main import main
from poregas.io import read_csv
from poregas.sweep import Engine, execute_run, run_sweep, sweep_config, write_aggregate
from poregas.sweep.runs import RUNS_COLUMNS

N = 100  # grains of a pack run: a 100-grain jam takes well under a second


@pytest.fixture(scope="module")
def engine():
    with Engine(workers=2, processes=False) as e:
        yield e


def _pack_sweep(seeds, porosities=(0.2, 0.5)):
    # porosity 0.2 is far below what equal spheres jam at (0.36): pack_job refuses it at run time
    return sweep_config({"sweep": {"command": "pack",
                                   "grid": {"n": N, "porosity": list(porosities), "seed": list(seeds)}}})


@pytest.fixture(scope="module")
def packs(engine, tmp_path_factory, seed):
    out = tmp_path_factory.mktemp("sweep")
    config = _pack_sweep([seed(1), seed(2)])
    result = run_sweep(config, out, engine=engine, plots=False)
    return config, result, out


def test_runs_csv_has_one_row_a_run_with_its_parameters_status_seconds_and_summary(packs):
    config, _, out = packs
    table = read_csv(out / "runs.csv")
    assert table.columns[:len(RUNS_COLUMNS) + 3] == (*RUNS_COLUMNS, "n", "porosity", "seed")
    assert list(table["run"]) == [0, 1, 2, 3] and list(table["id"]) == [r.id for r in config.runs]
    assert list(table["status"]) == ["failed", "failed", "done", "done"]
    assert list(table["porosity"]) == [0.2, 0.2, 0.5, 0.5] and np.all(table["seconds"] > 0)
    for i in (2, 3):
        stats = json.loads((out / table["folder"][i] / "stats.json").read_text())
        assert table["pack/porosity"][i] == pytest.approx(stats["porosity"], rel=1e-11)
        assert table["pack/porosity"][i] == pytest.approx(0.5, abs=1e-9)  # pack at a porosity: exact
        assert table["pack/seed"][i] == table["seed"][i]


def test_a_run_folder_holds_what_the_command_writes_for_the_same_options(packs, tmp_path):
    config, _, out = packs
    run = config.runs[3]
    assert main(["pack", "--n", str(N), "--porosity", "0.5", "--seed", str(run.params["seed"]), "--out",
                 str(tmp_path), "--quiet"]) == 0
    for name in ("packing.xyzr", "stats.json", "grain_sizes.png", "packing.png"):
        assert (out / "runs" / run.id / name).read_bytes() == (tmp_path / name).read_bytes(), name


def test_a_failed_run_is_reported_with_its_error_and_does_not_stop_the_others(packs):
    _config, result, out = packs
    assert result.counts() == {"done": 2, "skipped": 0, "failed": 2, "pending": 0}
    table = read_csv(out / "runs.csv")
    for i in (0, 1):
        assert table["error"][i].startswith("JammingLimitError: --porosity 0.2")
        folder = out / table["folder"][i]
        assert "Traceback" in (folder / "error.txt").read_text()
        assert json.loads((folder / "run.json").read_text())["status"] == "failed"
    assert all(e == "" for e in table["error"][2:])


def test_a_rerun_skips_finished_runs_by_their_hash_and_retries_failed_ones(packs, engine, seed):
    config, first, out = packs
    done = {r.id: (out / "runs" / r.id / "run.json").stat().st_mtime_ns for r in config.runs[2:]}
    again = run_sweep(_pack_sweep([seed(1), seed(2), seed(3)]), out, engine=engine, plots=False)
    table = read_csv(out / "runs.csv")
    assert list(table["status"]) == ["failed", "failed", "failed", "skipped", "skipped", "done"]
    assert {r.id: (out / "runs" / r.id / "run.json").stat().st_mtime_ns for r in config.runs[2:]} == done
    assert [r["seconds"] for r in again.records[3:5]] == [r["seconds"] for r in first.records[2:4]]
    assert again.counts() == {"done": 1, "skipped": 2, "failed": 3, "pending": 0}


def test_an_interrupted_sweep_keeps_every_finished_run_in_runs_csv(engine, tmp_path, monkeypatch, seed):
    import tqdm.auto

    class Interrupting(tqdm.auto.tqdm):
        def update(self, n=1):  # the user's Ctrl-C as the first run is recorded
            raise KeyboardInterrupt

    config = _pack_sweep([seed(4), seed(5)], porosities=(0.5,))
    monkeypatch.setattr(tqdm.auto, "tqdm", Interrupting)
    with pytest.raises(KeyboardInterrupt):
        run_sweep(config, tmp_path, engine=engine, plots=False)
    monkeypatch.undo()
    kept = read_csv(tmp_path / "runs.csv")
    assert len(kept) >= 1 and set(kept["status"]) == {"done"}
    resumed = run_sweep(config, tmp_path, engine=engine, plots=False)
    statuses = [r["status"] for r in resumed.records]
    assert statuses.count("skipped") == len(kept) and statuses.count("done") == 2 - len(kept)


def test_a_sweep_task_pickles_and_runs_from_its_copy(packs, tmp_path):
    config, _, out = packs
    task = {"run": config.runs[2], "command": "pack", "folder": str(tmp_path / "copy"), "plots": False}
    record = execute_run(pickle.loads(pickle.dumps(task)))
    assert record["status"] == "done" and record["id"] == config.runs[2].identity
    assert (tmp_path / "copy" / "packing.xyzr").read_bytes() == (out / "runs" / config.runs[2].id
                                                                  / "packing.xyzr").read_bytes()


@pytest.fixture(scope="module")
def drains(engine, tmp_path_factory, seed):
    out = tmp_path_factory.mktemp("drain-sweep")
    # dc = 0: one row per drainage curvature (a fixed step can be too coarse for a 200-grain pack's curve)
    config = sweep_config({"sweep": {"command": "drain", "grid": {
        "n": 200, "distribution": "normal", "std": [0.1, 0.3], "seed": [seed(1), seed(2)],
        "drain": {"sources": 3, "dc": 0}}}})
    result = run_sweep(config, out, engine=engine, plots=False)
    figures = write_aggregate(result)
    return config, result, out, figures


def test_a_drain_run_packs_then_drains_its_pack(drains):
    _config, result, out, _ = drains
    assert result.counts()["done"] == 4
    table = read_csv(out / "runs.csv")
    for i in range(4):
        folder = out / table["folder"][i]
        assert {"packing.xyzr", "stats.json", "drainage.csv", "summary.json"} <= {p.name for p in folder.iterdir()}
        summary = json.loads((folder / "summary.json").read_text())
        assert table["drain/threshold_curvature"][i] == pytest.approx(summary["threshold_curvature"], rel=1e-11)
        assert table["drain/trask_sorting"][i] == pytest.approx(table["pack/trask_sorting"][i], rel=1e-11)


def test_the_spread_over_realisations_is_the_mean_and_std_of_the_runs_that_differ_only_in_seed(drains):
    _config, _, out, figures = drains
    runs = read_csv(out / "results.csv")
    spread = read_csv(out / "spread.csv")
    assert len(runs) == 4 and list(spread["std"]) == [0.1, 0.3] and list(spread["n_runs"]) == [2, 2]
    for g, std in enumerate((0.1, 0.3)):
        c = runs["drain/threshold_curvature"][runs["std"] == std]
        assert spread["drain/threshold_curvature/mean"][g] == pytest.approx(np.mean(c), rel=1e-10)
        assert spread["drain/threshold_curvature/std"][g] == pytest.approx(np.std(c, ddof=1), rel=1e-9)
    assert [f for f, _ in figures] == ["drainage_spread.png", "threshold_vs_sorting.png"]
    assert all((out / f).read_bytes().startswith(b"\x89PNG") for f, _ in figures)


def test_the_sweep_report_embeds_the_spread_figures_and_fills_its_tables(drains):
    import base64

    from poregas.cli.sweep import report_page
    from tests.test_report import Page

    _config, result, out, figures = drains
    page = Page(report_page(result, figures))
    assert [base64.b64decode(s.split(",", 1)[1]) for s in page.images] == [(out / f).read_bytes() for f, _ in figures]
    assert len(page.tables) == 4  # the sweep, its grid, the spread, the versions
    for table in page.tables:
        header, *rows = table
        assert rows and all(len(r) == len(header) and all(r) for r in rows), header
    spread = page.tables[2]
    assert spread[0][:7] == ["n", "distribution", "std", "drain.sources", "drain.dc", "n_runs",
                             "drain/threshold_curvature (mean ± std)"]
    assert [row[2] for row in spread[1:]] == ["0.1", "0.3"]
