"""The triaxial (3D) / biaxial (2D) test: Mohr–Coulomb angles, friction, dilation, the confining stress held.

Small samples (100-200 spheres, 60 disks) to a few percent of axial strain at
inertial number 2.5e-3 keep each run to a few seconds; the statistical claims
are over seeds from the ``seed`` fixture with bounds from the literature (stated
at each test). A realistic size runs in the ``slow`` test.
"""

from __future__ import annotations

import functools
import pickle

import numpy as np
import pytest

from poregas.dem.job import TriaxialConfig, triaxial_job
from poregas.dem.triaxial import (
    CURVE_COLUMNS,
    RESIDUAL_FRACTION,
    TriaxialSchedule,
    friction_angle_deg,
    peak_and_residual,
    wall_sample,
)
from poregas.packing import generate_packing

_FAST = {"n": 100, "axial_strain": 0.04, "inertial_number": 2.5e-3}


def _run(**kw):
    return triaxial_job(TriaxialConfig(**(_FAST | kw)))


@pytest.fixture(scope="module")
def periodic_runs(seed):
    """Dense (jammed) periodic samples of 200 spheres at mu = 0 and 0.5, two seeds each (about 1.5 s a run).

    200, not 100: in a cell under four diameters long a frictionless sample can lock (one 100-sphere seed of
    eight reached 31 deg), a finite-size artefact that 200 spheres did not show over eight seeds.
    """
    return {(mu, k): _run(cell="periodic", friction=mu, seed=seed(k), n=200) for mu in (0.0, 0.5) for k in (1, 2)}


@pytest.fixture(scope="module")
def wall_run(seed):
    return _run(cell="walls", friction=0.5, seed=seed(3))


def test_friction_angle_is_the_mohr_coulomb_angle_of_the_principal_stresses():
    # sin(phi) = (s1 - s3) / (s1 + s3): s1 = 3 s3 is 30 deg, s1 = s3 is 0, (1 + sin 45) / (1 - sin 45) is 45 deg
    s = np.sin(np.radians(45.0))
    got = friction_angle_deg([3.0, 2.0, (1 + s) / (1 - s)], [1.0, 2.0, 1.0])
    np.testing.assert_allclose(got, [30.0, 0.0, 45.0], atol=1e-12)


def test_residual_angle_is_the_mean_over_the_last_fifth_and_the_peak_that_of_the_largest_deviator():
    ea = np.linspace(0.0, 0.11, 12)  # the last fifth: ea >= 0.8 x 0.11 = 0.088, the last three records
    q = np.array([0, 5, 9, 12, 10, 8, 7, 7, 6, 6, 6, 6], float)
    phi = np.arange(12, dtype=float)
    curve = {"axial_strain": ea, "deviator_stress": q, "friction_angle_deg": phi, "volumetric_strain": -ea,
             "confining_stress": np.full(12, 2.0)}
    got = peak_and_residual(curve)
    assert got["peak_deviator_stress"] == 12 and got["peak_friction_angle_deg"] == 3
    assert got["axial_strain_at_peak"] == pytest.approx(0.03)
    assert RESIDUAL_FRACTION == 0.2
    assert got["residual_friction_angle_deg"] == pytest.approx(np.mean([9, 10, 11]))
    assert got["max_confining_error"] == 0.0


def test_wall_sample_encloses_every_grain_without_overlapping_a_wall(seed):
    pack = generate_packing(80, seed=seed(4))
    walled = wall_sample(pack)
    assert not walled.box.periodic.any()
    lo, hi = walled.box.origin, walled.box.upper
    gap = np.minimum(walled.centers - lo, hi - walled.centers) - walled.radii[:, None]
    assert gap.min() == pytest.approx(0.0, abs=1e-12)  # the walls touch the outermost grains, no overlap


def test_frictionless_assembly_has_a_small_peak_friction_angle(periodic_runs):
    # frictionless spheres: macroscopic friction angle ~5-10 deg (Peyneau & Roux 2008, Phys. Rev. E 78, 011307:
    # q/p ~ 0.1; Thornton 2000 Geotechnique 50, 43: ~6 deg at mu -> 0). Measured here, 200 spheres to 4 % strain,
    # seeds 1-8: 6.2-12.1 deg (mean 9.0); 500 spheres to 10 %: 9.9 deg. One realisation below 15, two average below 12
    phis = [periodic_runs[(0.0, k)].summary()["peak_friction_angle_deg"] for k in (1, 2)]
    assert all(1.0 < phi < 15.0 for phi in phis) and np.mean(phis) < 12.0


def test_peak_friction_angle_rises_with_grain_friction(periodic_runs):
    # dense spheres at mu = 0.5: peak 25-35 deg (Thornton 2000: ~32 deg at mu 0.5; Suiker & Fleck 2004), against
    # 5-10 at mu = 0: each seed rises, and the mean by more than 10 deg
    rise = [periodic_runs[(0.5, k)].summary()["peak_friction_angle_deg"]
            - periodic_runs[(0.0, k)].summary()["peak_friction_angle_deg"] for k in (1, 2)]
    assert min(rise) > 5.0 and np.mean(rise) > 10.0


