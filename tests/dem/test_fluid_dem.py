"""Grains and fluid coupled (FluidDEM): compaction pressurises the fluid, remeshing keeps mass, resume is exact."""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

from poregas.dem import Control, DEMSimulation, Material
from poregas.dem.fluid import Fluid
from poregas.dem.fluid_dem import FluidDEM, FluidStep

from ._fluid_samples import disks

K_F = 1e6  # a soft fluid keeps the coupled DEM time step reasonable (water: 2.2e9, see fluid_time_step)


def _model(seed, *, dt=4e-6, velocities=0.0, **kw):
    x, r, box = disks(6, 8, seed, gap=0.02, jitter=0.005)
    rng = np.random.default_rng(seed)
    v = velocities * rng.normal(size=x.shape)
    sim = DEMSimulation((x, r, box), Material(young=1e8, local_damping=0.2), dt=dt, velocities=v)
    fl = Fluid(bulk_modulus=K_F, a0=2e-5, conductance="lubrication")
    return FluidDEM(sim, fl, **kw)


@pytest.mark.parametrize(("update", "throat_update_every"), [("implicit", 1), ("explicit", 1), ("implicit", 0)])
def test_fast_undrained_compaction_pressurises_the_fluid(update, throat_update_every, seed):
    # throat_update_every=0: the throats frozen, the pore volumes (so the -dVp term) still follow the grains
    m = _model(seed(21), steps_per_record=20, pressure_update=update, throat_update_every=throat_update_every)
    ctrl = Control(strain_rate={"x": 2.0, "y": 2.0})
    m.prepare()
    vp0 = m.dem.volume - np.pi * (m.dem.r**2).sum()
    for _ in range(10):
        row = m.step(ctrl)
    vp = m.dem.volume - np.pi * (m.dem.r**2).sum()
    assert row["volumetric_strain"] > 3e-3
    # closed periodic sample, mass kept: the pressure of Eq. 8's -dVp term, K_f ln(Vp0 / Vp) (30 kPa here)
    expected = K_F * np.log(vp0 / vp)
    assert row["mean_pressure"] == pytest.approx(expected, rel=0.01)
    assert abs(row["mass_balance_error"]) < 1e-12
    if throat_update_every == 0:  # one factorisation (at prepare), then a direct solve a step: no CG iteration
        assert m.solver.factorisations == 1 and m.solver.iterations == 0


def test_remeshing_carries_the_mass_and_keeps_the_balance(seed):
    m = _model(seed(22), velocities=0.05, remesh_every=5, steps_per_record=10)
    total0 = None
    for _ in range(6):
        m.step(0)
        if total0 is None:
            total0 = m.state.mass0
    assert m.state.remeshes >= 10
    assert m.state.mass.sum() == pytest.approx(total0, rel=1e-13)
    assert abs(m.mass_balance_error()) < 1e-12


def test_drained_sample_balances_mass_with_the_reservoir(seed):
    m = _model(seed(23), velocities=0.05, remesh_every=7, sealed_axis=1, boundary_pressure={"y+": 2e4},
               steps_per_record=10)
    for _ in range(5):
        row = m.step(0)
    assert row["net_inflow"] > 0  # the reservoir fed the sample
    assert abs(row["mass_balance_error"]) < 1e-8


def test_a_dem_time_step_above_the_fluid_limit_is_refused(seed):
    # a fluid 100 x stiffer than K_F: its limit 0.5 sqrt(m / (K_f A^2 / V)) (8.2e-6 s at K_F) falls 10 x, to
    # 5 x below a DEM step of 4e-6 s that the grains allow (their limit: 8.2e-6 s, disks of kn = E t)
    x, r, box = disks(6, 8, seed(24), gap=0.02, jitter=0.005)
    sim = DEMSimulation((x, r, box), Material(young=1e8, local_damping=0.2), dt=4e-6)
    m = FluidDEM(sim, Fluid(bulk_modulus=100 * K_F, a0=2e-5, conductance="lubrication"))
    with pytest.raises(ValueError, match=r"FluidDEM: the fluid step grain_steps \* dt = 4e-06 s is above the limit"):
        m.step(0)
    # the fluid forces are held over a fluid step: at K_F the DEM step is within the limit, three of them are not
    sim = DEMSimulation((x, r, box), Material(young=1e8, local_damping=0.2), dt=4e-6)
    m = FluidDEM(sim, Fluid(bulk_modulus=K_F, a0=2e-5, conductance="lubrication"), grain_steps=3)
    with pytest.raises(ValueError, match=r"FluidDEM: the fluid step grain_steps \* dt = 1.2e-05 s is above the limit"):
        m.step(0)


def _digest(model) -> str:
    h = hashlib.sha256()
    for name in ("dem_x", "dem_v", "mass", "pressure", "force", "cell_grains"):
        h.update(np.ascontiguousarray(getattr(model.state, name)).tobytes())
    for row in model.state.rows:
        h.update(repr(sorted(row.items())).encode())
    return h.hexdigest()


class _Interrupt:
    def __init__(self, stop):
        self.stop = stop

    def next(self, model, done):
        if done == self.stop:
            raise KeyboardInterrupt
        return None if done >= 6 else Control(strain_rate={"x": 1.0})

    def total(self):
        return 6


