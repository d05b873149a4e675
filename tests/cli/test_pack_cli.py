import json

import numpy as np
import pytest

from poregas.cli.main import main
from poregas.packing import make_distribution, read_packing, trask_sorting


def test_pack_writes_packing_stats_and_plots(tmp_path, seed):
    out = tmp_path / "p"
    assert main(["pack", "--n", "200", "--seed", str(seed(3)), "--out", str(out), "--quiet"]) == 0
    stats = json.loads((out / "stats.json").read_text())
    pack = read_packing(out / "packing.xyzr")
    assert pack.periodic and pack.n == 200
    assert stats["porosity"] == pytest.approx(pack.porosity, abs=1e-12)
    assert set(stats) >= {"n", "mean_radius", "std_radius", "porosity", "trask_sorting", "max_overlap"}
    assert (out / "grain_sizes.png").stat().st_size > 1000 and (out / "packing.png").exists()
    assert not (out / "packing.vtu").exists()  # only with --vtk


def test_same_seed_gives_the_same_file(tmp_path, seed):
    for k in (1, 2):
        main(["pack", "--n", "100", "--seed", str(seed(5)), "--out", str(tmp_path / str(k)), "--quiet"])
    assert (tmp_path / "1/packing.xyzr").read_text() == (tmp_path / "2/packing.xyzr").read_text()


def test_sorting_target_reaches_the_pack(tmp_path, seed):
    out = tmp_path / "s"
    # (truncated normal: 1.6 % of 400-grain lognormal samples hold grains too large for the periodic cell)
    assert (
        main(
            [
                "pack",
                "--n",
                "400",
                "--distribution",
                "normal",
                "--sorting",
                "1.3",
                "--seed",
                str(seed(0)),
                "--out",
                str(out),
                "--quiet",
            ]
        )
        == 0
    )
    got = json.loads((out / "stats.json").read_text())["trask_sorting"]
    # the pack holds exactly the sample of the distribution whose S0 is 1.3 (any seed) ...
    sample = make_distribution("normal", mean_radius=1.0, sorting=1.3).sample(400, np.random.default_rng(seed(0)))
    assert got == pytest.approx(trask_sorting(sample), rel=1e-9)
    # ... and the quartiles of 400 draws scatter: S0 1.2993 +- 0.0217 (mean +- sd, 4000 seeds), 0.1 = 4.6 sd
    assert got == pytest.approx(1.3, abs=0.1)


def test_config_file_gives_options_and_flags_override_it(tmp_path, seed):
    cfg = tmp_path / "c.toml"
    cfg.write_text(f'n = 150\ndistribution = "normal"\nstd = 0.1\nseed = {seed(2)}\nquiet = true\n')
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


def test_pack_command_writes_what_pack_job_and_write_give(tmp_path, seed):
    from poregas.cli.pack import write
    from poregas.packing.job import PackConfig, pack_job

    argv = ["--n", "150", "--distribution", "normal", "--std", "0.2", "--porosity", "0.42", "--seed", str(seed(6))]
    assert main(["pack", *argv, "--vtk", "--out", str(tmp_path / "cli"), "--quiet"]) == 0
    (tmp_path / "job").mkdir()
    write(
        pack_job(PackConfig(n=150, distribution="normal", std=0.2, porosity=0.42, seed=seed(6))),
        tmp_path / "job",
        vtk=True,
    )
    for name in ("packing.xyzr", "stats.json", "grain_sizes.png", "packing.png", "packing.vtu"):
        assert (tmp_path / "cli" / name).read_bytes() == (tmp_path / "job" / name).read_bytes(), name
    meshio = pytest.importorskip("meshio")  # --vtk: the grains for ParaView, read by an independent reader
    pack, m = read_packing(tmp_path / "cli" / "packing.xyzr"), meshio.read(tmp_path / "cli" / "packing.vtu")
    np.testing.assert_allclose(m.points, pack.centers, rtol=0, atol=1e-12)  # the .xyzr holds 17 digits
    np.testing.assert_allclose(m.point_data["radius"].ravel(), pack.radii, rtol=1e-15)


def test_pack_prints_where_its_time_went(tmp_path, capsys, seed):
    assert main(["pack", "--n", "100", "--seed", str(seed(4)), "--out", str(tmp_path / "t")]) == 0
    line = capsys.readouterr().out.strip().splitlines()[-1]
    assert line.startswith("time: pack ") and ", statistics " in line and ", files " in line and "s CPU" in line
