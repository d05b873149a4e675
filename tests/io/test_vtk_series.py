"""VTK PolyData frames and the .pvd time series: the XML parses, arrays decode back bit for bit,
the collection lists every frame with its time, and a failed frame leaves the previous series valid."""

import base64
import os
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from poregas.io import files as io_files
from poregas.io.vtk import read_pvd, read_vtp, write_vtp
from poregas.io.vtk_series import VTKSeries


def _grains(n=6, m=4, dim=3):
    """Grains with radii, velocities, ids and flags; m contact lines with forces."""
    rng = np.random.default_rng(7)
    x = rng.uniform(0.0, 1e-3, (n, dim))
    r = rng.uniform(1e-4, 2e-4, n)
    v = rng.standard_normal((n, dim))
    lines = np.stack([np.arange(m), np.arange(1, m + 1) % n], axis=1)
    fn = rng.uniform(0.0, 5.0, m)
    fs = rng.standard_normal((m, dim))
    return x, r, v, lines, fn, fs


def _decode_base64(da):
    """Independent decoding of an inline VTK binary array: 8-byte length, then the bytes."""
    text = "".join(da.text.split())
    nbytes = int(np.frombuffer(base64.b64decode(text[:12]), np.uint64)[0])
    dtype = {"Float64": np.float64, "Float32": np.float32, "Int64": np.int64, "UInt8": np.uint8, "Int32": np.int32}[da.get("type")]
    values = np.frombuffer(base64.b64decode(text[12:]), dtype)
    assert values.nbytes == nbytes
    return values


def test_base64_vtp_parses_with_xml_etree_and_every_array_decodes_to_the_written_values(tmp_path):
    x, r, v, lines, fn, fs = _grains()
    path = write_vtp(tmp_path / "g.vtp", x, radius=r, point_data={"velocity": v}, lines=lines,
                     cell_data={"normal_force": fn, "shear_force": fs}, encoding="base64")
    root = ET.parse(path).getroot()
    assert root.get("type") == "PolyData" and root.get("header_type") == "UInt64"
    piece = root.find("PolyData/Piece")
    assert piece.get("NumberOfPoints") == "6" and piece.get("NumberOfLines") == "4" and piece.get("NumberOfVerts") == "0"
    np.testing.assert_array_equal(_decode_base64(piece.find("Points/DataArray")).reshape(6, 3), x)
    pd = {da.get("Name"): da for da in piece.findall("PointData/DataArray")}
    assert list(pd) == ["radius", "velocity"] and piece.find("PointData").get("Scalars") == "radius"
    np.testing.assert_array_equal(_decode_base64(pd["radius"]), r)
    assert pd["velocity"].get("NumberOfComponents") == "3"
    np.testing.assert_array_equal(_decode_base64(pd["velocity"]).reshape(6, 3), v)
    ln = {da.get("Name"): da for da in piece.findall("Lines/DataArray")}
    np.testing.assert_array_equal(_decode_base64(ln["connectivity"]), lines.ravel())
    np.testing.assert_array_equal(_decode_base64(ln["offsets"]), [2, 4, 6, 8])
    cd = {da.get("Name"): da for da in piece.findall("CellData/DataArray")}
    np.testing.assert_array_equal(_decode_base64(cd["normal_force"]), fn)
    np.testing.assert_array_equal(_decode_base64(cd["shear_force"]).reshape(4, 3), fs)


@pytest.mark.parametrize("encoding", ["raw", "base64"])
def test_vtp_round_trips_points_lines_and_arrays_of_every_dtype_exactly(tmp_path, encoding):
    x, r, v, lines, fn, fs = _grains()
    ids = np.arange(6, dtype=np.int64) * 1_000_000_007
    fixed = np.array([True, False, False, True, False, False])
    f32 = v.astype(np.float32)
    path = write_vtp(tmp_path / "g.vtp", x, radius=r,
                     point_data={"velocity": v, "id": ids, "fixed": fixed, "f32": f32},
                     lines=lines.astype(np.int32), cell_data={"normal_force": fn, "shear_force": fs}, encoding=encoding)
    d = read_vtp(path)
    np.testing.assert_array_equal(d.points, x)
    np.testing.assert_array_equal(d.point_data["radius"], r)
    np.testing.assert_array_equal(d.point_data["velocity"], v)
    np.testing.assert_array_equal(d.point_data["id"], ids)
    assert d.point_data["id"].dtype == np.int64
    np.testing.assert_array_equal(d.point_data["fixed"], fixed.astype(np.uint8))
    assert d.point_data["f32"].dtype == np.float32
    np.testing.assert_array_equal(d.point_data["f32"], f32)
    np.testing.assert_array_equal(d.lines, lines)
    np.testing.assert_array_equal(d.cell_data["normal_force"], fn)
    np.testing.assert_array_equal(d.cell_data["shear_force"], fs)


