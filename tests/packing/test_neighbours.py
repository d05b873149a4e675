"""Tests of the neighbour list (poregas.packing.neighbours) and the kernel form of the Box.

The list is compared with a brute-force O(N^2) search, which is exact: both test
the same ``|d| < r_i + r_j + skin`` with the same minimum image, so the pair sets
must be equal, not just close. Systems are small (<= 300 grains) and random over
the seeds of the ``seed`` fixture; each case draws several systems.
"""

from __future__ import annotations

import numba
import numpy as np
import pytest

from poregas.packing import Box, NeighbourList
from poregas.packing import _kernels as K


def _brute_force_pairs(x, r, skin, box: Box) -> set[tuple[int, int]]:
    d = x[None, :, :] - x[:, None, :]
    d = np.where(box.periodic, d - box.lengths * np.round(d / box.lengths), d)
    dist2 = (d**2).sum(-1)
    cut = r[None, :] + r[:, None] + skin
    ii, jj = np.nonzero(np.triu(dist2 < cut * cut, 1))
    return set(zip(ii.tolist(), jj.tolist()))


def _radii(rng, n: int, kind: str) -> np.ndarray:
    if kind == "mono":
        return np.ones(n)
    # log-uniform between 0.1 and 1: ratio 10:1, both ends present
    r = 10.0 ** rng.uniform(-1.0, 0.0, n)
    r[: min(n, 2)] = [0.1, 1.0][: min(n, 2)]
    return rng.permutation(r)


def _system(rng, dim: int, periodic, kind: str, skin: float, edge_cells: int | None = None):
    """Random grains in a box with a random origin; periodic axes get positions in any image,
    wall axes positions inside ``[origin, origin + L]`` (some exactly on a wall)."""
    n = int(rng.integers(2, 300))
    r = _radii(rng, n, kind)
    reach = float(np.sort(r)[-2:].sum()) + skin
    if edge_cells is not None:  # a box exactly edge_cells cells wide (cell edge 2 mean(r) + skin)
        lengths = np.full(dim, edge_cells * (2.0 * r.mean() + skin) * 1.001)
        lengths = np.where(Box(lengths, periodic).periodic, np.maximum(lengths, 2.0 * reach * 1.001), lengths)
    else:
        lengths = rng.uniform(2.0 * reach * 1.001, max(2.0 * reach * 1.001, 14.0), dim)
    box = Box(lengths, periodic=periodic, origin=rng.uniform(-5.0, 5.0, dim))
    u = rng.random((n, dim))
    u = np.where(box.periodic, u * 3.0 - 1.0, u)  # periodic axes: images -1, 0, 1
    x = box.origin + u * box.lengths
    walls = ~box.periodic
    if walls.any() and n >= 4:
        k = int(np.flatnonzero(walls)[0])
        x[0, k], x[1, k] = box.origin[k], box.upper[k]
    return x, r, box


_PERIODIC = {2: [True, [True, False], False], 3: [True, [True, False, True], [False, False, True], False]}


def _check_against_brute_force(x, r, box, skin):
    i, j = NeighbourList(box, skin).build(x, r)
    got = list(zip(i.tolist(), j.tolist()))
    assert len(set(got)) == len(got)  # no pair twice
    assert {(min(p), max(p)) for p in got} == _brute_force_pairs(x, r, skin, box)
    assert np.all(np.diff(i) >= 0)  # grain order
    assert np.all(r[i] >= r[j])  # found from the larger grain
    return len(got)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("kind", ["mono", "poly10"])
@pytest.mark.parametrize("skin", [0.0, 0.3])
def test_pairs_equal_a_brute_force_search_for_every_periodicity(dim, kind, skin, seed):
    rng = np.random.default_rng(seed(dim * 100 + (kind == "mono") * 10 + int(skin * 10)))
    found = 0
    for periodic in _PERIODIC[dim]:
        for _ in range(4):
            found += _check_against_brute_force(*_system(rng, dim, periodic, kind, skin), skin)
    assert found > 0  # the systems are dense enough to have pairs


@pytest.mark.parametrize("dim", [2, 3])
def test_pairs_equal_a_brute_force_search_in_a_box_three_cells_wide(dim, seed):
    rng = np.random.default_rng(seed(7 + dim))
    for periodic in _PERIODIC[dim]:
        for kind in ("mono", "poly10"):
            x, r, box = _system(rng, dim, periodic, kind, 0.3, edge_cells=3)
            cells = np.floor(box.lengths / (2.0 * r.mean() + 0.3))
            assert np.all(cells[~box.periodic] == 3) and (kind != "mono" or np.all(cells == 3))
            _check_against_brute_force(x, r, box, 0.3)


