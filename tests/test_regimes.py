"""Tests of analysis/measure/regimes.py: the auto-N rule, the theory's regimes, the measured classifier
on synthetic states (a homogeneous gas, planted clusters, a planted shear flow)."""
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from analysis.fitting import shear_fits
from analysis.measure import regimes, structure
from analysis.models import theory
from conftest import homogeneous_gas, planted_clusters

PHI = 0.4


# ---------------------------------------------------------------- auto sizes
@pytest.mark.parametrize("alpha", [0.5, 0.7, 0.85, 0.95])
def test_auto_sizes_land_in_their_intervals(alpha):
    choice = regimes.auto_sizes(PHI, alpha, n_inside=3, n_above=2, n_below=2, N_max=6000)
    k_perp, k_heat = theory.k_perp_star(PHI, alpha), theory.k_heat_star(PHI, alpha)
    m = regimes.K_MARGIN
    assert len(choice.inside) == 3 and len(choice.above) == 2 and len(choice.below) == 2
    assert not choice.notes
    for N in choice.inside:
        assert k_heat * m <= theory.k0(N, PHI) <= k_perp / m
        assert regimes.theory_regime(N, PHI, alpha) == "shear"
    for N in choice.above:
        assert theory.k0(N, PHI) >= k_perp * m and N >= regimes.N_MIN_DEFAULT
        assert regimes.theory_regime(N, PHI, alpha) == "homogeneous"
    for N in choice.below:
        assert theory.k0(N, PHI) <= k_heat / m and N <= 6000
        assert regimes.theory_regime(N, PHI, alpha) == "clusters"
    assert all(isinstance(N, int) for N in choice.sizes)
    assert choice.sizes == sorted(set(choice.sizes))


def test_auto_sizes_reference_window():
    # the reference scene's window, roughly 100 < N < 550 (docs/physics.md §1), is the one used
    choice = regimes.auto_sizes(0.4, 0.85)
    assert abs(choice.window.N_shear / 100 - 1) < 0.1 and abs(choice.window.N_heat / 550 - 1) < 0.1
    assert all(100 < N < 550 for N in choice.inside)
    assert all(N < 100 for N in choice.above) and all(N > 550 for N in choice.below)


def test_auto_sizes_says_what_does_not_fit():
    # α = 0.95: N_heat ≈ 1622, so N_max = 1500 leaves no size below k*_H; N_min = 250 none above
    choice = regimes.auto_sizes(PHI, 0.95, n_below=2, N_min=250, N_max=1500)
    assert choice.below == () and choice.above == ()
    assert any("below k*_H: 0 of 2" in note for note in choice.notes)
    assert any("above k*⊥: 0 of 1" in note for note in choice.notes)
    assert choice.inside and all(N <= 1500 for N in choice.inside)


@pytest.mark.parametrize("kwargs, name", [({"n_inside": 0}, "n_inside"),
                                          ({"n_above": -1}, "n_above"),
                                          ({"n_below": 1.5}, "n_below"),
                                          ({"N_max": 10}, "N_max"),
                                          ({"k_margin": 0.9}, "k_margin"),
                                          ({"alpha": 1.2}, "alpha")])
def test_auto_sizes_bad_input(kwargs, name):
    args = {"phi": PHI, "alpha": 0.85, **kwargs}
    with pytest.raises(ValueError, match=name):
        regimes.auto_sizes(**args)


def test_theory_regime_at_the_thresholds():
    window = theory.size_window(PHI, 0.85)
    assert regimes.theory_regime(window.N_shear * 0.99, PHI, 0.85) == "homogeneous"
    assert regimes.theory_regime(window.N_shear * 1.01, PHI, 0.85) == "shear"
    assert regimes.theory_regime(window.N_heat * 0.99, PHI, 0.85) == "shear"
    assert regimes.theory_regime(window.N_heat * 1.01, PHI, 0.85) == "clusters"


