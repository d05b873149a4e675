"""Checkpoint files of a PQS run: the state after each finished curvature step.

One ``.npz`` holds the arrays (``phi``, ``trap_kappa``, snapshots) and a JSON
``state`` entry (curve rows, schedule position, the run's fingerprint). It is
written atomically, so a run killed while writing keeps the previous step.
"""

from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np

from poregas.io.files import atomic_write


def run_fingerprint(params: dict, dkappa: float, grid: dict, psi: np.ndarray, snapshot_every: int | None,
                    seed: np.ndarray | None) -> str:
    """The JSON text that identifies a run: a checkpoint is resumed only by the run that wrote it."""
    h = {"params": params, "dkappa": dkappa, "grid": grid, "psi": float(np.round(psi.sum(), 6)),
         "snapshot_every": snapshot_every, "seed": None if seed is None else int(seed.sum())}
    return json.dumps(h, sort_keys=True)


def write_checkpoint(path: Path, state: dict, arrays: dict[str, np.ndarray]) -> None:
    """Write ``arrays`` and the JSON-able ``state`` (which holds ``fingerprint``) to ``path``."""
    buf = io.BytesIO()
    np.savez(buf, state=np.array(json.dumps(state)), **arrays)
    atomic_write(path, buf.getvalue())


def read_checkpoint(path: Path, fingerprint: str) -> tuple[dict, dict[str, np.ndarray]] | None:
    """``(state, arrays)`` of the checkpoint at ``path``, or None if there is none.

    Raises
    ------
    ValueError
        If the checkpoint belongs to a run with another fingerprint.
    """
    if not path.exists():
        return None
    with np.load(path, allow_pickle=False) as z:
        state = json.loads(str(z["state"]))
        if state["fingerprint"] != fingerprint:
            raise ValueError(f"PQS: checkpoint {path} belongs to a run with different parameters; "
                             "use another checkpoint_dir or delete it")
        arrays = {k: z[k].copy() for k in z.files if k != "state"}
    return state, arrays
