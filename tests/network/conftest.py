"""Seeded test packs for the network tests.

``mono_pack`` and ``poly_pack`` come from ``generate_packing``. ``relaxed_pack``
(small special cases: few grains, lattices of a chosen size) places random centres in a periodic box at a nominal packing
fraction and pushes overlapping pairs apart (soft-sphere relaxation on the torus)
until the largest overlap is below ``tol`` of the mean radius: dense, random,
non-overlapping packs in a fraction of a second, independent of the packing
generator under test elsewhere.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

from poregas.network import extract_network
from poregas.packing import Box, Packing
from poregas.packing.generate import generate_packing
from poregas.packing.known import finney_pack


def relaxed_pack(n: int, *, std: float = 0.0, phi: float = 0.58, seed: int = 0, tol: float = 1e-4, steps: int = 3000) -> Packing:
    rng = np.random.default_rng(seed)
    if std > 0:
        s2 = np.log(1 + std**2)
        radii = rng.lognormal(-0.5 * s2, np.sqrt(s2), n)
    else:
        radii = np.ones(n)
    L = (4.0 / 3.0 * np.pi * np.sum(radii**3) / phi) ** (1.0 / 3.0)
    x = rng.uniform(0, L, (n, 3))
    for _ in range(steps):
        tree = cKDTree(x, boxsize=L)
        pairs = tree.query_pairs(2 * radii.max(), output_type="ndarray")
        d = x[pairs[:, 1]] - x[pairs[:, 0]]
        d -= np.round(d / L) * L
        dist = np.linalg.norm(d, axis=1)
        over = radii[pairs[:, 0]] + radii[pairs[:, 1]] - dist
        hit = over > 0
        if not hit.any() or over.max() < tol * radii.mean():
            break
        p, d, dist, over = pairs[hit], d[hit], dist[hit], over[hit]
        push = (0.5 * 1.05 * over / dist)[:, None] * d
        disp = np.zeros_like(x)
        np.add.at(disp, p[:, 1], push)
        np.add.at(disp, p[:, 0], -push)
        x = np.mod(x + disp, L)
    return Packing(x, radii, Box([L, L, L], periodic=True))


@pytest.fixture(scope="session")
def mono_pack(seed) -> Packing:
    """A dense periodic pack of 400 equal spheres from the project's generator (porosity ~0.355)."""
    return generate_packing(400, distribution="mono", seed=seed(1))


@pytest.fixture(scope="session")
def poly_pack(seed) -> Packing:
    """400 spheres, truncated normal radii with std/mean 0.5 (the paper's wider packs), porosity ~0.32."""
    return generate_packing(400, distribution="normal", std=0.5, seed=seed(2))


@pytest.fixture(scope="session")
def make_pack():
    """The ``relaxed_pack`` factory, for tests that need their own seeds or sizes."""
    return relaxed_pack


@pytest.fixture(scope="session")
def nets(mono_pack, poly_pack):
    return {
        (name, tess): extract_network(pack, tessellation=tess)
        for name, pack in (("mono", mono_pack), ("poly", poly_pack))
        for tess in ("delaunay", "regular")
    }


@pytest.fixture(scope="session")
def finney():
    return finney_pack()


@pytest.fixture(scope="session")
def finney_net(finney):
    return extract_network(finney, sub_box=(-8, 8, -8, 8, -8, 8))