def test_dense_frictional_pack_dilates(periodic_runs):
    # a jammed (dense) pack sheared with mu = 0.5 contracts a little, then expands past its start (Reynolds
    # dilatancy): volumetric strain (compression positive) ends below zero and below its maximum by > 0.5 %
    for k in (1, 2):
        ev = periodic_runs[(0.5, k)].curve["volumetric_strain"]
        assert ev[-1] < 0.0 and ev[-1] < ev.max() - 0.005


def test_servo_walls_hold_the_confining_stress_through_loading(wall_run):
    c = wall_run.curve
    s3 = wall_run.summary()["confining"]
    # YADE's servo (gain 0.75, memory 0.8) keeps s3 within 0.6 % of its target at every record of the loading:
    # 0.22-0.34 % measured over seeds 3-6 here; the plain PFC rule (gain 0.5) drifted 1.7-1.9 % at 1,000 spheres
    assert np.max(np.abs(c["confining_stress"] / s3 - 1.0)) < 0.006
    assert c["axial_strain"][-1] >= _FAST["axial_strain"] and c["axial_strain"][0] == 0.0
    assert c["deviator_stress"].max() > 0.3 * s3  # the sample carries a deviator


def test_periodic_cell_holds_the_confining_stress_through_loading(periodic_runs):
    for key, res in periodic_runs.items():
        s3 = res.summary()["confining"]
        assert np.max(np.abs(res.curve["confining_stress"] / s3 - 1.0)) < 0.03, key


def test_wall_sample_consolidated_without_friction_is_denser(wall_run, seed):
    # the default for walls: consolidation at mu = 0, then the test at mu = 0.5. Consolidated at mu = 0.5 the
    # sample keeps the loose layers of its cut: porosity 0.527-0.542 against 0.449-0.469 (seeds 3-6, 100 spheres)
    frictional = _run(cell="walls", friction=0.5, seed=seed(3), consolidation_friction=0.5)
    dense, loose = wall_run.summary(), frictional.summary()
    assert dense["consolidation_friction"] == 0.0 and loose["consolidation_friction"] == 0.5
    assert dense["porosity_start"] < loose["porosity_start"] - 0.04
    # and the dense sample is the stronger one (peak 41-47 deg against 16-28 deg)
    assert dense["peak_friction_angle_deg"] > loose["peak_friction_angle_deg"] + 5.0


def test_curve_and_summary_follow_the_command_contract(wall_run):
    assert list(wall_run.curve)[: len(CURVE_COLUMNS)] == list(CURVE_COLUMNS)
    s = wall_run.summary()
    for key in ("peak_friction_angle_deg", "residual_friction_angle_deg", "peak_deviator_stress", "n_grains",
                "steps", "seconds", "dt", "confining", "friction", "inertial_number"):
        assert key in s
    assert s["n_grains"] == _FAST["n"] and s["inertial_number"] == pytest.approx(_FAST["inertial_number"])
    assert s["peak_deviator_stress"] == pytest.approx(wall_run.curve["deviator_stress"].max())
    assert 0 < s["seconds"] and s["steps"] > s["consolidation_steps"] > 0
    assert s["wall_friction"] == s["friction"] == 0.5  # platens take the grain friction unless told


def test_job_config_and_result_pickle_for_worker_processes(wall_run):
    config = TriaxialConfig(**_FAST)
    assert pickle.loads(pickle.dumps(functools.partial(triaxial_job, config))).args == (config,)
    back = pickle.loads(pickle.dumps(wall_run))
    assert back.summary() == wall_run.summary()
    assert all(np.array_equal(back.curve[k], wall_run.curve[k]) for k in wall_run.curve)


def test_biaxial_test_of_disks_runs_and_mobilises_friction(seed):
    res = _run(dim=2, n=60, friction=0.5, seed=seed(5), cell="periodic")
    s = res.summary()
    # 2D frictional disks: peak ~20-30 deg at mu = 0.5 (Cundall & Strack 1979 biaxial tests); above 10 here
    assert s["dim"] == 2 and 10.0 < s["peak_friction_angle_deg"] < 45.0


def test_schedule_loads_only_after_consolidation_converged():
    sched = TriaxialSchedule(1e5, 2, 1.0, 0.1, periodic=False, dim=3, steps_per_record=10)
    row = {f"wall_stress_{f}": 1e5 for f in ("x-", "x+", "y-", "y+", "z-", "z+")} | {"unbalanced_force": 0.005}
    assert sched.consolidated(row)
    assert not sched.consolidated(row | {"wall_stress_z+": 1.02e5})
    assert not sched.consolidated(row | {"unbalanced_force": 0.02})


@pytest.mark.slow
def test_realistic_sample_peak_and_residual_angles(seed):
    # 1,000 spheres at I = 1e-3 to 10 % axial strain (about a minute on one thread: 500 spheres took 25 s of
    # stepping, benchmarks/dem_triaxial_table.py, with peak 31.1 deg and residual 26.6 deg at mu = 0.5)
    res = triaxial_job(TriaxialConfig(n=1000, friction=0.5, seed=seed(1), cell="periodic"))
    s = res.summary()
    assert 20.0 < s["peak_friction_angle_deg"] < 40.0
    assert 15.0 < s["residual_friction_angle_deg"] <= s["peak_friction_angle_deg"]
