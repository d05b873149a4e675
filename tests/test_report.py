"""poregas.report: the one self-contained HTML page (tables, embedded PNG figures, parameters, versions)."""

from __future__ import annotations

import base64
from html.parser import HTMLParser

import pytest

from poregas.report import Report, png_data_uri, versions


class Page(HTMLParser):
    """The images' sources and every table's rows of cells, as a browser would read them."""

    def __init__(self, text: str):
        super().__init__()
        self.images, self.tables, self._cell = [], [], None
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        if tag == "img":
            self.images.append(dict(attrs)["src"])
        elif tag == "table":
            self.tables.append([])
        elif tag == "tr":
            self.tables[-1].append([])
        elif tag in ("td", "th"):
            self._cell = []

    def handle_endtag(self, tag):
        if tag in ("td", "th"):
            self.tables[-1][-1].append("".join(self._cell).strip())
            self._cell = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)


def _png() -> bytes:
    import io

    from poregas.plots.figure import new_figure

    fig, ax = new_figure(1, size=(2, 2))
    ax.plot([0, 1], [1, 0])
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()


def test_report_embeds_its_figures_and_fills_its_tables(tmp_path):
    png = _png()
    (tmp_path / "f.png").write_bytes(png)
    r = Report("t")
    r.section("S")
    r.table(["a", "b"], [[1, None], ["x", 2.5]], caption="c")
    r.parameters({"--seed": 3, "sub_box": [0, 1]})
    r.figure(tmp_path / "f.png", "a figure")
    r.versions()
    page = Page(r.html())
    assert len(page.images) == 1 and base64.b64decode(page.images[0].split(",", 1)[1]) == png
    assert page.tables[0] == [["a", "b"], ["1", "–"], ["x", "2.5"]]
    assert page.tables[1][1:] == [["--seed", "3"], ["sub_box", "0 1"]]
    assert dict(map(tuple, page.tables[2][1:])) == versions()


def test_versions_name_poregas_python_and_the_engine():
    v = versions()
    assert {"poregas", "python", "numpy", "numba", "dask", "distributed"} <= set(v)
    assert v["dask"] != "not installed"
    assert versions(["no-such-distribution-xyz"])["no-such-distribution-xyz"] == "not installed"


def test_report_refuses_a_figure_that_is_not_a_png_and_a_ragged_table(tmp_path):
    (tmp_path / "f.png").write_text("not an image")
    with pytest.raises(ValueError, match="f.png: not a PNG image"):
        png_data_uri(tmp_path / "f.png")
    with pytest.raises(ValueError, match="row 0 has 1 cells, the header 2"):
        Report("t").table(["a", "b"], [[1]])
