"""The curvature ladder: its rungs, its phase switch, where it ends, and that it counts what it gives."""

from types import SimpleNamespace

import pytest

from poregas.levelset.ladder import CurvatureLadder


class FakeRun:
    """A run that takes each rung it is given; ``broken_at`` marks breakthrough, ``nw_left`` empties the sample."""

    def __init__(self, phase="drainage", broken_at=None, nw_left=None):
        self.state = SimpleNamespace(kappa=None, phase=phase, breakthrough=False)
        self.broken_at, self.nw_left = broken_at, nw_left

    def nw_connected_inside(self):
        return self.nw_left is None or self.state.kappa - 1e-12 > self.nw_left

    def walk(self, ladder):
        rungs = []
        while (v := ladder.next(self, len(rungs))) is not None:
            kappa, phase = v
            kappa = 2.5 if kappa is None else kappa          # the Eq. 3 step lands somewhere
            self.state.kappa, self.state.phase = kappa, phase
            self.state.breakthrough |= self.broken_at is not None and kappa >= self.broken_at - 1e-12
            rungs.append((round(kappa, 9), phase))
        return rungs


def test_drainage_then_imbibition_rungs_and_their_count():
    ladder = CurvatureLadder(3.0, 0.5, 4.0, 2.0, "both")
    rungs = FakeRun().walk(ladder)
    assert rungs == [(3.0, "drainage"), (3.5, "drainage"), (4.0, "drainage"),
                     (3.5, "imbibition"), (3.0, "imbibition"), (2.5, "imbibition"), (2.0, "imbibition")]
    assert ladder.total() == len(rungs) == 7 and ladder.total(cap=5) == 5


def test_open_ended_drainage_ends_at_breakthrough_and_has_no_total():
    ladder = CurvatureLadder(3.0, 0.25, None, 0.0, "drainage")
    assert FakeRun(broken_at=3.75).walk(ladder)[-1] == (3.75, "drainage")
    assert ladder.total() is None


def test_imbibition_ends_when_the_non_wetting_phase_has_left():
    rungs = FakeRun(phase="imbibition", nw_left=2.0).walk(CurvatureLadder(3.0, 0.5, None, 0.0, "imbibition"))
    assert rungs == [(3.0, "imbibition"), (2.5, "imbibition"), (2.0, "imbibition")]


def test_without_a_start_drainage_begins_with_the_eq3_step():
    run = FakeRun()
    assert CurvatureLadder(None, 0.5, 3.0).next(run, 0) == (None, "drainage")
    assert CurvatureLadder(None, 0.5, 3.0, 1.0, "imbibition").next(FakeRun("imbibition"), 0) == (3.0, "imbibition")


def test_float_rungs_keep_the_end_point():
    assert CurvatureLadder(3.0, 0.1, 3.3).total() == 4                  # 3.0 + 0.1 + 0.1 + 0.1 > 3.3 in floats


@pytest.mark.parametrize("kw, word", [(dict(dkappa=0.0), "dkappa must be > 0"),
                                      (dict(cycle="up"), "cycle must be"),
                                      (dict(cycle="imbibition", start=None), "needs curvature_start")])
def test_bad_ladders_are_refused_by_name(kw, word):
    args = dict(start=3.0, dkappa=0.5, kappa_max=None, kappa_min=0.0, cycle="drainage") | kw
    with pytest.raises(ValueError, match=word):
        CurvatureLadder(**args)


def _rows(*steps, phase="drainage"):
    """Rows ``(curvature, sw, event)`` of finished steps."""
    return [{"curvature": k, "sw": s, "event": e, "cycle": phase} for k, s, e in steps]


def test_the_stride_doubles_after_quiet_steps_up_to_its_cap_and_falls_to_one_after_an_event():
    ladder = CurvatureLadder(1.0, 0.1, 3.0, 0.5, "both", max_stride=4, jump_sw=0.02)
    state = SimpleNamespace(kappa=1.1, phase="drainage", breakthrough=False, rows=_rows((1.0, 0.9, ""), (1.1, 0.899, "")))
    assert ladder.stride(state, "drainage") == 2
    state.rows = _rows((1.1, 0.9, ""), (1.3, 0.895, ""))
    assert ladder.stride(state, "drainage") == 4
    state.rows = _rows((1.3, 0.9, ""), (1.7, 0.899, ""))
    assert ladder.stride(state, "drainage") == 4                       # the cap
    state.rows = _rows((1.3, 0.9, ""), (1.5, 0.885, ""))                # 0.015 > jump_sw / 2: the stride stays
    assert ladder.stride(state, "drainage") == 2
    state.rows = _rows((1.3, 0.9, ""), (1.4, 0.85, "haines"))
    assert ladder.stride(state, "drainage") == 1
    assert ladder.stride(state, "imbibition") == 1                      # a phase change starts at one rung
    # the stride never climbs past kappa_max: from 2.8 in strides of 4 the next rung is 3.0
    state.kappa, state.rows = 2.8, _rows((2.4, 0.5, ""), (2.8, 0.5, ""))
    assert ladder.next(SimpleNamespace(state=state, nw_connected_inside=lambda: True), 5)[0] == pytest.approx(3.0)


def test_max_stride_must_be_a_positive_integer():
    with pytest.raises(ValueError, match="max_stride must be an integer >= 1"):
        CurvatureLadder(1.0, 0.1, max_stride=0)
