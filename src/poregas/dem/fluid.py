"""The pore fluid of the DEM: its properties, equation of state and the throat conductance of Eq. 6 and 9.

Equation of state: ``rho(p) = rho0 exp(p / K_f)``, so that ``K_f = rho dp/drho``
exactly; the fluid mass of a domain is ``m = rho(p) Vp`` and its pressure
``p = K_f ln(m / (rho0 Vp))``. Linearised, mass balance of a domain is the
paper's Eq. 8, ``dp = K_f / Vp (-dVp - sum_j q_j dt)``.

Throats (Eq. 6 and 9): aperture ``a = max(a0 + f (d - d0), 0)`` with ``d`` the
gap of the throat (:func:`poregas.dem.fluid_mesh.throat_gaps`); volume flow
out of domain i into j ``q = C (p_i - p_j)`` with conductance

* ``conductance="paper"``: ``C = kappa a^2 / L`` (Eq. 6, ``kappa`` a prescribed
  constant; the paper's relation ``kappa = k r / (a^2 mu)`` converts it to a
  local permeability k: ``k = kappa a^2 mu / r``);
* ``conductance="lubrication"``: the viscous law of the throat's shape, plane
  Poiseuille flow through a slot of width a per unit thickness in 2D,
  ``C = a^3 / (12 mu L)``, and Hagen-Poiseuille flow through a tube of
  diameter a in 3D, ``C = pi a^4 / (128 mu L)``. With it the sample's
  permeability scales with the grain size squared when a0 and d0 scale with it.

``L`` is the distance between the centroids of the two domains.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

__all__ = ["CONDUCTANCES", "Fluid", "apertures", "conductances"]

CONDUCTANCES = ("paper", "lubrication")


def _positive(name: str, value, *, allow_zero: bool = False, allow_inf: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"Fluid: {name} must be a number, got {type(value).__name__}")
    x = float(value)
    ok = (x >= 0 if allow_zero else x > 0) and (math.isfinite(x) or (allow_inf and x == math.inf))
    if not ok:
        rng = "[0, inf)" if allow_zero else "(0, inf)"
        raise ValueError(f"Fluid: {name} must be in {rng}{' or inf' if allow_inf else ''}, got {value!r}")
    return x


@dataclass(frozen=True)
class Fluid:
    """Pore-fluid properties (SI), checked on construction.

    Parameters
    ----------
    bulk_modulus : float
        ``K_f``, Pa, > 0 (water 2.2e9).
    viscosity : float
        ``mu``, Pa s, > 0 (water 1e-3).
    density : float
        ``rho0`` at zero pressure, kg/m^3, > 0.
    kappa : float
        Eq. 6 conductance constant (``conductance="paper"``), > 0; 2D m/(Pa s), 3D m^2/(Pa s).
    a0, f, d0 : float
        Eq. 9: aperture at gap ``d0`` (m, >= 0), multiplier (>= 0), reference gap (m).
    conductance : {"paper", "lubrication"}
    grain_bulk_modulus : float
        ``K_s`` of Eq. 7 (Pa, > 0); ``inf`` (default) for incompressible grains.
    """

    bulk_modulus: float = 2.2e9
    viscosity: float = 1e-3
    density: float = 1000.0
    kappa: float = 1.0
    a0: float = 0.0
    f: float = 1.0
    d0: float = 0.0
    conductance: str = "paper"
    grain_bulk_modulus: float = math.inf

    def __post_init__(self) -> None:
        object.__setattr__(self, "bulk_modulus", _positive("bulk_modulus", self.bulk_modulus))
        object.__setattr__(self, "viscosity", _positive("viscosity", self.viscosity))
        object.__setattr__(self, "density", _positive("density", self.density))
        object.__setattr__(self, "kappa", _positive("kappa", self.kappa))
        object.__setattr__(self, "a0", _positive("a0", self.a0, allow_zero=True))
        object.__setattr__(self, "f", _positive("f", self.f, allow_zero=True))
        if isinstance(self.d0, bool) or not isinstance(self.d0, (int, float)) or not math.isfinite(self.d0):
            raise ValueError(f"Fluid: d0 must be a finite number, got {self.d0!r}")
        object.__setattr__(self, "d0", float(self.d0))
        if self.conductance not in CONDUCTANCES:
            raise ValueError(f"Fluid: conductance must be one of {CONDUCTANCES}, got {self.conductance!r}")
        object.__setattr__(self, "grain_bulk_modulus",
                           _positive("grain_bulk_modulus", self.grain_bulk_modulus, allow_inf=True))
        if self.a0 == 0 and self.f == 0:
            raise ValueError("Fluid: a0 and f are both 0, so every throat is closed; give a0 > 0 or f > 0")

    def to_dict(self) -> dict:
        """Plain dict of the properties (``grain_bulk_modulus`` inf as the string ``"inf"``)."""
        d = asdict(self)
        if math.isinf(d["grain_bulk_modulus"]):
            d["grain_bulk_modulus"] = "inf"
        return d

    def rho(self, p: np.ndarray) -> np.ndarray:
        """Density ``rho0 exp(p / K_f)`` at pressure p."""
        return self.density * np.exp(np.asarray(p, dtype=float) / self.bulk_modulus)

    def pressure(self, mass: np.ndarray, volume: np.ndarray) -> np.ndarray:
        """Pressure ``K_f ln(m / (rho0 V))`` of fluid mass m in pore volume V (both > 0)."""
        return self.bulk_modulus * np.log(mass / (self.density * volume))

    def compressed_radii(self, r0: np.ndarray, p_avg: np.ndarray) -> np.ndarray:
        """Eq. 7: ``r = r0 (1 - p_avg / (3 K_s))`` (r0 when K_s is infinite)."""
        if math.isinf(self.grain_bulk_modulus):
            return r0
        return r0 * (1.0 - p_avg / (3.0 * self.grain_bulk_modulus))


def apertures(gap: np.ndarray, fluid: Fluid) -> np.ndarray:
    """Eq. 9: ``a = max(a0 + f (d - d0), 0)`` for throat gaps d."""
    return np.maximum(fluid.a0 + fluid.f * (gap - fluid.d0), 0.0)


def conductances(aperture: np.ndarray, length: np.ndarray, fluid: Fluid, dim: int) -> np.ndarray:
    """Throat conductances C (volume flow per pressure difference) for apertures a and centre distances L.

    See the module docstring for the two laws. 2D values are per unit thickness.
    """
    if fluid.conductance == "paper":
        return fluid.kappa * aperture**2 / length
    if dim == 2:
        return aperture**3 / (12.0 * fluid.viscosity * length)
    return np.pi * aperture**4 / (128.0 * fluid.viscosity * length)
