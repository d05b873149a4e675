"""The one checkpointer: run identities, atomic save/load, snapshots written once, other runs refused."""

import numpy as np
import pytest

from poregas.io.checkpoint import Checkpointer, CheckpointMismatch, canonical_json, run_identity

PARAMS = {"dx": 0.05, "cycle": "both", "kappa_max": None, "faces": ["x-", "x+"], "nested": {"n": 3, "b": True}}


def _arrays():
    rng = np.random.default_rng(1)
    return {"psi": rng.standard_normal((5, 4)), "seed": rng.random((5, 4)) > 0.5}


def test_identity_is_the_same_for_the_same_run_and_independent_of_key_order():
    a = _arrays()
    ident = run_identity(PARAMS, a)
    assert ident == run_identity(dict(reversed(list(PARAMS.items()))), {k: v.copy() for k, v in reversed(a.items())})
    assert len(ident) == 64 and int(ident, 16) >= 0


@pytest.mark.parametrize("key, value", [
    ("dx", float(np.nextafter(0.05, 1))),   # one ulp
    ("cycle", "drainage"), ("kappa_max", 8.0), ("faces", ["x-", "y+"]), ("nested", {"n": 4, "b": True}),
    ("extra", 1),
])
def test_identity_changes_with_any_parameter(key, value):
    changed = dict(PARAMS)
    changed[key] = value
    assert run_identity(changed, _arrays()) != run_identity(PARAMS, _arrays())


def test_identity_changes_with_any_array_byte_dtype_shape_or_name():
    base = run_identity(PARAMS, _arrays())
    for name in ("psi", "seed"):
        a = _arrays()
        flat = a[name].view(np.uint8).reshape(-1)
        for i in (0, flat.size // 2, flat.size - 1):   # first, middle and last byte
            b = _arrays()
            b[name].view(np.uint8).reshape(-1)[i] ^= 1
            assert run_identity(PARAMS, b) != base, (name, i)
    a = _arrays()
    assert run_identity(PARAMS, {**a, "psi": a["psi"].astype(np.float32)}) != base          # dtype
    assert run_identity(PARAMS, {**a, "psi": a["psi"].reshape(4, 5)}) != base               # shape, same bytes
    assert run_identity(PARAMS, {"phi": a["psi"], "seed": a["seed"]}) != base               # name
    assert run_identity(PARAMS, {**a, "seed": None}) != base                                 # absent
    # the x-reversed image (same sum, same values) is another run
    assert run_identity(PARAMS, {**a, "psi": a["psi"][::-1].copy()}) != base


def test_identity_changes_with_the_version():
    a = _arrays()
    assert run_identity(PARAMS, a, version="0.1.0") != run_identity(PARAMS, a, version="0.1.1")
    import poregas

    assert run_identity(PARAMS, a) == run_identity(PARAMS, a, version=poregas.__version__)


def test_canonical_json_keeps_floats_exactly_and_names_non_finite_ones():
    assert canonical_json({"x": 0.1 + 0.2, "y": float("inf")}) == '{"x":0.30000000000000004,"y":"inf"}'
    with pytest.raises(TypeError, match="not JSON-able"):
        canonical_json({"x": object()})


def test_save_and_load_round_trip_state_and_arrays_exactly(tmp_path):
    ck = Checkpointer(tmp_path / "ck", run_identity(PARAMS))
    assert ck.load() is None and not ck.matches()
    state = {"rows": [{"sw": 0.1 + 0.2, "event": "haines"}], "kappa": 1 / 3, "entry": float("nan")}
    phi = np.random.default_rng(2).standard_normal((6, 7))
    ck.save(state, {"phi": phi})
    back, arrays = Checkpointer(tmp_path / "ck", run_identity(PARAMS)).load()
    assert back["rows"] == state["rows"] and back["kappa"] == 1 / 3 and np.isnan(back["entry"])
    assert arrays["phi"].tobytes() == phi.tobytes()
    assert not list((tmp_path / "ck").glob(".*.tmp"))   # written atomically, nothing left behind


def test_checkpoint_of_another_run_is_refused_naming_the_folder_and_the_option(tmp_path):
    Checkpointer(tmp_path, run_identity(PARAMS)).save({}, {})
    other = Checkpointer(tmp_path, run_identity({**PARAMS, "dx": 0.1}), option="--out DIR")
    with pytest.raises(CheckpointMismatch, match="belongs to another run") as err:
        other.load()
    assert str(tmp_path) in str(err.value) and "another --out DIR or delete" in str(err.value)
    with pytest.raises(ValueError, match="checkpoint_dir"):   # the API's default option name
        Checkpointer(tmp_path, "0" * 64).matches()
    (tmp_path / "checkpoint.npz").write_bytes(b"not a checkpoint")
    with pytest.raises(CheckpointMismatch):
        Checkpointer(tmp_path, run_identity(PARAMS)).load()


def test_snapshots_are_written_once_and_not_copied_into_the_checkpoint(tmp_path):
    ck = Checkpointer(tmp_path, run_identity(PARAMS))
    state = np.zeros((40, 40))
    sizes = []
    for step in range(6):
        ck.add_snapshot(f"phi_{step:04d}", {"phi": np.full((40, 40), step, np.float32)})
        ck.save({"step": step}, {"phi": state})
        sizes.append(ck.path.stat().st_size)
    # the checkpoint grows by the listed name only (48 bytes as numpy text), never by a snapshot (6.4 kB)
    assert np.diff(sizes).max() <= 100
    first = ck.snapshot_path("phi_0000").stat().st_mtime_ns
    ck.save({"step": 6}, {"phi": state})
    assert ck.snapshot_path("phi_0000").stat().st_mtime_ns == first   # not rewritten
    again = Checkpointer(tmp_path, run_identity(PARAMS))
    again.load()
    assert again.snapshot_names == [f"phi_{s:04d}" for s in range(6)]
    assert again.load_snapshot("phi_0003")["phi"][0, 0] == 3


def test_a_missing_snapshot_file_is_reported_on_resume(tmp_path):
    ck = Checkpointer(tmp_path, run_identity(PARAMS))
    ck.add_snapshot("phi_0000", {"phi": np.zeros(3)})
    ck.save({}, {})
    ck.snapshot_path("phi_0000").unlink()
    with pytest.raises(ValueError, match="phi_0000.npz, which is missing"):
        Checkpointer(tmp_path, run_identity(PARAMS)).load()


def test_clear_removes_only_the_checkpointers_files(tmp_path):
    ck = Checkpointer(tmp_path, run_identity(PARAMS))
    ck.add_snapshot("a", {"x": np.zeros(1)})
    ck.save({}, {})
    (tmp_path / "notes.txt").write_text("mine")
    ck.clear()
    assert not ck.exists() and not list(ck.snapshot_dir.glob("*.npz")) and ck.snapshot_names == []
    assert (tmp_path / "notes.txt").read_text() == "mine"
