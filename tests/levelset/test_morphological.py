"""Morphological drainage against exact answers at voxel resolution: a slit, a 3-D duct, a trapped dead end,
periodic wrapping; and side by side with PoreSpy when it is installed."""

import numpy as np
import pytest
from scipy import ndimage

from poregas.levelset import (
    Grid,
    MorphologicalDrainage,
    image_levelset,
    run_morphological,
)
from poregas.levelset.morphological import ball_radius, label_periodic


def _rungs(start, dk, n):
    """The ladder's rungs as CurvatureLadder climbs them (float sums)."""
    out = [start]
    for _ in range(n - 1):
        out.append(out[-1] + dk)
    return np.array(out)


def test_an_odd_slit_is_entered_at_the_first_rung_past_two_over_its_width_and_leaves_wall_slivers():
    # 11 pore voxels between grain walls: the middle row's depth is 5.5 voxels, so the disk of radius
    # 1/kappa fits from kappa = 2/11; disks on that row leave 5.5 - 1/kappa of water on each wall row
    img = np.ones((30, 15), bool)
    img[:, 2:13] = False
    res = run_morphological(image_levelset(img), Grid(img.shape, 1.0), curvature_start=0.16, dkappa=0.004)
    k = _rungs(0.16, 0.004, res.n_steps)
    np.testing.assert_array_equal(res.curve["curvature"], k)
    entry = k[k >= 2 / 11][0]
    assert res.entry_curvature == entry and entry - 0.004 < 2 / 11
    sw = res.curve["sw"]
    assert np.all(sw[:-1] == 1.0)
    assert sw[-1] == pytest.approx(2 * (5.5 - 1 / entry) / 11, abs=1e-12)
    assert res.curve["event"][-1] == "haines+breakthrough"
    assert np.all(res.curve["iterations"] == 0) and np.all(res.curve["converged"])


def test_a_square_duct_is_entered_by_the_sphere_of_its_axis_depth_and_holds_water_in_its_corners():
    # 3-D: a 7 x 7 voxel duct along x; the axis row is 3.5 voxels deep, so the sphere (kappa = 2/r) enters
    # at kappa = 2/3.5; every slab then holds phi = max(rho - r, psi) (rho the distance to the axis row)
    img = np.ones((16, 11, 11), bool)
    img[:, 2:9, 2:9] = False
    psi = image_levelset(img)
    res = run_morphological(psi, Grid(img.shape, 1.0), curvature_start=0.5, dkappa=0.01)
    k = _rungs(0.5, 0.01, res.n_steps)
    entry = k[k >= 2 / 3.5][0]
    assert res.entry_curvature == entry and np.all(res.curve["sw"][:-1] == 1.0)
    r = ball_radius(entry, 3)
    j, kk = np.meshgrid(np.arange(11) - 5.0, np.arange(11) - 5.0, indexing="ij")
    phi = np.maximum(np.hypot(j, kk) - r, psi[5])
    water = np.clip(0.5 - np.maximum(-phi, psi[5]), 0, 1).sum()
    assert res.curve["sw"][-1] == pytest.approx(water / 49.0, abs=1e-12)
    assert 0.2 < res.curve["sw"][-1] < 1 - np.pi * r * r / 49 + 0.05   # about the corners outside the circle


@pytest.fixture(scope="module")
def dead_end():
    """A channel 11 voxels wide along x with a 9 x 9 pocket behind a neck 3 voxels wide (2-D image)."""
    img = np.ones((40, 30), bool)
    img[:, 2:13] = False          # the channel, y = 2..12
    img[18:21, 13:17] = False     # the neck, x = 18..20, y = 13..16
    img[15:24, 17:26] = False     # the pocket
    pocket = np.zeros_like(img)
    pocket[18:21, 13:17] = True
    pocket[15:24, 17:26] = True
    res = MorphologicalDrainage(image_levelset(img), Grid(img.shape, 1.0), curvature_start=0.16, dkappa=0.04,
                                kappa_max=1.2, snapshot_every=1).run()
    return img, pocket, res