def test_a_dense_pack_outgrows_the_first_pair_arrays_and_still_lists_every_pair(seed):
    rng = np.random.default_rng(seed(31))
    n = 300
    box = Box([9.0, 9.0, 9.0])
    x, r = rng.random((n, 3)) * 9.0, np.full(n, 1.2)  # ~40 pairs per grain, 12 guessed
    assert _check_against_brute_force(x, r, box, 0.5) > 12 * n


def test_pairs_do_not_depend_on_the_number_of_threads(seed):
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("needs 2 numba threads")
    rng = np.random.default_rng(seed(41))
    n = 5000
    box = Box([14.0, 14.0, 14.0], periodic=[True, False, True], origin=[0.0, -2.0, 1.0])
    x, r = box.origin + rng.random((n, 3)) * box.lengths, _radii(rng, n, "poly10")
    before = numba.get_num_threads()
    out = []
    try:
        for t in (1, 2):
            numba.set_num_threads(t)
            i, j = NeighbourList(box, 0.3).build(x, r)
            out.append((i.copy(), j.copy()))
    finally:
        numba.set_num_threads(before)
    assert len(out[0][0]) > n
    assert np.array_equal(out[0][0], out[1][0]) and np.array_equal(out[0][1], out[1][1])


def test_needs_rebuild_exactly_when_a_grain_moved_more_than_half_the_skin():
    box = Box([10.0, 10.0, 10.0], periodic=[True, True, False])
    nl = NeighbourList(box, skin=0.5)
    x = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    assert nl.needs_rebuild(x)  # never built
    nl.build(x, np.ones(2))
    y = x.copy()
    y[1, 2] += 0.25  # exactly skin / 2 (all values exact in binary)
    assert not nl.needs_rebuild(y)
    y[1, 2] = np.nextafter(y[1, 2], np.inf)
    assert nl.needs_rebuild(y)
    y[1, 2] = x[1, 2] - 0.25  # the other way: the same
    assert not nl.needs_rebuild(y)
    y[0, 0] = 1.3  # another grain moved 0.3: the largest displacement counts
    assert nl.needs_rebuild(y)


def test_a_grain_wrapped_across_a_periodic_face_has_not_moved():
    box = Box([10.0, 10.0])
    nl = NeighbourList(box, skin=0.4)
    x = np.array([[9.9, 5.0], [5.0, 5.0]])
    nl.build(x, np.ones(2))
    y = x.copy()
    y[0, 0] = 0.05  # moved by 0.15 across the face, wrapped: 9.85 in raw coordinates
    assert not nl.needs_rebuild(y)
    y[0, 0] = 0.15  # moved by 0.25 > skin / 2
    assert nl.needs_rebuild(y)


def test_minimum_image_kernel_gives_the_bits_of_box_minimum_image(seed):
    rng = np.random.default_rng(seed(51))
    lengths = np.array([3.0, 7.3, 0.1])
    box = Box(lengths, periodic=[True, True, False])
    t = np.concatenate(
        [
            rng.uniform(-40.0, 40.0, (2000, 3)),
            np.outer(np.arange(-6, 7) * 0.5, lengths),  # exact half-integer multiples: the ties
            np.outer(np.arange(-6, 7) * 0.5, np.nextafter(lengths, 0)),
        ]
    )
    want = box.minimum_image(t)
    lengths_k, periodic_k, _ = box.kernel_form()
    got = np.array([[K.minimum_image(v, lengths_k[k], periodic_k[k]) for k, v in enumerate(row)] for row in t])
    assert np.array_equal(got, want)
    assert np.all(np.abs(got[:, :2]) <= 0.5 * lengths[:2] * (1.0 + 1e-12))  # round-off at the ties


def test_kernel_form_is_writable_contiguous_float_bool_float_arrays():
    box = Box([2.0, 3.0], periodic=[True, False], origin=[-1.0, 0.5])
    lengths, periodic, origin = box.kernel_form()
    for a, dtype in ((lengths, np.float64), (periodic, np.bool_), (origin, np.float64)):
        assert a.dtype == dtype and a.flags.c_contiguous and a.flags.writeable
    assert lengths.tolist() == [2.0, 3.0] and periodic.tolist() == [True, False] and origin.tolist() == [-1.0, 0.5]
    lengths[0] = 9.0  # a copy: the box is unchanged
    assert box.lengths[0] == 2.0


