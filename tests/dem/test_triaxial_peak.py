"""The peak of a stress-strain curve (``poregas.dem.triaxial.peak``): exact on parabolas, stable on a noisy flat top.

The exact answers are curves built with a known vertex; the noisy flat top is a
parabola with Gaussian noise of 0.5 % of its height, the level of a DEM sample's
plateau (q within 1 % of its maximum over 0.3-1.7 % of axial strain), over
seeds from the ``seed`` fixture.
"""

from __future__ import annotations

import numpy as np
import pytest

from poregas.dem.triaxial import PEAK_WINDOW, peak, peak_and_residual


def _top(ea: np.ndarray, centre: float, half: float) -> np.ndarray:
    """A parabola of height 1 that falls by PEAK_WINDOW at ``centre +- half``."""
    return 1.0 - PEAK_WINDOW * ((ea - centre) / half) ** 2


def test_the_peak_of_a_parabola_is_its_vertex_between_records_and_the_volumetric_strain_is_interpolated():
    ea = np.linspace(0.0, 0.1, 401)  # records 2.5e-4 apart; the vertex falls between two
    q = 2e5 * _top(ea, 0.04213, 0.01)
    ev = 0.01 - 0.8 * ea  # contraction then dilation, linear: interpolation is exact
    p = peak(ea, q, ev)
    assert p["axial_strain_at_peak"] == pytest.approx(0.04213, abs=1e-12)
    assert p["volumetric_strain_at_peak"] == pytest.approx(0.01 - 0.8 * 0.04213, abs=1e-12)
    assert p["peak_deviator_stress"] == q.max() and p["axial_strain_at_max"] == pytest.approx(0.04225, abs=1e-12)
    assert p["peak_top"][0] == pytest.approx(0.03225, abs=1e-12) and p["peak_top"][1] == pytest.approx(0.0520)


def test_the_peak_is_fitted_to_the_top_alone_so_the_flanks_beyond_it_do_not_move_it():
    # a skewed curve: a steep rise, a parabolic top, a long linear softening beyond the top's 5 %
    ea = np.linspace(0.0, 0.1, 1001)
    q = np.where(ea < 0.03, _top(ea, 0.03, 0.005), np.maximum(_top(ea, 0.03, 0.01), 0.8 - 2.0 * (ea - 0.04)))
    at = peak(ea, q, ea)["axial_strain_at_peak"]
    assert 0.03 < at < 0.0325  # between the largest record and the top's middle: the top is wider on the right
    below = peak(ea, np.where(ea > 0.05, 0.0, q), ea)  # what lies below the top does not count
    assert below["axial_strain_at_peak"] == peak(ea, q, ea)["axial_strain_at_peak"]


@pytest.mark.parametrize("k", range(5))
def test_on_a_noisy_flat_top_the_fitted_peak_stays_put_where_the_largest_record_wanders(seed, k):
    # noise 0.5 % of q: the largest record lands anywhere q is within ~1 % of the top (|ea - centre| up to
    # ~0.45 half-widths); the least-squares vertex of ~200 records has a standard error of ~0.01 half-widths
    # (sigma sqrt(3 / N) / (2 PEAK_WINDOW)), so 0.06 half-widths is a 6-sigma bound
    rng = np.random.default_rng(seed(100 + k))
    ea = np.linspace(0.0, 0.1, 1001)
    centre, half = 0.045, 0.01
    q = _top(ea, centre, half) + 0.005 * rng.standard_normal(ea.size)
    p = peak(ea, q, -ea)
    assert abs(p["axial_strain_at_peak"] - centre) < 0.06 * half
    assert p["volumetric_strain_at_peak"] == pytest.approx(-p["axial_strain_at_peak"], abs=1e-12)


def test_over_seeds_the_fitted_peak_scatters_far_less_than_the_largest_record(seed):
    ea = np.linspace(0.0, 0.1, 1001)
    fitted, largest = [], []
    for k in range(20):
        q = _top(ea, 0.045, 0.01) + 0.005 * np.random.default_rng(seed(200 + k)).standard_normal(ea.size)
        p = peak(ea, q, ea)
        fitted.append(p["axial_strain_at_peak"])
        largest.append(p["axial_strain_at_max"])
    # the largest record's sd is ~0.2 half-widths (the 1 % plateau is +-0.45), the fit's ~0.01
    assert np.std(fitted) < 0.25 * np.std(largest)


def test_a_curve_still_hardening_peaks_at_its_last_record_and_a_softening_one_at_its_first():
    ea = np.linspace(0.0, 0.05, 51)
    for q in (ea, ea**2, np.sqrt(ea)):
        p = peak(ea, q, 2.0 * ea)
        assert p["axial_strain_at_peak"] == pytest.approx(0.05) and p["volumetric_strain_at_peak"] == pytest.approx(0.1)
    p = peak(ea, 1.0 - ea, ea)
    assert p["axial_strain_at_peak"] == 0.0 and p["peak_index"] == 0


def test_peak_and_residual_gives_the_fitted_strains_and_the_friction_angle_of_the_largest_record():
    ea = np.linspace(0.0, 0.1, 401)
    q = _top(ea, 0.04213, 0.01)
    phi = np.degrees(np.arcsin(q / (q + 2.0)))
    curve = {"axial_strain": ea, "deviator_stress": q, "friction_angle_deg": phi, "volumetric_strain": -ea,
             "confining_stress": np.ones(ea.size)}
    got = peak_and_residual(curve)
    assert got["axial_strain_at_peak"] == pytest.approx(0.04213, abs=1e-12)
    assert got["peak_friction_angle_deg"] == phi[got["peak_index"]] == phi.max()


@pytest.mark.parametrize(("args", "kwargs", "message"), [
    (([0.0, 1.0], [1.0, 2.0], [0.0]), {}, "equally long"),
    (([], [], []), {}, "non-empty"),
    (([0.0, 1.0], [1.0, 2.0], [0.0, 0.0]), {"window": 0.0}, "window must be in"),
    (([0.0, 1.0], [1.0, 2.0], [0.0, 0.0]), {"window": 1.5}, "window must be in"),
])
def test_bad_input_is_one_line_naming_the_argument(args, kwargs, message):
    with pytest.raises(ValueError, match=message):
        peak(*args, **kwargs)


def test_the_figures_mark_the_fitted_peak_and_the_top_it_was_fitted_to():
    from poregas.plots.dem import deviator_figure, volumetric_figure

    ea = np.linspace(0.0, 0.1, 401)
    curve = {"axial_strain": ea, "deviator_stress": _top(ea, 0.04213, 0.01), "volumetric_strain": 0.01 - 0.8 * ea}
    p = peak(curve["axial_strain"], curve["deviator_stress"], curve["volumetric_strain"])
    labels = [t.get_text() for t in deviator_figure(curve, peak=p).axes[0].get_legend().get_texts()]
    assert any("fitted peak, axial strain 4.21 %" in t for t in labels) and any("top (q within 5 %)" in t for t in labels)
    ax = volumetric_figure(curve, peak=p).axes[0]
    x, y = ax.lines[-1].get_data()
    assert x[0] == pytest.approx(4.213) and y[0] == pytest.approx(100.0 * (0.01 - 0.8 * 0.04213))
