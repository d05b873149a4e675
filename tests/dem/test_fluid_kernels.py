"""The fluid kernels' numerics against independent ones: the solid angles' atan2, the supernodal factor solve."""

from __future__ import annotations

import math

import numba
import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve

from poregas.dem import _kernels_fluid, _kernels_solve
from poregas.dem.fluid import Fluid
from poregas.dem.fluid_mesh import build_fluid_mesh
from poregas.dem.fluid_network import _LDLT, _factorise, fluid_geometry
from poregas.network import geometry

from ._fluid_samples import spheres


@numba.njit(cache=True)
def _atan2_all(num, den):
    out = np.empty(num.shape[0])
    for i in range(num.shape[0]):
        out[i] = _kernels_fluid._atan2_upper(num[i], den[i])
    return out


def test_solid_angle_atan2_is_within_an_ulp_of_libm(seed):
    rng = np.random.default_rng(seed(31))
    n = 20_000
    num = np.abs(rng.standard_normal(n)) * 10.0 ** rng.uniform(-4.5, 4.5, n)
    den = rng.standard_normal(n) * 10.0 ** rng.uniform(-4.5, 4.5, n)
    num[:3], den[:3] = [1.0, 0.0, 2.0], [0.0, 1.0, -0.0]  # pi/2, 0, pi/2
    ref = np.array([math.atan2(a, b) for a, b in zip(num, den)])
    got = _atan2_all(num, den)
    assert np.all(np.abs(got - ref) <= 2.0 * np.spacing(np.maximum(np.abs(ref), 1e-300)))


def test_pore_volumes_match_the_network_geometry(seed):
    # the kernel's solid angles (Cephes atan, edge lengths once) against poregas.network.geometry's own
    x, r, box = spheres(4, seed(32), jitter=0.15)
    mesh = build_fluid_mesh(x, r, box)
    geo = fluid_geometry(mesh, x, box.lengths, r, Fluid(a0=2e-5))
    ref = geometry.pore_volume(mesh.positions(x, box.lengths), r[mesh.cell_grains])
    assert np.allclose(geo.pore_volume, ref, rtol=0, atol=1e-12 * np.abs(ref).max())


def test_supernodal_solve_matches_an_independent_sparse_solve(seed):
    # a 3D Laplacian plus a small diagonal (the backward-Euler matrix's shape), its SuperLU factor packed by
    # supernodes, wide ones among them: the solve against scipy's spsolve, in float64 and with float32 entries
    x, r, box = spheres(6, seed(33))
    mesh = build_fluid_mesh(x, r, box)
    t = mesh.n_domains
    a, b = mesh.throat_conns[:, 0], mesh.throat_conns[:, 1]
    c = np.random.default_rng(seed(33)).uniform(0.5, 2.0, len(a))
    lap = sp.coo_matrix(
        (np.concatenate([c, c, -c, -c]), (np.concatenate([a, b, a, b]), np.concatenate([a, b, b, a]))), shape=(t, t)
    )
    mat = sp.csc_matrix(lap + sp.diags(np.full(t, 1e-3)))
    lu = _LDLT(_factorise(mat))
    assert np.diff(lu.first).max() >= 16  # the dense blocks are exercised
    rhs = np.random.default_rng(seed(34)).standard_normal(t)
    ref = spsolve(mat, rhs)
    assert np.allclose(lu.solve(rhs), ref, rtol=0, atol=1e-10 * np.abs(ref).max())
    x32 = _kernels_solve.supernodal_solve(lu.first, lu.rptr, lu.rows, lu.vptr, lu.val32, lu.diag, lu.perm, rhs)
    assert np.allclose(x32, ref, rtol=0, atol=1e-4 * np.abs(ref).max())  # float32 entries: a preconditioner
