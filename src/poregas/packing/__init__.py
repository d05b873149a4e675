"""Model sediments: grain-size distributions, dense random packings, known packs, packing files."""

from .box import FACES, Box, KernelBox, face_names
from .distributions import (
    TABLE1,
    Lognormal,
    Mixture,
    Monodisperse,
    Table1Row,
    Tabulated,
    TruncatedNormal,
    make_distribution,
    sorting_of,
)
from .generate import JammingLimitError, generate_packing
from .io import PackingFileError, read_packing, write_packing
from .job import PackConfig, PackJobResult, pack_job
from .known import central_spheres, cross_section, cubic_sub_box, finney_pack, triangular_disks
from .neighbours import NeighbourList
from .packing import Packing
from .stats import quantile_diameter, trask_sorting

__all__ = [
    "FACES",
    "TABLE1",
    "Box",
    "JammingLimitError",
    "KernelBox",
    "Lognormal",
    "Mixture",
    "Monodisperse",
    "NeighbourList",
    "PackConfig",
    "PackJobResult",
    "Packing",
    "PackingFileError",
    "Table1Row",
    "Tabulated",
    "TruncatedNormal",
    "central_spheres",
    "cross_section",
    "face_names",
    "cubic_sub_box",
    "finney_pack",
    "generate_packing",
    "make_distribution",
    "pack_job",
    "quantile_diameter",
    "read_packing",
    "sorting_of",
    "trask_sorting",
    "triangular_disks",
    "write_packing",
]
