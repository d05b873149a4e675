"""Observables of drainage: interfacial areas, connected-water fractions, menisci, hydrate regimes.

``analysis`` works on plain arrays (a network and per-pore drain / connection
steps), so :mod:`poregas.drainage` can call it to fill its curve.
"""

from .observables import CURVE_COLUMNS, drainage_curve, ring_water
from .regimes import REGIMES, hydrate_regimes
from .rings import pendular_ring, ring_at_curvature, ring_geometry, ring_tables

__all__ = [
    "CURVE_COLUMNS",
    "REGIMES",
    "drainage_curve",
    "hydrate_regimes",
    "pendular_ring",
    "ring_at_curvature",
    "ring_geometry",
    "ring_tables",
    "ring_water",
]
