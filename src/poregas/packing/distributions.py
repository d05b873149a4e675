"""Grain-size distributions: monodisperse, truncated normal, lognormal, mixture, tabulated.

Every distribution is a frozen dataclass with ``sample(n, rng)``, ``ppf(q)`` (the
radius at cumulative number fraction ``q``), ``mean`` and ``std``. Parameters are
the *actual* mean and standard deviation of the radius. Sorting can be asked for
instead of ``std``: the Trask coefficient ``S0 = sqrt(d75/d25)`` (number basis)
fixes the spread.

The paper's Table 1 (:data:`TABLE1`) gives each pack's mean radius, standard
deviation and S0. The truncated ``normal`` with a row's mean and std reproduces
its S0 column: the exact quartiles lie within +0.2 % to +2.6 % of the published
S0 over the twelve rows (largest: pack 62, 1.569 against 1.53). The
``lognormal`` with the same mean and std does not: it misses the wide rows by up
to -10.7 % (pack 56, 1.464 against 1.64; -6.6 to -10.7 % for S0 >= 1.53, -3.0 to
-3.6 % at S0 ~1.4). Use ``normal`` to build Table 1's sediments, or give
``sorting`` rather than ``std`` to a lognormal.
"""

from __future__ import annotations

from dataclasses import dataclass
from numbers import Real

import numpy as np
from scipy import optimize, stats

_Q25_Z = stats.norm.ppf(0.75)  # 0.6745: the quartiles of a standard normal


@dataclass(frozen=True)
class Table1Row:
    """One pack of the paper's Table 1 ("Summary of Properties of Different Packings").

    Attributes
    ----------
    packing : int
        The paper's packing number.
    mean_radius, std : float
        Mean and standard deviation of the grain radius (the paper's length unit).
    porosity : float
        Porosity of the pack.
    sorting : float
        Published Trask coefficient ``S0 = sqrt(d75/d25)`` (number basis).
    """

    packing: int
    mean_radius: float
    std: float
    porosity: float
    sorting: float

    def distribution(self) -> TruncatedNormal:
        """The truncated normal with this row's mean and std (reproduces ``sorting`` within 2.6 %)."""
        return TruncatedNormal.from_moments(self.mean_radius, self.std)


#: The twelve rows of the paper's Table 1, in its order.
TABLE1: tuple[Table1Row, ...] = tuple(
    Table1Row(*row)
    for row in (
        (39, 2.19, 0.07, 0.34, 1.02),
        (40, 2.19, 0.07, 0.35, 1.02),
        (41, 2.17, 0.07, 0.38, 1.02),
        (42, 2.19, 0.07, 0.37, 1.02),
        (48, 2.01, 0.66, 0.33, 1.25),
        (49, 2.01, 0.67, 0.34, 1.25),
        (52, 1.85, 0.91, 0.34, 1.42),
        (53, 1.86, 0.89, 0.35, 1.40),
        (56, 1.71, 1.05, 0.31, 1.64),
        (57, 1.71, 1.05, 0.35, 1.62),
        (61, 1.77, 1.00, 0.31, 1.53),
        (62, 1.76, 1.00, 0.35, 1.53),
    )
)


def _rng(seed) -> np.random.Generator:
    return seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)


@dataclass(frozen=True)
class Monodisperse:
    """All grains of one radius."""

    radius: float = 1.0

    @property
    def mean(self) -> float:
        return float(self.radius)

    @property
    def std(self) -> float:
        return 0.0

    def ppf(self, q):
        return np.full_like(np.asarray(q, float), self.radius)

    def sample(self, n: int, rng=None) -> np.ndarray:
        return np.full(int(n), float(self.radius))


@dataclass(frozen=True)
class TruncatedNormal:
    """Normal distribution of radii truncated to ``r >= r_min`` (default 5 % of the mean).

    ``loc`` and ``scale`` are the parent normal's; use :meth:`from_moments` to ask
    for the mean and standard deviation of the truncated distribution itself.
    """

    loc: float
    scale: float
    r_min: float

    @property
    def _dist(self):
        a = (self.r_min - self.loc) / self.scale
        return stats.truncnorm(a, np.inf, loc=self.loc, scale=self.scale)

    @classmethod
    def from_moments(cls, mean: float, std: float, r_min_fraction: float = 0.05) -> TruncatedNormal:
        """The truncated normal whose own mean and standard deviation are ``mean`` and ``std``."""
        r_min = r_min_fraction * mean
        if std / mean > 0.9:
            raise ValueError(
                f"normal: std/mean = {std / mean:.3g} is too wide for a normal truncated at r > 0 "
                "(max 0.9); use distribution='lognormal'"
            )

        def resid(p):
            d = cls(p[0], np.exp(p[1]), r_min)._dist
            return [d.mean() - mean, d.std() - std]

        sol = optimize.fsolve(resid, [mean, np.log(std)], full_output=True)
        loc, log_scale = sol[0]
        out = cls(float(loc), float(np.exp(log_scale)), r_min)
        if not np.allclose(resid(sol[0]), 0, atol=1e-8 * mean):
            raise ValueError(f"normal: cannot match mean {mean} and std {std}")
        return out

    @property
    def mean(self) -> float:
        return float(self._dist.mean())

    @property
    def std(self) -> float:
        return float(self._dist.std())

    def ppf(self, q):
        return self._dist.ppf(q)

    def sample(self, n: int, rng=None) -> np.ndarray:
        return self._dist.ppf(_rng(rng).random(int(n)))


