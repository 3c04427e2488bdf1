"""analysis/stages/stiff_limit.py: the fit X0 + aκ (+ b/n_c) recovers planted limits and slopes within
their errors, the error models and verdict rules, the summary contract; the stage in the
pipeline (dry runs: the grid, the reuse of the sweep's runs, plan-time refusals; one tiny run
end to end, slow)."""
import json
import math
from pathlib import Path

import numpy as np
import pytest

from analysis.stages import stiff_limit as sl
from analysis.stages import sweep as sw
from conftest import PIPELINE_CONFIGS, job_counts, snakemake

ROOT = Path(__file__).resolve().parents[1]
KAPPAS = (0.04, 0.02, 0.01, 0.005)
PRODUCTION = sl.Point(0.01, 10)
X0, SLOPE, NOISE = 2.5, -3.0, 0.05      # planted limit, slope per unit κ, seed scatter


def planted(rng, seeds=4, shared=0.0, kappas=KAPPAS, nc_slope=0.0, points=None):
    """seeds x points of X = X0 + aκ + b/n_c + noise; `shared` a per-seed offset common to all
    κ (common random numbers surviving), NOISE independent per run."""
    points = points or [sl.Point(k, 10) for k in kappas]
    offset = shared * rng.standard_normal((seeds, 1))
    mean = np.array([X0 + SLOPE * p.kappa + nc_slope / p.steps_per_contact for p in points])
    return points, offset + mean + NOISE * rng.standard_normal((seeds, len(points)))


def test_planted_bias_recovered_within_its_errors():
    # One realisation: X0 and the slope within 3 of their standard errors (a 0.3% chance of a
    # false failure for a correct error; the pooled error has 12 degrees of freedom here).
    rng = np.random.default_rng(14)
    points, values = planted(rng)
    out = sl.fit_observable(points, [1, 2, 3, 4], values, PRODUCTION, 0.01)
    assert out["error_model"] == "independent" and out["model"] == "X0 + a*kappa"
    assert abs(out["limit"]["mean"] - X0) < 3 * out["limit"]["sem"]
    assert abs(out["slope_kappa"]["mean"] - SLOPE) < 3 * out["slope_kappa"]["sem"]
    # the production distance is the planted a·κ_p
    assert abs(out["distance"]["mean"] - SLOPE * 0.01) < 3 * out["distance"]["sem"]
    # given both ways: absolute (X_prod − X0) and relative to |X0| (a fraction, -0.012 here)
    relative = out["relative_distance"]
    assert relative["mean"] == pytest.approx(out["distance"]["mean"] / abs(out["limit"]["mean"]))
    assert relative["sem"] == pytest.approx(out["distance"]["sem"] / abs(out["limit"]["mean"]))
    assert abs(relative["mean"] - SLOPE * 0.01 / X0) < 3 * relative["sem"]
    table = sl.format_table({"N": 400, "kappas": KAPPAS, "steps_per_contact": [10] * 4,
                             "seeds": [1], "tolerance": 0.01, "observables": {"X": out}})
    assert f"{relative['mean']:+.4f} ± {relative['sem']:.4f}" in table      # the table's column


@pytest.mark.parametrize("shared", [0.0, 0.3])
def test_errors_have_their_stated_coverage(shared):
    # Over 400 planted realisations the true X0 lies within 2 standard errors in ~95% of them
    # (Student t: 93% for the pooled model's 12 dof, 88% for the paired model's 3): both error
    # models are honest, with or without a shared per-seed part (which the pooled model must
    # not see, and the paired one removes). Bounds: the binomial 3σ around those rates.
    rng = np.random.default_rng(5)
    inside, inside_d, models, sems = 0, 0, [], []
    for _ in range(400):
        points, values = planted(rng, shared=shared)
        out = sl.fit_observable(points, [1, 2, 3, 4], values, PRODUCTION, 0.01)
        inside += abs(out["limit"]["mean"] - X0) < 2 * out["limit"]["sem"]
        models.append(out["error_model"])
        inside_d += abs(out["distance"]["mean"] - SLOPE * 0.01) < 2 * out["distance"]["sem"]
        sems.append(out["distance"]["sem"])
    rate, rate_d = inside / 400, inside_d / 400
    paired = models.count("paired") / len(models)
    if shared:   # r = 0.97 planted; 4 seeds estimate it below 0.5 now and then
        assert paired > 0.9, paired
        assert 0.82 <= rate <= 0.99 and 0.82 <= rate_d <= 0.99, (rate, rate_d)
    else:        # r = 0 planted; above 0.5 by chance in P(r > 0.5 | 4 seeds, 6 pairs) of draws
        assert paired < 0.2, paired
        assert 0.89 <= rate <= 0.99 and 0.89 <= rate_d <= 0.99, (rate, rate_d)
    # The distance (and the slope) are differences of points, Σc_k = 0: the paired error
    # removes the shared offset from them (the limit keeps it: each seed's X0 is shifted by its
    # offset, a real part of the seed scatter). The pooled model would give ~0.44·√(0.3² +
    # 0.05²) = 0.13 here; paired and planted-independent both ~0.44·0.05 = 0.022.
    assert np.median(sems) < NOISE


