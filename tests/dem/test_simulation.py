"""DEMSimulation against exact answers: collisions, conservation laws, an inclined plane, determinism, resume."""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from poregas.dem import Control, DEMInstability, DEMSimulation, Material, critical_time_step
from poregas.driver import Steps
from poregas.packing import Box, generate_packing

R = 1e-3  # grain radius, m
G = 9.81


def _two_grains(dim: int, v0: float, zeta: float = 0.0, dt_fraction: float = 1 / 200):
    """Two equal grains approaching head-on at +-v0 in a periodic box, 50 time steps apart."""
    mat = Material(friction=0.5, viscous_damping=zeta)
    dt = dt_fraction * critical_time_step(np.full(2, R), mat, dim)
    L = 20 * R
    c = np.full(dim, L / 2)
    x = np.stack([c, c])
    x[0, 0] -= R + 50 * v0 * dt
    x[1, 0] += R + 50 * v0 * dt
    v = np.zeros((2, dim))
    v[0, 0], v[1, 0] = v0, -v0
    sim = DEMSimulation((x, np.full(2, R), Box(np.full(dim, L), True)), mat, dt=dt, velocities=v)
    return sim, mat


def _collide(sim):
    """(contact duration by linear interpolation of the overlap's zero crossings, separation speed)."""
    sim.prepare()
    ov_prev, t_in, t_out = -1.0, None, None
    for _ in range(100_000):
        sim.advance(1)
        s = sim.state
        ov = 2 * R - abs(s.x[1, 0] - s.x[0, 0])
        if t_in is None and ov > 0:
            t_in = s.time - sim.dt * ov / (ov - ov_prev)
        elif t_in is not None and ov <= 0:
            t_out = s.time - sim.dt * ov / (ov - ov_prev)
            return t_out - t_in, s.v[1, 0] - s.v[0, 0]
        ov_prev = ov
    raise AssertionError("the grains never separated")


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("zeta", [0.0, 0.3])
def test_head_on_collision_lasts_pi_sqrt_meff_over_k_and_restitutes_as_the_damped_oscillator(dim, zeta):
    v0 = 0.05
    sim, mat = _two_grains(dim, v0, zeta)
    duration, v_after = _collide(sim)
    m_eff = 0.5 * sim.mass[0]
    k = mat.young * R if dim == 3 else mat.young * 1.0  # equal grains: 3D E r, 2D disks 1 m thick E t
    omega0 = np.sqrt(k / m_eff)
    # linear spring-dashpot without a tension cut-off: the contact lasts half a damped period
    assert duration == pytest.approx(np.pi / (omega0 * np.sqrt(1 - zeta**2)), rel=0.01)
    e = v_after / (2 * v0)
    assert e == pytest.approx(np.exp(-np.pi * zeta / np.sqrt(1 - zeta**2)), rel=0.01)


@pytest.mark.parametrize("dim", [2, 3])
def test_collision_of_unequal_grains_lasts_pi_sqrt_meff_over_the_pair_stiffness(dim):
    # radii R and 2R: 3D kn = 2 E r1 r2 / (r1 + r2) = 4/3 E R (YADE), 2D kn = 2 E t min(r1, r2) / (r1 + r2)
    # = 2/3 E t (PFC2D's A E / L, A = 2 min(r1, r2) t, L = r1 + r2); undamped, so e = 1
    mat = Material(friction=0.5)
    radii = np.array([R, 2 * R])
    dt = critical_time_step(radii, mat, dim) / 200
    v0 = 0.05
    L = 40 * R
    x = np.full((2, dim), L / 2)
    x[0, 0] -= R + 50 * v0 * dt
    x[1, 0] += 2 * R + 50 * v0 * dt
    v = np.zeros((2, dim))
    v[0, 0], v[1, 0] = v0, -v0
    sim = DEMSimulation((x, radii, Box(np.full(dim, L), True)), mat, dt=dt, velocities=v)
    m = sim.mass
    m_eff = m[0] * m[1] / (m[0] + m[1])
    k = 4 / 3 * mat.young * R if dim == 3 else 2 / 3 * mat.young * 1.0
    sim.prepare()
    ov_prev, t_in = -1.0, None
    for _ in range(100_000):
        sim.advance(1)
        ov = 3 * R - abs(sim.state.x[1, 0] - sim.state.x[0, 0])
        if t_in is None and ov > 0:
            t_in = sim.state.time - dt * ov / (ov - ov_prev)
        elif t_in is not None and ov <= 0:
            duration = sim.state.time - dt * ov / (ov - ov_prev) - t_in
            break
        ov_prev = ov
    else:
        raise AssertionError("the grains never separated")
    assert duration == pytest.approx(np.pi * np.sqrt(m_eff / k), rel=0.01)
    assert sim.state.v[0, 0] - sim.state.v[1, 0] == pytest.approx(-2 * v0, rel=0.01)


