"""Tests of analysis/present/route_gaps.py: the predictive route's reading against the measurement
(the 5 % goal, the 3 s.e. agreement, the named known gaps; never a PROBLEM)."""

import pytest

from analysis.present import report
from analysis.present import route_gaps


def _summary(N=400, factor=1.02, exponent_rheology=3.44):
    run = {"N": N, "phi": 0.4, "alpha": 0.85}
    for key, value in (("shear_amplitude_over_v0", 2.89), ("E_over_T", 5.53),
                       ("decay_rate", 0.0241), ("B", 3.53e-5)):
        run[key] = {"mean": value, "sem": 0.001 * value}
        run[f"{key}_rheology"] = factor * value
        run[f"{key}_hydro"] = 0.9 * value
    return {"runs": [run], "sweep": {"exponent": {"mean": 3.38, "sem": 0.06},
                                     "exponent_rheology": exponent_rheology}}


@pytest.mark.parametrize("measured, sem, predicted, N, expected", [
    (2.89, 0.05, 2.856, 400, "within the 5% goal (-1.2%)"),
    (2.0, 0.1, 2.2, 400, "agrees within 3 s.e. (+10.0%)"),      # 0.2 < 3 × 0.1
    (1.44, 0.09, 1.751, 200, "known gap: a small system's"),
    (5.53, 0.05, 6.0, 400, "known gap: what the Enskog–BGK rheology leaves out"),
    (None, None, 2.0, 400, "not comparable"),
])
def test_reading_is_the_goal_an_agreement_or_a_named_gap(measured, sem, predicted, N, expected):
    text = route_gaps.reading(measured, sem, predicted, N)
    assert text.startswith(expected)
    assert report.PROBLEM_TEXT not in text
    if text.startswith("known gap"):
        assert f"{predicted / measured - 1:+.1%} off, the goal 5%" in text   # with its number


def test_exponent_reading():
    assert route_gaps.exponent_reading(3.38, 0.06, 3.44) == "within the 0.1 goal (+0.06)"
    assert route_gaps.exponent_reading(3.38, 0.01, 3.6).startswith("known gap:")
    assert route_gaps.exponent_reading(3.38, 0.1, 3.6) == "agrees within 3 s.e. (+0.22)"


def test_lines_read_each_quantity_and_the_exponent():
    out = route_gaps.lines(_summary(factor=1.08), 400, 0.4, 0.85, source="s.json")
    assert "N = 400 in s.json" in out[0] and len(out) == 6
    for line, name in zip(out[1:5], ("A/v̄0", "E/T̄", "decay rate of T̄", "B")):
        assert line.startswith(f"- {name}: measured") and "(+8.0% off, the goal 5%)" in line
    assert out[5].startswith("- ν of B·N³") and out[5].endswith("within the 0.1 goal (+0.06)")


def test_lines_refuse_a_summary_without_the_run_or_the_rheology():
    with pytest.raises(ValueError, match="s.json has no runs\\[\\] entry with N = 300"):
        route_gaps.lines(_summary(), 300, source="s.json")
    bare = _summary()
    bare["runs"][0] = {k: v for k, v in bare["runs"][0].items() if not k.endswith("_rheology")}
    with pytest.raises(ValueError, match="no <key>_rheology numbers"):
        route_gaps.lines(bare, 400, source="s.json")
