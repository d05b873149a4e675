"""The periodic tessellation in slabs: the same cells (and network, up to pore order) as in one piece."""

from __future__ import annotations

import functools

import numpy as np
import pytest

from poregas.drainage import drain
from poregas.network import extract, extract_network
from poregas.network.geometry import tetra_volume
from poregas.network.tessellation import periodic_cells
from poregas.network.topology import _canonical


def _cell_keys(grains: np.ndarray, shifts: np.ndarray) -> np.ndarray:
    """One row per cell that does not depend on its vertex order or on which of its translates is listed."""
    key, _, _ = _canonical(grains, shifts)
    return key


def _order(key: np.ndarray) -> np.ndarray:
    return np.lexsort(key.T[::-1])


@pytest.mark.parametrize("regular", [False, True])
@pytest.mark.parametrize("slabs", [2, 3, 7])
def test_slabs_give_the_same_cells(poly_pack, regular, slabs):
    c, r, L = (
        poly_pack.centers - poly_pack.box.origin,
        poly_pack.radii,
        poly_pack.box.lengths,
    )
    one = periodic_cells(c, r, L, regular=regular, slabs=1)
    cut = periodic_cells(c, r, L, regular=regular, slabs=slabs)
    ka, kb = _cell_keys(one.grains, one.shifts), _cell_keys(cut.grains, cut.shifts)
    assert len(ka) == len(kb)
    np.testing.assert_array_equal(ka[_order(ka)], kb[_order(kb)])
    # each cell once, the box tiled exactly, every vertex the grain centre in its image
    assert len(np.unique(kb, axis=0)) == len(kb)
    assert tetra_volume(cut.positions).sum() == pytest.approx(
        poly_pack.box.volume, rel=1e-12
    )
    np.testing.assert_allclose(cut.positions, c[cut.grains] + cut.shifts * L, atol=1e-9)


def test_slabs_are_the_same_for_any_thread_count(poly_pack):
    import numba

    c, r, L = (
        poly_pack.centers - poly_pack.box.origin,
        poly_pack.radii,
        poly_pack.box.lengths,
    )
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        a = periodic_cells(c, r, L, slabs=3)
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
        b = periodic_cells(c, r, L, slabs=3)
    finally:
        numba.set_num_threads(before)
    np.testing.assert_array_equal(a.grains, b.grains)
    np.testing.assert_array_equal(a.shifts, b.shifts)
    np.testing.assert_array_equal(a.positions, b.positions)


def test_slabs_refuse_a_bad_count(poly_pack):
    with pytest.raises(ValueError, match="slabs"):
        periodic_cells(
            poly_pack.centers, poly_pack.radii, poly_pack.box.lengths, slabs=0
        )


@pytest.mark.parametrize("tess", ["delaunay", "regular"])
def test_network_from_slabs_is_the_same_network(poly_pack, monkeypatch, tess):
    one = extract_network(poly_pack, tessellation=tess)
    monkeypatch.setattr(
        extract, "periodic_cells", functools.partial(periodic_cells, slabs=3)
    )
    cut = extract_network(poly_pack, tessellation=tess)
    assert (cut.n_pores, cut.n_throats, cut.n_contacts) == (
        one.n_pores,
        one.n_throats,
        one.n_contacts,
    )
    # the same pores, matched by their vertices (grain, image) in the pore frame
    ka = _cell_keys(one.pore_grains, one.pore_grain_shift)
    kb = _cell_keys(cut.pore_grains, cut.pore_grain_shift)
    ia, ib = _order(ka), _order(kb)
    np.testing.assert_array_equal(ka[ia], kb[ib])
    np.testing.assert_allclose(
        cut.pore_volume[ib], one.pore_volume[ia], rtol=1e-12, atol=1e-12
    )
    np.testing.assert_allclose(
        cut.pore_r_inscribed[ib], one.pore_r_inscribed[ia], rtol=1e-12, atol=1e-12
    )
    np.testing.assert_allclose(cut.pore_coords[ib], one.pore_coords[ia], atol=1e-9)
    assert cut.pore_volume.sum() == pytest.approx(one.pore_volume.sum(), rel=1e-12)
    np.testing.assert_allclose(
        np.sort(cut.throat_r_inscribed),
        np.sort(one.throat_r_inscribed),
        rtol=1e-12,
        atol=1e-12,
    )
    np.testing.assert_allclose(
        np.sort(cut.contact_gap), np.sort(one.contact_gap), rtol=1e-12, atol=1e-12
    )
    # every pore has four neighbours, and V - E + F - T = 0 on the 3-torus
    assert np.all(np.bincount(cut.throat_conns.ravel(), minlength=cut.n_pores) == 4)
    assert poly_pack.n - cut.n_edges + cut.n_throats - cut.n_pores == 0
    # drainage from the same source pores gives the same curve
    src = ia[:5]
    pos = np.empty(len(ib), dtype=np.int64)
    pos[ia] = np.arange(len(ia))
    same = ib[pos[src]]
    a, b = drain(one, sources=src, seed=0), drain(cut, sources=same, seed=0)
    assert a.threshold_curvature == b.threshold_curvature
    np.testing.assert_allclose(b.curve["sw"], a.curve["sw"], rtol=1e-12, atol=1e-12)
