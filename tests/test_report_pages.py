"""Tests of analysis/present/report_pages.py: the report's summary and provenance pages, and the
pipeline's closing note."""

import html
import json
from pathlib import Path

import pytest

from analysis.present import report_pages
from conftest import write_theory_run


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    return write_theory_run(tmp_path_factory.mktemp("pages_run"))


SUMMARY = {"runs": [{"N": 400, "seeds": [1, 2], "B": {"mean": 3.7e-5, "sem": 2.4e-6},
                     "B_theory": 1.27e-5, "E_over_T": {"mean": float("nan"), "sem": None},
                     "shear_amplitude_over_v0": {"mean": 2.95, "sem": 0.11},
                     "shear_amplitude_over_v0_theory": 2.48}],
           "sweep": {"exponent": {"mean": 3.21, "sem": 0.19}, "exponent_theory": 3.0,
                     "chi2": 9.15, "dof": 1, "N_fit": [100, 200, 400],
                     "skipped": {"/elsewhere/N100/seed1": {"tail": "stalled"}}}}


def test_summary_and_provenance_pages(run_dir):
    page = report_pages.summary_html(SUMMARY)
    assert "<td>3.7e-05 ± 2.4e-06</td>" in page and "<td>3.21 ± 0.19</td>" in page
    assert "<td>—</td>" in page  # a NaN mean is shown as a dash, not 'nan'
    assert ">nan<" not in page.lower()
    provenance = report_pages.provenance_html([run_dir])
    settings = json.loads((run_dir / "run.json").read_text())
    assert f"<td>{settings['N']}</td>" in provenance
    assert str(run_dir) in provenance or run_dir.name in provenance


def test_tail_window_starts_are_read_from_the_runs(run_dir):
    from analysis.present.report import load_or_analyse
    analysis, _ = load_or_analyse(run_dir)
    N = json.loads((run_dir / "run.json").read_text())["N"]
    assert report_pages.tail_window_starts([run_dir]) == {N: analysis["t_e"]["window"][0]}


def test_cli_writes_both_pages(run_dir, tmp_path, capsys):
    summary = tmp_path / "summary.json"
    summary.write_text(json.dumps(SUMMARY))
    report_pages.main(["--summary", str(summary), "--runs", str(run_dir), "--out",
                       str(tmp_path / "report")])
    for name in ("summary.html", "provenance.html"):
        assert (tmp_path / "report" / name).read_text().startswith("<!DOCTYPE html>")
    out = capsys.readouterr().out
    assert out.count("wrote ") == 2


def test_closing_note_quotes_a_small_seed_error_as_measured(tmp_path):
    # two seeds that agree to 0.13 %: "2.83 ± 0.00" hid the error; two significant digits of it
    summary = json.loads(json.dumps(SUMMARY))
    entry = next(run for run in summary["runs"] if run["N"] == 400)
    entry["shear_amplitude_over_v0"] = {"mean": 2.83291, "sem": 0.00371}
    (tmp_path / "summary.json").write_text(json.dumps(summary))
    assert "N = 400: A/v0 = 2.8329 ± 0.0037 (theory 2.48)" in report_pages.closing_note(tmp_path)


def test_closing_note_gives_the_headline_and_the_places(tmp_path):
    (tmp_path / "summary.json").write_text(json.dumps(SUMMARY))
    note = report_pages.closing_note(tmp_path)
    assert "B N^3 ~ N^(3.21 ± 0.19) over N = [100, 200, 400]" in note
    assert "N = 400: A/v0 = 2.95 ± 0.11 (theory 2.48)" in note  # E/T is NaN: left out
    assert "E/T" not in note.split("N = 400:")[1].splitlines()[0]
    for place in ("figures/", "summary.json", "report/summary.html", "logs/simulate/",
                  "--report"):
        assert place in note
    # before any summary exists (a dry run, a failed sweep) it still says where things go
    assert "summary:" in report_pages.closing_note(tmp_path / "elsewhere")


def test_closing_note_compares_each_size_with_the_theory_of_its_regime(tmp_path):
    # N = 1600 in the clustering regime: no comparison with the shear state's A0, E/T
    clusters = {**SUMMARY["runs"][0], "N": 1600, "shear_amplitude_over_v0_theory": 5.1}
    scenes = [{"N": 400, "regime_theory": "shear", "regime_measured": "shear"},
              {"N": 1600, "regime_theory": "clusters", "regime_measured": "clusters"}]
    (tmp_path / "summary.json").write_text(json.dumps(
        {**SUMMARY, "runs": SUMMARY["runs"] + [clusters], "scenes": scenes}))
    lines = report_pages.closing_note(tmp_path).splitlines()
    assert ("  N = 400: A/v0 = 2.95 ± 0.11 (theory 2.48) [shear expected (theory), measured: "
            "shear]") in lines
    assert ("  N = 1600: clusters expected (theory: k0 <= k*_H), measured: clusters; no "
            "shear-state comparison") in lines
    assert not any("5.1" in line for line in lines)
    # the fit over N = 100, 200, 400 (theory 3): which of them the theory puts outside the
    # shear state (here 100 and 200 have no scenes entry, so nothing is said of them)
    scenes.append({"N": 100, "regime_theory": "homogeneous"})
    (tmp_path / "summary.json").write_text(json.dumps(
        {**SUMMARY, "runs": SUMMARY["runs"] + [clusters], "scenes": scenes}))
    assert ("(theory 3; chi2/dof = 9.15/1; slope 3 is the shear state's, and by the theory "
            "N = [100] are homogeneous)") in report_pages.closing_note(tmp_path)


