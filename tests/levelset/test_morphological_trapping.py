"""The water forest of the morphological trapping against scipy's labels, level by level as water is lost."""

import numpy as np
import pytest

from poregas.levelset.morphological import label_periodic
from poregas.levelset.trapping import WaterForest

#: water near each lattice's percolation threshold (so that some of it is cut off and some is not)
_FILL = {(2, False): 0.5, (2, True): 0.35, (3, False): 0.25, (3, True): 0.08}


def _cut_by_labels(water, source, full, periodic):
    """The water cells in no component (scipy's labels, wrapped axes merged) that touches a source cell."""
    lab, _ = label_periodic(water, full_connectivity=full, periodic=periodic)
    keep = np.unique(lab[source & water])
    return np.flatnonzero((water & ~np.isin(lab, keep)).ravel())


def test_the_forest_cuts_off_at_every_level_what_labelling_the_water_cuts_off(seed):
    rng = np.random.default_rng(seed(11))
    cases = (((14, 11), (False, True)), ((9, 8, 7), (False, True, False)), ((9, 8, 7), (True, True, True)),
             ((30, 25, 20), (False, False, False)))
    levels = cut_levels = 0
    for shape, periodic in cases:
        for full in (False, True):
            # water loses a random tenth of its cells a level, more and more of it cut off on the way
            q = _FILL[len(shape), full]
            pore = rng.random(shape) < 0.8
            phi = np.where(rng.random(shape) < 1.6 * q / 0.8, 1.0, -1.0)
            source = np.zeros(shape, bool)
            source[-1] = True
            trapped = np.zeros(shape, bool)
            forest = WaterForest(pore, source, periodic=periodic, full_connectivity=full)
            changed = None
            for level in range(8):
                water = pore & ~trapped & (phi >= 0)
                want = _cut_by_labels(water, source, full, periodic)
                got = np.sort(forest.cut(phi, changed))
                np.testing.assert_array_equal(got, want)
                trapped.ravel()[got] = True
                levels += 1
                cut_levels += got.size > 0
                lose = (rng.random(shape) < 0.1) & (phi >= 0)
                phi[lose] = -0.5
                # what the caller says may have changed: exactly the lost cells, those and others, or every cell
                extra = rng.random(shape) < 0.05
                changed = [np.flatnonzero(lose), np.flatnonzero(lose | extra), None][level % 3]
    assert levels == 64 and cut_levels >= 20


def test_a_dead_end_is_cut_off_when_its_neck_is_lost_and_a_loop_is_not():
    # a loop of water from the outlet and back, with a dead-end branch: losing one cell of the loop cuts
    # nothing (the water goes round the other way); losing the branch's neck cuts the branch off
    water = np.zeros((7, 7), bool)
    water[1:6, 1] = water[1:6, 5] = water[1, 1:6] = True   # the loop, open to the outlet row 6 on both legs
    water[6, 1] = water[6, 5] = True
    water[3, 2:4] = True                                  # the branch off the left leg, neck (3, 2)
    source = np.zeros_like(water)
    source[6] = True
    forest = WaterForest(water, source, periodic=(False, False), full_connectivity=False)
    phi = np.where(water, 1.0, -1.0)
    assert forest.cut(phi).size == 0
    phi[1, 3] = -1.0
    assert forest.cut(phi).size == 0
    phi[3, 2] = -1.0
    np.testing.assert_array_equal(forest.cut(phi), [3 * 7 + 3])
    phi[4, 5] = -1.0                                      # the right leg now holds only (5, 5), (6, 5)
    np.testing.assert_array_equal(np.sort(forest.cut(phi)), [1 * 7 + 4, 1 * 7 + 5, 2 * 7 + 5, 3 * 7 + 5])


def test_bad_input_is_refused_naming_the_parameter():
    water = np.ones((4, 5), bool)
    with pytest.raises(ValueError, match="source has shape"):
        WaterForest(water, np.ones((4, 4), bool), periodic=(False, False))
    with pytest.raises(ValueError, match="periodic needs 2 flags"):
        WaterForest(water, water, periodic=(False,))
    with pytest.raises(ValueError, match="phi has 16 cells"):
        WaterForest(water, water, periodic=(False, False)).cut(np.ones((4, 4)))
