"""analysis.stages.sweep (per-N statistics, the B·N³ exponent) and figure 6 (analysis.present.figures.sweep_figures).

The runs are synthetic folders: run.json with the settings and analysis.json with planted
quantities, so every expected number is known by construction.
"""
import json
import math
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from analysis.stages import sweep as sw
from physics.contracts import TIMESERIES_COLUMNS

SETTINGS = {"phi": 0.4, "alpha": 0.85, "tau_end": 600, "kappa": 0.01, "steps_per_contact": 50}
B_PLANTED = 1.3e-5  # N-independent, as the theory says


def write_run(folder, N, seed, values, sems=None, theory=None, settings=None, drop=(),
              skipped=None):
    """A run folder with run.json and analysis.json ({"value", "sem", "window", "theory"})."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    run = {"N": N, "seed": seed, **SETTINGS, **(settings or {}), "status": "complete"}
    (folder / "run.json").write_text(json.dumps(run))
    analysis = {}
    for key in sw.QUANTITIES:
        if key in drop:
            continue
        analysis[sw.ANALYSIS_KEYS.get(key, key)] = {
            "value": values.get(key, 1.0), "sem": (sems or {}).get(key, 0.1),
                         "window": [200, 600], "theory": (theory or {}).get(key)}
    analysis["skipped"] = skipped or {}
    (folder / "analysis.json").write_text(json.dumps(analysis))
    return folder


def planted_sweep(tmp_path, Ns=(100, 150, 200, 300, 400), seeds=(1, 2, 3, 4), rel_noise=0.05,
                  rng_seed=3):
    """B = B_PLANTED·(1 + noise) per seed; each run reports sem = rel_noise·B."""
    rng = np.random.default_rng(rng_seed)
    folders = []
    for N in Ns:
        for seed in seeds:
            B = B_PLANTED * (1 + rel_noise * rng.standard_normal())
            folders.append(write_run(tmp_path / f"N{N}" / f"seed{seed}", N, seed,
                                     {"B": B, "t_e": -50.0 + seed},
                                     {"B": rel_noise * B_PLANTED},
                                     theory={"B": 1.34e-5, "E_over_T": 4.14}))
    return folders


def test_planted_N_cubed_gives_exponent_three_within_its_error(tmp_path):
    result = sw.SizeSweep().compute(planted_sweep(tmp_path))
    exponent = result.summary["sweep"]["exponent"]
    # 3 standard errors: a 0.3 % false-alarm rate for a correct error estimate
    assert abs(exponent["mean"] - 3.0) < 3 * exponent["sem"]
    # the error is meaningful: ~ 5 %/sqrt(4 seeds) per point over ln N spanning 1.4
    assert 0.005 < exponent["sem"] < 0.2
    assert result.summary["sweep"]["exponent_theory"] == 3.0


def test_exact_power_law_is_recovered_with_the_textbook_slope_error():
    N = np.array([100, 200, 400, 800], dtype=float)
    s = 0.02  # the same relative sem on every point
    fit = sw.fit_power_law(N, 7.0 * N**2.5, s * 7.0 * N**2.5)
    assert_allclose(fit.exponent, 2.5, rtol=1e-12)
    assert_allclose(np.exp(fit.log_prefactor), 7.0, rtol=1e-10)
    assert fit.chi2 < 1e-20 and fit.dof == 2
    # equal weights: sem(slope) = s / sqrt(sum (x - mean x)^2), no Birge inflation (chi2 = 0)
    x = np.log(N)
    assert_allclose(fit.exponent_sem, s / np.sqrt(np.sum((x - x.mean()) ** 2)), rtol=1e-10)


def test_scatter_beyond_the_sems_inflates_the_error():
    N = np.array([100, 200, 400, 800], dtype=float)
    y = N**3 * np.array([1.0, 1.3, 0.8, 1.2])  # 20 % scatter
    tight = sw.fit_power_law(N, y, 0.01 * y)     # sems claim 1 %
    assert tight.chi2 / tight.dof > 1
    x = np.log(N)
    bare = 0.01 / np.sqrt(np.sum((x - x.mean()) ** 2))
    assert_allclose(tight.exponent_sem, bare * np.sqrt(tight.chi2 / tight.dof), rtol=1e-10)


def test_mean_and_sem_over_seeds(tmp_path):
    folders = [write_run(tmp_path / f"s{i}", 200, i, {"E_over_T": v})
               for i, v in enumerate([1.0, 2.0, 3.0, 4.0], start=1)]
    size = sw.SizeSweep().compute(folders).sizes[0]
    # values 1..4: mean 2.5, sample variance 5/3, sem = sqrt(5/3 / 4)
    assert_allclose(size["E_over_T"]["mean"], 2.5)
    assert_allclose(size["E_over_T"]["sem"], math.sqrt(5.0 / 12.0))
    assert size["seeds"] == [1, 2, 3, 4]


def test_one_seed_reports_its_own_sem(tmp_path):
    folder = write_run(tmp_path / "r", 100, 1, {"B": 2e-5}, {"B": 3e-6})
    size = sw.SizeSweep().compute([folder]).sizes[0]
    assert size["B"] == {"mean": 2e-5, "sem": 3e-6}


def test_summary_has_every_key_and_settings(tmp_path):
    # --no-hydro: the 1D solves (seconds per N) and their keys are the tests of
    # "<key>_hydro" below and test_hydro_product.py
    out = tmp_path / "summary.json"
    sw.main(["--runs", *map(str, planted_sweep(tmp_path, Ns=(100, 200), seeds=(1, 2))),
             "--no-hydro", "--out", str(out)])
    summary = json.loads(out.read_text())
    assert set(summary) == {"runs", "sweep", "scenes", "regime_agreement"}
    assert [r["N"] for r in summary["runs"]] == [100, 200]
    for run in summary["runs"]:
        for key in sw.QUANTITIES:
            assert set(run[key]) == {"mean", "sem"}
        for key in ("N", "phi", "alpha", "seeds", "tau_end", "kappa", "steps_per_contact"):
            assert key in run
        assert run["B_theory"] == 1.34e-5 and run["E_over_T_theory"] == 4.14
        assert "T_bar_theory" not in run  # no theory value given: no key
    assert set(summary["sweep"]["exponent"]) == {"mean", "sem"}


def test_missing_quantity_is_a_clear_error(tmp_path):
    folder = write_run(tmp_path / "r", 100, 1, {}, drop=("B", "t_e"))
    with pytest.raises(ValueError, match=r"lacks the quantities \['t_e', 'B'\]"):
        sw.SizeSweep().compute([folder])


def test_quantity_of_a_skipped_group_is_null_with_the_reason(tmp_path):
    reason = "no record with τ >= 200 (last τ = 10)"
    folder = write_run(tmp_path / "r", 100, 1, {}, drop=("B", "t_e"), skipped={"tail": reason})
    summary = sw.SizeSweep().compute([folder]).summary
    assert np.isnan(summary["runs"][0]["B"]["mean"])
    assert summary["sweep"]["skipped"] == {str(folder): {"tail": reason}}


def test_reference_with_its_own_sem_is_not_a_theory_value(tmp_path):
    # analysis.json compares T_e_from_omega with the measured T_e_fit ("theory_sem" set)
    folder = write_run(tmp_path / "r", 100, 1, {}, theory={"T_e_from_omega": 0.5})
    data = json.loads((folder / "analysis.json").read_text())
    data["T_e_from_omega"]["theory_sem"] = 0.01
    (folder / "analysis.json").write_text(json.dumps(data))
    assert "T_e_from_omega_theory" not in sw.SizeSweep().compute([folder]).sizes[0]


def test_missing_analysis_file_is_a_clear_error(tmp_path):
    folder = write_run(tmp_path / "r", 100, 1, {})
    (folder / "analysis.json").unlink()
    with pytest.raises(ValueError, match="analysis.json does not exist"):
        sw.load_run(folder)


def test_missing_setting_is_a_clear_error(tmp_path):
    folder = write_run(tmp_path / "r", 100, 1, {})
    run = json.loads((folder / "run.json").read_text())
    del run["kappa"]
    (folder / "run.json").write_text(json.dumps(run))
    with pytest.raises(ValueError, match="no setting 'kappa'"):
        sw.load_run(folder)


def test_runs_of_one_scene_with_different_accuracy_are_refused(tmp_path):
    a = write_run(tmp_path / "a", 100, 1, {})
    b = write_run(tmp_path / "b", 200, 1, {}, settings={"kappa": 0.02})
    with pytest.raises(ValueError, match="setting 'kappa' differs"):
        sw.SizeSweep().compute([a, b])


# ---------------------------------------------------------------- scenes and regimes

SCENE_KEYS = {"phi", "alpha", "N", "regime_measured", "regime_theory", "k0", "kstar_perp",
              "kstar_H"}


def test_one_scene_summary_has_the_scenes_contract_with_the_measured_regime(tmp_path):
    """conftest's synthetic run (N = 400 at φ 0.4, α 0.85: inside the window, a planted shear
    flow A/v̄0 = 2 on a uniform lattice) as a sweep of one size and one seed."""
    from analysis.models import theory
    from conftest import write_synthetic_run

    run = write_synthetic_run(tmp_path / "N400" / "seed7")
    write_run(run.path, 400, 7, {})           # its analysis.json (run.json: the same scene)
    _add_late_regime(run.path)
    summary = sw.SizeSweep().compute([run.path]).summary
    assert "sweep" in summary and "sweeps" not in summary
    (entry,) = summary["scenes"]
    assert SCENE_KEYS <= set(entry)
    assert (entry["phi"], entry["alpha"], entry["N"]) == (0.4, 0.85, 400)
    assert entry["regime_theory"] == "shear" and entry["regime_measured"] == "shear"
    assert entry["regime_seeds"] == ["shear"] and entry["seeds"] == [7]
    assert_allclose(entry["k0"], 2 * np.pi / math.sqrt(400 * np.pi / 1.6), rtol=1e-12)
    assert_allclose(entry["kstar_perp"], theory.k_perp_star(0.4, 0.85), rtol=1e-12)
    assert_allclose(entry["kstar_H"], theory.k_heat_star(0.4, 0.85), rtol=1e-12)
    assert entry["shear_amplitude_over_v0"] > entry["shear_threshold"]
    assert summary["regime_agreement"] == {"agree": 1, "total": 1}


def test_two_scenes_are_swept_apart_and_listed_in_the_scenes_contract(tmp_path):
    """Two (φ, α) scenes with their own accuracy: one entry per (φ, α, N), one sweep per scene;
    runs without dumps have no measured regime, the reason is given, and they are not counted."""
    folders = [write_run(tmp_path / f"a85_N{N}_s{s}", N, s, {"B": 1e-5 * (1 + 0.01 * s)})
               for N in (100, 400) for s in (1, 2)]
    folders += [write_run(tmp_path / f"a7_N{N}_s1", N, 1, {}, settings={"alpha": 0.7,
                                                                       "kappa": 0.02})
                for N in (50, 2000)]
    summary = sw.SizeSweep().compute(folders).summary
    assert "sweep" not in summary
    assert [(s["alpha"], s["N"]) for s in summary["runs"]] == [
        (0.7, 50), (0.7, 2000), (0.85, 100), (0.85, 400)]
    assert [(s["phi"], s["alpha"]) for s in summary["sweeps"]] == [(0.4, 0.7), (0.4, 0.85)]
    assert summary["sweeps"][1]["N_fit"] == [100, 400]
    scenes = summary["scenes"]
    assert [(e["alpha"], e["N"]) for e in scenes] == [(0.7, 50), (0.7, 2000), (0.85, 100),
                                                      (0.85, 400)]
    # theory: α = 0.7 has its window at ~71-390 (N_shear, N_heat of theory.size_window)
    assert [e["regime_theory"] for e in scenes] == ["homogeneous", "clusters", "shear", "shear"]
    assert all(e["regime_measured"] is None and "analyse the run again" in e["regime_note"]
               for e in scenes)
    assert summary["regime_agreement"] == {"agree": 0, "total": 0}


def test_measured_regime_is_the_majority_of_the_seeds():
    assert sw.measured_regime(["shear", "shear", "clusters"]) == "shear"
    assert sw.measured_regime(["shear", "clusters"]) == sw.MIXED
    assert sw.measured_regime(["shear", None]) == "shear"       # unclassified seeds left out
    assert sw.measured_regime([None, None]) is None


def test_regime_agreement_counts_the_measured_sizes(tmp_path):
    from conftest import write_synthetic_run

    shear = write_synthetic_run(tmp_path / "shear")
    write_run(shear.path, 400, 7, {})
    # the same planted shear state labelled N = 2000 (k0 below k*_H: theory says clusters)
    other = write_synthetic_run(tmp_path / "other")
    write_run(other.path, 2000, 7, {})
    for run in (shear, other):
        _add_late_regime(run.path)
    summary = sw.SizeSweep().compute([shear.path, other.path]).summary
    assert [e["regime_theory"] for e in summary["scenes"]] == ["shear", "clusters"]
    assert [e["regime_measured"] for e in summary["scenes"]] == ["shear", "shear"]
    assert summary["regime_agreement"] == {"agree": 1, "total": 2}


def _add_late_regime(folder, **changes):
    """analysis.json "late_regime" as the analysis writes it, from the folder's dumps."""
    from analysis.measure import regimes
    _add_to_analysis(folder, late_regime={**regimes.classify_run(folder).as_dict(), **changes})


