"""Tests of analysis/present/figures/run_figures.py: every per-run figure is written (PNG + PDF).

The figures' content was checked by eye on the synthetic run of conftest's write_theory_run;
here we check the files, their labelled axes, and the graceful skip of the growth-rate figure.
"""

import numpy as np
import pytest

from analysis.io import reading
from analysis.present.figures import run_figures
from analysis.present.figures.style import plt
from conftest import write_theory_run, text_overlaps, visible_texts

EXPECTED = ("fig3_snapshot", "fig4_shear_profile", "fig5_energy_temperature",
            "fig7_density_temperature", "haff", "shear_growth")


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    return write_theory_run(tmp_path_factory.mktemp("figures_run"))


@pytest.fixture(scope="module")
def hydro(run_dir, tmp_path_factory):
    """The run's hydrodynamics product, as the pipeline gives it to the figures (--hydro):
    solved once for the module (each solve of this scene takes seconds)."""
    from analysis.stages import hydro_product

    settings = reading.read_settings(run_dir)
    tau = round(float(reading.read_frames(run_dir)[-1].tau), 6)
    folder = tmp_path_factory.mktemp("figures_hydro") / "hydro"
    hydro_product.write_product(int(settings["N"]), float(settings["phi"]),
                                float(settings["alpha"]), tau, folder)
    return folder


def stored_histories(run_dir, hydro):
    """{closure: HydroHistory} of the module's product, what a solve of the run's scene gives."""
    from analysis.models import hydrodynamics

    settings = reading.read_settings(run_dir)
    return {closure: run_figures.stored_history(hydro, int(settings["N"]), settings["phi"],
                                                settings["alpha"], closure)
            for closure in hydrodynamics.CLOSURES}


@pytest.fixture(scope="module")
def cli_figures(run_dir, hydro, tmp_path_factory):
    """The figures as the pipeline's command writes them (no SOURCE_DATE_EPOCH: no PDF date)."""
    out = tmp_path_factory.mktemp("cli_figures") / "figs"
    with pytest.MonkeyPatch.context() as patch:
        patch.delenv("SOURCE_DATE_EPOCH", raising=False)
        run_figures.main([str(run_dir), "--hydro", str(hydro), "--out", str(out)])
    return out


def test_cli_writes_every_figure(cli_figures):
    for name in EXPECTED:
        for suffix in (".png", ".pdf"):
            path = cli_figures / f"{name}{suffix}"
            assert path.is_file() and path.stat().st_size > 1000, path


def test_axes_are_labelled_with_units(run_dir, hydro):
    figures = run_figures.make_run_figures(run_dir, hydro)
    assert set(figures) == set(EXPECTED)
    for name, fig in figures.items():
        ax = fig.axes[0]
        assert ax.get_xlabel() and ax.get_ylabel(), name
        assert "(" in ax.get_xlabel(), name  # a unit or a named scale in brackets
        # simulation and theory side by side: at least two drawn data sets per panel
        assert len(ax.lines) + len(ax.collections) >= 2, name
        plt.close(fig)


def test_growth_figure_draws_the_stored_mode_power_and_is_skipped_without_it(run_dir):
    from analysis.present.report import load_or_analyse
    analysis, _ = load_or_analyse(run_dir)
    settings = reading.read_settings(run_dir)
    stored = analysis["mode_power"]
    fig = run_figures.plot_shear_growth(stored, settings["phi"], settings["alpha"])
    drawn = [line for line in fig.axes[0].lines if line.get_marker() == "o"]
    assert len(drawn) == len(stored["k"])          # one series of points per unstable |k|
    np.testing.assert_array_equal(drawn[0].get_xdata(), stored["tau"])
    np.testing.assert_array_equal(drawn[0].get_ydata(), np.asarray(stored["power"])[:, 0])
    plt.close(fig)
    # the growth group skipped (no early dumps): no mode_power, no figure
    assert run_figures.plot_shear_growth(None, settings["phi"], settings["alpha"]) is None


