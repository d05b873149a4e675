"""VTK ImageData writer: the XML parses, and the values, extent, origin and spacing come back."""

import base64
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from poregas.io.vtk import read_vti, write_vti


def _field3d():
    rng = np.random.default_rng(3)
    return rng.standard_normal((5, 4, 3))


def test_base64_file_parses_with_xml_etree_and_values_round_trip(tmp_path):
    phi = _field3d()
    path = write_vti(tmp_path / "phi.vti", {"phi": phi}, spacing=0.08, origin=(0.04, 0.04, 0.04), encoding="base64")
    root = ET.parse(path).getroot()
    assert root.get("type") == "ImageData" and root.get("header_type") == "UInt64"
    image = root.find("ImageData")
    assert image.get("WholeExtent").split() == ["0", "4", "0", "3", "0", "2"]
    assert [float(v) for v in image.get("Spacing").split()] == [0.08, 0.08, 0.08]
    da = image.find("Piece/PointData/DataArray")
    assert da.get("Name") == "phi" and da.get("type") == "Float64"
    text = "".join(da.text.split())
    nbytes = int(np.frombuffer(base64.b64decode(text[:12]), np.uint64)[0])
    assert nbytes == phi.size * 8
    values = np.frombuffer(base64.b64decode(text[12:]), np.float64)
    # VTK order: x runs fastest, so value (i, j, k) sits at i + nx*(j + ny*k)
    i, j, k = 3, 2, 1
    assert values[i + 5 * (j + 4 * k)] == phi[i, j, k]
    np.testing.assert_array_equal(values.reshape(phi.shape, order="F"), phi)


@pytest.mark.parametrize("encoding", ["raw", "base64"])
def test_several_fields_of_different_dtypes_round_trip_exactly(tmp_path, encoding):
    phi = _field3d()
    psi = phi.astype(np.float32) * 2
    nw = phi > 0
    label = np.arange(phi.size, dtype=np.int32).reshape(phi.shape)
    path = write_vti(tmp_path / "f.vti", {"phi": phi, "psi": psi, "nw": nw, "label": label}, spacing=(1, 2, 3), encoding=encoding)
    img = read_vti(path)
    assert img.shape == (5, 4, 3)
    np.testing.assert_array_equal(img.spacing, [1, 2, 3])
    np.testing.assert_array_equal(img.fields["phi"], phi)
    np.testing.assert_array_equal(img.fields["psi"], psi)
    assert img.fields["psi"].dtype == np.float32
    np.testing.assert_array_equal(img.fields["nw"], nw.astype(np.uint8))
    np.testing.assert_array_equal(img.fields["label"], label)


def test_raw_appended_header_is_well_formed_xml_before_the_binary_block(tmp_path):
    path = write_vti(tmp_path / "a.vti", {"a": np.ones((2, 2, 2))}, spacing=1.0)
    raw = path.read_bytes()
    head = raw[: raw.index(b"<AppendedData")] + b"</VTKFile>"
    da = ET.fromstring(head).find("ImageData/Piece/PointData/DataArray")
    assert da.get("format") == "appended" and da.get("offset") == "0"
    block = raw[raw.index(b"_", raw.index(b"<AppendedData")) + 1 :]
    assert int(np.frombuffer(block[:8], np.uint64)[0]) == 64
    np.testing.assert_array_equal(np.frombuffer(block[8:72], np.float64), np.ones(8))


def test_2d_field_is_a_single_slab_and_reads_back_2d(tmp_path):
    f = np.arange(12.0).reshape(4, 3)
    img = read_vti(write_vti(tmp_path / "f.vti", {"f": f}, spacing=0.5, origin=(1.0, 2.0)))
    assert img.shape == (4, 3)
    np.testing.assert_array_equal(img.origin, [1.0, 2.0, 0.0])
    np.testing.assert_array_equal(img.fields["f"], f)


def test_vector_field_components_are_interleaved_per_point(tmp_path):
    s = np.zeros((3, 2, 2))
    v = np.stack([s + 1, s + 2, s + 3], axis=-1)
    v[1, 0, 1] = [7, 8, 9]
    img = read_vti(write_vti(tmp_path / "v.vti", {"s": s, "v": v}, spacing=1.0, encoding="base64"))
    np.testing.assert_array_equal(img.fields["v"], v)


@pytest.mark.parametrize(
    "fields, kwargs, message",
    [
        ({}, {"spacing": 1.0}, "no fields"),
        ({"a": np.ones(4)}, {"spacing": 1.0}, "2D or 3D"),
        ({"a": np.ones((2, 2)), "b": np.ones((3, 2))}, {"spacing": 1.0}, "expected"),
        ({"a": np.ones((2, 2))}, {"spacing": 0.0}, "spacing"),
        ({"a": np.ones((2, 2))}, {"spacing": 1.0, "encoding": "zlib"}, "encoding"),
        ({"a": np.ones((2, 2), dtype=complex)}, {"spacing": 1.0}, "dtype"),
    ],
)
def test_bad_input_is_refused_with_a_message_naming_it(tmp_path, fields, kwargs, message):
    with pytest.raises(ValueError, match=message):
        write_vti(tmp_path / "x.vti", fields, **kwargs)
