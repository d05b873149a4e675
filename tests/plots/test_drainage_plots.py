"""poregas.plots.drainage: every drawn line that carries a number is named in the legend."""

import pytest

from poregas.drainage import drain
from poregas.drainage.testing import cubic_lattice
from poregas.plots.drainage import plot_drainage_curve, plot_interfaces, plot_throat_cdf


@pytest.fixture(scope="module")
def run():
    net = cubic_lattice(6, seed=1)
    return net, drain(net, sources=2, seed=0, dc=0.05)


def _legend_texts(ax):
    return [t.get_text() for t in ax.get_legend().get_texts()]


def test_drainage_curve_names_its_threshold_line(run):
    _, res = run
    texts = _legend_texts(plot_drainage_curve({"lattice": res}).axes[0])
    assert f"lattice: threshold C = {res.threshold_curvature:.2f}" in texts


def test_throat_cdf_says_what_its_50_percent_line_is(run):
    net, res = run
    texts = _legend_texts(plot_throat_cdf(net, res.threshold_curvature).axes[0])
    assert any("50 %" in t and "Bryant" in t for t in texts)


def test_interfaces_left_axis_says_how_it_is_scaled(run):
    _, res = run
    ax = plot_interfaces(res).axes[0]
    assert "maximum" in ax.get_ylabel()