def test_the_regime_is_read_from_analysis_json_not_the_dumps(tmp_path):
    from conftest import write_synthetic_run
    run = write_synthetic_run(tmp_path / "run")
    write_run(run.path, 400, 7, {})
    _add_late_regime(run.path, regime="clusters")       # what analysis.json says wins
    for dump in (run.path / "dumps").iterdir():
        dump.unlink()
    (entry,) = sw.SizeSweep().compute([run.path]).summary["scenes"]
    assert entry["regime_seeds"] == ["clusters"] and "regime_note" not in entry


def test_an_older_analysis_or_a_skipped_regime_leaves_the_seed_unclassified(tmp_path):
    old = write_run(tmp_path / "old", 400, 1, {})             # analysis.json has no late_regime
    skipped = write_run(tmp_path / "skipped", 400, 2, {})
    _add_to_analysis(skipped, skipped={"late_regime": "frames: need at least one frame"})
    (entry,) = sw.SizeSweep().compute([old, skipped]).summary["scenes"]
    assert entry["regime_seeds"] == [None, None] and entry["regime_measured"] is None
    assert "old/analysis.json has no \"late_regime\"" in entry["regime_note"]
    assert "seed 2: frames: need at least one frame" in entry["regime_note"]
    assert "late_regime" not in sw.load_run(skipped).skipped   # not a quantity's skip


