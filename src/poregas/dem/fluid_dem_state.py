"""The records of a coupled grains + fluid run: its state, its schedule value and its result.

:class:`FluidDEMState` is the DEM's state (fields prefixed ``dem_``) plus the
fluid mesh, the domain masses and pressures, the fluid forces, the grain
configuration the throats were last evaluated at and the mass-balance
counters, so checkpoint and resume give the same bytes as an uninterrupted
run. :class:`FluidStep` is a schedule value of :class:`poregas.dem.FluidDEM`,
:class:`FluidDEMResult` its outcome.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..io.results import load_result, register_result, save_result
from ..io.table import Table
from .control import Control
from .fluid_mesh import AXES, FluidMesh
from .simulation import DEMResult, DEMState

__all__ = ["DEM_FIELDS", "FluidDEMResult", "FluidDEMState", "FluidStep", "load_mesh", "store_mesh"]

#: the DEM state's field names (each ``dem_<name>`` in :class:`FluidDEMState`)
DEM_FIELDS = [f.name for f in dataclasses.fields(DEMState)]


def _state_fields() -> list:
    out = []
    for f in dataclasses.fields(DEMState):
        if f.default is not dataclasses.MISSING:
            out.append((f"dem_{f.name}", f.type, field(default=f.default)))
        elif f.default_factory is not dataclasses.MISSING:
            out.append((f"dem_{f.name}", f.type, field(default_factory=f.default_factory)))
        else:
            out.append((f"dem_{f.name}", f.type, field(default=None)))
    fluid = [("cell_grains", np.ndarray), ("cell_shifts", np.ndarray), ("throat_conns", np.ndarray),
             ("throat_shift", np.ndarray), ("throat_local", np.ndarray), ("x_build", np.ndarray),
             ("orientation", np.ndarray), ("face_minus", np.ndarray), ("face_plus", np.ndarray),
             ("mass", np.ndarray), ("pressure", np.ndarray), ("pressure_prev", np.ndarray), ("force", np.ndarray),
             ("factor_volume", np.ndarray), ("factor_conductance", np.ndarray), ("ghost_frac", np.ndarray),
             ("wall_faces", np.ndarray), ("wall_fluid_force", np.ndarray), ("throat_x", np.ndarray),
             ("throat_lengths", np.ndarray), ("throat_origin", np.ndarray), ("throat_radii", np.ndarray)]
    out += [(n, t, field(default=None)) for n, t in fluid]
    out += [("mass0", float, field(default=0.0)), ("inflow", float, field(default=0.0)),
            ("throughput", float, field(default=0.0)), ("remeshes", int, field(default=0)),
            ("coupled_steps", int, field(default=0)), ("substeps", int, field(default=0)),
            ("throat_step", int, field(default=0)),
            ("rows", list, field(default_factory=list))]
    return out


#: The coupled state: the DEM state's fields as ``dem_<name>``, the mesh arrays, domain masses and pressures,
#: the fluid force on each grain, the grains (``throat_x``, ``throat_lengths``, ``throat_origin``,
#: ``throat_radii``) and coupled step (``throat_step``) of the last throat update, and the mass-balance counters.
FluidDEMState = dataclasses.make_dataclass("FluidDEMState", _state_fields())
FluidDEMState.__module__ = __name__
FluidDEMState.__doc__ = ("Everything a resumed coupled run needs: ``dem_*`` (the DEM state), the fluid mesh, "
                         "domain masses and pressures, fluid forces, the last throat update and the mass-balance counters.")


def store_mesh(state, mesh: FluidMesh) -> None:
    """Put ``mesh``'s arrays into a :class:`FluidDEMState` (its sealed faces' domains as ``face_minus/plus``)."""
    state.cell_grains, state.cell_shifts = mesh.cell_grains, mesh.cell_shifts
    state.throat_conns, state.throat_shift, state.throat_local = mesh.throat_conns, mesh.throat_shift, \
        mesh.throat_local
    state.x_build, state.orientation = mesh.x_build, mesh.orientation
    state.ghost_frac, state.wall_faces = mesh.ghost_frac, mesh.wall_faces
    empty = np.zeros(0, np.int64)
    if mesh.sealed_axis >= 0:
        a = AXES[mesh.sealed_axis]
        state.face_minus, state.face_plus = mesh.face_domains[f"{a}-"], mesh.face_domains[f"{a}+"]
    else:
        state.face_minus, state.face_plus = empty, empty


def load_mesh(state, sealed_axis: int | None, n_grains: int) -> FluidMesh:
    """The :class:`FluidMesh` of a state written by :func:`store_mesh`; ``n_grains`` >= 0 for a walled mesh
    (its wall axis the sealed axis), -1 for a periodic one."""
    ax = -1 if sealed_axis is None else int(sealed_axis)
    faces = {} if ax < 0 else {f"{AXES[ax]}-": state.face_minus, f"{AXES[ax]}+": state.face_plus}
    return FluidMesh(cell_grains=state.cell_grains, cell_shifts=state.cell_shifts, throat_conns=state.throat_conns,
                     throat_shift=state.throat_shift, throat_local=state.throat_local, x_build=state.x_build,
                     orientation=state.orientation, face_domains=faces, sealed_axis=ax, n_grains=n_grains,
                     wall_axis=ax if n_grains >= 0 else -1, ghost_frac=state.ghost_frac,
                     wall_faces=state.wall_faces)


@dataclass(frozen=True)
class FluidStep:
    """A schedule value of :class:`FluidDEM`: the grains' :class:`~poregas.dem.control.Control` and the fluid's.

    Parameters
    ----------
    control : Control
        Walls and cell for the record. With ``FluidDEM(total_stress=True)`` its ``wall_stress`` targets are
        TOTAL stresses (contacts plus fluid on the wall): the servo is given the target minus the fluid's
        push on the wall at each coupled step.
    pore_pressure : float, optional
        Hold every domain at this pressure (Pa) during the record (a pump on every pore: the isochoric
        test's stages); the mass each domain takes or gives counts as inflow. None: the fluid flows.
    coupled_steps : int, optional
        Coupled steps of this record (default: the model's ``steps_per_record``), e.g. records spaced
        logarithmically in time.
    """

    control: Control = field(default_factory=Control)
    pore_pressure: float | None = None
    coupled_steps: int | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.control, Control):
            raise TypeError(f"FluidStep: control must be a Control, got {type(self.control).__name__}")
        p = self.pore_pressure
        if p is not None and (isinstance(p, bool) or not isinstance(p, (int, float)) or not math.isfinite(p)):
            raise ValueError(f"FluidStep: pore_pressure must be a finite number (Pa) or None, got {p!r}")
        n = self.coupled_steps
        if n is not None and (isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1):
            raise ValueError(f"FluidStep: coupled_steps must be an integer >= 1 or None, got {n!r}")


@register_result(kind="fluid_dem", version=1)
@dataclass
class FluidDEMResult:
    """Outcome of a coupled run: per-record table, final domain fields, the DEM result and the summary info."""

    table: dict[str, np.ndarray]
    pressure: np.ndarray
    centroid: np.ndarray
    volume: np.ndarray
    mesh: FluidMesh
    dem: DEMResult
    info: dict

    def summary(self) -> dict:
        """``mass_balance_error, n_grains, n_domains, steps, seconds, pressure_update`` and the cost split."""
        return dict(self.info)

    def to_record(self) -> tuple[dict, dict]:
        """The result as a record of :func:`poregas.io.save_result`: table, domain fields, mesh, the DEM record."""
        dmeta, darrays = self.dem.to_record()
        arrays: dict = {"table": Table(self.table), "pressure": self.pressure, "centroid": self.centroid,
                        "volume": self.volume}
        arrays.update({f"dem/{k}": v for k, v in darrays.items()})
        faces = list(self.mesh.face_domains)
        for f in dataclasses.fields(self.mesh):
            if f.name not in ("face_domains", "sealed_axis", "n_grains", "wall_axis") and \
                    getattr(self.mesh, f.name) is not None:
                arrays[f"mesh/{f.name}"] = getattr(self.mesh, f.name)
        arrays.update({f"mesh_face/{k}": self.mesh.face_domains[k] for k in faces})
        meta = {"info": self.info, "dem": dmeta, "sealed_axis": int(self.mesh.sealed_axis), "faces": faces,
                "n_grains": int(self.mesh.n_grains), "wall_axis": int(self.mesh.wall_axis)}
        return meta, arrays

    @classmethod
    def from_record(cls, meta: dict, arrays: dict, version: int = 1) -> FluidDEMResult:
        """Inverse of :meth:`to_record`."""
        dem = DEMResult.from_record(meta["dem"], {k[4:]: v for k, v in arrays.items() if k.startswith("dem/")})
        mesh = FluidMesh(**{k[5:]: v for k, v in arrays.items() if k.startswith("mesh/")},
                         face_domains={k: arrays[f"mesh_face/{k}"] for k in meta["faces"]},
                         sealed_axis=meta["sealed_axis"], n_grains=meta.get("n_grains", -1),
                         wall_axis=meta.get("wall_axis", -1))
        return cls(table=arrays["table"].to_dict(), pressure=arrays["pressure"], centroid=arrays["centroid"],
                   volume=arrays["volume"], mesh=mesh, dem=dem, info=dict(meta["info"]))

    def save(self, path) -> Path:
        """Write the result to one file (:func:`poregas.io.save_result`)."""
        return save_result(self, path)

    @classmethod
    def load(cls, path) -> FluidDEMResult:
        """Read a file written by :meth:`save` (:func:`poregas.io.load_result`)."""
        return load_result(path, cls)
