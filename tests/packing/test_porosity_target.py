"""Packs at a prescribed porosity (``generate_packing(porosity=...)``): exact, overlap-free, not jammed.

Measured spread behind the bounds (``NUMBA_NUM_THREADS=1``, 300 equal spheres at
porosity 0.40, seeds 0-9): 4.34 +- 0.22 grain pairs per grain within 1e-6 R
(min 3.85); the jammed porosity of 300 equal spheres is 0.3562 +- 0.0019 (30 seeds,
max 0.3611).
"""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

from poregas.packing import TABLE1, JammingLimitError
from poregas.packing.generate import generate_packing


def _pairs_per_grain(pack, gap: float) -> float:
    pairs, _ = pack.pairs_within(gap * pack.mean_radius)
    return 2.0 * len(pairs) / pack.n


@pytest.mark.parametrize(
    "kw, porosity",
    [({}, 0.40), ({"distribution": "normal", "std": 0.5}, 0.38), ({"dim": 2}, 0.25)],
)
def test_porosity_target_is_met_to_round_off_with_no_overlap(seed, kw, porosity):
    for k in (0, 1):
        pack = generate_packing(300, seed=seed(k), porosity=porosity, **kw)
        # the box fixes the porosity of given radii: only round-off separates it from the target
        assert pack.porosity == pytest.approx(porosity, abs=1e-12)
        assert pack.max_overlap == 0.0


def test_grains_of_a_porosity_target_are_left_touching_not_spread_apart(seed):
    # the relaxation stops as soon as overlaps vanish, so grains stay touching (gaps ~1e-9 R):
    # 4.34 +- 0.22 pairs per grain within 1e-6 R at porosity 0.40 (300 grains, 10 seeds); a jammed pack
    # expanded uniformly to 0.40 has none
    z = [_pairs_per_grain(generate_packing(300, seed=seed(k), porosity=0.40), 1e-6) for k in (0, 1)]
    assert min(z) > 3.0


def test_porosity_and_target_fraction_are_the_same_target(seed):
    a = generate_packing(250, seed=seed(3), porosity=0.42)
    b = generate_packing(250, seed=seed(3), target_fraction=0.58)
    assert np.array_equal(a.centers, b.centers) and np.array_equal(a.box.lengths, b.box.lengths)


def test_a_target_next_to_jamming_is_met_whether_the_grains_relax_or_jam_first(seed):
    # 300 equal spheres jam at porosity 0.3562 +- 0.0019 (30 seeds, max 0.3611): at 0.366 the grains
    # placed at random jam first in 9 of 12 seeds (then they are jammed and expanded to it), else relax
    for k in (4, 5):
        pack = generate_packing(300, seed=seed(k), porosity=0.366)
        assert pack.porosity == pytest.approx(0.366, abs=1e-12)
        assert pack.max_overlap == 0.0


def test_porosity_below_the_jammed_one_is_refused_with_the_jammed_porosity(seed):
    with pytest.raises(JammingLimitError, match=r"porosity 0.3 is below what this pack jams at \(0\.3") as info:
        generate_packing(200, seed=seed(0), porosity=0.30)
    assert isinstance(info.value, ValueError)
    # the porosity named is that of the default (jammed) pack of the same seed, and it can be asked for
    jammed = generate_packing(200, seed=seed(0))
    assert info.value.jammed_porosity == pytest.approx(jammed.porosity, abs=1e-12)
    pack = generate_packing(200, seed=seed(0), porosity=info.value.jammed_porosity)
    assert pack.porosity == pytest.approx(jammed.porosity, abs=1e-12) and pack.max_overlap == 0.0


def test_table1_pack57_radii_can_be_packed_at_its_porosity(seed):
    # the study's call: radii of Table 1's pack 57 (jams near 0.31) at its published porosity 0.35
    row = next(r for r in TABLE1 if r.packing == 57)
    radii = row.distribution().sample(1500, np.random.default_rng(seed(5)))
    pack = generate_packing(radii.size, radii=radii, seed=seed(5), porosity=row.porosity)
    assert pack.porosity == pytest.approx(0.35, abs=1e-12)
    assert np.array_equal(pack.radii, radii)
    assert pack.max_overlap == 0.0


def test_default_jammed_pack_is_unchanged_bit_for_bit():
    # the pack of this seed since issue 16's schedule (secant stages, force_tol 3e-2); before it
    # (issues 10-15: sha256 66a14cd22fbd5b2e..., porosity 0.35580) the same seed gave a pack 0.00054 denser
    pack = generate_packing(n=800, distribution="mono", seed=11)
    digest = hashlib.sha256(pack.centers.tobytes() + pack.radii.tobytes()).hexdigest()
    assert digest.startswith("1cff3fd42dc077a9")
    assert pack.porosity == pytest.approx(0.35634, abs=5e-6)
