"""File output shared by every command: atomic JSON/CSV writes, VTK, OpenPNM export."""

from .files import atomic_write, read_csv, write_csv, write_json
from .vtk import read_vti, write_vti

__all__ = ["atomic_write", "read_csv", "read_vti", "write_csv", "write_json", "write_vti"]