# ---------------------------------------------------------------- the noise levels
def test_shear_noise_model_of_the_fit():
    # Homogeneous Maxwell gases, N = 400: A/v̄0 of the chosen state is the larger of two
    # Rayleigh variables of σ = N^−½: mean σ√(π/2)(2 − 2^−½) = 1.620σ; E[max²] = E[R1² + R2²]
    # − E[min²] = 4σ² − σ² (the min is Rayleigh of σ/√2), so sd = (3 − 1.620²)^½ σ = 0.612σ.
    # 300 samples: the mean within 3 standard errors; above-threshold count: expected 0.4
    # (p = 0.135%), ≥ 4 has probability 8e-4.
    N, n_samples = 400, 300
    sigma = 1.0 / math.sqrt(N)
    values = []
    for seed in range(n_samples):
        gas = homogeneous_gas(N=N, seed=1000 + seed)
        values.append(shear_fits.fit_shear_state(gas.positions, gas.velocities, gas.L)
                      .scaled_amplitude.value)
    values = np.array(values)
    expected = sigma * math.sqrt(math.pi / 2) * (2 - 2 ** -0.5)
    sd = math.sqrt(3.0 - (expected / sigma) ** 2) * sigma
    assert abs(values.mean() - expected) < 3 * sd / math.sqrt(n_samples)
    # the sample sd's relative error, (2(n − 1))^−½ for a near-Gaussian kurtosis (≈ 3 here)
    assert abs(values.std(ddof=1) / sd - 1) < 3 * math.sqrt(0.5 / (n_samples - 1))
    assert np.sum(values > regimes.shear_noise_threshold(N)) <= 3


def test_shear_noise_factor_is_the_stated_tail():
    c = regimes.SHEAR_NOISE_FACTOR
    assert_allclose(2 * math.exp(-c ** 2 / 2), 0.00135, rtol=1e-12)


# ---------------------------------------------------------------- classifier on synthetic states
def test_homogeneous_gas_is_homogeneous():
    gas = homogeneous_gas()
    result = regimes.classify_frame(gas.positions, gas.velocities, gas.L)
    assert result.regime == "homogeneous"
    assert result.shear_amplitude_over_v0 < result.shear_threshold
    assert result.cluster_fraction <= result.cluster_threshold


def test_planted_clusters_are_clusters():
    state = planted_clusters()
    result = regimes.classify_frame(state.positions, state.velocities, state.L)
    assert result.regime == "clusters"
    assert result.cluster_fraction > result.cluster_threshold


def test_planted_clusters_win_over_a_shear_flow():
    state = planted_clusters()
    v = state.velocities.copy()
    v[:, 0] += 2.0 * math.sqrt(2.0) * np.cos(2 * np.pi * state.positions[:, 1] / state.L)
    assert regimes.classify_frame(state.positions, v, state.L).regime == "clusters"


def test_planted_shear_is_shear(synthetic_run):
    # conftest's run: jittered lattice (uniform density), shear A/v̄0 = 2 at N = 400
    frame = synthetic_run.frames[-1]
    result = regimes.classify_frame(frame["positions"], frame["velocities"], synthetic_run.L)
    assert result.regime == "shear"
    assert result.cluster_fraction == 0.0


def test_classify_run_reads_the_last_dump(synthetic_run):
    assert regimes.classify_run(synthetic_run.path).regime == "shear"


def test_weak_shear_below_noise_is_homogeneous():
    # a planted flow of half the threshold amplitude is not called a shear state
    gas = homogeneous_gas(N=1296, seed=5)
    v = gas.velocities.copy()
    amplitude = 0.5 * regimes.shear_noise_threshold(1296) * math.sqrt(2.0)
    v[:, 0] += amplitude * np.cos(2 * np.pi * gas.positions[:, 1] / gas.L)
    assert regimes.classify_frame(gas.positions, v, gas.L).regime == "homogeneous"


def test_classify_bad_amplitude():
    clusters = structure.cluster_measure(homogeneous_gas().positions, homogeneous_gas().L)
    with pytest.raises(ValueError, match="shear_amplitude_over_v0"):
        regimes.classify(float("nan"), 400, clusters)


