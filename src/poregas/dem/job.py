"""``poregas dem triaxial`` as a job: a validated configuration in, a :class:`~poregas.dem.triaxial.TriaxialResult` out.

:class:`TriaxialConfig` holds the command's options under the command line's
own names (``--confining`` is ``confining``, ``--axial-strain`` is
``axial_strain``) and refuses, on construction, what the command refuses, with
its one-line messages naming the option. :func:`triaxial_job` is a plain
module-level function of it: ``functools.partial(triaxial_job, config)``
pickles, and a spawned worker gives the same bytes as an in-process run (the
DEM is deterministic for a seed and any thread count).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from ..packing.job import _choice, _int_at_least, _is_int, _nonneg, _positive, option_fields

__all__ = ["CELLS", "MIN_GRAINS", "TriaxialConfig", "triaxial_job"]

#: The sample's boundaries: rigid servo walls on every axis, or a stress-controlled periodic cell.
CELLS = ("walls", "periodic")
#: Fewest grains of a sample (per dimension): about 4 grains across each axis of a cube (square).
MIN_GRAINS = {2: 16, 3: 64}


@dataclass(frozen=True)
class TriaxialConfig:
    """The options of ``poregas dem triaxial``, validated as the command validates them (SI units).

    Attributes
    ----------
    dim : {2, 3}
        Biaxial test of disks (2) or triaxial test of spheres (3).
    n : int
        Grains of the generated sample (ignored with ``packing``), at least :data:`MIN_GRAINS`.
    packing : str, optional
        A packing file to start from instead of a generated jammed pack (its
        radii are taken in metres; its dimension is used).
    mean_radius : float
        Mean grain radius (m) of the generated sample (default 0.5 mm: medium sand).
    confining : float
        Confining stress s3 (Pa), > 0; the consolidation stress too.
    friction : float
        Inter-grain friction coefficient mu >= 0 (and grain-wall, unless ``wall_friction``).
    wall_friction : float, optional
        Grain-wall (platen) friction coefficient >= 0 (0: frictionless platens); None
        (the default): ``friction``, as in ``benchmarks/dem_vs_yade.py``'s comparison.
    consolidation_friction : float, optional
        Grain friction (>= 0) during the isotropic consolidation; the loading uses
        ``friction``. None (the default): 0 for a wall sample (frictionless
        consolidation, the way to a dense sample), ``friction`` in a periodic cell
        (its jammed pack is dense already).
    seed : int
        Seed of the generated sample, >= 0.
    axial_strain : float
        Axial strain at which loading stops, in (0, 0.5].
    strain_rate : float, optional
        Axial strain rate (1/s) of the loading; None: the rate at inertial number
        ``inertial_number``.
    inertial_number : float
        ``I = rate d_mean sqrt(density / confining)`` of the default rate (default 1e-3: quasi-static).
    young, density, stiffness_ratio, damping : float
        Contact modulus E (Pa; ``kn = 2 E r1 r2 / (r1 + r2)`` in 3D, ``2 E t min(r1, r2) /
        (r1 + r2)`` in 2D for disks of thickness t = 1 m, see :mod:`poregas.dem.material`;
        overlaps ~ s3 / E of the radius in both), grain density
        (kg/m^3), ``ks / kn`` and the local (Cundall) damping coefficient in [0, 1).
    cell : {"walls", "periodic"}
        Servo-controlled rigid walls on every axis, or a stress-controlled periodic cell.
    vtk : bool
        Keep grain/contact frames for a ``.pvd`` + ``.vtp`` series.
    checkpoint_dir : str, optional
        Folder of the run's checkpoint (resumed when it holds the same run).
    progress : bool
        Show the driver's progress bar.
    """

    dim: int = 3
    n: int = 500
    packing: str | None = None
    mean_radius: float = 5e-4
    confining: float = 1e5
    friction: float = 0.5
    wall_friction: float | None = None
    consolidation_friction: float | None = None
    seed: int = 0
    axial_strain: float = 0.1
    strain_rate: float | None = None
    inertial_number: float = 1e-3
    young: float = 1e8
    density: float = 2650.0
    stiffness_ratio: float = 0.25
    damping: float = 0.2
    cell: str = "walls"
    vtk: bool = False
    checkpoint_dir: str | None = None
    progress: bool = False

    def __post_init__(self) -> None:
        if not _is_int(self.dim) or self.dim not in (2, 3):
            raise ValueError(f"--dim: must be 2 or 3, got {self.dim!r}")
        object.__setattr__(self, "dim", int(self.dim))
        low = MIN_GRAINS[self.dim]
        object.__setattr__(self, "n", _int_at_least(
            "n", self.n, low, f" (a {'triaxial' if self.dim == 3 else 'biaxial'} sample needs about 4 grains "
            "across each axis)"))
        object.__setattr__(self, "seed", _int_at_least("seed", self.seed, 0, " (seeds are non-negative integers)"))
        for name in ("mean_radius", "confining", "young", "density", "stiffness_ratio", "inertial_number"):
            object.__setattr__(self, name, _positive(name, getattr(self, name)))
        object.__setattr__(self, "friction", _nonneg("friction", self.friction))
        for name in ("wall_friction", "consolidation_friction"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, _nonneg(name, getattr(self, name)))
        eps = _positive("axial_strain", self.axial_strain)
        if eps > 0.5:
            raise ValueError(f"--axial-strain: must be in (0, 0.5], got {self.axial_strain}")
        object.__setattr__(self, "axial_strain", eps)
        if self.strain_rate is not None:
            object.__setattr__(self, "strain_rate", _positive("strain_rate", self.strain_rate))
        d = _nonneg("damping", self.damping)
        if d >= 1:
            raise ValueError(f"--damping: must be in [0, 1), got {self.damping}")
        object.__setattr__(self, "damping", d)
        _choice("cell", self.cell, CELLS)
        if self.packing is not None and (not isinstance(self.packing, str) or not self.packing):
            raise TypeError(f"--packing: must be a file name, got {self.packing!r}")
        for name in ("vtk", "progress"):
            if not isinstance(getattr(self, name), bool):
                raise TypeError(f"--{name}: must be true or false, got {getattr(self, name)!r}")

    @classmethod
    def from_options(cls, options: Mapping[str, Any] | object) -> TriaxialConfig:
        """A configuration from a mapping of option names (strict; ``-`` or ``_``) or an object's attributes."""
        return cls(**option_fields(cls, options, "dem triaxial"))

    def consolidation_for(self, periodic: bool) -> float | None:
        """The consolidation's grain friction: ``consolidation_friction``, else 0 between walls and None (the
        test's ``friction``, no switch) in a periodic cell."""
        if self.consolidation_friction is not None:
            return self.consolidation_friction
        return None if periodic else 0.0

    def rate_for(self, mean_diameter: float) -> float:
        """The loading strain rate (1/s): ``strain_rate``, or the one at ``inertial_number`` for this grain size."""
        if self.strain_rate is not None:
            return self.strain_rate
        return self.inertial_number / (mean_diameter * math.sqrt(self.density / self.confining))


def triaxial_job(config: TriaxialConfig | Mapping[str, Any]):
    """Run the triaxial (3D) / biaxial (2D) test that ``poregas dem triaxial`` would run for these options.

    A pure function of ``config`` (writes no file, prints nothing); see
    :func:`poregas.dem.triaxial.run_triaxial` for the test and its cost.

    Returns
    -------
    TriaxialResult

    Raises
    ------
    TypeError, ValueError
        A configuration the command refuses, an unreadable packing file, or a
        sample that cannot be made; one line naming the option.
    """
    from .triaxial import run_triaxial, sample_packing

    if not isinstance(config, TriaxialConfig):
        config = TriaxialConfig.from_options(config)
    pack = sample_packing(config)
    return run_triaxial(pack, config)
