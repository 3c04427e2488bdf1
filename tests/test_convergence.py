"""The stiffness-convergence check: measurements on planted time series, the extrapolation, and
one tiny end-to-end grid."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from physics.gas import collision_frequency, gamma0
from analysis.stages.analyse import collision_rate_ratio, cooling_rate_ratio
from analysis.stages.convergence import ConvergenceCheck, extrapolate
from analysis.io.reading import read_timeseries
from driver.settings import RunSettings


def haff_series(alpha, phi, rate_factor=1.0, cool_factor=1.0, n=400):
    """Homogeneous cooling: E(τ) = exp(-2 γ0 c τ), dτ/dt = f ω_E sqrt(E), sampled in τ."""
    tau = np.linspace(0.0, 20.0, n)
    g = 2 * gamma0(alpha) * cool_factor
    E = np.exp(-g * tau)
    # dt = dτ / (f ω_E sqrt(E)) integrates to t(τ) = (exp(g τ/2) - 1) / (f ω_E g / 2)
    w = collision_frequency(phi, 1.0) * rate_factor
    t = (np.exp(0.5 * g * tau) - 1.0) / (w * 0.5 * g)
    return dict(tau=tau, t=t, E=E)


@pytest.mark.parametrize("rate, cool", [(1.0, 1.0), (0.93, 1.05)])
def test_measurements_recover_planted_rates(rate, cool):
    ts = haff_series(0.85, 0.4, rate, cool)
    # trapezoid error of ∫ sqrt(E) dt on 400 points is O(h^2) ~ 1e-6 relative
    assert_allclose(collision_rate_ratio(ts, 0.4, (1.0, 20.0)), rate, rtol=1e-5)
    assert_allclose(cooling_rate_ratio(ts, 0.85, (1.0, 20.0)), cool, rtol=1e-10)


def test_window_too_short_is_refused():
    ts = haff_series(0.85, 0.4)
    with pytest.raises(ValueError, match="window"):
        cooling_rate_ratio(ts, 0.85, (30.0, 40.0))


def test_extrapolation_recovers_planted_limit():
    rng = np.random.default_rng(3)
    rows = []
    for kappa in (0.04, 0.02, 0.01):
        for nc in (10, 20, 50):
            sem = 0.002
            rows.append(dict(kappa=kappa, steps_per_contact=nc,
                             x=1.0 + 0.8 * kappa + 0.05 / nc + rng.normal(0, sem), x_sem=sem))
    fit = extrapolate(rows, "x")
    # 9 points with noise 0.002: the intercept's error is a few times that; 3 sigma
    assert abs(fit["value"] - 1.0) < 3 * fit["sem"]
    assert fit["sem"] < 0.01
    assert abs(fit["slope_kappa"] - 0.8) < 3 * 0.2 + 0.3


def test_check_needs_two_kappas():
    with pytest.raises(ValueError, match="at least two"):
        ConvergenceCheck(RunSettings(N=50, tau_end=2.0), kappas=(0.02,))


def test_bad_setting_refused_before_compute(tmp_path):
    with pytest.raises(ValueError, match="steps_per_contact"):
        ConvergenceCheck(RunSettings(N=50, tau_end=2.0), steps_per_contact=(2,), out=tmp_path)


def test_tiny_grid_end_to_end(tmp_path):
    base = RunSettings(N=60, phi=0.3, alpha=0.85, tau_end=4.0, dump_tau=())
    check = ConvergenceCheck(base, kappas=(0.08, 0.04), steps_per_contact=(10, 20), seeds=(1, 2),
                             window=(0.5, 4.0), tolerance=0.05, out=tmp_path).compute(progress=None)
    check.write()
    assert (tmp_path / "convergence.json").exists()
    assert len(check.table) == 4
    for row in check.table:
        # the discrete restitution at 10-20 steps per contact is within 0.5% of alpha (kernel)
        assert abs(row["restitution"] - 1.0) < 5e-3
        # 60 disks to τ = 4 at two seeds: a sloppy gas, but the rates are O(1) and positive
        assert 0.5 < row["collision_rate"] < 1.5
        assert 0.5 < row["cooling_rate"] < 1.5
        assert row["collision_rate_flag"] in ("within", "beyond", "unresolved")


@pytest.mark.parametrize("d, err, expected", [(0.002, 0.001, "within"), (0.05, 0.01, "beyond"),
                                              (0.012, 0.005, "unresolved"), (-0.05, 0.01, "beyond")])
def test_classify_against_tolerance(d, err, expected):
    from analysis.stages.convergence import classify
    assert classify(d, err, 0.01) == expected


@pytest.mark.parametrize("window, tau_end, message", [
    ((1.0, 2.0), 0.5, "tau_max <= tau_end"),      # beyond the runs' end
    ((2.0, 1.0), 6.0, "tau_min < tau_max"),
    # records 0.25 apart, each within half a spacing of its plan: of 2.0, 2.25, 2.5 only 2.25
    # is surely inside (2.0, 2.5) (four N = 400 runs gave 2, 1, 3, 2 rows there)
    ((2.0, 2.5), 3.0, "holds 1 records"),
])
def test_window_the_runs_cannot_fill_is_refused_before_any_run(tmp_path, window, tau_end, message):
    with pytest.raises(ValueError, match=message):
        ConvergenceCheck(RunSettings(N=30, tau_end=tau_end), window=window, out=tmp_path / "c")
    assert not (tmp_path / "c").exists()


def test_restitution_of_a_run_from_an_older_driver(tmp_path):
    # run.json without discrete_restitution (older driver): the same discrete collision at
    # t_c = 1 gives the value the run's pair style published, to the 9 digits it is reported to
    import json

    from analysis.stages.convergence import discrete_restitution_of_run
    from driver.run import CoolingRun
    settings = RunSettings(N=30, phi=0.3, tau_end=0.2, dump_tau=(), calibrate=True,
                           steps_per_contact=7, kappa=0.03)
    CoolingRun(settings, tmp_path, progress_seconds=1e9).compute()
    record = json.loads((tmp_path / "run.json").read_text())
    published = discrete_restitution_of_run(tmp_path)
    assert published == record["discrete_restitution"]
    del record["discrete_restitution"]
    (tmp_path / "run.json").write_text(json.dumps(record))
    assert discrete_restitution_of_run(tmp_path) == published


def test_convergence_json_writes_nan_as_null(tmp_path, monkeypatch):
    # one seed has no scatter: its sem is NaN, which strict JSON cannot hold (it was written
    # as the bare word NaN); the project's encoder writes null (physics/contracts.py)
    import json

    monkeypatch.setattr(ConvergenceCheck, "format_table", lambda self: "")
    check = ConvergenceCheck(RunSettings(N=50, tau_end=2.0), window=(0.5, 2.0), out=tmp_path)
    check.table = [{"kappa": 0.02, "collision_rate": 1.0, "collision_rate_sem": math.nan}]
    check.limits = {"collision_rate": {"value": 1.0, "sem": math.inf}}
    check.write()
    text = (tmp_path / "convergence.json").read_text()
    data = json.loads(text, parse_constant=lambda word: pytest.fail(f"{word} in the JSON"))
    assert data["table"][0]["collision_rate_sem"] is None
    assert data["limits"]["collision_rate"]["sem"] is None
