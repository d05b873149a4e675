"""PQSResult: typed curve columns (no object arrays), its Table, its flat summary."""

import json

import numpy as np

from poregas.levelset import CURVE_COLUMNS, PQSResult
from poregas.levelset.result import CURVE_TYPES


def _result(events, entry=np.nan, snapshots=None):
    n = len(events)
    curve = {
        "step": list(range(n)), "curvature": [3.0 + 0.5 * k for k in range(n)], "sw": [1.0 - 0.2 * k for k in range(n)],
        "area_fluid_fluid": [1.0] * n, "area_fluid_solid": [0.5] * n, "components_w": [1] * n,
        "components_nw": [1] * n, "event": np.array(events, dtype=object),
        "cycle": np.array(["drainage"] * (n - 1) + ["imbibition"], dtype=object),
        "iterations": [10] * n, "converged": [e != "unconverged" for e in events],
    }
    return PQSResult(curve=curve, entry_curvature=entry, dx=0.05, phi=np.zeros((4, 6)), snapshots=snapshots or {})


def test_curve_columns_are_typed_arrays_whatever_the_rows_held():
    res = _result(["", "haines", "haines+breakthrough", ""])
    assert list(res.curve) == list(CURVE_COLUMNS)
    for k, kind in CURVE_TYPES.items():
        assert res.table.types[k] == kind and res.curve[k].dtype.kind != "O", k
    assert (res.curve["cycle"] == "drainage").tolist() == [True, True, True, False]


def test_summary_counts_each_event_of_the_joined_names_and_is_flat_json():
    res = _result(["", "haines", "haines+breakthrough", "snap-off+melrose", "unconverged"], entry=4.0,
                  snapshots={0: np.zeros((4, 6), np.float32)})
    s = res.summary()
    assert s == {"entry_curvature": 4.0, "dx": 0.05, "dim": 2, "n_cells": 24, "n_steps": 5, "curvature_final": 5.0,
                 "sw_final": 1.0 - 0.2 * 4, "sw_min": 1.0 - 0.2 * 4, "n_haines": 2, "n_melrose": 1, "n_snap_off": 1,
                 "n_breakthrough": 1, "n_unconverged": 1, "n_snapshots": 1}
    assert all(type(v) in (int, float) for v in s.values())
    json.dumps(s)


def test_an_empty_curve_keeps_its_declared_types_and_summarises_to_nan():
    res = PQSResult(curve={k: np.zeros(0) for k in CURVE_COLUMNS}, entry_curvature=np.nan, dx=0.1, phi=np.zeros((2, 2)))
    assert res.table.types == CURVE_TYPES and len(res.table) == 0
    s = res.summary()
    assert s["n_steps"] == 0 and np.isnan(s["sw_final"]) and np.isnan(s["entry_curvature"]) and s["n_haines"] == 0
