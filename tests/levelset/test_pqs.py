"""PQS against exact entry curvatures (2/w slit, 2/R tube, 2/g gap) and the driver's contracts.

Resolutions are stated per test; the error is first order in dx where the
contact line slides along a curved grain (the gap), and well below it where the
meniscus stays pinned at the inlet rim until it enters (slit, tube).
"""

import numpy as np
import pytest

from poregas.levelset import CURVE_COLUMNS, Grid, PQSResult, PQSSimulation, run_pqs
from poregas.levelset import pqs as pqs_module


def slit2d(w=0.5, cells=16, length=1.0):
    """Walls y < 0 and y > w; the non-wetting phase enters from x = 0."""
    dx = w / cells
    grid = Grid(shape=(int(round(length / dx)), cells + 4), dx=dx, origin=(0.0, -2 * dx))
    y = grid.coords()[1]
    return np.maximum(-y, y - w), grid


def tube3d(radius=0.5, cells=10, length=0.8):
    """A quarter of a tube of radius R along x (mirror planes y = 0 and z = 0 hold its axis)."""
    dx = radius / cells
    grid = Grid(shape=(int(round(length / dx)), cells + 3, cells + 3), dx=dx)
    _, y, z = grid.coords()
    return np.hypot(y, z) - radius, grid


def gap2d(gap=0.4, radius=1.0, cells=16):
    """Half of the gap between two disks: the disk centred on y = R + g/2 and its mirror image in y = 0."""
    dx = gap / cells
    grid = Grid(shape=(int(round(2.2 * radius / dx)), int(round((radius + gap / 2) / dx))), dx=dx,
                origin=(-1.1 * radius, 0.0))
    x, y = grid.coords()
    return radius - np.hypot(x, y - (radius + gap / 2)), grid


def _entry(psi, grid, exact, start=0.9, **kw):
    res = run_pqs(psi, grid, curvature_start=start * exact, dkappa=0.01 * exact, **kw)
    return res, res.entry_curvature / exact - 1.0


def test_slit_is_entered_at_two_over_its_width():
    psi, grid = slit2d(cells=20)                       # 20 cells across the slit
    res, err = _entry(psi, grid, 4.0)
    assert abs(err) < 0.03
    assert res.curve["converged"][0] and "breakthrough" in res.curve["event"][-1]
    assert not ((res.phi < 0) & (psi > 0)).any()     # the non-wetting phase never enters a grain
    sw = res.curve["sw"]
    assert np.all(np.diff(sw) <= 1e-3)               # drainage only removes water
    assert sw[-1] < 0.1 and "haines" in "".join(res.curve["event"])


@pytest.mark.parametrize("times", [4.0, 10.0])
def test_a_first_step_far_above_entry_drains_the_slit_at_once(times):
    # at kappa dx ~ 0.5-1.25 the front moves 3-5 cells between band rebuilds, past the band's
    # evolved cells: the cell it outran must still evolve, or it stays wet for good and walls off
    # the gas beyond it (before the fix: Sw 0.87 at 4 x and 0.23 at 10 x the entry curvature)
    psi, grid = slit2d(cells=16)
    k = times * 4.0
    res = run_pqs(psi, grid, curvature_start=k, dkappa=1.0, kappa_max=k)
    assert res.n_steps == 1 and res.entry_curvature == k
    assert res.curve["sw"][0] < 0.01                 # no wet sheet left behind the front (0.004, 0.001)


def test_a_disk_pack_started_above_its_pore_entries_invades_them_and_breaks_through_as_from_below():
    # the coupled model's 4 x 5 triangular pack (gap 0.18 R, 2.2 cells at dx = 0.08): started from a
    # plane at kappa = 10 the front raced past the band and walled itself off; it stayed at Sw 0.79 and
    # never broke through up to kappa 23.5, while the ladder from kappa = 2 breaks through at 12.5
    from poregas.levelset.geometries import packing_subbox
    from poregas.packing.known import triangular_disks

    pack = triangular_disks(4, 5, gap=0.18, offset_disk=2, offset=(0.0, 0.1))
    c = pack.centers
    y0, y1 = float(c[:4, 1].min()), float(c[-4:, 1].max())
    dx = (y1 - y0) / round((y1 - y0) / 0.08)
    x0 = pack.box.origin[0]
    geo = packing_subbox(pack, [x0, x0 + dx * round(pack.box.lengths[0] / dx), y0, y1], dx=dx)
    res = run_pqs(geo.psi, geo.grid, curvature_start=10.0, dkappa=0.5, kappa_max=14.0, **geo.pqs_kwargs())
    assert res.entry_curvature == 12.5
    assert res.curve["sw"][0] < 0.74                 # the inlet pockets are gas (0.736; from below 0.737)