def test_checkpoint_resume_gives_the_same_bytes(tmp_path, seed):
    kw = {"velocities": 0.05, "remesh_every": 4, "steps_per_record": 5}
    whole = _model(seed(25), **kw).run(_Interrupt(None))
    with pytest.raises(KeyboardInterrupt):
        _model(seed(25), **kw).run(_Interrupt(3), checkpoint=tmp_path, checkpoint_every=2)
    again = _model(seed(25), **kw).run(_Interrupt(None), checkpoint=tmp_path, checkpoint_every=2)
    assert _digest(again) == _digest(whole)
    assert again.result.summary()["mass_balance_error"] == whole.result.summary()["mass_balance_error"]


def test_bad_options_are_refused_by_name(seed):
    with pytest.raises(ValueError, match="pressure_update must be one of"):
        _model(seed(26), pressure_update="crank")
    with pytest.raises(ValueError, match="boundary_pressure face 'x\\+' is not a sealed face"):
        _model(seed(26), sealed_axis=1, boundary_pressure={"x+": 1.0})
    with pytest.raises(ValueError, match="grain_steps must be an integer >= 1"):
        _model(seed(26), grain_steps=0)


def test_grain_compressibility_shrinks_the_grains_by_eq7(seed):
    ks = 1e7
    m = _model(seed(27), initial_pressure=3e5)
    m.fluid = Fluid(bulk_modulus=K_F, a0=2e-5, conductance="lubrication", grain_bulk_modulus=ks)
    m.prepare()
    st, ds = m.state, m.dem.state
    geo = m._geometry(m._mesh, ds.x, ds.lengths, st.pressure)
    # uniform p around every grain: r = r0 (1 - p / (3 K_s)) and the pore space grows by what the grains lose
    r = m.dem.r * (1 - 3e5 / (3 * ks))
    assert geo.pore_volume.sum() == pytest.approx(m.dem.volume - np.pi * (r**2).sum(), rel=1e-12)


def test_an_inverted_domain_triggers_a_remesh_that_keeps_the_mass(seed):
    from poregas.dem.fluid_mesh import signed_volumes

    x, r, box = disks(6, 8, seed(28), gap=3.0, jitter=0.05)  # gaps of 3 radii: a grain fits through an edge
    sim = DEMSimulation((x, r, box), Material(young=1e8), dt=4e-6)
    m = FluidDEM(sim, Fluid(bulk_modulus=1e5, a0=2e-5, conductance="lubrication"), steps_per_record=1,
                 initial_pressure=1e3)
    m.prepare()
    mesh = m._mesh
    # move a vertex of domain 0 across its opposite edge: domain 0 turns inside out
    g, _j, _k = mesh.cell_grains[0]
    pos = mesh.positions(m.dem.state.x, m.dem.state.lengths)[0]
    mid = 0.5 * (pos[1] + pos[2])
    m.dem.state.x[g] += 1.3 * (mid - pos[0])  # 0.3 heights past the edge: clear of every grain
    m.step(0)
    assert m.state.remeshes == 1  # remesh_every=0: only an inversion remeshes
    pos = m._mesh.positions(m.dem.state.x, m.dem.state.lengths)
    assert np.all(np.sign(signed_volumes(pos)) == m._mesh.orientation)
    assert m.state.mass.sum() == pytest.approx(m.state.mass0, rel=1e-13)
    assert abs(m.mass_balance_error()) < 1e-12


class _Load:
    """A total-stress step on the drained top wall of a walled sample, interrupted at ``stop``."""

    def __init__(self, stop):
        self.stop = stop

    def next(self, model, done):
        if done == self.stop:
            raise KeyboardInterrupt
        return None if done >= 6 else FluidStep(Control(wall_stress={"y+": 2e5}))

    def total(self):
        return 6


def _walled_model(seed, **kw):
    from ._fluid_samples import walled_disks

    x, r, box = walled_disks(6, 8, seed, gap=0.02, jitter=0.005)
    sim = DEMSimulation((x, r, box), Material(young=1e8, local_damping=0.2), dt=4e-6)
    fl = Fluid(bulk_modulus=K_F, viscosity=1e-5, a0=2e-5, conductance="lubrication")
    return FluidDEM(sim, fl, boundary_pressure={"y+": 0.0}, total_stress=True, steps_per_record=10, **kw)


def test_walled_sample_under_a_total_stress_step_keeps_mass_and_resumes_with_the_same_bytes(tmp_path, seed):
    whole = _walled_model(seed(28), remesh_every=7).run(_Load(None))
    rows = whole.state.rows
    # the load pressurises the undrained interior and pushes the impermeable wall through the fluid
    assert rows[-1]["mean_pressure"] > 1e3 and rows[-1]["fluid_wall_stress_y-"] > 1e3
    assert rows[-1]["fluid_wall_stress_y+"] == 0.0  # the drained wall's domains are at 0
    assert rows[-1]["total_wall_stress_y-"] == pytest.approx(
        rows[-1]["wall_stress_y-"] + rows[-1]["fluid_wall_stress_y-"], rel=1e-12)
    assert abs(whole.result.summary()["mass_balance_error"]) < 1e-8 and whole.state.remeshes > 0
    with pytest.raises(KeyboardInterrupt):
        _walled_model(seed(28), remesh_every=7).run(_Load(3), checkpoint=tmp_path, checkpoint_every=2)
    again = _walled_model(seed(28), remesh_every=7).run(_Load(None), checkpoint=tmp_path, checkpoint_every=2)
    assert _digest(again) == _digest(whole)
