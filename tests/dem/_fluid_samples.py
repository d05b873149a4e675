"""Small periodic grain samples for the fluid tests: jittered lattices (fast, no packing generation)."""

from __future__ import annotations

import numpy as np

from poregas.drainage.testing import periodic_triangular_disks
from poregas.packing.box import Box


def disks(nx: int, ny: int, seed: int, *, gap: float = 0.1, radius: float = 1e-3, jitter: float = 0.03):
    """A periodic triangular lattice of disks (surface gap ``gap r``) with centres jittered by ``jitter r``."""
    pk = periodic_triangular_disks(nx, ny, gap=gap, radius=radius)
    rng = np.random.default_rng(seed)
    x = pk.centers + rng.uniform(-jitter * radius, jitter * radius, pk.centers.shape)
    return x, pk.radii.copy(), pk.box


def spheres(n: int, seed: int, *, spacing: float = 1e-3, radius: float = 0.3e-3, jitter: float = 0.05):
    """A periodic simple-cubic lattice of ``n^3`` spheres with centres jittered by ``jitter * spacing``."""
    rng = np.random.default_rng(seed)
    g = (np.stack(np.meshgrid(*[np.arange(n)] * 3, indexing="ij"), axis=-1).reshape(-1, 3) + 0.5) * spacing
    x = g + rng.uniform(-jitter * spacing, jitter * spacing, g.shape)
    return x, np.full(len(x), radius), Box(np.full(3, n * spacing), periodic=True)


def walled_disks(nx: int, ny: int, seed: int, *, gap: float = 0.1, radius: float = 1e-3, jitter: float = 0.03):
    """The jittered disks of :func:`disks` between walls on y (periodic in x), each wall ``gap r`` from its row."""
    x, r, box = disks(nx, ny, seed, gap=gap, radius=radius, jitter=jitter)
    lo = x[:, 1].min() - (1 + gap) * radius
    hi = x[:, 1].max() + (1 + gap) * radius
    x = x - np.array([0.0, lo])
    return x, r, Box(np.array([box.lengths[0], hi - lo]), periodic=[True, False])
