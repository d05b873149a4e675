"""The grain material of the DEM: contact stiffness, friction, damping, bond strength; masses and the time step.

Contact law (YADE's ``FrictMat`` + ``Ip2_FrictMat_FrictMat_FrictPhys`` +
``Law2_ScGeom_FrictPhys_CundallStrack``, so a side-by-side run compares like
with like):

* normal stiffness, 3D spheres: of a grain pair ``kn = 2 E r1 r2 / (r1 + r2)``; of
  a grain and a wall ``kn = E r`` (YADE gives a wall the sphere's radius as its
  own, so the pair formula with ``r1 = r2 = r``);
* normal stiffness, 2D disks of thickness ``t = 1`` m: the stiffness of a disk of
  modulus ``E``, PFC2D's linear deformability rule ``kn = A E / L`` with
  ``A = 2 min(r1, r2) t`` and ``L = r1 + r2``, so a pair has
  ``kn = 2 E t min(r1, r2) / (r1 + r2)`` (``E t`` for equal disks, whatever
  their size) and a wall, as a grain of the same size (YADE's wall rule, not
  PFC's ``L = r``, which would make it twice as stiff), ``kn = E t``; so
  ``young`` means a modulus in 2D as in 3D (overlaps ~ ``s / E`` of the radius
  under a stress ``s``, for any grain size);
* shear stiffness ``ks = stiffness_ratio kn`` (YADE's ``poisson``);
* normal force ``kn * overlap``, no tension unless bonded; incremental shear force
  from the relative velocity of the contact points, turned with the contact
  normal each step, capped at ``friction * normal force`` (Coulomb; against a
  wall ``wall_friction``, by default the grain friction);
* optional viscous normal damping ``c = 2 zeta sqrt(m_eff kn)`` (``m_eff`` the
  reduced mass; a wall has infinite mass), local (Cundall) damping
  ``F_i -= alpha |F_i| sign(v_i)`` per component of force and torque, optional
  rolling resistance (elastic-plastic moment of stiffness ``ks r_eff^2`` capped at
  ``rolling_friction r_eff fn``, ``r_eff = r1 r2 / (r1 + r2)``).

Grains: 3D spheres (mass ``rho 4/3 pi r^3``, inertia ``2/5 m r^2``); 2D disks of
unit thickness (mass ``rho pi r^2``, inertia ``m r^2 / 2``, forces per unit
thickness).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

__all__ = ["DISK_THICKNESS", "Material", "critical_time_step", "grain_inertia", "grain_mass", "grain_time_steps",
           "scaled_masses"]

#: thickness ``t`` of a 2D disk, m: 2D masses, forces and stiffnesses are per this thickness
DISK_THICKNESS = 1.0


def _number(name: str, value, low: float, high: float = math.inf, *, low_open: bool = False,
            high_open: bool = True) -> float:
    """``value`` as a float in the stated range, else a one-line ValueError/TypeError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"Material: {name} must be a number, got {type(value).__name__} {value!r:.40}")
    x = float(value)
    lo = "(" if low_open else "["
    hi = ")" if high_open else "]"
    rng = f"{lo}{low:g}, {high:g}{hi}"
    bad = (not math.isfinite(x) or (x <= low if low_open else x < low) or (x >= high if high_open else x > high))
    if bad:
        raise ValueError(f"Material: {name} must be in {rng}, got {value!r}")
    return x


