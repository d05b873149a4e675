"""Exact 2D liquid bridges between two disks, and the bridge water of a drained 2D network."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from poregas.analysis.rings import BETA_MAX
from poregas.analysis.rings2d import bridge_at_curvature, bridge_geometry, cap_radius
from poregas.drainage import drain
from poregas.drainage.testing import periodic_triangular_disks
from poregas.network import extract_network


def _meniscus_centre(rho, r1, r2, d):
    """Upper meniscus centre for C1 = (0, 0), C2 = (d, 0)."""
    s1, s2 = r1 + rho, r2 + rho
    mx = (d * d + s1 * s1 - s2 * s2) / (2 * d)
    return mx, np.sqrt(s1 * s1 - mx * mx)


def _arc(c, r, t0, t1, n):
    t = np.linspace(t0, t1, n, endpoint=False)
    return np.column_stack([c[0] + r * np.cos(t), c[1] + r * np.sin(t)])


def _polygon_bridge_area(rho, r1, r2, d, n=20000):
    """Shoelace area of the bridge outline traced along its four arcs (disks apart or touching)."""
    mx, my = _meniscus_centre(rho, r1, r2, d)
    m_up, m_dn = np.array([mx, my]), np.array([mx, -my])
    t1 = np.arctan2(my, mx)  # tangent point on disk 1, seen from C1
    t2 = np.arctan2(my, mx - d)  # on disk 2, seen from C2
    # upper meniscus from T1 to T2 (the arc facing the line of centres), down disk 2, lower meniscus, up disk 1
    a_t1, a_t2 = np.arctan2(-my, -mx), np.arctan2(-my, d - mx)
    pts = np.vstack([
        _arc(m_up, rho, a_t1, a_t2 + (2 * np.pi if a_t2 < a_t1 else 0), n),
        _arc((d, 0.0), r2, t2, 2 * np.pi - t2, n),
        _arc(m_dn, rho, -a_t2, -a_t1 + (0 if -a_t1 > -a_t2 else 2 * np.pi), n),
        _arc((0.0, 0.0), r1, -t1, t1, n),
    ])
    x, y = pts[:, 0], pts[:, 1]
    return 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def _grid_bridge_area(rho, r1, r2, d, n=3000):
    """Midpoint-rule area of the points outside the four disks inside the quadrilateral C1 M C2 M'."""
    mx, my = _meniscus_centre(rho, r1, r2, d)
    hx, hy = d / n, 2 * my / n
    x = (np.arange(n) + 0.5) * hx
    y = -my + (np.arange(n) + 0.5) * hy
    X, Y = np.meshgrid(x, y, indexing="ij")
    quad = np.abs(Y) <= np.where(X <= mx, my * X / mx, my * (d - X) / (d - mx))
    water = quad & (X**2 + Y**2 > r1**2) & ((X - d) ** 2 + Y**2 > r2**2)
    water &= ((X - mx) ** 2 + (Y - my) ** 2 > rho**2) & ((X - mx) ** 2 + (Y + my) ** 2 > rho**2)
    return np.count_nonzero(water) * hx * hy


@pytest.mark.parametrize("rho, r1, r2, gap", [
    (0.5, 1.0, 1.0, 0.0), (0.3, 1.0, 0.7, 0.02), (1.0, 1.0, 1.0, 0.05), (0.15, 1.4, 1.0, 0.001),
])
def test_bridge_area_is_that_of_its_traced_outline(rho, r1, r2, gap):
    d = r1 + r2 + gap
    area, length, ok = bridge_geometry(rho, r1, r2, d)
    assert ok
    # each arc of angle t <= 2 pi and radius r <= 1.4 as 20,000 chords misses r^2 t^3 / (12 n^2) <= 1.3e-8
    assert 2 * area == pytest.approx(_polygon_bridge_area(rho, r1, r2, d), abs=5e-8)


@pytest.mark.parametrize("rho, r1, r2, gap", [(0.2, 1.2, 0.8, -0.03), (0.4, 1.0, 1.0, -0.05)])
def test_bridge_area_of_overlapping_disks_matches_a_midpoint_grid(rho, r1, r2, gap):
    d = r1 + r2 + gap
    area, _, ok = bridge_geometry(rho, r1, r2, d)
    # 9e6 cells of size ~1e-3: the boundary cells (perimeter / cell size ~ 1e4 of them) bound the error by ~3e-4
    assert ok and 2 * area == pytest.approx(_grid_bridge_area(rho, r1, r2, d), abs=3e-4)


