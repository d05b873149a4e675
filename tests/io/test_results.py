"""One result file for every result type: save_result / load_result, the registry, older files, flat summaries."""

import dataclasses
import io
import json
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from poregas.coupled import CoupledPQS, triangular_offset
from poregas.dem import DEMSimulation, Fluid, FluidDEM, Material
from poregas.drainage import DrainageResult, drain
from poregas.driver import Steps
from poregas.io import ResultFileError, Table, load_result, register_result, registered_kinds, save_result
from poregas.io import results as results_module
from poregas.levelset import PQSResult, run_pqs
from poregas.levelset.geometries import gap2d
from poregas.network import PoreNetwork, extract_network
from poregas.packing import Box, Packing, generate_packing

from ..dem._fluid_samples import disks

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="module")
def examples(seed):
    """One result of each registered kind (a finite network and a walled 2D pack besides), in about 3 s."""
    pack = generate_packing(n=40, seed=seed(7))
    net = extract_network(pack)
    L = pack.box.lengths
    fin = extract_network(pack, sub_box=tuple(np.ravel([[0.25 * v, 0.75 * v] for v in L])))
    geo = gap2d(0.5, 1.0, dx=0.0625)
    pqs = run_pqs(geo.psi, geo.grid, curvature_start=3.4, dkappa=0.1, kappa_min=1.6, snapshot_every=4,
                  max_steps=400, **geo.pqs_kwargs())
    walled = Packing(np.array([[1.0, 1.5], [3.2, 2.0], [5.0, 4.0]]), np.array([1.0, 0.9, 0.8]),
                     Box([6.0, 7.0], periodic=[True, False], origin=[0.0, -0.5]))
    dem = DEMSimulation(Packing(np.array([[1.0, 1.0], [2.99, 1.0], [2.0, 2.7]]) * 1e-3, np.full(3, 1e-3),
                                Box([8e-3, 6e-3], periodic=[True, False], origin=[-2e-3, -1e-3])),
                        Material(bond_tensile=1e-3), bonds=True, steps_per_record=5,
                        velocities=np.array([[-1e-3, 0.0], [1e-3, 0.0], [0.0, 0.0]]))
    dem.run(Steps(2))
    fluid_dem = FluidDEM(DEMSimulation(disks(4, 4, seed(3), gap=0.02, jitter=0.005), Material(local_damping=0.2),
                                       dt=4e-6), Fluid(bulk_modulus=1e6, a0=2e-5), sealed_axis=1,
                         boundary_pressure={"y+": 2e4}, steps_per_record=5)
    fluid_dem.run(Steps(2))
    tri = triangular_offset(3, 3, dx=0.08)
    coupled = CoupledPQS(tri.packing, tri.grid, c_move=0.05, curvature_start=4.0, dkappa=1.5, kappa_max=10.0,
                         **tri.pqs_kwargs()).run().result
    return {"packing": pack, "packing_walled": walled, "network": net, "network_finite": fin,
            "drainage": drain(net, sources=2, seed=seed(0), dc=0.1), "pqs": pqs, "dem": dem.result,
            "coupled": coupled, "fluid_dem": fluid_dem.result}


def _same(a, b, where=""):
    """Recursive equality of results: arrays bit for bit with the same dtype, NaN equal to NaN."""
    if isinstance(a, np.ndarray):
        assert isinstance(b, np.ndarray) and a.dtype == b.dtype and a.shape == b.shape, where
        assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), where
    elif isinstance(a, dict):
        assert isinstance(b, dict) and list(a) == list(b), where
        for k in a:
            _same(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, Box):
        _same(a.to_dict(), b.to_dict(), where)
    elif dataclasses.is_dataclass(a):  # its fields: a cached property (e.g. FluidMesh.throat_faces) is not state
        assert type(a) is type(b), where
        _same({f.name: getattr(a, f.name) for f in dataclasses.fields(a)},
              {f.name: getattr(b, f.name) for f in dataclasses.fields(b)}, where)
    elif isinstance(a, float) and np.isnan(a):
        assert isinstance(b, float) and np.isnan(b), where
    else:
        assert a == b, f"{where}: {a!r} != {b!r}"


def _fields(obj):
    if isinstance(obj, Packing):
        return {"centers": obj.centers, "radii": obj.radii, "box": obj.box}
    return {k: v for k, v in vars(obj).items()}


@pytest.mark.parametrize("name", ["packing", "packing_walled", "network", "network_finite", "drainage", "pqs",
                                  "dem", "coupled", "fluid_dem"])
