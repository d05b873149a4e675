"""poregas.plots.study: every sediment drawn distinguishably, axes labelled, the paper's numbers drawn."""

import numpy as np
import pytest

from poregas.plots.study import (
    boundary_effect_figure,
    connected_interface_figure,
    drainage_curves_figure,
    regimes_figure,
    sediment_styles,
    throat_cdf_figure,
)

NAMES = ["mono", "S0~1.02", "S0~1.11", "S0~1.25", "S0~1.45", "56", "57"]


def _curve(c0: float) -> dict:
    sw = np.linspace(1.0, 0.2, 40)
    return {"sw": sw, "curvature": c0 + 2 * (1 - sw), "sw_connected": sw * 0.9,
            "interface_area": 1 - sw, "menisci_connected": (1 - sw) * sw,
            "interface_area_connected_fraction": np.clip(sw + 0.2, 0, 1)}


@pytest.fixture
def study():
    n = len(NAMES)
    table = {"sediment": NAMES, "trask_sorting": list(np.linspace(1.0, 1.65, n)),
             "porosity": [0.35] * n, "threshold_curvature": list(np.linspace(6.0, 2.5, n))}
    curves = {name: _curve(6.0 - i * 0.5) for i, name in enumerate(NAMES)}
    radii = {name: np.linspace(0.1, 0.6 + 0.1 * i, 200) for i, name in enumerate(NAMES)}
    return table, curves, radii


def _sediment_lines(fig):
    ax = fig.axes[0]
    return [ln for ln in ax.get_lines() if not ln.get_label().startswith("_")]


@pytest.mark.parametrize("make", ["fig7", "fig8", "fig9"])
def test_no_two_sediments_share_colour_line_style_and_marker(study, make):
    table, curves, radii = study
    fig = {"fig7": lambda: drainage_curves_figure(table, curves, curves),
           "fig8": lambda: throat_cdf_figure(table, radii),
           "fig9": lambda: connected_interface_figure(table, curves)}[make]()
    lines = _sediment_lines(fig)
    assert len(lines) == len(NAMES)
    looks = [(ln.get_linestyle(), ln.get_marker()) for ln in lines]
    assert len(set(looks)) == len(looks)  # mono does not hide under S0~1.02: even in one colour they differ
    assert len({tuple(np.round(ln.get_color(), 6)) if not isinstance(ln.get_color(), str) else ln.get_color()
                for ln in lines}) == len(lines)


def test_sediment_styles_differ_for_the_thirteen_sediments_of_table1():
    styles = sediment_styles([str(k) for k in range(13)])
    looks = {(s["color"], s["ls"], s["marker"]) for s in styles.values()}
    assert len(looks) == 13
    assert ":" not in {s["ls"] for s in styles.values()}  # dotted is reserved for rings off (Fig. 7)


def test_every_study_figure_labels_both_axes(study):
    table, curves, radii = study
    figs = [drainage_curves_figure(table, curves), throat_cdf_figure(table, radii),
            connected_interface_figure(table, curves),
            regimes_figure(curves["57"], np.array(["not_limited"] * 20 + ["salinity_limited"] * 20), title="57"),
            boundary_effect_figure(curves["mono"], curves["S0~1.02"], "mono")]
    for fig in figs:
        ax = fig.axes[0]
        assert ax.get_xlabel() and ax.get_ylabel(), ax.get_title()


def test_fig7_shades_the_paper_s_threshold_bands(study):
    table, curves, _ = study
    ax = drainage_curves_figure(table, curves).axes[0]
    spans = sorted((round(p.get_extents().y0), round(p.get_extents().y1)) for p in ax.patches)
    assert len(spans) == 2 and spans[0][0] < spans[1][0]
    assert sum("paper" in t.get_text() for t in ax.texts) == 2


def test_fig8_marks_the_paper_s_50_percent_throats_of_packs_4_and_57(study):
    table, _, radii = study
    ax = throat_cdf_figure(table, radii).axes[0]
    stars = [ln for ln in ax.get_lines() if ln.get_marker() == "*" and ln.get_color() == "k"]
    assert sorted(float(ln.get_xdata()[0]) for ln in stars) == [0.28, 0.51]
    assert all(float(ln.get_ydata()[0]) == 0.5 for ln in stars)
