"""Domain choices of a PQS study: default curvature ladders per input, the events, the snapshots kept and drawn."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from .geometries import Geometry

#: Mayer-Stowe-Princen critical curvature of three touching equal spheres (C = kappa R).
MSP_TOUCHING = 11.32

#: Events that change the interface topology (the Fig. 11 states either side of them are drawn).
TOPOLOGY_EVENTS = ("haines", "melrose", "snap-off", "breakthrough")


def default_ladder(geo: Geometry, *, mean_radius: float | None = None) -> tuple[float | None, float, float | None, float]:
    """The default curvature ladder ``(kappa_start, dkappa, kappa_max, kappa_min)`` of an input geometry.

    Exact test geometries start below their exact entry curvature (at 0.9 of it;
    throat3 at 0.6 of the inscribed circle's) in steps of 0.5-1 % of it and end at
    breakthrough; fracture2d climbs past its narrowest throat (1.3 times) in steps
    of 4 % of it; finney75 from C = 1.5 in steps of 0.1 / R. A packing starts with
    Eq. 3 in steps of ``0.1 / mean_radius``; an image with Eq. 3 in steps of ``0.02 / dx``.

    Parameters
    ----------
    geo : Geometry
        Its ``name`` chooses the ladder ("gap2d", "slit2d", "tube3d", "throat3",
        "fracture2d", "finney75", "packing", "image"; a packing sub-box is any other name
        given with ``mean_radius``).
    mean_radius : float, optional
        Mean grain radius of a packing input.
    """
    name = geo.name
    k = geo.exact_entry_curvature
    if name == "gap2d":
        return 0.9 * k, 0.005 * k, None, 0.4 * k
    if name == "slit2d":
        return 0.9 * k, 0.005 * k, None, 0.3 * k
    if name == "tube3d":
        return 0.9 * k, 0.01 * k, None, 0.5 * k
    if name == "throat3":
        k = geo.params["c_inscribed"] / geo.params["radius"]
        return 0.6 * k, 0.01 * k, None, 0.3 * k
    if name == "fracture2d":
        ks = [2.0 / g for g in geo.params["gaps"]]
        return 0.8 * min(ks), 0.04 * max(ks), 1.3 * max(ks), 0.3 / geo.params["radius"]
    if name == "finney75":
        R = geo.length_scale
        return 1.5 / R, 0.1 / R, None, 1.0 / R
    if mean_radius is not None:
        return None, 0.1 / mean_radius, None, 1.0 / mean_radius
    return None, 0.02 / geo.grid.dx, None, 0.0


def default_snapshot_every(geo: Geometry) -> int:
    """Keep phi every this many steps by default: every step in 2D (Fig. 11 draws the states around each
    event), every 5th in 3D (a 3D phi is large)."""
    return 1 if geo.dim == 2 else 5


def breakthrough_snapshot_step(curve: Mapping[str, Sequence], snapshots: Mapping[int, np.ndarray]) -> int | None:
    """The step of the first breakthrough if its phi was kept (the 3D surface is drawn there), else None."""
    steps = list(np.asarray(curve["step"]).astype(int))
    bt = [i for i, e in enumerate(curve["event"]) if "breakthrough" in str(e)]
    return steps[bt[0]] if bt and steps[bt[0]] in snapshots else None


def event_steps(curve: Mapping[str, Sequence]) -> list[int]:
    """Row indices of the curve whose event changes the topology (:data:`TOPOLOGY_EVENTS`)."""
    ev = [str(e) for e in curve["event"]]
    return [i for i, e in enumerate(ev) if any(k in e for k in TOPOLOGY_EVENTS)]


def interface_snapshot_steps(curve: Mapping[str, Sequence], snapshots: Mapping[int, np.ndarray],
                             kind: str) -> list[int]:
    """The steps of cycle ``kind`` drawn in Fig. 11: its first step and the steps either side of each event.

    Only steps with a snapshot are returned, in order.
    """
    steps = list(np.asarray(curve["step"]).astype(int))
    cyc = [str(c) for c in curve.get("cycle", ["drainage"] * len(steps))]
    rows = [i for i in range(len(steps)) if cyc[i] == kind]
    if not rows:
        return []
    pick = [rows[0]]
    for i in (i for i in event_steps(curve) if i in rows):
        pick += [j for j in (i - 1, i) if j in rows]
    return [steps[i] for i in sorted(set(pick)) if steps[i] in snapshots]