@dataclass(frozen=True)
class Material:
    """The grain material (SI units), checked on construction.

    Parameters
    ----------
    density : float
        Grain density, kg/m^3, > 0 (2D: per unit thickness, mass ``rho pi r^2``).
    young : float
        Young's-modulus-like contact modulus ``E``, Pa, > 0 (3D ``kn = 2 E r1 r2 / (r1 + r2)``,
        2D ``kn = 2 E t min(r1, r2) / (r1 + r2)`` with ``t = 1`` m; see the module doc).
    stiffness_ratio : float
        ``ks / kn``, in [0, 1e3].
    friction : float
        Coulomb coefficient ``mu`` between grains (and grain-wall unless ``wall_friction``
        is given), >= 0.
    local_damping : float
        Cundall's local damping ``alpha`` in [0, 1).
    viscous_damping : float
        Normal damping ratio ``zeta`` in [0, 1).
    rolling_friction : float
        Rolling-resistance coefficient ``eta`` >= 0 (0: off).
    bond_tensile, bond_shear : float or None
        Contact-bond strengths (forces, N, >= 0) for simulations made with
        ``bonds=True``; None: the bond carries no tension (resp. no shear beyond
        Coulomb) and never breaks that way.
    wall_friction : float or None
        Coulomb coefficient between a grain and a wall, >= 0 (0: frictionless walls);
        None: ``friction``.

    Examples
    --------
    >>> Material(young=1e8).friction
    0.5
    >>> Material(friction=-1)
    Traceback (most recent call last):
    ...
    ValueError: Material: friction must be in [0, inf), got -1
    """

    density: float = 2650.0
    young: float = 1e8
    stiffness_ratio: float = 0.25
    friction: float = 0.5
    local_damping: float = 0.0
    viscous_damping: float = 0.0
    rolling_friction: float = 0.0
    bond_tensile: float | None = None
    bond_shear: float | None = None
    wall_friction: float | None = None

    def __post_init__(self) -> None:
        _number("density", self.density, 0.0, low_open=True)
        _number("young", self.young, 0.0, low_open=True)
        _number("stiffness_ratio", self.stiffness_ratio, 0.0, 1e3, high_open=False)
        _number("friction", self.friction, 0.0)
        _number("local_damping", self.local_damping, 0.0, 1.0)
        _number("viscous_damping", self.viscous_damping, 0.0, 1.0)
        _number("rolling_friction", self.rolling_friction, 0.0)
        for name in ("bond_tensile", "bond_shear", "wall_friction"):
            value = getattr(self, name)
            if value is not None:
                _number(name, value, 0.0)

    def to_dict(self) -> dict:
        """Plain-Python form (JSON)."""
        return asdict(self)

    def kernel_form(self) -> np.ndarray:
        """``[E, ks/kn, mu, alpha, zeta, eta, tensile or -1, shear or -1, wall mu]`` as the kernels take it."""
        return np.array([self.young, self.stiffness_ratio, self.friction, self.local_damping,
                         self.viscous_damping, self.rolling_friction,
                         -1.0 if self.bond_tensile is None else self.bond_tensile,
                         -1.0 if self.bond_shear is None else self.bond_shear,
                         self.friction if self.wall_friction is None else self.wall_friction], dtype=np.float64)


def grain_mass(radii: np.ndarray, density: float, dim: int) -> np.ndarray:
    """Masses: ``rho 4/3 pi r^3`` (3D spheres) or ``rho pi r^2`` (2D disks of unit thickness). O(n)."""
    r = np.asarray(radii, dtype=np.float64)
    return density * (4.0 / 3.0 * np.pi * r**3 if dim == 3 else np.pi * r**2)


def grain_inertia(radii: np.ndarray, mass: np.ndarray, dim: int) -> np.ndarray:
    """Moments of inertia: ``2/5 m r^2`` (spheres) or ``m r^2 / 2`` (disks). O(n)."""
    r = np.asarray(radii, dtype=np.float64)
    return (0.4 if dim == 3 else 0.5) * mass * r**2


def _stiffest_springs(r: np.ndarray, material: Material, dim: int, rmax: float) -> tuple[np.ndarray, np.ndarray]:
    """``(kn, ks)`` of the stiffest contact each grain can have (the rule of :func:`critical_time_step`)."""
    if dim == 3:
        kn = 2.0 * material.young * r * rmax / (r + rmax)
    else:
        kn = np.full_like(r, material.young * DISK_THICKNESS)
    return kn, material.stiffness_ratio * kn


