"""``Packing`` as a result file: its record for :func:`poregas.io.save_result` / ``load_result``.

The text form (``.xyzr``, :func:`poregas.packing.write_packing`) stays the
packing's exchange format; a result file keeps the whole :class:`~poregas.packing.Box`
(per-axis periodic flags and origin, which the text form cannot hold). The
``.npz`` of :func:`~poregas.packing.write_packing` (arrays ``centers``,
``radii``, ``box``) reads as a legacy packing file.
"""

from __future__ import annotations

import numpy as np

from ..packing.box import Box
from ..packing.packing import Packing
from .results import register_result


def packing_record(pack: Packing) -> tuple[dict, dict[str, np.ndarray]]:
    """The box as JSON; centres and radii as arrays."""
    return {"box": pack.box.to_dict()}, {"centers": pack.centers, "radii": pack.radii}


def packing_from_record(meta: dict, arrays: dict, version: int) -> Packing:
    """Inverse of :func:`packing_record` (the grains are checked as on construction)."""
    return Packing(arrays["centers"], arrays["radii"], Box.from_dict(meta["box"]))


def packing_from_legacy(z) -> Packing | None:
    """A ``write_packing`` ``.npz`` (``centers``, ``radii``, ``box``: lengths, empty for a finite pack)."""
    if set(z.files) != {"centers", "radii", "box"}:
        return None
    box = np.asarray(z["box"], float)
    if box.size == 0:
        return Packing.finite(z["centers"], z["radii"])
    return Packing(z["centers"], z["radii"], Box(box, periodic=True))


register_result(Packing, kind="packing", version=1, to_record=packing_record, from_record=packing_from_record,
                legacy=packing_from_legacy)
