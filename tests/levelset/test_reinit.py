import numpy as np
import pytest

from poregas.levelset import reinitialize
from poregas.levelset.reinit import BandScratch, reinit_with_band


def _sphere_grid(n=48, dim=3):
    dx = 1.0 / n
    x = (np.arange(n) + 0.5) * dx
    grids = np.meshgrid(*([x] * dim), indexing="ij")
    r = np.sqrt(sum((g - 0.5) ** 2 for g in grids))
    return grids, r - 0.3, dx


def test_a_tilted_plane_is_recovered_exactly():
    x = (np.arange(30) + 0.5) / 30
    X, Y, Z = np.meshgrid(x, x, x, indexing="ij")
    n = np.array([0.3, -0.5, 0.81])
    n /= np.linalg.norm(n)
    sd = n[0] * (X - 0.5) + n[1] * (Y - 0.4) + n[2] * (Z - 0.55)
    out = reinitialize(4.0 * sd, 1 / 30, width=5 / 30)
    inner = np.zeros(sd.shape, bool)
    inner[5:-5, 5:-5, 5:-5] = True        # near the faces the interface ends and its distance differs
    band = (np.abs(sd) < 4 / 30) & inner
    np.testing.assert_allclose(out[band], sd[band], atol=1e-9)


@pytest.mark.parametrize("refine, mean, worst", [(0, 0.02, 0.16), (2, 0.0105, 0.14)])
def test_a_distorted_sphere_becomes_its_distance_to_a_small_fraction_of_a_cell(refine, mean, worst):
    (X, Y, Z), sd, dx = _sphere_grid()
    phi = sd * (1.0 + 0.5 * np.sin(5 * X)) * (1.0 + (Y - 0.3) ** 2)   # same zero set, not a distance
    out = reinitialize(phi, dx, width=6 * dx, refine=refine)
    band = np.abs(sd) < 5 * dx
    err = np.abs(out - sd)[band] / dx
    # measured 0.0174 / 0.147 (refine 0) and 0.0100 / 0.127 (refine 2);
    # scikit-fmm on the same case: 0.064 / 0.32 (order 2)
    assert err.mean() < mean
    assert err.max() < worst
    assert np.array_equal(out < 0, phi < 0)


def test_refining_sweeps_lower_the_band_error():
    (X, Y, Z), sd, dx = _sphere_grid(32)
    phi = sd * (1.0 + 0.5 * np.sin(5 * X))
    band = np.abs(sd) < 5 * dx
    errs = [np.abs(reinitialize(phi, dx, refine=r) - sd)[band].mean() / dx for r in (0, 1, 3)]
    assert errs[0] > errs[1] > errs[2]


def test_cells_beyond_the_band_are_clamped_with_their_sign():
    (X, Y), sd, dx = _sphere_grid(40, dim=2)
    out = reinitialize(sd, dx, width=3 * dx)
    far = np.abs(sd) > 4 * dx
    np.testing.assert_allclose(np.abs(out[far]), 3 * dx)
    assert np.array_equal(np.sign(out[far]), np.sign(sd[far]))


def test_keep_interface_leaves_cells_next_to_the_zero_set_untouched():
    (X, Y), sd, dx = _sphere_grid(40, dim=2)
    phi = 2.0 * sd
    out = reinitialize(phi, dx, keep_interface=True)
    s = phi < 0
    edge = np.zeros_like(s)
    for ax in (0, 1):
        d = s != np.roll(s, 1, axis=ax)
        d[0 if ax == 0 else slice(None), 0 if ax == 1 else slice(None)] = False
        edge |= d | np.roll(d, -1, axis=ax)
    np.testing.assert_array_equal(out[edge], phi[edge])


def test_periodic_axes_wrap_the_interface():
    n = 40
    x = (np.arange(n) + 0.5) / n
    X, Y = np.meshgrid(x, x, indexing="ij")
    dxp = np.minimum(np.abs(X - 0.02), 1 - np.abs(X - 0.02))
    sd = np.hypot(dxp, Y - 0.5) - 0.2               # a circle cut by the x faces
    out = reinitialize(3 * sd, 1 / n, periodic=(True, False), refine=1)
    band = np.abs(sd) < 4 / n
    assert np.abs(out - sd)[band].max() * n < 0.1    # measured 0.082 (0.042 for the uncut circle)


@pytest.mark.parametrize("dim, mean, worst", [(2, 0.02, 0.35), (3, 0.03, 0.8)])
def test_the_engine_band_rebuild_gives_distances_in_place_from_its_previous_band(dim, mean, worst):
    grids, sd, dx = _sphere_grid(48, dim)
    phi = sd * (1.0 + 0.5 * np.sin(5 * grids[0])) * (1.0 + (grids[1] - 0.3) ** 2)
    near = np.abs(sd) < 5 * dx
    out, band = reinit_with_band(phi, dx, 6 * dx, (False, False, False), False)
    assert np.abs(out - sd)[near].max() / dx < worst
    # the PQS rebuild: distort the band again, rebuild in place, scanning only the previous band
    out.ravel()[band] *= 1.3
    again, _ = reinit_with_band(out, dx, 6 * dx, (False, False, False), False, out=out, scan=band)
    err = np.abs(again - sd) / dx
    # measured 0.012 / 0.27 (2-D) and 0.019 / 0.63 cells (3-D) within 5 cells; the worst
    # cells are 3-5 cells out, where PQS only reads stencils: within the 2.5 cells it
    # evolves the worst is 0.029 (2-D) and 0.042 cells (3-D)
    assert err[near].mean() < mean
    assert err[near].max() < worst
    assert err[np.abs(sd) < 2.5 * dx].max() < 0.08
    assert np.array_equal(again < 0, sd < 0)


def test_band_rebuild_outgrowing_its_scratch_retries_with_the_same_result_and_restores_it():
    grids, sd, dx = _sphere_grid(40, 3)
    phi = sd * (1.0 + 0.5 * np.sin(5 * grids[0]))
    roomy = BandScratch.for_grid(phi.size)
    tight = BandScratch.for_grid(phi.size, capacity=64)   # the band: 5,700 + 13,000 cells
    out, band = reinit_with_band(phi, dx, 5 * dx, (False, False, False), True, scratch=roomy)
    out2, band2 = reinit_with_band(phi, dx, 5 * dx, (False, False, False), True, scratch=tight)
    assert tight.rows.shape[1] > 64
    np.testing.assert_array_equal(out2, out)
    np.testing.assert_array_equal(np.sort(band2), np.sort(band))
    for s in (roomy, tight):    # the grid-size scratch is left as it was given
        assert (s.slot == -1).all() and np.isinf(s.best).all()


def test_reports_bad_input():
    with pytest.raises(ValueError, match="NaN"):
        reinitialize(np.array([[np.nan, 1.0]]))
    with pytest.raises(ValueError, match="width"):
        reinitialize(np.ones((3, 3)), width=-1.0)