def test_short_run_still_gets_figures(synthetic_run, capsys):
    # the shared two-dump fixture: no late window (fig5 drawn without the late law), no growth
    figures = run_figures.make_run_figures(synthetic_run.path)
    assert figures["shear_growth"] is None
    assert figures["fig5_energy_temperature"] is not None
    assert "skipped" in capsys.readouterr().err
    for fig in figures.values():
        if fig is not None:
            plt.close(fig)


def test_two_renders_give_identical_files(run_dir, hydro, cli_figures, tmp_path, monkeypatch):
    # the PDFs carry no creation date (matplotlib writes the current time unless told not to),
    # so drawing the same run twice (here: the command's render, then one in this process)
    # gives the same bytes, PNG and PDF
    monkeypatch.delenv("SOURCE_DATE_EPOCH", raising=False)
    second = run_figures.write_run_figures(run_dir, tmp_path / "b", hydro)
    assert sorted(p.name for p in cli_figures.iterdir()) == sorted(p.name for p in second)
    assert any(p.suffix == ".pdf" for p in second)
    for b in second:
        assert (cli_figures / b.name).read_bytes() == b.read_bytes(), b.name
    assert b"CreationDate" not in (cli_figures / "fig3_snapshot.pdf").read_bytes()


def test_source_date_epoch_sets_the_pdf_date(tmp_path, monkeypatch):
    from analysis.present.figures.style import save_figure

    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")  # 2023-11-14 22:13:20 UTC
    fig, ax = plt.subplots(figsize=(2, 1))
    ax.plot([0, 1], [0, 1])
    _, pdf = save_figure(fig, tmp_path / "dated")
    plt.close(fig)
    assert b"D:20231114221320" in pdf.read_bytes()


def test_fit_curves_are_labelled_in_figure_7(run_dir, hydro):
    figures = run_figures.make_run_figures(run_dir, hydro)
    labels = [line.get_label() for line in figures["fig7_density_temperature"].axes[0].lines]
    assert sum(label.startswith("fit") for label in labels) == 2, labels  # δñ and δT̃
    growth = figures["shear_growth"].axes[0]
    assert "noise level" in growth.get_ylabel() and "|" not in growth.get_ylabel()  # words
    for fig in figures.values():
        plt.close(fig)


def test_snapshot_has_an_arrow_key(run_dir, hydro):
    from matplotlib.quiver import QuiverKey

    fig = run_figures.make_run_figures(run_dir, hydro)["fig3_snapshot"]
    keys = [a for a in fig.axes[0].get_children() if isinstance(a, QuiverKey)]
    assert len(keys) == 1 and keys[0].text.get_text().startswith("|ũ| = ")
    plt.close("all")


def test_sequence_colours_are_readable_on_white():
    # WCAG relative luminance; contrast with white (1.05)/(L + 0.05) >= 3 is the usual
    # threshold for graphics. viridis' yellow end (L ~ 0.87) fails it, the range used passes.
    from analysis.present.figures.style import sequence_colours

    def luminance(rgb):
        linear = [c / 12.92 if c <= 0.03928 else ((c + 0.055) / 1.055) ** 2.4 for c in rgb[:3]]
        return 0.2126 * linear[0] + 0.7152 * linear[1] + 0.0722 * linear[2]

    for colour in sequence_colours(7):
        assert 1.05 / (luminance(colour) + 0.05) >= 3.0, colour
    assert 1.05 / (luminance(plt.get_cmap("viridis")(1.0)) + 0.05) < 3.0  # the check can fail


# ---------------------------------------------------------------- figure 6 (sweep_figures)

def _sweep_summary(run_dir, seeds, z_sem):
    """A summary of the one theory run (as analysis.stages.sweep writes it) with a growth entry of
    the given seed count and errors."""
    settings = reading.read_settings(run_dir)
    entry = lambda mean, sem: {"mean": mean, "sem": sem}  # noqa: E731
    return {"runs": [{"N": settings["N"], "phi": settings["phi"], "alpha": settings["alpha"],
                      "B": entry(2e-5, 1e-6),
                      "growth": {"k": [0.22, 0.32], "z": [0.05, 0.03], "z_sem": z_sem,
                                 "seeds": seeds}}],
            "sweep": {"B": entry(2e-5, 1e-6), "B_theory": 1.27e-5, "exponent": entry(3.1, 0.2),
                      "skipped": {}}}


