import numpy as np
import pytest

from poregas.levelset import Grid
from poregas.packing.box import Box


def test_cell_centres_are_half_a_cell_in_from_the_origin():
    g = Grid(shape=(3, 2, 4), dx=0.5, origin=(1.0, -1.0, 0.0))
    x, y, z = g.axes()
    assert x.tolist() == [1.25, 1.75, 2.25]
    assert y.tolist() == [-0.75, -0.25]
    assert g.lengths.tolist() == [1.5, 1.0, 2.0]
    assert g.dim == 3 and g.size == 24 and g.cell_volume == 0.125
    X, Y, Z = g.coords()
    assert X.shape == (3, 2, 4) and Y[0, 1, 0] == -0.25


def test_covering_tiles_a_box_with_whole_cells():
    g = Grid.covering(Box([8.0, 4.0], periodic=False, origin=[-4.0, 0.0]), 0.08)
    assert g.shape == (100, 50) and g.origin == (-4.0, 0.0)


def test_round_trips_through_a_dict():
    g = Grid(shape=(5, 6), dx=0.1, origin=(1.0, 2.0))
    assert Grid.from_dict(g.to_dict()) == g


@pytest.mark.parametrize("kwargs, word", [
    ({"shape": (3,), "dx": 1.0}, "shape"),
    ({"shape": (3, 0), "dx": 1.0}, "shape"),
    ({"shape": (3, 3), "dx": 0.0}, "dx"),
    ({"shape": (3, 3), "dx": np.nan}, "dx"),
    ({"shape": (3, 3), "dx": 1.0, "origin": (0.0,)}, "origin"),
])
def test_bad_parameters_are_named_in_the_error(kwargs, word):
    with pytest.raises(ValueError, match=word):
        Grid(**kwargs)


def test_covering_carries_the_periodic_axes_its_cells_tile_exactly():
    g = Grid.covering(Box([8.0, 4.0, 3.0], periodic=[True, False, True]), 0.08)   # 3.0 / 0.08 = 37.5
    assert g.shape == (100, 50, 38) and g.periodic == (True, False, False)
    assert g.box == Box(g.lengths, periodic=[True, False, False])
    assert Grid.covering(Box([8.0, 4.0]), 0.08).periodic == (True, True)


def test_periodic_flags_round_trip_and_a_wall_grid_keeps_its_dict():
    g = Grid(shape=(5, 6), dx=0.1, origin=(1.0, 2.0), periodic=(False, True))
    assert Grid.from_dict(g.to_dict()) == g and g.to_dict()["periodic"] == [False, True]
    assert Grid(shape=(5, 6), dx=0.1, periodic=True).periodic == (True, True)
    assert "periodic" not in Grid(shape=(5, 6), dx=0.1).to_dict()  # so PQS run identities stay the same


@pytest.mark.parametrize("periodic", [[[True, False]], (True, False, True), "yes", 1])
def test_periodic_flags_must_be_one_bool_per_axis(periodic):
    with pytest.raises(ValueError, match="Grid: periodic must be a bool or 2 bools"):
        Grid(shape=(3, 3), dx=1.0, periodic=periodic)
