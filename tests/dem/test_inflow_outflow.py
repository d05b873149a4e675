"""Multistep inflow/outflow (Fig. 17): what diffusion and the equation of state fix at an interior pore."""

from __future__ import annotations

import numpy as np
import pytest

from poregas.dem.fluid import Fluid
from poregas.dem.inflow_outflow import (
    InflowOutflowConfig,
    diffusion_profile,
    half_rise_time,
    inflow_outflow_job,
    storage,
)

STAGES = 3


@pytest.fixture(scope="module")
def run(seed):
    """A 2D sample of 100 disks, rigid skeleton of compressible grains, three 1 MPa stages of 3 H^2/D each."""
    cfg = InflowOutflowConfig(dim=2, n=100, seed=seed(31), stages=STAGES, records=100, steps=300, fixed_grains=True)
    res = inflow_outflow_job(cfg)
    n = len(res.table["time"]) // STAGES
    return res, n


def _stage(res, n, k, col):
    return res.table[col][k * n:(k + 1) * n]


def test_interior_pore_pressure_tends_to_each_stage_boundary_pressure(run):
    res, n = run
    dp = res.info["stage_pressure"]
    for k in range(STAGES):
        pb = _stage(res, n, k, "boundary_pressure")
        assert np.all(pb == (k + 1) * dp)
        # 1D diffusion after 3 H^2/D leaves 4/pi exp(-3 pi^2/4) = 8e-4 of the step (measured 4.6e-4, 6.0e-4)
        assert _stage(res, n, k, "pore_pressure")[-1] == pytest.approx(pb[-1], abs=0.005 * dp)
        assert _stage(res, n, k, "deep_pore_pressure")[-1] == pytest.approx(pb[-1], abs=0.005 * dp)


def test_net_inflow_rises_then_decays_to_zero_in_every_stage(run):
    res, n = run
    for k in range(STAGES):
        q = _stage(res, n, k, "net_inflow")
        deep = _stage(res, n, k, "deep_net_inflow")
        peak, deep_peak = int(np.argmax(q)), int(np.argmax(deep))
        # the deep pore's inflow rises over several records after the onset, later than the mid pore's
        assert 0 < deep_peak < n // 4 and peak < deep_peak
        for flow, top in ((q, q[peak]), (deep, deep[deep_peak])):
            assert np.all(flow > -1e-9 * top)  # the pores only fill (the boundary pressure only rises)
            assert abs(flow[-1]) < 0.005 * top  # decayed: measured 4e-4 of the peak at mid-depth


def test_net_inflow_integrates_to_the_pore_mass_change(run):
    res, _ = run
    t = np.concatenate([[0.0], res.table["time"]])
    q = np.concatenate([[0.0], res.table["net_inflow"]])
    dm = res.table["pore_mass"][-1] - res.info["pore_mass_initial"]
    # trapezoid rule over 100 records a stage: measured 0.8 % (the inflow's sharp rise after each onset)
    assert np.trapezoid(q, t) == pytest.approx(dm, rel=0.02)
    assert res.info["mass_balance_error"] < 1e-8


def test_pore_volume_grows_in_stages_by_the_grain_compressibility(run):
    res, n = run
    info = res.info
    fl = Fluid(grain_bulk_modulus=info["config"]["grain_bulk_modulus"])
    v0, s = info["pore_volume_initial"], info["pore_sector_volume"]
    ends = [_stage(res, n, k, "pore_volume")[-1] for k in range(STAGES)]
    for k, v in enumerate(ends):
        p = (k + 1) * info["stage_pressure"]
        predicted = s * (1.0 - (1.0 - p / (3.0 * fl.grain_bulk_modulus)) ** 2)  # Eq. 7 on the disk sectors
        # the pressure left to diffuse (< 0.5 % of a step) is all the difference: measured 0.05 %
        assert v - v0 == pytest.approx(predicted, rel=0.01)


