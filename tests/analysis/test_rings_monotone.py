"""Ring water: never rises with the curvature at a fixed set of rings, stays close to the exact toroidal ring."""

from __future__ import annotations

import numpy as np
import pytest

from poregas.analysis import ring_at_curvature, ring_geometry, ring_water
from poregas.analysis.rings import BETA_MAX
from poregas.drainage.testing import lattice_network

K_CAP = float(ring_geometry(np.array(BETA_MAX), 0.0)[0])  # kappa R = 4.098 where a touching ring reaches beta_max


def _contacts(radii: np.ndarray, gaps: np.ndarray, pore_volume: float = 1e6):
    """Two pores sharing every contact (each pore holds half of each ring); grains of the given radii."""
    nc = gaps.size
    net = lattice_network([(0, 1)], [(0, 0, 0)], [2.0], n_pores=2, contact_pores=[[0, 1]] * nc,
                          pore_volume=np.full(2, pore_volume))
    net.grain_radii = np.asarray(radii, float)
    net.contact_gap = np.asarray(gaps, float)
    return net


def _all_drained(net, curvature):
    return ring_water(net, curvature, np.array([-1, -1]), np.zeros(2, np.int64))


def _exact(curvature, radii, gaps):
    r = np.asarray(radii).reshape(-1, 2)
    rh = 2 * r[:, 0] * r[:, 1] / (r[:, 0] + r[:, 1])
    total = np.zeros_like(curvature)
    for k in range(rh.size):
        total += ring_at_curvature(curvature * rh[k], gaps[k] / 2 / rh[k])[0] * rh[k] ** 3
    return total


@pytest.mark.parametrize("with_gaps", [False, True])
def test_ring_volume_never_rises_with_curvature_at_a_fixed_set_of_rings(seed, with_gaps):
    rng = np.random.default_rng(seed(7))
    nc = 60
    radii = rng.uniform(0.4, 2.5, 2 * nc)
    gaps = rng.uniform(0.0, 0.01, nc) * (rng.random(nc) < 0.5) if with_gaps else np.zeros(nc)
    curv = np.concatenate([np.geomspace(0.2, 40.0, 6000), [40.0 + 1e-12]])
    out = _all_drained(_contacts(radii, gaps), curv)
    for key in ("volume", "volume_connected"):
        assert np.all(np.diff(out[key]) <= 0), f"{key} rises by {np.diff(out[key]).max():.3g}"
    assert out["volume"][0] > out["volume"][-1] > 0


def test_ring_volume_is_within_stated_tolerance_of_the_exact_toroidal_ring(seed):
    rng = np.random.default_rng(seed(8))
    curv = np.geomspace(0.3, 40.0, 2001)
    # one touching pair: 2e-4 away from the cap curvature, 1.2e-2 in the node interval that holds it
    for rho in rng.uniform(0.5, 2.0, 4):
        net = _contacts([rho, rho], np.zeros(1))
        v = _all_drained(net, curv)["volume"]
        err = np.abs(v / _exact(curv, [rho, rho], [0.0]) - 1)
        far = np.abs(np.log(curv * rho / K_CAP)) > 0.09
        assert err[far].max() < 2e-4
        assert err.max() < 1.2e-2
    # a pack-like mix of grain sizes (40 contacts): the worst relative error of the sum over the curvature range
    # measured 1.68e-3 +- 0.42e-3 over 200 seeds (largest 3.1e-3), so 4e-3 is the mean plus 5.4 sd; it can never
    # exceed the single-ring bound of 1.2e-2
    radii = rng.uniform(0.5, 2.0, 80)
    net = _contacts(radii, np.zeros(40))
    v = _all_drained(net, curv)["volume"]
    assert np.abs(v / _exact(curv, radii, np.zeros(40)) - 1).max() < 4e-3


@pytest.mark.parametrize("d", [0.0, 0.003])
def test_ring_at_curvature_inverts_the_ring_geometry(d):
    beta = np.linspace(0.08, BETA_MAX, 25)
    k, v, a = ring_geometry(beta, d)
    vv, aa = ring_at_curvature(k, d)
    np.testing.assert_allclose(vv, v, rtol=1e-9)
    np.testing.assert_allclose(aa, a, rtol=1e-9)
    capped, _ = ring_at_curvature(np.array([0.5 * k[-1]]), d)
    assert capped[0] == pytest.approx(v[-1], rel=1e-12)


def test_a_drained_pore_never_holds_more_ring_water_than_its_volume():
    # two large grains around a tiny pore: the equal split would put more ring water in it than it holds
    net = lattice_network([(0, 1), (1, 0)], [(0, 0, 0), (1, 0, 0)], [2.0, 2.0], n_pores=2,
                          contact_pores=[[0, 1]], pore_volume=[1e-3, 10.0])
    net.grain_radii = np.array([1.0, 1.0])
    curv = np.array([1.0, 2.0, 3.0])
    half_ring = 0.5 * ring_at_curvature(np.array([1.0]), 0.0)[0][0]
    assert half_ring > 1e-3  # the pore could not hold its share
    out = ring_water(net, curv, np.array([0, 5]), np.zeros(2, np.int64))  # only the tiny pore drains
    assert np.all(out["volume"] <= 1e-3 * (1 + 1e-12))
    # so draining it lowers Sw
    from poregas.analysis import drainage_curve

    sw = drainage_curve(net, curv, np.array([1, 5]), np.zeros(2, np.int64))["sw"]
    assert np.all(np.diff(sw) <= 0)
