"""Resolution of the PQS entry curvature across a curved gap (issue 17.4): 16 cells across, against 2/g.

The contact line slides along the curved grains towards the gap, and near entry
it creeps: a step is steady only once the volume test's window of iterations
spans enough pseudo-time to see that creep. The window is fixed in iterations
while the time step shrinks as dx^2, so at 16 cells across the gap the default
(60 iterations) stops steps while the meniscus still creeps and the entry found
depends on the ladder's start (2.5 to 7.5 % late, starts 0.90-0.96 of 2/g);
with 600 iterations it does not (``benchmarks/bench_contact_line.py``).
"""

import pytest

from poregas.levelset import run_pqs
from poregas.levelset.geometries import gap2d

CELLS = 16  # across the gap
STEP = 0.005  # ladder step, a fraction of the exact entry


def _entry_bracket(start: float, **options) -> tuple[float, float]:
    """The entry of gap2d (g = 0.5, 16 cells across) as the bracket (not entered, entered] relative to 2/g."""
    geo = gap2d(0.5, dx=0.5 / CELLS)
    k = geo.exact_entry_curvature
    res = run_pqs(geo.psi, geo.grid, curvature_start=start * k, dkappa=STEP * k, **geo.pqs_kwargs(), **options)
    assert res.n_steps > 1, "the first rung already entered: the bracket is open below"
    entered = res.entry_curvature / k - 1.0
    return entered - STEP, entered


def test_sixteen_cells_across_a_gap_enter_within_three_percent_of_two_over_g_once_the_window_sees_the_creep():
    # measured (+2.5 %, +3.0 %] from every start 0.90-0.96 (window 600); the default window: +2.5 to +7.5 %
    below, entered = _entry_bracket(0.96, window=600, max_iter=100000)  # about 2 s CPU
    assert 0.0 <= below and entered <= 0.03 + 1e-9


@pytest.mark.slow  # three more ladders from further below (2.5-4 s CPU each)
@pytest.mark.parametrize("start", [0.90, 0.92, 0.94])
def test_the_sixteen_cell_entry_does_not_depend_on_where_the_ladder_starts(start):
    assert _entry_bracket(start, window=600, max_iter=100000) == pytest.approx(
        _entry_bracket(0.96, window=600, max_iter=100000)
    )
