"""VTK UnstructuredGrid writer: independent readers (meshio; VTK where installed) get back the points, every
cell block and every point and cell array bit for bit; bad input is refused naming it."""

import numpy as np
import pytest

from poregas.io.vtk import write_vtu

meshio = pytest.importorskip("meshio")


def _mesh(dim=3):
    """5 points, 2 vertex cells and 3 lines, arrays of several dtypes on both."""
    rng = np.random.default_rng(11)
    x = rng.uniform(-1.0, 2.0, (5, dim))
    point_data = {"r": rng.uniform(0.1, 0.2, 5), "id": np.arange(5, dtype=np.int64) * 3_000_000_019,
                  "v": rng.standard_normal((5, dim)), "flag": np.array([1, 0, 0, 1, 1], bool)}
    cells = {"vertex": np.array([[0], [4]]), "line": np.array([[0, 1], [1, 2], [3, 4]], dtype=np.int32)}
    cell_data = {"f": rng.standard_normal(5), "k": np.arange(5, dtype=np.uint8)}
    return x, point_data, cells, cell_data


@pytest.mark.parametrize("encoding", ["raw", "base64"])
@pytest.mark.parametrize("dim", [2, 3])
def test_meshio_reads_the_points_cells_and_arrays_written(tmp_path, encoding, dim):
    x, pdata, cells, cdata = _mesh(dim)
    path = write_vtu(tmp_path / "m.vtu", x, point_data=pdata, cells=cells, cell_data=cdata, encoding=encoding)
    m = meshio.read(path)
    x3 = np.column_stack([x, np.zeros(5)]) if dim == 2 else x
    np.testing.assert_array_equal(m.points, x3)
    assert [(c.type, c.data.tolist()) for c in m.cells] == [("vertex", [[0], [4]]), ("line", [[0, 1], [1, 2], [3, 4]])]
    np.testing.assert_array_equal(m.point_data["r"].ravel(), pdata["r"])
    np.testing.assert_array_equal(m.point_data["id"].ravel(), pdata["id"])
    np.testing.assert_array_equal(m.point_data["flag"].ravel(), pdata["flag"].astype(np.uint8))
    v3 = np.column_stack([pdata["v"], np.zeros(5)]) if dim == 2 else pdata["v"]
    np.testing.assert_array_equal(m.point_data["v"], v3)  # 2D vectors get a zero z component
    for name in ("f", "k"):  # one row per cell over the blocks in order
        np.testing.assert_array_equal(np.concatenate([b.ravel() for b in m.cell_data[name]]), cdata[name])
    assert m.cell_data["k"][0].dtype == np.uint8


def test_vtk_library_reads_the_same_points_cells_and_arrays(tmp_path):
    """Independent reader: VTK's own vtkXMLUnstructuredGridReader (skipped unless ``vtk`` is importable)."""
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import vtk_to_numpy

    x, pdata, cells, cdata = _mesh()
    path = write_vtu(tmp_path / "m.vtu", x, point_data=pdata, cells=cells, cell_data=cdata)
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(path))
    reader.Update()
    grid = reader.GetOutput()
    assert grid.GetNumberOfPoints() == 5 and grid.GetNumberOfCells() == 5
    np.testing.assert_array_equal(vtk_to_numpy(grid.GetPoints().GetData()), x)
    assert [grid.GetCellType(k) for k in range(5)] == [1, 1, 3, 3, 3]
    np.testing.assert_array_equal(vtk_to_numpy(grid.GetPointData().GetArray("id")), pdata["id"])
    np.testing.assert_array_equal(vtk_to_numpy(grid.GetCellData().GetArray("f")), cdata["f"])


@pytest.mark.parametrize("kwargs, message", [
    ({"cells": {"hexahedron": [[0] * 8]}}, "cell kind 'hexahedron' is not one of vertex, line, triangle, tetra"),
    ({"cells": {"line": [[0, 1, 2]]}}, r"line cells must be integer point indices of shape \(m, 2\)"),
    ({"cells": {"line": [[0, 5]]}}, r"line cells index points 0..4, got 0..5"),
    ({"cell_data": {"f": np.ones(2)}}, "cell_data needs cells"),
    ({"cells": {"line": [[0, 1]]}, "cell_data": {"f": np.ones(2)}}, r"'f' has shape \(2,\), expected \(1,\)"),
    ({"point_data": {"a<b": np.ones(5)}}, "bad array name"),
    ({"encoding": "zlib"}, "encoding must be 'raw' or 'base64'"),
])
def test_bad_input_is_refused_in_one_line_naming_it(tmp_path, kwargs, message):
    with pytest.raises(ValueError, match=f"write_vtu: .*{message}"):
        write_vtu(tmp_path / "x.vtu", np.zeros((5, 3)), **kwargs)
    assert not (tmp_path / "x.vtu").exists()
