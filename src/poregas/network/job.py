"""``poregas network`` as a job: a validated configuration in, a pack's pore network out.

:class:`NetworkConfig` holds the command's options under the command line's
own names (``packing``, ``sub_box``, ``tessellation``, ``contact_gap``) and
refuses, on construction, every value the command refuses, with one-line
messages naming the option (``--contact-gap: must be a number >= 0, got -1``).
What needs the pack itself (the file, the sub-box rule of
:meth:`~poregas.packing.Packing.check_sub_box`) is checked by
:meth:`NetworkConfig.load_packing` before any work. :func:`network_job` is a
plain module-level function of the configuration, so
``functools.partial(network_job, config)`` pickles and gives in a worker
process the network it gives here; it writes no file and prints nothing
(besides an optional progress bar). The command line's ``write`` turns the
:class:`NetworkJobResult` into the command's files.
"""

from __future__ import annotations

import os
import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from ..packing.job import _choice, _finite, _nonneg, option_fields
from ..packing.packing import Packing
from .extract import DEFAULT_CONTACT_GAP, TESSELLATIONS, extract_network
from .network import PoreNetwork
from .tessellation import TessellationError

__all__ = ["NetworkConfig", "NetworkJobResult", "network_job", "packing_path", "read_sub_box_packing",
           "sub_box_option"]


def sub_box_option(value: Any) -> tuple[float, ...] | None:
    """``--sub-box`` as a tuple of finite floats (None stays None); its count is checked against the pack later.

    Raises
    ------
    TypeError, ValueError
        Not a list of finite numbers, or an empty one; the message names ``--sub-box``.
    """
    if value is None:
        return None
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__"):
        raise TypeError(f"--sub-box: must be a list of numbers, got {type(value).__name__} {value!r}")
    if len(value) == 0:
        raise ValueError("--sub-box: must list XMIN XMAX YMIN YMAX [ZMIN ZMAX]")
    return tuple(_finite("sub_box", v) for v in value)


def packing_path(value: Any) -> str:
    """The ``PACKING`` argument as a string (a path-like becomes its string); TypeError naming it otherwise."""
    if isinstance(value, os.PathLike):
        value = os.fspath(value)
    if not isinstance(value, str) or not value:
        raise TypeError(f"PACKING: must be a file name, got {type(value).__name__} {value!r}")
    return value


def read_sub_box_packing(path: str, sub_box: tuple[float, ...] | None) -> Packing:
    """Read the packing file of a network or drain job and apply the one sub-box rule to ``sub_box``.

    A finite pack needs a sub-box inside the hull of its centres (the message
    suggests one); a periodic pack's sub-box must intersect its cell. Cost: one
    read of the file.

    Raises
    ------
    ValueError
        A missing file (``PATH: no such file``), a bad file (its line named)
        or a sub-box the rule refuses (``PATH: --sub-box ...``).
    OSError
        A file that exists but cannot be read.
    """
    from ..packing import read_packing

    try:
        pack = read_packing(path)
    except FileNotFoundError:
        raise ValueError(f"packing file not found: {path}") from None
    try:
        pack.check_sub_box(None if sub_box is None else list(sub_box), "--sub-box")
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None
    return pack


