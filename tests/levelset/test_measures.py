import numpy as np
import pytest

from poregas.levelset import phase_areas, region_volume, surface_area
from poregas.levelset.measures import connected_to, label_phase


def _cube(n, dx):
    x = (np.arange(n) + 0.5) * dx
    return np.meshgrid(x, x, x, indexing="ij")


def test_sphere_area_and_volume_to_a_percent():
    dx = 0.05
    X, Y, Z = _cube(40, dx)
    sd = np.sqrt((X - 1) ** 2 + (Y - 1) ** 2 + (Z - 1) ** 2) - 0.6      # R = 12 cells
    assert surface_area(sd, dx) == pytest.approx(4 * np.pi * 0.36, rel=0.01)
    assert region_volume(sd, dx) == pytest.approx(4 / 3 * np.pi * 0.216, rel=0.01)


def test_plane_area_is_exact():
    dx = 0.1
    X, Y, Z = _cube(20, dx)
    assert surface_area(X - 0.97, dx) == pytest.approx(4.0, rel=1e-9)


def test_fluid_fluid_and_fluid_solid_areas_of_a_half_wetted_slab():
    # grain: the slab y < 0.5; non-wetting phase: pore space with x < 1.03
    dx = 0.05
    X, Y, Z = _cube(40, dx)
    psi = 0.5 - Y
    phi = np.maximum(X - 1.03, psi)
    ff, fs = phase_areas(phi, psi, dx)
    # the contact indicator spreads the 2-long contact line over about half a cell
    assert ff == pytest.approx(1.5 * 2.0, rel=0.04)       # plane x = 1.03 over y in (0.5, 2), z in (0, 2)
    assert fs == pytest.approx(1.03 * 2.0, rel=0.04)      # grain face y = 0.5 with x < 1.03
    assert ff + fs == pytest.approx(5.06, rel=0.01)       # the whole boundary of the non-wetting region


def test_components_and_their_contact_with_a_source():
    m = np.zeros((6, 6), bool)
    m[0, :2] = True
    m[3:5, 3:5] = True
    m[5, 0] = True
    lab, n = label_phase(m, full_connectivity=False)
    assert n == 3
    src = np.zeros_like(m)
    src[0, :] = True
    hit = connected_to(lab, n, src)
    assert hit[lab[0, 0]] and not hit[lab[3, 3]] and not hit[lab[5, 0]] and not hit[0]


def test_diagonal_cells_join_only_with_full_connectivity():
    m = np.eye(4, dtype=bool)
    assert label_phase(m, full_connectivity=False)[1] == 4
    assert label_phase(m, full_connectivity=True)[1] == 1
