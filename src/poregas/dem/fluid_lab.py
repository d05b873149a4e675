"""What the coupled DEM-fluid lab tests share: the consolidated sample, the summary keys, the VTK frames.

* :func:`consolidate`: a dry DEM assembly brought to a confining stress by the
  servo boundaries (periodic cell axes and/or the upper wall), run until it is
  at rest (unbalanced force and stress error below a tolerance); the grains
  and box it ends in are the sample of the test.
* :func:`walled_sample`: a periodic pack with rigid walls on one axis
  enclosing it (the lateral axes stay periodic), its lower wall at 0.
* :func:`fluid_summary`: the keys every fluid test writes (``mass_balance_error,
  n_grains, n_domains, steps, seconds, pressure_update``).
* :class:`FluidFrames`: VTK frames of the fluid domains (one point a domain at
  its centroid, with its pressure and pore volume) and of the grains, as
  ``.pvd`` time series (:class:`poregas.io.vtk.VTKSeries`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..packing.box import Box
from ..packing.packing import Packing
from .control import Control
from .simulation import DEMSimulation

__all__ = ["FluidFrames", "ValueSchedule", "consolidate", "fluid_summary", "walled_sample"]


def walled_sample(pack: Packing, axis: int) -> Packing:
    """The grains of a periodic ``pack`` between rigid walls on ``axis`` just enclosing them (lower wall at 0).

    The lateral axes stay periodic. A periodic pack loses its neighbours across the walled faces, so
    the layers at the walls are looser until consolidation closes them. O(n).
    """
    x = pack.centers.copy()
    r = pack.radii.copy()
    lo = float((x[:, axis] - r).min())
    hi = float((x[:, axis] + r).max())
    x[:, axis] -= lo
    lengths = pack.box.lengths.copy()
    lengths[axis] = hi - lo
    periodic = np.ones(pack.dim, bool)
    periodic[axis] = False
    return Packing(x, r, Box(lengths, periodic=periodic))


def consolidate(sim: DEMSimulation, control: Control, targets: dict[str, float], *, tolerance: float = 0.005,
                force_tolerance: float = 1e-4, strain_tolerance: float = 1e-6, max_records: int = 400) -> dict:
    """Run ``sim`` under ``control`` until at rest at ``targets`` (row column -> stress, Pa); returns the last row.

    At rest: every target column within ``tolerance`` of its value and the unbalanced force (mean net force
    over mean contact force) below ``force_tolerance`` and every box length changed by less than
    ``strain_tolerance`` of itself over the record, on two records in a row (the force and stress criteria
    alone stop a frictional pack while it still creeps: 30 % of a load step's settlement was missing at
    200 disks). Raises ValueError after ``max_records`` records (naming the worst column). Cost: the DEM's,
    ``control.n_steps`` a record.
    """
    calm = 0
    row = None
    if sim.state is None:
        sim.prepare()
    before = sim.state.lengths.copy()
    for _ in range(max_records):
        row = sim.step(control)
        err = max((abs(row[k] / v - 1.0) for k, v in targets.items()), default=0.0)
        now = sim.state.lengths.copy()
        creep = float(np.max(np.abs(now - before) / now))
        before = now
        calm = calm + 1 if err < tolerance and row["unbalanced_force"] < force_tolerance and \
            creep < strain_tolerance else 0
        if calm >= 2:
            return row
    worst = max(targets, key=lambda k: abs(row[k] / targets[k] - 1.0))
    raise ValueError(f"consolidation did not come to rest in {max_records} records: {worst} = {row[worst]:.4g} "
                     f"(target {targets[worst]:.4g}), unbalanced force {row['unbalanced_force']:.3g}")


def fluid_summary(info: dict, n_grains: int, steps: int, seconds: float, pressure_update: str) -> dict:
    """The summary keys every fluid test writes, from a :class:`~poregas.dem.fluid_dem.FluidDEMResult`'s info."""
    return {"mass_balance_error": float(info["mass_balance_error"]), "n_grains": int(n_grains),
            "n_domains": int(info["n_domains"]), "steps": int(steps), "seconds": float(seconds),
            "pressure_update": pressure_update}


class FluidFrames:
    """VTK time series of a coupled run: ``<prefix>domains.pvd`` (every domain a triangle/tetrahedron cell, its
    vertices at the grain centres in its own frame, with cell data ``pressure`` and ``pore_volume``) and
    ``<prefix>grains.pvd`` (points at the grain centres: ``radius``, ``fluid_force``).

    ``add(model)`` writes one frame of a :class:`~poregas.dem.fluid_dem.FluidDEM` at its current state (the
    ``.pvd`` files are rewritten with every frame). Cost per frame O(T + N) and two files.
    """

    def __init__(self, folder: str | Path, prefix: str = "") -> None:
        from ..io.vtk import VTKSeries

        self.folder = Path(folder)
        self.domains = VTKSeries(self.folder, f"{prefix}domains", kind="vtu")
        self.grains = VTKSeries(self.folder, f"{prefix}grains")

    def add(self, model) -> None:
        """One frame of ``model`` (a FluidDEM) at its time."""
        st, ds = model.state, model.dem.state
        geo = model._geometry(model._mesh, ds.x, ds.lengths, st.pressure)
        t = float(ds.time)
        k = geo.pos.shape[1]
        pts = geo.pos.reshape(-1, model.dim)
        kind = "triangle" if model.dim == 2 else "tetra"
        cells = {kind: np.arange(len(pts), dtype=np.int64).reshape(-1, k)}
        self.domains.write(t, _points3(pts), cells=cells,
                           cell_data={"pressure": np.asarray(st.pressure, float), "pore_volume": geo.pore_volume})
        force = np.zeros((model.dem.n, 3))
        force[:, :model.dim] = st.force
        self.grains.write(t, _points3(ds.x), radius=np.asarray(model.dem.r, float),
                          point_data={"fluid_force": force})


class ValueSchedule:
    """A driver schedule of given values, one a step (a lab test's stages, replayed as they are on resume)."""

    def __init__(self, values) -> None:
        self.values = tuple(values)

    def next(self, model, done: int):
        """The value of step ``done``, None after the last."""
        return self.values[done] if done < len(self.values) else None

    def total(self) -> int:
        """The number of values."""
        return len(self.values)


def _points3(x: np.ndarray) -> np.ndarray:
    out = np.zeros((len(x), 3))
    out[:, :x.shape[1]] = x
    return out
