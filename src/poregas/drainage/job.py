"""``poregas drain`` as a job: a validated configuration in, a pack's network and its drainage out.

:class:`DrainConfig` holds the command's options under the command line's own
names (``packing``, ``sources``, ``seed``, ``dc``, ``no_rings``,
``c_irreducible``, ``sub_box``, ``inlet``, ``outlet``, ``tessellation``,
``contact_gap``) and refuses, on construction, every value the command
refuses, with one-line messages naming the option. What needs the pack (the
file, the sub-box rule, faces a periodic or 2D network lacks) is checked by
:meth:`DrainConfig.load_packing` before any work. :func:`drain_job` networks
the pack (:func:`~poregas.network.extract_network`) and drains it
(:func:`~poregas.drainage.drain`): from ``sources`` random pores of a periodic
network, from the ``inlet`` face to the ``outlet`` face of a finite one. It
is a plain module-level function, so ``functools.partial(drain_job, config)``
pickles and gives in a worker process the result it gives here; it writes no
file and prints nothing (the drainage's warnings are kept in
:attr:`DrainJobResult.warnings`).
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..network.job import packing_path, read_sub_box_packing, sub_box_option
from ..packing.box import FACES
from ..packing.job import _choice, _int_at_least, _nonneg, _positive, option_fields
from ..packing.packing import Packing
from .quasistatic import drain
from .result import DrainageResult

if TYPE_CHECKING:
    from ..network import PoreNetwork

__all__ = ["DrainConfig", "DrainJobResult", "drain_job"]

#: Face names of ``--inlet`` / ``--outlet`` (z- and z+ in 3D only).
_FACES = tuple(FACES)


def _flag(name: str, value: Any) -> bool:
    """A switch (``--no-rings``) as a bool; TypeError naming the option otherwise."""
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"--{name.replace('_', '-')}: must be true or false, got {type(value).__name__} {value!r}")
    return bool(value)


def _option_message(text: str) -> str:
    """A drainage message with its parameters named as the command's options (``dc = 3`` -> ``--dc 3``)."""
    text = text.replace("drain: dc = ", "drain: --dc ", 1).replace("use dc <=", "use --dc <=")
    return text.replace("c_irreducible = ", "--c-irreducible ")


@dataclass(frozen=True)
class DrainConfig:
    """The options of ``poregas drain``, validated as the command validates them.

    Attributes
    ----------
    packing : str
        The packing file; read where the job runs.
    sources : int
        Random gas source pores of a periodic network, >= 1 (a finite network
        is entered through ``inlet`` instead).
    seed : int
        Seed of the source choice, >= 0.
    dc : float
        Curvature step, >= 0; 0: one row per drainage curvature.
    no_rings : bool
        Connect water through throats only (no pendular rings).
    c_irreducible : float, optional
        Curvature (in 1/R_avg) at which the irreducible Sw with rings takes the
        ring water; None: the drainage's default (15).
    sub_box : tuple of float, optional
        ``XMIN XMAX YMIN YMAX [ZMIN ZMAX]``: drain the finite network of this
        sub-box (needed for a finite pack).
    inlet, outlet : str, optional
        Faces of a finite network where gas enters and water leaves; None:
        ``x-`` and ``x+``. Refused for a periodic network.
    tessellation : {"delaunay", "regular"}
    contact_gap : float, optional
        Grain gap (a fraction of R_avg) up to which a pair holds a ring or
        bridge; None: the network's default.

    Raises
    ------
    TypeError, ValueError
        On construction, for a value ``poregas drain`` refuses; the one-line
        message names the command-line option.

    Examples
    --------
    >>> DrainConfig("pack.xyzr", sub_box=(0, 5, 0, 5, 0, 5), inlet="y-").outlet is None
    True
    >>> DrainConfig("pack.xyzr", sources=0)
    Traceback (most recent call last):
    ...
    ValueError: --sources: must be >= 1, got 0
    """

    packing: str
    sources: int = 5
    seed: int = 0
    dc: float = 0.05
    no_rings: bool = False
    c_irreducible: float | None = None
    sub_box: tuple[float, ...] | None = None
    inlet: str | None = None
    outlet: str | None = None
    tessellation: str = "delaunay"
    contact_gap: float | None = None

    def __post_init__(self) -> None:
        from ..network.extract import TESSELLATIONS

        values = {
            "packing": packing_path(self.packing),
            "sources": _int_at_least("sources", self.sources, 1),
            "seed": _int_at_least("seed", self.seed, 0, " (seeds are non-negative integers)"),
            "dc": _nonneg("dc", self.dc),
            "no_rings": _flag("no_rings", self.no_rings),
            "c_irreducible": None if self.c_irreducible is None else _positive("c_irreducible", self.c_irreducible),
            "sub_box": sub_box_option(self.sub_box),
            "inlet": None if self.inlet is None else _choice("inlet", self.inlet, _FACES),
            "outlet": None if self.outlet is None else _choice("outlet", self.outlet, _FACES),
            "tessellation": _choice("tessellation", self.tessellation, TESSELLATIONS),
            "contact_gap": None if self.contact_gap is None else _nonneg("contact_gap", self.contact_gap),
        }
        for name, value in values.items():
            object.__setattr__(self, name, value)

    @classmethod
    def from_options(cls, options: Mapping[str, Any] | object) -> DrainConfig:
        """A configuration from a mapping of option names (unknown ones refused), or an object's attributes.

        See :meth:`poregas.packing.job.PackConfig.from_options`.
        """
        return cls(**option_fields(cls, options, "drain"))

    def finite(self, pack: Packing) -> bool:
        """True when the network of ``pack`` is finite (a sub-box, or a pack without a periodic box)."""
        return self.sub_box is not None or not pack.periodic

    def load_packing(self) -> Packing:
        """The pack, its sub-box checked (:func:`~poregas.network.job.read_sub_box_packing`) and the faces it has.

        Raises
        ------
        ValueError
            As :func:`~poregas.network.job.read_sub_box_packing`; ``--inlet`` or
            ``--outlet`` for a periodic network; a z face of a 2D pack.
        """
        pack = read_sub_box_packing(self.packing, self.sub_box)
        if not self.finite(pack) and (self.inlet or self.outlet):
            raise ValueError("--inlet/--outlet need a finite network: give --sub-box (or a finite packing)")
        for option, face in (("--inlet", self.inlet), ("--outlet", self.outlet)):
            if face is not None and face[0] == "z" and pack.dim == 2:
                raise ValueError(f"{self.packing}: {option} {face}: a 2D packing has faces x-, x+, y-, y+ only")
        return pack


