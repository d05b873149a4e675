"""drain(): argument types at the public boundary, sources of finite networks, the default schedule, Sw bounds."""

from __future__ import annotations

import numpy as np
import pytest

from poregas.drainage import drain
from poregas.drainage.testing import cubic_lattice, lattice_network
from poregas.packing import generate_packing


def test_a_packing_is_refused_with_a_hint_to_extract_its_network():
    pack = generate_packing(n=20, distribution="mono", seed=1)
    with pytest.raises(TypeError, match=r"drain: expected a PoreNetwork \(from extract_network\), got Packing; "
                                        r"call extract_network\(packing\) first"):
        drain(pack)


@pytest.mark.parametrize("kw, match", [
    ({"sources": "5"}, "sources must be a number of pores or a list"),
    ({"sources": 2.5}, "sources must be a number of pores or a list"),
    ({"sources": [0.5, 1.5]}, "sources must be integer pore indices"),
    ({"sources": True}, "sources must be a number"),
    ({"seed": 1.5}, "seed must be an int or a numpy.random.Generator"),
    ({"seed": "1"}, "seed must be an int"),
    ({"dc": "0.1"}, "dc must be a number, got str"),
    ({"dc": None}, "dc must be a number, got NoneType"),
    ({"schedule": "1 2 3"}, "schedule must be an array of curvatures"),
    ({"schedule": 3.0}, "schedule must be an array of curvatures"),
    ({"schedule": ["a", "b"]}, "schedule must hold numbers"),
    ({"rings": "yes"}, "rings must be True or False"),
    ({"rings": 1}, "rings must be True or False"),
    ({"progress": None}, "progress must be True or False"),
    ({"c_irreducible": "12"}, "c_irreducible must be a number"),
])
def test_arguments_of_the_wrong_type_are_refused_by_name(kw, match):
    with pytest.raises(TypeError, match=match):
        drain(cubic_lattice(3, seed=0), **kw)


@pytest.mark.parametrize("kw, match", [
    ({"c_irreducible": 0.0}, "c_irreducible must be finite and > 0"),
    ({"c_irreducible": float("inf")}, "c_irreducible must be finite"),
    ({"seed": -1}, "seed must be >= 0"),
    ({"schedule": [-1.0, 2.0, 4.0]}, "schedule starts at a negative curvature"),
])
def test_arguments_out_of_range_are_refused_by_name(kw, match):
    with pytest.raises(ValueError, match=match):
        drain(cubic_lattice(3, seed=0), **kw)


def test_inlet_face_must_be_a_string():
    with pytest.raises(TypeError, match="inlet must be a face name"):
        drain(cubic_lattice(3, seed=0, periodic=False), inlet=0)


def test_a_finite_network_refuses_a_count_of_sources_instead_of_ignoring_it():
    fin = cubic_lattice(4, seed=0, periodic=False)
    with pytest.raises(ValueError, match="sources=5: a finite network drains from its inlet face"):
        drain(fin, sources=5)
    with pytest.raises(ValueError, match="give sources or inlet, not both"):
        drain(fin, sources=[0], inlet="x-")
    # the default is the inlet face; explicit source pores are used, not ignored
    face = drain(fin, dc=0.5)
    np.testing.assert_array_equal(face.sources, np.flatnonzero(fin.pore_faces["x-"]))
    inner = drain(fin, sources=[21, 22], dc=0.5)
    np.testing.assert_array_equal(inner.sources, [21, 22])


def test_a_step_coarser_than_the_drainage_curve_is_refused_naming_dc_and_the_range():
    net = cubic_lattice(6, seed=1)  # pores drain between C ~ 2 and 10
    with pytest.raises(ValueError, match=r"drain: dc = 100 is coarser than the drainage curve: pores drain between "
                                         r"C = [\d.]+ and [\d.]+, fewer than 4 steps; use dc <= [\d.]+"):
        drain(net, sources=2, dc=100)
    res = drain(net, sources=2, dc=0.2)
    assert res.n_steps >= 5


