import json

import numpy as np
import pytest

from poregas.cli.main import main
from poregas.drainage.quasistatic import C_IRREDUCIBLE
from poregas.io import read_csv

# grains per sediment: the whole quick set (seven sediments) in 2-4 s. At 300 grains 0.16 % of samples of pack
# 57's distribution (jammed, "56") hold two grains too large for the periodic cell and the study is refused;
# at 400, 5 in 100,000 (20,000 samples each; threshold and S0 checks below hold for seeds 0-11 at 400)
N = 400


@pytest.fixture(scope="module")
def report(tmp_path_factory, seed_shift):
    out = tmp_path_factory.mktemp("study")
    assert main(["study", "--n", str(N), "--seed", str(seed_shift), "--out", str(out), "--quiet"]) == 0
    return out


def test_study_writes_table_figures_and_report(report):
    for name in ("table1.csv", "summary.json", "summary.txt", "report.html", "fig7_drainage_curves.png",
                 "fig8_throat_cdf.png", "fig9_connected_interface.png", "fig10_regimes.png", "boundary_effect.png"):
        assert (report / name).stat().st_size > 0, name
    table = read_csv(report / "table1.csv")
    assert list(table["n"]) == [N] * 7
    assert "Table 1" in (report / "report.html").read_text()


def test_study_report_is_one_page_with_every_figure_embedded_and_every_table_filled(report):
    import base64

    from tests.test_report import Page

    page = Page((report / "report.html").read_text())
    pngs = sorted(p.name for p in report.glob("*.png"))
    embedded = [base64.b64decode(src.split(",", 1)[1]) for src in page.images]
    assert all(src.startswith("data:image/png;base64,") for src in page.images)
    assert sorted(embedded) == sorted((report / name).read_bytes() for name in pngs)  # each figure, once
    assert len(page.tables) >= 8  # options, sediments, Table 1, Table 2, boundary, comparisons, porosity, versions
    for table in page.tables:
        header, *rows = table
        assert rows and all(len(r) == len(header) and all(r) for r in rows), header


def test_study_report_states_its_parameters_and_software_versions(report):
    from poregas.report import versions
    from tests.test_report import Page

    tables = Page((report / "report.html").read_text()).tables
    options = dict(map(tuple, tables[0][1:]))
    assert options["--sources"] == "5" and options["--dc"] == "0.05" and options["set"] == "quick set"
    assert [r[1] for r in tables[1][1:]] == [str(N)] * 7  # the sediments and their sizes
    assert dict(map(tuple, tables[-1][1:])) == versions()


def test_study_threshold_falls_with_sorting(report):
    table = read_csv(report / "table1.csv")
    ct, s0 = table["threshold_curvature"], table["trask_sorting"]
    # the widest sorting (S0 ~ 1.65, pack 57's distribution at porosity 0.35) drains at clearly lower curvature
    # than the monodisperse pack (measured ~2.0-2.4 against ~6; the margin of 1.0 is several times the scatter)
    # (pack 57's distribution gives S0 1.644 +- 0.062 at 300 grains, less spread at 400: the larger of the two
    # rows that share it is above 1.5 in every one of 2,000 samples at 300)
    assert max(s0[-2:]) > 1.5 and ct[-1] < ct[0] - 1.0


def test_study_quick_set_reaches_pack_57_at_its_porosity(report):
    table = read_csv(report / "table1.csv")
    row = table["paper_pack"].tolist().index("57")
    assert table["porosity"][row] == pytest.approx(0.35, abs=0.005)
    assert table["paper_sorting"][row] == 1.62 and not table["jammed"][row]
    assert max(table["trask_sorting"]) > 1.5  # the distribution's S0 is 1.65; a 400-grain sample scatters < 0.06


def test_study_summary_holds_the_numbers_of_the_table(report):
    summary = json.loads((report / "summary.json").read_text())
    table = read_csv(report / "table1.csv")
    for col in ("threshold_curvature", "porosity", "trask_sorting"):
        assert np.allclose(summary["table"][col], table[col]), col


def test_study_json_numbers_of_the_table_carry_no_float_noise(report):
    summary = json.loads((report / "summary.json").read_text())
    floats = [v for col in summary["table"].values() for v in col if isinstance(v, float)]
    floats += [r[k] for r in summary["comparisons"] for k in ("poregas", "difference", "relative_difference")
               if isinstance(r[k], float)]
    assert floats and all(v == float(f"{v:.6g}") for v in floats)


