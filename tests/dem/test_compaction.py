"""DEM packing: frictional compaction gives stable packs from random close (mu = 0) to loose (mu = 0.5).

The issue's bounds: equal spheres at mu = 0.5 come out at porosity 0.37-0.45 with
4-6 contacts per non-rattler (isostatic frictional packs approach d + 1 = 4,
random loose packing is ~0.45: Silbert 2010, Song et al. 2008); at mu = 0 they
match the generator's frictionless jammed packs (porosity <= 0.37; the FIRE
packs are at 0.355, isostatic z = 2d = 6). 150 spheres per frictional pack, two seeds;
300 per frictionless one (its DEM starts from the FIRE jammed pack, and 2 of 11 such
150-sphere packs, partly ordered already at 0.324 and 0.336, crystallised under the
stress-controlled cell, porosity 0.287-0.293; none of 12 at 300 spheres did).
"""

from __future__ import annotations

import numpy as np
import pytest

from poregas.dem.compaction import REST_UNBALANCED, coordination_number, dem_compaction
from poregas.packing import Box, Packing, generate_packing

_N = 150


@pytest.fixture(scope="module")
def packs(seed):
    out = {}
    for mu in (0.0, 0.5):
        for k in (1, 2):
            start = generate_packing(_N if mu else 2 * _N, seed=seed(k), porosity=0.6)
            out[(mu, k)] = dem_compaction(start, mu)
    return out


def test_frictional_equal_spheres_are_loose_and_near_isostatic(packs):
    for k in (1, 2):
        res = packs[(0.5, k)]
        assert 0.37 <= res.packing.porosity <= 0.45
        assert 4.0 <= res.coordination <= 6.0


def test_frictionless_equal_spheres_match_the_jammed_packs(packs):
    for k in (1, 2):
        res = packs[(0.0, k)]
        assert res.packing.porosity <= 0.37
        assert 5.5 <= res.coordination <= 6.5  # isostatic: 2d = 6 (finite pressure adds a few contacts)


def test_porosity_rises_with_friction(packs):
    rise = [packs[(0.5, k)].packing.porosity - packs[(0.0, k)].packing.porosity for k in (1, 2)]
    assert min(rise) > 0.03


def test_packs_are_at_rest_under_the_small_stress_with_small_overlaps(packs):
    for res in packs.values():
        assert res.unbalanced_force <= REST_UNBALANCED
        assert res.pressure == pytest.approx(1e-4, rel=0.05)
        assert res.packing.max_overlap < 0.01  # overlaps ~ p/E = 1e-4 of R, far below the 5 % a file allows
        assert res.packing.periodic and np.all(res.packing.radii == 1.0)


def test_coordination_counts_touching_neighbours_of_a_square_lattice():
    # a 4 x 4 periodic square lattice of disks overlapping by 1e-6: every disk touches exactly 4
    g = np.arange(4) * (2.0 - 1e-6)
    x = np.array([(a, b) for a in g for b in g]) + 0.5
    pack = Packing(x, np.ones(16), Box([4 * (2.0 - 1e-6)] * 2, periodic=True))
    assert coordination_number(pack) == 4.0


def test_generate_packing_dem_method_gives_the_same_pack_for_a_seed(seed):
    a = generate_packing(80, method="dem", friction=0.5, seed=seed(3))
    b = generate_packing(80, method="dem", friction=0.5, seed=seed(3))
    assert np.array_equal(a.centers, b.centers) and np.array_equal(a.box.lengths, b.box.lengths)
    assert a.n == 80 and a.porosity > 0.37


@pytest.mark.parametrize("kw, message", [
    ({"method": "dem"}, "method='dem' needs friction"),
    ({"friction": 0.5}, "friction applies to method='dem' only"),
    ({"method": "dem", "friction": -1.0}, "friction must be finite and >= 0"),
    ({"method": "dem", "friction": 0.5, "porosity": 0.4}, "method='dem' makes its own porosity"),
    ({"method": "fire"}, "method must be one of jam, dem"),
])
def test_generate_packing_refuses_bad_method_arguments(kw, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        generate_packing(50, **kw)


@pytest.mark.slow
@pytest.mark.parametrize("mu", [0.0, 0.5])
def test_the_widest_table1_distribution_comes_to_rest(mu, seed):
    # S0 1.64 (Table 1 pack 56: radii 0.05-3 R_mean) did not come to rest before density scaling; 150 grains,
    # about a minute each on one thread. Wide sorting fills the large grains' pores with small ones: porosity
    # below the equal spheres' at the same friction (0.36 / 0.43 here; 0.394 measured at 500 grains, mu = 0.5)
    from poregas.packing import TABLE1

    row = next(r for r in TABLE1 if r.packing == 56)
    start = generate_packing(_N, seed=seed(3), distribution=row.distribution(), mean_radius=row.mean_radius,
                             porosity=0.6)
    res = dem_compaction(start, mu)
    assert res.unbalanced_force <= REST_UNBALANCED and res.pressure == pytest.approx(1e-4, rel=0.05)
    assert 0.25 <= res.packing.porosity <= (0.36 if mu == 0.0 else 0.43)
