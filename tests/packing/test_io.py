import numpy as np
import pytest

from poregas.packing import Box, Packing, PackingFileError, read_packing, write_packing


def _pack(dim=3):
    rng = np.random.default_rng(0)
    return Packing(rng.random((20, dim)) * 10, rng.random(20) * 0.5 + 0.2, Box([10.0] * dim))


@pytest.mark.parametrize("suffix", [".xyzr", ".npz"])
@pytest.mark.parametrize("dim", [2, 3])
def test_round_trip_is_exact(tmp_path, suffix, dim):
    pack = _pack(dim)
    back = read_packing(write_packing(tmp_path / f"p{suffix}", pack), max_overlap=np.inf)  # random, overlapping grains
    assert back.periodic and np.array_equal(back.centers, pack.centers) and np.array_equal(back.radii, pack.radii)
    assert np.array_equal(back.box.lengths, pack.box.lengths)


def test_no_box_line_means_a_finite_pack(tmp_path):
    f = tmp_path / "f.xyzr"
    f.write_text("0 0 0 1\n3 0 0 1\n")
    pack = read_packing(f)
    assert not pack.periodic and pack.n == 2


def test_centres_outside_the_box_are_wrapped(tmp_path):
    f = tmp_path / "w.xyzr"
    f.write_text("# box: 10 10 10\n-4 12 5 1\n")
    assert np.allclose(read_packing(f).centers, [[6, 2, 5]])


@pytest.mark.parametrize(
    "text, msg",
    [
        ("# box: 10 10 10\n1 2 3 1\n1 2 nan 1\n", ":3: NaN"),
        ("1 2 3 1\n1 2 3 -1\n", ":2: radius must be > 0"),
        ("1 2 3 1\n1 2 3 1 5\n", ":2: expected 4 columns"),
        ("1 2 3 1\n1 2 abc 1\n", ":2: 'abc' is not a number"),
        ("# box: 4 4 4\n1 1 1 3\n", ":2: grain of radius 3 has diameter 6, larger than the periodic box length Lx 4"),
        ("# only a comment\n\n", "no grains"),
        ("1 2 3 1\n1 2 1\n", ":2: 3 columns, but the first grain line had 4"),
        ("# box: 10 10\n1 2 3 1\n", ":1: box has 2 lengths"),
        ("# box: 10 x 10\n1 2 3 1\n", ":1: box line"),
    ],
)
def test_bad_files_are_refused_with_the_line_named(tmp_path, text, msg):
    f = tmp_path / "bad.xyzr"
    f.write_text(text)
    with pytest.raises(PackingFileError, match=msg.replace("(", r"\(")):
        read_packing(f)


def test_missing_file_is_named(tmp_path):
    with pytest.raises(PackingFileError, match="no such file"):
        read_packing(tmp_path / "nope.xyzr")


def test_packing_rows_are_savetxt_bytes():
    import io as _io

    from poregas.packing.io import _rows_text

    rng = np.random.default_rng(3)
    data = np.concatenate([rng.random((250, 4)) * 10.0 ** rng.integers(-20, 20, (250, 1)), -rng.random((7, 4))])
    want = _io.StringIO()
    np.savetxt(want, data, fmt="%.17g")
    assert _rows_text(data, rows_per_chunk=100) == want.getvalue()
