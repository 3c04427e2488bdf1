"""Tests of analysis/figures/run_figures.py: every per-run figure is written (PNG + PDF).

The figures' content was checked by eye on the synthetic run of tests/test_analyse.py; here we
check the files, their labelled axes, and the graceful skip of the growth-rate figure.
"""

import pytest

from analysis import reading
from analysis.figures import run_figures
from analysis.figures.style import plt
from test_analyse import write_theory_run

EXPECTED = ("fig3_snapshot", "fig4_shear_profile", "fig5_energy_temperature",
            "fig7_density_temperature", "haff", "shear_growth")


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    return write_theory_run(tmp_path_factory.mktemp("figures_run"))


def test_cli_writes_every_figure(run_dir, tmp_path):
    run_figures.main([str(run_dir), "--out", str(tmp_path / "figs")])
    for name in EXPECTED:
        for suffix in (".png", ".pdf"):
            path = tmp_path / "figs" / f"{name}{suffix}"
            assert path.is_file() and path.stat().st_size > 1000, path


def test_axes_are_labelled_with_units(run_dir):
    figures = run_figures.make_run_figures(run_dir)
    assert set(figures) == set(EXPECTED)
    for name, fig in figures.items():
        ax = fig.axes[0]
        assert ax.get_xlabel() and ax.get_ylabel(), name
        assert "(" in ax.get_xlabel(), name  # a unit or a named scale in brackets
        # simulation and theory side by side: at least two drawn data sets per panel
        assert len(ax.lines) + len(ax.collections) >= 2, name
        plt.close(fig)


def test_growth_figure_skipped_without_early_dumps(run_dir):
    frames = [f for f in reading.read_frames(run_dir) if f.tau >= 200]
    settings = reading.read_settings(run_dir)
    assert run_figures.plot_shear_growth(frames, settings["phi"], settings["alpha"]) is None


def test_short_run_still_gets_figures(synthetic_run, capsys):
    # the shared two-dump fixture: no late window (fig5 drawn without the late law), no growth
    figures = run_figures.make_run_figures(synthetic_run.path)
    assert figures["shear_growth"] is None
    assert figures["fig5_energy_temperature"] is not None
    assert "skipped" in capsys.readouterr().err
    for fig in figures.values():
        if fig is not None:
            plt.close(fig)
