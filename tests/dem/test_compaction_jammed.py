"""DEM packing without friction starts from the FIRE jammed pack of the same grains: it is that pack, compressed.

A frictionless pack at the small stress p = 1e-4 E is the jammed pack squeezed by a strain of order p over the
pack's modulus (measured 0.0008-0.0016 of porosity at 300 equal spheres, seeds 1-12, and 0.0009-0.0016 at 500,
seeds 1-6): denser than its FIRE start, never looser, far from the frictional packs (0.43 at mu = 0.5). At 150
spheres 2 of 11 partly ordered FIRE packs crystallised instead (see ``test_compaction.py``). The same dilute
start gives the same bytes.
"""

from __future__ import annotations

import numpy as np

from poregas.dem.compaction import REST_UNBALANCED, dem_compaction, jammed_start
from poregas.packing import generate_packing

_N = 300


def test_the_frictionless_dem_pack_is_its_jammed_start_compressed(seed):
    start = generate_packing(_N, seed=seed(5), porosity=0.6)
    jammed = jammed_start(start)
    res = dem_compaction(start, 0.0)
    assert np.array_equal(res.packing.radii, start.radii)
    assert 0.0 < jammed.porosity - res.packing.porosity < 0.003
    assert res.unbalanced_force <= REST_UNBALANCED and 5.5 <= res.coordination <= 6.5


def test_the_jammed_start_is_the_same_for_the_same_dilute_start(seed):
    start = generate_packing(_N, seed=seed(6), porosity=0.6)
    a, b = jammed_start(start), jammed_start(start)
    assert np.array_equal(a.centers, b.centers) and np.array_equal(a.box.lengths, b.box.lengths)
    other = generate_packing(_N, seed=seed(7), porosity=0.6)
    assert not np.array_equal(jammed_start(other).centers, a.centers)
