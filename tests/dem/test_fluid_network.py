"""The fluid network: steady Darcy flow, pressure diffusion (Eq. 8) against the 1D solution, stability, mass."""

from __future__ import annotations

import numpy as np
import pytest

from poregas.dem.fluid import Fluid
from poregas.dem.fluid_mesh import build_fluid_mesh
from poregas.dem.fluid_network import (
    FluidLinearSolver,
    explicit_update,
    fluid_geometry,
    implicit_update,
    mass_transfer,
    permeability,
    stable_time_step,
)

from ._fluid_samples import disks, spheres

LUB = dict(conductance="lubrication", f=1.0)


def _sample(dim, seed, scale=1.0, **kw):
    if dim == 2:
        x, r, box = disks(6, 16, seed, radius=1e-3 * scale, **kw)
    else:
        x, r, box = spheres(4, seed, spacing=1e-3 * scale, radius=0.3e-3 * scale)
    return x, r, box


@pytest.mark.parametrize("dim", [2, 3])
def test_steady_flow_permeability_does_not_depend_on_the_pressure_drop(dim, seed):
    x, r, box = _sample(dim, seed(11))
    fl = Fluid(a0=2e-5, **LUB)
    mesh = build_fluid_mesh(x, r, box, sealed_axis=dim - 1)
    geo = fluid_geometry(mesh, x, box.lengths, r, fl)
    ks = [permeability(mesh, geo, box.lengths, fl, pressure_drop=dp)["permeability"] for dp in (1.0, 1e3, 1e6)]
    assert ks[0] > 0
    assert np.allclose(ks, ks[0], rtol=1e-10)


@pytest.mark.parametrize("dim", [2, 3])
def test_permeability_scales_with_grain_size_squared(dim, seed):
    out = []
    for scale in (1.0, 3.0):
        x, r, box = _sample(dim, seed(12), scale)
        fl = Fluid(a0=2e-5 * scale, **LUB)
        mesh = build_fluid_mesh(x, r, box, sealed_axis=dim - 1)
        geo = fluid_geometry(mesh, x, box.lengths, r, fl)
        out.append(permeability(mesh, geo, box.lengths, fl)["permeability"])
    assert out[1] / out[0] == pytest.approx(9.0, rel=1e-9)


def _diffusion(z, t, h, d, pb, terms=400):
    """p(z, t) of dp/dt = D d2p/dz2 on [0, h], p(0) = pb, dp/dz(h) = 0, p(z, 0) = 0 (Carslaw and Jaeger)."""
    s = np.zeros_like(z)
    for n in range(terms):
        m = (2 * n + 1) * np.pi / 2
        s += 2.0 / m * np.sin(m * z / h) * np.exp(-m * m * d * t / h**2)
    return pb * (1.0 - s)


def _pressurise(dim, seed, update, n_steps, *, scale=1.0):
    x, r, box = disks(8, 32, seed, radius=1e-3) if dim == 2 else spheres(6, seed)
    ax = dim - 1
    fl = Fluid(a0=1e-5, **LUB)
    mesh = build_fluid_mesh(x, r, box, sealed_axis=ax)
    geo = fluid_geometry(mesh, x, box.lengths, r, fl)
    k = permeability(mesh, geo, box.lengths, fl)["permeability"]
    phi = geo.volume.sum() / box.volume
    diff = k * fl.bulk_modulus / (fl.viscosity * phi)  # rigid grains: storage phi / K_f
    top = mesh.face_domains["xyz"[ax] + "+"]
    cy = np.mod(geo.centroid[:, ax], box.lengths[ax])
    h = cy[top].mean()  # the impermeable face is the sealed plane at 0
    fixed = np.zeros(mesh.n_domains, bool)
    fixed[top] = True
    pb = 1e5
    fp = np.where(fixed, pb, 0.0)
    mass = fl.rho(0.0) * geo.volume
    m0 = mass[~fixed].sum()
    t_end = 0.5 * h**2 / diff * scale
    dt = t_end / n_steps
    solver = FluidLinearSolver()
    inflow = 0.0
    for _ in range(n_steps):
        if update == "implicit":
            inflow += implicit_update(mesh, geo, mass, fl, dt, fixed, fp, solver)
        else:
            inflow += explicit_update(mesh, geo, mass, fl, dt, fixed, fp, max_substeps=10**7)[1]
    p = fl.pressure(mass, geo.volume)
    free = ~fixed
    exact = _diffusion(h - cy[free], t_end, h, diff, pb)
    rms = np.sqrt(np.mean((p[free] - exact) ** 2)) / pb
    balance = (inflow - (mass[free].sum() - m0)) / inflow
    return rms, balance, solver, p


@pytest.mark.parametrize("dim", [2, 3])
def test_uniaxial_pressurization_follows_the_1d_diffusion_solution(dim, seed):
    rms, balance, solver, _ = _pressurise(dim, seed(13), "implicit", 200)
    assert rms < 0.10  # the bound; measured 0.02 (2D), see the report
    assert abs(balance) < 1e-10
    assert solver.factorisations == 1  # grains fixed: one LU for all steps


