"""Tests of analysis/report.py: the measured-versus-theory table of one run."""

import json

import pytest

from analysis import analyse, report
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
    header = out.splitlines()[1]
    assert header.split(" | ")[0].strip() == "quantity" and "deviation/s.e." in header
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
    ("t_e", None, ""),
])
def test_reading_tells_the_known_gap_from_a_problem(key, deviation, expected):
    assert report.reading(key, deviation) == expected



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