def test_study_report_states_each_comparison_as_paper_poregas_difference(report):
    summary = json.loads((report / "summary.json").read_text())
    rows = summary["comparisons"]
    keys = {"quantity", "sediment", "paper", "poregas", "difference", "relative_difference", "flagged",
            "likely_reason"}
    assert rows and all(keys <= set(r) for r in rows)
    quantities = {r["quantity"].split(",")[0] for r in rows}
    assert {"threshold curvature C = κR̄", "fraction of throats with C_crit <= C at the threshold",
            "irreducible water saturation Sw_irr", "median throat radius r/R̄ (50 % mark of Fig. 8)"} <= quantities
    assert all(r["likely_reason"] for r in rows if r["flagged"])
    text = (report / "summary.txt").read_text()
    assert "Paper / poregas / difference" in text
    for r in rows:
        assert f"{r['quantity']}, {r['sediment']}: paper " in text
    flagged_lines = [ln for ln in text.splitlines() if ln.startswith("! ")]
    assert len(flagged_lines) == sum(r["flagged"] for r in rows)
    page = (report / "report.html").read_text()
    assert page.count("<tr class='flag'>") == len(flagged_lines)
    assert page.count("<tr class='ok'>") == len(rows) - len(flagged_lines)


def test_study_compares_both_named_irreducible_saturations_with_the_paper(report):
    rows = json.loads((report / "summary.json").read_text())["comparisons"]
    table = read_csv(report / "table1.csv")
    c_irr = table["c_irreducible"][0]
    assert np.all(table["c_irreducible"] == c_irr) and c_irr == C_IRREDUCIBLE  # drain's stated default
    sw = {(r["quantity"], r["paper"]) for r in rows if r["quantity"].startswith("irreducible")}
    pores = "irreducible water saturation Sw_irr, pore water only"
    rings = f"irreducible water saturation Sw_irr, with pendular rings at C = {c_irr:g}"
    assert sw == {(pores, 0.1675), (pores, 0.19), (rings, 0.1675), (rings, 0.19)}
    assert np.all(table["sw_irreducible_pores"] <= table["sw_irreducible_with_rings"])


def test_study_report_shows_the_porosity_effect(report):
    summary = json.loads((report / "summary.json").read_text())
    names = [r["sediment"] for r in summary["porosity_effect"]]
    assert names == ["56", "57"]  # jammed (~0.31-0.32) first, then porosity 0.35
    assert "Porosity effect" in (report / "summary.txt").read_text()
    assert "<h2>Porosity effect</h2>" in (report / "report.html").read_text()


def test_study_report_headers_are_words_with_symbols(report):
    page = (report / "report.html").read_text()
    for header in ("Porosity φ", "Trask S0", "Threshold C = κR̄", "Mean radius R̄"):
        assert f"<th>{header}</th>" in page
    assert "<th>threshold_curvature</th>" not in page and "<th>trask_sorting</th>" not in page
    assert "overflow-x:auto" in page  # wide tables scroll inside the page


def test_study_summary_calls_50_percent_the_empirical_threshold_not_bond_percolation(report):
    text = (report / "summary.txt").read_text()
    assert "bond percolation on the 4-connected network: about 0.5" not in text
    assert "Bryant et al. 1996" in text and "0.39" in text


def test_study_refuses_tiny_packs(tmp_path, capsys):
    assert main(["study", "--n", "10", "--out", str(tmp_path)]) == 2
    assert "--n must be >= 100" in capsys.readouterr().err


def test_study_command_writes_what_study_job_and_write_give(report, tmp_path, seed_shift):
    from poregas.cli.study import write
    from poregas.study import StudyConfig, study_job

    write(study_job(StudyConfig(n=N, seed=seed_shift)), tmp_path)
    names = sorted(p.relative_to(report) for p in report.rglob("*") if p.is_file())
    assert names == sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*") if p.is_file())

    def strip_time(data: bytes) -> bytes:  # the study's wall time is the one thing that may differ
        return b"".join(line for line in data.splitlines(keepends=True) if b"Wall time" not in line)

    for name in names:
        a, b = (report / name).read_bytes(), (tmp_path / name).read_bytes()
        assert (strip_time(a) == strip_time(b)) if name.suffix in (".txt", ".html") else a == b, name


@pytest.mark.parametrize("dc", ["inf", "nan", "0"])
def test_study_refuses_a_curvature_step_that_is_not_finite_and_positive_before_any_work(tmp_path, capsys, dc):
    out = tmp_path / "s"
    assert main(["study", "--dc", dc, "--out", str(out)]) == 2
    assert capsys.readouterr().err == f"poregas study: error: --dc must be > 0 and finite, got {float(dc)}\n"
    assert not out.exists()


def test_study_names_a_sediment_it_cannot_pack_in_one_line(tmp_path, capsys, monkeypatch):
    import poregas.study
    from poregas.study import Sediment

    # two equal spheres never fit a periodic cube: its edge must exceed twice the two largest radii
    monkeypatch.setattr(poregas.study, "default_sediments", lambda full=False: [Sediment("two", 2, "mono", 1.0, 0.0)])
    assert main(["study", "--out", str(tmp_path), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("poregas study: error: sediment two (2 grains): n = 2 grains are too few for a periodic cube")
    assert err.count("\n") == 1 and err.rstrip().endswith("use more grains")


def test_study_refuses_workers_with_a_scheduler_before_any_work(tmp_path, capsys):
    out = tmp_path / "s"
    assert main(["study", "--workers", "2", "--scheduler", "tcp://127.0.0.1:8786", "--out", str(out)]) == 2
    assert "--workers applies to the embedded local cluster only" in capsys.readouterr().err
    assert not out.exists()
