"""Kinetic damping of the DEM rest (``poregas.dem.compaction._kinetically_damped``) on an exact oscillator.

A sphere squeezed between two fixed walls is a harmonic oscillator of stiffness
2 kn (``kn = E r`` on a wall) about the middle of the gap. Without damping it
keeps its energy; kinetic damping zeroes its velocity just past each peak of the
kinetic energy, i.e. each time it crosses the middle, so it comes to rest there.
"""

from __future__ import annotations

import numpy as np
import pytest

from poregas.dem import DEMSimulation, Material
from poregas.dem.compaction import _kinetic_energy, _kinetically_damped
from poregas.dem.control import Control
from poregas.packing import Box

_R = 1.0


def _squeezed(offset: float) -> DEMSimulation:
    """One sphere of radius 1 in a gap 1 % narrower than its diameter (x walls), ``offset`` from the middle."""
    gap = 2.0 * _R * 0.99
    box = Box(np.array([gap, 4.0, 4.0]), periodic=np.array([False, True, True]))
    x = np.array([[0.5 * gap + offset, 2.0, 2.0]])
    material = Material(density=1.0, young=1.0, stiffness_ratio=0.25, friction=0.0, local_damping=0.0)
    return DEMSimulation((x, np.array([_R]), box), material, steps_per_record=100)


def _energy(sim: DEMSimulation) -> float:
    """Kinetic plus elastic energy (the DEM's own row)."""
    row = sim.row()
    return row["kinetic_energy"] + row["elastic_energy"]


def test_without_kinetic_damping_the_squeezed_sphere_keeps_oscillating():
    sim = _squeezed(0.005)
    sim.prepare()
    swing = []
    for _ in range(200):  # about 25 periods (omega dt = 0.25)
        sim.advance(10, Control())
        swing.append(abs(sim.state.x[0, 0] - 0.99))
    assert 0.99 * 0.005 < max(swing) < 1.01 * 0.005  # undamped: the amplitude is kept


@pytest.mark.parametrize("check", [1, 3])
def test_kinetic_damping_brings_the_squeezed_sphere_to_rest_in_the_middle_and_only_removes_energy(check):
    sim = _squeezed(0.005)
    sim.prepare()
    energies = [_energy(sim)]
    elastic_at_middle = energies[0] - 0.5 * 2.0 * 1.0 * _R * 0.005**2  # 2 kn x0^2 / 2 is the oscillation's
    for _ in range(40):
        _kinetically_damped(sim, Control(), 50, check=check)
        energies.append(_energy(sim))
    assert np.all(np.diff(energies) <= 1e-6 * energies[0])  # zeroing velocities never adds energy
    assert abs(sim.state.x[0, 0] - 0.99) < 1e-3 * 0.005  # at the middle, 0.1 % of the start offset
    assert _kinetic_energy(sim) < 1e-8 * energies[0]
    assert energies[-1] == pytest.approx(elastic_at_middle, rel=1e-4)
