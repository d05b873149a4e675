"""Numba kernels of the level-set PQS engine (private: call the wrappers).

Every array is 3-D, C-ordered, shape ``(nx, ny, nz)``; a 2-D problem is stored
with ``nz == 1`` (derivatives along a size-1 axis vanish). Lengths inside the
kernels are in cell units unless a ``dx`` argument says otherwise.

Sign convention (see ``pqs.py``): ``phi < 0`` in the non-wetting phase,
``psi > 0`` in grains; the constraint is ``phi = max(phi, psi)``.

* :mod:`.reinit` -- signed-distance reinitialisation of a narrow band, from the previous band;
* :mod:`.transform` -- the same on the whole grid by an exact feature transform;
* :mod:`.flow` -- Eq. 2 on the band cells;
* :mod:`.rkl` -- the same by RKL2 super steps;
* :mod:`.moving` -- the part of the band that still moves (the rest is frozen);
* :mod:`.speed` -- how far the interface moved over a window (the steady test);
* :mod:`.sdf` -- the exact grain level set of a union of spheres;
* :mod:`.volume` -- the volume of a level set's negative region.
"""

from .flow import build_band, evolve
from .moving import dilate, moving_region
from .reinit import band_rebuild
from .rkl import evolve_rkl2
from .sdf import spheres_sdf, spheres_sdf_masked, spheres_sdf_brute
from .transform import reinit_transform
from .volume import region_cells

__all__ = ["band_rebuild", "build_band", "dilate", "evolve", "evolve_rkl2", "moving_region", "region_cells",
           "reinit_transform", "spheres_sdf", "spheres_sdf_masked", "spheres_sdf_brute"]