def grain_time_steps(radii: np.ndarray, material: Material, dim: int, mass: np.ndarray | None = None,
                     inertia: np.ndarray | None = None, rmax: float | None = None) -> np.ndarray:
    """Each grain's stability limit ``min(sqrt(m_i / (kn_i + ks_i)), sqrt(I_i / (ks_i r_i^2)))`` (s). O(n).

    ``kn_i`` is the stiffest normal spring grain ``i`` can have (see
    :func:`critical_time_step`, whose value is the minimum of these), with its
    largest partner of radius ``rmax`` (default: the largest radius). ``mass``
    and ``inertia`` default to :func:`grain_mass` and :func:`grain_inertia`.
    """
    r = np.asarray(radii, dtype=np.float64).reshape(-1)
    if r.size == 0 or not np.all(r > 0) or not np.all(np.isfinite(r)):
        raise ValueError("critical_time_step: radii must be finite and > 0")
    m = grain_mass(r, material.density, dim) if mass is None else np.asarray(mass, dtype=np.float64)
    inertia = grain_inertia(r, m, dim) if inertia is None else np.asarray(inertia, dtype=np.float64)
    kn, ks = _stiffest_springs(r, material, dim, float(r.max()) if rmax is None else float(rmax))
    tau = np.sqrt(m / (kn + ks))
    if material.stiffness_ratio > 0:
        tau = np.minimum(tau, np.sqrt(inertia / (ks * r**2)))
    return tau


def scaled_masses(radii: np.ndarray, material: Material, dim: int,
                  floor_radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Masses and inertias with the light grains made heavier: no grain's time step below a grain's of ``floor_radius``.

    Density scaling for quasi-static runs (compaction to rest, PFC's "density
    scaling"): the stability limit of a sphere falls with its radius
    (``sqrt(m/k) ~ r``), so in a wide distribution the smallest grains set a time
    step tens of times below the one the load-bearing grains need. Every grain
    whose :func:`grain_time_steps` value is below that of a grain of radius
    ``floor_radius`` (with the same largest partner) gets its mass and inertia
    multiplied by ``(tau_floor / tau_i)^2``, which brings it to ``tau_floor``; the
    others keep their own. Static equilibria do not depend on masses; the path
    to them does (the scaled grains react more slowly). O(n).

    Returns
    -------
    mass, inertia : ndarray, shape (n,)
        Grains at or above the floor keep :func:`grain_mass` / :func:`grain_inertia` bit for bit.
    """
    r = np.asarray(radii, dtype=np.float64).reshape(-1)
    if isinstance(floor_radius, bool) or not isinstance(floor_radius, (int, float, np.integer, np.floating)) or \
            not np.isfinite(floor_radius) or floor_radius <= 0:
        raise ValueError(f"scaled_masses: floor_radius must be a finite number > 0, got {floor_radius!r}")
    m = grain_mass(r, material.density, dim)
    inertia = grain_inertia(r, m, dim)
    rmax = float(r.max())
    tau = grain_time_steps(r, material, dim, m, inertia, rmax)
    floor = float(grain_time_steps(np.array([float(floor_radius)]), material, dim, rmax=max(rmax, floor_radius))[0])
    low = tau < floor
    if low.any():
        factor = (floor / tau[low]) ** 2
        m = m.copy()
        inertia = inertia.copy()
        m[low] *= factor
        inertia[low] *= factor
    return m, inertia


def critical_time_step(radii: np.ndarray, material: Material, dim: int) -> float:
    """The stability limit of the explicit integration: ``min_i sqrt(m_i / k_i)`` over grains and rotations.

    The rule (PFC's, one contact per grain; ``dt_safety`` covers the number of
    contacts): ``k_n,i`` is the stiffest normal spring grain ``i`` can have under
    the contact law of the module doc: 3D ``2 E r_i r_max / (r_i + r_max)`` (its
    largest partner ``r_max``; a wall gives ``E r_i``, never more), 2D ``E t``
    (a partner of its own size or a wall; ``2 E t min(r_i, r_j) / (r_i + r_j)``
    is largest at ``r_j = r_i``), ``t = 1`` m; translation is limited by ``sqrt(m_i / (k_n,i + k_s,i))``
    and rotation by ``sqrt(I_i / (k_s,i r_i^2))`` (and ``sqrt(I_i / (k_r,i))`` with
    rolling resistance, ``k_r <= k_s r_i^2``, so the same bound). O(n).

    Parameters
    ----------
    radii : ndarray, shape (n,)
    material : Material
    dim : int
        2 (disks) or 3 (spheres).

    Returns
    -------
    float
        Seconds.

    Examples
    --------
    >>> dt = critical_time_step(np.array([1e-3]), Material(density=2650.0, young=1e8), 3)
    >>> round(dt * 1e6, 3)
    9.424
    """
    return float(np.min(grain_time_steps(radii, material, dim)))