@dataclass(frozen=True)
class Lognormal:
    """Lognormal radii: ``ln r ~ N(mu, sigma)``."""

    mu: float
    sigma: float

    @classmethod
    def from_moments(cls, mean: float, std: float) -> Lognormal:
        """The lognormal with mean ``mean`` and standard deviation ``std`` of the radius."""
        s2 = np.log1p((std / mean) ** 2)
        return cls(float(np.log(mean) - s2 / 2), float(np.sqrt(s2)))

    @property
    def mean(self) -> float:
        return float(np.exp(self.mu + self.sigma**2 / 2))

    @property
    def std(self) -> float:
        return float(self.mean * np.sqrt(np.expm1(self.sigma**2)))

    def ppf(self, q):
        return np.exp(self.mu + self.sigma * stats.norm.ppf(q))

    def sample(self, n: int, rng=None) -> np.ndarray:
        return self.ppf(_rng(rng).random(int(n)))


@dataclass(frozen=True)
class Mixture:
    """A discrete mixture of radii with number fractions (e.g. a bidisperse pack).

    The fractions are weights: they are normalised to sum 1 (``(1, 3)`` is ``(0.25, 0.75)``).
    """

    radii: tuple[float, ...]
    fractions: tuple[float, ...]

    def __post_init__(self) -> None:
        r, f = np.asarray(self.radii, float), np.asarray(self.fractions, float)
        if r.size == 0 or r.shape != f.shape:
            raise ValueError("mixture: need as many fractions as radii (at least one)")
        if np.any(r <= 0) or np.any(f < 0) or f.sum() <= 0:
            raise ValueError("mixture: radii must be > 0 and fractions >= 0 with a positive sum")
        order = np.argsort(r)
        object.__setattr__(self, "radii", tuple(r[order]))
        object.__setattr__(self, "fractions", tuple(f[order] / f.sum()))

    @property
    def mean(self) -> float:
        return float(np.dot(self.radii, self.fractions))

    @property
    def std(self) -> float:
        r, f = np.asarray(self.radii), np.asarray(self.fractions)
        return float(np.sqrt(np.dot(f, (r - self.mean) ** 2)))

    def ppf(self, q):
        cdf = np.cumsum(self.fractions)
        idx = np.searchsorted(cdf, np.asarray(q, float), side="left")
        return np.asarray(self.radii)[np.minimum(idx, len(self.radii) - 1)]

    def sample(self, n: int, rng=None) -> np.ndarray:
        """Exact counts (largest-remainder rounding), shuffled: the fractions hold in every pack."""
        n = int(n)
        f = np.asarray(self.fractions)
        counts = np.floor(f * n).astype(int)
        rest = np.argsort(-(f * n - counts))[: n - counts.sum()]
        counts[rest] += 1
        r = np.repeat(self.radii, counts)
        return _rng(rng).permutation(r)


@dataclass(frozen=True)
class Tabulated:
    """A tabulated cumulative curve (sieve data), interpolated linearly in log radius.

    Parameters
    ----------
    radii : tuple of float
        Increasing radii (sieve openings / 2).
    cdf : tuple of float
        Cumulative fraction finer than each radius, increasing from 0 to 1.
    basis : {"number", "mass"}
        Sieve curves are usually mass fractions; they are converted to a number
        basis (weights ∝ r^-3 over each bin) before sampling.
    """

    radii: tuple[float, ...]
    cdf: tuple[float, ...]
    basis: str = "number"

    def __post_init__(self) -> None:
        r, c = np.asarray(self.radii, float), np.asarray(self.cdf, float)
        if r.size < 2 or r.shape != c.shape:
            raise ValueError("table: need at least two (radius, cumulative fraction) rows")
        if np.any(r <= 0) or np.any(np.diff(r) <= 0):
            raise ValueError("table: radii must be > 0 and strictly increasing")
        if np.any(np.diff(c) < 0) or not np.isclose(c[0], 0) or not np.isclose(c[-1], 1):
            raise ValueError("table: cumulative fractions must rise from 0 to 1")
        if self.basis not in ("number", "mass"):
            raise ValueError(f"table: basis must be 'number' or 'mass', got {self.basis!r}")
        if self.basis == "mass":
            mid = np.sqrt(r[1:] * r[:-1])
            w = np.diff(c) / mid**3
            c = np.concatenate([[0.0], np.cumsum(w) / w.sum()])
        object.__setattr__(self, "radii", tuple(r))
        object.__setattr__(self, "cdf", tuple(c))
        object.__setattr__(self, "basis", "number")

    def ppf(self, q):
        return np.exp(np.interp(np.asarray(q, float), self.cdf, np.log(self.radii)))

    def _moment(self, k: int) -> float:
        q = (np.arange(20000) + 0.5) / 20000
        return float(np.mean(self.ppf(q) ** k))

    @property
    def mean(self) -> float:
        return self._moment(1)

    @property
    def std(self) -> float:
        return float(np.sqrt(max(self._moment(2) - self._moment(1) ** 2, 0.0)))

    def sample(self, n: int, rng=None) -> np.ndarray:
        return self.ppf(_rng(rng).random(int(n)))


