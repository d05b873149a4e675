"""Figures of level-set PQS results: C–Sw curves, interface snapshots, 3D renders.

Sign conventions are those of :mod:`poregas.levelset`: ``psi > 0`` in grains,
``phi < 0`` in the non-wetting phase (the wetting phase fills the rest of the
pore space). Curves are the ``curve`` tables of ``PQSResult`` (columns
``step, curvature, sw, ..., event``) and are plotted with the dimensionless
curvature ``C = kappa * R`` on the vertical axis against ``Sw``, as in the
paper's Fig. 12 and 14.

3D renders draw the voxel faces between the non-wetting phase and its
neighbours (red: fluid-fluid, grey: fluid-solid, Fig. 13's colours) with
matplotlib only; no VTK or scikit-image is needed. For publication-quality
surfaces open the ``.vti`` snapshots in ParaView (Contour of ``phi`` at 0).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from .figure import new_figure

_EVENT_STYLE = {
    "haines": dict(marker="^", color="tab:red", label="Haines jump"),
    "melrose": dict(marker="v", color="tab:blue", label="Melrose (pore imbibed)"),
    "snap-off": dict(marker="x", color="tab:purple", label="snap-off"),
    "snapoff": dict(marker="x", color="tab:purple", label="snap-off"),
    "percolation": dict(marker="*", color="gold", label="reaches outlet"),
    "breakthrough": dict(marker="*", color="gold", label="reaches outlet"),
    "entry": dict(marker="*", color="gold", label="reaches outlet"),
}


def split_cycles(curve: Mapping[str, np.ndarray]) -> list[tuple[str, np.ndarray]]:
    """Row indices of the drainage and imbibition branches of a PQS curve.

    With a ``cycle`` column (as written by PQS) a branch is a run of rows of one
    cycle; otherwise it is a maximal run of steps in which the curvature rises
    (drainage) or falls (imbibition).

    Returns
    -------
    list of (kind, rows)
        ``kind`` is ``"drainage"`` or ``"imbibition"``; consecutive branches share
        their turning row so that the plotted lines join.
    """
    k = np.asarray(curve["curvature"], float)
    if "cycle" in curve and len(curve["cycle"]) == k.size and k.size:
        cyc = np.asarray(curve["cycle"]).astype(str)
        out_c: list[tuple[str, np.ndarray]] = []
        start = 0
        for i in range(1, k.size + 1):
            if i == k.size or cyc[i] != cyc[start]:
                rows = np.arange(max(start - 1, 0) if out_c else start, i)
                out_c.append(("imbibition" if cyc[start] == "imbibition" else "drainage", rows))
                start = i
        return out_c
    if k.size < 2:
        return [("drainage", np.arange(k.size))]
    d = np.sign(np.diff(k))
    # zero steps (repeated curvature) take the direction of the step before
    for i in range(d.size):
        if d[i] == 0:
            d[i] = d[i - 1] if i > 0 else 1
    out: list[tuple[str, np.ndarray]] = []
    start = 0
    for i in range(1, d.size + 1):
        if i == d.size or d[i] != d[start]:
            out.append(("drainage" if d[start] > 0 else "imbibition", np.arange(start, i + 1)))
            start = i
    return out


def _event_kind(label: str) -> str | None:
    lab = str(label).strip().lower()
    if not lab or lab in ("nan", "none", "-"):
        return None
    for key in _EVENT_STYLE:
        if key in lab:
            return key
    return lab


def pqs_curve_figure(
    curves: Mapping[str, np.ndarray] | Sequence[Mapping[str, np.ndarray]],
    *,
    length_scale: float = 1.0,
    labels: Sequence[str] | None = None,
    title: str | None = None,
    reference: Mapping[str, np.ndarray] | None = None,
    entry_curvature: float | None = None,
):
    """Dimensionless curvature ``C = kappa R`` against ``Sw``, drainage and imbibition.

    Parameters
    ----------
    curves : curve table or list of them
        ``PQSResult.curve`` (or ``pqs.csv`` read back).
    length_scale : float
        R in ``C = kappa R``.
    labels : list of str, optional
        One per curve.
    title : str, optional
    reference : dict, optional
        Extra points ``{"sw": ..., "c": ..., "label": str}`` (e.g. an experiment).
    entry_curvature : float, optional
        Entry curvature kappa, drawn as a horizontal line at ``C = kappa R``.

    Returns
    -------
    Figure
    """
    if isinstance(curves, Mapping):
        curves = [curves]
    fig, ax = new_figure(1, size=(5.2, 4.2))
    seen: set[str] = set()
    for n, curve in enumerate(curves):
        lab = labels[n] if labels is not None else None
        c = np.asarray(curve["curvature"], float) * length_scale
        sw = np.asarray(curve["sw"], float)
        for kind, rows in split_cycles(curve):
            style = dict(color=f"C{n}", ls="-" if kind == "drainage" else "--", marker="o" if kind == "drainage" else "s", ms=3)
            ax.plot(sw[rows], c[rows], label=f"{lab + ' ' if lab else ''}{kind}", **style)
        ev = curve.get("event")
        if ev is not None:
            for i, label in enumerate(ev):
                for part in str(label).split("+"):
                    kind = _event_kind(part)
                    if kind is None or kind == "unconverged":
                        continue
                    st = _EVENT_STYLE.get(kind, dict(marker="D", color="k", label=kind))
                    filled = st["marker"] not in ("x", "+", "|", "_")  # line markers take no edge colour
                    ax.scatter([sw[i]], [c[i]], marker=st["marker"], color=st["color"], s=50, zorder=5,
                               label=None if st["label"] in seen else st["label"],
                               edgecolors="k" if filled else None, linewidths=0.5 if filled else 1.5)
                    seen.add(st["label"])
    if reference is not None:
        ax.plot(reference["sw"], reference["c"], "k^", mfc="none", label=reference.get("label", "reference"))
    if entry_curvature is not None and np.isfinite(entry_curvature):
        ax.axhline(entry_curvature * length_scale, color="0.5", lw=0.8, ls=":",
                   label=f"entry C = {entry_curvature * length_scale:.3g}")
    ax.set_xlim(-0.02, 1.02)
    ax.set_xlabel("wetting-phase saturation Sw")
    ax.set_ylabel("dimensionless curvature C = κR")
    ax.legend(fontsize=7, loc="best")
    if title:
        ax.set_title(title, fontsize=9)
    return fig


def _extent(grid) -> list[float]:
    o = np.asarray(grid.origin, float)
    n = np.asarray(grid.shape)
    return [o[0], o[0] + n[0] * grid.dx, o[1], o[1] + n[1] * grid.dx]


def _centres(grid) -> list[np.ndarray]:
    o = np.asarray(grid.origin, float)
    return [o[a] + (np.arange(n) + 0.5) * grid.dx for a, n in enumerate(grid.shape)]


def interfaces_2d_figure(
    psi: np.ndarray,
    grid,
    phis: Sequence[np.ndarray],
    *,
    labels: Sequence[str] | None = None,
    colors: Sequence[str] = ("tab:green", "tab:red"),
    fill_last: bool = True,
    title: str | None = None,
    ax=None,
):
    """Fluid-fluid interfaces (``phi = 0`` in pore space) over the grains, Fig. 11 style.

    Parameters
    ----------
    psi : ndarray (nx, ny)
        Grain level set.
    grid : Grid
    phis : list of ndarray (nx, ny)
        Snapshots of phi, drawn in order with alternating ``colors`` (green first,
        as the paper's starting interface).
    labels : list of str, optional
        Legend text per snapshot.
    fill_last : bool
        Shade the non-wetting region of the last snapshot.

    Returns
    -------
    Figure
    """
    psi = np.asarray(psi)
    if psi.ndim != 2:
        raise ValueError(f"interfaces_2d_figure: psi must be 2D, got shape {psi.shape}")
    if ax is None:
        ext = _extent(grid)
        aspect = (ext[3] - ext[2]) / (ext[1] - ext[0])
        fig, ax = new_figure(1, size=(7.0, max(2.0, 7.0 * aspect + 0.8)))
    else:
        fig = ax.figure
    x, y = _centres(grid)
    ext = _extent(grid)
    ax.contourf(x, y, psi.T, levels=[0.0, np.inf], colors=["0.6"])
    if phis and fill_last:
        nw = (np.asarray(phis[-1]) < 0) & (psi < 0)
        ax.imshow(np.ma.masked_where(~nw.T, nw.T), origin="lower", extent=ext, cmap="autumn", alpha=0.25,
                  interpolation="nearest")
    for n, phi in enumerate(phis):
        phi = np.asarray(phi, float)
        if phi.shape != psi.shape:
            raise ValueError(f"interfaces_2d_figure: phi {n} has shape {phi.shape}, psi {psi.shape}")
        # fluid-fluid part only: mask phi inside grains (phi there follows psi)
        masked = np.ma.masked_where(psi > 0.5 * grid.dx, phi)
        cs = ax.contour(x, y, masked.T, levels=[0.0], colors=[colors[n % len(colors)]], linewidths=1.2)
        if labels is not None:
            ax.plot([], [], color=colors[n % len(colors)], label=labels[n])
        del cs
    ax.contour(x, y, psi.T, levels=[0.0], colors="k", linewidths=0.6)
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    if labels is not None:
        ax.legend(fontsize=6, loc="upper right", ncol=2)
    if title:
        ax.set_title(title, fontsize=9)
    return fig


def slice_figure(psi: np.ndarray, phi: np.ndarray, grid, *, axis: int = 2, index: int | None = None, title: str | None = None):
    """A planar slice of a 3D state: grain (grey), wetting (blue), non-wetting (red)."""
    psi = np.asarray(psi)
    phi = np.asarray(phi)
    if psi.ndim != 3 or phi.shape != psi.shape:
        raise ValueError(f"slice_figure: need 3D psi and phi of one shape, got {psi.shape} and {phi.shape}")
    if axis not in (0, 1, 2):
        raise ValueError(f"slice_figure: axis must be 0, 1 or 2, got {axis}")
    index = psi.shape[axis] // 2 if index is None else int(index)
    if not 0 <= index < psi.shape[axis]:
        raise ValueError(f"slice_figure: index {index} outside [0, {psi.shape[axis]})")
    take = lambda a: np.take(a, index, axis=axis)  # noqa: E731
    s_psi, s_phi = take(psi), take(phi)
    phase = np.where(s_psi > 0, 0, np.where(s_phi < 0, 2, 1))
    from matplotlib.colors import ListedColormap

    fig, ax = new_figure(1, size=(4.6, 4.2))
    keep = [a for a in range(3) if a != axis]
    o = np.asarray(grid.origin, float)
    ext = [o[keep[0]], o[keep[0]] + psi.shape[keep[0]] * grid.dx, o[keep[1]], o[keep[1]] + psi.shape[keep[1]] * grid.dx]
    ax.imshow(phase.T, origin="lower", extent=ext, cmap=ListedColormap(["0.55", "#9ecae1", "#de2d26"]), vmin=0, vmax=2,
              interpolation="nearest")
    ax.set_xlabel("xyz"[keep[0]])
    ax.set_ylabel("xyz"[keep[1]])
    pos = o[axis] + (index + 0.5) * grid.dx
    ax.set_title(title or f"{'xyz'[axis]} = {pos:.3g}: grain grey, wetting blue, non-wetting red", fontsize=8)
    return fig


def phase_faces(region: np.ndarray, other: np.ndarray) -> np.ndarray:
    """Unit-voxel faces between cells of ``region`` and neighbouring cells of ``other``.

    Returns
    -------
    ndarray, shape (m, 4, 3)
        Quad corners in cell-index units (cell ``(i, j, k)`` spans ``[i, i+1]``...).
    """
    quads = []
    corners = {
        0: np.array([[0, 0, 0], [0, 1, 0], [0, 1, 1], [0, 0, 1]], float),
        1: np.array([[0, 0, 0], [1, 0, 0], [1, 0, 1], [0, 0, 1]], float),
        2: np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float),
    }
    for a in range(3):
        sl_lo = [slice(None)] * 3
        sl_hi = [slice(None)] * 3
        sl_lo[a] = slice(0, -1)
        sl_hi[a] = slice(1, None)
        lo, hi = tuple(sl_lo), tuple(sl_hi)
        face = (region[lo] & other[hi]) | (other[lo] & region[hi])
        idx = np.argwhere(face).astype(float)
        idx[:, a] += 1.0  # the shared face lies at the upper side of the low cell
        quads.append(idx[:, None, :] + corners[a][None, :, :])
    return np.concatenate(quads) if quads else np.zeros((0, 4, 3))


def interface_render_figure(
    psi: np.ndarray,
    phi: np.ndarray,
    grid,
    *,
    phase: str = "nw",
    max_faces: int = 60000,
    title: str | None = None,
    elev: float = 20.0,
    azim: float = -60.0,
):
    """3D render of one fluid's surface: fluid-fluid faces coloured, fluid-solid grey.

    Parameters
    ----------
    psi, phi : ndarray (nx, ny, nz)
    grid : Grid
    phase : {"nw", "w"}
        Non-wetting surface (red / grey, Fig. 13b) or wetting surface (green /
        grey, Fig. 13c).
    max_faces : int
        The state is coarsened by 2 per axis until the surface has at most this
        many faces (matplotlib draws about 10^5 polygons in tens of seconds).
    """
    psi = np.asarray(psi)
    phi = np.asarray(phi)
    if psi.ndim != 3 or phi.shape != psi.shape:
        raise ValueError(f"interface_render_figure: need 3D psi and phi of one shape, got {psi.shape} and {phi.shape}")
    if phase not in ("nw", "w"):
        raise ValueError(f"interface_render_figure: phase must be 'nw' or 'w', got {phase!r}")
    step = 1
    while True:
        p, f = psi[::step, ::step, ::step], phi[::step, ::step, ::step]
        grain = p > 0
        nw = (f < 0) & ~grain
        w = ~grain & ~nw
        me, other = (nw, w) if phase == "nw" else (w, nw)
        ff = phase_faces(me, other)
        fs = phase_faces(me, grain)
        if ff.shape[0] + fs.shape[0] <= max_faces or min(p.shape) <= 8:
            break
        step *= 2
    o = np.asarray(grid.origin, float)
    h = grid.dx * step
    fig = new_figure(1, size=(6.0, 5.4), subplot_kw={"projection": "3d"})[0]
    ax = fig.axes[0]
    colour = "tab:red" if phase == "nw" else "tab:green"
    for quads, col, alpha in ((fs, "0.7", 0.35), (ff, colour, 0.9)):
        if quads.shape[0]:
            ax.add_collection3d(Poly3DCollection(o + quads * h, facecolors=col, edgecolors="none", alpha=alpha))
    hi = o + np.asarray(psi.shape) * grid.dx
    ax.set_xlim(o[0], hi[0])
    ax.set_ylim(o[1], hi[1])
    ax.set_zlim(o[2], hi[2])
    ax.set_box_aspect(tuple(hi - o))
    ax.view_init(elev=elev, azim=azim)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    what = "non-wetting" if phase == "nw" else "wetting"
    ax.set_title(title or f"{what} surface: fluid-fluid {colour.split(':')[-1]}, fluid-solid grey"
                 + (f" (coarsened x{step})" if step > 1 else ""), fontsize=8)
    return fig


def throat_scatter_figure(c_eq1: np.ndarray, c_pqs: np.ndarray, *, c_inscribed: np.ndarray | None = None,
                          fitted_constant: float | None = None, title: str | None = None):
    """PQS entry curvature of throats against Eq. 1, with the line of the fitted constant.

    Parameters
    ----------
    c_eq1 : ndarray
        ``2 R_avg / r_inscribed - 1.6`` per throat.
    c_pqs : ndarray
        PQS entry curvature ``kappa R_avg`` per throat.
    c_inscribed : ndarray, optional
        ``2 R_avg / r_inscribed`` (the plain inscribed-circle value).
    fitted_constant : float, optional
        ``a`` in ``C = 2 R_avg / r - a`` fitted to the PQS values.
    """
    c_eq1 = np.asarray(c_eq1, float)
    c_pqs = np.asarray(c_pqs, float)
    fig, ax = new_figure(1, size=(4.8, 4.4))
    ok = np.isfinite(c_pqs)
    ax.scatter(c_eq1[ok], c_pqs[ok], s=18, color="tab:blue", label="PQS vs Eq. 1", zorder=3)
    if c_inscribed is not None:
        ax.scatter(c_eq1[ok], np.asarray(c_inscribed, float)[ok], s=10, marker="x", color="0.5", label="2R/r (inscribed)")
    lo = float(np.nanmin(np.concatenate([c_eq1, c_pqs[ok]]))) if ok.any() else 0.0
    hi = float(np.nanmax(np.concatenate([c_eq1, c_pqs[ok]]))) if ok.any() else 1.0
    pad = 0.05 * (hi - lo + 1e-9)
    line = np.array([lo - pad, hi + pad])
    ax.plot(line, line, "k-", lw=0.8, label="PQS = Eq. 1 (constant 1.6)")
    if fitted_constant is not None and np.isfinite(fitted_constant):
        ax.plot(line, line + 1.6 - fitted_constant, "r--", lw=0.8, label=f"fitted constant {fitted_constant:.3f}")
    ax.set_xlabel("Eq. 1: C = 2R/r - 1.6")
    ax.set_ylabel("PQS entry curvature C = κR")
    ax.legend(fontsize=7)
    ax.set_title(title or f"{int(ok.sum())} throats", fontsize=9)
    return fig


__all__ = [
    "interface_render_figure",
    "interfaces_2d_figure",
    "phase_faces",
    "pqs_curve_figure",
    "slice_figure",
    "split_cycles",
    "throat_scatter_figure",
]