def test_closing_note_names_the_scene_when_there_are_several():
    runs = [{**SUMMARY["runs"][0], "phi": 0.4, "alpha": a} for a in (0.5, 0.85)]
    scenes = [{"N": 400, "phi": 0.4, "alpha": 0.5, "regime_theory": "clusters"},
              {"N": 400, "phi": 0.4, "alpha": 0.85, "regime_theory": "shear"}]
    summary = {"runs": runs, "scenes": scenes}
    assert report_pages.scene_regimes(summary, runs[0]) is scenes[0]
    assert report_pages.run_line(runs[0], scenes[0], True).startswith(
        "  phi = 0.4, alpha = 0.5, N = 400: clusters expected (theory: k0 <= k*_H), "
        "not classified")


def test_closing_note_names_main_sh_as_it_can_be_typed_there(tmp_path, monkeypatch):
    # from another directory `bash scripts/main.sh` named a file that is not there; and once
    # the module moved into analysis/present/ the note named analysis/scripts/main.sh (the
    # root is the tests' parent here, not a path worked out as the module does)
    root = Path(__file__).resolve().parent.parent
    monkeypatch.chdir(tmp_path)
    assert f"bash {root / 'scripts' / 'main.sh'} --report" in report_pages.closing_note("r")
    assert (root / "scripts" / "main.sh").is_file()
    monkeypatch.chdir(root)
    assert "bash scripts/main.sh --report r/report.html" in report_pages.closing_note("r")


def test_closing_note_counts_the_stiff_limit_verdicts(tmp_path):
    stiff = {"N": 400, "production": {"kappa": 0.01}, "tolerance": 0.01,
             "observables": {"B": {"verdict": "within"}, "E_over_T": {"verdict": "unresolved"},
                             "t_e": {"verdict": "unresolved"}}}
    (tmp_path / "summary.json").write_text(json.dumps({**SUMMARY, "stiff_limit": stiff}))
    note = report_pages.closing_note(tmp_path)
    assert ("stiff limit (N = 400, kappa = 0.01 against kappa -> 0, tolerance 0.01): 1 within, "
            f"2 unresolved ({tmp_path}/figures/stiff_limit.png)") in note
    (tmp_path / "summary.json").write_text(json.dumps(SUMMARY))       # stage off: no line
    assert "stiff limit" not in report_pages.closing_note(tmp_path)


def test_summary_page_has_the_rates_the_stiff_limit_and_flags_an_unresolved_t_e():
    # the page had no decay, collision or cooling rate, no stiff-limit block, and showed
    # t_e = -1.03e+05 ± 1.4e+05 (N = 100) with no note
    run = {**SUMMARY["runs"][0], "N": 100, "t_e": {"mean": -1.03e5, "sem": 1.4e5},
           "decay_rate": {"mean": 0.0239, "sem": 0.0003}, "decay_rate_theory": 0.0341,
           "collision_rate": {"mean": 0.974, "sem": 0.002}, "collision_rate_theory": 1.0,
           "cooling_rate": {"mean": 0.986, "sem": 0.004}, "cooling_rate_theory": 1.0}
    resolved = {**run, "N": 400, "t_e": {"mean": -2289.0, "sem": 340.0}}
    stiff = {"N": 400, "kappas": [0.04, 0.02, 0.01], "steps_per_contact": [10] * 3,
             "seeds": [1, 2], "tolerance": 0.01,
             "production": {"kappa": 0.01, "steps_per_contact": 10},
             "observables": {"B": {"limit": {"mean": 2.0, "sem": 0.1},
                                   "production": {"mean": 2.1, "sem": 0.05},
                                   "distance": {"mean": 0.1, "sem": 0.04},
                                   "verdict": "beyond"}}}
    page = report_pages.summary_html({**SUMMARY, "runs": [run, resolved], "stiff_limit": stiff})
    for _, name in report_pages.SUMMARY_COLUMNS:
        assert f"<th>{html.escape(name)}</th>" in page, name
    assert "<td>0.0239 ± 3.0e-04</td>" in page and "<td>0.974 ± 0.002</td>" in page
    assert "<td>-1.03e+05 ± 1.4e+05 †</td>" in page and "<td>-2.29e+03 ± 3.4e+02</td>" in page
    assert "implausible fit" in page and "N = 100: t_e = -1.03e+05 ± 1.4e+05" in page
    assert "N = 400: t_e" not in page
    # resolved, but farther from 0 than the tail fit's window starts (the runs' analysis.json)
    beyond = report_pages.summary_html({**SUMMARY, "runs": [resolved]}, {400: 2000.0})
    assert "N = 400: t_e = -2.29e+03 ± 3.4e+02" in beyond
    assert "N = 400: t_e" not in report_pages.summary_html({**SUMMARY, "runs": [resolved]},
                                                           {400: 6160.0})
    # the stiff limit: absolute and relative distance (0.1/2 = +5 %), the verdict
    assert "The stiff limit (N = 400)" in page
    assert "<td>0.1 ± 0.04</td><td>+5.00 ± 2.00 %</td><td>beyond</td>" in page
    assert "stiff limit" not in report_pages.summary_html(SUMMARY).lower()
