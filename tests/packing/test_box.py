import numpy as np
import pytest

from poregas.packing import Box


def test_wrap_puts_points_into_the_cell_and_image_shift_recovers_them():
    box = Box([2.0, 3.0, 4.0])
    x = np.array([[-0.5, 3.5, 8.0], [1.0, -6.0, 3.999]])
    w = box.wrap(x)
    assert np.all((w >= 0) & (w < box.lengths))
    assert np.allclose(w + box.image_shift(x) * box.lengths, x)


def test_wrap_never_returns_the_upper_edge():
    box = Box([1.0, 1.0])
    w = box.wrap(np.array([[-1e-18, -1e-17]]))
    assert np.all(w < 1.0)


def test_minimum_image_is_shortest_separation():
    box = Box([10.0, 10.0, 10.0])
    d = box.minimum_image(np.array([9.0, -6.0, 4.0]))
    assert np.allclose(d, [-1.0, 4.0, 4.0])


def test_non_periodic_axes_are_left_alone():
    box = Box([10.0, 10.0], periodic=[True, False])
    assert np.allclose(box.wrap(np.array([11.0, 11.0])), [1.0, 11.0])
    assert not box.is_periodic


@pytest.mark.parametrize("lengths", [[1.0], [1, 2, 3, 4], [1.0, -1.0, 1.0], [1.0, np.nan]])
def test_bad_lengths_are_refused(lengths):
    with pytest.raises(ValueError, match="box"):
        Box(lengths)


def test_dict_round_trip():
    box = Box([1.0, 2.0, 3.0], periodic=[True, False, True], origin=[0.5, 0, 0])
    back = Box.from_dict(box.to_dict())
    assert np.array_equal(back.lengths, box.lengths) and np.array_equal(back.periodic, box.periodic)
    assert np.array_equal(back.origin, box.origin)


def test_faces_are_defined_once_and_shared_by_network_drain_and_pqs():
    from poregas.cli import drain as drain_cli
    from poregas.levelset import domain
    from poregas.network import network
    from poregas.packing.box import FACES, face_names

    assert face_names(2) == ("x-", "x+", "y-", "y+") and Box([1, 1, 1]).face_names == tuple(FACES)
    assert all(FACES[f] == (k // 2, k % 2) for k, f in enumerate(FACES))
    assert domain.FACES is FACES and network.FACE_NAMES == tuple(FACES) and drain_cli._FACES == tuple(FACES)
