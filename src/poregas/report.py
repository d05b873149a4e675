"""The one HTML report: a self-contained page of sections with tables, figures (embedded PNG) and parameters.

A :class:`Report` is built section by section (:meth:`Report.section`,
:meth:`Report.paragraph`, :meth:`Report.table`, :meth:`Report.figure`,
:meth:`Report.parameters`) and ends with the versions of poregas, Python and
the packages it runs on (:func:`versions`). :meth:`Report.html` gives one page
with every figure inside it as a base64 PNG (``<img src="data:image/png;base64,...">``),
so the file can be mailed or archived alone. ``poregas study`` and
``poregas sweep`` write theirs as ``report.html``.
"""

from __future__ import annotations

import base64
import html
import platform
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any

__all__ = ["DEPENDENCIES", "Report", "png_data_uri", "versions"]

#: The distributions whose versions a report states (poregas's dependencies and the engine of its sweeps).
DEPENDENCIES = ("numpy", "scipy", "numba", "matplotlib", "tqdm", "tifffile", "dask", "distributed")

_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"

_STYLE = ("body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;line-height:1.4}"
          "div.scroll{overflow-x:auto;margin-bottom:1em}table{border-collapse:collapse;font-size:12px}"
          "caption{text-align:left;font-weight:bold;padding:4px 0}"
          "td,th{border:1px solid #ccc;padding:3px 6px;vertical-align:top}th{background:#f4f4f4}"
          "tr.flag{background:#fde8e8}td.src{font-size:11px;color:#555;max-width:28em}"
          "figure{display:inline-block;margin:8px;vertical-align:top}figure img{width:520px;max-width:100%}"
          "figcaption{font-size:12px;max-width:520px}")


def versions(packages: Iterable[str] = DEPENDENCIES) -> dict[str, str]:
    """``{"poregas": ..., "python": ..., package: version}``; a package that is not installed reads ``not installed``.

    Examples
    --------
    >>> v = versions(["numpy"])
    >>> list(v) == ["poregas", "python", "numpy"] and v["numpy"] != "not installed"
    True
    """
    from . import __version__

    out = {"poregas": __version__, "python": platform.python_version()}
    for name in packages:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def png_data_uri(png: bytes | str | Path) -> str:
    """A PNG (its bytes or its file) as a ``data:image/png;base64,...`` URI.

    Raises
    ------
    ValueError
        The bytes are not a PNG (the message names the file).
    """
    name = "<bytes>"
    if not isinstance(png, bytes):
        name = str(png)
        png = Path(png).read_bytes()
    if not png.startswith(_PNG_SIGNATURE):
        raise ValueError(f"{name}: not a PNG image (no PNG signature)")
    return "data:image/png;base64," + base64.b64encode(png).decode("ascii")


@dataclass
class Report:
    """A self-contained HTML page in the making (see the module docstring).

    Attributes
    ----------
    title : str
    parts : list of str
        The page's body so far, as HTML fragments in order.

    Examples
    --------
    >>> r = Report("demo")
    >>> r.section("Numbers")
    >>> r.table(["a", "b"], [[1, 2.5]], caption="one row")
    >>> "<td>2.5</td>" in r.html()
    True
    """

    title: str
    parts: list[str] = field(default_factory=list)

    def section(self, title: str, level: int = 2) -> None:
        """Start a section with a heading (``<h2>``; ``level`` 3 for a subsection)."""
        self.parts.append(f"<h{level}>{html.escape(title)}</h{level}>")

    def paragraph(self, text: str) -> None:
        """A paragraph of plain text (escaped); lines starting with ``- `` become a list."""
        out, items = [], []
        for line in text.splitlines():
            if line.startswith("- "):
                items.append(f"<li>{html.escape(line[2:])}</li>")
                continue
            if items:
                out.append("<ul>" + "".join(items) + "</ul>")
                items = []
            if line.strip():
                out.append(f"<p>{html.escape(line)}</p>")
        if items:
            out.append("<ul>" + "".join(items) + "</ul>")
        self.parts.append("".join(out))

    def raw(self, fragment: str) -> None:
        """An HTML fragment as it is (the caller escapes its text)."""
        self.parts.append(fragment)

    def table(self, header: Sequence[str], rows: Iterable[Sequence[Any]], *, caption: str = "",
              row_classes: Sequence[str] | None = None) -> None:
        """A table of text cells (each cell ``str()``-ed and escaped; None shown as ``–``).

        Raises
        ------
        ValueError
            A row whose length differs from the header's.
        """
        rows = [list(r) for r in rows]
        for i, r in enumerate(rows):
            if len(r) != len(header):
                raise ValueError(f"Report.table: row {i} has {len(r)} cells, the header {len(header)}")
        head = "".join(f"<th>{html.escape(str(h))}</th>" for h in header)
        body = []
        for i, r in enumerate(rows):
            cls = f" class='{html.escape(row_classes[i])}'" if row_classes else ""
            cells = "".join(f"<td>{html.escape('–' if c is None or c == '' else str(c))}</td>" for c in r)
            body.append(f"<tr{cls}>{cells}</tr>")
        cap = f"<caption>{html.escape(caption)}</caption>" if caption else ""
        self.parts.append(f"<div class='scroll'><table>{cap}<tr>{head}</tr>{''.join(body)}</table></div>")

    def parameters(self, values: Mapping[str, Any], caption: str = "Parameters") -> None:
        """A two-column table of named values (lists joined by spaces, None as ``–``)."""
        def text(v):
            return " ".join(map(str, v)) if isinstance(v, (list, tuple)) else v

        self.table(["parameter", "value"], [[k, text(v)] for k, v in values.items()], caption=caption)

    def figure(self, png: bytes | str | Path, caption: str) -> None:
        """A figure embedded as a base64 PNG (:func:`png_data_uri`) with its caption."""
        self.parts.append(f'<figure><img src="{png_data_uri(png)}" alt="{html.escape(caption)}">'
                          f"<figcaption>{html.escape(caption)}</figcaption></figure>")

    def versions(self) -> None:
        """The section stating the versions of poregas, Python and the packages it uses (:func:`versions`)."""
        self.section("Versions")
        self.table(["package", "version"], [[k, v] for k, v in versions().items()],
                   caption="Software that made this report")

    def html(self) -> str:
        """The whole page: the title, the sections in order (one part a line); figures inside it."""
        return (f"<!doctype html><html><head><meta charset='utf-8'><title>{html.escape(self.title)}</title>"
                f"<style>{_STYLE}</style></head><body><h1>{html.escape(self.title)}</h1>"
                + "\n" + "\n".join(self.parts) + "\n</body></html>\n")