def _dense(dim: int, n: int, seed: int, squeeze: float = 0.995, **mat):
    pack = generate_packing(n=n, dim=dim, seed=seed)
    x = pack.centers * R * squeeze
    return (x, pack.radii * R, Box(pack.box.lengths * R * squeeze, True)), Material(**mat)


def _energy_drift(dim, n_steps, seed):
    grains, mat = _dense(dim, 200, seed, friction=0.0)
    rng = np.random.default_rng(seed)
    sim = DEMSimulation(grains, mat, dt_safety=0.02, velocities=rng.normal(size=grains[0].shape) * 1e-3,
                        steps_per_record=n_steps // 10)
    sim.prepare()
    first = sim.row()
    e0 = first["kinetic_energy"] + first["elastic_energy"]
    rows = [sim.step(Control()) for _ in range(10)]
    e = np.array([r["kinetic_energy"] + r["elastic_energy"] for r in rows])
    assert rows[-1]["n_contacts"] > 200  # a dense assembly: contacts persist and exchange energy
    assert min(r["elastic_energy"] for r in rows) > 0.05 * e0
    return np.abs(e - e0) / e0


@pytest.mark.parametrize("dim", [2, 3])
def test_energy_is_conserved_without_damping(dim, seed):
    # velocity Verlet: the energy error is a bounded O(dt^2) fluctuation (measured 2e-5 at dt_safety 0.02,
    # 1.5e-4 at 0.05, 2e-3 at 0.2 for 200 spheres); the 1e-4 bound of 10^5 steps applies at any length
    assert _energy_drift(dim, 10_000, seed(5)).max() < 1e-4


@pytest.mark.slow
@pytest.mark.parametrize("dim", [2, 3])
def test_energy_drift_stays_below_1e_4_over_1e5_steps(dim, seed):
    # ~40 s per dimension on one thread
    assert _energy_drift(dim, 100_000, seed(6)).max() < 1e-4


def test_linear_momentum_is_conserved_in_a_periodic_cell(seed):
    grains, mat = _dense(3, 200, seed(7), friction=0.5, rolling_friction=0.1)
    rng = np.random.default_rng(seed(7))
    sim = DEMSimulation(grains, mat, velocities=rng.normal(size=grains[0].shape) * 1e-2,
                        angular_velocities=rng.normal(size=(200, 3)) * 10.0)
    sim.prepare()
    p0 = (sim.mass[:, None] * sim.state.v).sum(axis=0)
    sim.advance(1000)
    p1 = (sim.mass[:, None] * sim.state.v).sum(axis=0)
    scale = (sim.mass[:, None] * np.abs(sim.state.v)).sum()
    assert np.abs(p1 - p0).max() < 1e-13 * scale


@pytest.mark.parametrize("dim", [2, 3])
def test_angular_momentum_of_a_free_cluster_is_conserved(dim, seed):
    # orbital angular momentum is not defined across a periodic face, so the cluster stays inside the cell
    rng = np.random.default_rng(seed(8))
    side = 4
    grid = np.stack(np.meshgrid(*[np.arange(side)] * dim, indexing="ij"), -1).reshape(-1, dim)
    x = (grid * 1.999 * R + 20 * R).astype(float) + rng.normal(size=grid.shape) * 1e-5 * R
    n = len(x)
    mat = Material(friction=0.5, rolling_friction=0.2)
    w = np.zeros((n, 3))
    if dim == 3:
        w[:] = rng.normal(size=(n, 3)) * 20.0
    else:
        w[:, 2] = rng.normal(size=n) * 20.0
    sim = DEMSimulation((x, np.full(n, R), Box(np.full(dim, 60 * R), True)), mat,
                        velocities=rng.normal(size=(n, dim)) * 1e-2, angular_velocities=w)

    def ang(s):
        x3 = np.zeros((n, 3))
        v3 = np.zeros((n, 3))
        x3[:, :dim], v3[:, :dim] = s.x, s.v
        return (sim.mass[:, None] * np.cross(x3, v3)).sum(0) + (sim.inertia[:, None] * s.w).sum(0)

    sim.prepare()
    a0 = ang(sim.state)
    assert sim.row()["n_contacts"] >= dim * side ** (dim - 1) * (side - 1)  # every lattice bond touches
    shear = 0.0
    for _ in range(30):
        sim.advance(10)
        shear = max(shear, np.abs(sim.state.pflt[:, 0:3]).max())
    a1 = ang(sim.state)
    assert shear > 0  # shear forces and their torques acted
    scale = (sim.inertia[:, None] * np.abs(sim.state.w)).sum() + \
        (sim.mass * np.linalg.norm(sim.state.x, axis=1) * np.linalg.norm(sim.state.v, axis=1)).sum()
    assert np.abs(a1 - a0).max() < 1e-12 * scale


def _wall_kn(mat, dim):
    """Grain-wall normal stiffness of the contact law: ``E r`` for a sphere, ``E t`` (t = 1 m) for a disk."""
    return mat.young * R if dim == 3 else mat.young * 1.0


def _incline(dim, theta, mu, fixed_rotation=False, wall_friction=None, velocity=0.0):
    """One grain resting on the lower y wall at its static overlap, gravity tilted by theta along +x."""
    mat = Material(friction=mu, viscous_damping=0.5, wall_friction=wall_friction)
    mass = mat.density * (4 / 3 * np.pi * R**3 if dim == 3 else np.pi * R**2)
    lengths = np.full(dim, 40 * R)
    periodic = np.ones(dim, bool)
    periodic[1] = False
    x = np.full((1, dim), 20 * R)
    x[0, 1] = R - mass * G * np.cos(theta) / _wall_kn(mat, dim)
    g = np.zeros(dim)
    g[0], g[1] = G * np.sin(theta), -G * np.cos(theta)
    v = np.zeros((1, dim))
    v[0, 0] = velocity
    return DEMSimulation((x, np.array([R]), Box(lengths, periodic)), mat, gravity=g, velocities=v,
                         fixed_rotation=fixed_rotation), mat


def _assert_slides_iff_tan_theta_exceeds(dim, factor, mu, grain_mu, wall_mu):
    """The ramped-pull incline of a grain that cannot roll, against the threshold ``tan(theta) = mu``."""
    # the downslope pull m g sin(theta) comes as an external force ramped over ~30 tangential periods
    # (a sudden load would overshoot the undamped shear spring to twice its static force), then held
    theta = np.arctan(factor * mu)
    sim, mat = _incline(dim, theta, grain_mu, fixed_rotation=True, wall_friction=wall_mu)
    sim.gravity[0] = 0.0
    pull = sim.mass[0] * G * np.sin(theta)
    ks = mat.stiffness_ratio * _wall_kn(mat, dim)
    period = 2 * np.pi * np.sqrt(sim.mass[0] / ks)
    ramp = int(30 * period / sim.dt) // 100
    ext = np.zeros((1, dim))
    for k in range(1, 101):
        ext[0, 0] = pull * k / 100
        sim.advance(ramp, external_force=ext)
    x1, v1, t1 = sim.state.x[0, 0], sim.state.v[0, 0], sim.state.time
    sim.advance(5000, external_force=ext)
    dt = sim.state.time - t1
    if factor > 1:
        a = G * (np.sin(theta) - mu * np.cos(theta))
        assert (sim.state.v[0, 0] - v1) / dt == pytest.approx(a, rel=0.01)
    else:  # held by the shear spring: within 5 % of its static stretch, not moving
        assert abs(sim.state.x[0, 0] - 20 * R) <= 1.05 * pull / ks
        assert abs(sim.state.x[0, 0] - x1) <= 0.05 * pull / ks
        assert abs(sim.state.v[0, 0]) < 1e-3 * G * np.sin(theta) * dt


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("factor", [0.9, 1.1])
def test_a_grain_that_cannot_roll_slides_on_an_incline_iff_tan_theta_exceeds_mu(dim, factor):
    _assert_slides_iff_tan_theta_exceeds(dim, factor, 0.3, 0.3, None)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("factor", [0.9, 1.1])
def test_a_grain_slides_on_an_incline_iff_tan_theta_exceeds_the_wall_friction(dim, factor):
    # grain friction 0.9 (which would hold the grain at both angles), wall friction 0.3 decides
    _assert_slides_iff_tan_theta_exceeds(dim, factor, 0.3, 0.9, 0.3)


@pytest.mark.parametrize("dim", [2, 3])
def test_a_grain_sliding_on_a_frictionless_wall_keeps_its_tangential_velocity(dim):
    # gravity normal to the wall, grain friction 0.5, wall friction 0: no tangential force at all
    v0 = 0.1
    sim, _ = _incline(dim, 0.0, 0.5, wall_friction=0.0, velocity=v0)
    sim.advance(20_000)
    assert sim.state.v[0, 0] == v0
    assert np.all(sim.state.w == 0.0)
    # the same grain on a wall of the grain friction slows down (sliding, then rolling at 5/7 or 2/3 of v0)
    sim, _ = _incline(dim, 0.0, 0.5, velocity=v0)
    row = sim.advance(20_000)
    j = 0.4 if dim == 3 else 0.5
    assert row["time"] > 3 * v0 * j / ((1 + j) * 0.5 * G)  # slipping ends at v0 j / ((1 + j) mu g)
    assert sim.state.v[0, 0] == pytest.approx(v0 / (1 + j), rel=1e-3)


@pytest.mark.parametrize("dim", [2, 3])
def test_a_rolling_grain_keeps_v_equal_omega_r(dim):
    # rolls without slip while tan(theta) < (1 + m r^2 / I) mu; then a = g sin(theta) / (1 + I / (m r^2))
    mu = 0.3
    j = 0.4 if dim == 3 else 0.5
    theta = np.arctan(0.5 * (1 + 1 / j) * mu)
    sim, _ = _incline(dim, theta, mu)
    row = sim.advance(20_000)
    v, w = sim.state.v[0, 0], sim.state.w[0, 2]
    assert v == pytest.approx(G * np.sin(theta) / (1 + j) * row["time"], rel=0.01)
    assert -w * R == pytest.approx(v, rel=2e-3)


@pytest.mark.parametrize("dim", [2, 3])
def test_a_free_grain_slides_and_spins_up_beyond_the_rolling_limit(dim):
    mu = 0.3
    j = 0.4 if dim == 3 else 0.5
    theta = np.arctan(1.2 * (1 + 1 / j) * mu)
    sim, _ = _incline(dim, theta, mu)
    row = sim.advance(20_000)
    t = row["time"]
    assert sim.state.v[0, 0] == pytest.approx(G * (np.sin(theta) - mu * np.cos(theta)) * t, rel=0.01)
    assert -sim.state.w[0, 2] * R == pytest.approx(mu * G * np.cos(theta) / j * t, rel=0.01)


def test_a_time_step_above_the_stability_limit_is_refused_naming_both():
    x = np.array([[5 * R, 5 * R], [8 * R, 5 * R]])
    mat = Material()
    crit = critical_time_step(np.full(2, R), mat, 2)
    with pytest.raises(ValueError, match=f"dt = {2 * crit:.6g} s is above the stability limit {crit:.6g} s"):
        DEMSimulation((x, np.full(2, R), Box([20 * R, 20 * R], True)), mat, dt=2 * crit)


def test_overlapping_grains_are_refused_unless_allowed():
    x = np.array([[5 * R, 5 * R], [6.9 * R, 5 * R]])  # 10 % overlap
    box = Box([20 * R, 20 * R], True)
    with pytest.raises(ValueError, match="grains 0 and 1 overlap by 0.1 of the smaller radius"):
        DEMSimulation((x, np.full(2, R), box), Material())
    DEMSimulation((x, np.full(2, R), box), Material(), max_overlap=0.2)


def test_a_blow_up_stops_the_run_naming_the_step():
    sim, _ = _two_grains(3, 300.0, dt_fraction=1.0)
    with pytest.raises(DEMInstability, match=r"blew up at step \d+: a grain passed into another"):
        sim.advance(1000)


def _mixed_box_sim(seed, parallel=None, steps_per_record=50):
    """2D disks, periodic in x, servo walls in y, bonded, friction and rolling resistance."""
    pack = generate_packing(n=150, dim=2, seed=seed)
    L = pack.box.lengths * R
    rmax = pack.radii.max() * R
    box = Box([L[0], L[1] + 2.2 * rmax], periodic=[True, False], origin=[0.0, -1.1 * rmax])
    mat = Material(friction=0.5, rolling_friction=0.05, local_damping=0.2, bond_tensile=0.5, bond_shear=0.5)
    rng = np.random.default_rng(seed)
    return DEMSimulation((pack.centers * R, pack.radii * R, box), mat, bonds=True, gravity=[0.0, -G],
                         velocities=rng.normal(size=(150, 2)) * 1e-2, steps_per_record=steps_per_record,
                         parallel=parallel)


class _Loading:
    """Servo both walls to 2e4 Pa for 3 records, then push the top wall in; raises at ``stop`` once."""

    def __init__(self, stop=None, n_steps=80):
        self.stop = stop
        self.n_steps = n_steps

    def next(self, model, done):
        if done == self.stop:
            self.stop = None
            raise KeyboardInterrupt
        if done >= 8:
            return None
        if done < 3:
            return Control(wall_stress={"y-": 2e4, "y+": 2e4})
        return Control(wall_velocity={"y+": 0.05}, wall_stress={"y-": 2e4}, n_steps=self.n_steps)

    def total(self):
        return 8


def _digest(sim) -> str:
    h = hashlib.sha256()
    for name in ("x", "v", "w", "f", "t", "pflt", "pint", "wfs", "bstate", "bfloat", "wall_pos"):
        h.update(np.ascontiguousarray(getattr(sim.state, name)).tobytes())
    for row in sim.state.rows:
        h.update(repr(sorted(row.items())).encode())
    return h.hexdigest()


def test_checkpoint_resume_gives_the_same_bytes(tmp_path, seed):
    whole = _mixed_box_sim(seed(9)).run(_Loading())
    assert whole.result.table["step"][-1] == 3 * 50 + 5 * 80
    cut = _mixed_box_sim(seed(9))
    with pytest.raises(KeyboardInterrupt):
        cut.run(_Loading(stop=5), checkpoint=tmp_path, checkpoint_every=2)
    again = _mixed_box_sim(seed(9)).run(_Loading(), checkpoint=tmp_path, checkpoint_every=2)
    assert _digest(again) == _digest(whole)
    for k, col in whole.result.table.items():
        np.testing.assert_array_equal(again.result.table[k], col)


def test_the_threaded_and_the_plain_kernels_give_the_same_bytes(seed):
    serial = _mixed_box_sim(seed(12), parallel=False, steps_per_record=20).run(_Loading(n_steps=30))
    threaded = _mixed_box_sim(seed(12), parallel=True, steps_per_record=20).run(_Loading(n_steps=30))
    assert serial.state.bstate[:, 0].sum() < len(serial.state.bij)  # bonds broke on the way
    assert _digest(threaded) == _digest(serial)


@pytest.mark.slow
def test_the_same_bytes_for_one_and_two_threads(seed):
    # slow only because a fresh process imports poregas and loads the threaded kernels: 25 s on the loaded
    # shared machine (8 s of it stepping 150 disks on two threads that wait at each step's barriers)
    # short records: two threads on a loaded 2-core machine wait at every step's barrier
    serial = _mixed_box_sim(seed(10), parallel=False, steps_per_record=20).run(_Loading(n_steps=30))
    script = textwrap.dedent(f"""
        import sys
        sys.path.insert(0, {os.path.dirname(os.path.dirname(os.path.dirname(__file__)))!r})
        from tests.dem.test_simulation import _mixed_box_sim, _Loading, _digest
        import numba
        assert numba.get_num_threads() == 2
        sim = _mixed_box_sim({seed(10)}, parallel=True, steps_per_record=20).run(_Loading(n_steps=30))
        print(_digest(sim))
    """)
    env = {**os.environ, "NUMBA_NUM_THREADS": "2", "NUMBA_THREADING_LAYER": "omp"}
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env, timeout=1200)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip().splitlines()[-1] == _digest(serial)


