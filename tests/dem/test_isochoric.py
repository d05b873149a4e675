"""Isochoric pressurization (Fig. 15-16): wall stress against pore pressure, bonded and unbonded grains."""

from __future__ import annotations

import json

import numpy as np
import pytest

from poregas.cli.main import main
from poregas.dem.isochoric import IsochoricConfig, isochoric_job


@pytest.fixture(scope="module")
def isochoric(request):
    seed = request.getfixturevalue("seed")
    config = IsochoricConfig(dim=2, n=100, seed=seed(41), max_pressure=1.2e6, stages=6, records_per_stage=2)
    return isochoric_job(config)


def test_bonded_wall_stress_follows_the_pore_pressure_with_the_grain_compressibility_slope(isochoric):
    s = isochoric.summary()
    # the slope is 1 - B / (3 K_s), B the dry sample's measured response to an isotropic dilation
    # (module docstring): 0.86-0.87 here; measured within 0.003 of it at 64-150 grains
    assert 0.8 <= s["slope_tension"] <= 1.1
    assert s["slope_tension"] == pytest.approx(s["slope_predicted"], abs=0.03)
    assert s["slope_no_tension"] == pytest.approx(s["slope_tension"], abs=0.03)  # both keep their contacts
    assert abs(s["mass_balance_error"]) < 1e-8


def test_no_tension_material_departs_to_slope_one_once_it_loses_its_contacts(isochoric):
    t = isochoric.table
    nt = t["material"] == "no-tension"
    te = t["material"] == "tension"
    p, w = t["fluid_pressure"][nt], t["wall_stress"][nt]
    # its contacts opened: every grain a rattler, the effective stress gone, the wall carries the fluid alone
    # (slope 1). The floating grains may still touch now and then: what they carry, measured 0-1.6 Pa at the
    # last two records (0 with another pack), is bounded by 1e-4 of the dry effective stress, and the slope's
    # departure from 1 by twice that over the stage's increment (measured 1e-6-7e-6)
    e0 = t["effective_stress"][nt][0]
    assert t["coordination"][nt][-1] < 1.0 <= t["coordination"][nt][0]
    assert abs(t["effective_stress"][nt][-1]) < 1e-4 * e0 and abs(t["effective_stress"][nt][-2]) < 1e-4 * e0
    assert (w[-1] - w[-2]) / (p[-1] - p[-2]) == pytest.approx(1.0, abs=2e-4 * e0 / (p[-1] - p[-2]))
    # the bonded grains keep their contacts in tension (effective stress < 0) until bonds break
    assert t["coordination"][te][-2] > 3.0
    assert np.min(t["effective_stress"][te]) < 0.0
    assert t["broken_bonds"][te].sum() > 0 and np.all(t["broken_bonds"][nt] == 0)


def test_isochoric_command_writes_the_contract_files(tmp_path):
    out = tmp_path / "iso"
    rc = main(["dem", "isochoric", "--dim", "2", "--n", "30", "--stages", "2", "--records-per-stage", "1",
               "--damping", "0.7", "--out", str(out), "--quiet", "--vtk"])
    assert rc in (0, None)
    for name in ("isochoric.csv", "summary.json", "isochoric.png", "vtk/tension_domains.pvd",
                 "vtk/no-tension_grains.pvd"):
        assert (out / name).is_file(), name
    s = json.loads((out / "summary.json").read_text())
    for key in ("mass_balance_error", "n_grains", "n_domains", "steps", "seconds", "pressure_update",
                "slope_tension", "slope_no_tension"):
        assert key in s
    head = (out / "isochoric.csv").read_text().splitlines()[0].split(",")
    assert {"fluid_pressure", "wall_stress", "broken_bonds", "material"} <= set(head)
