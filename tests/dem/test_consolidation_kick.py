"""The dry sample's robustness probe of the consolidation test (poregas.dem.consolidation_kick)."""

from __future__ import annotations

import pytest

from poregas.dem.consolidation import ConsolidationConfig, consolidated_sample, consolidation_packing
from poregas.dem.consolidation_kick import carries_load, kicked_settlement


def _sample(seed: int, n: int):
    config = ConsolidationConfig(dim=2, n=n, seed=seed, bulk_modulus=5e7)
    return config, *consolidated_sample(config, consolidation_packing(config))


def test_without_a_kick_the_sample_stays_where_the_step_left_it(seed):
    # amplitude 0: the probe only holds the sample at rest under the step, which then does not move (a state the
    # rest criterion accepted creeps by less than 1e-6 of the length a record); 30 disks, about 1.5 s
    config, grains, dt = _sample(seed(7), 30)
    s, s_k = kicked_settlement(config, grains, dt, amplitude=0.0, steps=2000)
    assert s > 0 and s_k == pytest.approx(s, rel=0.01)


def test_the_probe_refuses_bad_input():
    config = ConsolidationConfig(dim=2, n=30, bulk_modulus=5e7)
    with pytest.raises(ValueError, match="amplitude"):
        kicked_settlement(config, None, 1e-7, amplitude=-0.1)
    with pytest.raises(ValueError, match="steps"):
        kicked_settlement(config, None, 1e-7, steps=-1)
    with pytest.raises(ValueError, match="kicks"):
        carries_load(config, kicks=0)


@pytest.mark.slow
def test_the_issue_13_sample_is_refused_and_its_neighbours_accepted():
    # about 8 CPU s a sample. The packs of issue 13 (fixed seeds, not shifted: the case itself): the 2-D 100-disk
    # sample of seed 2, which settled 14x its drained settlement in the coupled run, gives way to small kicks
    # (median s_k / s 4.6: 1.01, 3.6, 5.6, 14.0); those of seeds 1 and 4, which meet Terzaghi's end state, do
    # not (1.02-1.05, 0.99-1.02)
    def verdict(seed: int):
        return carries_load(
            ConsolidationConfig(dim=2, n=100, seed=seed, steps=100_000, records=30, bulk_modulus=5e7, grain_steps=10)
        )

    ok, ratios = verdict(2)
    assert not ok and sorted(ratios)[2] > 3.0, ratios
    for seed in (1, 4):
        ok, ratios = verdict(seed)
        assert ok and max(ratios) < 1.1, (seed, ratios)
