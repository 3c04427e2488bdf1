"""Tests of analysis/present/report.py: the measured-versus-theory table of one run."""

import json

import pytest

from analysis.stages import analyse
from analysis.present import report
from conftest import write_theory_run


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    return write_theory_run(tmp_path_factory.mktemp("report_run"))


def test_deviation_in_sem():
    assert report.deviation_in_sem({"value": 3.0, "sem": 0.5, "theory": 2.0}) == pytest.approx(2)
    # a measured reference: errors combined in quadrature, sqrt(0.3² + 0.4²) = 0.5
    item = {"value": 3.0, "sem": 0.3, "theory": 2.0, "theory_sem": 0.4}
    assert report.deviation_in_sem(item) == pytest.approx(2.0)
    assert report.deviation_in_sem({"value": 3.0, "sem": 0.5, "theory": None}) is None
    assert report.deviation_in_sem({"value": "x", "sem": None, "theory": None}) is None


def test_table_lists_every_entry_with_deviation(run_dir):
    result = analyse.analyse_run(run_dir)
    rows = report.table_rows(result)
    keys = [row[-1] for row in rows]
    assert keys == [k for k, v in result.items() if analyse.is_entry(v)]
    by_key = dict((row[-1], row) for row in rows)
    B = result["B"]
    expected = (B["value"] - B["theory"]) / B["sem"]
    assert by_key["B"][4] == f"{expected:+.1f}"
    assert "paper" in by_key["B"][3]
    assert by_key["t_e"][3] == "—"  # no theory for t_e
    assert by_key["B"][1] == "m σ²" and by_key["T_bar"][1] == "T0"  # units, not code names
    assert by_key["B"][0] == "tail amplitude B"


def test_cli_prints_table_and_analyses_when_needed(run_dir, capsys):
    (run_dir / "analysis.json").unlink(missing_ok=True)
    report.main([str(run_dir)])
    out = capsys.readouterr().out
    assert (run_dir / "analysis.json").is_file()  # analysed on the way
    assert out.splitlines()[-1] == f"analysed the run: wrote {run_dir / 'analysis.json'}"
    header = next(line for line in out.splitlines() if line.startswith("quantity"))
    assert header.split(" | ")[0].strip().startswith("quantity") and "dev/se" in header
    for key in ("shear_amplitude_over_v0", "E_over_T", "T_e_fit", "B", "dT_dn_ratio"):
        assert key in out
    # a stored analysis.json is read, not recomputed
    stored = json.loads((run_dir / "analysis.json").read_text())
    stored["B"]["value"] = 123.0
    (run_dir / "analysis.json").write_text(json.dumps(stored))
    report.main([str(run_dir)])
    out = capsys.readouterr().out
    assert "123" in out and out.splitlines()[-1].startswith(f"read {run_dir / 'analysis.json'}")


def test_skipped_groups_are_reported():
    text = report.format_table({"skipped": {"tail": "no record with τ >= 200"}})
    assert "skipped tail: no record" in text


@pytest.mark.parametrize("key, deviation, expected", [
    # the late shear state above the zeroth-order theory: the known gap; below it: a problem
    ("B", +16.9, report.GAP_TEXT), ("B", -16.9, report.PROBLEM_TEXT),
    ("E_over_T", +4.9, report.GAP_TEXT), ("T_decay_rate", -28.7, report.GAP_TEXT),
    ("T_decay_rate", +5.0, report.PROBLEM_TEXT), ("B", 2.0, report.AGREES_TEXT),
    # quantities the theory should give: agreement within 3 s.e., else a problem
    ("omega0", -1.2, report.AGREES_TEXT), ("omega0", -3.5, report.PROBLEM_TEXT),
    ("dT_dn_ratio", +0.5, report.AGREES_TEXT),
    # the homogeneous cooling state cools slower per collision than (1 - alpha^2)/2
    ("gamma0_haff", -3.9, report.CHAOS_TEXT), ("gamma0_haff", +3.9, report.PROBLEM_TEXT),
    # the models of the measured viscosity: shear thinning below Navier-Stokes, the USF model
    # thinning more than the gas
    ("viscosity_ratio_garzo_dufty", -4.7, report.gap_text(report.SHEAR_THINNING)),
    ("viscosity_ratio_non_newtonian", +3.9, report.gap_text(report.USF_THINS)),
    ("viscosity_ratio_non_newtonian", -3.9, report.PROBLEM_TEXT),
    ("t_e", None, ""),
])
def test_reading_tells_the_known_gap_from_a_problem(key, deviation, expected):
    assert report.reading(key, deviation) == expected


def entry(value, sem, theory=None, label="a quantity", window=None):
    return {"value": value, "sem": sem, "window": window, "window_of": "tau", "theory": theory,
            "theory_label": "model" if theory is not None else None, "label": label}


def planted_analysis(N):
    """analysis.json of the issue's two runs: N400/seed1's non-Newtonian viscosity ratio and
    N100/seed2's Haff rate (both once read as PROBLEM), a t_e below its s.e., and a decay rate
    resolved on the wrong side of the zeroth-order theory (a real problem)."""
    return {"meta": {"run_dir": "RUN", "N": N, "phi": 0.4, "alpha": 0.85, "tau_final": 600.0},
            "viscosity_ratio_non_newtonian": entry(1.099, 0.025, 1.0),
            "gamma0_haff": entry(0.0791, 0.0013, 0.06938),
            "t_e": entry(-1.03e5, 1.4e5, window=[5.0e5, 7.0e15]),
            "T_decay_rate": entry(0.05, 0.001, 0.03414),
            "skipped": {}}


