"""What the issue asks drainage to reproduce, on packs made by ``generate_packing``.

One small periodic cell scatters too much to carry a statistical claim: over 24
packs of 800 grains (about 4,900 pores), the mean of three source sets has a
pack-to-pack sd of 0.17 in the threshold and 0.010-0.018 in S_w,irr. So the fast
cases average ``PACKS`` = 6 packs per sorting (three source sets each), and each
bound below is the measured mean of 24 packs (seeds 0-23, the ``seed`` fixture's
shift 0) plus or minus at least 4 standard errors of a 6-pack mean (sd / sqrt(6)),
as stated beside it; the paper's sizes (3,000 grains) are ``slow``. The wider
sorting is the truncated normal of the paper's Table 1 (a lognormal of S0 1.4
holds, in 4 % of 800-grain samples, two grains too large for the periodic cell,
which the generator refuses).

"About half" the throats open at the threshold is the empirical drainage
threshold of equal-sphere packs that the paper cites (Bryant et al. 1996), not a
bond-percolation threshold (about 0.39 on a 4-coordinated lattice).
"""

from __future__ import annotations

import numpy as np
import pytest

from poregas.drainage import drain
from poregas.network import extract_network
from poregas.packing import generate_packing


PACKS = 6  # packs per sorting in the fast cases


def _runs(net, seed, **kw):
    """Drain ``net`` from three sets of five random source pores."""
    return [drain(net, sources=5, seed=seed(s), **kw) for s in range(3)]


def _mean(runs, key):
    """Mean of ``key`` over runs (every pack has the same number of runs: the mean of the pack means)."""
    return float(np.mean([getattr(r, key) for r in runs]))


def _packs(seed, first, **kw):
    """``PACKS`` periodic 800-grain packs, seeds ``first, first + 2, ...`` (shifted)."""
    return [generate_packing(n=800, seed=seed(first + 2 * k), **kw) for k in range(PACKS)]


@pytest.fixture(scope="module")
def mono(seed):
    nets = [extract_network(p) for p in _packs(seed, 11, distribution="mono")]
    return [r for n in nets for r in _runs(n, seed)], [r for n in nets for r in _runs(n, seed, rings=False)]


@pytest.fixture(scope="module")
def sorted14(seed):
    packs = _packs(seed, 12, distribution="normal", sorting=1.4)
    return packs, [r for p in packs for r in _runs(extract_network(p), seed)]


def test_equal_spheres_drain_near_c_5_to_6_with_about_half_the_throats_open(mono):
    rings, _ = mono
    # 24 packs: threshold 6.02 +- 0.17 (mean +- sd; a 6-pack mean: se 0.068, 7 se below 6.5),
    # open fraction 0.526 +- 0.016 (se 0.0066: both bounds 11 se away)
    assert 5.0 <= _mean(rings, "threshold_curvature") <= 6.5
    assert 0.45 <= _mean(rings, "throats_open_at_threshold") <= 0.60
    # far fewer throats actually hold gas at that point: open - invaded 0.251 +- 0.045 (se 0.018, 8 se above 0.1)
    assert _mean(rings, "throats_invaded_at_threshold") < _mean(rings, "throats_open_at_threshold") - 0.1
    assert all(np.isfinite(r.wrap_curvature) for r in rings)


def test_ring_connectivity_gives_paper_residual_saturation_and_throats_only_keeps_more(mono):
    rings, throats_only = mono
    # the paper: 16.75 % for equal spheres. 24 packs: pore water 0.160 +- 0.010, with the rings'
    # water at the default c_irreducible = 15 0.171 +- 0.010 (mean +- sd; a 6-pack mean: se 0.0042,
    # each bound >= 4.8 se away)
    assert 0.14 <= _mean(rings, "sw_irreducible_pores") <= 0.19
    assert 0.15 <= _mean(rings, "sw_irreducible_with_rings") <= 0.21
    assert all(r.sw_irreducible_with_rings > r.sw_irreducible_pores for r in rings)  # ring water > 0, any pack
    # throats only traps more pore water: +0.0785 +- 0.016 (se 0.0065, 5.9 se above 0.04)
    assert _mean(throats_only, "sw_irreducible_pores") >= _mean(rings, "sw_irreducible_pores") + 0.04