def test_tube_is_entered_at_two_over_its_radius():
    psi, grid = tube3d(cells=10)                       # 10 cells per radius
    res, err = _entry(psi, grid, 4.0, start=0.95)
    assert abs(err) < 0.03
    assert not ((res.phi < 0) & (psi > 0)).any()


def test_gap_between_two_disks_is_entered_near_two_over_the_gap():
    psi, grid = gap2d(cells=16)                        # 16 cells across the gap
    res, err = _entry(psi, grid, 5.0, start=0.96)
    # a wetting film about 0.6 dx thick stays on the curved grains: entry is
    # late by ~1.2 dx / g (8 % here; 5 % at 32 and 2 % at 64 cells, the slow test)
    assert 0.0 <= err < 0.1


@pytest.mark.slow  # a convergence study: 64 cells across the gap alone takes minutes
def test_gap_entry_error_shrinks_with_the_cell_size():
    errs = []
    for cells in (16, 32, 64):
        psi, grid = gap2d(cells=cells)
        errs.append(_entry(psi, grid, 5.0, start=0.96)[1])
    assert errs[0] > errs[1] > errs[2] >= 0.0     # measured: +8 %, +5 %, +2 % (dkappa = 1 %)
    assert errs[2] < 0.03                          # within 3 % at 64 cells across the gap


def test_slit_and_tube_stay_within_three_percent_when_refined():
    psi, grid = slit2d(cells=32)
    assert abs(_entry(psi, grid, 4.0, start=0.95)[1]) < 0.03
    psi, grid = tube3d(cells=16)
    assert abs(_entry(psi, grid, 4.0, start=0.95)[1]) < 0.03


def test_compressible_first_step_is_a_steady_state_of_the_prescribed_curvature_model():
    psi, grid = slit2d(cells=12)
    sim = PQSSimulation(psi, grid, dkappa=0.01)
    sim.run(max_steps=2)
    c = sim.result.curve
    assert c["converged"].all()
    assert 0 < c["curvature"][0] < 4.0                 # meniscus still pinned at the inlet
    # Eq. 4 at kappa_I + 0.01 barely moves it: near entry dSw/dkappa ~ 0.5, so this
    # bounds the mismatch between the Eq. 3 pressure and its meniscus to ~0.02 (0.5 %)
    assert abs(c["sw"][1] - c["sw"][0]) < 0.015


def test_trapped_water_stops_moving():
    # channel 0 < y < 0.5 with a side pocket behind a neck of width 0.2 (entry 2/0.2 = 10)
    dx = 0.025
    grid = Grid(shape=(40, 44), dx=dx, origin=(0.0, -0.05))
    x, y = grid.coords()
    channel = np.maximum(-y, y - 0.5)
    neck = np.maximum(np.abs(x - 0.5) - 0.1, np.maximum(0.45 - y, y - 0.75))
    pocket = np.hypot(x - 0.5, y - 0.85) - 0.14
    psi = -np.maximum(np.maximum(-channel, -neck), -pocket)   # grain = complement of the three pores
    res = run_pqs(psi, grid, curvature_start=3.6, dkappa=0.8, kappa_max=14.0)
    c = res.curve
    assert np.isfinite(res.entry_curvature) and res.entry_curvature < 10.0
    after = c["curvature"] > 10.5
    assert after.any()
    pocket_cells = (pocket < 0) & (neck > 0)
    assert (res.phi[pocket_cells] > 0).all()           # past the neck's entry curvature, still water
    assert (c["components_w"][after] >= 2).all()