def test_lag_grows_with_depth_as_one_dimensional_diffusion_predicts(run):
    res, n = run
    info = res.info
    dp = info["stage_pressure"]
    t = np.concatenate([[0.0], res.table["time"][:n]])
    h, d = info["length"], info["diffusivity_predicted"]
    rises = []
    for col, depth in (("pore_pressure", info["pore_depth"]), ("deep_pore_pressure", info["deep_pore_depth"])):
        p = np.concatenate([[0.0], res.table[col][:n]])
        predicted = half_rise_time(depth, h, d)  # D from the measured permeability and the storage
        rises.append(predicted)
        # the bound for the network against the continuum: within 10 % of the step
        assert np.interp(predicted, t, p) == pytest.approx(0.5 * dp, abs=0.10 * dp)
    assert rises[1] > rises[0]
    mid = np.concatenate([[0.0], res.table["pore_pressure"][:n]])
    deep = np.concatenate([[0.0], res.table["deep_pore_pressure"][:n]])
    assert np.all(deep[1:n // 4] < mid[1:n // 4])  # the deeper pore lags behind through the rise


def test_half_rise_time_is_where_the_diffusion_solution_reaches_half():
    h, d = 2.0, 3.0
    t = half_rise_time(0.7, h, d)
    assert diffusion_profile(np.array([0.7]), t, h, d, 1.0)[0] == pytest.approx(0.5, abs=1e-10)
    # early times: the semi-infinite solution erfc(z / (2 sqrt(D t))) = 1/2 at z = 0.9539 sqrt(4 D t)
    z = 0.05
    assert half_rise_time(z, h, d) == pytest.approx((z / (2 * 0.476936276)) ** 2 / d, rel=1e-6)


def test_storage_adds_the_grains_compressibility_to_the_fluids():
    fl = Fluid(bulk_modulus=2e9, grain_bulk_modulus=4e10)
    assert storage(0.4, fl, 3) == pytest.approx(0.4 / 2e9 + 0.6 / 4e10, rel=1e-15)
    assert storage(0.4, fl, 2) == pytest.approx(0.4 / 2e9 + 0.6 * 2 / 3 / 4e10, rel=1e-15)


def test_bad_options_are_refused_naming_them():
    with pytest.raises(ValueError, match="--stages"):
        InflowOutflowConfig(stages=0)
    with pytest.raises(ValueError, match="--local-damping"):
        InflowOutflowConfig(local_damping=1.5)
    with pytest.raises(TypeError, match="--fixed-grains"):
        InflowOutflowConfig(fixed_grains="yes")


@pytest.mark.slow
def test_moving_grains_reach_each_stage_pressure_and_stop_flowing(seed):
    """Grains free (water, one fluid update every DEM step: 7,200 coupled steps, about 30 s on one core)."""
    res = inflow_outflow_job(InflowOutflowConfig(dim=2, n=100, seed=seed(32), stages=STAGES, records=30))
    n = len(res.table["time"]) // STAGES
    dp = res.info["stage_pressure"]
    assert res.info["mass_balance_error"] < 1e-8
    for k in range(STAGES):
        pb = (k + 1) * dp
        for col in ("pore_pressure", "deep_pore_pressure"):
            # measured 0.06-0.6 % of a step at the stage ends (the skeleton still relaxing)
            assert _stage(res, n, k, col)[-1] == pytest.approx(pb, abs=0.01 * dp)
        # the grains still move at the stage end (locally damped, their kinetic energy about 1e-3 of its value at
        # the onset): the pore breathes and the stiff water follows, so its inflow then is the part that fills its
        # volume change (measured equal to 0.1 % of the peak; 1-4 % of the peak in all). What must decay is the
        # rest, the inflow that raises its pressure (the diffusion): measured 0.001-0.03 % of the peak (seeds 32, 33;
        # throats updated every 1 or 10 steps), the bound of the fixed-grain run's decayed inflow
        q = _stage(res, n, k, "net_inflow")
        filling = q - _stage(res, n, k, "volume_inflow")
        assert np.max(np.abs(filling)) > 0.1 * np.max(np.abs(q))  # large at the onset: measured 0.44-1.7 of the peak
        assert abs(filling[-1]) < 0.005 * np.max(np.abs(q))


def test_an_unknown_sample_is_refused_naming_it():
    with pytest.raises(ValueError, match="--sample: must be one of periodic, walled"):
        InflowOutflowConfig(sample="box")
    with pytest.raises(ValueError, match="--confining"):
        InflowOutflowConfig(sample="walled", confining=0.0)


@pytest.mark.slow
def test_walled_sample_swells_stage_by_stage_under_a_constant_total_stress(seed):
    """The paper's set-up: each stage lowers the effective stress, so the pore space grows in stages (about 20 s
    on one core: three DEM rests and 9,000 coupled steps)."""
    dp = 2e4
    res = inflow_outflow_job(InflowOutflowConfig(dim=2, n=100, seed=seed(33), stages=STAGES, records=20, steps=3000,
                                                 sample="walled", bulk_modulus=2e7, stage_pressure=dp))
    n = len(res.table["time"]) // STAGES
    info = res.info
    assert info["mass_balance_error"] < 1e-8 and info["constrained_modulus"] > 0
    layer = [_stage(res, n, k, "layer_pore_volume")[-1] for k in range(STAGES)]
    before = info["layer_pore_volume_initial"]  # at the end of the drained rest before the stages
    for k in range(STAGES):
        # measured 0.1-0.3 % of a step left at the stage ends (seeds 33, 34)
        assert _stage(res, n, k, "pore_pressure")[-1] == pytest.approx((k + 1) * dp, abs=0.02 * dp)
        q = _stage(res, n, k, "net_inflow")
        # it decays to the rate at which the skeleton still swells (drained creep of the frictional pack at a
        # falling effective stress): measured 0.1-0.5 % of its peak at seed 34, 7-15 % at seed 33
        assert abs(q[-1]) < 0.25 * np.max(np.abs(q))
    # the layer's pore volume grows stage by stage (measured +0.35, +0.97, +1.82 % at seed 34, +0.69, +1.74,
    # +3.37 % at seed 33), the first stage by about dp / (M n), M the dry loading constrained modulus
    # (measured 1.02 and 1.75 times it): the pack softens as the effective stress falls
    assert before < layer[0] < layer[1] < layer[2]
    first = layer[0] / before - 1.0
    assert 0.5 < first / (dp / (info["constrained_modulus"] * info["porosity"])) < 3.0
