"""Table 1 of the paper as data, and which distribution reproduces its S0 column."""

from __future__ import annotations

import pytest

from poregas.packing import TABLE1, make_distribution, sorting_of


def test_table1_holds_the_twelve_published_rows():
    assert [r.packing for r in TABLE1] == [39, 40, 41, 42, 48, 49, 52, 53, 56, 57, 61, 62]
    row = TABLE1[9]
    assert (row.packing, row.mean_radius, row.std, row.porosity, row.sorting) == (57, 1.71, 1.05, 0.35, 1.62)
    assert {r.porosity for r in TABLE1} == {0.31, 0.33, 0.34, 0.35, 0.37, 0.38}


@pytest.mark.parametrize("row", TABLE1, ids=lambda r: f"pack{r.packing}")
def test_truncated_normal_of_each_row_reproduces_its_sorting_within_3_percent(row):
    # measured: +0.2 % (S0 1.02) to +2.6 % (pack 62)
    d = row.distribution()
    assert d.mean == pytest.approx(row.mean_radius, rel=1e-8) and d.std == pytest.approx(row.std, rel=1e-8)
    assert sorting_of(d) == pytest.approx(row.sorting, rel=0.03)


def test_lognormal_of_the_same_moments_misses_the_wide_rows_by_about_ten_percent():
    # the docstring's figure: -6.6 % to -10.7 % for S0 >= 1.53 (pack 56: 1.464 against 1.64)
    for row in (r for r in TABLE1 if r.sorting >= 1.5):
        s0 = sorting_of(make_distribution("lognormal", mean_radius=row.mean_radius, std=row.std))
        assert -0.11 < s0 / row.sorting - 1 < -0.06
