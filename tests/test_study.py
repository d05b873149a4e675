"""poregas.study: the paper's numbers, the comparison rows, the sediments and the per-sediment seeds."""

import dataclasses

import numpy as np
import pytest

from poregas.packing import make_distribution
from poregas.packing.distributions import TABLE1, sorting_of
from poregas.study import (
    FLAG_RELATIVE,
    PAPER_CLAIMS,
    Sediment,
    compare_value,
    compare_with_paper,
    default_sediments,
    paper_claim,
    porosity_effect,
    run_study,
    study_sediment,
)

KEYS = {"quantity", "sediment", "paper", "poregas", "difference", "relative_difference", "flagged", "likely_reason"}


def _table(**over):
    """A study table of three sediments (equal spheres, S0 1.05, S0 1.3) with values the tests set."""
    t = {
        "sediment": ["mono", "narrow", "wide"],
        "paper_pack": ["", "", ""],
        "trask_sorting": [1.0, 1.05, 1.3],
        "std_radius": [0.0, 0.04, 0.35],
        "mean_radius": [1.0, 1.0, 1.0],
        "porosity_target": [np.nan, np.nan, np.nan],
        "porosity": [0.355, 0.354, 0.335],
        "threshold_curvature": [5.5, 5.5, 2.5],
        "throats_open_at_threshold": [0.5, 0.5, 0.5],
        "sw_irreducible_pores": [0.1675, 0.19, 0.19],
        "sw_irreducible_with_rings": [0.1675, 0.19, 0.19],
        "c_irreducible": [10.0, 10.0, 10.0],
    }
    t.update(over)
    return t


def _same_row(a: dict, b: dict) -> bool:
    """Equal rows, NaN equal to NaN."""
    return a.keys() == b.keys() and all(
        (x == y) or (isinstance(x, float) and isinstance(y, float) and np.isnan(x) and np.isnan(y))
        for x, y in ((a[k], b[k]) for k in a))


def _find(rows, quantity_part, sediment_part):
    hits = [r for r in rows if r["quantity"].startswith(quantity_part) and r["sediment"].startswith(sediment_part)]
    assert len(hits) == 1, (quantity_part, sediment_part, [(r["quantity"], r["sediment"]) for r in rows])
    return hits[0]


def test_paper_claims_are_the_numbers_as_published():
    # the paper: Results (text after Table 1, Fig. 8 text and caption, Sw_irr paragraph)
    assert paper_claim("threshold_well_sorted").value == (5.0, 6.0)
    assert paper_claim("threshold_sorted").value == (2.0, 3.0)
    assert paper_claim("open_fraction").value == 0.50
    assert paper_claim("sw_irr_mono").value == 0.1675
    assert paper_claim("sw_irr_sorted").value == 0.19
    assert paper_claim("pack57_median_throat").value == 0.51
    assert paper_claim("pack57_median_c").value == 2.3
    assert paper_claim("pack4_median_throat").value == 0.28
    # Eq. 1 (C = 2/(r/R) - 1.6) turns the paper's median throats into its quoted curvatures
    assert 2 / 0.51 - 1.6 == pytest.approx(2.3, abs=0.05)
    assert 2 / 0.28 - 1.6 == pytest.approx(5.6, abs=0.1)
    assert all(c.source for c in PAPER_CLAIMS)
    assert len({c.key for c in PAPER_CLAIMS}) == len(PAPER_CLAIMS)


def test_paper_claim_names_the_known_keys_when_asked_for_an_unknown_one():
    with pytest.raises(KeyError, match="threshold_sorted"):
        paper_claim("nope")


def test_compare_value_measures_a_band_from_its_nearer_edge():
    assert compare_value(2.5, (2.0, 3.0)) == (0.0, 0.0)
    assert compare_value(3.6, (2.0, 3.0)) == pytest.approx((0.6, 0.2))
    assert compare_value(1.5, (2.0, 3.0)) == pytest.approx((-0.5, -0.25))
    assert compare_value(0.6, 0.5) == pytest.approx((0.1, 0.2))


