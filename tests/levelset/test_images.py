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
