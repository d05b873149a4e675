import json

import numpy as np
import pytest

from poregas.cli.main import main
from poregas.io import read_csv


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("study")
    assert main(["study", "--n", "400", "--out", str(out), "--quiet"]) == 0
    return out


def test_study_writes_table_figures_and_report(report):
    for name in ("table1.csv", "summary.json", "summary.txt", "report.html", "fig7_drainage_curves.png",
                 "fig8_throat_cdf.png", "fig9_connected_interface.png", "fig10_regimes.png", "boundary_effect.png"):
        assert (report / name).stat().st_size > 0, name
    table = read_csv(report / "table1.csv")
    assert list(table["n"]) == [400] * 5
    assert "Table 1" in (report / "report.html").read_text()


def test_study_threshold_falls_with_sorting(report):
    table = read_csv(report / "table1.csv")
    ct, s0 = table["threshold_curvature"], table["trask_sorting"]
    # the widest sorting (S0 ~ 1.45) drains at clearly lower curvature than the monodisperse pack
    assert s0[-1] > 1.35 and ct[-1] < ct[0] - 1.0


def test_study_summary_holds_the_numbers_of_the_table(report):
    summary = json.loads((report / "summary.json").read_text())
    table = read_csv(report / "table1.csv")
    assert np.allclose(summary["table"]["sw_irreducible"], table["sw_irreducible"])


def test_study_refuses_tiny_packs(tmp_path, capsys):
    assert main(["study", "--n", "10", "--out", str(tmp_path)]) == 2
    assert "--n must be >= 100" in capsys.readouterr().err
