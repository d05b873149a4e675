"""Result files: atomic, with the umask's permissions, JSON without float noise."""

import json
import os
import stat

import numpy as np
import pytest

from poregas.io.files import atomic_write, write_json


@pytest.mark.parametrize("mask", [0o022, 0o077, 0o002])
def test_atomic_write_gives_the_mode_the_umask_allows(tmp_path, mask):
    old = os.umask(mask)
    try:
        path = atomic_write(tmp_path / "f.txt", "x")
    finally:
        os.umask(old)
    assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~mask


def test_write_json_rounds_float_noise_but_keeps_exact_values_on_request(tmp_path):
    obj = {"c": 6.050000000000001, "a": np.float64(0.1) * 3, "n": np.nan, "k": np.int64(3), "b": True}
    s = json.loads(write_json(tmp_path / "a.json", obj).read_text())
    assert s == {"c": 6.05, "a": 0.3, "n": None, "k": 3, "b": True}
    exact = json.loads(write_json(tmp_path / "b.json", obj, digits=None).read_text())
    assert exact["c"] == 6.050000000000001 and exact["a"] == 0.1 * 3