def test_the_default_schedule_never_goes_below_zero():
    # a finite block with some negative critical curvatures (throats wider than 1.25 R_avg)
    fin = cubic_lattice(5, seed=2, periodic=False, c_range=(-3.0, 6.0))
    for dc in (0.25, 0.0):
        res = drain(fin, dc=dc)
        c = res.curve["curvature"]
        assert c[0] == 0.0 and np.all(c >= 0)
    # pores that drain at C <= 0 drain at the first step
    res = drain(fin, dc=0.25)
    early = np.isfinite(res.invasion_curvature) & (res.invasion_curvature <= 0)
    assert early.any() and np.all(res.drain_step[early] == 0)


def test_schedule_values_are_the_multiples_of_dc_as_printed():
    res = drain(cubic_lattice(6, seed=1, c_range=(1.0, 30.0)), sources=2, dc=0.05)
    c = res.curve["curvature"]
    k = np.rint(c / 0.05)
    assert np.any(k * 0.05 != c)  # k * dc itself carries float noise (6.050000000000001)
    np.testing.assert_array_equal(c, [float(f"{v:.12g}") for v in k * 0.05])
    np.testing.assert_allclose(np.diff(c), 0.05, rtol=1e-9)


def _chain(volumes):
    """A line of pores from the inlet (pore 0) to the outlet (last pore), C_crit rising along it."""
    n = len(volumes)
    conns = [(i, i + 1) for i in range(n - 1)]
    faces = {"x-": np.arange(n) == 0, "x+": np.arange(n) == n - 1}
    return lattice_network(conns, np.zeros((n - 1, 3)), np.linspace(1.0, 3.0, n - 1), n_pores=n, periodic=False,
                           pore_volume=np.asarray(volumes), pore_faces=faces)


def test_saturation_is_exactly_zero_when_no_water_is_left_and_stays_in_zero_one():
    net = _chain([0.1, 0.7, 0.2, 0.3, 0.11, 0.13])
    res = drain(net, dc=0.5, rings=False)
    sw = res.curve["sw"]
    assert sw[-1] == 0.0 and res.curve["sw_connected"][-1] == 0.0
    assert np.all((sw >= 0) & (sw <= 1)) and np.all(np.diff(sw) <= 0)
    assert res.sw_irreducible_pores == 0.0


@pytest.mark.parametrize("sorting, n, packs", [(None, 400, 2), (None, 400, 6), (1.4, 800, 4)])
def test_sw_rises_between_drainage_steps_only_where_a_negative_delaunay_pore_drains(seed, sorting, n, packs):
    from poregas.network import extract_network

    # Plain Delaunay cells of polydisperse packs include some negative pore volumes (the total stays exact), and
    # draining one of those raises Sw by its |volume| / pore volume: that is the only rise allowed. The regular
    # tessellation has no negative pores, so there Sw must never rise at all.
    kw = {"distribution": "mono"} if sorting is None else {"distribution": "lognormal", "sorting": sorting}
    for k in range(packs):
        pack = generate_packing(n=n, seed=seed(40 + k), **kw)
        for tessellation in ("delaunay", "regular") if sorting else ("delaunay",):
            net = extract_network(pack, tessellation=tessellation)
            res = drain(net, sources=5, seed=seed(k), dc=0.02)
            rise = np.diff(res.curve["sw"])
            vp = net.pore_volume
            steps = np.arange(1, res.n_steps)
            negative = np.array([-vp[(res.drain_step == s) & (vp < 0)].sum() for s in steps]) / vp.sum()
            allowed = negative + 1e-12
            bad = rise > allowed
            assert not bad.any(), (f"pack {k} ({tessellation}): Sw rises by {rise[bad].max():.3g} at step "
                                   f"{int(steps[bad][0])}, more than its drained negative pores allow")
            if tessellation == "regular":
                assert np.all(vp > 0) and np.all(rise <= 0)
