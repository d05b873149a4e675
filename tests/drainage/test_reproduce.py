"""What the issue asks drainage to reproduce, on packs made by ``generate_packing``.

Fast cases use 800-grain periodic packs (about 5,000 pores; sources averaged
over three seeds). The paper's sizes (3,000-7,000 grains) are ``slow``.
Tolerances are the spread of the paper's own statements (monodisperse packs
drain at C between 5 and 6; "about half" the throats open at the threshold;
S_w,irr 16-19 %) widened by the scatter of a small periodic cell.
"""

from __future__ import annotations

import numpy as np
import pytest

from poregas.drainage import drain
from poregas.network import extract_network
from poregas.packing import generate_packing


def _runs(net, **kw):
    return [drain(net, sources=5, seed=s, **kw) for s in range(3)]


def _mean(runs, key):
    return float(np.mean([getattr(r, key) for r in runs]))


@pytest.fixture(scope="module")
def mono():
    net = extract_network(generate_packing(n=800, distribution="mono", seed=11))
    return _runs(net), _runs(net, rings=False)


@pytest.fixture(scope="module")
def sorted14():
    pack = generate_packing(n=800, distribution="lognormal", sorting=1.4, seed=12)
    return pack, _runs(extract_network(pack))


def test_equal_spheres_drain_near_c_5_to_6_with_about_half_the_throats_open(mono):
    rings, _ = mono
    assert 5.0 <= _mean(rings, "threshold_curvature") <= 6.5
    assert 0.45 <= _mean(rings, "throats_open_at_threshold") <= 0.60
    # far fewer throats actually hold gas at that point
    assert _mean(rings, "throats_invaded_at_threshold") < _mean(rings, "throats_open_at_threshold") - 0.1
    assert all(np.isfinite(r.wrap_curvature) for r in rings)


def test_ring_connectivity_gives_paper_residual_saturation_and_throats_only_keeps_more(mono):
    rings, throats_only = mono
    assert 0.15 <= _mean(rings, "sw_irreducible") <= 0.21
    assert _mean(throats_only, "sw_irreducible") >= _mean(rings, "sw_irreducible") + 0.04


def test_wider_sorting_drains_at_lower_curvature_with_similar_residual_water(mono, sorted14):
    rings, _ = mono
    pack, wide = sorted14
    assert 1.3 < pack.trask_sorting < 1.5
    assert 2.0 <= _mean(wide, "threshold_curvature") <= 4.5
    assert _mean(wide, "threshold_curvature") < _mean(rings, "threshold_curvature") - 1.0
    assert abs(_mean(wide, "sw_irreducible") - _mean(rings, "sw_irreducible")) < 0.04


def _sw_where_connected_area_falls_below(res, level):
    frac = np.nan_to_num(res.curve["interface_area_connected_fraction"], nan=1.0)
    i = np.flatnonzero(frac < level)
    return float(res.curve["sw"][i[0]]) if i.size else 0.0


@pytest.mark.slow
def test_threshold_falls_as_sorting_widens_at_paper_sizes():
    thresholds, swirr, falls = [], [], []
    for s0 in (1.0, 1.2, 1.4, 1.6):
        kw = {"distribution": "mono"} if s0 == 1.0 else {"distribution": "lognormal", "sorting": s0}
        net = extract_network(generate_packing(n=3000, seed=21, **kw))
        runs = _runs(net)
        thresholds.append(_mean(runs, "threshold_curvature"))
        swirr.append(_mean(runs, "sw_irreducible"))
        falls.append(np.mean([_sw_where_connected_area_falls_below(r, 0.9) for r in runs]))
    assert np.all(np.diff(thresholds) < 0), thresholds
    assert 5.0 <= thresholds[0] <= 6.5
    assert max(swirr) - min(swirr) < 0.05 and 0.15 <= min(swirr) and max(swirr) <= 0.22, swirr
    # Fig. 9: the interface leaves the connected water earlier (at higher Sw) in the wider-sorted packs
    assert falls[2] > falls[0], falls


@pytest.mark.slow
def test_finite_network_of_the_same_pack_shows_the_boundary_effect():
    pack = generate_packing(n=3000, distribution="mono", seed=22)
    L = pack.box.lengths
    periodic = _runs(extract_network(pack))
    fin = extract_network(pack, sub_box=(0, L[0], 0, L[1], 0, L[2]))
    finite = [drain(fin, inlet=a, outlet=b) for a, b in (("x-", "x+"), ("y-", "y+"), ("z-", "z+"))]
    # water escapes through any cluster touching the outlet face, not only through a cell-wrapping one
    assert _mean(finite, "sw_irreducible") < _mean(periodic, "sw_irreducible") - 0.03
    # the percolation threshold itself is a bulk property: the same within the face-to-face scatter
    assert abs(_mean(finite, "threshold_curvature") - _mean(periodic, "threshold_curvature")) < 0.6
