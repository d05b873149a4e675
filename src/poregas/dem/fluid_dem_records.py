"""What a coupled run reports: the row of each record, the mass balance and the summary of :class:`FluidDEM`.

:class:`FluidDEMRecords` is the part of :class:`poregas.dem.fluid_dem.FluidDEM` that reads
its state without changing it: the per-record row (pressures, fluid mass, inflow, the
mass balance, the walls' fluid and total stresses), the width-averaged pressure
profile, and the :class:`~poregas.dem.fluid_dem_state.FluidDEMResult` with the cost
split of the run. Each costs one domain geometry (cached when the grains did not move
since the last) plus O(T).
"""

from __future__ import annotations

import numpy as np

from .fluid_dem_state import FluidDEMResult
from .fluid_mesh import AXES
from .fluid_network import FluidGeometry, pressure_profile

__all__ = ["FluidDEMRecords"]


class FluidDEMRecords:
    """The records of a coupled run, mixed into :class:`~poregas.dem.fluid_dem.FluidDEM` (which provides the
    state, the mesh, the DEM and the cached domain geometry ``_geometry``)."""

    def conclude(self) -> FluidDEMResult:
        """The :class:`FluidDEMResult` of the state."""
        st = self.state
        names = list(st.rows[0]) if st.rows else []
        table = {k: np.array([row[k] for row in st.rows]) for k in names}
        ds = self.dem.state
        mesh = self._mesh
        geo = self._geometry(mesh, ds.x, ds.lengths, st.pressure)
        seconds = sum(self.seconds.values())
        info = {
            "mass_balance_error": self.mass_balance_error(),
            "n_grains": self.dem.n,
            "n_domains": mesh.n_domains,
            "n_throats": mesh.n_throats,
            "steps": int(ds.step),
            "coupled_steps": int(st.coupled_steps),
            "seconds": seconds,
            "seconds_grains": self.seconds["grains"],
            "seconds_fluid": self.seconds["fluid"],
            "seconds_remesh": self.seconds["remesh"],
            "pressure_update": self.pressure_update,
            **{f"cpu_seconds_{k}": v for k, v in self.cpu.items()},
            "dt": self.dem.dt,
            "dt_fluid": self.dt,
            "remeshes": int(st.remeshes),
            "fluid_substeps": int(st.substeps),
            "factorisations": self.factorisations,
            "throat_update_every": self.throat_update_every,
            "particle_steps_per_second": (self.dem.n * st.coupled_steps * self.grain_steps / seconds)
            if seconds > 0
            else None,
        }
        return FluidDEMResult(
            table=table,
            pressure=st.pressure.copy(),
            centroid=geo.centroid,
            volume=geo.volume,
            mesh=mesh,
            dem=self.dem.conclude(),
            info=info,
        )

    def progress_postfix(self, row: dict) -> dict[str, str]:
        """Time, mean pressure and mass balance."""
        return {"t": f"{row['time']:.3g}", "p": f"{row['mean_pressure']:.3g}", "mb": f"{row['mass_balance_error']:.1e}"}

    def profile(self, geo: FluidGeometry) -> tuple[list, list]:
        """Width-averaged pressures and mean distances from the ``+`` face of ``profile_bins`` equal slabs
        (:func:`~poregas.dem.fluid_network.pressure_profile`)."""
        ax = int(self.sealed_axis)
        return pressure_profile(geo, self.state.pressure, ax, float(self.dem.state.lengths[ax]), self.profile_bins)

    def stored_mass(self) -> float:
        """Fluid mass in the domains not held at a prescribed pressure."""
        fixed, _ = self._reservoirs(self._mesh)
        return float(self.state.mass[~fixed].sum())

    def mass_balance_error(self) -> float:
        """``(M_in - dM_stored) / throughput`` (the stored mass when nothing flowed in or out)."""
        st = self.state
        stored = self.stored_mass()
        scale = st.throughput if st.throughput > 0 else max(stored, 1e-300)
        return float((st.inflow - (stored - st.mass0)) / scale)

    def row(self) -> dict:
        """The DEM row plus ``mean_pressure`` (volume-weighted over all domains), ``fluid_mass``,
        ``mass_balance_error``, ``net_inflow`` (cumulative, kg; per unit thickness in 2D), ``n_domains``, ``remeshes``,
        ``gauge_level`` with ``gauge_grains``;
        walled: ``fluid_wall_stress_<face>`` (the fluid's push on the wall / its area) and ``total_wall_stress_<face>``
        (contacts plus fluid); periodic: ``total_stress_<aa>`` (contact stress plus ``mean_pressure``: the total
        stress of a uniform pore pressure)."""
        st, ds = self.state, self.dem.state
        row = self.dem.row()
        geo = self._geometry(self._mesh, ds.x, ds.lengths, st.pressure)
        geo_v = geo.volume
        row["mean_pressure"] = float(np.sum(st.pressure * geo_v) / np.sum(geo_v))
        if self.profile_bins:
            row["profile"], row["profile_position"] = self.profile(geo)
        row["fluid_mass"] = self.stored_mass()
        row["net_inflow"] = float(st.inflow)
        row["mass_balance_error"] = self.mass_balance_error()
        row["n_domains"] = self._mesh.n_domains
        row["remeshes"] = int(st.remeshes)
        if self.walled:
            ax = self._mesh.wall_axis
            area = float(np.prod(np.delete(ds.lengths, ax)))
            if self.gauge_grains is not None:
                row["gauge_level"] = float(ds.x[self.gauge_grains, ax].mean() - ds.origin[ax])
            for side, sign in ((0, "-"), (1, "+")):
                face = f"{AXES[ax]}{sign}"
                fluid = float(st.wall_fluid_force[side] / area)
                row[f"fluid_wall_stress_{face}"] = fluid
                row[f"total_wall_stress_{face}"] = row[f"wall_stress_{face}"] + fluid
        else:
            for a in range(self.dim):
                row[f"total_stress_{AXES[a]}{AXES[a]}"] = row[f"stress_{AXES[a]}{AXES[a]}"] + row["mean_pressure"]
        return row