def sorting_of(dist) -> float:
    """Trask coefficient ``S0 = sqrt(d75/d25)`` of a distribution (number basis, exact quartiles)."""
    q75, q25 = dist.ppf(0.75), dist.ppf(0.25)
    return float(np.sqrt(q75 / q25))


def _std_for_sorting(kind: str, mean: float, sorting: float) -> float:
    if sorting < 1:
        raise ValueError(f"sorting: the Trask coefficient S0 = sqrt(d75/d25) is >= 1, got {sorting}")
    if sorting == 1:
        return 0.0
    build = TruncatedNormal.from_moments if kind == "normal" else Lognormal.from_moments
    # S0 grows monotonically with std/mean: solve on the coefficient of variation.
    hi = 0.9 if kind == "normal" else 5.0
    f = lambda cv: sorting_of(build(mean, cv * mean)) - sorting  # noqa: E731
    if f(hi - 1e-9) < 0:
        raise ValueError(f"sorting: S0 = {sorting} is wider than a {kind} distribution can give here")
    return float(optimize.brentq(f, 1e-6, hi - 1e-9, xtol=1e-12) * mean)


def make_distribution(
    kind: str = "mono",
    *,
    mean_radius: float = 1.0,
    std: float | None = None,
    sorting: float | None = None,
    radii=None,
    fractions=None,
    cdf=None,
    basis: str = "number",
):
    """Build a grain-size distribution by name.

    Parameters
    ----------
    kind : {"mono", "normal", "lognormal", "mixture", "table"}
    mean_radius : float
        Mean grain radius (mono: the radius).
    std : float, optional
        Standard deviation of the radius (normal, lognormal).
    sorting : float, optional
        Target Trask coefficient S0 instead of ``std`` (normal, lognormal).
    radii, fractions : sequences, optional
        Mixture components and their number fractions.
    radii, cdf, basis : optional
        Table rows: radius and cumulative fraction finer (``basis`` "number" or "mass").

    Returns
    -------
    distribution
        An object with ``sample(n, rng)``, ``ppf(q)``, ``mean`` and ``std``.

    Examples
    --------
    >>> d = make_distribution("lognormal", mean_radius=1.0, std=0.3)
    >>> round(d.mean, 6), round(d.std, 6)
    (1.0, 0.3)
    """
    if not isinstance(kind, str):
        raise TypeError(f"distribution kind must be a name (str), got {type(kind).__name__} {kind!r}")
    for name, value in (("mean_radius", mean_radius), ("std", std), ("sorting", sorting)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, Real)):
            raise TypeError(f"{name} must be a number, got {type(value).__name__} {value!r}")
    if not np.isfinite(mean_radius) or mean_radius <= 0:
        raise ValueError(f"mean_radius must be > 0, got {mean_radius}")
    if kind == "mono":
        if std not in (None, 0, 0.0) or sorting not in (None, 1, 1.0):
            raise ValueError("mono: a monodisperse pack has std = 0 and sorting 1; use normal or lognormal")
        return Monodisperse(mean_radius)
    if kind in ("normal", "lognormal"):
        if (std is None) == (sorting is None):
            raise ValueError(f"{kind}: give exactly one of std or sorting")
        if sorting is not None:
            std = _std_for_sorting(kind, mean_radius, float(sorting))
        if std < 0 or not np.isfinite(std):
            raise ValueError(f"{kind}: std must be >= 0, got {std}")
        if std == 0:
            return Monodisperse(mean_radius)
        if kind == "normal":
            return TruncatedNormal.from_moments(mean_radius, std)
        return Lognormal.from_moments(mean_radius, std)
    if kind == "mixture":
        if radii is None or fractions is None:
            raise ValueError("mixture: give radii and fractions")
        return Mixture(tuple(radii), tuple(fractions))
    if kind == "table":
        if radii is None or cdf is None:
            raise ValueError("table: give radii and cdf")
        return Tabulated(tuple(radii), tuple(cdf), basis)
    raise ValueError(f"unknown distribution {kind!r}; choose mono, normal, lognormal, mixture or table")
