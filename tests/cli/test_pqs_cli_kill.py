"""``poregas pqs`` killed outright (no handler runs) resumes on the rerun to the uninterrupted table.

The kill is made in-process and at a chosen moment, so the test is deterministic:
an exception no code of poregas catches is raised while the third checkpoint is
being written, and the temporary file a real kill (SIGKILL) would leave beside the
checkpoint is put there. The Ctrl-C path (exit 130 and its message) is
``test_ctrl_c_exits_130_saying_rerun_and_the_rerun_ends_with_the_uninterrupted_table``.
"""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from poregas.cli.main import main
from poregas.io import read_csv

# a coarse two-disk gap: g = 0.5, 8 cells across it, curvature steps of 0.1 (9 steps to the Haines jump)
ARGS = ["pqs", "--geometry", "gap2d", "--gap", "0.5", "--dx", "0.0625", "--curvature-start", "3.4",
        "--dkappa", "0.1", "--quiet", "--no-vtk"]


class Killed(BaseException):
    """Stands for SIGKILL: not an Exception, not KeyboardInterrupt, so nothing in poregas handles it."""


def _checkpoint_rows(path) -> int:
    with np.load(path, allow_pickle=False) as z:
        return len(json.loads(str(z["__checkpoint__"]))["state"]["rows"])


def test_run_killed_while_writing_a_checkpoint_resumes_to_the_same_table(tmp_path, monkeypatch):
    ref = tmp_path / "ref"
    assert main(ARGS + ["--out", str(ref)]) == 0
    n_ref = len(read_csv(ref / "pqs.csv")["step"])
    out = tmp_path / "killed"
    ckpt = out / "checkpoint" / "checkpoint.npz"
    replace = os.replace
    saves = []

    def killed_on_the_third_checkpoint(src, dst, *a, **k):
        if os.fspath(dst) == os.fspath(ckpt):
            saves.append(1)
            if len(saves) == 3:
                raise Killed
        return replace(src, dst, *a, **k)

    monkeypatch.setattr(os, "replace", killed_on_the_third_checkpoint)
    with pytest.raises(Killed):
        main(ARGS + ["--out", str(out)])
    monkeypatch.setattr(os, "replace", replace)
    assert 3 < n_ref                                       # the kill came before the end of the run
    assert _checkpoint_rows(ckpt) == 2                     # the last checkpoint written whole is kept
    assert not (out / "pqs.csv").exists()                  # no table of a run that did not finish
    (ckpt.parent / ".checkpoint.npz.k1ll3d.tmp").write_bytes(b"PK\x03\x04 half a checkpoint")
    assert main(ARGS + ["--out", str(out)]) == 0
    assert (out / "pqs.csv").read_text() == (ref / "pqs.csv").read_text()
