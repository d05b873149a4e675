"""Drainage observables on hand-drawn networks with hand-counted answers."""

from __future__ import annotations

import numpy as np
import pytest

from poregas.analysis import CURVE_COLUMNS, drainage_curve, pendular_ring, ring_water
from poregas.drainage.testing import lattice_network


def _ring4():
    conns = [(0, 1), (1, 2), (2, 3), (3, 0)]
    shift = [(0, 0, 0), (0, 0, 0), (0, 0, 0), (1, 0, 0)]
    return lattice_network(conns, shift, [1.5, 2.5, 0.5, 1.0], n_pores=4, pore_volume=[1.0, 2.0, 3.0, 4.0])


def test_saturations_menisci_and_invaded_throats_are_hand_counts():
    net = _ring4()
    ds = np.array([-1, 1, 3, 2])
    until = np.array([0, 1, 1, 2])
    cur = drainage_curve(net, np.array([1.0, 2.0, 3.0]), ds, until)
    assert set(CURVE_COLUMNS) <= set(cur)
    np.testing.assert_allclose(cur["sw"], [0.9, 0.7, 0.3])
    np.testing.assert_allclose(cur["sw_connected"], [0.9, 0.4, 0.0])
    np.testing.assert_array_equal(cur["menisci"], [2, 2, 2])
    np.testing.assert_array_equal(cur["menisci_connected"], [2, 1, 0])
    np.testing.assert_allclose(cur["throats_invaded_fraction"], [0.0, 0.25, 0.5])
    a = net.throat_area
    np.testing.assert_allclose(cur["interface_area"], [a[0] + a[3], a[1] + a[3], a[1] + a[2]])
    np.testing.assert_allclose(cur["interface_area_connected_fraction"],
                               [1.0, a[3] / (a[1] + a[3]), 0.0], atol=1e-12)


def test_ring_water_follows_the_exact_ring_at_every_step():
    net = lattice_network([(0, 1), (1, 0)], [(0, 0, 0), (1, 0, 0)], [2.0, 2.0], n_pores=2,
                          contact_pores=[[0, 1]])
    curv = np.array([2.0, 3.0, 4.0, 6.0, 8.0, 13.0])
    ds = np.array([-1, 2])
    until = np.array([0, 2])
    out = ring_water(net, curv, ds, until)
    v, a = pendular_ring(curv, np.ones(6), np.ones(6), np.zeros(6))
    share = np.array([0.5, 0.5, 1.0, 1.0, 1.0, 1.0])
    np.testing.assert_allclose(out["volume"], share * v, rtol=3e-3)
    np.testing.assert_allclose(out["area"], share * a, rtol=3e-3)
    np.testing.assert_allclose(out["volume_connected"], np.where(np.arange(6) < 2, 0.5 * v, 0.0), rtol=3e-3)
    # a fully formed ring (both pores drained, from step 2) is disconnected whatever the rule
    off = ring_water(net, curv, ds, np.array([0, 0]))
    assert np.all(off["volume_connected"] == 0) and np.allclose(off["volume"], out["volume"])


def test_ring_water_is_exact_for_unequal_grains_with_a_gap():
    net = lattice_network([(0, 1), (1, 0)], [(0, 0, 0), (1, 0, 0)], [2.0, 2.0], n_pores=3,
                          contact_pores=[[0, 1, 2]])
    net.grain_radii[:] = [0.6, 1.7]
    net.contact_gap[:] = [0.02]
    net.r_avg = 1.15
    curv = np.linspace(1.5, 12.0, 17)
    ds = np.array([-1, 5, 17])
    out = ring_water(net, curv, ds, np.zeros(3, np.int64))
    v, _ = pendular_ring(curv / net.r_avg, np.full(17, 0.6), np.full(17, 1.7), np.full(17, 0.02))
    share = np.where(np.arange(17) < 5, 1 / 3, 2 / 3)
    np.testing.assert_allclose(out["volume"], share * v, rtol=3e-3)


@pytest.mark.parametrize("rings", [True, False])
def test_curve_is_monotone_in_saturation_for_a_lattice(rings, seed):
    from poregas.drainage import drain
    from poregas.drainage.testing import cubic_lattice

    res = drain(cubic_lattice(8, seed=seed(4)), sources=2, seed=seed(0), dc=0.2, rings=rings)
    c = res.curve
    assert np.all(np.diff(c["sw"] - c["sw_rings"]) <= 1e-12)  # pore water only leaves
    assert np.all(c["sw_connected"] <= c["sw"] + 1e-12)
    assert np.all(np.diff(c["throats_invaded_fraction"]) >= 0)


@pytest.mark.parametrize("schedule", [np.linspace(1.0, 9.0, 161), np.sort(np.random.default_rng(1).uniform(0, 10, 50)),
                                      np.array([2.0]), 0.05 * np.arange(-20, 200)])
def test_step_index_equals_searchsorted_left(schedule):
    from poregas.analysis.observables import step_index

    rng = np.random.default_rng(2)
    values = np.concatenate([rng.uniform(-2, 12, 5000), schedule, schedule + 1e-15, schedule - 1e-15,
                             [np.inf, -np.inf]])
    np.testing.assert_array_equal(step_index(schedule, values), np.searchsorted(schedule, values, side="left"))