def test_2d_disks_get_z_zero_and_2d_vectors_a_zero_z_component(tmp_path):
    x, r, v, lines, _fn, fs = _grains(dim=2)
    omega = np.linspace(-1.0, 1.0, 6)  # 2D angular velocity: a scalar per disk
    d = read_vtp(write_vtp(tmp_path / "d.vtp", x, radius=r, point_data={"velocity": v, "omega": omega},
                           lines=lines, cell_data={"shear_force": fs}))
    np.testing.assert_array_equal(d.points, np.column_stack([x, np.zeros(6)]))
    np.testing.assert_array_equal(d.point_data["velocity"], np.column_stack([v, np.zeros(6)]))
    np.testing.assert_array_equal(d.point_data["omega"], omega)
    np.testing.assert_array_equal(d.cell_data["shear_force"], np.column_stack([fs, np.zeros(4)]))


def test_a_frame_without_contacts_holds_an_empty_line_set(tmp_path):
    x, r, *_ = _grains()
    d = read_vtp(write_vtp(tmp_path / "e.vtp", x, radius=r, lines=np.zeros((0, 2), int),
                           cell_data={"normal_force": np.zeros(0)}))
    assert d.lines.shape == (0, 2) and d.cell_data["normal_force"].shape == (0,)
    np.testing.assert_array_equal(d.points, x)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"points": np.zeros((3, 4))}, "points must have shape (n, 2) or (n, 3)"),
        ({"points": np.array([[0.0, np.nan, 0.0]])}, "points must be finite (row 0"),
        ({"radius": np.array([1.0, -1.0])}, "radius must be finite and > 0"),
        ({"radius": np.ones(3)}, "radius has shape (3,), expected (2,)"),
        ({"point_data": {"v": np.ones((3, 3))}}, "point_data: 'v' has shape (3, 3), expected (2,) or (2, k)"),
        ({"point_data": {"v": np.array(["a", "b"])}}, "point_data: 'v' has unsupported dtype"),
        ({"lines": np.array([[0, 2]])}, "lines index points 0..1, got 0..2"),
        ({"lines": np.array([[0.0, 1.0]])}, "lines must be integer point indices"),
        ({"cell_data": {"fn": np.ones(1)}}, "cell_data needs lines"),
        ({"lines": np.array([[0, 1]]), "cell_data": {"fn": np.ones(2)}}, "cell_data: 'fn' has shape (2,), expected (1,)"),
        ({"point_data": {"a<b": np.ones(2)}}, "bad array name 'a<b'"),
        ({"encoding": "ascii"}, "encoding must be 'raw' or 'base64'"),
    ],
)
def test_bad_input_is_refused_in_one_line_naming_the_argument(tmp_path, kwargs, message):
    args = {"points": np.zeros((2, 3)), **kwargs}
    with pytest.raises(ValueError) as err:
        write_vtp(tmp_path / "bad.vtp", args.pop("points"), **args)
    assert message in str(err.value) and "\n" not in str(err.value)
    assert not list(tmp_path.iterdir())


def test_pvd_lists_every_frame_in_order_with_its_exact_time(tmp_path):
    x, r, v, lines, fn, _ = _grains()
    series = VTKSeries(tmp_path / "vtk", "grains")
    times = [0.0, 0.1 + 0.2, 1e-7 / 3, 2.5]  # 0.30000000000000004 and 3.33e-08 must survive as written
    times = sorted(times)
    for k, t in enumerate(times):
        series.write(t, x + k, radius=r, point_data={"velocity": v}, lines=lines, cell_data={"normal_force": fn * k})
    root = ET.parse(tmp_path / "vtk" / "grains.pvd").getroot()
    assert root.get("type") == "Collection"
    ds = root.findall("Collection/DataSet")
    assert [d.get("file") for d in ds] == [f"grains_{k:05d}.vtp" for k in range(4)]
    assert [float(d.get("timestep")) for d in ds] == times
    assert [(t, p.name) for t, p in read_pvd(series.pvd_path)] == [(t, f"grains_{k:05d}.vtp") for k, t in enumerate(times)]
    assert [p for _, p in series.frames] == [tmp_path / "vtk" / f"grains_{k:05d}.vtp" for k in range(4)]
    for k, (_, p) in enumerate(read_pvd(series.pvd_path)):
        d = read_vtp(p)
        np.testing.assert_array_equal(d.points, x + k)
        np.testing.assert_array_equal(d.cell_data["normal_force"], fn * k)


