"""File output shared by every command: atomic JSON/CSV writes, VTK, OpenPNM export."""

from .files import atomic_write, read_csv, write_csv, write_json
from .vtk import PolyData, VTKSeries, read_pvd, read_vti, read_vtp, write_vti, write_vtp

__all__ = [
    "PolyData",
    "VTKSeries",
    "atomic_write",
    "read_csv",
    "read_pvd",
    "read_vti",
    "read_vtp",
    "write_csv",
    "write_json",
    "write_vti",
    "write_vtp",
]