def test_the_command_says_when_seeds_are_unclassified(tmp_path, capsys):
    old = write_run(tmp_path / "old", 400, 1, {})             # an older analysis.json
    sw.main(["--runs", str(old), "--no-hydro", "--out", str(tmp_path / "summary.json")])
    assert "sizes with unclassified seeds" in capsys.readouterr().err


def test_no_runs_is_refused():
    with pytest.raises(ValueError, match="runs must hold at least one"):
        sw.SizeSweep().compute([])


def test_unmeasured_B_leaves_exponent_null_with_a_note(tmp_path):
    # e.g. runs too short for a tail: B is null in analysis.json
    folders = [write_run(tmp_path / f"N{N}", N, 1, {"B": None}) for N in (30, 60)]
    out = sw.write_summary(sw.SizeSweep().compute(folders).summary, tmp_path / "s.json")
    summary = json.loads(out.read_text())  # valid JSON: NaN written as null
    assert summary["sweep"]["exponent"] == {"mean": None, "sem": None}
    assert "power-law fit needs" in summary["sweep"]["note"]


def test_properties_before_compute_are_an_error():
    with pytest.raises(RuntimeError, match="compute"):
        sw.SizeSweep().summary


# ---------------------------------------------------------------- figure 6

def write_timeseries(folder, N, B, t_e):
    """E(t) = B N^3 / (t - t_e)^2 on a log grid, in the timeseries.csv columns."""
    t = np.geomspace(1.0, 1e5, 60)
    E = B * N**3 / (t - t_e) ** 2
    tau = np.linspace(0.0, 600.0, t.size)
    rows = [",".join(TIMESERIES_COLUMNS)] + [f"{i},{ti},{ti},{taui},1,{Ei},1,0.01,{taui * N / 2},0"
                       for i, (ti, taui, Ei) in enumerate(zip(t, tau, E))]
    (Path(folder) / "timeseries.csv").write_text("\n".join(rows) + "\n")


