"""analysis/present/figures/stiff_limit_figures.py: one panel per observable, PNG + PDF, byte-identical
when drawn twice from the same summary; a summary without the stage is refused by name."""
import json

import numpy as np
import pytest

from analysis.stages import stiff_limit as sl
from analysis.stages import sweep as sw
from analysis.present.figures import stiff_limit_figures as fig
from analysis.present.figures.style import plt
from conftest import text_overlaps


def synthetic_summary(tmp_path):
    rng = np.random.default_rng(1)
    points = [sl.Point(k, 10) for k in (0.04, 0.02, 0.01)]
    observables = {}
    for name in sl.OBSERVABLES:
        values = 1.0 + 0.5 * np.array([p.kappa for p in points]) \
            + 0.01 * rng.standard_normal((3, 3))
        observables[name] = sl.fit_observable(points, [1, 2, 3], values, sl.Point(0.01, 10),
                                              0.01)
    stiff = {"N": 400, "kappas": [0.04, 0.02, 0.01], "steps_per_contact": [10] * 3,
             "seeds": [1, 2, 3], "tolerance": 0.01,
             "production": {"kappa": 0.01, "steps_per_contact": 10}, "observables": observables}
    path = tmp_path / "summary.json"
    sw.write_summary({"runs": [], "sweep": {}, "stiff_limit": stiff}, path)
    return path


def test_png_and_pdf_are_deterministic(tmp_path):
    summary = synthetic_summary(tmp_path)
    for stem in ("a", "b"):
        fig.main(["--summary", str(summary), "--out", str(tmp_path / stem)])
    for suffix in (".png", ".pdf"):
        assert (tmp_path / f"a{suffix}").stat().st_size > 1000
        assert (tmp_path / f"a{suffix}").read_bytes() == (tmp_path / f"b{suffix}").read_bytes()


def test_one_labelled_panel_per_observable(tmp_path):
    stiff = json.loads(synthetic_summary(tmp_path).read_text())["stiff_limit"]
    figure = fig.stiff_limit_figure(stiff)
    drawn = [ax for ax in figure.axes if ax.get_visible() and ax.axison]
    assert len(drawn) == len(sl.OBSERVABLES)
    for ax, name in zip(drawn, sl.OBSERVABLES):
        assert ax.get_xlabel().startswith("contact fraction")
        assert ax.get_ylabel() == fig.LABELS[name]
        assert ax.get_title().startswith(fig.SYMBOLS[name])


def test_a_summary_without_the_stage_is_refused(tmp_path):
    path = tmp_path / "summary.json"
    path.write_text(json.dumps({"runs": [], "sweep": {}}))
    with pytest.raises(SystemExit):
        fig.main(["--summary", str(path), "--out", str(tmp_path / "x")])


def test_panels_are_named_by_symbols_and_no_text_overlaps(tmp_path):
    # the titles ran into each other and named the panels E_over_T, dT_dn_ratio, ...
    stiff = json.loads(synthetic_summary(tmp_path).read_text())["stiff_limit"]
    figure = fig.stiff_limit_figure(stiff)
    assert text_overlaps(figure) == []
    titles = [ax.get_title() for ax in figure.axes if ax.axison]
    for name, title in zip(sl.OBSERVABLES, titles):
        assert title.startswith(fig.SYMBOLS[name] + ": "), (name, title)
        assert fig.SYMBOLS[name] != name                                  # not the key
    plt.close(figure)
