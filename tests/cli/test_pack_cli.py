import json

import numpy as np
import pytest

from poregas.cli.main import main
from poregas.packing import read_packing


def test_pack_writes_packing_stats_and_plots(tmp_path):
    out = tmp_path / "p"
    assert main(["pack", "--n", "200", "--seed", "3", "--out", str(out), "--quiet"]) == 0
    stats = json.loads((out / "stats.json").read_text())
    pack = read_packing(out / "packing.xyzr")
    assert pack.periodic and pack.n == 200
    assert stats["porosity"] == pytest.approx(pack.porosity, abs=1e-12)
    assert set(stats) >= {"n", "mean_radius", "std_radius", "porosity", "trask_sorting", "max_overlap"}
    assert (out / "grain_sizes.png").stat().st_size > 1000 and (out / "packing.png").exists()


def test_same_seed_gives_the_same_file(tmp_path):
    for k in (1, 2):
        main(["pack", "--n", "100", "--seed", "5", "--out", str(tmp_path / str(k)), "--quiet"])
    assert (tmp_path / "1/packing.xyzr").read_text() == (tmp_path / "2/packing.xyzr").read_text()


def test_sorting_target_reaches_the_pack(tmp_path):
    out = tmp_path / "s"
    main(["pack", "--n", "400", "--distribution", "lognormal", "--sorting", "1.3", "--out", str(out), "--quiet"])
    # sample quartiles of 400 draws: S0 within ~0.03 of the target
    assert json.loads((out / "stats.json").read_text())["trask_sorting"] == pytest.approx(1.3, abs=0.04)


def test_config_file_gives_options_and_flags_override_it(tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text('n = 150\ndistribution = "normal"\nstd = 0.1\nseed = 2\nquiet = true\n')
    out = tmp_path / "c"
    assert main(["pack", "--config", str(cfg), "--n", "120", "--out", str(out)]) == 0
    pack = read_packing(out / "packing.xyzr")
    assert pack.n == 120 and np.std(pack.radii) > 0


def test_unknown_config_key_is_named(tmp_path, capsys):
    cfg = tmp_path / "c.toml"
    cfg.write_text("grains = 10\n")
    with pytest.raises(SystemExit) as e:
        main(["pack", "--config", str(cfg)])
    assert e.value.code == 2
    assert "unknown key 'grains'" in capsys.readouterr().err


@pytest.mark.parametrize(
    "argv, msg",
    [
        (["--n", "0"], "--n: must be >= 1"),
        (["--distribution", "normal"], "exactly one of std or sorting"),
        (["--distribution", "lognormal", "--sorting", "0.9"], "S0"),
        (["--std", "0.2"], "need --distribution"),
        (["--distribution", "table"], "needs --table"),
    ],
)
def test_bad_options_give_a_clear_error(tmp_path, capsys, argv, msg):
    try:
        code = main(["pack", "--out", str(tmp_path), *argv])
    except SystemExit as e:
        code = e.code
    assert code == 2
    assert msg in capsys.readouterr().err