def test_every_result_type_round_trips_bit_for_bit(examples, tmp_path, name):
    obj = examples[name]
    path = save_result(obj, tmp_path / "r.npz")
    back = load_result(path)
    assert type(back) is type(obj)
    _same(_fields(obj), _fields(back), name)
    _same(obj.summary(), back.summary(), f"{name}.summary")


def test_the_same_result_saves_to_the_same_bytes(examples, tmp_path):
    for name, obj in examples.items():
        a = save_result(obj, tmp_path / "a.npz").read_bytes()
        assert save_result(obj, tmp_path / "b.npz").read_bytes() == a, name


def test_every_registered_result_type_has_a_flat_json_summary(examples):
    kinds = registered_kinds()
    missing = set(kinds) - set(examples)
    assert not missing, f"add an example of kind(s) {sorted(missing)} to this test's examples fixture"
    for name, obj in examples.items():
        s = obj.summary()
        assert isinstance(s, dict) and s, name
        for k, v in s.items():
            assert isinstance(k, str) and (v is None or type(v) in (bool, int, float, str)), (name, k, type(v))
        json.dumps(s)  # plain JSON types only (NaN allowed: write_json writes it as null)
    assert {"packing", "network", "drainage", "pqs"} <= set(kinds)
    walled = examples["packing_walled"].summary()
    assert walled["n"] == 3 and walled["dim"] == 2 and walled["periodic"] is False
    assert walled["box_x"] == 6.0 and walled["box_y"] == 7.0 and "box_z" not in walled


def test_each_class_save_and_load_are_the_shared_format(examples, tmp_path):
    for cls, name in ((PoreNetwork, "network"), (DrainageResult, "drainage"), (PQSResult, "pqs")):
        path = examples[name].save(tmp_path / f"{name}.npz")
        with np.load(path) as z:
            header = json.loads(str(z["__poregas_result__"]))
        assert header["format"] == "poregas-result" and header["kind"] == name and header["version"] == 1
        assert type(cls.load(path)) is cls and type(load_result(path, name)) is cls


def test_files_saved_by_the_poregas_before_result_files_still_load():
    """``tests/io/data/legacy_*.npz`` were written by commit a20bba4's own ``save`` (``data/make_legacy.py``)."""
    with np.load(DATA / "legacy_expected.npz") as z:
        want = {k: z[k] for k in z.files}
    pack = load_result(DATA / "legacy_packing.npz")
    assert isinstance(pack, Packing) and np.array_equal(pack.centers, want["pack_centers"])
    assert pack.periodic and np.array_equal(pack.box.lengths, want["pack_box"])
    net = PoreNetwork.load(DATA / "legacy_network.npz")
    assert net.n_pores == want["net_n_pores"] and np.array_equal(net.throat_c_crit, want["net_throat_c_crit"])
    fin = load_result(DATA / "legacy_network_finite.npz", "network")
    assert fin.n_pores == want["fin_n_pores"] and sorted(fin.pore_faces) == want["fin_faces"].tolist()
    res = DrainageResult.load(DATA / "legacy_drainage.npz")
    assert np.array_equal(res.curve["sw"], want["res_sw"])
    assert res.curve["regime"].tolist() == want["res_regime"].tolist()
    assert res.sw_irreducible == want["res_sw_irreducible"] and res.wrap_curvature == want["res_wrap"]
    pqs = load_result(DATA / "legacy_pqs.npz")
    assert isinstance(pqs, PQSResult) and np.array_equal(pqs.phi, want["pqs_phi"])
    assert np.array_equal(pqs.curve["sw"], want["pqs_sw"]) and pqs.entry_curvature == want["pqs_entry"]
    assert pqs.curve["event"].dtype.kind == "U" and pqs.curve["event"].tolist() == want["pqs_event"].tolist()
    assert pqs.curve["converged"].dtype == bool and sorted(pqs.snapshots) == want["pqs_snapshot_steps"].tolist()


def test_a_file_of_another_kind_is_refused_naming_the_file(examples, tmp_path):
    path = save_result(examples["drainage"], tmp_path / "d.npz")
    with pytest.raises(ResultFileError, match=r"d\.npz: a poregas 'drainage' result, not 'network'"):
        PoreNetwork.load(path)
    with pytest.raises(ResultFileError, match=r"legacy_pqs\.npz: not a 'drainage' result"):
        DrainageResult.load(DATA / "legacy_pqs.npz")