def test_wider_sorting_drains_at_lower_curvature_with_similar_residual_water(mono, sorted14):
    rings, _ = mono
    packs, wide = sorted14
    # S0 of an 800-grain sample: 1.398 +- 0.019 (sd), so each bound is 5 sd away
    assert all(1.3 < p.trask_sorting < 1.5 for p in packs)
    # 24 packs: 4.17 +- 0.17 (se 0.07 for 6). The paper's 2-3 for S0 > 1.2 is not reproduced (the study
    # reports that comparison); the bounds only guard against regressions, both > 11 se away
    assert 3.0 <= _mean(wide, "threshold_curvature") <= 5.0
    # mono - wide: 1.85 +- 0.24 (sd of a pair of packs; se 0.097 for 6 pairs, 8.7 se above 1.0)
    assert _mean(wide, "threshold_curvature") < _mean(rings, "threshold_curvature") - 1.0
    # "similar" residual water: mono - wide is +0.0133 +- 0.0042 (se over 24 pairs, rings at C = 15;
    # +0.0097 +- 0.0042 for the pore water alone): equal spheres hold slightly more. A 6-pair mean
    # scatters 0.0083 (sd 0.0203 / sqrt(6)), so |difference| < 0.05 is that mean + 4.4 se: similar
    # means within 5 % saturation
    diff = _mean(rings, "sw_irreducible_with_rings") - _mean(wide, "sw_irreducible_with_rings")
    assert abs(diff) < 0.05


@pytest.mark.slow  # paper-size statistics: eight 3,000-grain packs
def test_threshold_falls_as_sorting_widens_at_paper_sizes(seed):
    # two 3,000-grain packs per sorting (truncated normal, as the paper's Table 1). Per pack, over 8
    # packs (seeds 0-7): thresholds 6.08 / 5.53 / 4.15 / 3.08 for S0 1.0 / 1.2 / 1.4 / 1.6, sd <= 0.14;
    # the smallest step, 1.0 -> 1.2, is 0.556 +- 0.116 (sd), so a 2-pack mean is 6.8 se above 0, and
    # 6.5 is 6.3 se above the mono mean. Pore water 0.164 / 0.158 / 0.155 / 0.158, sd 0.006-0.011
    # (2-pack se <= 0.0081): a difference of 0.05 between any two 2-pack means is >= 4.8 se from the
    # measured difference, and 0.12 / 0.20 lie >= 4.7 se outside every mean
    thresholds, swirr = [], []
    for s0 in (1.0, 1.2, 1.4, 1.6):
        kw = {"distribution": "mono"} if s0 == 1.0 else {"distribution": "normal", "sorting": s0}
        nets = [extract_network(generate_packing(n=3000, seed=seed(21 + 10 * k), **kw)) for k in range(2)]
        runs = [r for n in nets for r in _runs(n, seed)]
        thresholds.append(_mean(runs, "threshold_curvature"))
        swirr.append(_mean(runs, "sw_irreducible_pores"))
    assert np.all(np.diff(thresholds) < 0), thresholds
    assert 5.0 <= thresholds[0] <= 6.5
    assert max(swirr) - min(swirr) < 0.05 and 0.12 <= min(swirr) and max(swirr) <= 0.20, swirr
    # Not asserted: Fig. 9's "the interface leaves the connected water earlier (at higher Sw) in the
    # wider-sorted packs". Sw where the connected interface fraction first falls below 0.9, S0 1.4
    # minus mono, one 3,000-grain pack each: +0.036 +- 0.104 (mean +- sd, 8 packs), no effect a test
    # of a few packs could resolve.


@pytest.mark.slow  # paper-size statistics: three 3,000-grain packs, 18 drainages
def test_finite_network_of_the_same_pack_shows_the_boundary_effect(seed):
    # three 3,000-grain equal-sphere packs; per pack (8 packs, seeds 0-7) periodic - finite pore water
    # is 0.0459 +- 0.0070 (mean +- sd; 3-pack se 0.0040, 0.025 is 5.2 se below) and finite - periodic
    # threshold 0.19 +- 0.15 (3-pack se 0.089, 0.6 is 4.6 se above)
    periodic, finite = [], []
    for k in range(3):
        pack = generate_packing(n=3000, distribution="mono", seed=seed(22 + 10 * k))
        L = pack.box.lengths
        periodic += _runs(extract_network(pack), seed)
        fin = extract_network(pack, sub_box=(0, L[0], 0, L[1], 0, L[2]))
        finite += [drain(fin, inlet=a, outlet=b) for a, b in (("x-", "x+"), ("y-", "y+"), ("z-", "z+"))]
    # water escapes through any cluster touching the outlet face, not only through a cell-wrapping one
    assert _mean(finite, "sw_irreducible_pores") < _mean(periodic, "sw_irreducible_pores") - 0.025
    # the percolation threshold itself is a bulk property: the same within the face-to-face scatter
    assert abs(_mean(finite, "threshold_curvature") - _mean(periodic, "threshold_curvature")) < 0.6
