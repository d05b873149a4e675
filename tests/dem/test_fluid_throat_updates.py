"""FluidDEM(throat_update_every=K): throats, force weights and the implicit factor kept between updates.

The frozen throats under a fast undrained compaction (Eq. 8's -dVp pressure) are tested beside the every-step
update in test_fluid_dem.py."""

from __future__ import annotations

import numpy as np
import pytest

from .test_fluid_dem import _digest, _Interrupt, _model


def test_updates_every_k_steps_and_at_each_remesh(seed):
    m = _model(seed(42), velocities=0.05, steps_per_record=10, throat_update_every=4)
    for _ in range(3):
        m.step(0)
    # updated at prepare, then at coupled steps 4, 8, ..., 28; factorised once, at prepare: the updated matrices
    # are solved by conjugate gradients preconditioned with that factor
    assert m.solver.factorisations == 1 and m.state.throat_step == 28 and m.solver.iterations >= 2 * 29
    r = _model(seed(42), velocities=0.05, steps_per_record=10, throat_update_every=0, remesh_every=6)
    for _ in range(3):
        r.step(0)
    assert r.state.remeshes == 5 and r.state.throat_step == 30  # a fresh solver and factor at each remesh
    assert r.state.mass.sum() == pytest.approx(r.state.mass0, rel=1e-13)


def test_with_fixed_grains_the_option_changes_nothing(seed):
    # nothing moves: the frozen throats are the current ones, and both solve with the one factor
    kw = {"sealed_axis": 1, "boundary_pressure": {"y+": 2e4}, "steps_per_record": 5}
    runs = [_model(seed(43), **kw, throat_update_every=k) for k in (1, 0, 3)]
    for m in runs:
        m.dem.held[:] = True
        for _ in range(3):
            m.step(0)
    digests = {_digest(m) for m in runs}
    assert len(digests) == 1
    assert runs[0].state.rows[-1]["net_inflow"] > 0


def test_frozen_weights_give_no_net_force_under_a_uniform_pressure(seed):
    m = _model(seed(44), velocities=0.05, steps_per_record=10, throat_update_every=0)
    for _ in range(2):
        m.step(0)
    mesh, ds = m._mesh, m.dem.state
    geo = m._geometry(mesh, ds.x, ds.lengths, m.state.pressure)
    p = 1e5
    f = m._forces(mesh, geo, np.full(mesh.n_domains, p))
    # every grain is interior (periodic cell): zero to round-off against the push on one grain, p * 2 r
    assert np.max(np.abs(f)) < 1e-10 * p * 2 * m.dem.r.max()


def test_checkpoint_resume_with_frozen_throats_gives_the_same_bytes(tmp_path, seed):
    kw = {"velocities": 0.05, "remesh_every": 4, "steps_per_record": 5, "throat_update_every": 3}
    whole = _model(seed(45), **kw).run(_Interrupt(None))
    with pytest.raises(KeyboardInterrupt):
        _model(seed(45), **kw).run(_Interrupt(3), checkpoint=tmp_path, checkpoint_every=2)
    again = _model(seed(45), **kw).run(_Interrupt(None), checkpoint=tmp_path, checkpoint_every=2)
    assert _digest(again) == _digest(whole)


def test_a_negative_throat_update_interval_is_refused_by_name(seed):
    with pytest.raises(ValueError, match="throat_update_every must be an integer >= 0"):
        _model(seed(46), throat_update_every=-1)