def test_explicit_and_implicit_updates_converge_to_the_same_pressures(seed):
    _, b1, _, p_exp = _pressurise(2, seed(14), "explicit", 20, scale=0.2)
    _, b2, _, p_imp = _pressurise(2, seed(14), "implicit", 2000, scale=0.2)
    assert abs(b1) < 1e-10 and abs(b2) < 1e-10
    # backward Euler's error is O(dt): 2000 steps over 0.1 h^2/D leave well under 1 % of pb
    assert np.max(np.abs(p_exp - p_imp)) < 0.01 * 1e5


def test_explicit_update_sub_steps_below_the_stability_limit_and_refuses_too_many(seed):
    x, r, box = disks(6, 8, seed(15))
    fl = Fluid(a0=2e-5, **LUB)
    mesh = build_fluid_mesh(x, r, box, sealed_axis=1)
    geo = fluid_geometry(mesh, x, box.lengths, r, fl)
    fixed = np.zeros(mesh.n_domains, bool)
    fixed[mesh.face_domains["y+"]] = True
    fp = np.where(fixed, 1e5, 0.0)
    limit = stable_time_step(mesh, geo, fl, fixed)
    mass = fl.rho(0.0) * geo.volume
    n, _ = explicit_update(mesh, geo, mass, fl, 10 * limit, fixed, fp)
    assert n == int(np.ceil(10 / 0.9))
    p = fl.pressure(mass, geo.volume)
    assert np.all(p[~fixed] >= -1e-6) and np.all(p[~fixed] <= 1e5 * (1 + 1e-9))  # no overshoot: stable
    with pytest.raises(ValueError, match="pressure_update='implicit'"):
        explicit_update(mesh, geo, mass, fl, 1e6 * limit, fixed, fp, max_substeps=1000)


def test_mass_transfer_to_a_new_mesh_conserves_the_total_mass(seed):
    x, r, box = disks(6, 8, seed(16))
    fl = Fluid(a0=2e-5)
    old = build_fluid_mesh(x, r, box)
    rng = np.random.default_rng(seed(16))
    moved = x + rng.uniform(-0.2e-3, 0.2e-3, x.shape)  # large enough to flip Delaunay edges
    new = build_fluid_mesh(moved, r, box)
    assert not np.array_equal(np.sort(old.cell_grains, axis=1), np.sort(new.cell_grains, axis=1))
    mass = rng.uniform(1.0, 2.0, old.n_domains)
    v = fluid_geometry(new, moved, box.lengths, r, fl).volume
    out = mass_transfer(old, mass, new, v, len(x))
    assert out.sum() == pytest.approx(mass.sum(), rel=1e-14)
    assert np.all(out > 0)


def test_preconditioned_solve_after_grain_motion_matches_a_fresh_factorisation(seed):
    x, r, box = disks(6, 16, seed(17))
    fl = Fluid(a0=2e-5, bulk_modulus=2.2e9, **LUB)
    mesh = build_fluid_mesh(x, r, box, sealed_axis=1)
    fixed = np.zeros(mesh.n_domains, bool)
    fixed[mesh.face_domains["y+"]] = True
    fp = np.where(fixed, 1e5, 0.0)
    rng = np.random.default_rng(seed(17))
    solver = FluidLinearSolver()
    g0 = fluid_geometry(mesh, x, box.lengths, r, fl)
    pstar = rng.uniform(0, 1e5, mesh.n_domains)
    solver.solve(mesh, g0, fl, 1e-6, fixed, pstar, fp)
    moved = x + rng.uniform(-1e-6, 1e-6, x.shape)  # one DEM step's worth of motion
    g1 = fluid_geometry(mesh, moved, box.lengths, r, fl)
    p_cg = solver.solve(mesh, g1, fl, 1e-6, fixed, pstar, fp)
    assert solver.factorisations == 1 and solver.iterations > 0  # the old LU preconditioned the new matrix
    p_lu = FluidLinearSolver().solve(mesh, g1, fl, 1e-6, fixed, pstar, fp)
    assert np.allclose(p_cg, p_lu, rtol=0, atol=1e-6 * 1e5)


@pytest.mark.parametrize("dim", [2, 3])
def test_factor_solve_matches_an_independent_sparse_solve(dim, seed):
    # the L D L^T solve of the SuperLU factor against scipy's spsolve of the same backward-Euler matrix
    import scipy.sparse as sp
    from scipy.sparse.linalg import spsolve

    x, r, box = disks(6, 16, seed(23)) if dim == 2 else spheres(4, seed(23))
    fl = Fluid(a0=2e-5, bulk_modulus=2.2e9, **LUB)
    mesh = build_fluid_mesh(x, r, box)
    geo = fluid_geometry(mesh, x, box.lengths, r, fl)
    fixed = np.zeros(mesh.n_domains, bool)
    pstar = np.random.default_rng(seed(23)).uniform(0, 1e5, mesh.n_domains)
    dt = 1e-6
    p = FluidLinearSolver().solve(mesh, geo, fl, dt, fixed, pstar, np.zeros(mesh.n_domains))
    a, b = mesh.throat_conns[:, 0], mesh.throat_conns[:, 1]
    c = dt * geo.conductance
    store = geo.volume / fl.bulk_modulus
    lap = sp.coo_matrix((np.concatenate([c, c, -c, -c]), (np.concatenate([a, b, a, b]), np.concatenate([a, b, b, a]))),
                        shape=(mesh.n_domains,) * 2)
    ref = spsolve(sp.csc_matrix(sp.diags(store) + lap), store * pstar)
    assert np.allclose(p, ref, rtol=0, atol=1e-9 * np.abs(ref).max())