def test_a_dead_end_is_trapped_when_the_channel_fills_and_keeps_its_water_once_balls_fit_its_neck(dead_end):
    img, pocket, model = dead_end
    res = model.result
    k = res.curve["curvature"]
    entry = res.entry_curvature
    assert entry == k[k >= 2 / 11][0]
    psi = image_levelset(img)
    vol = [np.clip(0.5 - np.maximum(-res.snapshots[s].astype(float), psi), 0, 1)[pocket].sum()
           for s in res.curve["step"]]
    at = int(np.flatnonzero(k == entry)[0])
    # before entry all of it is water; from the entry on, its water volume is frozen to the bit
    assert all(v == pocket.sum() for v in vol[:at])
    assert len(set(vol[at:])) == 1 and vol[-1] > 0.95 * pocket.sum()
    # a disk of radius 1 / kappa fits the neck (depth 1.5) from kappa = 2/3: without trapping it would drain
    assert k[-1] > 1 / 1.5
    # trapped together, once the channel's wall rows were drained (one level after entry here: at entry the
    # disk of radius 5 ends exactly on the wall-row centres, which stay water), before the neck opened
    when = np.unique(model.state.trap_kappa[pocket & (model.state.phi >= 0)])
    assert when.size == 1 and entry <= when[0] < 1 / 1.5
    assert np.all(np.diff(res.curve["sw"]) <= 1e-15)


def test_label_periodic_joins_components_across_a_wrapped_axis_as_a_graph_of_wrapped_neighbours_does(seed):
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    rng = np.random.default_rng(seed(3))
    mask = rng.random((12, 9)) < 0.45
    nx, ny = mask.shape
    for full in (False, True):
        lab, n = label_periodic(mask, full_connectivity=full, periodic=(False, True))
        # independent: every pair of mask cells that are neighbours with y wrapped, as a graph
        offsets = [(a, b) for a in (-1, 0, 1) for b in (-1, 0, 1) if (a, b) != (0, 0) and (full or a * b == 0)]
        i, j = np.nonzero(mask)
        rows, cols = [], []
        for a, b in offsets:
            ii, jj = i + a, (j + b) % ny
            ok = (ii >= 0) & (ii < nx)
            ok[ok] &= mask[ii[ok], jj[ok]]
            rows.append(i[ok] * ny + j[ok])
            cols.append(ii[ok] * ny + jj[ok])
        graph = coo_matrix((np.ones(sum(map(len, rows))), (np.concatenate(rows), np.concatenate(cols))),
                           shape=(nx * ny, nx * ny))
        _, comp = connected_components(graph, directed=False)
        want = comp[i * ny + j]
        pairs = set(zip(lab[mask].tolist(), want.tolist()))
        assert len({p for p, _ in pairs}) == n == len({q for _, q in pairs}) == len(pairs)
        assert np.array_equal(lab > 0, mask) and n < ndimage.label(mask, ndimage.generate_binary_structure(2, 2 if full else 1))[1]


def test_a_channel_across_the_periodic_boundary_drains_as_the_same_channel_moved_inside():
    # translation invariance along a wrapped axis: the curve of a channel straddling y = 0 equals that of
    # the channel rolled to the middle of the grid
    img = np.ones((24, 20), bool)
    img[:, 5:14] = False
    img[10:14, 14:18] = False                       # a side pocket, so trapping is exercised
    psi = image_levelset(img)
    grid = Grid(img.shape, 1.0, periodic=(False, True))
    kw = {"curvature_start": 0.2, "dkappa": 0.05, "kappa_max": 1.0}
    inside = run_morphological(psi, grid, **kw)
    rolled = run_morphological(np.roll(psi, 9, axis=1), grid, **kw)
    np.testing.assert_allclose(rolled.curve["sw"], inside.curve["sw"], rtol=0, atol=1e-12)
    assert rolled.entry_curvature == inside.entry_curvature
    walls = run_morphological(np.roll(psi, 9, axis=1), grid, periodic=(False, False), **kw)
    assert walls.curve["sw"][-1] != pytest.approx(inside.curve["sw"][-1], abs=1e-6)   # the wrap matters


def test_bad_arguments_are_refused_in_one_line():
    psi = image_levelset(np.pad(np.zeros((12, 5), bool), ((0, 0), (2, 2)), constant_values=True))
    g = Grid(psi.shape, 1.0)
    for kw, text in (({"inlet": "z-"}, "inlet must be a face of the 2-D grid"),
                     ({"outlet": None}, "outlet=None needs open_faces=True"),
                     ({"dkappa": -1.0}, "dkappa must be > 0"),
                     ({"curvature_start": 2.0, "kappa_max": 1.0}, "kappa_max (1) is below curvature_start (2)")):
        with pytest.raises(ValueError, match=text.replace("(", r"\(").replace(")", r"\)")):
            MorphologicalDrainage(psi, g, **kw)


