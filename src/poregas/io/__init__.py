"""File output shared by every command: atomic JSON/CSV writes, typed tables, result files, VTK, OpenPNM export."""

from .files import atomic_write, write_csv, write_json
from .results import ResultFileError, load_result, register_result, registered_kinds, save_result
from .table import Table, read_csv
from .vtk import PolyData, VTKSeries, read_pvd, read_vti, read_vtp, write_vti, write_vtp

__all__ = [
    "PolyData",
    "ResultFileError",
    "Table",
    "VTKSeries",
    "atomic_write",
    "load_result",
    "read_csv",
    "read_pvd",
    "read_vti",
    "read_vtp",
    "register_result",
    "registered_kinds",
    "save_result",
    "write_csv",
    "write_json",
    "write_vti",
    "write_vtp",
]