def test_drainage_then_imbibition_shows_hysteresis():
    psi, grid = gap2d(cells=12)
    res = run_pqs(psi, grid, cycle="both", curvature_start=4.0, dkappa=0.25, kappa_min=1.0)
    c = res.curve
    dr = c["cycle"] == "drainage"
    im = c["cycle"] == "imbibition"
    assert dr.any() and im.any()
    assert (np.diff(c["curvature"][im]) < 0).all()
    jumps = [k for k in np.flatnonzero(im) if "melrose" in c["event"][k]]
    assert jumps, "no imbibition jump"
    assert c["curvature"][jumps[0]] < res.entry_curvature     # water re-enters at lower curvature
    assert c["sw"][im][-1] > c["sw"][dr][-1] + 0.2


def test_open_faces_slit_drains_and_imbibes_at_two_over_its_width():
    # uniform slit: water re-enters as soon as kappa < 2/w (no hysteresis but the step)
    psi, grid = slit2d(cells=12, length=0.75)
    res = run_pqs(psi, grid, outlet=None, open_faces=True, curvature_start=3.6, dkappa=0.1,
                  cycle="both", kappa_min=3.0)
    c = res.curve
    assert abs(res.entry_curvature / 4.0 - 1.0) < 0.06          # 12 cells across
    im = np.flatnonzero(c["cycle"] == "imbibition")
    first = next(k for k in im if "melrose" in c["event"][k])
    assert 3.8 <= c["curvature"][first] <= 4.05
    assert c["sw"][im[-1]] > 0.85


def test_tube_drains_and_imbibes_at_two_over_its_radius_in_3d():
    # the 3-D twin of the slit: once through the tube, the meniscus retreats as soon as kappa < 2/R,
    # and below 2/R the cap on the inlet rim is reversible (no hysteresis in a uniform tube)
    psi, grid = tube3d(cells=8, length=1.0)
    res = run_pqs(psi, grid, outlet=None, open_faces=True, curvature_start=3.7, dkappa=0.1,
                  cycle="both", kappa_min=3.0)
    c = res.curve
    assert abs(res.entry_curvature / 4.0 - 1.0) < 0.06          # 8 cells per radius (measured +2.5 %)
    dr = np.flatnonzero(c["cycle"] == "drainage")
    im = np.flatnonzero(c["cycle"] == "imbibition")
    first = im[0]
    assert "melrose" in c["event"][first] and 3.8 <= c["curvature"][first] <= 4.05
    assert c["sw"][first] - c["sw"][dr[-1]] > 0.3               # the nw column leaves the tube
    for k in im[c["curvature"][im] < 3.95]:   # at 2/R itself the hemisphere is neutral anywhere in the tube
        same = dr[np.isclose(c["curvature"][dr], c["curvature"][k])]
        if same.size:
            # measured up to 0.0105; a cap standing one cell further along would differ by dx / L = 0.06
            assert abs(c["sw"][k] - c["sw"][same[0]]) < 0.02
    # what is left is the spherical cap of curvature kappa_min on the inlet rim
    r = 2.0 / c["curvature"][im[-1]]
    sagitta = r - np.sqrt(r * r - 0.5**2)
    x = grid.coords()[0]
    assert abs(x[res.phi < 0].max() - sagitta) < 2 * grid.dx


def test_resuming_from_a_checkpoint_repeats_the_uninterrupted_curve(tmp_path):
    psi, grid = slit2d(cells=10, length=0.8)
    kw = dict(curvature_start=3.0, dkappa=0.25)
    whole = run_pqs(psi, grid, **kw)
    first = PQSSimulation(psi, grid, checkpoint_dir=tmp_path, **kw).iterate()
    for _ in range(3):
        next(first)                                    # ... and the process is killed here
    resumed = PQSSimulation(psi, grid, checkpoint_dir=tmp_path, **kw).run().result
    for k in CURVE_COLUMNS:
        assert np.array_equal(resumed.curve[k], whole.curve[k]), k
    assert np.array_equal(resumed.phi, whole.phi)
    with pytest.raises(ValueError, match="belongs to another run"):
        PQSSimulation(psi, grid, checkpoint_dir=tmp_path, curvature_start=3.0, dkappa=0.3).run()


