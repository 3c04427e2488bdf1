"""Tests of analysis/stages/analyse.py on a synthetic run folder that follows the theory's laws:
conftest's ``write_theory_run`` (what it plants: conftest's ``TheoryRunPlan``).
Every check is "within 3 standard errors of the planted (= theory) value" unless stated.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from analysis.fitting import growth_fits
from analysis.models import theory
from analysis.stages import analyse
from conftest import THEORY_RUN, lammps_gas_settings, shear_wave_gas, write_theory_run

N, PHI, ALPHA = THEORY_RUN.N, THEORY_RUN.phi, THEORY_RUN.alpha
THETA, EPSILON, EARLY_TAU = THEORY_RUN.theta, THEORY_RUN.epsilon, THEORY_RUN.early_tau
PLANTED = THEORY_RUN.planted_file


@pytest.fixture(scope="module")
def analysed(tmp_path_factory):
    run = write_theory_run(tmp_path_factory.mktemp("theory_run"))
    return run, analyse.analyse_run(run, growth_tau_max=20.0)


def within(item, reference, n_sigma=3.0):
    return abs(item["value"] - reference) < n_sigma * item["sem"]


def test_every_group_measured(analysed):
    _, result = analysed
    # the synthetic run's run.json has no pair-style settings: no LAMMPS rebuild, said so
    assert set(result["skipped"]) == {"viscosity"}
    assert "run.json lacks contact_time" in result["skipped"]["viscosity"]
    for key in ("shear_amplitude_over_v0", "E_over_T", "shear_amplitude_over_v0_late",
                "E_over_T_late", "T_e_fit", "T_e_from_omega", "t_e", "B",
                "dT_dn_ratio", "T_bar", "E", "v0", "gamma0_haff", "omega0",
                "E_decay_exponent"):
        item = result[key]
        assert analyse.is_entry(item), key
        assert set(item) >= {"value", "sem", "window", "theory"}, key


def test_final_shear_state(analysed):
    run, result = analysed
    assert result["shear_flow_axis"]["value"] == "x"
    a = result["shear_amplitude_over_v0"]
    assert within(result["shear_phase"], THETA)
    # planted truth of the late dumps (the synthetic density/temperature modulation shifts the
    # particle-mean T̄ and flow energy slightly away from A0 and 1 + A0²/2: use the exact values)
    truth = json.loads((run / PLANTED).read_text())
    assert within(a, truth[-1]["A_over_v0"])
    assert within(result["E_over_T"], truth[-1]["E_over_T"])
    # the late-dump averages (9 dumps, 8 degrees of freedom: Student-t 99.7 %)
    n_sigma = stats.t.ppf(1 - 0.0015, df=8)
    assert within(result["shear_amplitude_over_v0_late"],
                  np.mean([d["A_over_v0"] for d in truth]), n_sigma)
    assert within(result["E_over_T_late"], np.mean([d["E_over_T"] for d in truth]), n_sigma)
    T_final = result["T_bar"]
    assert T_final["value"] > 0 and result["v0"]["value"] == pytest.approx(
        np.sqrt(2 * T_final["value"]))


def test_late_time_laws(analysed):
    # fits through 8 block means have 6 degrees of freedom: Student-t 99.7 % quantile
    _, result = analysed
    n_sigma = stats.t.ppf(1 - 0.0015, df=6)
    rate = theory.temperature_decay_rate(N, PHI, ALPHA)
    assert within(result["T_decay_rate"], rate, n_sigma)
    assert within(result["T_decay_rate_from_omega"], rate, n_sigma)
    # T_e from ω(t) and from T̄(τ) agree within their combined errors
    a, b = result["T_e_fit"], result["T_e_from_omega"]
    assert abs(a["value"] - b["value"]) < n_sigma * np.hypot(a["sem"], b["sem"])
    # the planted history has the theory's late rate and E/T̄, so B is the theory's B. The
    # block-mean sem omits the random clock: t is a sum of waits growing as e^{rτ/2}, whose span
    # has relative error 1/sqrt(N_eff), N_eff = (Σm)²/Σm² ≈ N/(r/2) collisions, and B ∝ 1/s²
    # doubles it. Tolerance: n_sigma × (sem ⊕ that clock error).
    B = result["B"]
    clock_error = 2.0 * B["value"] / np.sqrt(N / (0.5 * rate))
    assert abs(B["value"] - theory.tail_amplitude_B(PHI, ALPHA)) < n_sigma * np.hypot(
        B["sem"], clock_error)
    assert result["B"]["theory_paper"] == theory.B_PAPER


def test_half_period_profiles(analysed):
    _, result = analysed
    assert within(result["dn_amplitude"], EPSILON)
    assert within(result["dT_dn_ratio"], -theory.density_temperature_ratio(PHI, ALPHA))
    assert result["dT_dn_ratio"]["theory"] == pytest.approx(
        -theory.density_temperature_ratio(PHI, ALPHA))


def test_haff_and_collision_frequency(analysed):
    _, result = analysed
    assert within(result["gamma0_haff"], theory.gamma0(ALPHA))
    # ω0's sem is the scatter of 8 sub-window estimates (7 degrees of freedom): Student-t 99.7 %
    assert within(result["omega0"], theory.collision_frequency(PHI), stats.t.ppf(1 - 0.0015, 7))


def test_growth_rates(analysed):
    # the run's mode power table (the sweep fits the seed mean; here one synthetic run whose
    # planted modes are deterministic) gives the planted z⊥(k): 20 dumps, 18 degrees of freedom
    _, result = analysed
    table = result["mode_power"]
    assert len(table["tau"]) == len(EARLY_TAU) and len(table["k"]) == 3
    fit = growth_fits.fit_growth_rates(table["tau"], table["power"], table["k"])
    n_sigma = stats.t.ppf(1 - 0.0015, df=18)
    for kj, z, z_sem in zip(fit.k, fit.z, fit.z_sem):
        assert abs(z - theory.z_perp(kj, PHI, ALPHA)) < n_sigma * z_sem, (kj, z, z_sem)
    assert within(fit.gamma0.as_dict(), theory.gamma0(ALPHA), n_sigma)
    assert within(fit.D_perp.as_dict(), theory.D_perp_enskog(PHI), n_sigma)


def test_cli_writes_json(analysed):
    run, _ = analysed
    analyse.main([str(run), "--growth-tau-max", "20"])
    result = json.loads((run / "analysis.json").read_text())
    assert result["meta"]["N"] == N
    assert analyse.is_entry(result["B"])


def test_viscosity_group_entries_from_a_lammps_gas():
    # the measured-viscosity group on two "late dumps" of a real (elastic, shear-wave) LAMMPS
    # gas: every key in the analysis.json format, the decay-rate D⊥ as its reference
    pytest.importorskip("lammps")
    from analysis.io.reading import Frame

    settings = lammps_gas_settings(400, 0.4, 1.0)
    frames = [Frame(*shear_wave_gas(seed, settings), ids=np.arange(1, 401),
                    box_length=settings["L"], step=0, tau=tau, lam=1.0)
              for seed, tau in ((21, 200.0), (22, 300.0))]
    decay = {"value": 0.0170, "sem": 0.0005, "window": [200.0, 300.0]}
    out = analyse._viscosity(None, settings, frames, 400, 0.4, 1.0, 200.0, 2.0, decay)
    for key in ("viscosity_ratio_garzo_dufty", "viscosity_ratio_elastic_enskog",
                "viscosity_ratio_non_newtonian", "viscosity_ratio_non_newtonian_kinetic",
                "D_perp_measured_viscosity", "D_perp_mode_from_stress", "mode_inertia",
                "D_perp_from_decay_rate", "reduced_shear_rate", "viscosity_kinetic_fraction"):
        assert analyse.is_entry(out[key]) and out[key]["window"] == [200.0, 300.0], key
    D = out["D_perp_from_decay_rate"]["value"]
    assert D == pytest.approx(0.0170 / (2 * (2 * np.pi / settings["L"]) ** 2))
    assert out["D_perp_mode_from_stress"]["theory"] == pytest.approx(D)
    # a positive viscosity (its value is tested in tests/test_viscosity.py, slow); a uniform
    # gas's mode has inertia 1 within the strips' count noise (~25 disks a strip)
    assert 0.0 < out["D_perp_measured_viscosity"]["value"] < 1.0
    assert out["mode_inertia"]["value"] == pytest.approx(1.0, abs=0.1)
    strips = out["eta_eff_strips"]
    assert len(strips["psi"]) == analyse.PROFILE_BINS and "eta_over_garzo_dufty" in strips
    with pytest.raises(ValueError, match="viscosity window 0"):
        analyse._viscosity(None, settings, frames, 400, 0.4, 1.0, 200.0, 0.0, decay)


def test_viscosity_is_skipped_above_its_N_with_the_reason(monkeypatch):
    from analysis.stages import viscosity

    def rebuilt(*args, **kwargs):
        raise AssertionError("the LAMMPS rebuild ran above N_MAX")

    monkeypatch.setattr(viscosity.ShearViscosity, "compute", rebuilt)
    N = viscosity.N_MAX + 1
    with pytest.raises(ValueError, match=rf"N = {N} > {viscosity.N_MAX} \(analysis/stages/viscosity"
                                         rf".py N_MAX\).*s a dump here"):
        analyse._viscosity(None, {}, [], N, 0.4, 0.85, 200.0, 2.0)


def test_negative_viscosity_window_is_refused(synthetic_run, capsys):
    with pytest.raises(ValueError, match="viscosity_window_tau"):
        analyse.analyse_run(synthetic_run.path, viscosity_window_tau=-1.0)
    with pytest.raises(SystemExit):
        analyse.main([str(synthetic_run.path), "--viscosity-window-tau", "-2"])
    assert "--viscosity-window-tau must be >= 0" in capsys.readouterr().err


def test_short_run_skips_late_groups(synthetic_run):
    # the shared fixture stops at τ = 2: no late window, no early growth window
    result = analyse.analyse_run(synthetic_run.path)
    assert "tail" in result["skipped"] and "temperature_decay" in result["skipped"]
    assert analyse.is_entry(result["shear_amplitude_over_v0"])
    a = result["shear_amplitude_over_v0"]
    assert within(a, synthetic_run.scaled_amplitude)


def test_late_E_over_T_is_measured_stationary(analysed):
    # the synthetic late state has a constant E/T̄ (up to each dump's sampling): the fitted
    # change over τ 200–600 is 1 within its error (9 dumps, 7 degrees of freedom)
    _, result = analysed
    assert within(result["E_over_T_change"], 1.0, stats.t.ppf(1 - 0.0015, df=7))
    assert result["E_over_T_change"]["sem"] < 0.5     # resolved: the sweep's cut is 2x


# --- partial data is refused unless asked (issue 10, case 8) ---------------------------------

def _set_status(run_dir, status):
    path = Path(run_dir) / "run.json"
    path.write_text(json.dumps({**json.loads(path.read_text()), "status": status}))


def test_a_run_still_running_is_refused_then_marked_partial_when_allowed(synthetic_run):
    # it gave rc 0 and an unmarked analysis.json
    _set_status(synthetic_run.path, "running")
    with pytest.raises(analyse.PartialRun, match="status is 'running'") as refused:
        analyse.analyse_run(synthetic_run.path)
    assert "--allow-partial" in str(refused.value)
    result = analyse.analyse_run(synthetic_run.path, allow_partial=True)
    assert result["meta"]["partial"] is True
    assert len(result["meta"]["partial_reasons"]) == 1
    assert "status is 'running'" in result["meta"]["partial_reasons"][0]
    assert analyse.is_entry(result["shear_amplitude_over_v0"])


def test_a_complete_run_is_not_marked_partial(synthetic_run):
    result = analyse.analyse_run(synthetic_run.path)
    assert result["meta"]["partial"] is False and "partial_reasons" not in result["meta"]


def test_cli_refuses_partial_data_naming_the_file(synthetic_run, capsys):
    from analysis.__main__ import main
    series = synthetic_run.path / "timeseries.csv"
    series.write_text(series.read_text().splitlines()[0] + "\n")      # header only
    assert main(["analyse", str(synthetic_run.path)]) == 2
    err = capsys.readouterr().err
    assert f"{series}: a header and no rows" in err and "Traceback" not in err
    assert not (synthetic_run.path / "analysis.json").exists()
    assert main(["analyse", str(synthetic_run.path), "--allow-partial"]) == 0
    assert "is partial" in capsys.readouterr().err
    result = json.loads((synthetic_run.path / "analysis.json").read_text())
    assert result["meta"]["partial"] is True
    assert {"tail", "haff", "temperature_from_omega"} <= set(result["skipped"])


def test_cli_names_a_truncated_dump(synthetic_run, capsys):
    # it failed with a bare IndexError naming no file
    from analysis.__main__ import main
    dump = synthetic_run.path / "dumps" / synthetic_run.frames[1]["file"]
    dump.write_bytes(dump.read_bytes()[:5000])
    assert main(["analyse", str(synthetic_run.path)]) == 2
    err = capsys.readouterr().err
    assert f"{dump}: incomplete dump" in err, err
    # allowed: the intact dump is analysed, the cut one left out and named in meta
    assert main(["analyse", str(synthetic_run.path), "--allow-partial"]) == 0
    result = json.loads((synthetic_run.path / "analysis.json").read_text())
    assert result["meta"]["tau_final"] == 1.0
    assert any("incomplete dump" in r for r in result["meta"]["partial_reasons"])


def test_cli_names_a_corrupt_run_json(synthetic_run, capsys):
    from analysis.__main__ import main
    path = synthetic_run.path / "run.json"
    path.write_text(path.read_text()[:30])
    assert main(["analyse", str(synthetic_run.path), "--allow-partial"]) == 2
    err = capsys.readouterr().err
    assert f"{path} is not valid JSON" in err and "JSONDecodeError" not in err


@pytest.mark.parametrize("command", [["analyse"], ["report"], ["figures", "--out", "FIGS"]])
def test_cli_names_a_folder_that_is_no_run(tmp_path, capsys, command):
    # a mistyped run folder ended in a FileNotFoundError traceback
    from analysis.__main__ import main
    missing = tmp_path / "no_such_run"
    argv = [command[0], str(missing), *[str(tmp_path / a) if a == "FIGS" else a
                                         for a in command[1:]]]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert f"no run.json in run folder {missing}" in err and "Traceback" not in err


def test_help_names_the_command_as_the_readme_spells_it(capsys):
    from analysis.__main__ import main
    with pytest.raises(SystemExit):
        main(["analyse", "--help"])
    assert capsys.readouterr().out.startswith("usage: python -m analysis analyse ")


@pytest.mark.parametrize("beta", [2.0, 1.0, 2.0 / 3.0])
def test_energy_decay_exponent_of_a_planted_power_law(beta):
    # E = (1 + t/t0)^-beta: over the last decade of t (t >> t0) the slope of ln E on ln t is
    # -beta up to the (t0/t) curvature, below 2e-3 relative here (t0 = 1, t from 1e4 to 1e5)
    t = np.logspace(-2, 5, 400)
    timeseries = {"t": t, "E": (1.0 + t) ** -beta, "tau": np.linspace(0, 100, 400)}
    item = analyse._energy_decay(timeseries)["E_decay_exponent"]
    assert abs(item["value"] - beta) < 2e-3 * beta
    assert item["window"][0] == pytest.approx(t[t >= 1e4][0], rel=1e-12)
    assert item["window"][1] == pytest.approx(1e5)


def test_energy_decay_exponent_error_covers_the_noise():
    # multiplicative noise of 5 % on E at each of 60 records of the last decade: the block
    # error must be of the order of the scatter of the slope, not zero
    rng = np.random.default_rng(3)
    t = np.logspace(0, 5, 300)
    E = t ** -1.0 * np.exp(0.05 * rng.standard_normal(t.size))
    item = analyse._energy_decay({"t": t, "E": E, "tau": t})["E_decay_exponent"]
    assert abs(item["value"] - 1.0) < 4 * item["sem"] and 0 < item["sem"] < 0.1


# ---------------------------------------------------------------- regimes in time, coarsening
def test_regime_history_of_every_dump(tmp_path):
    # conftest's synthetic run (two dumps of a planted shear state) with its τ = 1 dump
    # replaced by dense clusters: the run's history reads clusters, then shear
    from conftest import planted_clusters, write_dump, write_synthetic_run
    run = write_synthetic_run(tmp_path / "run")
    state = planted_clusters(N=run.N, cells=5, cluster_cells=((0, 0), (0, 1), (1, 0), (1, 1)),
                             per_cluster_cell=34)
    write_dump(run.path / "dumps" / run.frames[0]["file"], run.frames[0]["step"], state.L,
               state.positions, state.velocities)
    result = analyse.analyse_run(run.path, viscosity_window_tau=0)
    history = result["regime_history"]
    assert [(h["tau"], h["regime"]) for h in history] == [(1.0, "clusters"), (2.0, "shear")]
    assert history[0]["cluster_fraction"] > history[0]["cluster_threshold"]
    assert history[1]["shear_amplitude_over_v0"] > history[1]["shear_threshold"]
    assert len(result["coarsening_history"]["xi"]) == 2
    json.dumps(result)            # plain JSON types throughout


def test_late_regime_is_the_classifier_of_the_late_dumps(tmp_path):
    # what the sweep reads instead of the dumps: regimes.classify_run of the same folder
    from analysis.measure import regimes
    from conftest import write_synthetic_run
    run = write_synthetic_run(tmp_path / "run")
    stored = analyse.analyse_run(run.path, viscosity_window_tau=0)["late_regime"]
    assert regimes.RegimeMeasurement.from_dict(stored) == regimes.classify_run(run.path)
    assert stored["window"] == [1.0, 2.0] and stored["late_from"] == regimes.LATE_FROM
    json.dumps(stored)


def test_coarsening_exponents_of_planted_laws():
    # ξ ∝ τ^½, ℓ ∝ τ^0.3, T̄ ∝ t^−3/2 at 12 dumps, E ∝ τ^−1 in the timeseries: each exponent
    # exact (no noise: 1e-9), its window the late records, its prediction beside it
    from analysis.measure import coarsening
    tau = np.geomspace(10, 2000, 12)
    t = tau ** 1.5
    history = {"tau": tau.tolist(), "t": t.tolist(), "xi": (3 * tau ** 0.5).tolist(),
               "ell": (9 * tau ** 0.3).tolist(), "T_bar": (t ** -1.5).tolist()}
    series_tau = np.geomspace(1, 2000, 200)
    timeseries = {"tau": series_tau, "E": 1 / series_tau, "t": series_tau ** 1.5}
    out = analyse._coarsening(history, timeseries, tau_fit_min=200.0)
    expected = {"xi_growth_exponent": 0.5, "ell_growth_exponent": 0.3,
                "E_decay_exponent_tau": 1.0, "T_decay_exponent": 1.5}
    for key, value in expected.items():
        assert out[key]["value"] == pytest.approx(value, abs=1e-9), key
        assert out[key]["prediction"] == coarsening.PREDICTIONS[key][1]
        assert out[key]["theory"] is None     # a law of large boxes: no reading in the report
        assert out[key]["window_of"] == coarsening.PREDICTIONS[key][0]
    assert out["xi_growth_exponent"]["window"][0] >= 200
    assert out["T_decay_exponent"]["window"][0] == pytest.approx(t[tau >= 200][0])


def test_coarsening_exponent_without_a_late_window_says_why():
    history = {"tau": [1.0, 2.0], "t": [1.0, 2.0], "xi": [1.0, 2.0], "ell": [1.0, 1.0],
               "T_bar": [1.0, 0.5]}
    out = analyse._coarsening(history, {"tau": np.array([1.0, 2.0]), "E": np.array([1.0, 0.5]),
                                        "t": np.array([1.0, 2.0])}, tau_fit_min=200.0)
    assert out["xi_growth_exponent"]["value"] is None
    assert "not measured" in out["xi_growth_exponent"]["label"]
    assert "no dump with τ >= 200" in out["T_decay_exponent"]["label"]
    with pytest.raises(ValueError, match="coarsening_history"):
        analyse._coarsening(None, {}, 200.0)


def test_theory_run_carries_the_histories(analysed):
    _, result = analysed
    n_dumps = len(result["regime_history"])
    assert n_dumps == len(THEORY_RUN.early_tau) + len(THEORY_RUN.late_tau)
    assert len(result["coarsening_history"]["ell"]) == n_dumps
    # the late shear state of the planted run is the k0 mode alone: ξ = 2π/k0 = L, read low
    # by the flow's leak through the density noise into every shell (coarsening.py: with
    # A/v̄0 = 2.5 at N = 400 the first moment moves to 0.9-0.95 L; measured 0.91-0.96 L)
    L = theory.box_length(N, PHI)
    late = [x for x, tau in zip(result["coarsening_history"]["xi"],
                                result["coarsening_history"]["tau"]) if tau >= 200]
    assert all(0.85 * L < x < L for x in late)
    assert result["regime_history"][-1]["regime"] == "shear"
