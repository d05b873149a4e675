"""Uniaxial pressurization (the paper's Fig. 18): a sudden pressure at one face, the far face impermeable.

The sample is a periodic grain pack whose fluid is sealed along the last axis
(y in 2D, z in 3D; :mod:`poregas.dem.fluid_mesh`): the domains touching the
``+`` face are held at ``boundary_pressure`` from time 0, the ``-`` face is
impermeable, the fluid starts at 0. The grains are held fixed (rigid
skeleton), so the coupled model (:class:`poregas.dem.fluid_dem.FluidDEM`,
grains fixed) solves Eq. 8 with ``dVp = 0``, and the continuum answer is 1D
diffusion with

    D = k K_f / (mu phi)

(storage ``phi / K_f`` of a rigid skeleton; the drained stiffness of fixed
grains is infinite), k the permeability MEASURED on the same network by one
steady-flow solve between the two faces (:func:`poregas.dem.fluid_network.permeability`),
independently of the transient. With z the distance from the pressurised
domains and H the distance from them to the impermeable face (the sealed plane):

    p(z, t) / p_b = 1 - sum_n 2/M_n sin(M_n z / H) exp(-M_n^2 D t / H^2),  M_n = (2n + 1) pi / 2

(Carslaw and Jaeger). The recorded width-averaged profiles are compared with it
(``rms_error``, relative to p_b, at the predicted D) and a diffusivity is fitted
to them (``diffusivity_fitted``, least squares in log D).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import minimize_scalar

from ..driver import Steps
from ..packing.job import _int_at_least
from .fluid_dem import FluidDEM
from .fluid_lab import (
    FluidFrames,
    LabConfig,
    _set,
    check_options,
    config_record,
    fluid_summary,
    lab_material,
    lab_options,
    lab_packing,
)
from .fluid_mesh import AXES, build_fluid_mesh
from .fluid_network import fluid_geometry, permeability
from .material import critical_time_step
from .simulation import DEMSimulation

__all__ = ["UniaxialConfig", "UniaxialResult", "diffusion_profile", "fit_diffusivity", "uniaxial_job"]


@lab_options
@dataclass(frozen=True)
class UniaxialConfig(LabConfig):
    """The options of ``poregas dem uniaxial`` (SI units), validated on construction naming the option.

    Attributes
    ----------
    bulk_modulus, viscosity : float
        Fluid K_f (Pa) and mu (Pa s); default water.
    a0 : float
        Eq. 9 aperture at zero gap, as a fraction of the mean radius (default 0.02).
    aperture_multiplier : float
        Eq. 9's f (default 1).
    boundary_pressure : float
        Pressure (Pa) applied at the ``+`` face at time 0 (> 0).
    duration : float
        Run length in units of ``H^2 / D`` (predicted D), > 0.
    steps : int
        Fluid time steps over the run (>= records).
    records : int
        Profiles recorded (>= 2).
    bins : int
        Slabs of the width-averaged profile (>= 2).
    young, density : float
        Grain material (the grains are fixed; they set the DEM time step).
    """

    _command = "dem uniaxial"

    dim: int = 2
    n: int = 400
    packing: str | None = None
    mean_radius: float = 5e-4
    seed: int = 0
    bulk_modulus: float = 2.2e9
    viscosity: float = 1e-3
    a0: float = 0.02
    aperture_multiplier: float = 1.0
    conductance: str = "lubrication"
    kappa: float = 1.0
    boundary_pressure: float = 1e5
    duration: float = 0.5
    steps: int = 400
    records: int = 20
    bins: int = 20
    pressure_update: str = "implicit"
    young: float = 1e8
    density: float = 2650.0
    vtk_dir: str | None = None
    checkpoint_dir: str | None = None
    progress: bool = False

    def __post_init__(self) -> None:
        check_options(self, positive=("boundary_pressure", "duration"), at_least={"records": 2})
        _set(self, "steps", _int_at_least("steps", self.steps, self.records, " (at least one fluid step per record)"))
        _set(self, "bins", _int_at_least("bins", self.bins, 2))



@dataclass
class UniaxialResult:
    """``profiles``: the columns of ``uniaxial.csv`` (``time, position, pressure``); ``info``: the summary."""

    profiles: dict[str, np.ndarray]
    info: dict

    def summary(self) -> dict:
        """``mass_balance_error, n_grains, n_domains, steps, seconds, pressure_update, diffusivity_predicted,
        diffusivity_fitted, boundary_pressure, length, rms_error, permeability, porosity`` ..."""
        return dict(self.info)


def diffusion_profile(z: np.ndarray, t: float, length: float, diffusivity: float, pressure: float,
                      terms: int = 400) -> np.ndarray:
    """The 1D solution above: pressure at distances z from the pressurised face at time t (series of ``terms``)."""
    z = np.asarray(z, dtype=float)
    m = (2 * np.arange(terms) + 1) * math.pi / 2
    decay = np.exp(-m * m * diffusivity * t / length**2)
    keep = decay > 1e-18  # later terms are below round-off
    s = (2.0 / m[keep] * decay[keep]) @ np.sin(np.outer(m[keep], z) / length)
    return pressure * (1.0 - s)


def fit_diffusivity(times: np.ndarray, z: np.ndarray, p: np.ndarray, length: float, pressure: float,
                    guess: float) -> float:
    """Least-squares diffusivity of profiles ``p`` at (times, z) against :func:`diffusion_profile`, within
    a factor 100 of ``guess`` (bounded search in log D)."""
    def cost(logd: float) -> float:
        d = math.exp(logd)
        return float(sum(np.sum((diffusion_profile(z, t, length, d, pressure) - q) ** 2)
                         for t, q in zip(times, p)))

    lo, hi = math.log(guess / 100), math.log(guess * 100)
    res = minimize_scalar(cost, bounds=(lo, hi), method="bounded", options={"xatol": 1e-6})
    return float(math.exp(res.x))


def uniaxial_job(config: UniaxialConfig | Mapping[str, Any]) -> UniaxialResult:
    """Run the uniaxial pressurization test of these options (pure: writes no file, prints nothing).

    Cost: the pack (generation), one tessellation, one steady solve, and
    ``steps`` fluid steps of O(T + M) each plus the DEM's step of the fixed
    grains; with the implicit update one LU factorisation for the whole run
    (fixed grains).
    """
    if not isinstance(config, UniaxialConfig):
        config = UniaxialConfig.from_options(config)
    pack = lab_packing(config, "uniaxial")
    d = pack.dim
    ax = d - 1
    rmean = float(pack.radii.mean())
    fluid = config.fluid(rmean)
    L = pack.box.lengths
    # independent prediction: steady-flow permeability of the same network, rigid-skeleton storage phi / K_f
    mesh = build_fluid_mesh(pack.centers, pack.radii, pack.box, sealed_axis=ax)
    geo = fluid_geometry(mesh, pack.centers, L, pack.radii, fluid)
    perm = permeability(mesh, geo, L, fluid)
    k = perm["permeability"]
    phi = float(geo.volume.sum() / pack.box.volume)
    diff = k * fluid.bulk_modulus / (fluid.viscosity * phi)
    top = mesh.face_domains[f"{AXES[ax]}+"]
    h = float(np.mod(geo.centroid[top, ax], L[ax]).mean())  # pressurised layer to the impermeable plane
    t_end = config.duration * h**2 / diff
    dt_fluid = t_end / config.steps
    material = lab_material(config)
    dt_dem = 0.2 * critical_time_step(pack.radii, material, d)
    grain_steps = max(1, math.ceil(dt_fluid / dt_dem))
    steps = config.steps - config.steps % config.records
    sim = DEMSimulation(pack, material, dt=dt_fluid / grain_steps, fixed=np.ones(pack.n, bool))
    model = FluidDEM(sim, fluid, sealed_axis=ax, boundary_pressure={f"{AXES[ax]}+": config.boundary_pressure},
                     pressure_update=config.pressure_update, grain_steps=grain_steps,
                     steps_per_record=steps // config.records, profile_bins=config.bins)
    if config.vtk_dir is None:
        model.run(Steps(config.records), progress=config.progress, checkpoint=config.checkpoint_dir)
        res = model.result
    else:
        frames = FluidFrames(config.vtk_dir)
        for _ in model.iterate(Steps(config.records), checkpoint=config.checkpoint_dir):
            frames.add(model)
        res = model.conclude()
    times = res.table["time"].astype(float)
    offset = L[ax] - h  # distance of the pressurised layer from the + plane
    prof = np.array(res.table["profile"], dtype=float)
    pos = np.array(res.table["profile_position"], dtype=float) - offset
    keep = np.all(np.isfinite(prof), axis=0) & np.all(np.isfinite(pos), axis=0) & (pos[0] > 0) & (pos[0] <= h)
    prof, pos = prof[:, keep], pos[:, keep]
    exact = np.array([diffusion_profile(pos[i], t, h, diff, config.boundary_pressure) for i, t in enumerate(times)])
    rms = float(np.sqrt(np.mean((prof - exact) ** 2)) / config.boundary_pressure)
    fitted = fit_diffusivity(times, pos[0], prof, h, config.boundary_pressure, diff)
    s = res.summary()
    info = fluid_summary(s, pack.n, steps, s["seconds"], config.pressure_update)
    info.update({"dim": d, "diffusivity_predicted": diff, "diffusivity_fitted": fitted,
                 "boundary_pressure": config.boundary_pressure, "length": h, "rms_error": rms, "permeability": k,
                 "porosity": phi, "duration": t_end, "dt_fluid": dt_fluid, "factorisations": s["factorisations"],
                 "fluid_substeps": s["fluid_substeps"], "config": config_record(config)})
    n_rec, n_bin = prof.shape
    profiles = {"time": np.repeat(times, n_bin), "position": pos.ravel(), "pressure": prof.ravel()}
    return UniaxialResult(profiles=profiles, info=info)