def test_result_round_trips_through_a_file(tmp_path):
    psi, grid = slit2d(cells=8, length=0.5)
    res = run_pqs(psi, grid, curvature_start=3.0, dkappa=0.5, snapshot_every=1)
    back = PQSResult.load(res.save(tmp_path / "r.npz"))
    assert back.entry_curvature == res.entry_curvature and back.dx == res.dx
    for k in CURVE_COLUMNS:
        assert list(back.curve[k]) == list(res.curve[k])
    assert sorted(back.snapshots) == list(range(res.n_steps))
    assert res.to_dict()["curve"]["event"][-1].endswith("breakthrough")


@pytest.mark.parametrize("kwargs, word", [
    ({"cycle": "sideways"}, "cycle"),
    ({"inlet": "w-"}, "inlet"),
    ({"outlet": None}, "open_faces"),
    ({"inlet": None}, "nw_seed_mask"),
    ({"dkappa": -1.0}, "dkappa"),
    ({"cycle": "imbibition"}, "curvature_start"),
    ({"inlet": "z-"}, "does not exist"),
    ({"warp": 3}, "unknown option"),
])
def test_bad_arguments_are_named(kwargs, word):
    psi, grid = slit2d(cells=4, length=0.5)
    with pytest.raises((ValueError, TypeError), match=word):
        PQSSimulation(psi, grid, **kwargs)


def test_fracture_imbibition_refills_pores_by_melrose_events_without_losing_water():
    from poregas.levelset.geometries import fracture2d

    geo = fracture2d(dx=0.05)
    ks = geo.params["throat_curvatures"]
    res = run_pqs(geo.psi, geo.grid, cycle="both", curvature_start=0.8 * min(ks), dkappa=0.5,
                  kappa_max=1.3 * max(ks), kappa_min=0.3, **geo.pqs_kwargs())
    cyc = np.asarray(res.curve["cycle"]).astype(str)
    sw = np.asarray(res.curve["sw"], float)
    ev = np.asarray(res.curve["event"]).astype(str)
    imb = cyc == "imbibition"
    # trapped water keeps its volume until the curvature falls to the one it was trapped at:
    # Sw never falls during imbibition (beyond area-estimate noise of 0.2 %)
    assert np.all(np.diff(sw[imb]) > -2e-3)
    # three throats drain by Haines jumps; pores refill by Melrose events at far lower curvature
    assert sum("haines" in e for e in ev[~imb]) == 3
    assert sum("melrose" in e for e in ev[imb]) >= 2
    c_haines = np.asarray(res.curve["curvature"])[~imb][["haines" in e for e in ev[~imb]]]
    c_melrose = np.asarray(res.curve["curvature"])[imb][["melrose" in e for e in ev[imb]]]
    assert c_melrose.max() < c_haines.min()  # hysteresis


def _wedge(cells=8, length=1.0):
    """A channel narrowing along x (walls y < 0 and y > 0.5 - 0.2 x): not symmetric under x -> -x."""
    dx = 0.5 / cells
    grid = Grid(shape=(int(round(length / dx)), cells + 4), dx=dx, origin=(0.0, -2 * dx))
    x, y = grid.coords()
    return np.maximum(-y, y - (0.5 - 0.2 * x)), grid


def test_checkpoint_of_the_mirrored_image_is_refused_naming_checkpoint_dir(tmp_path):
    psi, grid = _wedge()
    mirrored = psi[::-1].copy()
    # the old fingerprint (rounded sum of psi) could not tell them apart
    assert np.round(mirrored.sum(), 6) == np.round(psi.sum(), 6) and not np.array_equal(mirrored, psi)
    kw = dict(curvature_start=3.0, dkappa=0.5, checkpoint_dir=tmp_path)
    next(PQSSimulation(psi, grid, **kw).iterate())
    with pytest.raises(ValueError, match="belongs to another run") as err:
        PQSSimulation(mirrored, grid, **kw).run()
    assert f"use another checkpoint_dir or delete {tmp_path}" in str(err.value)
    assert PQSSimulation(psi, grid, **kw).resumes()


