"""poregas: grain-scale models of gas invasion into water-saturated sediments.

Subpackages follow the flow of data (see DESIGN.md):
``packing`` -> ``network`` -> ``drainage`` -> ``analysis``, and ``packing`` ->
``levelset``; ``io``, ``plots`` and ``cli`` sit on top.
"""

__version__ = "0.1.0"

from .threads import set_num_threads

__all__ = ["__version__", "set_num_threads"]