def test_frame_times_must_be_finite_and_increase(tmp_path):
    series = VTKSeries(tmp_path, "g")
    series.write(1.0, np.zeros((1, 3)))
    for t, msg in ((1.0, "time 1.0 must be after the previous frame's, 1.0"), (float("nan"), "time must be finite")):
        with pytest.raises(ValueError, match=msg.replace("(", r"\(").replace(".", r"\.")):
            series.write(t, np.zeros((1, 3)))
    assert len(read_pvd(series.pvd_path)) == 1


def test_a_frame_with_bad_input_leaves_the_previous_pvd_intact_and_the_next_frame_takes_its_number(tmp_path):
    series = VTKSeries(tmp_path, "g")
    series.write(0.0, np.zeros((2, 3)), radius=np.ones(2))
    before = series.pvd_path.read_bytes()
    with pytest.raises(ValueError, match="radius has shape"):
        series.write(1.0, np.zeros((2, 3)), radius=np.ones(3))
    assert series.pvd_path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["g.pvd", "g_00000.vtp"]
    series.write(1.0, np.ones((2, 3)), radius=np.ones(2))
    assert [p.name for _, p in read_pvd(series.pvd_path)] == ["g_00000.vtp", "g_00001.vtp"]


def _failing_replace(monkeypatch, suffix):
    """Make the atomic rename of any file ending in ``suffix`` fail like a full disk."""
    real = os.replace

    def replace(src, dst):
        if str(dst).endswith(suffix):
            raise OSError(28, "No space left on device")
        return real(src, dst)

    monkeypatch.setattr(io_files.os, "replace", replace)


def test_a_frame_that_fails_to_write_leaves_the_previous_series_valid(tmp_path, monkeypatch):
    series = VTKSeries(tmp_path, "g")
    series.write(0.0, np.zeros((2, 3)))
    before = series.pvd_path.read_bytes()
    with monkeypatch.context() as mp:
        _failing_replace(mp, "g_00001.vtp")
        with pytest.raises(OSError):
            series.write(1.0, np.ones((2, 3)))
    assert series.pvd_path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["g.pvd", "g_00000.vtp"]  # no half-written frame either
    series.write(1.0, np.ones((2, 3)))
    assert [p.name for _, p in read_pvd(series.pvd_path)] == ["g_00000.vtp", "g_00001.vtp"]


def test_a_collection_that_fails_to_rewrite_keeps_its_previous_content_and_frame_list(tmp_path, monkeypatch):
    series = VTKSeries(tmp_path, "g")
    series.write(0.0, np.zeros((2, 3)))
    before = series.pvd_path.read_bytes()
    with monkeypatch.context() as mp:
        _failing_replace(mp, "g.pvd")
        with pytest.raises(OSError):
            series.write(1.0, np.ones((2, 3)))
    assert series.pvd_path.read_bytes() == before
    assert [p.name for _, p in series.frames] == ["g_00000.vtp"]
    series.write(1.0, 2 * np.ones((2, 3)))  # retries the same number, now listed
    frames = read_pvd(series.pvd_path)
    assert [(t, p.name) for t, p in frames] == [(0.0, "g_00000.vtp"), (1.0, "g_00001.vtp")]
    np.testing.assert_array_equal(read_vtp(frames[1][1]).points, 2 * np.ones((2, 3)))