def test_checkpoint_size_does_not_grow_with_the_snapshots_taken(tmp_path):
    import json

    psi, grid = slit2d(cells=8, length=2.0)
    sim = PQSSimulation(psi, grid, curvature_start=3.0, dkappa=0.25, snapshot_every=1, checkpoint_dir=tmp_path)
    rows = sim.iterate()
    ckpt = tmp_path / "checkpoint.npz"
    sizes, headers = [], []
    for _ in range(3):
        next(rows)
        sizes.append(ckpt.stat().st_size)
        with np.load(ckpt) as z:
            assert sorted(z.files) == ["__checkpoint__", "phi", "trap_kappa"]   # no snapshot inside
            headers.append(z["__checkpoint__"].nbytes)
    # everything but the JSON header (rows, snapshot names) stays the same size; a snapshot is 4 bytes a cell
    rest = np.array(sizes) - np.array(headers)
    assert np.ptp(rest) <= 64 < 4 * psi.size
    snaps = sorted(p.name for p in (tmp_path / "snapshots").iterdir())
    assert snaps == ["phi_0000.npz", "phi_0001.npz", "phi_0002.npz"]
    first = (tmp_path / "snapshots" / "phi_0000.npz").stat().st_mtime_ns
    next(rows)
    assert (tmp_path / "snapshots" / "phi_0000.npz").stat().st_mtime_ns == first   # written once
    with np.load(ckpt) as z:
        assert json.loads(str(z["__checkpoint__"]))["snapshots"][-1] == "phi_0003"


def test_a_run_interrupted_at_step_k_resumes_to_the_uninterrupted_curve_and_snapshots(tmp_path, monkeypatch):
    psi, grid = slit2d(cells=10, length=0.8)
    kw = dict(curvature_start=3.0, dkappa=0.25, snapshot_every=1)
    whole = run_pqs(psi, grid, **kw)
    relax = pqs_module.relax
    calls = []

    def interrupted(*a, **k):
        calls.append(1)
        if len(calls) == 3:                     # Ctrl-C during the third step
            raise KeyboardInterrupt
        return relax(*a, **k)

    monkeypatch.setattr(pqs_module, "relax", interrupted)
    with pytest.raises(KeyboardInterrupt):
        PQSSimulation(psi, grid, checkpoint_dir=tmp_path, **kw).run()
    monkeypatch.setattr(pqs_module, "relax", relax)
    sim = PQSSimulation(psi, grid, checkpoint_dir=tmp_path, **kw)
    assert sim.resumes()
    resumed = sim.run().result
    for k in CURVE_COLUMNS:
        assert np.array_equal(resumed.curve[k], whole.curve[k]), k
    assert np.array_equal(resumed.phi, whole.phi)
    assert sorted(resumed.snapshots) == sorted(whole.snapshots)
    for s in whole.snapshots:
        assert np.array_equal(resumed.snapshots[s], whole.snapshots[s]), s


def test_a_grid_too_large_for_the_machine_is_refused_before_allocating():
    from poregas.levelset.geometries import tube3d
    from poregas.levelset.memory import GridTooLarge, machine_memory

    with pytest.raises(GridTooLarge, match=r"needs about .* GiB .* this machine's .* GiB; use a larger dx"):
        tube3d(dx=1e-5)                             # 6.4e16 cells; nothing is allocated
    huge = Grid(shape=(100_000, 100_000, 100_000), dx=1.0)
    with pytest.raises(ValueError, match="use a larger dx"):
        PQSSimulation(np.zeros(1), huge)            # refused before psi is even looked at
    assert machine_memory() > 2**27


def test_a_grid_shorter_than_the_stencil_along_the_flow_is_refused():
    grid = Grid(shape=(6, 8), dx=0.1)
    psi = np.full(grid.shape, -1.0)
    with pytest.raises(ValueError, match="6 cells along x .* at least 8"):
        PQSSimulation(psi, grid, curvature_start=1.0)
    PQSSimulation(np.full((8, 2), -1.0), Grid(shape=(8, 2), dx=0.1), curvature_start=1.0)   # 8 is enough


def test_kappa_max_below_curvature_start_is_refused_naming_both():
    psi, grid = slit2d(cells=8, length=1.0)
    with pytest.raises(ValueError, match=r"kappa_max \(2\) is below curvature_start \(3\)"):
        PQSSimulation(psi, grid, curvature_start=3.0, kappa_max=2.0)