def test_sweep_figure_writes_png_and_pdf(tmp_path):
    from analysis.present.figures import sweep_figures

    folders = planted_sweep(tmp_path, Ns=(100, 200, 400), seeds=(1, 2))
    for folder in folders:
        N = json.loads((folder / "run.json").read_text())["N"]
        write_timeseries(folder, N, B_PLANTED, -50.0)
    summary = sw.SizeSweep().compute(folders).summary
    # a growth entry with a rate that could not be measured (null in the JSON) is drawn without it
    summary["runs"][0]["growth"] = {"k": [0.2, 0.3], "z": [0.05, float("nan")],
                                    "z_sem": [0.01, float("nan")], "seeds": 2}
    summary_path = sw.write_summary(summary, tmp_path / "summary.json")
    assert json.loads(summary_path.read_text())["runs"][0]["growth"]["z"][1] is None
    stem = tmp_path / "fig" / "fig6_sweep"
    sweep_figures.main(["--summary", str(summary_path), "--runs", *map(str, folders),
                        "--out", str(stem)])
    for suffix in (".png", ".pdf"):
        path = stem.with_suffix(suffix)
        assert path.is_file() and path.stat().st_size > 1000


def test_size_panel_draws_the_hydrodynamics_where_the_summary_has_it(tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from analysis.present.figures.sweep_figures import plot_size_scaling

    folders = planted_sweep(tmp_path, Ns=(100, 200, 400), seeds=(1, 2))
    summary = sw.SizeSweep().compute(folders).summary
    label = "1D hydrodynamics, Navier–Stokes (no fit)"   # no exponent_hydro in the summary
    fig, ax = plt.subplots()
    plot_size_scaling(ax, summary)       # no B_hydro in the summary: no curve
    assert label not in [line.get_label() for line in ax.get_lines()]
    for entry, B in zip(summary["runs"], (2e-5, 2.2e-5, 2.6e-5)):
        entry["B_hydro"] = B
    fig, ax = plt.subplots()
    plot_size_scaling(ax, summary)
    hydro = [line for line in ax.get_lines() if line.get_label() == label]
    assert len(hydro) == 1
    np.testing.assert_allclose(hydro[0].get_ydata(),
                               np.array([2e-5, 2.2e-5, 2.6e-5]) * np.array([100, 200, 400]) ** 3)
    plt.close("all")


def test_stalled_runs_do_not_enter_the_tail_fit(tmp_path):
    # a run that stopped colliding (driver stop_reason "stalled ...") keeps its measured state
    # but not B or t_e; the N^3 fit then uses the other sizes only
    folders = planted_sweep(tmp_path, Ns=(200, 300, 400), seeds=(1, 2))
    stalled = write_run(tmp_path / "N100" / "seed1", 100, 1, {"B": 10.0, "t_e": 1e17},
                        settings={"stop_reason": "stalled at tau = 724: the gas stopped colliding"})
    summary = sw.SizeSweep().compute(folders + [stalled]).summary
    small = summary["runs"][0]
    assert small["N"] == 100 and np.isnan(small["B"]["mean"]) and np.isnan(small["t_e"]["mean"])
    assert 100 not in summary["sweep"]["N_fit"]
    assert summary["sweep"]["skipped"][str(stalled)]["tail"].startswith("stalled")


@pytest.mark.parametrize("change, enters", [(1000.0, False), (1e-3, False), (1.15, True),
                                            (0.8, True)])
def test_runs_whose_E_over_T_is_not_stationary_do_not_enter_the_tail_fit(tmp_path, change,
                                                                          enters):
    # the E tail assumes E ∝ T̄: a run whose E/T̄ changed by 1000x over the late window (as the
    # N = 150 paper runs) is not in that state; 1.15x and 0.8x (N >= 200 there: 0.78x–1.3x) are
    folders = planted_sweep(tmp_path, Ns=(200, 300, 400), seeds=(1, 2))
    odd = write_run(tmp_path / "N150" / "seed1", 150, 1, {"B": 0.06, "t_e": -3e17})
    path = odd / "analysis.json"
    analysis = json.loads(path.read_text())
    analysis["E_over_T_change"] = {"value": change, "sem": 0.1, "window": [200, 600]}
    path.write_text(json.dumps(analysis))
    summary = sw.SizeSweep().compute(folders + [odd]).summary
    assert (150 in summary["sweep"]["N_fit"]) == enters
    if not enters:
        assert "not the stationary shear state" in summary["sweep"]["skipped"][str(odd)]["tail"]
        assert np.isnan(summary["runs"][0]["B"]["mean"])


def test_growth_rates_are_fitted_to_the_seed_mean_power(tmp_path):
    # 8 seeds of noise-driven modes (power 1 + β g(τ; z), 30% multiplicative scatter per seed,
    # as one realisation of two vectors per |k|): the seed mean gives the planted z within errors
    from analysis.fitting import growth_fits
    rng = np.random.default_rng(5)
    tau = [1.0, 2.0, 5.0, 10.0, 20.0, 30.0]
    k = [0.2242, 0.3171, 0.4484]
    z_planted = [0.0694 - 0.34 * kj**2 for kj in k]
    runs = []
    for seed in range(1, 9):
        power = [[(1.0 + 0.15 * float(growth_fits.growth_from_noise(t, z)))
                  * math.exp(0.3 * rng.standard_normal()) for z in z_planted] for t in tau]
        folder = write_run(tmp_path / f"seed{seed}", 400, seed, {"B": B_PLANTED})
        path = folder / "analysis.json"
        analysis = json.loads(path.read_text())
        analysis["mode_power"] = {"tau": [t * (1 + 1e-3 * seed) for t in tau], "k": k,
                                  "power": power}
        path.write_text(json.dumps(analysis))
        runs.append(folder)
    summary = sw.SizeSweep().compute(runs).summary
    growth = summary["runs"][0]["growth"]
    assert growth["seeds"] == 8
    pooled = summary["sweep"]["growth"]          # one N here: the same line, from its 3 points
    assert pooled["points"] == 3
    assert pooled["gamma0"]["mean"] == pytest.approx(growth["gamma0"]["mean"], rel=1e-9)
    for z, z_sem, planted in zip(growth["z"], growth["z_sem"], z_planted):
        assert abs(z - planted) < 3 * z_sem, (z, z_sem, planted)
    assert abs(growth["gamma0"]["mean"] - 0.0694) < 3 * growth["gamma0"]["sem"]
    one = sw.SizeSweep().compute(runs[:1]).summary["runs"][0]["growth"]
    assert "one seed" in one["note"]


# ---------------------------------------------------------------- hydrodynamics (issue 15)

def test_hydro_numbers_per_N_and_their_exponent(tmp_path, monkeypatch):
    # the 1D solver is stood in for by a planted result, so the sweep's bookkeeping is tested
    # alone: every "<key>_hydro" lands in its N's entry, B_hydro follows the stationarity rule
    # and the exponent is the slope of ln(B_hydro N³) over the measured fit's sizes
    def planted(N, phi, alpha, tau_end, closure=None):
        result = {f"{k}_hydro": 0.5 for k in sw.HYDRO_QUANTITIES}
        result.update({"B_hydro": 2e-5 * (N / 200.0) ** 0.4, "D_perp_hydro": 0.3,
                       "hydro_model": "garzo-dufty", "hydro_grid_points": 16,
                       "hydro_steps": 10, "t_e_hydro": -1.0, "tau_end_hydro": tau_end,
                       "E_over_T_change_hydro": 5.0 if N == 100 else 1.0,
                       "reduced_shear_rate_max_hydro": 0.2})
        if closure == "rheology":   # the same numbers under the rheology's names, B ∝ N^0.3
            result = {k.replace("_hydro", "_rheology"): v for k, v in result.items()}
            result["B_rheology"] = 3e-5 * (N / 200.0) ** 0.3
        return result, 0.01

    monkeypatch.setattr(sw, "_hydro_solution", planted)
    folders = planted_sweep(tmp_path, Ns=(100, 200, 300, 400), seeds=(1, 2))
    summary = sw.SizeSweep(hydro=True).compute(folders).summary
    by_N = {r["N"]: r for r in summary["runs"]}
    for key in sw.HYDRO_QUANTITIES:
        assert f"{key}_hydro" in by_N[400]
    assert math.isnan(by_N[100]["B_hydro"]) and "stationary" in by_N[100]["hydro"]["note"]
    assert by_N[200]["hydro"]["grid_points"] == 16
    # B_hydro ∝ N^0.4 planted → B_hydro N³ ∝ N^3.4, over the sizes with a B_hydro
    assert summary["sweep"]["exponent_hydro"] == pytest.approx(3.4, abs=1e-9)
    assert summary["sweep"]["N_fit_hydro"] == [200, 300, 400]
    # the rheology closure alike, under its own names (its B ∝ N^0.3 planted)
    for key in sw.HYDRO_QUANTITIES:
        assert f"{key}_rheology" in by_N[400]
    assert math.isnan(by_N[100]["B_rheology"]) and "stationary" in by_N[100]["rheology"]["note"]
    assert "D_perp_rheology" not in by_N[400] and by_N[200]["rheology"]["grid_points"] == 16
    assert summary["sweep"]["exponent_rheology"] == pytest.approx(3.3, abs=1e-9)
    assert summary["sweep"]["N_fit_rheology"] == [200, 300, 400]
    # without hydro=True nothing of it is computed or written
    plain = sw.SizeSweep().compute(folders).summary
    assert "exponent_hydro" not in plain["sweep"] and "B_hydro" not in plain["runs"][0]
    assert "exponent_rheology" not in plain["sweep"] and "B_rheology" not in plain["runs"][0]


def test_hydro_entry_solves_the_scene(tmp_path):
    # the real solver at N = 200 (≈ 1 s): a stationary shear state, numbers beside the measured
    entry = sw.hydro_entry(200, 0.4, 0.85, 300.0)
    assert 1.0 < entry["shear_amplitude_over_v0_hydro"] < 3.0
    assert entry["E_over_T_hydro"] > 1.0 and entry["B_hydro"] > 0
    assert entry["dT_dn_ratio_hydro"] < 0 < entry["dn_amplitude_hydro"]
    assert abs(entry["hydro"]["E_over_T_change"] - 1) < 0.1


def test_hydro_entry_of_a_run_too_short_is_nan_with_the_reason():
    entry = sw.hydro_entry(200, 0.4, 0.85, 100.0)
    assert math.isnan(entry["B_hydro"]) and "fewer than 3 records" in entry["hydro"]["note"]
    entry = sw.hydro_entry(200, 0.4, 0.85, 100.0, "rheology")
    assert math.isnan(entry["B_rheology"]) and "fewer than 3 records" in entry["rheology"]["note"]


def test_rheology_entry_solves_the_scene_from_alpha_phi_N_alone():
    # the real solver with the rheology's stress at N = 200 (≈ 2 s): its own keys, the same
    # reading as _hydro, and a thinner viscosity holding a stronger flow than Navier–Stokes'
    rheo = sw.hydro_entry(200, 0.4, 0.85, 300.0, "rheology")
    ns = sw.hydro_entry(200, 0.4, 0.85, 300.0)
    assert rheo["shear_amplitude_over_v0_rheology"] > ns["shear_amplitude_over_v0_hydro"]
    assert rheo["B_rheology"] > 0 and abs(rheo["rheology"]["E_over_T_change"] - 1) < 0.1
    assert rheo["E_over_T_thermal_rheology"] > rheo["E_over_T_rheology"]   # dense = cold


def test_hydro_entry_reads_the_stored_product_instead_of_solving(tmp_path, monkeypatch):
    # the pipeline's hydrodynamics rule solved it (analysis/stages/hydro_product.py): the sweep takes
    # its entry as stored, and a closure stored as an error is NaN with that reason
    from analysis.models import hydrodynamics

    def no_solve(*args, **kwargs):
        raise AssertionError("solved again")

    monkeypatch.setattr(hydrodynamics, "solve", no_solve)
    monkeypatch.setattr(sw, "STORED_HYDRO", {})
    sw._hydro_solution.cache_clear()
    result = {f"{k}_hydro": 0.5 for k in sw.HYDRO_QUANTITIES}
    result.update({"dn_amplitude_hydro": None, "D_perp_hydro": 0.3, "hydro_model": "garzo-dufty",
                   "hydro_grid_points": 16, "hydro_steps": 10, "t_e_hydro": -1.0,
                   "tau_end_hydro": 300.5, "E_over_T_change_hydro": 1.0,
                   "reduced_shear_rate_max_hydro": 0.2})
    folder = tmp_path / "hydro" / "N200"
    folder.mkdir(parents=True)
    (folder / "hydro.json").write_text(json.dumps({
        "N": 200, "phi": 0.4, "alpha": 0.85, "tau_end": 300.0,
        "closures": {"navier-stokes": result, "rheology": {"error": "it left the numbers"}}}))
    try:
        sw.use_hydro_products([folder])
        entry = sw.hydro_entry(200, 0.4, 0.85, 300.0)
        assert entry["B_hydro"] == 0.5 and entry["hydro"]["grid_points"] == 16
        assert math.isnan(entry["dn_amplitude_hydro"])     # null in the file: NaN
        rheology = sw.hydro_entry(200, 0.4, 0.85, 300.0, "rheology")
        assert math.isnan(rheology["B_rheology"])
        assert rheology["rheology"]["note"] == "it left the numbers"
    finally:
        sw._hydro_solution.cache_clear()


def test_the_sweep_refuses_a_hydro_folder_without_its_product(tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        sw.main(["--runs", str(tmp_path), "--hydro", str(tmp_path / "none"), "--out",
                 str(tmp_path / "summary.json")])
    assert stop.value.code == 2
    assert f"--hydro {tmp_path / 'none'}: no hydro.json there" in capsys.readouterr().err


def test_hydro_entry_is_byte_reproducible():
    # summary.json must be identical between two runs of the pipeline: the hydro entry holds
    # only numbers of the solution (it held the solver's wall time once)
    import json

    from analysis.stages.sweep import hydro_entry
    first, second = (json.dumps(hydro_entry(100, 0.4, 0.85, 300.0), sort_keys=True)
                     for _ in range(2))
    assert first == second


def test_figure_6_of_one_scene_of_several(tmp_path):
    from analysis.present.figures import sweep_figures

    a = planted_sweep(tmp_path / "a", Ns=(100, 200), seeds=(1, 2))
    b = [write_run(tmp_path / "b" / f"N{N}", N, 1, {"B": 1e-5}, settings={"alpha": 0.7})
         for N in (50, 300)]
    for folder in a:
        write_timeseries(folder, json.loads((folder / "run.json").read_text())["N"], 1.3e-5,
                         -50.0)
    summary = sw.SizeSweep().compute(a + b).summary
    view = sweep_figures.scene_summary(summary, 0.4, 0.85)
    assert [r["N"] for r in view["runs"]] == [100, 200]
    assert view["sweep"]["N_fit"] == summary["sweeps"][1]["N_fit"] == [100, 200]
    with pytest.raises(ValueError, match="no scene phi = 0.4, alpha = 0.5"):
        sweep_figures.scene_summary(summary, 0.4, 0.5)
    path = sw.write_summary(summary, tmp_path / "summary.json")
    stem = tmp_path / "fig" / "fig6"
    with pytest.raises(SystemExit):       # several scenes: which one must be said
        sweep_figures.main(["--summary", str(path), "--runs", *map(str, a), "--out", str(stem)])
    sweep_figures.main(["--summary", str(path), "--scene", "0.4", "0.85", "--runs",
                        *map(str, a), "--out", str(stem)])
    assert (tmp_path / "fig" / "fig6.png").is_file() and (tmp_path / "fig" / "fig6.pdf").is_file()


def _add_viscosity(folder, D_perp):
    path = Path(folder) / "analysis.json"
    analysis = json.loads(path.read_text())
    for key in sw.VISCOSITY_QUANTITIES:
        analysis[key] = {"value": 0.9, "sem": 0.01, "window": [200, 600], "theory": None}
    analysis["D_perp_mode_from_stress"] = {"value": D_perp, "sem": 0.002, "window": [200, 600],
                                           "theory": None}
    path.write_text(json.dumps(analysis))


def test_measured_viscosity_per_N_and_the_theory_with_it(tmp_path):
    from analysis.models import theory
    folders = planted_sweep(tmp_path, Ns=(100, 200, 400), seeds=(1, 2))
    D_enskog = float(theory.D_perp_enskog(SETTINGS["phi"]))
    for folder in folders:
        N, seed = int(folder.parent.name[1:]), int(folder.name[4:])
        _add_viscosity(folder, D_enskog * (1.0 + 0.01 * seed))   # 1.01 and 1.02 of Enskog's
    summary = sw.SizeSweep().compute(folders).summary
    for size in summary["runs"]:
        D = size["D_perp_mode_from_stress"]
        assert_allclose(D["mean"], 1.015 * D_enskog, rtol=1e-12)
        assert_allclose(D["sem"], 0.005 * D_enskog, rtol=1e-9)   # std(1.01, 1.02)/sqrt(2)
        assert_allclose(size["B_measured_viscosity"],
                        theory.tail_amplitude_B(SETTINGS["phi"], SETTINGS["alpha"], D=D["mean"]),
                        rtol=1e-12)
        assert_allclose(size["shear_amplitude_over_v0_measured_viscosity"],
                        theory.shear_amplitude(size["N"], SETTINGS["phi"], SETTINGS["alpha"],
                                               D=D["mean"]), rtol=1e-12)
    # the same D at every N: B does not depend on N, so B·N³ goes as N³ exactly
    assert_allclose(summary["sweep"]["exponent_measured_viscosity"], 3.0, atol=1e-9)
    assert summary["sweep"]["N_fit_measured_viscosity"] == [100, 200, 400]


def test_runs_without_a_viscosity_group_carry_no_measured_viscosity(tmp_path):
    summary = sw.SizeSweep().compute(planted_sweep(tmp_path, Ns=(100, 200), seeds=(1, 2))).summary
    assert all("D_perp_mode_from_stress" not in s and "B_measured_viscosity" not in s
               for s in summary["runs"])
    assert "exponent_measured_viscosity" not in summary["sweep"]


def test_energy_decay_exponent_per_N_and_in_the_scenes_contract(tmp_path):
    folders = planted_sweep(tmp_path, Ns=(100, 200), seeds=(1, 2))
    for folder in folders:
        path = folder / "analysis.json"
        analysis = json.loads(path.read_text())
        seed = int(folder.name[4:])
        analysis["E_decay_exponent"] = {"value": 1.9 + 0.1 * seed, "sem": 0.02,
                                        "window": [1e3, 1e4], "theory": None}
        path.write_text(json.dumps(analysis))
    summary = sw.SizeSweep(classify=False).compute(folders).summary
    for size, scene in zip(summary["runs"], summary["scenes"]):
        assert_allclose(size["E_decay_exponent"]["mean"], 2.05, rtol=1e-12)
        assert_allclose(size["E_decay_exponent"]["sem"], 0.05, rtol=1e-9)  # std(2.0, 2.1)/sqrt(2)
        assert scene["E_decay_exponent"] == size["E_decay_exponent"]


# ---------------------------------------------------------------- regimes in time, coarsening
def _add_to_analysis(folder, **items):
    path = Path(folder) / "analysis.json"
    analysis = json.loads(path.read_text())
    analysis.update(items)
    path.write_text(json.dumps(analysis))


def _history(*rows):
    return [{"tau": tau, "regime": regime, "cluster_fraction": 0.1} for tau, regime in rows]


def test_regime_history_per_seed_and_whether_clusters_came_and_went(tmp_path):
    # seed 1: clusters at τ 100 and 300, shear at 1000 (dissolved); seed 2: clusters from 300
    # to the end; seed 3: no clusters; seed 4: an analysis.json without a history
    histories = {1: _history((10, "homogeneous"), (100, "clusters"), (300, "clusters"),
                             (1000, "shear")),
                 2: _history((10, "homogeneous"), (100, "shear"), (300, "clusters"),
                             (1000, "clusters")),
                 3: _history((10, "homogeneous"), (100, "shear"), (300, "shear"),
                             (1000, "shear"))}
    folders = []
    for seed in (1, 2, 3, 4):
        folders.append(write_run(tmp_path / f"s{seed}", 2000, seed, {}))
        if seed in histories:
            _add_to_analysis(folders[-1], regime_history=histories[seed])
    (entry,) = sw.SizeSweep(classify=False).compute(folders).summary["scenes"]
    assert entry["regime_history"] == [histories[1], histories[2], histories[3], None]
    assert entry["transient_clusters"] == {
        "appeared": True, "seeds_appeared": 2, "seeds_dissolved": 1,
        "first_tau": [100, 300, None, None], "dissolved": [True, False, None, None]}


def test_runs_without_histories_carry_no_history_keys(tmp_path):
    folders = [write_run(tmp_path / f"s{seed}", 400, seed, {}) for seed in (1, 2)]
    (entry,) = sw.SizeSweep(classify=False).compute(folders).summary["scenes"]
    assert "regime_history" not in entry and "transient_clusters" not in entry


def test_coarsening_exponents_per_scene_with_their_predictions(tmp_path):
    from analysis.measure import coarsening
    folders = []
    for seed, xi in ((1, 0.45), (2, 0.55)):
        folders.append(write_run(tmp_path / f"s{seed}", 2000, seed, {}))
        _add_to_analysis(folders[-1],
                         xi_growth_exponent={"value": xi, "sem": 0.01,
                                             "window": [200 + seed, 1000], "theory": 0.5},
                         T_decay_exponent={"value": None, "sem": None, "window": None})
    summary = sw.SizeSweep(classify=False).compute(folders).summary
    laws = summary["scenes"][0]["coarsening"]
    # seed mean and std(ddof=1)/√2 of 0.45, 0.55; the window the union of the seeds'
    assert_allclose(laws["xi_growth_exponent"]["mean"], 0.5, rtol=1e-12)
    assert_allclose(laws["xi_growth_exponent"]["sem"], 0.05, rtol=1e-9)
    assert laws["xi_growth_exponent"]["window"] == [201, 1000]
    assert laws["xi_growth_exponent"]["seeds"] == 2
    assert (laws["xi_growth_exponent"]["prediction"], laws["xi_growth_exponent"]["window_of"]) \
        == coarsening.PREDICTIONS["xi_growth_exponent"][1::-1]
    assert "van Noije" in laws["xi_growth_exponent"]["prediction_label"]
    # measured in no seed: null with no window; absent from analysis.json: not listed
    assert math.isnan(laws["T_decay_exponent"]["mean"]) and laws["T_decay_exponent"]["seeds"] == 0
    assert "ell_growth_exponent" not in laws
    # one (φ, α, N) in the summary: the same block at the top level
    assert summary["coarsening"] == laws


def test_coarsening_is_not_at_the_top_level_of_several_sizes(tmp_path):
    folders = [write_run(tmp_path / f"N{N}", N, 1, {}) for N in (400, 2000)]
    for folder in folders:
        _add_to_analysis(folder, xi_growth_exponent={"value": 0.5, "sem": 0.01,
                                                     "window": [200, 1000]})
    summary = sw.SizeSweep(classify=False).compute(folders).summary
    assert "coarsening" not in summary
    assert all("xi_growth_exponent" in e["coarsening"] for e in summary["scenes"])


def test_write_summary_is_atomic_and_writes_nan_as_null(tmp_path, monkeypatch):
    from physics import contracts
    path = sw.write_summary({"B": {"mean": math.nan, "sem": np.float64(0.5)}}, tmp_path / "s.json")
    assert json.loads(path.read_text()) == {"B": {"mean": None, "sem": 0.5}}

    def full_disk(fd):
        raise OSError("No space left on device")
    monkeypatch.setattr(contracts.os, "fsync", full_disk)
    with pytest.raises(OSError, match="No space"):
        sw.write_summary({"B": {"mean": 1.0}}, path)
    # a kill or a full disk mid-write leaves the summary that was there, and no tmp file
    assert json.loads(path.read_text()) == {"B": {"mean": None, "sem": 0.5}}
    assert [p.name for p in tmp_path.iterdir()] == ["s.json"]