def test_fig6_notes_a_noise_dominated_growth_panel(run_dir):
    from analysis.present.figures import sweep_figures

    def notes(fig):
        return [t.get_text() for t in fig.axes[2].texts]

    noisy = sweep_figures.sweep_figure(_sweep_summary(run_dir, 2, [0.08, 0.1]), [run_dir])
    assert any(n.startswith("noise-dominated: 2 seeds") for n in notes(noisy))
    clean = sweep_figures.sweep_figure(_sweep_summary(run_dir, 8, [0.005, 0.006]), [run_dir])
    assert not any("noise-dominated" in n for n in notes(clean))
    # N ticks as plain numbers, and no label calls a fit "theory"
    middle = clean.axes[1]
    clean.canvas.draw()
    assert [t.get_text() for t in middle.get_xticklabels()] == [str(int(run_figures_N(run_dir)))]
    labels = [line.get_label() for line in middle.lines]
    assert any(label.startswith("fit at the theory's slope") for label in labels)
    plt.close("all")


def run_figures_N(run_dir):
    return reading.read_settings(run_dir)["N"]


def test_fig6_renders_identically(run_dir, tmp_path, monkeypatch):
    from analysis.present.figures import sweep_figures
    from analysis.present.figures.style import save_figure

    monkeypatch.delenv("SOURCE_DATE_EPOCH", raising=False)
    summary = _sweep_summary(run_dir, 2, [0.08, 0.1])
    paths = []
    for name in ("a", "b"):
        fig = sweep_figures.sweep_figure(summary, [run_dir])
        paths.append(save_figure(fig, tmp_path / name / "fig6_sweep"))
        plt.close(fig)
    for a, b in zip(*paths):
        assert a.read_bytes() == b.read_bytes(), a.name


