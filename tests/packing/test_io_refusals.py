"""``read_packing`` refusals: overlapping grains by line, binary files, byte-order marks, box-size messages."""

from __future__ import annotations

import numpy as np
import pytest

from poregas.packing import PackingFileError, generate_packing, read_packing, write_packing
from poregas.packing.known import finney_pack


def _write(tmp_path, text: str, name: str = "p.xyzr"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_overlapping_grains_are_refused_with_both_line_numbers(tmp_path):
    # centres 0.3 apart, radii 1: overlap 1.7 = 170 % of the radius (the trial's 85 % case is milder)
    path = _write(tmp_path, "# box: 10 10 10\n1 1 1 1\n5 5 5 1\n1.3 1 1 1\n")
    with pytest.raises(PackingFileError, match=r"p\.xyzr: line 2 and line 4 overlap by 170\.0% of the smaller radius"):
        read_packing(path)


def test_a_duplicated_line_is_refused_before_qhull_sees_it(tmp_path):
    path = _write(tmp_path, "0 0 0 1\n3 0 0 1\n0 3 0 1\n0 0 3 1\n# copy\n3 0 0 1\n")
    with pytest.raises(PackingFileError, match=r"line 2 and line 6 have the same centre"):
        read_packing(path)


def test_overlap_through_the_periodic_boundary_is_refused(tmp_path):
    # 0.2 and 9.9 are 0.3 apart through x = 0: overlap 0.5 of r = 0.4 (125 %)
    path = _write(tmp_path, "# box: 10 10 10\n0.2 5 5 0.4\n9.9 5 5 0.4\n")
    with pytest.raises(PackingFileError, match=r"line 2 and line 3 overlap by 125\.0%"):
        read_packing(path)


def test_overlap_just_inside_the_tolerance_is_accepted_and_just_beyond_is_refused(tmp_path):
    # radii 1 and 0.5: 5 % of the smaller radius is 0.025
    ok = _write(tmp_path, "0 0 0 1\n1.476 0 0 0.5\n", "ok.xyzr")
    assert read_packing(ok).n == 2
    bad = _write(tmp_path, "0 0 0 1\n1.474 0 0 0.5\n", "bad.xyzr")
    with pytest.raises(PackingFileError, match=r"overlap by 5\.2% of the smaller radius .* more than 5% is refused"):
        read_packing(bad)
    assert read_packing(bad, max_overlap=0.06).n == 2


def test_npz_overlaps_are_named_by_grain_index(tmp_path):
    path = tmp_path / "p.npz"
    np.savez(path, centers=np.array([[0.0, 0, 0], [4, 0, 0], [4.5, 0, 0]]), radii=np.ones(3), box=np.zeros(0))
    with pytest.raises(PackingFileError, match=r"p\.npz: grain 1 and grain 2 overlap by 150\.0%"):
        read_packing(path)


def test_finneys_measured_pack_and_generated_packs_still_load(tmp_path):
    # Finney's measurement overlaps reach 3.4 % of R, below the 5 % tolerance
    finney = finney_pack()
    _, fraction = finney.excess_overlaps(0.0)
    assert 0.03 < fraction.max() < 0.035
    for seed in (1, 2, 3):
        pack = generate_packing(n=400, distribution="normal", std=0.5, seed=seed)
        assert pack.overlapping_pairs()[0].size == 0
        assert read_packing(write_packing(tmp_path / f"g{seed}.xyzr", pack)).n == 400


def test_a_byte_order_mark_is_ignored(tmp_path):
    path = tmp_path / "bom.xyzr"
    path.write_bytes("\ufeff# box: 10 10 10\n1 1 1 1\n5 5 5 1\n".encode("utf-8"))
    pack = read_packing(path)
    assert pack.periodic and pack.n == 2
    path.write_bytes("\ufeff1 1 1 1\n5 5 5 1\n".encode("utf-8"))
    assert read_packing(path).n == 2


@pytest.mark.parametrize("junk", [b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR" + bytes(range(256)), b"1 2 3 \xff\xfe\x80\n"])
def test_binary_files_are_refused_in_one_printable_line(tmp_path, junk):
    path = tmp_path / "junk.xyzr"
    path.write_bytes(junk)
    with pytest.raises(PackingFileError) as info:
        read_packing(path)
    msg = str(info.value)
    assert "junk.xyzr:1: not a text packing file (binary data" in msg
    assert "\n" not in msg and msg.isprintable() and len(msg) < 200


def test_a_long_bad_token_is_shown_clipped_with_escapes(tmp_path):
    path = _write(tmp_path, "1 1 1 " + "x\u200b" * 100 + "\n")
    with pytest.raises(PackingFileError) as info:
        read_packing(path)
    msg = str(info.value)
    assert msg.endswith("...' is not a number") and "\\u200b" in msg and len(msg) < len(str(path)) + 80


def test_a_grain_wider_than_the_box_names_its_diameter_and_the_box_length(tmp_path):
    path = _write(tmp_path, "# box: 10 12 14\n1 1 1 1\n2 2 2 7\n")
    with pytest.raises(PackingFileError, match=r":3: grain of radius 7 has diameter 14, larger than the periodic box "
                                               r"length Lx 10 \(line 1\)"):
        read_packing(path)
