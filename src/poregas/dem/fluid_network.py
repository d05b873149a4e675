"""The single-fluid network: domain geometry from the grains, the pressure update of Eq. 8, steady flow, remeshing.

The state of the fluid is the MASS of each domain; its pressure follows from
the equation of state, ``p = K_f ln(m / (rho0 Vp))``
(:class:`poregas.dem.fluid.Fluid`). A change of pore volume at fixed mass
therefore changes the pressure by ``-K_f dVp / Vp`` (the ``-dVp`` term of
Eq. 8), and flow moves mass between domains: ``rho q dt`` leaves one and
enters the other, with ``rho`` at the throat's mean pressure, so the network
conserves mass to round-off whatever the time step. Domains of a face with a
prescribed pressure (``boundary`` pressures of the sealed faces, see
:mod:`poregas.dem.fluid_mesh`) are reservoirs: their mass is reset to
``rho(p_b) Vp`` and what flows out of them is the inflow of the balance.

Pressure update (Eq. 8, with mass as the state):

* ``explicit``: forward Euler of the fluxes, stable for
  ``dt <= min_i Vp_i / (K_f sum_j C_ij)`` (:func:`stable_time_step`); a step
  longer than that is split into equal sub-steps below the limit (at most
  ``max_substeps``, else refused naming the implicit scheme). Cost per sub-step
  O(T + M).
* ``implicit``: backward Euler of the linearised Eq. 8 for the interior
  pressures, ``(Vp/K_f + dt L) p = Vp/K_f p* + dt (reservoir terms)`` with
  ``p*`` the pressure after the volume change at fixed mass and L the
  conductance Laplacian; one sparse LU (SuperLU), reused while the pore
  volumes and conductances do not change (fixed grains) and as the
  preconditioner of conjugate gradients while the grains move
  (:class:`FluidLinearSolver`); the fluxes of the solved pressures then move
  the mass. Unconditionally stable.

A domain whose pore volume is below ``volume_floor`` times the mean (a large
grain's sector poking through a face makes it negative) stores fluid as if it
had that floor volume; how many were floored is reported.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from ..network.tessellation import face_vertices
from . import _kernels_fluid, _kernels_solve
from .fluid import Fluid, apertures, conductances
from .fluid_mesh import FluidMesh, throat_gaps

__all__ = [
    "PRESSURE_UPDATES",
    "FluidGeometry",
    "FluidLinearSolver",
    "domain_centroids",
    "explicit_update",
    "fluid_geometry",
    "grain_mean_pressure",
    "implicit_update",
    "mass_transfer",
    "permeability",
    "pressure_profile",
    "stable_time_step",
    "steady_pressure",
]

PRESSURE_UPDATES = ("explicit", "implicit")
#: smallest storage volume of a domain, as a fraction of the mean pore volume
VOLUME_FLOOR = 1e-3


def _factorise(mat):
    """Sparse LU of a symmetric positive definite matrix: minimum-degree ordering of A + A^T, diagonal pivots
    (half the fill of SuperLU's default COLAMD on a 3D network: 0.4-0.7 s a factor for 6,100 domains)."""
    return splu(mat, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options={"SymmetricMode": True})


class _LDLT:
    """The solve of a symmetric LU factor ``P A P^T = L U`` as ``L D L^T`` (``D`` the diagonal of U).

    With SuperLU's symmetric mode and diagonal pivots the row and column permutations agree and
    ``U = D L^T`` to round-off, so only L is kept, packed by supernode (runs of columns sharing
    their rows, :func:`poregas.dem._kernels_solve.supernodes`: 86 % of the 0.76 M entries of a
    6,100-domain factor are in supernodes 16 columns wide or more) and solved over dense blocks
    (:func:`poregas.dem._kernels_solve.supernodal_solve`: 0.7 ms of CPU for those 6,100 domains,
    half the time of one entry at a time); the preconditioner is exactly symmetric. The direct solve
    (:meth:`solve`) uses the float64 entries, the conjugate gradients their float32 copy (:attr:`val32`).
    """

    def __init__(self, lu) -> None:
        if not np.array_equal(lu.perm_r, lu.perm_c):
            raise ValueError("_LDLT: the factor's row and column permutations differ (not a symmetric factor)")
        low = lu.L.tocsc()
        low.sort_indices()
        ptr, row = low.indptr.astype(np.int64), low.indices.astype(np.int64)
        self.first, self.rptr, self.rows, self.vptr = _kernels_solve.supernodes(ptr, row)
        self.val = _kernels_solve.supernode_values(ptr, np.ascontiguousarray(low.data), self.first, self.rptr,
                                                   self.vptr)
        #: the entries rounded to float32: the conjugate gradients' preconditioner (still exactly symmetric and
        #: positive definite; 0.6 against 0.7 ms a solve, the same iterations on moving grains)
        self.val32 = self.val.astype(np.float32)
        self.diag = np.ascontiguousarray(lu.U.diagonal())
        self.perm = lu.perm_r.astype(np.int64)

    def solve(self, b: np.ndarray) -> np.ndarray:
        """``A^-1 b`` through the factor. O(nnz(L))."""
        return _kernels_solve.supernodal_solve(self.first, self.rptr, self.rows, self.vptr, self.val, self.diag,
                                               self.perm, np.ascontiguousarray(b, dtype=np.float64))


@dataclass
class FluidGeometry:
    """Geometry of the domains and throats at one configuration of the grains.

    ``pos`` (T, d + 1, d) vertex positions, ``radii`` (T, d + 1) grain radii at them
    (Eq. 7 applied), ``pore_volume`` (T,) as computed, ``volume`` (T,) the storage
    volume (floored), ``centroid`` (T, d), ``gap``, ``aperture``, ``length``,
    ``conductance`` (M,), ``n_floored``, ``signed_volume`` (T,) of the simplices (a domain
    whose sign differs from ``FluidMesh.orientation`` has inverted).
    """

    pos: np.ndarray
    radii: np.ndarray
    pore_volume: np.ndarray
    volume: np.ndarray
    centroid: np.ndarray
    gap: np.ndarray
    aperture: np.ndarray
    length: np.ndarray
    conductance: np.ndarray
    n_floored: int
    signed_volume: np.ndarray | None = None


def domain_centroids(pos: np.ndarray) -> np.ndarray:
    """Centroid (T, d) of each domain's vertices."""
    return pos.mean(axis=1)


def grain_mean_pressure(mesh: FluidMesh, pressure: np.ndarray, n_grains: int) -> np.ndarray:
    """Mean pressure of the domains around each grain (Eq. 7's p), (n_grains,); 0 for a grain in no domain."""
    k = mesh.cell_grains.shape[1]
    total = np.bincount(mesh.cell_grains.ravel(), weights=np.repeat(pressure, k), minlength=n_grains)
    count = mesh.domain_grains_count(n_grains)
    return np.where(count > 0, total / np.maximum(count, 1), 0.0)


def fluid_geometry(mesh: FluidMesh, x: np.ndarray, lengths: np.ndarray, r: np.ndarray, fluid: Fluid, *,
                   volume_floor: float = VOLUME_FLOOR, reference_volume: float | None = None,
                   throats: FluidGeometry | None = None) -> FluidGeometry:
    """Pore volumes, apertures (Eq. 9) and conductances (Eq. 6) for grains ``x``, radii ``r`` in a cell ``lengths``.

    ``reference_volume`` (default: the mean pore volume now) sets the floor. ``throats``, a
    geometry of the same mesh at another configuration: its gaps, apertures, lengths and
    conductances are taken as they are and only the domains (positions, volumes, centroids) are
    evaluated here (the throats frozen between updates, as YADE's FlowEngine keeps its
    conductances from one triangulation to the next). Numba kernels
    (:mod:`poregas.dem._kernels_fluid`; the 3D gaps by :func:`poregas.dem.fluid_mesh.throat_gaps`),
    O(T + M): for 1,000 spheres (6,100 domains, 12,000 throats) about 1.1 ms of CPU for the domains,
    0.8 ms for the throat lengths and 1.6 ms for the 3D gaps on one core.
    """
    d = mesh.dim
    x = np.ascontiguousarray(x, dtype=np.float64)
    lengths = np.ascontiguousarray(lengths, dtype=np.float64)
    r = np.asarray(r, dtype=np.float64)
    wrap = np.rint((mesh.x_build - x) / lengths).astype(np.int64)
    rad = np.ascontiguousarray(r[mesh.cell_grains])
    pos, signed, vp, cen = _kernels_fluid.domain_geometry(x, lengths, wrap, mesh.cell_grains, mesh.cell_shifts, rad)
    ref = float(np.mean(np.abs(vp))) if reference_volume is None else float(reference_volume)
    floor = volume_floor * ref
    vol = np.maximum(vp, floor)
    if throats is not None:
        if len(throats.conductance) != mesh.n_throats or len(throats.volume) != mesh.n_domains:
            raise ValueError(f"fluid_geometry: throats are of {len(throats.conductance)} throats and "
                             f"{len(throats.volume)} domains, the mesh has {mesh.n_throats} and {mesh.n_domains}")
        gap, ap, length, c = throats.gap, throats.aperture, throats.length, throats.conductance
    else:
        length, fpos, frad = _kernels_fluid.throat_geometry(pos, cen, rad, mesh.throat_conns, mesh.throat_shift,
                                                            lengths, mesh.throat_local, face_vertices(d))
        gap = _kernels_fluid.disk_gaps(fpos, frad) if d == 2 else throat_gaps(fpos, frad)
        ap = apertures(gap, fluid)
        c = conductances(ap, length, fluid, d)
    return FluidGeometry(pos=pos, radii=rad, pore_volume=vp, volume=vol, centroid=cen, gap=gap, aperture=ap,
                         length=length, conductance=c, n_floored=int(np.count_nonzero(vp < floor)),
                         signed_volume=signed)


def stable_time_step(mesh: FluidMesh, geo: FluidGeometry, fluid: Fluid, fixed: np.ndarray | None = None) -> float:
    """Explicit stability limit ``min_i Vp_i / (K_f sum_j C_ij)`` over the domains not held at a pressure."""
    t = mesh.n_domains
    a, b = mesh.throat_conns[:, 0], mesh.throat_conns[:, 1]
    csum = np.bincount(a, weights=geo.conductance, minlength=t) + np.bincount(b, weights=geo.conductance,
                                                                             minlength=t)
    free = np.ones(t, bool) if fixed is None else ~fixed
    ok = free & (csum > 0)
    if not ok.any():
        return math.inf
    return float(np.min(geo.volume[ok] / (fluid.bulk_modulus * csum[ok])))


def _apply_flux(mesh: FluidMesh, geo: FluidGeometry, p: np.ndarray, mass: np.ndarray, fluid: Fluid, dt: float,
                fixed: np.ndarray) -> float:
    """Move ``dt rho(p_mean) C (p_a - p_b)`` through every throat (reservoirs untouched); returns the net mass
    into the free domains. One numba pass over the throats, O(M)."""
    return float(_kernels_fluid.apply_fluxes(mesh.throat_conns, geo.conductance, p, fixed, mass, dt,
                                             fluid.density, fluid.bulk_modulus))


def explicit_update(mesh: FluidMesh, geo: FluidGeometry, mass: np.ndarray, fluid: Fluid, dt: float,
                    fixed: np.ndarray, fixed_pressure: np.ndarray, *, safety: float = 0.9,
                    max_substeps: int = 10_000) -> tuple[int, float]:
    """Advance ``mass`` (in place) by dt with forward-Euler fluxes, sub-stepping below the stability limit.

    ``fixed`` (T,) marks reservoir domains held at ``fixed_pressure`` (T,). Returns
    (sub-steps taken, net mass into the free domains).

    Raises
    ------
    ValueError
        More than ``max_substeps`` sub-steps would be needed (use the implicit update).
    """
    limit = stable_time_step(mesh, geo, fluid, fixed)
    n = 1 if dt <= safety * limit else math.ceil(dt / (safety * limit))
    if n > max_substeps:
        raise ValueError(f"explicit pressure update: dt = {dt:.3g} s needs {n} sub-steps below the stability limit "
                         f"{limit:.3g} s (Vp / (K_f sum C)); more than max_substeps = {max_substeps}: use "
                         "pressure_update='implicit'")
    h = dt / n
    inflow = 0.0
    mass[fixed] = fluid.rho(fixed_pressure[fixed]) * geo.volume[fixed]
    for _ in range(n):
        p = fluid.pressure(mass, geo.volume)
        p[fixed] = fixed_pressure[fixed]
        inflow += _apply_flux(mesh, geo, p, mass, fluid, h, fixed)
    return n, inflow


@dataclass
class _Pattern:
    """Sparsity of the free domains' matrix for one mesh and reservoir mask (built once, reused every step)."""

    key: tuple
    idx: np.ndarray
    free_domain: np.ndarray
    ptr: np.ndarray
    col: np.ndarray
    throat: np.ndarray
    dptr: np.ndarray
    dthroat: np.ndarray

    @classmethod
    def build(cls, mesh: FluidMesh, fixed: np.ndarray, key: tuple) -> _Pattern:
        free = ~fixed
        idx = np.full(mesh.n_domains, -1, np.int64)
        idx[free] = np.arange(int(free.sum()))
        ptr, col, thr, dptr, dthr = _kernels_fluid.system_pattern(mesh.throat_conns, idx)
        return cls(key=key, idx=idx, free_domain=np.flatnonzero(free), ptr=ptr, col=col, throat=thr, dptr=dptr,
                   dthroat=dthr)

    def values(self, store: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Diagonal and off-diagonal values of ``V/K_f + dt L`` (``store``, ``c = dt C``). O(T + M)."""
        diag = np.empty(len(self.free_domain))
        off = np.empty(len(self.col))
        _kernels_fluid.assemble(store, c, self.free_domain, self.ptr, self.throat, self.dptr, self.dthroat, diag, off)
        return diag, off

    def matrix(self, diag: np.ndarray, off: np.ndarray) -> sp.csc_matrix:
        """The matrix as scipy CSC (symmetric, so the CSR arrays serve), for the factorisation."""
        n = len(diag)
        mat = sp.csr_matrix((off, self.col, self.ptr), shape=(n, n)) + sp.diags(diag)
        return sp.csc_matrix(mat)


class FluidLinearSolver:
    """Backward-Euler matrices of the interior pressures, solved by a sparse LU reused while it serves.

    The matrix ``V/K_f + dt L`` is assembled by numba kernels into a sparsity pattern
    built once per mesh. A call with the same matrix inputs (storage volumes,
    conductances, dt, reservoir mask) reuses the LU factors (fixed grains: one
    factorisation a run). When the grains moved, the matrix changed a little: it is
    solved by conjugate gradients preconditioned with the last LU (its entries in float32),
    starting from ``guess`` (the previous step's pressures), and refactorised only when
    that takes more than ``max_iterations`` or the mesh changed. The ``tolerance`` bounds
    the estimated error of the pressures relative to their largest magnitude; it sets
    the pressures' accuracy only: the mass moved by the fluxes of any pressures is
    conserved exactly. ``factorisations`` and ``iterations`` (one preconditioner solve
    each) count the work done. Measured on 1,000 moving spheres in water
    (``benchmarks/fluid_dem_speed.py``, throats updated every 10 steps): the extrapolated
    guess is 1e-5 to 1e-4 of the largest pressure away, one iteration leaves 8e-9 to 6e-8
    of it and two 3e-11 to 4e-10, so a step takes two (one would need a tolerance of 1e-7).
    Cost for 6,100 domains (SuperLU, 0.76 M entries in L): a factorisation 0.4-0.6 s, a
    direct solve (:class:`_LDLT`, float64) about 0.7 ms of CPU and a preconditioner solve
    (float32) about 0.6 ms.
    """

    def __init__(self, *, tolerance: float = 1e-9, max_iterations: int = 10) -> None:
        if not (isinstance(tolerance, (int, float)) and 0 < tolerance < 1):
            raise ValueError(f"FluidLinearSolver: tolerance must be in (0, 1), got {tolerance!r}")
        if isinstance(max_iterations, bool) or not isinstance(max_iterations, int) or max_iterations < 2:
            raise ValueError(f"FluidLinearSolver: max_iterations must be an integer >= 2, got {max_iterations!r}")
        self._key = None
        self._pattern = None
        self._lu = None
        self._assembled = None  # (key, pattern, diag, off) of the last matrix assembled
        self.tolerance = float(tolerance)
        self.max_iterations = int(max_iterations)
        self.factorisations = 0
        self.iterations = 0
        self.factor_volume = self.factor_conductance = None

    def _get_pattern(self, mesh: FluidMesh, fixed: np.ndarray) -> tuple[_Pattern, bool]:
        """The pattern of this mesh and mask, and whether it is the one the stored LU was made on."""
        key = (id(mesh), mesh.n_domains, mesh.n_throats, fixed.tobytes())
        same = self._pattern is not None and self._pattern.key == key
        return (self._pattern if same else _Pattern.build(mesh, fixed, key)), same

    def _pcg(self, pat: _Pattern, diag: np.ndarray, off: np.ndarray, rhs: np.ndarray, x0: np.ndarray
             ) -> np.ndarray | None:
        """Conjugate gradients on the matrix preconditioned by the stored LU; None if not converged in time.

        Stops when the estimated error of the pressures, the last update times ``q / (1 - q)``
        with q the ratio of the last two updates (the contraction the LU of a nearby matrix
        gives), is below ``tolerance`` times their largest magnitude.
        """
        lu = self._lu
        x, k, ok = _kernels_solve.preconditioned_cg(diag, off, pat.ptr, pat.col, rhs, x0, lu.first, lu.rptr, lu.rows,
                                                    lu.vptr, lu.val32, lu.diag, lu.perm, self.tolerance,
                                                    self.max_iterations)
        self.iterations += k
        return x if ok else None

    def solve(self, mesh: FluidMesh, geo: FluidGeometry, fluid: Fluid, dt: float, fixed: np.ndarray,
              rhs_storage: np.ndarray, fixed_pressure: np.ndarray, guess: np.ndarray | None = None) -> np.ndarray:
        """Pressures (T,) solving ``(V/K_f + dt L) p = V/K_f p* + reservoir terms``; fixed domains keep theirs.

        ``rhs_storage`` is p*; ``guess`` (T,) starts the iterations (default p*).
        """
        pat, same = self._get_pattern(mesh, fixed)
        p = np.array(fixed_pressure, dtype=np.float64, copy=True)
        nf = len(pat.free_domain)
        if not nf:
            return p
        c = geo.conductance * dt
        store = geo.volume / fluid.bulk_modulus
        rhs = _kernels_fluid.reservoir_rhs(store, rhs_storage, c, mesh.throat_conns, pat.idx,
                                           p, pat.free_domain)
        key = (dt, fixed.tobytes(), geo.volume.tobytes(), geo.conductance.tobytes())
        if same and key == self._key:
            p[pat.free_domain] = self._lu.solve(rhs)
            return p
        diag, off = self._values(pat, key, store, c)
        sol = None
        if same and self._lu is not None:
            start = rhs_storage if guess is None else guess
            sol = self._pcg(pat, diag, off, rhs, np.ascontiguousarray(start[pat.free_domain], dtype=np.float64))
        if sol is None:
            self._factor(pat, diag, off, key, geo.volume, geo.conductance)
            sol = self._lu.solve(rhs)
        p[pat.free_domain] = sol
        return p

    def _values(self, pat: _Pattern, key: tuple, store: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The matrix values of ``key``, assembled again only when it changed (with frozen throats the matrix is
        the same from one update to the next). O(T + M) when assembled."""
        a = self._assembled
        if a is None or a[1] is not pat or a[0] != key:
            a = self._assembled = (key, pat, *pat.values(store, c))
        return a[2], a[3]

    def _factor(self, pat: _Pattern, diag: np.ndarray, off: np.ndarray, key: tuple, volume: np.ndarray,
                conductance: np.ndarray) -> None:
        self._lu = _LDLT(_factorise(pat.matrix(diag, off)))
        self._key, self._pattern = key, pat
        self.factor_volume, self.factor_conductance = volume.copy(), conductance.copy()
        self.factorisations += 1

    def prime(self, mesh: FluidMesh, volume: np.ndarray, conductance: np.ndarray, fluid: Fluid, dt: float,
              fixed: np.ndarray) -> None:
        """Factorise the matrix of these storage volumes and conductances (as a resumed run's solver had)."""
        pat, _ = self._get_pattern(mesh, fixed)
        if not len(pat.free_domain):
            return
        diag, off = pat.values(volume / fluid.bulk_modulus, conductance * dt)
        key = (dt, fixed.tobytes(), volume.tobytes(), conductance.tobytes())
        self._factor(pat, diag, off, key, volume, conductance)


def implicit_update(mesh: FluidMesh, geo: FluidGeometry, mass: np.ndarray, fluid: Fluid, dt: float,
                    fixed: np.ndarray, fixed_pressure: np.ndarray, solver: FluidLinearSolver,
                    guess: np.ndarray | None = None, storage_volume: np.ndarray | None = None) -> float:
    """Advance ``mass`` (in place) by dt with the backward-Euler pressures; returns the net mass into free domains.

    One sparse solve (a factorisation only when the matrix changed; with moving grains a few
    conjugate-gradient iterations from ``guess``, e.g. the last pressures). ``storage_volume``
    (T,), default ``geo.volume``: the volumes of the storage term ``V/K_f`` of the matrix and its
    right-hand side, e.g. those of the last throat update, so that the matrix stays the one factorised
    then (YADE's FlowEngine keeps its void volumes in the matrix likewise); ``p*`` is always that of
    ``mass`` in ``geo.volume``, and the mass moved is conserved whatever the storage. O(T + M) plus
    the solve.
    """
    mass[fixed] = fluid.rho(fixed_pressure[fixed]) * geo.volume[fixed]
    pstar = fluid.pressure(mass, geo.volume)
    mgeo = geo if storage_volume is None else dataclasses.replace(geo, volume=storage_volume)
    p = solver.solve(mesh, mgeo, fluid, dt, fixed, pstar, fixed_pressure, guess=guess)
    return _apply_flux(mesh, geo, p, mass, fluid, dt, fixed)


def steady_pressure(mesh: FluidMesh, geo: FluidGeometry, fixed: np.ndarray, fixed_pressure: np.ndarray
                    ) -> np.ndarray:
    """Steady (incompressible) pressures: ``L p = 0`` in the free domains, p given in the fixed ones. One sparse solve.

    Free domains not connected to any fixed one are left at 0.
    """
    t = mesh.n_domains
    free = ~fixed
    idx = np.full(t, -1, np.int64)
    idx[free] = np.arange(int(free.sum()))
    a, b = mesh.throat_conns[:, 0], mesh.throat_conns[:, 1]
    c = geo.conductance
    diag = np.bincount(a, weights=c, minlength=t) + np.bincount(b, weights=c, minlength=t)
    both = free[a] & free[b]
    nf = int(free.sum())
    eps = 1e-300
    rows = np.concatenate([idx[free], idx[a[both]], idx[b[both]]])
    cols = np.concatenate([idx[free], idx[b[both]], idx[a[both]]])
    vals = np.concatenate([diag[free] + eps, -c[both], -c[both]])
    mat = sp.csc_matrix((vals, (rows, cols)), shape=(nf, nf))
    rhs = np.zeros(t)
    ra = free[a] & fixed[b]
    rb = free[b] & fixed[a]
    np.add.at(rhs, a[ra], c[ra] * fixed_pressure[b[ra]])
    np.add.at(rhs, b[rb], c[rb] * fixed_pressure[a[rb]])
    p = fixed_pressure.copy()
    p[free] = _factorise(mat).solve(rhs[free])
    return p


def permeability(mesh: FluidMesh, geo: FluidGeometry, lengths: np.ndarray, fluid: Fluid, *,
                 pressure_drop: float = 1.0) -> dict:
    """Darcy permeability of the sample between the two sealed faces, from one steady solve.

    The ``+`` face's domains are held at ``pressure_drop``, the ``-`` face's at 0;
    ``k = mu Q H / (A dp)`` with Q the volume flow out of the ``+`` reservoir,
    A the cross-section (2D: width x unit thickness) and H the distance between
    the mean centroids of the two reservoir layers along the sealed axis.

    Returns
    -------
    dict
        ``permeability, flow, length, area, pressure_drop``.
    """
    ax = mesh.sealed_axis
    if ax < 0:
        raise ValueError("permeability: the mesh has no sealed axis (build it with sealed_axis=)")
    name = "xyz"[ax]
    top, bottom = mesh.face_domains[f"{name}+"], mesh.face_domains[f"{name}-"]
    t = mesh.n_domains
    fixed = np.zeros(t, bool)
    fixed[top] = fixed[bottom] = True
    fp = np.zeros(t)
    fp[top] = pressure_drop
    p = steady_pressure(mesh, geo, fixed, fp)
    a, b = mesh.throat_conns[:, 0], mesh.throat_conns[:, 1]
    q = geo.conductance * (p[a] - p[b])
    is_top = np.zeros(t, bool)
    is_top[top] = True
    flow = float(np.sum(np.where(is_top[a] & ~is_top[b], q, 0.0)) - np.sum(np.where(is_top[b] & ~is_top[a], q, 0.0)))
    cy = np.mod(geo.centroid[:, ax], lengths[ax])
    h = float(cy[top].mean() - cy[bottom].mean())
    area = float(np.prod(np.delete(lengths, ax)))
    return {"permeability": fluid.viscosity * flow * h / (area * pressure_drop), "flow": flow, "length": h,
            "area": area, "pressure_drop": float(pressure_drop), "pressure": p}


def pressure_profile(geo: FluidGeometry, pressure: np.ndarray, axis: int, length: float, bins: int
                     ) -> tuple[list, list]:
    """Volume-weighted mean pressure and distance from the ``+`` face (``length`` minus the centroid's coordinate
    on ``axis``) of the domains in each of ``bins`` equal slabs; a slab without a domain gives None. O(T)."""
    dist = length - np.mod(geo.centroid[:, axis], length)
    k = np.minimum((dist / length * bins).astype(np.int64), bins - 1)
    v = geo.volume
    vol = np.bincount(k, weights=v, minlength=bins)
    pv = np.bincount(k, weights=v * pressure, minlength=bins)
    zv = np.bincount(k, weights=v * dist, minlength=bins)
    empty = vol <= 0
    vol = np.where(empty, 1.0, vol)
    return [None if e else float(q) for e, q in zip(empty, pv / vol)], \
        [None if e else float(q) for e, q in zip(empty, zv / vol)]


def mass_transfer(old: FluidMesh, old_mass: np.ndarray, new: FluidMesh, new_volume: np.ndarray,
                  n_grains: int) -> np.ndarray:
    """Carry fluid mass from the domains of ``old`` to those of ``new`` through the grains; conserves the total.

    Rule: each old domain gives its mass to its d + 1 grains in equal shares;
    each grain gives what it holds to the new domains it is a vertex of, in
    proportion to their storage volumes. Every share sums to one, so the total
    mass is kept to round-off; a uniform density stays uniform where a grain's
    star of domains keeps its volume. O(T). A grain in no new domain (cannot
    happen in a periodic Delaunay tessellation) would lose its mass: refused.
    """
    k = old.cell_grains.shape[1]
    held = np.bincount(old.cell_grains.ravel(), weights=np.repeat(old_mass / k, k), minlength=n_grains)
    share = np.repeat(new_volume, k)
    star = np.bincount(new.cell_grains.ravel(), weights=share, minlength=n_grains)
    if np.any((held != 0) & (star <= 0)):
        raise ValueError("mass_transfer: a grain holding fluid is no vertex of the new mesh")
    per = held / np.where(star > 0, star, 1.0)
    w = per[new.cell_grains] * new_volume[:, None]
    return w.sum(axis=1)
