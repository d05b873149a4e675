"""The stage schedule of the jamming walk (``jamming.shrink_factor``): the secant step."""

from __future__ import annotations

import pytest

from poregas.packing import jamming as J


def test_first_jammed_stage_removes_the_plain_fraction_of_the_overlap():
    assert J.shrink_factor(None, 1.0, 0.04, 1e-4) == pytest.approx(1.0 - J.SHRINK * 0.02, rel=1e-15)


@pytest.mark.parametrize("mean_ov", [2e-2, 3e-3, 4e-4])
def test_secant_step_lands_on_the_goal_of_a_linear_branch(mean_ov):
    # mean overlap = a (s - s_j): the secant through two stages is exact, so the next scale
    # has the goal's overlap, a fifth of the current one (or overlap_tol / 2, whichever is larger);
    # a = 1.2 is the slope of equal spheres near jamming (0.6 per unit packing fraction, phi ~ s^3)
    a, s_j, tol = 1.2, 0.97, 1e-4
    s_prev = s_j + 1.5 * mean_ov / a
    s = s_j + mean_ov / a
    factor = J.shrink_factor((s_prev, a * (s_prev - s_j)), s, mean_ov, tol)
    goal = max(0.5 * tol, J.GOAL_RATIO * mean_ov)
    assert a * (s * factor - s_j) == pytest.approx(goal, rel=1e-9)


def test_secant_step_is_capped_at_twice_the_plain_step():
    # a nearly flat branch would ask for a huge shrink: the cap removes 0.8 of the overlap from the radii
    factor = J.shrink_factor((1.0 + 1e-3, 0.0100001), 1.0, 0.01, 1e-4)
    assert factor == pytest.approx(1.0 - J.SHRINK * 0.01, rel=1e-15)


@pytest.mark.parametrize("previous", [(0.99, 0.05), (1.01, 0.005), (1.0, 0.02)])
def test_no_usable_secant_falls_back_to_the_plain_step(previous):
    # the previous stage at a smaller or equal scale, or an overlap that grew while the radii shrank
    assert J.shrink_factor(previous, 1.0, 0.01, 1e-4) == pytest.approx(1.0 - J.SHRINK * 0.005, rel=1e-15)
