"""The moving part of the band: the grid-mask dilation, the local band rebuild and the frozen cells."""

import numpy as np
import pytest
from scipy import ndimage

from poregas.levelset import _kernels
from poregas.levelset.grid import as3d
from poregas.levelset.reinit import BandScratch, reinit_with_band
from poregas.levelset.relax import Workspace, local_rebuild
from poregas.levelset.state import PQSParams, PQSState

# freeze is an option, off by default: its tests stay out of the default suite's time (run with -m slow)
pytestmark = pytest.mark.slow


@pytest.mark.parametrize("shape", [(13, 9, 7), (10, 11, 1), (5, 6, 8)])
@pytest.mark.parametrize("reach", [1, 2, 4])
def test_dilate_is_scipys_binary_dilation_by_a_cube(shape, reach):
    rng = np.random.default_rng(reach)
    mask = (rng.random(shape) < 0.03).astype(np.uint8)
    cube = np.ones((3, 3, 3 if shape[2] > 1 else 1), bool)
    expected = ndimage.binary_dilation(mask.astype(bool), structure=cube, iterations=reach)
    _kernels.dilate(mask, reach, np.zeros_like(mask))
    assert np.array_equal(mask.astype(bool), expected)


class _Solid:
    """What :func:`local_rebuild` reads of a solid: the grid's dx and psi."""

    def __init__(self, psi, dx):
        self.psi = psi
        self.grid = type("G", (), {"dx": dx})()


def test_a_local_rebuild_around_the_moved_cells_equals_the_whole_rebuild_there_and_keeps_the_rest():
    # two spheres far apart; one of them grows (its band cells are the only ones that moved)
    n, dx, w = 48, 1.0 / 48, 5.0
    x = (np.arange(n) + 0.5) * dx
    X, Y, Z = np.meshgrid(x, x, x, indexing="ij")
    r1 = np.sqrt((X - 0.25) ** 2 + (Y - 0.5) ** 2 + (Z - 0.5) ** 2)
    r2 = np.sqrt((X - 0.75) ** 2 + (Y - 0.5) ** 2 + (Z - 0.5) ** 2)
    psi = np.full((n, n, n), -1e9)
    phi0 = np.minimum(r1 - 0.12, r2 - 0.12)
    scratch = BandScratch.for_grid(phi0.size)
    phi0, band0 = reinit_with_band(phi0, dx, w * dx, (False,) * 3, False, scratch=scratch)
    _, band0 = reinit_with_band(phi0, dx, w * dx, (False,) * 3, True, out=phi0, scratch=scratch, scan=band0)
    moved = np.minimum(r1 - 0.12 - 0.3 * dx, phi0)  # the first sphere grows by 0.3 cells
    live = band0[(r1.ravel()[band0] < 0.12 + 2.5 * dx)]
    phi_live = phi0.copy()
    phi_live.ravel()[live] = moved.ravel()[live]

    whole = phi_live.copy()  # in place, as the engine rebuilds: every cell outside the band holds +-w dx
    _, band_whole = reinit_with_band(whole, dx, w * dx, (False,) * 3, True, out=whole, scratch=scratch, scan=band0)
    state = PQSState(phi=phi_live.copy(), trap_kappa=np.full(phi0.shape, np.inf))
    ws = Workspace(scratch=scratch, mark=np.zeros(phi0.size, np.uint8), fixed_idx=np.zeros(0, np.int64),
                   band_all=band0)
    band_local = local_rebuild(ws, state, _Solid(psi, dx), PQSParams(band=w), live, True)

    # within the band's reach of the moved cells: the whole rebuild's values; beyond the local region's
    # reach (2.5 + 6 cells): untouched
    near_first = (r1 < 0.12 + (w + 2) * dx).ravel()
    far_first = (r1 > 0.12 + 9 * dx).ravel()
    assert np.array_equal(state.phi.ravel()[near_first], whole.ravel()[near_first])
    assert np.array_equal(state.phi.ravel()[far_first], phi_live.ravel()[far_first])
    assert np.array_equal(np.sort(band_local), np.sort(band_whole))
    assert as3d(state.phi).shape == (n, n, n)
