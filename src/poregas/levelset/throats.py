"""Entry curvature of single pore throats by PQS in their own geometry: testing Eq. 1.

The paper proposes PQS to test the approximation of Eq. 1,
``C = 2 R_avg / r_inscribed - 1.6``. For one throat of a network (a Delaunay face
of three grains) this module builds a local grid in the throat's frame
(``x`` along the face normal, from the pore the non-wetting phase comes from to
the pore it enters) and runs PQS drainage there:

- **upstream (x < 0)**: the triangular prism over the triangle of the three
  grain centres, grain space everywhere outside it ("blocking the other faces by
  extending grain space"), and no grain other than the throat's three. The
  non-wetting phase enters at ``x-`` and reaches the throat through this
  channel, whose own entry curvature is far below the throat's;
- **downstream (x > 0)**: the pack as it is (every grain near the throat,
  including the apex grain of the downstream pore), so the meniscus bulges into
  the real pore; the wetting phase leaves at ``x+``.

The face plane at ``x = 0`` is grain space outside the triangle, so the throat
is the only opening between the two sides. The throat is *passed* at the first
curvature step after which the non-wetting phase reaches ``x >= x_pass``, a
plane downstream that no stable meniscus held in the throat reaches
(``x_pass = 2 r_inscribed + 2 dx``, and at most 80 % of the way to the bottom
of the downstream apex grain): a meniscus held by the throat bulges beyond its
narrowest section by at most about its own radius ``2/kappa ~ r_inscribed``.

Because drainage states below the entry curvature do not depend on the path,
the entry curvature is bracketed in two runs: a coarse curvature ladder, then a
fine ladder started just below the coarse bracket.

:func:`throat3_entry_curvature` does the same for three equal spheres with an
equal gap (the ``throat3`` geometry, no downstream apex), where the
Mayer–Stowe–Princen value for touching spheres is C = 11.32.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..io.files import write_csv
from ..network.geometry import critical_curvature, throat_inscribed_circle
from ..packing.packing import Packing
from ..progress import compile_notice
from .geometries import Geometry, cell_centres, grid_for_bounds, polygon_signed_distance, throat3
from .solid import grain_levelset

__all__ = [
    "ThroatProblem",
    "ThroatTable",
    "fit_eq1_constant",
    "local_throat_problem",
    "throat3_entry_curvature",
    "throat_entry_curvatures",
]


@dataclass
class ThroatProblem:
    """The local PQS problem of one throat.

    Attributes
    ----------
    geometry : Geometry
        ψ on the local grid, inlet ``x-``, outlet ``x+``.
    r_inscribed : float
        Throat radius (largest circle in the face clearing its grains), in the
        pack's length unit.
    r_avg : float
        Mean grain radius of the pack (length scale of C).
    x_pass : float
        The throat is passed when the non-wetting phase reaches ``x >= x_pass``.
    rotation : ndarray (3, 3)
        Rows are the local axes (normal, in-plane, in-plane) in pack coordinates.
    centre : ndarray (3,)
        Centroid of the triangle of grain centres, the local origin (pack coordinates).
    """

    geometry: Geometry
    r_inscribed: float
    r_avg: float
    x_pass: float
    rotation: np.ndarray
    centre: np.ndarray


def _inscribed_radius_2d(tri: np.ndarray, radii: np.ndarray) -> float:
    """Largest circle centred in the triangle ``tri`` (3, 2) that clears the three grain circles (exact).

    ``max over P in the triangle of min_i (|P - X_i| - r_i)``, by the network's own
    kernel (:func:`poregas.network.geometry.throat_inscribed_circle`) with the
    triangle in the plane z = 0, so network throats and their PQS problems agree.
    """
    pts = np.zeros((1, 3, 3))
    pts[0, :, :2] = np.asarray(tri, float)
    r, _, _ = throat_inscribed_circle(pts, np.asarray(radii, float).reshape(1, 3))
    return float(r[0])


def local_throat_problem(
    packing: Packing,
    grains: tuple[int, int, int],
    downstream_apex: int | None,
    *,
    dx: float,
    r_inscribed: float | None = None,
    upstream_length: float | None = None,
    margin: float | None = None,
) -> ThroatProblem:
    """Build the local grid and ψ of the throat between three grains of a pack.

    Parameters
    ----------
    packing : Packing
        3D pack, periodic or finite.
    grains : three ints
        Grain indices of the throat (face).
    downstream_apex : int or None
        The fourth grain of the pore entered through the throat; it fixes the
        direction of ``x`` (towards it) and caps the pass plane. With None the
        sign of ``x`` is that of the right-handed normal of ``grains``.
    dx : float
        Grid spacing.
    r_inscribed : float, optional
        The throat radius if known (e.g. ``network.throat_r_inscribed``);
        computed from the three grains otherwise.
    upstream_length, margin : float, optional
        Length of the upstream channel (default 0.6 R_avg) and lateral margin
        around the triangle (default 0.25 R_avg).
    """
    if packing.dim != 3:
        raise ValueError("local_throat_problem: needs a 3D pack")
    g = [int(k) for k in grains]
    if len(set(g)) != 3 or min(g) < 0 or max(g) >= packing.n:
        raise ValueError(f"local_throat_problem: grains must be 3 distinct indices in [0, {packing.n}), got {grains}")
    if not np.isfinite(dx) or dx <= 0:
        raise ValueError(f"local_throat_problem: dx must be > 0, got {dx}")
    box = packing.box
    R = packing.mean_radius
    X0 = packing.centers[g[0]]
    X = X0 + box.minimum_image(packing.centers[g] - X0)
    T = X.mean(axis=0)
    n = np.cross(X[1] - X[0], X[2] - X[0])
    if np.linalg.norm(n) < 1e-12 * R * R:
        raise ValueError(f"local_throat_problem: grains {g} are collinear")
    n /= np.linalg.norm(n)
    apex_x = None
    if downstream_apex is not None:
        A = T + box.minimum_image(packing.centers[int(downstream_apex)] - T)
        if np.dot(A - T, n) < 0:
            n = -n
        apex_x = float(np.dot(A - T, n))
    ey = X[0] - T
    ey -= np.dot(ey, n) * n
    ey /= np.linalg.norm(ey)
    ez = np.cross(n, ey)
    Q = np.vstack([n, ey, ez])
    tri = (X - T) @ Q[1:].T  # (3, 2) in-plane
    rr = packing.radii[g]
    r_in = _inscribed_radius_2d(tri, rr) if r_inscribed is None else float(r_inscribed)
    if r_in <= 0:
        raise ValueError(f"local_throat_problem: the throat of grains {g} is closed (r_inscribed = {r_in:.3g})")
    la = 0.6 * R if upstream_length is None else float(upstream_length)
    m = 0.25 * R if margin is None else float(margin)
    lb = (apex_x if apex_x is not None and apex_x > 0.5 * R else 1.2 * R)
    lo = np.array([-la, tri[:, 0].min() - m, tri[:, 1].min() - m])
    hi = np.array([lb, tri[:, 0].max() + m, tri[:, 1].max() + m])
    grid = grid_for_bounds(lo, hi, dx)
    # every grain (nearest image) that can reach the local box
    reach = np.linalg.norm(np.maximum(np.abs(lo), np.abs(hi))) + 2 * packing.radii.max()
    rel = box.minimum_image(packing.centers - T)
    near = np.flatnonzero(np.linalg.norm(rel, axis=1) < reach)
    loc = rel[near] @ Q.T
    s_c = polygon_signed_distance(loc[:, 1:], tri)
    is_throat = np.isin(near, g)
    blocks_channel = (loc[:, 0] < 0) & (s_c < packing.radii[near]) & ~is_throat
    keep = ~blocks_channel
    local = Packing.finite(loc[keep], packing.radii[near][keep])
    psi = grain_levelset(local, grid)
    x, y, z = np.meshgrid(*cell_centres(grid), indexing="ij", sparse=True)
    yy, zz = np.broadcast_arrays(y, z)
    s = polygon_signed_distance(np.stack([yy[0], zz[0]], axis=-1), tri)[None, :, :]
    # signed distance to the blocked region {x <= 0, outside the triangle}
    block = np.where(
        x <= 0,
        np.where(s >= 0, np.minimum(-x, s), s),
        np.where(s >= 0, -x, -np.sqrt(x * x + s * s)),
    )
    psi = np.maximum(psi, block)
    x_pass = 2 * r_in + 2 * dx
    if apex_x is not None:
        bottom = apex_x - packing.radii[int(downstream_apex)]
        if bottom > 0:
            x_pass = min(x_pass, 0.8 * bottom)
    x_pass = max(x_pass, r_in + dx)
    geo = Geometry("throat", psi, grid, R, packing=local,
                   params={"grains": g, "downstream_apex": downstream_apex, "r_inscribed": r_in, "dx": dx})
    return ThroatProblem(geo, r_in, R, x_pass, Q, T)


def _passed(phi: np.ndarray, psi: np.ndarray, beyond: np.ndarray) -> bool:
    return bool(((np.asarray(phi).reshape(psi.shape) < 0) & (psi < 0))[beyond].any())


def _ladder(psi, grid, k0, k1, dk, *, x_pass, progress=False, **pqs) -> tuple[float, float, int]:
    """Drainage at k0, k0 + dk, ... <= k1, stopped at the first step that passes ``x_pass``."""
    from .pqs import PQSSimulation

    n = int(np.floor((k1 - k0) / dk + 1e-9)) + 1
    sim = PQSSimulation(psi, grid, cycle="drainage", inlet="x-", outlet="x+", curvature_start=k0, dkappa=dk,
                        kappa_max=k0 + (n - 1) * dk + 1e-9 * dk, progress=False, **pqs)
    rows = sim.iterate()
    beyond = (cell_centres(grid)[0] >= x_pass).reshape((-1,) + (1,) * (grid.dim - 1))
    beyond = np.broadcast_to(beyond, psi.shape)
    below, steps = np.nan, 0
    while True:
        row = next(rows, None)
        if row is None:
            return below, np.nan, steps
        steps += 1
        if progress:
            print(f"  kappa = {row['curvature']:.4f}  sw = {row['sw']:.4f}  iterations = {row['iterations']}  "
                  f"{row['event']}", flush=True)
        if _passed(sim.phi, psi, beyond):
            return below, float(row["curvature"]), steps
        below = float(row["curvature"])


def _entry_curvature(psi, grid, r_in, x_pass, *, coarse=0.04, fine=0.005, start=0.6, progress=False, **pqs) -> dict:
    """Two-ladder search of the passage curvature; ``start``, ``coarse``, ``fine`` are fractions of ``2 / r_in``."""
    k_ins = 2.0 / r_in
    t0 = time.perf_counter()
    lo, hi, n1 = _ladder(psi, grid, start * k_ins, 1.2 * k_ins, coarse * k_ins, x_pass=x_pass, progress=progress,
                         **pqs)
    if not np.isfinite(hi):
        return {"kappa": np.nan, "kappa_below": lo, "steps": n1, "seconds": time.perf_counter() - t0}
    start = hi - coarse * k_ins if not np.isfinite(lo) else lo
    lo2, hi2, n2 = _ladder(psi, grid, start, hi, fine * k_ins, x_pass=x_pass, progress=progress, **pqs)
    kappa = hi2 if np.isfinite(hi2) else hi
    below = lo2 if np.isfinite(lo2) else start
    return {"kappa": kappa, "kappa_below": below, "steps": n1 + n2, "seconds": time.perf_counter() - t0}


def throat3_entry_curvature(gap: float = 0.0, radius: float = 1.0, *, dx: float | None = None,
                            coarse: float = 0.04, fine: float = 0.005, start: float = 0.6, **pqs) -> dict:
    """PQS entry curvature of three equal spheres with gap G (the ``throat3`` geometry).

    Returns
    -------
    dict
        ``c_pqs`` (C = kappa R at passage; the bracket is ``[c_below, c_pqs]``),
        ``c_eq1``, ``c_inscribed``, ``r_inscribed``, ``dx``, ``steps``, ``seconds``.
    """
    geo = throat3(gap, radius, dx=dx)
    r_in = geo.params["r_inscribed"]
    x_pass = 2 * r_in + 2 * geo.grid.dx
    out = _entry_curvature(geo.psi, geo.grid, r_in, x_pass, coarse=coarse, fine=fine, start=start, **pqs)
    return {
        "c_pqs": out["kappa"] * radius, "c_below": out["kappa_below"] * radius,
        "c_eq1": geo.params["c_eq1"], "c_inscribed": geo.params["c_inscribed"], "r_inscribed": r_in,
        "dx": geo.grid.dx, "shape": geo.grid.shape, "steps": out["steps"], "seconds": out["seconds"],
    }


def fit_eq1_constant(c_inscribed: np.ndarray, c_pqs: np.ndarray) -> tuple[float, float]:
    """The constant ``a`` of ``C = 2 R_avg / r - a`` that fits PQS best (least squares).

    Returns
    -------
    (a, rms)
        ``a = mean(2R/r - C_pqs)`` over finite entries and the RMS residual.
    """
    ci = np.asarray(c_inscribed, float)
    cp = np.asarray(c_pqs, float)
    ok = np.isfinite(ci) & np.isfinite(cp)
    if not ok.any():
        return np.nan, np.nan
    d = ci[ok] - cp[ok]
    a = float(d.mean())
    return a, float(np.sqrt(np.mean((d - a) ** 2)))


@dataclass
class ThroatTable:
    """PQS entry curvatures of sampled throats beside Eq. 1 (columns of ``throats.csv``).

    Attributes
    ----------
    columns : dict of str -> ndarray
        ``throat, pore_a, pore_b, r_inscribed, c_inscribed, c_eq1, c_pqs,
        c_pqs_below, steps, seconds`` (C values dimensionless, ``kappa R_avg``).
    fitted_constant : float
        ``a`` in ``C = 2 R_avg / r - a`` fitted to the PQS values (Eq. 1 uses 1.6).
    fit_rms : float
        RMS residual of that fit.
    dx : float
    """

    columns: dict[str, np.ndarray]
    fitted_constant: float
    fit_rms: float
    dx: float
    extra: dict = field(default_factory=dict)

    def save(self, path) -> None:
        """Write ``throats.csv``."""
        write_csv(path, self.columns)


def throat_entry_curvatures(
    network,
    packing: Packing,
    *,
    sample: int = 10,
    seed: int | np.random.Generator | None = 0,
    dx: float | None = None,
    throats: np.ndarray | None = None,
    coarse: float = 0.04,
    fine: float = 0.005,
    progress: bool = False,
    **pqs,
) -> ThroatTable:
    """PQS entry curvature of ``sample`` random throats of a network, beside Eq. 1.

    Parameters
    ----------
    network : PoreNetwork
        From :func:`poregas.network.extract_network` of ``packing`` (uses
        ``throat_grains``, ``throat_conns``, ``pore_grains``,
        ``throat_r_inscribed`` and ``r_avg``).
    packing : Packing
        The pack the network was extracted from (same grain indices).
    sample : int
        Number of throats drawn without replacement among open throats.
    seed : int or Generator
        Seed of the draw.
    dx : float, optional
        Grid spacing; default ``r_inscribed / 6`` per throat (12 cells across
        the inscribed circle's diameter).
    throats : array of int, optional
        Explicit throat indices instead of a random sample.
    coarse, fine : float
        Curvature steps of the two ladders, as fractions of ``2 / r_inscribed``.
    **pqs
        Passed to :func:`~poregas.levelset.run_pqs`.

    Returns
    -------
    ThroatTable

    Notes
    -----
    Cost: two PQS ladders (about 25 curvature steps) per throat on a grid of
    roughly ``(2.5 R / dx)^3`` cells.
    """
    r_avg = float(network.r_avg)
    r_t = np.asarray(network.throat_r_inscribed, float)
    if throats is None:
        open_t = np.flatnonzero(np.isfinite(r_t) & (r_t > 0))
        if sample < 1:
            raise ValueError(f"sample must be >= 1, got {sample}")
        if open_t.size == 0:
            raise ValueError("the network has no open throat")
        rng = np.random.default_rng(seed)
        throats = np.sort(rng.choice(open_t, size=min(int(sample), open_t.size), replace=False))
    throats = np.asarray(throats, dtype=np.int64)
    rows = {k: [] for k in ("throat", "pore_a", "pore_b", "r_inscribed", "c_inscribed", "c_eq1", "c_pqs",
                            "c_pqs_below", "steps", "seconds", "dx")}
    iterator = throats
    if progress:
        from tqdm import tqdm

        iterator = tqdm(throats, desc="throats", unit="throat")
    with compile_notice(iterator if progress else None, enabled=progress):
        for t in iterator:
            grains = tuple(int(v) for v in network.throat_grains[t])
            pa, pb = (int(v) for v in network.throat_conns[t])
            apex = [int(v) for v in network.pore_grains[pb] if int(v) not in grains]
            r_in = float(r_t[t])
            h = r_in / 6 if dx is None else float(dx)
            prob = local_throat_problem(packing, grains, apex[0] if len(apex) == 1 else None, dx=h, r_inscribed=r_in)
            res = _entry_curvature(prob.geometry.psi, prob.geometry.grid, r_in, prob.x_pass, coarse=coarse, fine=fine, **pqs)
            rows["throat"].append(int(t))
            rows["pore_a"].append(pa)
            rows["pore_b"].append(pb)
            rows["r_inscribed"].append(r_in)
            rows["c_inscribed"].append(2 * r_avg / r_in)
            rows["c_eq1"].append(float(critical_curvature(r_in, r_avg)))
            rows["c_pqs"].append(res["kappa"] * r_avg)
            rows["c_pqs_below"].append(res["kappa_below"] * r_avg)
            rows["steps"].append(int(res["steps"]))
            rows["seconds"].append(float(res["seconds"]))
            rows["dx"].append(h)
    cols = {k: np.asarray(v) for k, v in rows.items()}
    a, rms = fit_eq1_constant(cols["c_inscribed"], cols["c_pqs"])
    return ThroatTable(cols, a, rms, float(np.median(cols["dx"])) if cols["dx"].size else np.nan)
