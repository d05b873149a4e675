"""poregas.sweep.config: the sweep file's grid, its keys checked against the commands' parsers, run identities."""

from __future__ import annotations

import pytest

from poregas.sweep import SweepConfigError, read_sweep_config, sweep_config


def _sweep(command: str, grid: dict, **kw):
    return sweep_config({"sweep": {"command": command, "grid": grid}}, **kw)


def test_grid_is_the_product_of_the_lists_in_file_order_the_last_key_fastest():
    cfg = _sweep("pack", {"n": [100, 200], "std": [0.1, 0.2, 0.3], "distribution": "normal", "seed": [7, 8]})
    assert len(cfg.runs) == 2 * 3 * 1 * 2 and cfg.keys == ("n", "std", "distribution", "seed")
    assert [r.index for r in cfg.runs] == list(range(12))
    assert [(r.params["n"], r.params["std"], r.params["seed"]) for r in cfg.runs[:4]] == [
        (100, 0.1, 7), (100, 0.1, 8), (100, 0.2, 7), (100, 0.2, 8)]
    assert len({r.identity for r in cfg.runs}) == 12 and all(len(r.id) == 16 for r in cfg.runs)


def test_a_key_of_several_stages_goes_to_each_and_a_stage_table_to_that_stage_only():
    cfg = _sweep("drain", {"n": 300, "seed": [1, 2], "drain": {"sources": [3], "seed": 9}})
    assert [s for s, _ in cfg.runs[0].stages] == ["pack", "drain"]
    assert cfg.runs[0].stages == (("pack", {"n": 300, "seed": 1}), ("drain", {"seed": 9, "sources": 3}))
    assert cfg.keys == ("n", "seed", "drain.sources", "drain.seed")
    plain = _sweep("drain", {"n": 300, "seed": 2})
    assert plain.runs[0].stages == (("pack", {"n": 300, "seed": 2}), ("drain", {"seed": 2}))


def test_an_option_of_several_numbers_takes_a_flat_list_as_one_value_and_a_list_of_lists_as_a_sweep():
    one = _sweep("drain", {"sub_box": [2, 8, 2, 8, 2, 8]})
    assert len(one.runs) == 1 and one.runs[0].params["sub_box"] == [2, 8, 2, 8, 2, 8]
    two = _sweep("drain", {"sub-box": [[2, 8, 2, 8, 2, 8], [1, 9, 1, 9, 1, 9]]})
    assert [r.params["sub-box"] for r in two.runs] == [[2, 8, 2, 8, 2, 8], [1, 9, 1, 9, 1, 9]]
    with pytest.raises(SweepConfigError, match="list of lists, not a mix"):
        _sweep("drain", {"sub_box": [[2, 8, 2, 8, 2, 8], 3]})


def test_identity_counts_defaults_filled_and_changes_with_any_value():
    base = _sweep("pack", {"n": 100, "seed": 1}).runs[0].identity
    assert _sweep("pack", {"n": 100, "seed": 1, "dim": 3}).runs[0].identity == base  # --dim 3 is the default
    assert _sweep("pack", {"n": 100, "seed": 2}).runs[0].identity != base
    assert _sweep("pack", {"n": 101, "seed": 1}).runs[0].identity != base


@pytest.mark.parametrize("command, key, valid", [
    ("pack", "stdd", "mean-radius, method, n, porosity"),
    ("drain", "source", "sources"),
    ("pqs", "kapa-max", "kappa-max"),
    ("dem triaxial", "confinement", "confining"),
    ("dem uniaxial", "bulk", "bulk-modulus"),
])
def test_a_key_that_is_no_option_of_the_command_is_refused_naming_the_file_key_and_valid_options(command, key,
                                                                                                  valid):
    with pytest.raises(SweepConfigError) as err:
        _sweep(command, {key: [1]}, source="s.toml")
    text = str(err.value)
    assert text.startswith(f"s.toml: [sweep.grid] {key!r} is not an option of poregas {command} (options: ")
    assert valid in text and "\n" not in text


def test_output_flags_and_the_chained_packing_are_not_sweep_options():
    with pytest.raises(SweepConfigError, match="'no-plots' is not an option of poregas drain"):
        _sweep("drain", {"no-plots": [True]})
    with pytest.raises(SweepConfigError, match=r"\[sweep.grid.drain\] 'n' is not an option of the drain stage"):
        _sweep("drain", {"drain": {"n": [100]}})


def test_a_value_the_command_refuses_is_refused_before_any_run_naming_the_run_and_the_option():
    with pytest.raises(SweepConfigError) as err:
        _sweep("pack", {"distribution": "normal", "std": [0.1, -1.0]}, source="s.toml")
    assert str(err.value) == ("s.toml: run 1 (distribution = 'normal', std = -1.0): --std: must be a number >= 0, "
                              "got -1.0")
    with pytest.raises(SweepConfigError, match=r"run 0 \(std = 0.1\): --std given without --distribution"):
        _sweep("pack", {"std": 0.1})


def test_a_file_without_a_known_command_or_with_other_tables_is_refused():
    with pytest.raises(SweepConfigError, match="command = 'drainage': must be one of 'pack', 'network', 'drain'"):
        _sweep("drainage", {})
    with pytest.raises(SweepConfigError, match="unknown: extra"):
        sweep_config({"sweep": {"command": "pack"}, "extra": {}})
    with pytest.raises(SweepConfigError, match=r"\[sweep\] unknown key 'grids'"):
        sweep_config({"sweep": {"command": "pack", "grids": {}}})


def test_read_sweep_config_names_a_missing_or_invalid_file(tmp_path):
    with pytest.raises(SweepConfigError, match="sweep file not found"):
        read_sweep_config(tmp_path / "none.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[sweep\ncommand = 'pack'\n")
    with pytest.raises(SweepConfigError, match=f"^{bad}: not valid TOML"):
        read_sweep_config(bad)
    good = tmp_path / "good.toml"
    good.write_bytes(b"\xef\xbb\xbf[sweep]\ncommand = 'pack'\n[sweep.grid]\nseed = [1, 2]\n")  # a BOM is accepted
    assert len(read_sweep_config(good).runs) == 2


def test_an_input_file_is_found_beside_the_sweep_file_and_known_by_its_bytes(tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    text = "# box: 4 4 4\n1 1 1 0.5\n3 3 3 0.5\n"
    for sub in ("a", "b"):
        (tmp_path / sub / "pack.xyzr").write_text(text)
        (tmp_path / sub / "s.toml").write_text("[sweep]\ncommand = 'drain'\n[sweep.grid]\npacking = 'pack.xyzr'\n")
    a, b = (read_sweep_config(tmp_path / sub / "s.toml") for sub in ("a", "b"))
    assert a.runs[0].stages == (("drain", {"packing": str(tmp_path / "a" / "pack.xyzr")}),)  # no pack stage
    assert a.runs[0].identity == b.runs[0].identity  # the same bytes in another folder: the same run
    (tmp_path / "b" / "pack.xyzr").write_text(text.replace("0.5\n", "0.6\n", 1))
    assert read_sweep_config(tmp_path / "b" / "s.toml").runs[0].identity != a.runs[0].identity
    (tmp_path / "a" / "s.toml").write_text("[sweep]\ncommand = 'drain'\n[sweep.grid]\npacking = 'none.xyzr'\n")
    with pytest.raises(SweepConfigError, match="packing = 'none.xyzr': file not found"):
        read_sweep_config(tmp_path / "a" / "s.toml")