def _rewrite_header(path: Path, **changes) -> None:
    with np.load(path) as z:
        members = {k: z[k] for k in z.files}
    header = json.loads(str(members["__poregas_result__"]))
    header.update(changes)
    members["__poregas_result__"] = np.array(json.dumps(header))
    buf = io.BytesIO()
    np.savez(buf, **members)
    path.write_bytes(buf.getvalue())


def test_a_file_of_a_newer_format_version_is_refused_naming_the_file(examples, tmp_path):
    path = save_result(examples["network"], tmp_path / "n.npz")
    _rewrite_header(path, version=2)
    with pytest.raises(ResultFileError) as err:
        load_result(path)
    msg = str(err.value)
    assert msg.startswith(str(path)) and "format version 2" in msg and "up to version 1" in msg and "\n" not in msg


def test_a_file_of_an_unknown_kind_is_refused_naming_the_kinds_known(examples, tmp_path):
    path = save_result(examples["packing"], tmp_path / "p.npz")
    _rewrite_header(path, kind="couple")
    with pytest.raises(ResultFileError, match=r"p\.npz: a poregas 'couple' result, a kind .* \(known: .*network"):
        load_result(path)


def test_what_is_not_a_result_file_is_refused_in_one_line(tmp_path):
    (tmp_path / "text.npz").write_text("x y z r\n")
    np.save(tmp_path / "one.npy", np.zeros(3))
    np.savez(tmp_path / "other.npz", a=np.zeros(2))
    with zipfile.ZipFile(tmp_path / "badheader.npz", "w") as zf:
        buf = io.BytesIO()
        np.save(buf, np.array("{not json"))
        zf.writestr("__poregas_result__.npy", buf.getvalue())
    cases = {"text.npz": "not an .npz archive", "one.npy": "single .npy array", "other.npz": "no __poregas_result__",
             "badheader.npz": "unreadable header", "missing.npz": "no such file"}
    for name, words in cases.items():
        with pytest.raises(ResultFileError) as err:
            load_result(tmp_path / name)
        msg = str(err.value)
        assert msg.startswith(str(tmp_path / name)) and words in msg and "\n" not in msg, msg


def test_saving_refuses_an_unregistered_type_and_object_arrays(monkeypatch, tmp_path):
    with pytest.raises(TypeError, match="save_result: dict is not a registered result type .*PoreNetwork"):
        save_result({"a": 1}, tmp_path / "x.npz")
    monkeypatch.setattr(results_module, "_KINDS", dict(results_module._KINDS))

    @register_result(kind="objects")
    @dataclass
    class Bad:
        def to_record(self):
            return {}, {"labels": np.array(["a", 1], dtype=object)}

        @classmethod
        def from_record(cls, meta, arrays, version):
            return cls()

    with pytest.raises(TypeError, match="array 'labels' holds Python objects"):
        save_result(Bad(), tmp_path / "x.npz")
    assert not (tmp_path / "x.npz").exists()


def test_a_new_result_type_registers_and_reads_its_older_versions(monkeypatch, tmp_path):
    """The recipe of the DEM results: a kind, a version, to_record/from_record, Tables for curves."""
    monkeypatch.setattr(results_module, "_KINDS", dict(results_module._KINDS))

    @dataclass
    class Run:
        dt: float
        x: np.ndarray
        curve: Table

        def summary(self):
            return {"dt": self.dt, "n_steps": len(self.curve)}

        def to_record(self):
            return {"dt": self.dt}, {"x": self.x, "curve": self.curve}

        @classmethod
        def from_record(cls, meta, arrays, version):
            dt = meta["dt"] if version >= 2 else meta["dt_ms"] * 1e-3  # version 1 stored milliseconds
            return cls(dt, arrays["x"], arrays["curve"])

    curve = Table(types={"step": int, "energy": float, "event": str})
    for k in range(3):
        curve.append({"step": k, "energy": 0.5 ** k, "event": "bond" if k == 1 else ""})
    register_result(Run, kind="dem_test", version=2)
    run = Run(1e-4, np.arange(6.0).reshape(3, 2), curve)
    back = load_result(save_result(run, tmp_path / "run.npz"), "dem_test")
    assert back.dt == 1e-4 and np.array_equal(back.x, run.x) and back.curve == curve
    assert back.curve.types == {"step": "int64", "energy": "float64", "event": "str"}
    path = save_result(run, tmp_path / "v1.npz")
    _rewrite_header(path, version=1, meta={"dt_ms": 0.25})
    assert load_result(path).dt == 0.25e-3
    with pytest.raises(ValueError, match="kind 'dem_test' is already"):
        register_result(dict, kind="dem_test", to_record=lambda r: ({}, {}), from_record=lambda m, a, v: {})