def test_a_grain_outside_the_box_along_a_wall_axis_is_refused_by_name():
    box = Box([10.0, 10.0], periodic=[True, False])
    nl = NeighbourList(box, skin=0.3)
    x = np.array([[1.0, 1.0], [25.0, 10.0], [3.0, 10.5]])  # x: periodic, any image; y = 10 is on the wall
    with pytest.raises(
        ValueError, match=r"grain 2 lies outside the box along the wall axis y: y = 10.5 not in \[0, 10\]"
    ):
        nl.build(x, np.ones(3))
    x[2, 1] = np.nan
    with pytest.raises(ValueError, match="grain 2 has a non-finite position"):
        nl.build(x, np.ones(3))
    x[2] = [8.0, 10.0]  # on the wall: accepted
    assert nl.build(x, np.ones(3))[0].size == 0


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: NeighbourList([10.0, 10.0], 0.3), "box must be a Box"),
        (lambda: NeighbourList(Box([10.0, 10.0]), -0.1), "skin must be finite and >= 0"),
        (lambda: NeighbourList(Box([10.0, 10.0]), "0.3"), "skin must be a number"),
        (lambda: NeighbourList(Box([10.0, 10.0]), 0.3).build(np.zeros((2, 3)), np.ones(2)), r"shape \(n, 2\)"),
        (lambda: NeighbourList(Box([10.0, 10.0]), 0.3).build(np.zeros((2, 2)), np.ones(3)), "2 positions but 3 radii"),
        (lambda: NeighbourList(Box([10.0, 10.0]), 0.3).build(np.zeros((2, 2)), [1.0, -1.0]), r"r\[1\] = -1"),
        (
            lambda: NeighbourList(Box([10.0, 4.0]), 0.3).build(np.zeros((2, 2)), np.ones(2)),
            r"less than half the periodic box length Ly = 4",
        ),
    ],
)
def test_bad_input_is_refused_in_one_line_naming_the_parameter(call, message):
    with pytest.raises((TypeError, ValueError), match=message):
        call()


def test_wall_axes_do_not_limit_the_box_size():
    # a box thinner than two grains along a wall axis is fine (no images there)
    box = Box([10.0, 1.5], periodic=[True, False])
    x = np.array([[1.0, 0.5], [2.5, 1.0], [9.5, 0.2]])
    _check_against_brute_force(x, np.ones(3), box, 0.2)


def test_the_build_kernel_reports_the_size_it_needs_and_fills_too_small_arrays_with_the_first_pairs(seed):
    rng = np.random.default_rng(seed(61))
    box = Box([9.0, 9.0, 9.0], periodic=[True, True, False])
    x, r = rng.random((300, 3)) * 9.0, np.full(300, 1.0)
    i, j = NeighbourList(box, 0.3).build(x, r)
    m = i.size
    si, sj = np.full(m // 2 + 1, -1, np.int64), np.full(m // 2, -1, np.int64)
    assert K.build_pairs(x, r, 0.3, *box.kernel_form(), si[:-1], sj) == m > 0
    assert np.array_equal(si[:-1], i[: m // 2]) and np.array_equal(sj, j[: m // 2]) and si[-1] == -1
    x[7, 2] = 9.5  # outside along the wall axis z: -1 - 7
    assert K.build_pairs(x, r, 0.3, *box.kernel_form(), si, np.empty_like(si)) == -8


def test_a_dilute_system_gets_larger_cells_instead_of_an_enormous_empty_grid():
    # 2 grains of radius 0.01 in a box of edge 1000: cells of edge 2 mean(r) would be 1.25e14 of them
    box = Box([1000.0, 1000.0, 1000.0], periodic=[True, True, False])
    x = np.array([[0.005, 1.0, 1.0], [999.99, 1.0, 1.0], [500.0, 500.0, 500.0]])
    i, j = NeighbourList(box, 0.0).build(x, np.full(3, 0.01))
    assert list(zip(i.tolist(), j.tolist())) == [(0, 1)]  # 0.015 apart through the x face
    assert NeighbourList(box, 0.0).build(x, np.zeros(3))[0].size == 0  # zero radii, zero skin: nothing touches


def test_cell_order_sorts_by_row_major_cell_and_keeps_ties_in_index_order():
    from poregas.packing.neighbours import cell_order

    x = np.array([[3.5, 0.5], [0.5, 3.5], [0.5, 0.5], [3.9, 0.1], [-0.2, 4.5], [0.6, 0.4]])
    # 4 x 4 cells of edge 1 over [0, 4)^2; positions outside count in the edge cells
    k = cell_order(x, np.zeros(2), np.array([4.0, 4.0]), 1.0)
    assert k.tolist() == [2, 5, 1, 4, 0, 3]
