"""poregas: grain-scale models of gas invasion into water-saturated sediments.

Subpackages follow the flow of data (see DESIGN.md):
``packing`` -> ``network`` -> ``drainage`` -> ``analysis``, and ``packing`` ->
``levelset``; ``io``, ``plots`` and ``cli`` sit on top.

Importing poregas puts OpenMP first in numba's threading-layer order unless
the user or the program chose a layer already, and loads OpenMP with threads
that sleep at a barrier rather than spin unless ``OMP_WAIT_POLICY`` or
``GOMP_SPINCOUNT`` is set (see :mod:`poregas.threads`;
:func:`threading_layer_choice` and :func:`choose_openmp_wait` say what was
decided and why).
"""

__version__ = "0.1.0"

from .threads import (
    available_cores,
    choose_openmp_wait,
    choose_threading_layer,
    default_num_threads,
    set_num_threads,
    threading_layer,
    threading_layer_choice,
)

choose_threading_layer()
choose_openmp_wait()

__all__ = [
    "__version__",
    "available_cores",
    "choose_openmp_wait",
    "default_num_threads",
    "set_num_threads",
    "threading_layer",
    "threading_layer_choice",
]
