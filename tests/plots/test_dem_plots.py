"""DEM lab-test figures: axes in the units of the curve, the peak marked where the deviator is largest."""

from __future__ import annotations

import numpy as np
import pytest

from poregas.plots.dem import deviator_figure, volumetric_figure


def _curve():
    ea = np.linspace(0.0, 0.1, 21)
    q = 1e5 * ea / (0.01 + ea) - 2e5 * np.maximum(ea - 0.05, 0.0)
    return {"axial_strain": ea, "deviator_stress": q, "volumetric_strain": 0.01 * ea - 0.3 * ea**2}


def test_deviator_figure_marks_the_peak_and_labels_axes_with_units():
    c = _curve()
    ax = deviator_figure(c, peak_friction_angle_deg=31.2, residual_friction_angle_deg=25.0).axes[0]
    assert ax.get_xlabel() == "axial strain (%)" and ax.get_ylabel() == "deviator stress s1 - s3 (Pa)"
    k = int(np.argmax(c["deviator_stress"]))
    marker = ax.lines[1]
    assert marker.get_xdata()[0] == pytest.approx(100 * c["axial_strain"][k])
    assert marker.get_ydata()[0] == pytest.approx(c["deviator_stress"][k])
    assert "peak phi = 31.2 deg" in ax.get_title() and "residual phi = 25.0 deg" in ax.get_title()


def test_volumetric_figure_plots_percent_compression_positive():
    c = _curve()
    ax = volumetric_figure(c).axes[0]
    np.testing.assert_allclose(ax.lines[0].get_ydata(), 100 * c["volumetric_strain"])
    assert "compression positive" in ax.get_ylabel()


def test_a_curve_without_a_needed_column_is_refused_naming_it():
    with pytest.raises(ValueError, match="no column deviator_stress"):
        deviator_figure({"axial_strain": np.zeros(3)})