def test_partial_run_is_refused_naming_the_problem(synthetic_run, capsys):
    # a header-only timeseries.csv ended in "zero-size array to reduction operation maximum"
    from analysis.__main__ import main
    series = synthetic_run.path / "timeseries.csv"
    series.write_text(series.read_text().splitlines()[0] + "\n")
    out = synthetic_run.path / "figures"
    assert main(["figures", str(synthetic_run.path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"{series}: a header and no rows" in err and "Traceback" not in err
    assert not out.exists()


HYDRO_FIGURES = ("fig4_shear_profile", "fig5_energy_temperature", "fig7_density_temperature")
NAVIER_STOKES_NAME = "1D hydrodynamics, Navier–Stokes"
RHEOLOGY_NAME = "1D hydrodynamics, shear-flow rheology"


def _legend(fig):
    return [t.get_text() for t in fig.axes[0].get_legend().get_texts()]


def test_figures_4_5_7_draw_both_closures_of_the_hydrodynamics(run_dir, hydro, monkeypatch):
    # measured, zeroth-order theory and the 1D hydrodynamics with each stress closure, each
    # labelled in the legend in its own colour or line pattern; one solve per closure (cached),
    # shared by the three figures, not one per figure. Each solve is counted and answered with
    # the module's stored solution of the same scene (the solver's own tests are
    # test_hydrodynamics.py; a real solve here would cost seconds per closure).
    from analysis.models import hydrodynamics

    run_figures.hydro_history.cache_clear()
    solves = []
    solution = stored_histories(run_dir, hydro)
    monkeypatch.setattr(hydrodynamics.ShearHydrodynamics, "run",
                        lambda self, *a, **k: solves.append(self.scene.closure)
                        or solution[self.scene.closure])
    figures = run_figures.make_run_figures(run_dir)
    for name in HYDRO_FIGURES:
        legend = _legend(figures[name])
        assert any("theory" in label for label in legend), (name, legend)
        patterns = {}
        for closure_name in (NAVIER_STOKES_NAME, RHEOLOGY_NAME):
            lines = [line for line in figures[name].axes[0].lines
                     if line.get_label().startswith(closure_name)]
            assert lines and any(label.startswith(closure_name) for label in legend), (name, legend)
            patterns[closure_name] = {(line.get_color(), line.get_linestyle()) for line in lines}
        assert not patterns[NAVIER_STOKES_NAME] & patterns[RHEOLOGY_NAME], (name, patterns)
    run_figures.make_run_figures(run_dir)
    assert sorted(solves) == sorted(hydrodynamics.CLOSURES)
    run_figures.hydro_history.cache_clear()     # no stored answer left for a later real solve
    plt.close("all")


def test_figures_4_5_7_draw_the_stored_hydrodynamics_without_solving(run_dir, hydro,
                                                                      monkeypatch):
    # the pipeline's hydrodynamics product (analysis/stages/hydro_product.py) of the run's scene: both
    # closures drawn from it, no solve in the figures' process
    from analysis.models import hydrodynamics

    def no_solve(self, *args, **kwargs):
        raise AssertionError("solved again")

    monkeypatch.setattr(hydrodynamics.ShearHydrodynamics, "run", no_solve)
    figures = run_figures.make_run_figures(run_dir, hydro=hydro)
    for name in HYDRO_FIGURES:
        legend = _legend(figures[name])
        for closure_name in (NAVIER_STOKES_NAME, RHEOLOGY_NAME):
            assert any(label.startswith(closure_name) for label in legend), (name, legend)
    plt.close("all")


@pytest.mark.parametrize("failure", ["nan", "raise"])
def test_a_closure_without_a_finite_solution_has_no_curve(run_dir, hydro, monkeypatch, capsys,
                                                          failure):
    # the rheology's solve fails or is not finite: figs 4, 5, 7 keep the Navier–Stokes curve,
    # draw no rheology curve and no legend entry for it, and say why on stderr (the solves
    # answered with the module's stored solution of the same scene)
    import dataclasses

    from analysis.models import hydrodynamics

    solution = stored_histories(run_dir, hydro)

    def solve(N, phi, alpha, tau_end, closure=hydrodynamics.NAVIER_STOKES):
        if closure == hydrodynamics.NAVIER_STOKES:
            return solution[closure]
        if failure == "raise":
            raise FloatingPointError("the 1D solution left the finite numbers")
        history = solution[hydrodynamics.NAVIER_STOKES]
        return dataclasses.replace(history, ln_T=np.full_like(history.ln_T, np.nan),
                                   scene=dataclasses.replace(history.scene, closure=closure))

    monkeypatch.setattr(run_figures, "hydro_history", solve)
    figures = run_figures.make_run_figures(run_dir)
    for name in HYDRO_FIGURES:
        labels = [line.get_label() for line in figures[name].axes[0].lines] + _legend(figures[name])
        assert not any(RHEOLOGY_NAME in label for label in labels), (name, labels)
        assert any(NAVIER_STOKES_NAME in label for label in labels), (name, labels)
        assert text_overlaps(figures[name]) == [], name
    assert f"no {RHEOLOGY_NAME} curve" in capsys.readouterr().err
    plt.close("all")


def test_fig5_draws_the_late_law_that_analysis_json_holds(run_dir):
    # one producer: the figure reads T_decay_rate and its window from analysis.json (here a
    # planted rate and window start, which no fit of the dumps would give)
    import json
    from analysis.present.report import load_or_analyse
    analysis, _ = load_or_analyse(run_dir)
    planted = json.loads(json.dumps(analysis))
    planted["T_decay_rate"]["value"] = 0.01234
    planted["T_decay_rate"]["window"] = [321.0, planted["T_decay_rate"]["window"][1]]
    # ... and T̄ at the dumps and the final E/T̄ are the stored ones too
    planted["coarsening_history"]["T_bar"][-1] = 0.000123
    planted["E_over_T"]["value"] = 9.87
    timeseries = reading.read_timeseries(run_dir)
    settings = reading.read_settings(run_dir)
    fig = run_figures.plot_energy_temperature(timeseries, planted, int(settings["N"]),
                                              settings["phi"], settings["alpha"])
    labels = [line.get_label() for line in fig.axes[0].lines]
    assert any("τ ≥ 321: r = 0.0123" in label for label in labels), labels
    dumps = next(line for line in fig.axes[0].lines if line.get_label() == "T̄ at the dumps")
    assert dumps.get_ydata()[-1] == 0.000123
    assert ": 9.87 ± " in fig.axes[0].get_title()
    plt.close(fig)


def test_the_text_check_finds_two_texts_on_one_spot():
    fig, ax = plt.subplots()
    ax.set_axis_off()                      # no tick labels: only the two texts
    ax.set_title("a title")
    ax.text(0.5, 1.02, "over the title", transform=ax.transAxes, ha="center")
    ax.text(0.5, 0.5, "apart", transform=ax.transAxes, ha="center")
    assert [set(pair) for pair in text_overlaps(fig)] == [{"a title", "over the title"}]
    plt.close(fig)


def test_per_run_figures_have_no_overlapping_text_and_name_their_run(run_dir, hydro):
    # figs 4, 5 and haff said neither N nor the seed; legends sat on the data
    settings = reading.read_settings(run_dir)
    for name, fig in run_figures.make_run_figures(run_dir, hydro).items():
        if fig is None:
            continue
        assert text_overlaps(fig) == [], name
        shown = " ".join(text for text, _ in visible_texts(fig))
        assert f"N = {settings['N']}, seed {settings['seed']}" in shown, name
        plt.close(fig)


def test_fig6_has_no_overlapping_text_and_visible_error_bars(run_dir):
    from analysis.present.figures import sweep_figures
    fig = sweep_figures.sweep_figure(_sweep_summary(run_dir, 2, [0.08, 0.1]), [run_dir])
    assert text_overlaps(fig) == []
    # the middle panel's B N^3 points: open markers over capped bars, so the bars show
    middle = fig.axes[1]
    points = [line for line in middle.lines if line.get_marker() == "o"]
    assert points and all(line.get_markerfacecolor() == "none" for line in points)
    assert any(len(c.get_segments()) for c in middle.collections if hasattr(c, "get_segments"))
    plt.close(fig)


@pytest.mark.parametrize("B_rheology", [[2.1e-5, 2.4e-5], [float("nan"), float("nan")]],
                         ids=["given", "nan"])
def test_fig6_draws_the_rheology_beside_navier_stokes_where_the_summary_has_it(run_dir,
                                                                                B_rheology):
    # B·N³ of each closure from summary "B_hydro" / "B_rheology" (exponent in the legend);
    # NaN numbers (the closure not solved or not stationary): no curve and no legend entry
    from analysis.present.figures import sweep_figures

    summary = _sweep_summary(run_dir, 2, [0.08, 0.1])
    second = {**summary["runs"][0], "N": 2 * summary["runs"][0]["N"]}
    summary["runs"].append(second)
    for run, B_hydro, B_rheo in zip(summary["runs"], (2e-5, 2.2e-5), B_rheology):
        run.update(B_hydro=B_hydro, B_rheology=B_rheo)
    summary["sweep"].update(exponent_hydro=3.26, exponent_rheology=float("nan")
                            if np.isnan(B_rheology[0]) else 3.45)
    fig = sweep_figures.sweep_figure(summary, [run_dir])
    middle = fig.axes[1]
    legend = [t.get_text() for t in middle.get_legend().get_texts()]
    assert f"{NAVIER_STOKES_NAME} (no fit): exponent 3.26" in legend, legend
    rheology = [line for line in middle.lines if line.get_label().startswith(RHEOLOGY_NAME)]
    if np.isnan(B_rheology[0]):
        assert not rheology and not any(RHEOLOGY_NAME in label for label in legend), legend
    else:
        assert f"{RHEOLOGY_NAME} (no fit): exponent 3.45" in legend, legend
        N = np.array([run["N"] for run in summary["runs"]], dtype=float)
        np.testing.assert_allclose(rheology[0].get_ydata(), np.array(B_rheology) * N**3)
    assert text_overlaps(fig) == []
    plt.close(fig)


def test_a_hydro_folder_without_its_product_is_refused_in_one_line(tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        run_figures.main([str(tmp_path), "--out", str(tmp_path / "figs"), "--hydro",
                          str(tmp_path / "none")])
    assert stop.value.code == 2
    assert f"--hydro {tmp_path / 'none'}: no hydro.json there" in capsys.readouterr().err
    assert not (tmp_path / "figs").exists()