def test_meniscus_length_is_the_arc_between_the_tangent_points():
    rho, r1, r2, d = 0.4, 1.0, 1.3, 2.31
    _, length, _ = bridge_geometry(rho, r1, r2, d)
    mx, my = _meniscus_centre(rho, r1, r2, d)
    angle = np.arccos(np.dot([-mx, -my], [d - mx, -my]) / ((r1 + rho) * (r2 + rho)))
    assert length == pytest.approx(angle * rho, rel=1e-12)


def test_bridge_across_a_gap_snaps_where_the_meniscus_reaches_the_line_of_centres():
    # equal disks r, gap g: h >= rho  <=>  rho >= g/2 + g^2/(8 r)
    r, g = 1.0, 0.04
    rho_snap = g / 2 + g**2 / (8 * r)
    d = 2 * r + g
    assert bridge_geometry(rho_snap * (1 + 1e-9), r, r, d)[2]
    assert not bridge_geometry(rho_snap * (1 - 1e-9), r, r, d)[2]
    assert bridge_geometry(rho_snap * 0.9, r, r, d)[0] == 0.0
    # touching disks hold a bridge at any curvature
    assert bridge_geometry(1e-6, r, r, 2 * r)[2]


def test_cap_radius_puts_the_larger_filling_angle_at_beta_max():
    for r1, r2, gap in ((1.0, 1.0, 0.0), (1.0, 0.7, 0.01), (1.4, 1.0, 0.003)):
        d = r1 + r2 + gap
        rho = cap_radius(r1, r2, d)
        s1, s2 = r1 + rho, r2 + rho
        a1 = np.arccos((d * d + s1 * s1 - s2 * s2) / (2 * d * s1))
        a2 = np.arccos((d * d + s2 * s2 - s1 * s1) / (2 * d * s2))
        assert max(a1, a2) == pytest.approx(BETA_MAX, rel=1e-12)
    # equal touching disks: (r + rho) cos(beta) = r  ->  rho = r (1 / cos(30 deg) - 1)
    assert cap_radius(1.0, 1.0, 2.0) == pytest.approx(2 / np.sqrt(3) - 1, rel=1e-14)


def test_bridge_shrinks_as_the_curvature_rises_and_is_held_below_the_cap():
    kappa = np.geomspace(0.5, 2000, 400)
    area, length = bridge_at_curvature(kappa, np.full(400, 1.0), np.full(400, 0.8), np.full(400, 0.002))
    assert np.all(np.diff(area) <= 0) and np.all(np.diff(length) <= 0)
    cap = 1 / cap_radius(1.0, 0.8, 1.802)
    held = kappa <= cap
    assert held.any() and np.all(area[held] == area[0])
    assert area[-1] == 0.0  # snapped: 1/kappa = 0.0005 < g/2 + g^2/(8 r) ~ 0.001


def test_network_bridge_water_is_the_sum_of_half_bridges_in_drained_pores():
    g = 0.004
    net = extract_network(periodic_triangular_disks(8, 6, gap=g), contact_gap=0.01)
    c = np.random.default_rng(3).uniform(2.0, 6.0, net.n_throats)
    net = dataclasses.replace(net, throat_c_crit=c, throat_r_inscribed=1.0 / c, throat_area=2.0 / c)
    assert net.n_contacts == net.n_throats
    res = drain(net, dc=0.05)
    sched, step = res.curve["curvature"], res.drain_step
    half, half_len = (v / 2 for v in bridge_at_curvature(sched[:, None], 1.0, 1.0, g))
    for s in (0, len(sched) // 2, len(sched) - 1):
        n_drained = sum(int(np.count_nonzero(np.maximum(step[net.contact_ring(k)[0]], 0) <= s))
                        for k in range(net.n_contacts))
        expected = n_drained * half[s, 0] / net.pore_volume.sum()
        assert res.curve["sw_rings"][s] == pytest.approx(expected, rel=1e-12)
        assert res.curve["interface_area_rings"][s] == pytest.approx(n_drained * half_len[s, 0], rel=1e-12)
