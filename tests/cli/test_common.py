"""Shared command-line behaviour: ``--out`` checks, ``--config`` decoding, seeds, interrupts, compile notice."""

import json

import pytest

import poregas.cli.network
from poregas.cli.main import main


def _pack(out, *extra):
    return main(["pack", "--n", "40", "--seed", "1", "--out", str(out), "--quiet", *extra])


@pytest.mark.parametrize("command", ["pack", "network", "drain", "pqs", "study"])
def test_out_that_is_a_file_is_one_line_error_in_every_command(tmp_path, capsys, command):
    assert _pack(tmp_path / "p") == 0
    packing = str(tmp_path / "p/packing.xyzr")
    f = tmp_path / "afile"
    f.write_text("x")
    pos = {"network": [packing], "drain": [packing]}.get(command, [])
    for out in (f, f / "under"):
        argv = [command, *pos, "--out", str(out), "--quiet"]
        if command == "pqs":
            argv += ["--geometry", "gap2d"]
        assert main(argv) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "--out" in err[0], err


def test_out_that_cannot_be_created_is_one_line_error(capsys):
    # /proc refuses new folders even to root, so this holds whoever runs the tests
    assert _pack("/proc/poregas-cannot-be-made") == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "cannot write there" in err[0]


def test_config_with_a_utf8_byte_order_mark_is_read(tmp_path):
    cfg = tmp_path / "bom.toml"
    cfg.write_bytes(b"\xef\xbb\xbfn = 30\nseed = 4\n")
    assert main(["pack", "--config", str(cfg), "--out", str(tmp_path / "o"), "--quiet"]) == 0
    assert json.loads((tmp_path / "o/stats.json").read_text())["n"] == 30


def test_config_that_is_not_utf8_names_the_file_and_line(tmp_path, capsys):
    cfg = tmp_path / "bad.toml"
    cfg.write_bytes(b"n = 30\n\xff\xfe junk\n")
    with pytest.raises(SystemExit) as exc:
        main(["pack", "--config", str(cfg), "--out", str(tmp_path / "o")])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert f"{cfg}:2: not UTF-8" in err and "Traceback" not in err


def test_negative_seed_names_the_option(tmp_path, capsys):
    with pytest.raises(SystemExit):
        _pack(tmp_path / "o", "--seed", "-1")
    assert "argument --seed: must be >= 0 (seeds are non-negative integers), got -1" in capsys.readouterr().err


def test_ctrl_c_is_one_line_and_exit_code_130(tmp_path, capsys, monkeypatch):
    def interrupted(args):
        raise KeyboardInterrupt

    monkeypatch.setattr(poregas.cli.network, "run", interrupted)
    assert main(["network", "whatever.xyzr", "--out", str(tmp_path)]) == 130
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["poregas network: interrupted; no half-written output was left (files are written whole "
                   "or not at all); rerun the command to start again"]