def test_without_areas_the_curve_is_the_same_to_the_bit(seed):
    # areas=False writes the balls to half a cell past their radius instead of 2.5 cells: Sw, trapping and
    # breakthrough read phi only below half a cell, so the curve is the same bits
    rng = np.random.default_rng(seed(5))
    n = 48
    x = np.arange(n) + 0.5
    X, Y = np.meshgrid(x, x, indexing="ij")
    grain = np.zeros((n, n), bool)
    for cx, cy, r in zip(rng.uniform(0, n, 25), rng.uniform(0, n, 25), rng.uniform(2, 5, 25)):
        grain |= (X - cx) ** 2 + (Y - cy) ** 2 <= r * r
    grain[[0, -1]] = False
    kw = {"curvature_start": 0.08, "dkappa": 0.06, "kappa_max": 1.0}
    full = run_morphological(image_levelset(grain), Grid(grain.shape, 1.0), **kw)
    bare = run_morphological(image_levelset(grain), Grid(grain.shape, 1.0), areas=False, **kw)
    np.testing.assert_array_equal(bare.curve["sw"], full.curve["sw"])
    assert bare.entry_curvature == full.entry_curvature
    assert np.all(bare.curve["components_w"] == -1) and np.all(np.isnan(bare.curve["area_fluid_fluid"]))
    assert np.ptp(full.curve["sw"]) > 0.3 and np.any(np.diff(full.curve["components_w"]) != 0)


def _disks(n, seed, count=60):
    """An n x n image (True = grain) of ``count`` random disks, radii 0.03..0.07 of the side."""
    rng = np.random.default_rng(seed)
    cx, cy, r = rng.uniform(0, 1, count), rng.uniform(0, 1, count), rng.uniform(0.03, 0.07, count)
    x = (np.arange(n) + 0.5) / n
    X, Y = np.meshgrid(x, x, indexing="ij")
    grain = np.zeros((n, n), bool)
    for a, b, c in zip(cx, cy, r):
        grain |= (X - a) ** 2 + (Y - b) ** 2 <= c * c
    return grain


def test_porespy_drainage_with_the_same_definition_gives_the_same_curve_within_three_percent(seed):
    ps = pytest.importorskip("porespy")
    from edt import edt

    # one definition (benchmarks/bench_morphological.py): disks of radius 1/kappa centred at least that far from
    # the grain surface (dt - 1/2 voxel), connected to the inlet, none in the outlet layer; PoreSpy gets it as
    # pc = 1/(dt - 1/2), pc = inf on the outlet layer. What remains differs at the scale of a voxel (its
    # maximal balls, voxel counting), so the gap closes as the image is refined
    ps.settings.tqdm["disable"] = True
    rms = []
    for n in (100, 200):
        grain = _disks(n, seed(7))
        dx = 1.0 / n
        # C = kappa R = 1.5 .. 4.5 with R = 0.05 (the mean disk radius): disks of 2.2 .. 6.7 pixels at n = 100
        ours = run_morphological(image_levelset(grain, dx), Grid(grain.shape, dx), curvature_start=30.0, dkappa=3.0,
                                 kappa_max=90.0, areas=False)
        kappa = ours.curve["curvature"]
        im = ~grain
        inlets, outlets = np.zeros_like(im), np.zeros_like(im)
        inlets[0] = outlets[-1] = True
        pc = 1.0 / np.maximum(edt(im) - 0.5, 1e-300)
        pc[-1] = np.inf
        P = kappa * dx
        out = ps.simulations.drainage(im, pc=pc, inlets=inlets, outlets=outlets, steps=P)
        inner = im.copy()
        inner[0] = inner[-1] = False
        inv = [(out.im_pc <= p * (1 + 1e-12)) & ~out.im_trapped for p in P]
        sw_ps = np.array([1 - v[inner].sum() / inner.sum() for v in inv])
        d = sw_ps - ours.curve["sw"]
        rms.append(np.sqrt(np.mean(d * d)))
        bt_ps = kappa[[bool((v[-2] & im[-2]).any()) for v in inv]][0]
        assert abs(bt_ps - ours.entry_curvature) <= 3.0 + 1e-9       # within one level
        assert np.max(np.abs(d)) < 0.06
    assert rms[1] < 0.03 and rms[1] < rms[0]