def test_known_gaps_of_the_models_are_not_problems():
    rows = {row[-1]: row for row in report.table_rows(planted_analysis(100))}
    assert rows["viscosity_ratio_non_newtonian"][5] == "known gap: USF model thins too much"
    # N = 100: +14 % is within 3 times one gas's seed scatter of γ0, 3 % (400/N)^½ = 6 %
    assert rows["gamma0_haff"][5] == "known gap: seed scatter"
    assert rows["t_e"][5] == report.IMPLAUSIBLE_TEXT          # -1.03e5 ± 1.4e5
    assert rows["T_decay_rate"][5] == report.PROBLEM_TEXT     # faster than 2x: no known gap
    # at N = 400 the scatter is 3 %: 3 times that (9 %) does not cover +14 %
    rows = {row[-1]: row for row in report.table_rows(planted_analysis(400))}
    assert rows["gamma0_haff"][5] == report.PROBLEM_TEXT
    # a t_e well inside the window and resolved is a plain number
    resolved = {**planted_analysis(400), "t_e": entry(-2289.0, 340.0, window=[6160.0, 1e6])}
    assert dict((r[-1], r[5]) for r in report.table_rows(resolved))["t_e"] == ""


def test_the_table_fits_100_columns_and_states_every_rule():
    text = report.format_table(planted_analysis(100))
    assert max(len(line) for line in text.splitlines()) <= report.WIDTH
    for reading in ("known gap: USF model thins too much", "known gap: seed scatter",
                    report.IMPLAUSIBLE_TEXT, report.PROBLEM_TEXT, report.AGREES_TEXT):
        # every reading the table can give has its rule in the legend below it
        assert any(line.startswith(f"- '{reading}':") for line in text.splitlines()), reading
    # the key of each quantity is in its cell (its second line)
    assert "viscosity_ratio_non_newtonian" in text and "gamma0_haff" in text


def test_wide_keeps_one_line_per_quantity(run_dir, capsys):
    result = planted_analysis(100)
    lines = report.format_table(result, wide=True).splitlines()
    keyed = [line for line in lines if line.rstrip().endswith(("gamma0_haff", "t_e",
                                                               "viscosity_ratio_non_newtonian",
                                                               "T_decay_rate"))]
    assert len(keyed) == 4
    assert "known gap: seed scatter" in next(l for l in keyed if l.endswith("gamma0_haff"))
    report.main([str(run_dir), "--wide"])
    assert max(len(line) for line in capsys.readouterr().out.splitlines()) > report.WIDTH



def test_a_partial_analysis_says_so_with_its_reasons():
    # analysis.json of `analyse --allow-partial`: the table said nothing about it
    reason = "run.json status is 'running', not 'complete'"
    text = report.format_table({"meta": {"run_dir": "RUN", "N": 400, "phi": 0.4, "alpha": 0.85,
                                         "tau_final": 40.0, "partial": True,
                                         "partial_reasons": [reason]}})
    assert text.splitlines()[1].startswith("PARTIAL DATA") and reason in text.splitlines()[1]
    complete = report.format_table({"meta": {"run_dir": "RUN", "partial": False}})
    assert "PARTIAL" not in complete


def test_a_reader_that_leaves_early_ends_the_report_quietly(run_dir):
    # `python -m analysis report RUN | head -1` printed a BrokenPipeError traceback (in 2 of 3
    # tries before the fix: it races head's exit against the writes; never after)
    import subprocess
    import sys
    from pathlib import Path
    root = Path(__file__).resolve().parents[1]
    done = subprocess.run(f"'{sys.executable}' -m analysis report '{run_dir}' | head -1",
                          shell=True, cwd=root, capture_output=True, text=True, timeout=120)
    assert done.stdout.count("\n") == 1
    assert "Traceback" not in done.stderr and "BrokenPipe" not in done.stderr, done.stderr


def test_report_works_on_a_run_by_hand_with_the_drivers_defaults(tmp_path, capsys):
    # `python -m driver run --out X --N 400` had no dumps (and no preset): "no readable dumps".
    # Its defaults are now the pipeline's run; N = 100 here to keep it to a few seconds
    import subprocess
    import sys
    from pathlib import Path
    root = Path(__file__).resolve().parents[1]
    done = subprocess.run([sys.executable, "-m", "driver", "run", "--out", str(tmp_path / "run"),
                           "--N", "100", "--progress-seconds", "1000"], cwd=root,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    report.main([str(tmp_path / "run")])
    out = capsys.readouterr().out
    assert "skipped" not in out
    assert "shear_amplitude_over_v0" in out and "gamma0_haff" in out


def test_summary_adds_the_predictive_route_with_its_goal_and_gaps(run_dir, tmp_path, capsys):
    # --summary: the route's reading for this run's N (analysis/present/route_gaps.py) under the table
    meta = analyse.analyse_run(run_dir)["meta"]
    run = {"N": meta["N"], "phi": meta["phi"], "alpha": meta["alpha"]}
    for key in ("shear_amplitude_over_v0", "E_over_T", "decay_rate", "B"):
        run[key] = {"mean": 1.0, "sem": 0.001}
        run[f"{key}_rheology"] = 1.02 if key != "B" else 1.3
    summary = tmp_path / "summary.json"
    summary.write_text(json.dumps({"runs": [run], "sweep": {}}))
    report.main([str(run_dir), "--summary", str(summary), "--wide"])
    out = capsys.readouterr().out
    assert "the predictive route" in out and "A/v̄0: measured 1 ± 0.001" in out
    assert "within the 5% goal (+2.0%)" in out and "(+30.0% off, the goal 5%)" in out
    (tmp_path / "bad.json").write_text("{")
    with pytest.raises(SystemExit):
        report.main([str(run_dir), "--summary", str(tmp_path / "bad.json")])
    assert "--summary" in (err := capsys.readouterr().err) and "not a readable summary.json" in err
