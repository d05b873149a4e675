"""What a ``generate_packing`` request is checked against before any work: argument types and ranges, memory.

Every check names the parameter it refuses, so the library and the command
line (which maps the names to options) say the same thing.
"""

from __future__ import annotations

import math
from numbers import Integral, Real
from typing import Any

import numpy as np

from ..machine import machine_memory

#: Peak memory per grain above the interpreter, with a margin: measured 1.06 kB (equal spheres) and 0.80 kB
#: (normal std/mean 0.5) at 10^4 grains, 1.10 kB and 0.81 kB at 10^5 (``benchmarks/bench_packing.py --memory N``).
_BYTES_PER_GRAIN = 2048
_BYTES_FIXED = 256 * 2**20  # the interpreter, numpy, scipy and the compiled kernels


def memory_estimate(n: int) -> int:
    """Peak memory in bytes that :func:`generate_packing` needs for ``n`` grains (with a margin).

    2 kB per grain (1.8 times the 1.10 kB measured for 10^5 equal spheres, the
    largest of the measured cases) plus 256 MB for the interpreter and the
    kernels; a 2D pack needs less. Costs nothing.
    """
    return _BYTES_FIXED + _BYTES_PER_GRAIN * int(n)


def check_memory(n: int, *, name: str = "n") -> None:
    """Refuse (``ValueError`` naming ``name``) a pack whose memory estimate exceeds the machine's memory."""
    need, have = memory_estimate(n), machine_memory()
    if have is not None and need > have:
        raise ValueError(
            f"{name} = {n}: a pack of {n:,} grains needs about {need / 2**30:.1f} GiB, more than this machine's "
            f"{have / 2**30:.1f} GiB of memory; use at most about {(have - _BYTES_FIXED) // _BYTES_PER_GRAIN:,} grains"
        )


def _is_real(value: Any) -> bool:
    return isinstance(value, Real) and not isinstance(value, bool)


def _check_real(
    name: str, value: Any, *, low: float, inclusive: bool, high: float | None = None, optional: bool = False
) -> None:
    """A finite real number in ``(low, high)`` (``[low, high)`` if ``inclusive``), else TypeError/ValueError."""
    if value is None and optional:
        return
    if not _is_real(value):
        raise TypeError(f"{name} must be a number, got {type(value).__name__} {value!r}")
    v = float(value)
    ok = math.isfinite(v) and (v >= low if inclusive else v > low) and (high is None or v < high)
    if not ok:
        what = f"{'>=' if inclusive else '>'} {low:g}" + ("" if high is None else f" and < {high:g}")
        raise ValueError(f"{name} must be finite and {what}, got {value!r}")


def _check_int(name: str, value: Any, *, low: int, optional: bool = False) -> None:
    if value is None and optional:
        return
    if isinstance(value, bool) or not _is_real(value):
        raise TypeError(f"{name} must be an integer, got {type(value).__name__} {value!r}")
    if not isinstance(value, Integral):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    if value < low:
        raise ValueError(f"{name} must be >= {low}, got {value}")


def check_arguments(
    n,
    mean_radius,
    std,
    sorting,
    dim,
    seed,
    porosity,
    target_fraction,
    force_tol,
    overlap_tol,
    max_steps,
    distribution_options,
    progress,
) -> float | None:
    """Type and range of every scalar argument of :func:`generate_packing`; returns the target fraction."""
    _check_int("n", n, low=1, optional=True)
    if dim not in (2, 3) or isinstance(dim, bool) or not isinstance(dim, Integral):
        raise ValueError(f"dim must be 2 or 3, got {dim!r}")
    _check_real("mean_radius", mean_radius, low=0.0, inclusive=False)
    _check_real("std", std, low=0.0, inclusive=True, optional=True)
    _check_real("sorting", sorting, low=1.0, inclusive=True, optional=True)
    if seed is not None and not isinstance(seed, np.random.Generator):
        if isinstance(seed, bool) or not isinstance(seed, Integral):
            raise TypeError(
                f"seed must be an integer >= 0, a numpy Generator or None, got {type(seed).__name__} {seed!r}"
            )
        if seed < 0:
            raise ValueError(f"seed must be >= 0, got {seed}")
    _check_real("porosity", porosity, low=0.0, inclusive=False, high=1.0, optional=True)
    _check_real("target_fraction", target_fraction, low=0.0, inclusive=False, high=1.0, optional=True)
    if porosity is not None and target_fraction is not None:
        raise ValueError("give porosity or target_fraction (= 1 - porosity), not both")
    _check_real("force_tol", force_tol, low=0.0, inclusive=False)
    _check_real("overlap_tol", overlap_tol, low=0.0, inclusive=False)
    _check_int("max_steps", max_steps, low=1)
    if distribution_options is not None and not isinstance(distribution_options, dict):
        raise TypeError(f"distribution_options must be a dict, got {type(distribution_options).__name__}")
    if not isinstance(progress, (bool, np.bool_)):
        raise TypeError(f"progress must be True or False, got {progress!r}")
    if porosity is not None:
        return 1.0 - float(porosity)
    return None if target_fraction is None else float(target_fraction)


#: The generator's methods: frictionless jamming (FIRE) or frictional DEM compaction.
METHODS = ("jam", "dem")


def check_method(method: Any, friction: Any, target: float | None) -> None:
    """``method`` one of :data:`METHODS`; ``friction`` (a number >= 0) given with ``"dem"`` only, not with a target."""
    if not isinstance(method, str) or method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    if method != "dem":
        if friction is not None:
            raise ValueError("friction applies to method='dem' only (the jammed pack is frictionless); remove it")
        return
    if friction is None:
        raise ValueError("method='dem' needs friction (the grain friction coefficient, >= 0)")
    _check_real("friction", friction, low=0.0, inclusive=True)
    if target is not None:
        raise ValueError("method='dem' makes its own porosity (set by friction); do not give porosity/target_fraction")


def as_aspect(aspect: Any, dim: int) -> np.ndarray | None:
    """The relative box lengths ``aspect`` (None: a cube) as ``dim`` finite floats > 0; refused naming ``aspect``.

    A cube's aspect (all lengths equal) is returned as None, so it gives the cube's pack bit for bit. O(dim).
    """
    if aspect is None:
        return None
    try:
        a = np.asarray(aspect, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise TypeError(f"aspect must be {dim} numbers (relative box lengths), got {aspect!r}") from None
    if a.size != dim or not np.all(np.isfinite(a)) or np.any(a <= 0):
        raise ValueError(
            f"aspect must be {dim} finite numbers > 0 (relative box lengths, one per axis), got {aspect!r}"
        )
    return None if np.all(a == a[0]) else a


def as_radii(radii: Any) -> np.ndarray:
    try:
        r = np.asarray(radii, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise TypeError(f"radii must be an array of numbers, got {type(radii).__name__}") from None
    if r.size < 1:
        raise ValueError("radii: need at least one radius")
    if not np.all(np.isfinite(r)) or np.any(r <= 0):
        bad = int(np.flatnonzero(~np.isfinite(r) | (r <= 0))[0])
        raise ValueError(f"radii must be finite and > 0 (radii[{bad}] = {r[bad]})")
    return r
