"""``poregas pack``: porosity targets, memory refusal, and options that would be ignored or contradict."""

from __future__ import annotations

import json

import pytest

from poregas.cli.main import main
from poregas.packing import read_packing


def _run(argv) -> int:
    try:
        return main(["pack", *argv])
    except SystemExit as e:
        return e.code


def test_porosity_option_gives_that_porosity_and_stats_say_not_jammed(tmp_path):
    out = tmp_path / "p"
    assert _run(["--n", "300", "--porosity", "0.4", "--seed", "2", "--out", str(out), "--quiet"]) == 0
    stats = json.loads((out / "stats.json").read_text())
    assert stats["jammed"] is False and stats["porosity_target"] == 0.4
    assert read_packing(out / "packing.xyzr").porosity == pytest.approx(0.4, abs=1e-12)
    assert stats["max_overlap"] == 0.0
    assert "NOT jammed" in (out / "packing.xyzr").read_text().splitlines()[0]


def test_default_pack_stats_say_jammed_without_target(tmp_path):
    out = tmp_path / "j"
    assert _run(["--n", "150", "--out", str(out), "--quiet"]) == 0
    stats = json.loads((out / "stats.json").read_text())
    assert stats["jammed"] is True and stats["porosity_target"] is None


def test_porosity_below_jamming_is_refused_naming_the_option_and_the_jammed_porosity(tmp_path, capsys):
    assert _run(["--n", "200", "--porosity", "0.3", "--out", str(tmp_path / "x"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert "--porosity 0.3 is below what this pack jams at (0.3" in err
    assert len(err.splitlines()) == 1


def test_help_says_a_porosity_pack_is_not_jammed_and_how_contacts_are_defined(capsys, monkeypatch):
    monkeypatch.setenv("COLUMNS", "1000")  # one line per option: no hyphen-broken words
    assert _run(["--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "NOT jammed" in text and "--contact-gap" in text


def test_more_grains_than_memory_are_refused_before_allocating(tmp_path, capsys):
    out = tmp_path / "big"
    assert _run(["--n", "1000000000000", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "--n = 1000000000000" in err and "GiB" in err and "this machine's" in err
    assert not out.exists()


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--porosity", "1.2"], "--porosity: must be between 0 and 1"),
        (["--porosity", "0"], "--porosity: must be a positive number"),
        (["--distribution", "mono", "--basis", "mass"], "--basis does not apply to --distribution mono"),
        (["--distribution", "normal", "--std", "0.2", "--basis", "mass"], "--basis does not apply to --distribution normal"),
        (["--distribution", "normal", "--std", "0.2", "--sorting", "1.2"], "--sorting: not allowed with argument --std"),
        (["--distribution", "mono", "--std", "0.2"], "--std does not apply to --distribution mono"),
        (["--distribution", "mixture", "--radii", "1", "2", "--fractions", "0.5", "0.6"],
         "--fractions must sum to 1 (number fractions of --radii), they sum to 1.1"),
        (["--distribution", "mixture", "--radii", "1", "2", "--fractions", "1"],
         "--radii has 2 values but --fractions has 1"),
        (["--distribution", "mixture", "--radii", "1", "2"], "--distribution mixture needs --radii and --fractions"),
        (["--distribution", "mixture", "--radii", "1", "2", "--fractions", "0.5", "0.5", "--std", "0.1"],
         "--std does not apply to --distribution mixture"),
        (["--distribution", "mixture", "--radii", "1", "2", "--fractions", "0.5", "0.5", "--mean-radius", "3"],
         "--mean-radius does not apply to --distribution mixture"),
        (["--distribution", "lognormal", "--std", "0.2", "--radii", "1", "2"], "--radii does not apply"),
        (["--distribution", "normal", "--std", "0.2", "--table", "x.csv"], "--table does not apply"),
        (["--radii", "1", "2"], "--radii given without --distribution"),
        (["--seed", "-1"], "--seed: must be >= 0"),
        (["--distribution", "normal", "--sorting", "nan"], "--sorting: must be finite, got nan"),
    ],
)
def test_contradictory_or_ignored_options_are_refused_naming_them(tmp_path, capsys, argv, message):
    out = tmp_path / "o"
    assert _run(["--n", "100", "--out", str(out), "--quiet", *argv]) == 2
    err = capsys.readouterr().err
    assert message in err
    assert not out.exists()


def test_a_table_that_is_a_folder_or_not_text_is_refused_in_one_line_naming_the_option(tmp_path, capsys):
    binary = tmp_path / "sieve.csv"
    binary.write_bytes(b"radius,cdf\n1,0\n\xff\xfe,1\n")
    for table, says in ((tmp_path, "cannot read it: Is a directory"), (binary, "not a text file (not UTF-8)")):
        out = tmp_path / "o"
        assert _run(["--n", "100", "--distribution", "table", "--table", str(table), "--out", str(out)]) == 2
        err = capsys.readouterr().err.strip()
        assert err == f"poregas pack: error: --table {table}: {says}"
        assert not out.exists()