def test_comparison_flags_a_20_percent_difference_and_not_a_5_percent_one():
    assert FLAG_RELATIVE == 0.10
    rows = compare_with_paper(_table(
        threshold_curvature=[6.3, 5.5, 3.6],  # mono 5 % above the 5-6 band, wide 20 % above the 2-3 band
        throats_open_at_threshold=[0.525, 0.6, 0.5],  # 5 % and 20 % above 50 %
    ))
    assert all(KEYS <= set(r) for r in rows)
    mono_c, wide_c = _find(rows, "threshold", "mono"), _find(rows, "threshold", "wide")
    assert mono_c["paper"] == [5.0, 6.0] and mono_c["relative_difference"] == pytest.approx(0.05)
    assert not mono_c["flagged"] and mono_c["likely_reason"] == ""
    assert wide_c["paper"] == [2.0, 3.0] and wide_c["relative_difference"] == pytest.approx(0.2)
    assert wide_c["flagged"] and "throats are smaller" in wide_c["likely_reason"]
    assert wide_c["difference"] == pytest.approx(0.6)
    mono_f, narrow_f = _find(rows, "fraction of throats", "mono"), _find(rows, "fraction of throats", "narrow")
    assert not mono_f["flagged"] and narrow_f["flagged"]
    assert "Bryant" in narrow_f["likely_reason"] and "0.39" in narrow_f["likely_reason"]


def test_comparison_has_no_threshold_band_between_the_paper_s_sorting_classes():
    rows = compare_with_paper(_table(trask_sorting=[1.0, 1.15, 1.3]))
    assert [r["sediment"] for r in rows if r["quantity"].startswith("threshold")] == [
        "mono (S0 1.00)", "wide (S0 1.30)"]


def test_comparison_sets_sw_irr_of_equal_spheres_against_16_75_and_of_sorted_ones_against_19_percent():
    rows = compare_with_paper(_table(sw_irreducible_pores=[0.163, 0.17, 0.18],
                                     sw_irreducible_with_rings=[0.194, 0.21, 0.23]))
    pores_mono = _find(rows, "irreducible water saturation Sw_irr, pore water only", "mono")
    rings_sorted = _find(rows, "irreducible water saturation Sw_irr, with pendular rings at C = 10", "mean of narrow, wide")
    assert pores_mono["paper"] == 0.1675 and pores_mono["poregas"] == 0.163 and not pores_mono["flagged"]
    assert rings_sorted["paper"] == 0.19 and rings_sorted["poregas"] == pytest.approx(0.22)
    assert rings_sorted["relative_difference"] == pytest.approx(0.158, abs=1e-3) and rings_sorted["flagged"]


def test_comparison_of_pack_57_gives_its_median_throat_its_eq1_curvature_and_threshold():
    t = _table(paper_pack=["", "", "57"], paper_porosity=[np.nan, np.nan, 0.35],
               paper_sorting=[np.nan, np.nan, 1.62], median_throat_radius=[0.3, 0.3, 0.40],
               threshold_curvature=[5.5, 5.5, 3.4], porosity=[0.355, 0.354, 0.35],
               trask_sorting=[1.0, 1.05, 1.65])
    rows = compare_with_paper(t)
    med = _find(rows, "median throat radius", "wide")
    assert med["paper"] == 0.51 and med["poregas"] == 0.4 and med["flagged"]
    assert _find(rows, "Eq. 1 curvature", "wide")["poregas"] == pytest.approx(2 / 0.4 - 1.6)
    assert _find(rows, "porosity", "wide")["difference"] == 0.0
    s0 = _find(rows, "Trask", "wide")
    assert s0["paper"] == 1.62 and not s0["flagged"]


def test_comparison_flags_a_missing_threshold():
    row = _find(compare_with_paper(_table(threshold_curvature=[np.nan, 5.5, 2.5])), "threshold", "mono")
    assert row["flagged"] and "did not reach" in row["likely_reason"]


def test_porosity_effect_sets_jammed_and_looser_packs_of_one_distribution_side_by_side():
    t = _table(sediment=["mono", "56", "57"], paper_pack=["", "56", "57"], porosity=[0.355, 0.318, 0.35],
               porosity_target=[np.nan, np.nan, 0.35], threshold_curvature=[5.9, 2.9, 2.4],
               mean_radius_target=[1.0, 1.71, 1.71], std_target=[0.0, 1.05, 1.05], jammed=[True, True, False])
    rows = porosity_effect(t)
    assert [r["sediment"] for r in rows] == ["56", "57"]
    assert [r["jammed"] for r in rows] == [True, False]
    assert rows[0]["threshold_curvature"] > rows[1]["threshold_curvature"]
    assert rows[0]["group"] == "truncated normal, mean 1.71, std 1.05 (Table 1 packs 56, 57)"


