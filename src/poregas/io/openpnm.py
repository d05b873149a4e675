"""A pore network as a file OpenPNM 3 loads with its own API (no OpenPNM import here).

The file is an ``.npz`` of the arrays of :meth:`PoreNetwork.to_openpnm
<poregas.network.PoreNetwork.to_openpnm>`, named as OpenPNM names them
(``pore.coords``, ``throat.conns``, ``pore.volume``, ``throat.diameter``, ...,
the labels ``pore.all``, ``pore.xmin`` ...). OpenPNM 3 keeps a network as
exactly such a dict of numpy arrays, so it loads in two lines::

    import numpy as np, openpnm as op
    d = np.load("openpnm.npz")
    pn = op.network.Network(conns=d["throat.conns"], coords=d["pore.coords"])
    pn.update(d)

Why ``.npz`` and not a format OpenPNM reads from a file: OpenPNM 3 writes
VTK and XDMF but reads neither; of its readers, CSV goes through pandas (text
round-off, vectors split into ``[0] [1] [2]`` columns), the PoreSpy one
unpickles (unsafe to open from others) and the rest are other codes' formats.
An ``.npz`` keeps every float64, bool and int64 exactly, loads with numpy
alone and needs nothing from OpenPNM on this side.
"""

from __future__ import annotations

import io
import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .files import atomic_write

if TYPE_CHECKING:
    from ..network import PoreNetwork

__all__ = ["read_openpnm", "write_openpnm"]


def write_openpnm(path: str | os.PathLike, net: PoreNetwork, *, inlet: str | None = None,
                  outlet: str | None = None) -> Path:
    """Write ``net`` as an OpenPNM ``.npz`` (module docstring: what it holds and how OpenPNM loads it).

    Parameters
    ----------
    path : path-like
        Destination, conventionally ``openpnm.npz``; written atomically
        (uncompressed).
    net : PoreNetwork
        Periodic or finite, 2D (z = 0) or 3D.
    inlet, outlet : str, optional
        Finite networks: box faces (``"x-"``, ...) also labelled ``pore.inlet``
        and ``pore.outlet``.

    Returns
    -------
    Path

    Raises
    ------
    ValueError
        An inlet or outlet face the network lacks (as :meth:`PoreNetwork.to_openpnm`).

    Notes
    -----
    O(Np + Nt) time; the file is about 90 bytes a pore and 60 a throat.

    Examples
    --------
    >>> import tempfile, os
    >>> from poregas.drainage.testing import cubic_lattice
    >>> net = cubic_lattice(3, seed=0)
    >>> d = read_openpnm(write_openpnm(os.path.join(tempfile.mkdtemp(), "openpnm.npz"), net))
    >>> conns = d["throat.conns"]
    >>> d["pore.coords"].shape == (net.n_pores, 3), bool((conns[:, 0] < conns[:, 1]).all())
    (True, True)
    """
    arrays = net.to_openpnm(inlet=inlet, outlet=outlet)
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return atomic_write(path, buf.getvalue())


def read_openpnm(path: str | os.PathLike) -> dict[str, np.ndarray]:
    """The arrays of an OpenPNM ``.npz`` (:func:`write_openpnm`) as a dict, with numpy alone.

    Parameters
    ----------
    path : path-like

    Returns
    -------
    dict of str -> ndarray
        ``pore.*`` and ``throat.*`` arrays.

    Raises
    ------
    ValueError
        For a file that is not an ``.npz`` holding ``pore.coords`` ``(Np, 3)``
        and integer ``throat.conns`` ``(Nt, 2)`` within ``0..Np-1``, or whose
        other arrays do not have Np or Nt rows (the message names the array).
    """
    try:
        with np.load(path, allow_pickle=False) as z:
            d = {k: z[k] for k in z.files}
    except (OSError, ValueError) as exc:
        raise ValueError(f"{path}: not an OpenPNM .npz file ({exc})") from None
    for key in ("pore.coords", "throat.conns"):
        if key not in d:
            raise ValueError(f"{path}: no {key!r} array (an OpenPNM network needs pore.coords and throat.conns)")
    coords, conns = d["pore.coords"], d["throat.conns"]
    if coords.ndim != 2 or coords.shape[1] != 3:
        raise ValueError(f"{path}: 'pore.coords' has shape {coords.shape}, expected (Np, 3)")
    if conns.ndim != 2 or conns.shape[1] != 2 or not np.issubdtype(conns.dtype, np.integer):
        raise ValueError(f"{path}: 'throat.conns' must be integers of shape (Nt, 2), got {conns.dtype} {conns.shape}")
    if conns.size and (conns.min() < 0 or conns.max() >= coords.shape[0]):
        raise ValueError(f"{path}: 'throat.conns' indexes pores 0..{coords.shape[0] - 1}, "
                         f"got {int(conns.min())}..{int(conns.max())}")
    rows = {"pore": coords.shape[0], "throat": conns.shape[0]}
    for key, value in d.items():
        element = key.split(".", 1)[0]
        if element not in rows or value.ndim < 1 or value.shape[0] != rows[element]:
            raise ValueError(f"{path}: {key!r} has shape {value.shape}; OpenPNM arrays are 'pore.*' with "
                             f"{rows['pore']} rows or 'throat.*' with {rows['throat']}")
    return d