def test_a_resumed_series_replaces_the_frames_after_its_checkpoint_and_continues_numbering(tmp_path):
    first = VTKSeries(tmp_path, "g")
    for t in (0.0, 1.0, 2.0, 3.0):
        first.write(t, np.full((1, 3), t))
    resumed = VTKSeries(tmp_path, "g", resume=True)
    assert [t for t, _ in resumed.frames] == [0.0, 1.0, 2.0, 3.0]
    resumed.write(2.0, np.full((1, 3), 20.0))  # the run resumed from a checkpoint at t = 1.5
    resumed.write(2.5, np.full((1, 3), 25.0))
    frames = read_pvd(resumed.pvd_path)
    assert [(t, p.name) for t, p in frames] == [(0.0, "g_00000.vtp"), (1.0, "g_00001.vtp"), (2.0, "g_00002.vtp"), (2.5, "g_00003.vtp")]
    assert [read_vtp(p).points[0, 0] for _, p in frames] == [0.0, 1.0, 20.0, 25.0]
    fresh = VTKSeries(tmp_path, "g")  # not resumed: a new series replaces the collection at its first frame
    fresh.write(5.0, np.zeros((1, 3)))
    assert [(t, p.name) for t, p in read_pvd(fresh.pvd_path)] == [(5.0, "g_00000.vtp")]


@pytest.mark.parametrize("name", ["", "a/b", ".hidden", "a b", "x<y"])
def test_series_name_must_be_a_plain_file_stem(tmp_path, name):
    with pytest.raises(ValueError, match="VTKSeries: name must be"):
        VTKSeries(tmp_path, name)


@pytest.mark.parametrize("encoding", ["raw", "base64"])
def test_vtk_library_reads_the_same_points_lines_and_arrays(tmp_path, encoding):
    """Independent reader: VTK's own vtkXMLPolyDataReader (skipped unless ``vtk`` is importable)."""
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import vtk_to_numpy

    x, r, v, lines, fn, fs = _grains()
    path = write_vtp(tmp_path / "g.vtp", x, radius=r, point_data={"velocity": v}, lines=lines,
                     cell_data={"normal_force": fn, "shear_force": fs}, encoding=encoding)
    reader = vtk.vtkXMLPolyDataReader()
    reader.SetFileName(str(path))
    reader.Update()
    poly = reader.GetOutput()
    assert poly.GetNumberOfPoints() == 6 and poly.GetNumberOfLines() == 4 and poly.GetNumberOfCells() == 4
    np.testing.assert_array_equal(vtk_to_numpy(poly.GetPoints().GetData()), x)
    np.testing.assert_array_equal(vtk_to_numpy(poly.GetPointData().GetArray("radius")), r)
    np.testing.assert_array_equal(vtk_to_numpy(poly.GetPointData().GetArray("velocity")), v)
    np.testing.assert_array_equal(vtk_to_numpy(poly.GetCellData().GetArray("normal_force")), fn)
    np.testing.assert_array_equal(vtk_to_numpy(poly.GetCellData().GetArray("shear_force")), fs)
    cells = vtk_to_numpy(poly.GetLines().GetConnectivityArray())
    np.testing.assert_array_equal(cells, lines.ravel())


def test_series_of_vtu_and_vti_frames_lists_them_with_their_suffix_and_meshio_reads_the_vtu(tmp_path):
    meshio = pytest.importorskip("meshio")
    from poregas.io.vtk import read_vti

    vtu = VTKSeries(tmp_path, "net", kind="vtu")
    for t in (1.5, 2.0):
        vtu.write(t, np.array([[0.0, 0.0], [t, 1.0]]), point_data={"state": np.array([0, 2], np.uint8)},
                  cells={"line": [[0, 1]]})
    assert [(t, p.name) for t, p in read_pvd(tmp_path / "net.pvd")] == [(1.5, "net_00000.vtu"), (2.0, "net_00001.vtu")]
    m = meshio.read(tmp_path / "net_00001.vtu")
    np.testing.assert_array_equal(m.points, [[0, 0, 0], [2, 1, 0]])
    np.testing.assert_array_equal(m.point_data["state"].ravel(), [0, 2])
    vti = VTKSeries(tmp_path, "phi", kind="vti")
    vti.write(0.25, {"phi": np.arange(6.0).reshape(3, 2)}, spacing=0.5)
    assert read_pvd(vti.pvd_path) == [(0.25, tmp_path / "phi_00000.vti")]
    np.testing.assert_array_equal(read_vti(tmp_path / "phi_00000.vti").fields["phi"], np.arange(6.0).reshape(3, 2))
    with pytest.raises(ValueError, match="VTKSeries: kind must be one of 'vtp', 'vtu', 'vti', got 'vtk'"):
        VTKSeries(tmp_path, "x", kind="vtk")
