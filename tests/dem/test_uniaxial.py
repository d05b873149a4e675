"""Uniaxial pressurization (Fig. 18): the coupled network against the 1D diffusion solution, job and command."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from poregas.cli.main import main
from poregas.dem.uniaxial import UniaxialConfig, diffusion_profile, fit_diffusivity, uniaxial_job


def test_diffusion_profile_meets_its_boundary_conditions_and_the_early_time_erfc():
    h, d, pb = 1.0, 1.0, 2.0
    assert diffusion_profile(np.array([0.0]), 0.3, h, d, pb)[0] == pytest.approx(pb, abs=1e-12)
    # zero flux at z = H
    e = 1e-6
    p = diffusion_profile(np.array([h - e, h]), 0.3, h, d, pb)
    assert abs(p[1] - p[0]) / e < 1e-4
    # early times: the semi-infinite solution pb erfc(z / (2 sqrt(D t)))
    z = np.linspace(0.0, 0.3, 7)
    t = 1e-3
    erfc = np.array([math.erfc(v / (2 * math.sqrt(d * t))) for v in z])
    assert np.allclose(diffusion_profile(z, t, h, d, pb), pb * erfc, atol=1e-9)


def test_fit_recovers_the_diffusivity_of_exact_profiles():
    z = np.linspace(0.05, 1.0, 12)
    times = np.array([0.02, 0.1, 0.3])
    p = np.array([diffusion_profile(z, t, 1.0, 0.7, 1.0) for t in times])
    assert fit_diffusivity(times, z, p, 1.0, 1.0, guess=2.0) == pytest.approx(0.7, rel=1e-4)


@pytest.mark.parametrize("dim, n", [(2, 200), (3, 150)])
def test_uniaxial_pressurization_matches_the_1d_solution_with_the_independent_diffusivity(dim, n, seed):
    res = uniaxial_job(UniaxialConfig(dim=dim, n=n, seed=seed(31), steps=200, records=10, bins=12))
    s = res.summary()
    assert s["rms_error"] < 0.10  # the bound (measured 0.011-0.016 at 300 grains, see the report)
    assert s["diffusivity_fitted"] == pytest.approx(s["diffusivity_predicted"], rel=0.10)
    assert abs(s["mass_balance_error"]) < 1e-8
    assert s["pressure_update"] == "implicit" and s["factorisations"] == 1
    assert set(res.profiles) == {"time", "position", "pressure"}
    assert np.all(res.profiles["pressure"] <= s["boundary_pressure"] * (1 + 1e-9))


def test_config_refuses_bad_values_naming_the_option():
    with pytest.raises(ValueError, match="--boundary-pressure: must be a positive number"):
        UniaxialConfig(boundary_pressure=0.0)
    with pytest.raises(ValueError, match="--steps: must be >= 20"):
        UniaxialConfig(steps=10, records=20)
    with pytest.raises(ValueError, match="--pressure-update: must be one of explicit, implicit"):
        UniaxialConfig(pressure_update="rk4")


def test_command_writes_the_contract_files(tmp_path, capsys):
    out = tmp_path / "u"
    rc = main(["dem", "uniaxial", "--dim", "2", "--n", "100", "--steps", "40", "--records", "4", "--bins", "8",
               "--out", str(out), "--quiet", "--vtk"])
    assert rc in (0, None)
    for name in ("uniaxial.csv", "summary.json", "uniaxial.png", "vtk/domains.pvd", "vtk/grains.pvd"):
        assert (out / name).is_file()
    # one frame a record; the domains are cells carrying their pressure
    from poregas.io.vtk import read_pvd

    frames = read_pvd(out / "vtk" / "domains.pvd")
    assert len(frames) == 4
    assert b'Name="pressure"' in frames[-1][1].read_bytes()
    s = json.loads((out / "summary.json").read_text())
    for key in ("mass_balance_error", "n_grains", "n_domains", "steps", "seconds", "pressure_update",
                "diffusivity_predicted", "diffusivity_fitted", "boundary_pressure", "length"):
        assert key in s
    assert (out / "uniaxial.csv").read_text().splitlines()[0].split(",") == ["time", "position", "pressure"]


def test_command_refuses_a_bad_option_in_one_line(tmp_path, capsys):
    rc = main(["dem", "uniaxial", "--dim", "2", "--viscosity", "-1", "--out", str(tmp_path / "x")])
    assert rc == 2
    assert not (tmp_path / "x").exists()  # refused before --out is made
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1] == "poregas dem: error: --viscosity: must be a positive number, got -1.0"