def test_steps_schedule_runs_fixed_records_and_the_result_says_dt(seed):
    grains, mat = _dense(3, 100, seed(11))
    sim = DEMSimulation(grains, mat, steps_per_record=10).run(Steps(3))
    res = sim.result
    assert res.table["step"].tolist() == [10, 20, 30] and res.table["step"].dtype == np.int64
    s = res.summary()
    assert s["dt"] == pytest.approx(0.2 * critical_time_step(grains[1], mat, 3), rel=1e-15)
    assert s["steps"] == 30 and s["n_grains"] == 100 and s["seconds"] > 0


def test_spatial_order_numbers_grains_cell_by_cell_and_keeps_the_physics(seed):
    from poregas.dem import spatial_order

    grains, mat = _dense(3, 100, seed(13), friction=0.5)
    x, r, box = grains
    perm = spatial_order(x, r, box)
    assert sorted(perm.tolist()) == list(range(100))
    cell = np.floor(x[perm] / (4 * r.mean())).astype(int)
    assert all(tuple(a) <= tuple(b) for a, b in zip(cell[:-1], cell[1:]))
    a = DEMSimulation(grains, mat)
    b = DEMSimulation((x[perm], r[perm], box), mat)
    ra, rb = a.advance(200), b.advance(200)
    # the same assembly, numbered otherwise: the same contacts and energies up to the order of the sums
    assert ra["n_contacts"] == rb["n_contacts"]
    assert rb["elastic_energy"] == pytest.approx(ra["elastic_energy"], rel=1e-9)
    np.testing.assert_allclose(b.state.x, a.state.x[perm], rtol=0, atol=1e-12 * R)