def test_command_prints_theory_beside_measured(synthetic_run, capsys):
    # N = 400 at φ 0.4, α 0.85 is inside the window; the planted flow reads as shear
    assert regimes.main([str(synthetic_run.path)]) == 0
    row = capsys.readouterr().out.splitlines()[1].split()
    assert row[1:5] == ["400", "0.85", "shear", "shear"]


def test_classify_frames_averages_the_amplitude(synthetic_run):
    from types import SimpleNamespace
    frames = [SimpleNamespace(positions=f["positions"], velocities=f["velocities"],
                              box_length=synthetic_run.L) for f in synthetic_run.frames]
    each = [regimes.classify_frames([f]).shear_amplitude_over_v0 for f in frames]
    assert regimes.classify_frames(frames).shear_amplitude_over_v0 == pytest.approx(np.mean(each))
    # both dumps (τ = 1, 2) are late for late_from = 0.5, only the last for 0.9
    assert regimes.classify_run(synthetic_run.path).shear_amplitude_over_v0 == \
        pytest.approx(np.mean(each))
    assert regimes.classify_run(synthetic_run.path, late_from=0.9).shear_amplitude_over_v0 == \
        pytest.approx(each[-1])
    with pytest.raises(ValueError, match="late_from"):
        regimes.classify_run(synthetic_run.path, late_from=1.5)


def test_late_frames_keep_the_second_half_in_tau():
    from types import SimpleNamespace
    frames = [SimpleNamespace(tau=tau) for tau in (1.0, 4.0, 5.0, 10.0)]
    assert [f.tau for f in regimes.late_frames(frames)] == [5.0, 10.0]   # τ >= 0.5 · 10
    assert [f.tau for f in regimes.late_frames(frames, late_from=0.0)] == [1.0, 4.0, 5.0, 10.0]
    with pytest.raises(ValueError, match="late_from"):
        regimes.late_frames(frames, late_from=-0.1)
    with pytest.raises(ValueError, match="at least one frame"):
        regimes.late_frames([])


def test_regime_measurement_round_trips_through_json(synthetic_run):
    import json
    measured = regimes.classify_run(synthetic_run.path)
    back = regimes.RegimeMeasurement.from_dict(json.loads(json.dumps(measured.as_dict())))
    assert back == measured                 # JSON keeps every float's repr: exact
    with pytest.raises(ValueError, match="cluster_threshold"):
        regimes.RegimeMeasurement.from_dict({"regime": "shear"})


