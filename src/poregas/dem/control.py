"""What drives the DEM boundaries for one record: walls (fixed, moving, servo) and the periodic cell.

A :class:`Control` is the value a schedule gives each driver step of
:class:`~poregas.dem.simulation.DEMSimulation`. Sign conventions (geomechanics,
compression positive):

* a wall velocity is its **inward** normal speed (positive moves the wall into
  the box); a wall stress target is the compressive normal stress on it;
* a cell strain rate is the **compressive** true strain rate of a periodic axis,
  ``dL/dt = -rate * L``; a cell stress target is the compressive Love–Weber
  stress on that axis.

Servo rules (PFC's): a servo wall moves inward at
``u = gain * A (sigma_target - sigma_wall) / (K dt)``, ``A`` the wall's area and
``K`` the summed normal stiffness of its contacts (at least one contact's,
``E r_mean``), capped at ``max_wall_velocity``; a stress-controlled cell axis
strains at ``rate = gain (sigma_target - sigma_kk) / (M_k dt)`` with
``M_k = (1/V) sum_c kn_c |l_c|^2 n_k^4`` the affine stiffness of the contacts
(at least one contact's), capped at ``max_strain_rate``. With ``gain <= 1`` the
stress approaches its target without overshoot in the quasi-static limit.

``memory`` (default 0: the plain rule above) adds that fraction of the last
step's servo velocity (rate) to the new, capped one, ``u_k = min(gain A (sigma_target -
sigma) / (K dt), cap) + memory u_(k-1)``: YADE's ``TriaxialStressController`` (its
``stressDamping`` 0.25 and fixed 0.8, i.e. ``gain = 0.75, memory = 0.8``; YADE caps
its demand before the memory too, so a wall closing on a sample reaches
``cap / (1 - memory)``: capping the sum instead made poregas's walls close 5 times
slower, its consolidation end later than YADE's on the same pack). A wall
that must keep moving at ``u`` (a lateral wall of a dilating sample) lags its
target by a stress error ``(1 - memory) u K dt / (gain A)``: with YADE's values
7.5 times smaller than the default rule's (gain 0.5, memory 0). In the
quasi-static limit (the wall force follows ``K`` times the wall's displacement)
the error obeys ``e_(k+1) = (1 + memory - gain) e_k - memory e_(k-1)``: stable
for ``0 < gain < 2 (1 + memory)``, with complex roots of modulus ``sqrt(memory)``
(0.89 a step) at YADE's values.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from ..packing.box import FACES

__all__ = ["Control"]

_AXES = {"x": 0, "y": 1, "z": 2}


def _mapping(name: str, value, keys: Mapping) -> dict:
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise TypeError(f"Control: {name} must be a mapping of {'/'.join(keys)} to numbers, got {type(value).__name__}")
    out = {}
    for key, v in value.items():
        if key not in keys:
            raise ValueError(f"Control: {name} has an unknown key {key!r}; allowed: {', '.join(keys)}")
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) or not math.isfinite(v):
            raise ValueError(f"Control: {name}[{key!r}] must be a finite number, got {v!r}")
        out[key] = float(v)
    return out


def _positive(name: str, value, allow_none: bool = True) -> float | None:
    if value is None and allow_none:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) or \
            not math.isfinite(value) or value <= 0:
        raise ValueError(f"Control: {name} must be a finite number > 0, got {value!r}")
    return float(value)


@dataclass(frozen=True)
class Control:
    """Boundary driving for one record of a DEM run (a schedule's value).

    Parameters
    ----------
    n_steps : int, optional
        Time steps in the record (default: the simulation's ``steps_per_record``).
    wall_velocity : mapping face -> float, optional
        Inward speed (m/s) of walls moved at a prescribed velocity (faces of
        :data:`poregas.packing.box.FACES` on wall axes).
    wall_stress : mapping face -> float, optional
        Target compressive stress (Pa, > 0) of servo-controlled walls.
        Faces in neither mapping are fixed.
    strain_rate : mapping axis -> float, optional
        Compressive true strain rate (1/s) of periodic axes ``"x"``, ``"y"``, ``"z"``.
    cell_stress : mapping axis -> float, optional
        Target compressive stress (Pa, > 0) of stress-controlled periodic axes.
        Axes in neither mapping keep their length.
    gain : float
        Servo relaxation factor in (0, 1].
    max_wall_velocity : float, optional
        Cap on a servo wall's demanded speed (m/s), before ``memory`` adds to it;
        default: 1e-3 mean radii per time step.
    max_strain_rate : float, optional
        Cap on a servo axis's demanded strain rate (1/s), before ``memory``; default:
        1e-4 per time step.
    memory : float
        Fraction in [0, 1) of the last servo velocity (strain rate) kept in the next
        (0: the plain PFC rule; YADE's TriaxialStressController: 0.8 with ``gain`` 0.75).
    friction, wall_friction : float, optional
        Coulomb coefficients used during this record instead of the material's
        grain-grain and grain-wall ones (>= 0; None: the material's). A stage of a
        lab test (consolidation without friction, then loading with it) is a
        Control like any other, so a resumed run replays it.

    Examples
    --------
    >>> Control(wall_stress={"y+": 1e5}).wall_stress
    {'y+': 100000.0}
    >>> Control(cell_stress={"x": 0.0})
    Traceback (most recent call last):
    ...
    ValueError: Control: cell_stress['x'] must be > 0 (a compressive stress, Pa), got 0.0
    """

    n_steps: int | None = None
    wall_velocity: Mapping[str, float] = field(default_factory=dict)
    wall_stress: Mapping[str, float] = field(default_factory=dict)
    strain_rate: Mapping[str, float] = field(default_factory=dict)
    cell_stress: Mapping[str, float] = field(default_factory=dict)
    gain: float = 0.5
    max_wall_velocity: float | None = None
    max_strain_rate: float | None = None
    memory: float = 0.0
    friction: float | None = None
    wall_friction: float | None = None

    def __post_init__(self) -> None:
        n = self.n_steps
        if n is not None and (isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1):
            raise ValueError(f"Control: n_steps must be an integer >= 1, got {n!r}")
        wv = _mapping("wall_velocity", self.wall_velocity, FACES)
        ws = _mapping("wall_stress", self.wall_stress, FACES)
        sr = _mapping("strain_rate", self.strain_rate, _AXES)
        cs = _mapping("cell_stress", self.cell_stress, _AXES)
        for name, targets in (("wall_stress", ws), ("cell_stress", cs)):
            for key, value in targets.items():
                if value <= 0:
                    raise ValueError(f"Control: {name}[{key!r}] must be > 0 (a compressive stress, Pa), got {value!r}")
        both = sorted(set(wv) & set(ws))
        if both:
            raise ValueError(f"Control: face {both[0]} has both a wall_velocity and a wall_stress; give one")
        both = sorted(set(sr) & set(cs))
        if both:
            raise ValueError(f"Control: axis {both[0]} has both a strain_rate and a cell_stress; give one")
        if isinstance(self.gain, bool) or not isinstance(self.gain, (int, float, np.integer, np.floating)) or \
                not (0 < self.gain <= 1):
            raise ValueError(f"Control: gain must be in (0, 1], got {self.gain!r}")
        if isinstance(self.memory, bool) or not isinstance(self.memory, (int, float, np.integer, np.floating)) or \
                not (0 <= self.memory < 1):
            raise ValueError(f"Control: memory must be in [0, 1), got {self.memory!r}")
        for name in ("friction", "wall_friction"):
            value = getattr(self, name)
            if value is None:
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) or \
                    not math.isfinite(value) or value < 0:
                raise ValueError(f"Control: {name} must be a finite number >= 0 (or None: the material's), "
                                 f"got {value!r}")
            object.__setattr__(self, name, float(value))
        for name, value in (("n_steps", None if n is None else int(n)), ("wall_velocity", wv), ("wall_stress", ws),
                            ("strain_rate", sr), ("cell_stress", cs), ("gain", float(self.gain)),
                            ("max_wall_velocity", _positive("max_wall_velocity", self.max_wall_velocity)),
                            ("max_strain_rate", _positive("max_strain_rate", self.max_strain_rate)),
                            ("memory", float(self.memory))):
            object.__setattr__(self, name, value)

    def check_box(self, periodic: np.ndarray) -> None:
        """Refuse faces on periodic axes and cell axes that are wall axes (one line naming them)."""
        dim = len(periodic)
        for name in ("wall_velocity", "wall_stress"):
            for face in getattr(self, name):
                k = FACES[face][0]
                if k >= dim:
                    raise ValueError(f"Control: {name} names face {face}, which a {dim}D box does not have")
                if periodic[k]:
                    raise ValueError(f"Control: {name} names face {face} on the periodic axis {'xyz'[k]}; "
                                     f"use strain_rate / cell_stress there")
        for name in ("strain_rate", "cell_stress"):
            for axis in getattr(self, name):
                k = _AXES[axis]
                if k >= dim:
                    raise ValueError(f"Control: {name} names axis {axis}, which a {dim}D box does not have")
                if not periodic[k]:
                    raise ValueError(f"Control: {name} names the wall axis {axis}; use wall_velocity / wall_stress")

    def kernel_form(self, dim: int) -> tuple[np.ndarray, ...]:
        """``(wmode (d,2), wtarget (d,2), wvel_prescribed (d,2), cmode (d,), ctarget (d,), crate (d,))``."""
        wmode = np.zeros((dim, 2), np.int64)
        wtarget = np.zeros((dim, 2))
        wvel = np.zeros((dim, 2))
        for face, u in self.wall_velocity.items():
            k, s = FACES[face]
            wmode[k, s] = 1
            wvel[k, s] = u
        for face, sig in self.wall_stress.items():
            k, s = FACES[face]
            wmode[k, s] = 2
            wtarget[k, s] = sig
        cmode = np.zeros(dim, np.int64)
        ctarget = np.zeros(dim)
        crate = np.zeros(dim)
        for axis, rate in self.strain_rate.items():
            cmode[_AXES[axis]] = 1
            crate[_AXES[axis]] = rate
        for axis, sig in self.cell_stress.items():
            cmode[_AXES[axis]] = 2
            ctarget[_AXES[axis]] = sig
        return wmode, wtarget, wvel, cmode, ctarget, crate
