import numpy as np
import pytest

from poregas.levelset.images import read_binary_image


def test_read_binary_image_reads_npy_raw_and_tiff_the_same(tmp_path):
    import tifffile

    rng = np.random.default_rng(0)
    img = (rng.random((6, 5, 4)) > 0.6).astype(np.uint8) * 255
    np.save(tmp_path / "a.npy", img)
    img.ravel(order="F").tofile(tmp_path / "a.raw")
    stack = np.ascontiguousarray(np.moveaxis(img, 2, 0).swapaxes(1, 2))  # (z, y, x) pages
    tifffile.imwrite(tmp_path / "a.tif", stack, photometric="minisblack")
    expect = img == 255
    assert np.array_equal(read_binary_image(tmp_path / "a.npy"), expect)
    assert np.array_equal(read_binary_image(tmp_path / "a.raw", shape=(6, 5, 4)), expect)
    assert np.array_equal(read_binary_image(tmp_path / "a.tif"), expect)


def test_read_binary_image_refuses_grey_levels_and_uniform_images(tmp_path):
    np.save(tmp_path / "grey.npy", np.arange(8).reshape(2, 4))
    with pytest.raises(ValueError, match="not binary"):
        read_binary_image(tmp_path / "grey.npy")
    np.save(tmp_path / "one.npy", np.ones((3, 3)))
    with pytest.raises(ValueError, match="no pore or no grain"):
        read_binary_image(tmp_path / "one.npy")
    np.zeros(5, np.uint8).tofile(tmp_path / "x.raw")
    with pytest.raises(ValueError, match="do not fill"):
        read_binary_image(tmp_path / "x.raw", shape=(2, 2))


def test_grain_value_picks_which_voxel_value_is_grain(tmp_path):
    img = np.zeros((8, 4), np.uint8)
    img[:, 0] = 1
    np.save(tmp_path / "a.npy", img)
    assert np.array_equal(read_binary_image(tmp_path / "a.npy"), img == 1)                   # larger = grain
    assert np.array_equal(read_binary_image(tmp_path / "a.npy", grain_value=0), img == 0)    # PoreSpy: True = pore
    with pytest.raises(ValueError, match="grain value 7 is not in the image"):
        read_binary_image(tmp_path / "a.npy", grain_value=7)


def test_raw_dtype_outside_the_list_is_refused_naming_the_allowed_ones(tmp_path):
    np.zeros(4, np.uint8).tofile(tmp_path / "x.raw")
    with pytest.raises(ValueError, match="'foo' is not one of uint8, int8, uint16"):
        read_binary_image(tmp_path / "x.raw", shape=(2, 2), dtype="foo")


def test_pore_face_warning_flags_an_image_whose_pores_miss_the_inlet_or_outlet():
    from poregas.levelset.images import pore_face_warning

    grain = np.zeros((10, 6), bool)
    grain[:, [0, -1]] = True                  # a channel open at both ends
    assert pore_face_warning(grain, "x-", "x+") is None
    inverted = ~grain                         # pore only along the side walls: fine too (it touches both)
    assert pore_face_warning(inverted, "x-", "x+") is None
    closed = grain.copy()
    closed[0] = closed[-1] = True             # capped at both ends, as an inverted rimmed image would be
    msg = pore_face_warning(closed, "x-", "x+")
    assert "x- and x+ faces" in msg and "--grain-value" in msg
    assert "x+ face" in pore_face_warning(np.vstack([grain, np.ones((1, 6), bool)]), "x-", "x+")
    assert pore_face_warning(closed, "x-", None) is not None