def test_command_prints_the_scenes_table_of_a_summary(tmp_path, capsys):
    import json

    entry = {"phi": 0.4, "alpha": 0.85, "N": 400, "regime_measured": "shear",
             "regime_theory": "shear", "k0": 0.224, "kstar_perp": 0.452, "kstar_H": 0.190,
             "regime_seeds": ["shear", "shear"], "shear_amplitude_over_v0": 2.5,
             "shear_threshold": 0.191, "cluster_fraction": 0.0, "cluster_threshold": 0.06}
    summary = tmp_path / "summary.json"
    summary.write_text(json.dumps({"scenes": [entry, {**entry, "N": 2000,
                                                      "regime_theory": "clusters"}],
                                   "regime_agreement": {"agree": 1, "total": 2}}))
    assert regimes.main(["--summary", str(summary)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert len(out) == 4 and out[-1] == "# agreement 1/2"
    assert out[1].split()[:8] == ["0.40", "0.85", "400", "0.224", "0.452", "0.190", "shear",
                                  "shear"]
    assert " s,s " in out[2] and "clusters" in out[2]
    with pytest.raises(SystemExit):
        regimes.main([])          # neither runs nor a summary


# ---------------------------------------------------------------- regimes in time
def _frame(state, tau):
    from types import SimpleNamespace
    return SimpleNamespace(positions=state.positions, velocities=state.velocities,
                           box_length=state.L, tau=tau)


def _sheared(state, scaled_amplitude=2.0):
    """The state with a planted shear flow ê_x a v̄0 cos(k0 y) (v̄0 = √2 at T = 1)."""
    v = state.velocities.copy()
    v[:, 0] += scaled_amplitude * math.sqrt(2.0) * np.cos(2 * np.pi * state.positions[:, 1]
                                                          / state.L)
    return type(state)(state.positions, v, state.L, state.phi)


def test_regime_history_classifies_every_frame_alone():
    # homogeneous at τ 10, clusters at τ 100, a shear flow on a uniform gas at τ 1000
    gas = homogeneous_gas()
    frames = [_frame(gas, 10.0), _frame(planted_clusters(), 100.0), _frame(_sheared(gas), 1000.0)]
    history = regimes.regime_history(frames)
    assert [h["tau"] for h in history] == [10.0, 100.0, 1000.0]
    assert [h["regime"] for h in history] == ["homogeneous", "clusters", "shear"]
    # each row carries the classifier's numbers of its frame alone
    alone = regimes.classify_frames([frames[1]]).as_dict()
    assert {k: history[1][k] for k in alone} == alone
    assert regimes.cluster_episode(history) == {"appeared": True, "first_tau": 100.0,
                                                "dissolved": True}


def test_cluster_episode_without_clusters_and_with_clusters_to_the_end():
    rows = [{"tau": 1.0, "regime": "homogeneous"}, {"tau": 2.0, "regime": "shear"}]
    assert regimes.cluster_episode(rows) == {"appeared": False, "first_tau": None,
                                             "dissolved": None}
    rows += [{"tau": 3.0, "regime": "clusters"}, {"tau": 4.0, "regime": "clusters"}]
    assert regimes.cluster_episode(rows) == {"appeared": True, "first_tau": 3.0,
                                             "dissolved": False}
    with pytest.raises(ValueError, match="history"):
        regimes.cluster_episode([])


def plant_clusters_in_first_dump(run):
    """Rewrite the synthetic run's τ = 1 dump as dense clusters (N = 400: 4 of 5 × 5 cells of
    5.6σ hold 34 disks each, φ_cell 0.85); its τ = 2 dump stays the planted shear state."""
    from conftest import write_dump
    state = planted_clusters(N=run.N, cells=5, cluster_cells=((0, 0), (0, 1), (1, 0), (1, 1)),
                             per_cluster_cell=34)
    first = run.frames[0]
    write_dump(run.path / "dumps" / first["file"], first["step"], state.L, state.positions,
               state.velocities)
    return state


def test_regime_history_of_a_run_folder_sees_clusters_that_dissolved(synthetic_run):
    from analysis.io import reading
    plant_clusters_in_first_dump(synthetic_run)
    history = regimes.regime_history(reading.read_frames(synthetic_run.path))
    assert [(h["tau"], h["regime"]) for h in history] == [(1.0, "clusters"), (2.0, "shear")]
    assert regimes.cluster_episode(history)["dissolved"] is True


def test_scenes_table_gives_the_first_tau_of_clusters_per_seed(tmp_path, capsys):
    import json

    entry = {"phi": 0.4, "alpha": 0.85, "N": 2000, "regime_measured": "shear",
             "regime_theory": "clusters", "k0": 0.1, "kstar_perp": 0.452, "kstar_H": 0.190,
             "regime_seeds": ["shear", "shear", "shear"],
             "regime_history": [[{"tau": 100.0, "regime": "clusters"}],
                                [{"tau": 100.0, "regime": "shear"}], None],
             "transient_clusters": {"appeared": True, "first_tau": [100.0, None, None]}}
    summary = tmp_path / "summary.json"
    summary.write_text(json.dumps({"scenes": [entry, {**entry, "N": 400,
                                                      "transient_clusters": None}],
                                   "regime_agreement": {"agree": 0, "total": 2}}))
    assert regimes.main(["--summary", str(summary)]) == 0
    header, first, second = capsys.readouterr().out.splitlines()[:3]
    assert header.split()[9] == "clusters@tau"
    assert first.split()[9] == "100,-,?" and second.split()[9] == "-"