@dataclass
class DrainJobResult:
    """What :func:`drain_job` makes: the configuration, the pack, its network, the drainage and its warnings.

    Attributes
    ----------
    config : DrainConfig
    packing : Packing
    network : PoreNetwork
    drainage : DrainageResult
    warnings : list of str
        The drainage's warnings, its parameters named as the command's options
        (e.g. pores that drain beyond ``--c-irreducible``).
    """

    config: DrainConfig
    packing: Packing
    network: PoreNetwork
    drainage: DrainageResult
    warnings: list[str] = field(default_factory=list)

    @property
    def finite(self) -> bool:
        """True for a finite network (drained from a face), False for a periodic one."""
        return self.config.finite(self.packing)

    def summary(self) -> dict:
        """The keys and values of ``summary.json``: :meth:`DrainageResult.summary` plus the pack and options.

        Added keys: ``trask_sorting``, ``mean_radius``, ``porosity`` (of the
        pack), ``tessellation``, ``sources`` (the count drawn, or the inlet
        pores of a finite network), ``seed``, ``dc``.
        """
        res, pack, c = self.drainage, self.packing, self.config
        out = res.summary()
        out.update(trask_sorting=pack.trask_sorting, mean_radius=pack.mean_radius, porosity=pack.porosity,
                   tessellation=c.tessellation, sources=c.sources if not self.finite else int(res.sources.size),
                   seed=c.seed, dc=c.dc)
        return out


def drain_job(config: DrainConfig | Mapping[str, Any], *, packing: Packing | None = None,
              progress: bool = False) -> DrainJobResult:
    """Network and drain the pack as ``poregas drain`` would for these options.

    A pure function of ``config`` (the same configuration gives the same
    network and curve bit for bit, in any process and for any numba thread
    count); it writes no file and prints nothing, so
    ``functools.partial(drain_job, config)`` can be sent to a worker process.

    Parameters
    ----------
    config : DrainConfig or mapping
        The options; a mapping is validated by :meth:`DrainConfig.from_options`.
    packing : Packing, optional
        The pack :meth:`DrainConfig.load_packing` already read (spares a
        second read); None: read and check it here.
    progress : bool
        Show the extraction's and the drainage's progress bars.

    Returns
    -------
    DrainJobResult

    Raises
    ------
    TypeError, ValueError
        A configuration, file or pack ``poregas drain`` refuses (e.g. a ``dc``
        too coarse for the drainage range, named ``--dc``), in one line.

    Notes
    -----
    Cost: one :func:`~poregas.network.extract_network` and one
    :func:`~poregas.drainage.drain` (together about 2 s per 1,000 grains in 3D
    after the first run's compilation).
    """
    from ..network import extract_network

    if not isinstance(config, DrainConfig):
        config = DrainConfig.from_options(config)
    pack = config.load_packing() if packing is None else packing
    kw = {} if config.contact_gap is None else {"contact_gap": config.contact_gap}
    dkw = {} if config.c_irreducible is None else {"c_irreducible": config.c_irreducible}
    sub_box = None if config.sub_box is None else list(config.sub_box)
    rings = not config.no_rings
    try:
        net = extract_network(pack, sub_box=sub_box, tessellation=config.tessellation, progress=progress, **kw)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            if config.finite(pack):
                res = drain(net, inlet=config.inlet or "x-", outlet=config.outlet or "x+", dc=config.dc,
                            rings=rings, progress=progress, **dkw)
            else:
                res = drain(net, sources=config.sources, seed=config.seed, dc=config.dc, rings=rings,
                            progress=progress, **dkw)
    except ValueError as exc:
        raise ValueError(_option_message(str(exc))) from None
    notes = [str(w.message).replace("c_irreducible = ", "--c-irreducible ") for w in caught]
    return DrainJobResult(config, pack, net, res, notes)