def test_cross_kappa_correlation_measures_the_shared_part():
    rng = np.random.default_rng(2)
    _, independent = planted(rng, seeds=40)
    _, shared = planted(rng, seeds=40, shared=0.5)
    # r = shared²/(shared² + noise²) = 0.99 for the shared table, 0 ± 1/√39 for the other
    assert sl.cross_kappa_correlation(independent) == pytest.approx(0.0, abs=3 / math.sqrt(39))
    assert sl.cross_kappa_correlation(shared) > 0.9
    assert math.isnan(sl.cross_kappa_correlation(independent[:2]))   # < 3 seeds


def test_nc_term_fitted_where_the_nc_ladder_resolves_it():
    grid = [sl.Point(k, 10) for k in KAPPAS] + [sl.Point(0.01, 5), sl.Point(0.01, 20)]
    rng = np.random.default_rng(8)
    # a planted b = 2 (per 1/n_c): 0.4 between n_c = 5 and 10, far above the noise
    points, values = planted(rng, seeds=6, nc_slope=2.0, points=grid)
    out = sl.fit_observable(points, list(range(6)), values, PRODUCTION, 0.01)
    assert out["model"] == "X0 + a*kappa + b/n_c"
    assert abs(out["slope_inv_steps"]["mean"] - 2.0) < 3 * out["slope_inv_steps"]["sem"]
    assert abs(out["limit"]["mean"] - X0) < 3 * out["limit"]["sem"]
    # no n_c dependence planted: the term is dropped (not resolved at 2σ) in most draws
    points, values = planted(rng, seeds=6, points=grid)
    out = sl.fit_observable(points, list(range(6)), values, PRODUCTION, 0.01)
    assert out["model"] == "X0 + a*kappa"


@pytest.mark.parametrize("distance, error, tolerance, limit, expected", [
    (0.001, 0.002, 0.01, 1.0, "within"),         # 0.001 + 0.004 <= 0.01
    (0.006, 0.002, 0.01, 1.0, "within"),         # exactly at the edge: 0.006 + 0.004 = 0.01
    (-0.02, 0.004, 0.01, 1.0, "beyond"),         # 0.02 - 0.008 > 0.01
    (0.02, 0.006, 0.01, 1.0, "unresolved"),      # 0.02 - 0.012 <= 0.01 < 0.02 + 0.012
    (0.0, 0.01, 0.01, 1.0, "unresolved"),        # the band alone exceeds the tolerance
    (0.05, 0.01, 0.01, -10.0, "within"),         # relative to |X0|: 0.05 + 0.02 <= 0.1
    (float("nan"), 0.01, 0.01, 1.0, "unresolved"),
    (0.0, float("nan"), 0.01, 1.0, "unresolved"),
])
def test_verdict_rules(distance, error, tolerance, limit, expected):
    assert sl.verdict(distance, error, tolerance, limit) == expected


def test_production_must_be_a_grid_point_and_the_grid_two_kappas():
    points, values = planted(np.random.default_rng(1))
    with pytest.raises(ValueError, match="not a grid point"):
        sl.fit_observable(points, [1, 2, 3, 4], values, sl.Point(0.03, 10), 0.01)
    one = sl.fit_observable(points[2:3], [1, 2, 3, 4], values[:, 2:3], PRODUCTION, 0.01)
    assert one["verdict"] == "unresolved" and "2 values of κ" in one["note"]


# ---------------------------------------------------------------- the summary contract