@pytest.mark.parametrize("kw, steps", [
    (dict(curvature_start=3.0, dkappa=0.5, kappa_max=4.5), 4),                          # 3, 3.5, 4, 4.5
    (dict(curvature_start=3.0, dkappa=0.1, kappa_max=3.3), 4),                          # float steps: 3.3 kept
    (dict(curvature_start=3.0, dkappa=0.5, kappa_max=4.0, cycle="both", kappa_min=2.0), 7),
    (dict(curvature_start=3.0, dkappa=0.5, kappa_max=40.0, max_steps=5), 5),
    (dict(curvature_start=3.0, dkappa=0.5), None),                                      # ends at breakthrough
    (dict(dkappa=0.5, kappa_max=4.0), None),                                            # Eq. 3 start
])
def test_ladder_steps_counts_the_curvature_ladder_or_none_when_it_ends_at_an_event(kw, steps):
    psi, grid = slit2d(cells=8, length=1.0)
    cap = kw.pop("max_steps", None)
    assert PQSSimulation(psi, grid, **kw).ladder_steps(cap) == steps


def test_progress_bar_counts_the_ladder(capsys):
    psi, grid = slit2d(cells=8, length=1.0)
    res = PQSSimulation(psi, grid, curvature_start=3.0, dkappa=0.5, kappa_max=4.5, progress=True).run().result
    err = capsys.readouterr().err
    assert res.n_steps == 4 and "4/4" in err and "/400" not in err and "/1000" not in err


def test_result_raises_until_the_run_has_concluded():
    from poregas.driver import NotConcluded

    psi, grid = slit2d(cells=8, length=1.0)
    sim = PQSSimulation(psi, grid, curvature_start=3.0, dkappa=0.5, kappa_max=4.5)
    with pytest.raises(NotConcluded, match="has not concluded; call run"):
        sim.result
    next(sim.iterate())
    with pytest.raises(NotConcluded):
        sim.result
    assert sim.run().result.n_steps == 4


def test_the_step_cap_is_an_argument_of_run_and_a_capped_checkpoint_continues_past_it(tmp_path):
    psi, grid = slit2d(cells=10, length=0.8)
    kw = dict(curvature_start=3.0, dkappa=0.25)
    whole = run_pqs(psi, grid, **kw)
    capped = PQSSimulation(psi, grid, **kw).run(max_steps=2, checkpoint=tmp_path).result
    assert capped.n_steps == 2 and np.array_equal(capped.curve["sw"], whole.curve["sw"][:2])
    # the cap is not part of the run's identity (it was, so this checkpoint used to be refused)
    resumed = PQSSimulation(psi, grid, checkpoint_dir=tmp_path, **kw).run().result
    for k in CURVE_COLUMNS:
        assert np.array_equal(resumed.curve[k], whole.curve[k]), k
    assert np.array_equal(resumed.phi, whole.phi)


def test_replacing_psi_updates_everything_derived_from_it():
    from poregas.levelset.domain import Solid
    from poregas.levelset.state import PQSParams

    psi, grid = slit2d(w=0.5, cells=8, length=1.0)
    wider, _ = slit2d(w=0.5, cells=8, length=1.0)
    wider = wider - 0.5 * grid.dx                          # walls moved back half a cell each
    solid = Solid(psi, grid, PQSParams())
    solid.replace_psi(wider)
    fresh = Solid(wider, grid, PQSParams())
    assert solid.pore_volume == fresh.pore_volume > Solid(psi, grid, PQSParams()).pore_volume
    assert np.array_equal(solid.psi3, fresh.psi3)
    with pytest.raises(ValueError, match=r"psi has shape \(3, 3\) but the grid is"):
        solid.replace_psi(np.zeros((3, 3)))


def test_max_steps_in_the_constructor_still_caps_the_run_but_warns():
    psi, grid = slit2d(cells=8, length=1.0)
    with pytest.warns(DeprecationWarning, match=r"the step cap is an argument of run\(\)"):
        sim = PQSSimulation(psi, grid, curvature_start=3.0, dkappa=0.5, kappa_max=40.0, max_steps=3)
    assert sim.run().result.n_steps == 3 and sim.ladder_steps() == 3
