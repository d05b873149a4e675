"""The stepping driver on a toy model with an exact answer: after steps 0..n-1, x = sum k and s = sum k^2."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from poregas.driver import NotConcluded, Steps, SteppingModel, iterate, join_state, run, split_state
from poregas.io.checkpoint import CheckpointMismatch


@dataclass
class SumState:
    x: np.ndarray
    squares: int = 0
    rows: list | None = None


class Sums(SteppingModel):
    """x (an array) gains k at step k; ``squares`` gains k^2; ``stop_at`` raises KeyboardInterrupt there."""

    name = "sums"
    state_class = SumState

    def __init__(self, scale: float = 1.0, stop_at: int | None = None, snapshot_every: int | None = None):
        self.scale = scale
        self.stop_at = stop_at
        self.snapshot_every = snapshot_every
        self.calls = {"prepare": 0, "restore": 0, "step": 0}
        self.kept: dict[str, np.ndarray] = {}

    def identity(self):
        return {"scale": self.scale, "snapshot_every": self.snapshot_every}, {}

    def prepare(self):
        self.calls["prepare"] += 1
        self.state = SumState(x=np.zeros(3), rows=[])

    def restore(self):
        self.calls["restore"] += 1

    def step(self, k):
        if k == self.stop_at:
            raise KeyboardInterrupt
        self.calls["step"] += 1
        self.state.x = self.state.x + self.scale * k
        self.state.squares += k * k
        row = {"k": k, "squares": self.state.squares}
        self.state.rows.append(row)
        if self.snapshot_every and k % self.snapshot_every == 0:
            self.kept[f"x_{k:03d}"] = self.state.x.copy()
        return row

    def snapshots(self, row):
        name = f"x_{row['k']:03d}"
        return {name: {"x": self.kept[name]}} if name in self.kept else {}

    def load_snapshots(self, snaps):
        self.kept = {name: arrays["x"] for name, arrays in snaps.items()}

    def conclude(self):
        return {"x": self.state.x.copy(), "squares": self.state.squares, "rows": list(self.state.rows),
                "kept": dict(self.kept)}


class UntilSquares:
    """Open-ended schedule: steps 0, 1, ... until the sum of squares passes ``limit`` (no known total)."""

    def __init__(self, limit):
        self.limit = limit

    def next(self, model, done):
        return None if model.state.squares > self.limit else done

    def total(self):
        return None


def _exact(n):
    return n * (n - 1) // 2, (n - 1) * n * (2 * n - 1) // 6


def test_toy_model_reaches_the_exact_sums_after_n_steps():
    res = run(Sums(), Steps(10))
    x, s = _exact(10)
    assert res["squares"] == s and np.array_equal(res["x"], np.full(3, float(x)))
    assert [r["k"] for r in res["rows"]] == list(range(10))


def test_loop_extent_is_an_argument_of_run_and_caps_the_schedule():
    model = Sums()
    assert model.run(Steps(10), max_steps=4) is model
    assert model.result["squares"] == _exact(4)[1] and model.calls["step"] == 4
    model.run(Steps(10))                                         # the same model, the whole schedule
    assert model.result["squares"] == _exact(10)[1]
    with pytest.raises(ValueError, match="max_steps must be an integer >= 1, got 0"):
        run(Sums(), Steps(3), max_steps=0)


def test_open_ended_schedule_ends_when_its_condition_is_met():
    res = run(Sums(), UntilSquares(50))                          # 0+1+4+9+16+25 = 55 > 50 after 6 steps
    assert res["squares"] == 55 and len(res["rows"]) == 6


def test_result_raises_until_the_run_has_concluded(tmp_path):
    model = Sums()
    with pytest.raises(NotConcluded, match=r"Sums.result: the run has not concluded; call run\(\) first"):
        model.result
    rows = model.iterate(Steps(5), checkpoint=tmp_path)
    next(rows)
    with pytest.raises(NotConcluded):                           # stepping alone does not conclude
        model.result
    model.run(Steps(5))
    assert model.result["squares"] == _exact(5)[1]


@pytest.mark.parametrize("stop_at", [0, 1, 3, 6])
def test_a_run_interrupted_in_process_resumes_to_the_uninterrupted_result(tmp_path, stop_at):
    whole = run(Sums(snapshot_every=2), Steps(7))
    first = Sums(snapshot_every=2, stop_at=stop_at)
    with pytest.raises(KeyboardInterrupt):
        run(first, Steps(7), checkpoint=tmp_path)
    again = Sums(snapshot_every=2)
    res = run(again, Steps(7), checkpoint=tmp_path)
    assert res["squares"] == whole["squares"] and np.array_equal(res["x"], whole["x"])
    assert res["rows"] == whole["rows"]
    assert sorted(res["kept"]) == sorted(whole["kept"]) == ["x_000", "x_002", "x_004", "x_006"]
    for name in whole["kept"]:
        assert np.array_equal(res["kept"][name], whole["kept"][name])
    # only the steps the interrupted run had not finished are repeated; a fresh start prepares instead
    assert again.calls == ({"prepare": 0, "restore": 1, "step": 7 - stop_at} if stop_at else
                           {"prepare": 1, "restore": 0, "step": 7})


def test_a_finished_checkpoint_resumes_without_stepping_and_a_longer_cap_continues(tmp_path):
    run(Sums(), Steps(9), max_steps=3, checkpoint=tmp_path)
    model = Sums()
    res = run(model, Steps(9), checkpoint=tmp_path)
    assert res["squares"] == _exact(9)[1] and model.calls["step"] == 6


def test_a_checkpoint_of_another_run_is_refused_naming_the_folder(tmp_path):
    run(Sums(scale=1.0), Steps(2), checkpoint=tmp_path)
    with pytest.raises(CheckpointMismatch, match=f"use another checkpoint_dir or delete {tmp_path}"):
        run(Sums(scale=2.0), Steps(2), checkpoint=tmp_path)


def test_progress_bar_total_comes_from_the_schedule_capped_by_max_steps(capsys):
    run(Sums(), Steps(5), progress=True)
    err = capsys.readouterr().err
    assert "sums steps" in err and "5/5" in err
    run(Sums(), Steps(50), max_steps=3, progress=True)
    err = capsys.readouterr().err
    assert "3/3" in err and "/50" not in err
    run(Sums(), UntilSquares(10), progress=True)                 # open-ended: a count without total
    err = capsys.readouterr().err
    assert "4step" in err.replace(" ", "") and "/" not in err.split("sums steps")[-1].split("[")[0]


def test_state_splits_into_scalars_and_arrays_and_back():
    st = SumState(x=np.arange(3.0), squares=5, rows=[{"k": 1}])
    scalars, arrays = split_state(st)
    assert scalars == {"squares": 5, "rows": [{"k": 1}]} and list(arrays) == ["x"]
    back = join_state(SumState, scalars, arrays)
    assert back.squares == 5 and np.array_equal(back.x, st.x)
    with pytest.raises(TypeError, match="must be a dataclass instance, got dict"):
        split_state({"x": 1})
    with pytest.raises(ValueError, match="Steps: n must be an integer >= 0, got -1"):
        Steps(-1)


def test_iterate_yields_rows_after_their_checkpoint(tmp_path):
    rows = iterate(Sums(), Steps(4), checkpoint=tmp_path)
    assert next(rows)["k"] == 0 and next(rows)["k"] == 1
    model = Sums()
    run(model, Steps(4), checkpoint=tmp_path)
    assert model.calls["step"] == 2


@pytest.mark.parametrize("every, stop_at, saved", [(3, 5, 3), (3, 6, 6), (4, 2, 0), (10, 6, 0)])
def test_checkpoint_every_k_steps_resumes_from_the_last_save_to_the_same_result(tmp_path, every, stop_at, saved):
    whole = run(Sums(snapshot_every=2), Steps(7))
    with pytest.raises(KeyboardInterrupt):
        run(Sums(snapshot_every=2, stop_at=stop_at), Steps(7), checkpoint=tmp_path, checkpoint_every=every)
    again = Sums(snapshot_every=2)
    res = run(again, Steps(7), checkpoint=tmp_path, checkpoint_every=every)
    assert res["squares"] == whole["squares"] and np.array_equal(res["x"], whole["x"])
    assert res["rows"] == whole["rows"] and sorted(res["kept"]) == sorted(whole["kept"])
    assert again.calls["step"] == 7 - saved                     # the steps after the last save are repeated
    assert run(Sums(snapshot_every=2), Steps(7), checkpoint=tmp_path)["squares"] == whole["squares"]


def test_the_last_step_is_always_saved_whatever_checkpoint_every(tmp_path):
    run(Sums(), Steps(5), checkpoint=tmp_path, checkpoint_every=3)
    model = Sums()
    run(model, Steps(5), checkpoint=tmp_path, checkpoint_every=3)
    assert model.calls["step"] == 0


@pytest.mark.parametrize("bad", [0, -1, 1.5, True])
def test_checkpoint_every_must_be_a_positive_integer(bad):
    with pytest.raises(ValueError, match="checkpoint_every must be an integer >= 1"):
        run(Sums(), Steps(2), checkpoint_every=bad)