@dataclass(frozen=True)
class NetworkConfig:
    """The options of ``poregas network``, validated as the command validates them.

    Attributes
    ----------
    packing : str
        The packing file (``.xyzr`` text or ``.npz``); read where the job runs.
    sub_box : tuple of float, optional
        ``XMIN XMAX YMIN YMAX [ZMIN ZMAX]``: a finite network of the cells whose
        centroids lie in it; None: the pack's periodic (infinite-acting) network.
    tessellation : {"delaunay", "regular"}
        Plain Delaunay of the centres (the paper) or the regular (power) tessellation.
    contact_gap : float
        Grain pairs closer than this gap (a fraction of R_avg) are contacts.

    Raises
    ------
    TypeError, ValueError
        On construction, for a value ``poregas network`` refuses; the one-line
        message names the command-line option.

    Examples
    --------
    >>> NetworkConfig("pack.xyzr", sub_box=[0, 4, 0, 4, 0, 4]).sub_box
    (0.0, 4.0, 0.0, 4.0, 0.0, 4.0)
    >>> NetworkConfig("pack.xyzr", tessellation="voronoi")
    Traceback (most recent call last):
    ...
    ValueError: --tessellation: must be one of delaunay, regular, got 'voronoi'
    """

    packing: str
    sub_box: tuple[float, ...] | None = None
    tessellation: str = "delaunay"
    contact_gap: float = DEFAULT_CONTACT_GAP

    def __post_init__(self) -> None:
        object.__setattr__(self, "packing", packing_path(self.packing))
        object.__setattr__(self, "sub_box", sub_box_option(self.sub_box))
        object.__setattr__(self, "tessellation", _choice("tessellation", self.tessellation, TESSELLATIONS))
        object.__setattr__(self, "contact_gap", _nonneg("contact_gap", self.contact_gap))

    @classmethod
    def from_options(cls, options: Mapping[str, Any] | object) -> NetworkConfig:
        """A configuration from a mapping of option names (unknown ones refused), or an object's attributes.

        See :meth:`poregas.packing.job.PackConfig.from_options`.
        """
        return cls(**option_fields(cls, options, "network"))

    def load_packing(self) -> Packing:
        """The pack of ``packing``, its sub-box checked (:func:`read_sub_box_packing`); cost: one read."""
        return read_sub_box_packing(self.packing, self.sub_box)


@dataclass
class NetworkJobResult:
    """What :func:`network_job` makes: the configuration, the pack, its network and the extraction time.

    Attributes
    ----------
    config : NetworkConfig
    packing : Packing
    network : PoreNetwork
    seconds : float
        Wall time of the extraction (the only value that differs between runs).
    """

    config: NetworkConfig
    packing: Packing
    network: PoreNetwork
    seconds: float

    def summary(self) -> dict:
        """The keys and values of ``network.json``: :meth:`PoreNetwork.summary`, ``packing``, ``sub_box``, ``seconds``."""
        sub_box = None if self.config.sub_box is None else list(self.config.sub_box)
        return self.network.summary() | {"packing": self.config.packing, "sub_box": sub_box, "seconds": self.seconds}


def network_job(config: NetworkConfig | Mapping[str, Any], *, packing: Packing | None = None,
                progress: bool = False) -> NetworkJobResult:
    """Extract the network that ``poregas network`` would extract for these options.

    A pure function of ``config`` apart from :attr:`NetworkJobResult.seconds`
    (the same configuration gives the same network bit for bit, in any process
    and for any numba thread count); it writes no file and prints nothing, so
    ``functools.partial(network_job, config)`` can be sent to a worker process.

    Parameters
    ----------
    config : NetworkConfig or mapping
        The options; a mapping is validated by :meth:`NetworkConfig.from_options`.
    packing : Packing, optional
        The pack :meth:`NetworkConfig.load_packing` already read (spares a
        second read); None: read it here.
    progress : bool
        Show the extraction's progress bar.

    Returns
    -------
    NetworkJobResult

    Raises
    ------
    TypeError, ValueError
        A configuration or file ``poregas network`` refuses, in one line naming
        the file or the option; a pack that cannot be tessellated
        (``PATH: ...``).

    Notes
    -----
    Cost: one :func:`~poregas.network.extract_network` (about 1 s per 1,000
    grains in 3D, after the first run's compilation).
    """
    if not isinstance(config, NetworkConfig):
        config = NetworkConfig.from_options(config)
    pack = config.load_packing() if packing is None else packing
    t0 = time.perf_counter()
    try:
        net = extract_network(pack, sub_box=None if config.sub_box is None else list(config.sub_box),
                              tessellation=config.tessellation, contact_gap=config.contact_gap, progress=progress)
    except TessellationError as exc:
        raise TessellationError(f"{config.packing}: {exc}") from None
    return NetworkJobResult(config, pack, net, time.perf_counter() - t0)
