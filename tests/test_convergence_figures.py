"""The convergence grid's figure is drawn from its stored convergence.json (presentation reads
stored results; the stage analysis/stages/convergence.py writes the JSON and draws nothing)."""

import json

import pytest

from analysis.present.figures import convergence_figures


def planted_check(path):
    # two kappas x two n_c of one observable; one sem null, as the stage writes a NaN
    rows = [{"kappa": k, "steps_per_contact": nc, "collision_rate_distance": 0.01 * k,
             "collision_rate_distance_sem": None if (k, nc) == (0.02, 20) else 0.001}
            for k in (0.02, 0.04) for nc in (10, 20)]
    path.write_text(json.dumps({"tolerance": 0.01, "table": rows,
                                "limits": {"collision_rate": {"value": 1.0, "sem": None}}}))
    return path


def test_the_figure_is_drawn_from_convergence_json(tmp_path):
    source = planted_check(tmp_path / "convergence.json")
    assert convergence_figures.main(["--json", str(source), "--out", str(tmp_path / "fig")]) == 0
    assert (tmp_path / "fig.png").stat().st_size > 0
    assert (tmp_path / "fig.pdf").stat().st_size > 0


def test_a_missing_json_is_one_line_naming_it(tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        convergence_figures.main(["--json", str(tmp_path / "none.json"), "--out", "x"])
    assert stop.value.code == 2
    assert "--json" in capsys.readouterr().err