def write_run(folder, seed, kappa, values, N=400, nc=10):
    """A run folder as analysis.stages.sweep reads it (run.json + analysis.json)."""
    folder.mkdir(parents=True)
    settings = {"N": N, "seed": seed, "phi": 0.4, "alpha": 0.85, "tau_end": 600,
                "kappa": kappa, "steps_per_contact": nc, "status": "complete"}
    (folder / "run.json").write_text(json.dumps(settings))
    analysis = {sw.ANALYSIS_KEYS.get(k, k): {"value": values.get(k, 1.0), "sem": 0.01}
                for k in sw.QUANTITIES}
    (folder / "analysis.json").write_text(json.dumps({**analysis, "skipped": {}}))
    return folder


def test_summary_contract_keys_present_and_finite(tmp_path):
    rng = np.random.default_rng(3)
    runs = []
    for kappa in KAPPAS:
        for seed in (1, 2, 3):
            values = {name: 1.0 + 0.5 * kappa + 0.01 * rng.standard_normal()
                      for name in sl.OBSERVABLES}
            runs.append(sw.load_run(write_run(tmp_path / f"k{kappa}_s{seed}", seed, kappa,
                                              values)))
    out = sl.stiff_limit_summary(runs, sl.Point(0.01, 10), 0.01)
    assert out["N"] == 400 and out["seeds"] == [1, 2, 3] and out["tolerance"] == 0.01
    assert out["kappas"] == list(KAPPAS) and out["steps_per_contact"] == [10] * 4
    assert set(out["observables"]) == set(sl.OBSERVABLES)
    for name, obs in out["observables"].items():
        for key in ("limit", "production", "distance", "relative_distance"):
            assert set(obs[key]) >= {"mean", "sem"}
            assert all(math.isfinite(obs[key][k]) for k in ("mean", "sem")), (name, key)
        assert obs["verdict"] in sl.VERDICTS
    assert out["target_held"] == sl.target_held(out["observables"])
    held = {True: "yes", False: "no", None: "unresolved"}[out["target_held"]]
    assert f"within the tolerance): {held}" in sl.format_table(out)
    # summary.json's null, as the table command reads it back (null -> NaN)
    unresolved = sl._nan_for_null(json.loads(json.dumps({**out, "target_held": None})))
    assert "within the tolerance): unresolved" in sl.format_table(unresolved)
    # ... as its own product, which the sweep's command line copies beside runs[] (with
    # decay_rate and its theory)
    from analysis.stages import stiff_limit_product
    sweep_runs = [str(r.path) for r in runs if r.settings["kappa"] == 0.01]
    product, summary = tmp_path / "stiff_limit" / "summary.json", tmp_path / "summary.json"
    stiff_limit_product.main(["--runs", *[str(r.path) for r in runs], "--production",
                              sweep_runs[0], "--tolerance", "0.02", "--out", str(product)])
    block = sl.read_block(product)
    assert block["tolerance"] == 0.02 and block["kappas"] == list(KAPPAS)
    sw.main(["--runs", *sweep_runs, "--out", str(summary), "--no-hydro", "--stiff-limit",
             str(product)])
    written = json.loads(summary.read_text())
    assert written["stiff_limit"] == block          # merged, not computed again
    assert set(written["runs"][0]["decay_rate"]) == {"mean", "sem"}