def test_porosity_effect_groups_table1_pairs_that_differ_by_a_few_percent():
    # packs 52/53 (1.85/0.91 and 1.86/0.89) and 61/62 (1.77/1.00 and 1.76/1.00) are pairs; 48 and 52 are not
    t = _table(sediment=["48", "52", "53", "61", "62"], paper_pack=["48", "52", "53", "61", "62"],
               porosity=[0.33, 0.34, 0.35, 0.31, 0.35], porosity_target=[0.33, 0.34, 0.35, 0.31, 0.35],
               threshold_curvature=[5.1, 3.5, 3.4, 3.1, 2.6], jammed=[False] * 5,
               mean_radius_target=[2.01, 1.85, 1.86, 1.77, 1.76], std_target=[0.66, 0.91, 0.89, 1.0, 1.0],
               sw_irreducible_pores=[0.15] * 5, sw_irreducible_with_rings=[0.16] * 5, c_irreducible=[12.0] * 5)
    groups = {}
    for r in porosity_effect(t):
        groups.setdefault(r["group"], []).append(r["sediment"])
    assert sorted(groups.values()) == [["52", "53"], ["61", "62"]]


def test_quick_study_spans_sorting_to_at_least_1_6():
    seds = default_sediments()
    s0 = [sorting_of(make_distribution(s.distribution, mean_radius=s.mean_radius, std=s.std or None)) for s in seds]
    assert s0[0] == 1.0 and max(s0) >= 1.6
    assert {s.paper_pack for s in seds} >= {56, 57}
    p57 = next(s for s in seds if s.paper_pack == 57)
    assert (p57.mean_radius, p57.std, p57.porosity) == (1.71, 1.05, 0.35)


def test_full_study_is_table1_with_its_sorting_reproduced_by_the_truncated_normal():
    seds = default_sediments(full=True)
    assert seds[0].distribution == "mono"
    rows = {s.paper_pack: s for s in seds[1:]}
    assert sorted(rows) == sorted(r.packing for r in TABLE1)
    for r in TABLE1:
        s = rows[r.packing]
        assert (s.mean_radius, s.std, s.porosity, s.distribution) == (r.mean_radius, r.std, r.porosity, "normal")
        assert 5000 <= s.n <= 7000
        # the truncated normal's exact quartiles: +0.2 % to +2.6 % off the published S0
        assert sorting_of(make_distribution("normal", mean_radius=r.mean_radius, std=r.std)) == pytest.approx(
            r.sorting, rel=0.03)


def test_study_sediment_is_a_pure_function_of_sediment_and_seed(seed):
    sed = Sediment("s", 300, "normal", 1.0, 0.3)
    ss = np.random.SeedSequence(seed(3))
    a, b = study_sediment(sed, ss), study_sediment(sed, ss)
    assert _same_row(a["row"], b["row"])
    assert np.array_equal(a["curve"]["sw"], b["curve"]["sw"])


def test_run_study_seeds_each_sediment_by_its_index_alone(seed):
    a, b = Sediment("a", 300, "mono", 1.0, 0.0), Sediment("b", 300, "normal", 1.0, 0.3)
    res = run_study([a, b], seed=seed(5))
    alone = study_sediment(b, np.random.SeedSequence(seed(5)).spawn(2)[1])
    assert _same_row({k: v[1] for k, v in res.table.items()}, alone["row"])
    assert res.comparisons and res.finite_curve


def test_study_table_floats_are_rounded_to_six_significant_digits(seed):
    row = study_sediment(dataclasses.replace(default_sediments()[3], n=300), seed(1))["row"]
    floats = [v for v in row.values() if isinstance(v, float) and np.isfinite(v)]
    assert floats and all(v == float(f"{v:.6g}") for v in floats)


def test_run_study_names_the_sediment_it_cannot_pack():
    # two equal spheres never fit a periodic cube (its edge must exceed twice the two largest radii)
    with pytest.raises(ValueError, match=r"^sediment two \(2 grains\): n = 2 grains are too few for a periodic cube"):
        run_study([Sediment("two", 2, "mono", 1.0, 0.0)])
