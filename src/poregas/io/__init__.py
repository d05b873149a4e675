"""File output shared by every command: atomic JSON/CSV writes, typed tables, result files, VTK, OpenPNM export."""

from .files import atomic_write, write_csv, write_json
from .openpnm import read_openpnm, write_openpnm
from .paraview import write_drainage_vtk, write_network_vtk, write_packing_vtk
from .results import ResultFileError, load_result, register_result, registered_kinds, save_result
from .table import Table, read_csv
from .vtk import PolyData, read_pvd, read_vti, read_vtp, write_vti, write_vtp, write_vtu
from .vtk_series import VTKSeries

__all__ = [
    "PolyData",
    "ResultFileError",
    "Table",
    "VTKSeries",
    "atomic_write",
    "load_result",
    "read_csv",
    "read_openpnm",
    "read_pvd",
    "read_vti",
    "read_vtp",
    "register_result",
    "registered_kinds",
    "save_result",
    "write_csv",
    "write_drainage_vtk",
    "write_json",
    "write_network_vtk",
    "write_openpnm",
    "write_packing_vtk",
    "write_vti",
    "write_vtp",
    "write_vtu",
]