def test_the_sweep_refuses_a_file_without_the_block_before_any_compute(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text("{}")
    with pytest.raises(SystemExit):
        sw.main(["--runs", str(tmp_path / "none"), "--out", str(tmp_path / "s.json"),
                 "--stiff-limit", str(bad)])
    err = capsys.readouterr().err
    assert "--stiff-limit: " in err and "has no 'stiff_limit' object" in err
    assert not (tmp_path / "s.json").exists()


def test_summary_refuses_runs_of_two_sizes_and_duplicates(tmp_path):
    a = sw.load_run(write_run(tmp_path / "a", 1, 0.01, {}))
    b = sw.load_run(write_run(tmp_path / "b", 1, 0.02, {}, N=200))
    with pytest.raises(ValueError, match="share one N"):
        sl.stiff_limit_summary([a, b], PRODUCTION, 0.01)
    c = sw.load_run(write_run(tmp_path / "c", 1, 0.01, {}))
    with pytest.raises(ValueError, match="two runs of seed 1"):
        sl.stiff_limit_summary([a, c], PRODUCTION, 0.01)
    with pytest.raises(ValueError, match="tolerance must be > 0"):
        sl.stiff_limit_summary([a], PRODUCTION, 0.0)


def test_plan_costs_and_errors():
    # a 2-point ladder with n seeds: X0 = 2·X(κ_p)·... exact: c = (κ1, −κ2)/(κ1 − κ2)
    factor, dist, cost = sl.plan((0.04, 0.01), seeds=4, production_kappa=0.01,
                                 production_seeds=4)
    c = np.array([-0.01, 0.04]) / 0.03
    assert factor == pytest.approx(math.sqrt(np.sum(c**2) / 4))
    assert cost == pytest.approx(4 * 0.25)           # the production runs are the sweep's
    assert sl.plan((0.04, 0.01), 6, 0.01, 4)[2] == pytest.approx(6 * 0.25 + 2)


# ---------------------------------------------------------------- the stage in the pipeline


def test_default_job_plans_the_grid_and_reuses_the_sweeps_runs(snakemake_workdir):
    result = snakemake(snakemake_workdir, "-n", "-p")
    assert result.returncode == 0, result.stderr[-3000:]
    out = result.stdout + result.stderr
    counts = job_counts(out)
    import yaml
    config = yaml.safe_load((ROOT / "config.yaml").read_text())
    stiff = config["stiff_limit"]
    grid = len(set(stiff["kappas"]) | {config["presets"][config["preset"]]["kappa"]})
    shared = len(set(stiff["seeds"]) & set(config["seeds"]))   # production runs reused
    assert counts["simulate"] == len(config["N"]) * len(config["seeds"])
    assert counts["simulate_stiff_limit"] == grid * len(stiff["seeds"]) - shared
    assert counts["analyse_stiff_limit"] == counts["simulate_stiff_limit"]
    assert counts["stiff_limit_figure"] == 1
    # one driver command for both: the stage's runs are the simulate rule's with kappa replaced
    assert f"--kappa {stiff['kappas'][0]} --steps-per-contact 10" in out
    assert counts["stiff_limit_summary"] == 1
    assert f" --runs results/default/runs/N{stiff['N']}/seed1 " in out   # the product's runs
    assert "--stiff-limit results/default/stiff_limit/summary.json" in out   # the sweep merges
    # the stage's own analyses leave out the measured viscosity (no OBSERVABLE of the fit), the
    # sweep's keep it
    analyses = [line for line in out.splitlines() if "-m analysis.stages.analyse " in line]
    stage = [line for line in analyses if "/stiff_limit/" in line]
    assert len(stage) == counts["analyse_stiff_limit"] and len(analyses) == len(stage) + len(
        config["N"]) * len(config["seeds"])
    assert all("--viscosity-window-tau 0" in line for line in stage), stage
    assert not any("--viscosity-window-tau" in line for line in analyses if line not in stage)
    assert "viscosity" not in " ".join(sl.OBSERVABLES)


def test_a_grid_kappa_the_driver_refuses_is_refused_at_plan_time(snakemake_workdir):
    # at phi = 0.1 the sweep's kappa = 0.05 passes the driver's overlap rule, 0.1 does not
    bad = snakemake_workdir / "bad.yaml"
    bad.write_text("phi: 0.1\nstiff_limit:\n  enabled: true\n  N: 30\n  kappas: [0.1]\n")
    result = snakemake(snakemake_workdir, "-n", *PIPELINE_CONFIGS["test"], str(bad))
    out = result.stdout + result.stderr
    assert result.returncode != 0
    assert "config 'stiff_limit', the run with N = 30, kappa = 0.1" in out, out[-2000:]
    assert "would overlap" in out
    assert not (snakemake_workdir / "results").exists()     # refused before anything is written


TINY = ("stiff_limit:\n  enabled: true\n  N: 30\n  kappas: [0.1]\n  seeds: [1, 2, 3]\n"
        "  tolerance: 0.05\n")


@pytest.mark.slow
def test_tiny_stage_end_to_end(snakemake_workdir):
    overlay = snakemake_workdir / "tiny.yaml"
    overlay.write_text(TINY)
    result = snakemake(snakemake_workdir, "--profile", str(ROOT / "profiles" / "local"),
                       *PIPELINE_CONFIGS["test"], str(overlay), timeout=900)
    assert result.returncode == 0, result.stderr[-5000:]
    results = snakemake_workdir / "results" / "test"
    stiff = json.loads((results / "summary.json").read_text())["stiff_limit"]
    assert stiff["N"] == 30 and stiff["seeds"] == [1, 2, 3]
    assert sorted(zip(stiff["kappas"], stiff["steps_per_contact"])) == [(0.05, 10), (0.1, 10)]
    assert set(stiff["observables"]) == set(sl.OBSERVABLES)
    for name in ("collision_rate", "cooling_rate"):   # the early rates exist in any run
        obs = stiff["observables"][name]
        assert all(isinstance(obs[k]["mean"], float) for k in ("limit", "production",
                                                                 "distance"))
    assert all(o["verdict"] in sl.VERDICTS for o in stiff["observables"].values())
    # seeds 1, 2 at the production setting are the sweep's runs; seed 3 and kappa 0.1 are new
    made = sorted(p.parent.relative_to(results).as_posix()
                  for p in results.glob("stiff_limit/*/*/*/run.json"))
    assert made == ["stiff_limit/N30/kappa0.05_nc10/seed3", "stiff_limit/N30/kappa0.1_nc10/seed1",
                    "stiff_limit/N30/kappa0.1_nc10/seed2", "stiff_limit/N30/kappa0.1_nc10/seed3"]
    assert (results / "figures" / "stiff_limit.png").stat().st_size > 0
    assert (results / "figures" / "stiff_limit.pdf").stat().st_size > 0


# ---------------------------------------------------------------- the early rates (analyse.py)

def test_early_rates_in_analysis_json_recover_the_planted_ones(synthetic_run):
    # conftest plants dτ/dt = w0 √E and E = e^{−2gτ}: collision rate w0/ω_E, cooling rate g/γ0;
    # its timeseries reaches τ = 2, so the τ 1–6 window holds its 5 records in [1, 2]
    from analysis.models import theory
    from analysis.stages import analyse
    result = analyse.analyse_run(synthetic_run.path)
    expected = {"collision_rate": synthetic_run.omega0 / theory.collision_frequency(0.4),
                "cooling_rate": synthetic_run.decay_rate / theory.gamma0(0.85)}
    for name, value in expected.items():
        entry = result[name]
        # trapezoid error of ∫√E dt at spacing 0.25 in τ: ~h²g²/48 ≈ 1e-5 relative
        assert entry["value"] == pytest.approx(value, rel=1e-4), name
        assert entry["window"] == list(analyse.EARLY_RATES_WINDOW) and entry["theory"] == 1.0
    # the sweep reads them as it reads every other quantity (the stage's input)
    analyse.write_analysis(synthetic_run.path)
    run = sw.load_run(synthetic_run.path)
    for name, value in expected.items():
        assert run.values[name][0] == pytest.approx(value, rel=1e-4)


def test_a_run_too_short_for_the_early_window_skips_the_rates(synthetic_run):
    from analysis.io import reading
    from analysis.stages import analyse
    with pytest.raises(ValueError, match=r"holds 0 records"):
        analyse.early_rates(reading.read_timeseries(synthetic_run.path), 0.4, 0.85,
                            window=(3.0, 6.0))


def test_an_nc_ladder_adds_its_points_at_nc_kappa(snakemake_workdir):
    overlay = snakemake_workdir / "nc.yaml"
    overlay.write_text("stiff_limit:\n  enabled: true\n  N: 30\n  kappas: [0.1]\n"
                       "  steps_per_contact: [20]\n  nc_kappa: 0.1\n  seeds: [1, 2]\n")
    result = snakemake(snakemake_workdir, "-n", "-p", *PIPELINE_CONFIGS["test"], str(overlay))
    assert result.returncode == 0, result.stderr[-3000:]
    out = result.stdout + result.stderr
    # grid: production (0.05, 10) = the sweep's runs, (0.1, 10), (0.1, 20): 2 seeds each new
    assert job_counts(out)["simulate_stiff_limit"] == 4
    assert "--kappa 0.1 --steps-per-contact 20" in out
    assert "stiff_limit/N30/kappa0.1_nc20/seed2" in out


def test_target_held_is_on_the_rates_the_accuracy_target_bounds():
    from analysis.stages.stiff_limit import target_held
    v = lambda *names: {n: {"verdict": w} for n, w in names}  # noqa: E731
    assert target_held(v(("collision_rate", "within"), ("cooling_rate", "within"),
                         ("B", "beyond"))) is True          # B is not a rate the target bounds
    assert target_held(v(("collision_rate", "within"), ("cooling_rate", "beyond"))) is False
    assert target_held(v(("collision_rate", "unresolved"), ("cooling_rate", "beyond"))) is False
    assert target_held(v(("collision_rate", "unresolved"), ("cooling_rate", "within"))) is None
    assert target_held(v(("collision_rate", "within"))) is None
