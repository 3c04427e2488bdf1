"""Tests of analysis/stages/constitutive.py: per-strip points from a planted window, the a* bins, the
CLI's refusals, and the figure (pure numpy and matplotlib: no LAMMPS)."""

from types import SimpleNamespace

import numpy as np
import pytest

from analysis.stages import constitutive
from analysis.models import rheology
from analysis.models import theory
from analysis.models import transport
from analysis.stages.viscosity import STEEP_FRACTION

L, N_STRIPS, ALPHA = 28.0, 16, 0.85


def _planted_window(eta_factor=1.0, n1_factor=1.0):
    """A window whose strips carry P_xy = −eta_factor·η_GD·γ̇ and
    N1 = n1_factor × the rheology's N1/p × p (n, T, γ̇ of a shear state)."""
    s = (np.arange(N_STRIPS) + 0.5) * L / N_STRIPS
    k0 = 2 * np.pi / L
    n = 0.51 * (1 + 0.2 * np.cos(2 * k0 * s))
    T = 1.0 - 0.4 * np.cos(2 * k0 * s)
    rate = 0.3 * np.sin(k0 * s)
    phi = n * np.pi / 4
    eta_gd = transport.coefficients(phi, T, ALPHA).shear_viscosity
    a_star = np.abs(rate) / theory.collision_frequency(phi, T)
    model = rheology.UniformShearRheology(ALPHA, phi).compute(a_star)
    p = theory.pressure(n, T, phi, ALPHA)
    h = L / N_STRIPS
    return SimpleNamespace(counts=n * h * L, temperature=T, shear_rate=rate,
                           kinetic_stress=-0.3 * eta_factor * eta_gd * rate,
                           collisional_stress=-0.7 * eta_factor * eta_gd * rate,
                           normal_stress_difference=n1_factor * model.normal_stress_difference * p,
                           a_star=a_star, model=model)


def test_window_points_read_the_planted_viscosity_and_normal_stress():
    w = _planted_window(eta_factor=0.9, n1_factor=1.5)
    points = constitutive.window_points(w, ALPHA, L, N_STRIPS)
    # exact up to round-off: the planted stress is the formula the points invert
    np.testing.assert_allclose(points["reduced_shear_rate"], w.a_star, rtol=1e-12)
    np.testing.assert_allclose(points["eta_over_gd"], 0.9, rtol=1e-12)
    np.testing.assert_allclose(points["eta_over_gd_rheology"], w.model.viscosity_ratio,
                               rtol=1e-12)
    np.testing.assert_allclose(points["n1_over_p"], 1.5 * points["n1_over_p_rheology"],
                               rtol=1e-12)
    steep = np.abs(w.shear_rate) > STEEP_FRACTION * np.max(np.abs(w.shear_rate))
    assert (points["steep"] > 0).tolist() == steep.tolist()


def test_bins_hold_equal_points_and_compare_at_the_same_states():
    w = _planted_window(eta_factor=1.0, n1_factor=1.0)
    points = constitutive.pooled([constitutive.window_points(w, ALPHA, L, N_STRIPS)] * 3)
    rows = constitutive.binned(points, bins=4)
    assert [r["strips"] for r in rows] == [12] * 4
    assert all(r["a_star_low"] <= r["reduced_shear_rate"] <= r["a_star_high"] for r in rows)
    # measured = the rheology's N1 in every bin; η read in the steep bins only, ratio 1 there
    for r in rows:
        assert r["n1_gap_percent"] == pytest.approx(0.0, abs=1e-9)
    steep_rows = [r for r in rows if r["steep_strips"]]
    assert steep_rows and rows[0]["steep_strips"] == 0 and rows[0]["eta_over_gd"] is None
    summary = constitutive.group_summary(points)
    assert summary["n1_measured_over_rheology"] == pytest.approx(1.0, rel=1e-12)
    assert summary["eta_over_gd"] == pytest.approx(1.0, rel=1e-12)
    with pytest.raises(ValueError, match="bins must be an integer >= 1"):
        constitutive.binned(points, bins=0)
    with pytest.raises(ValueError, match="fewer than bins = 100"):
        constitutive.binned(points, bins=100)


def test_curve_is_the_rheology_and_starts_at_navier_stokes():
    c = constitutive.curve(ALPHA, 0.4, 0.5, points=11)
    assert c["eta_over_gd"][0] == pytest.approx(1.0, rel=1e-9)   # a* → 0: Garzó–Dufty's η
    assert c["n1_over_p"][0] == pytest.approx(0.0, abs=1e-12)
    assert np.all(np.diff(c["eta_over_gd"]) < 0) and np.all(np.diff(c["n1_over_p"]) > 0)


@pytest.mark.parametrize("args, message", [
    (["--bins", "0"], "--bins must be an integer >= 1"),
    (["--tau-min", "-1"], "--tau-min must be a number >= 0"),
    (["--window-tau", "0"], "window_tau must be a positive number"),
    (["--tau-min", "200", "600"], "--tau-min: give one value or one per run (1), got 2"),
])
def test_cli_refuses_bad_options_in_one_line(tmp_path, capsys, args, message):
    (tmp_path / "run.json").write_text("{}")
    with pytest.raises(SystemExit) as exit_info:
        constitutive.main([str(tmp_path), "--out", str(tmp_path / "c"), *args])
    assert exit_info.value.code == 2
    assert message in capsys.readouterr().err


def test_cli_names_a_folder_that_is_not_a_run(tmp_path, capsys):
    with pytest.raises(SystemExit):
        constitutive.main([str(tmp_path / "nothing"), "--out", str(tmp_path / "c")])
    assert "nothing: no run.json" in capsys.readouterr().err


def test_figure_draws_points_and_curve_with_labelled_axes():
    from analysis.present.figures.constitutive_figure import constitutive_figure
    from analysis.present.figures.style import plt

    w = _planted_window()
    points = constitutive.pooled([constitutive.window_points(w, ALPHA, L, N_STRIPS)])
    group = {"alpha": ALPHA, "N": 400, "bins": constitutive.binned(points, 4),
             "curve": constitutive.curve(ALPHA, 0.4, 0.5)}
    fig = constitutive_figure([group])
    try:
        for ax in fig.axes:
            assert "dimensionless" in ax.get_xlabel() and "dimensionless" in ax.get_ylabel()
            assert ax.lines   # the rheology's curve
        assert any("rheology" in t.get_text() for t in fig.axes[1].get_legend().get_texts())
    finally:
        plt.close(fig)


def test_the_table_sits_beside_the_figure_whatever_the_stem():
    # "alpha0.7" is a stem, not a file with suffix ".7" (it was written as alpha0.json)
    assert str(constitutive.json_path("out/alpha0.7")) == "out/alpha0.7.json"
    assert str(constitutive.json_path("out/c.png")) == "out/c.json"


def test_a_run_without_a_late_shear_state_is_one_line_before_any_compute(synthetic_run,
                                                                        tmp_path, capsys):
    # the synthetic run's dumps are at τ 1 and 2: none in the late window τ >= 200 (its
    # run.json given the diameter a driver run has, so the dumps are what is missing)
    import json
    settings = json.loads((synthetic_run.path / "run.json").read_text())
    (synthetic_run.path / "run.json").write_text(json.dumps({**settings, "diameter": 1.0}))
    assert constitutive.main([str(synthetic_run.path), "--out", str(tmp_path / "c")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "0 dumps with τ >= 200" in err
    assert not (tmp_path / "c.json").exists()
