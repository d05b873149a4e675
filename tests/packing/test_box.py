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


def _brute_images(box, x, reach, lower, upper, k=4):
    """Every copy x_i + s L (|s_a| <= k on periodic axes, 0 on wall axes) inside the shell, as a set."""
    found = set()
    rng = [range(-k, k + 1) if p else (0,) for p in box.periodic]
    for s in np.stack(np.meshgrid(*rng, indexing="ij"), -1).reshape(-1, box.dim):
        p = x + s * box.lengths
        ok = np.all(((p >= lower - reach) & (p < upper + reach)) | ~box.periodic, axis=1)
        found |= {(int(i), tuple(int(v) for v in s)) for i in np.flatnonzero(ok)}
    return found


@pytest.mark.parametrize("periodic", [[True, True, True], [True, False, True], [False, False, False], [False, True]])
def test_images_are_every_copy_within_reach_along_periodic_axes_only(periodic, seed):
    rng = np.random.default_rng(seed(5))
    d = len(periodic)
    box = Box([3.0, 2.0, 2.5][:d], periodic=periodic, origin=[0.5, -1.0, 0.0][:d])
    x = box.origin + rng.uniform(-0.2, 1.2, (60, d)) * box.lengths  # some outside the cell
    for reach, lower, upper in ((0.0, None, None), (0.7, None, None), (2.6, None, None),
                                (0.3, box.origin - 4.0, box.origin - 1.0)):
        lo = box.origin if lower is None else lower
        hi = box.upper if upper is None else upper
        c, index, shift = box.images(x, reach, lower=lower, upper=upper)
        assert np.array_equal(c, x[index] + shift * box.lengths)  # the same bits as the callers' formula
        assert np.all(shift[:, ~box.periodic] == 0)
        got = [(int(i), tuple(int(v) for v in s)) for i, s in zip(index, shift)]
        assert len(set(got)) == len(got) and set(got) == _brute_images(box, x, reach, lo, hi)


def test_images_come_primary_first_then_by_shift_length_then_lexicographic():
    box = Box([1.0, 1.0])
    x = np.array([[0.5, 0.5], [0.1, 0.9]])
    c, index, shift = box.images(x, 1.2)
    assert index[:2].tolist() == [0, 1] and not shift[:2].any()
    norm = np.abs(shift).sum(axis=1)
    assert np.all(np.diff(norm) >= 0)
    keys = [tuple(s) for s in shift]
    runs = [keys[k] for k in range(len(keys)) if k == 0 or keys[k] != keys[k - 1]]
    for a, b in zip(runs, runs[1:]):  # within one |shift|, shifts ascend lexicographically
        if sum(map(abs, a)) == sum(map(abs, b)):
            assert a < b
    for s in set(keys):  # within one shift, points keep their order
        assert np.all(np.diff(index[[k for k, t in enumerate(keys) if t == s]]) > 0)


def test_images_of_a_wall_box_are_the_points_themselves():
    box = Box([1.0, 1.0, 1.0], periodic=False)
    x = np.array([[5.0, -3.0, 0.5], [0.5, 0.5, 0.5]])
    c, index, shift = box.images(x, 10.0)
    assert np.array_equal(c, x) and index.tolist() == [0, 1] and not shift.any()


@pytest.mark.parametrize("args, message", [
    ((np.zeros((2, 2)), 1.0), r"points must have shape \(n, 3\)"),
    ((np.zeros((2, 3)), -1.0), "reach must be finite and >= 0"),
    ((np.array([[0.0, np.nan, 0.0]]), 1.0), "point 0 is not finite"),
])
def test_images_refuse_bad_input_naming_it(args, message):
    with pytest.raises(ValueError, match=message):
        Box([1.0, 1.0, 1.0]).images(*args)


def test_minimum_image_of_half_a_period_keeps_its_sign():
    box = Box([2.0, 2.0], periodic=[True, False])
    assert box.minimum_image(np.array([[1.0, 3.0], [-1.0, -3.0], [3.0, 0.0]])).tolist() == [
        [1.0, 3.0], [-1.0, -3.0], [-1.0, 0.0]]


def test_boxes_compare_by_value_and_hash_alike():
    a = Box([1.0, 2.0, 3.0], periodic=[True, False, True], origin=[0.0, -0.0, 1.0])
    b = Box.from_dict(Box([1.0, 2.0, 3.0], periodic=[True, False, True], origin=[0.0, 0.0, 1.0]).to_dict())
    assert a == b and hash(a) == hash(b)
    assert a != Box([1.0, 2.0, 3.0], periodic=True, origin=[0.0, 0.0, 1.0]) and a != Box([1.0, 2.0, 3.0])
