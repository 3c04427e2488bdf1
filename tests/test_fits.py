"""Tests of analysis/fitting/fits.py (block-mean line, exponential law, t^-2 tail) on synthetic data
with planted answers.

Tolerances: single fits must land within 3 standard errors of the planted value (a 0.3%
two-sided miss rate per check for Gaussian estimates). Calibration checks compare, over 200
seeded repetitions, the scatter (standard deviation) of an estimate with the root-mean-square of
its reported sem; with 200 repetitions the scatter itself is known to ~5%, so the allowed
mismatch is 20%.
"""

import numpy as np
import numpy.testing as npt
import pytest

from analysis.fitting import fits
from conftest import N_REPETITIONS, assert_calibrated, assert_within_sigmas


def ar1_noise(rng, n, rho, sigma):
    """Stationary AR(1) noise of standard deviation sigma and lag-1 correlation rho."""
    white = rng.normal(size=n)
    noise = np.empty(n)
    noise[0] = white[0]
    for i in range(1, n):
        noise[i] = rho * noise[i - 1] + np.sqrt(1 - rho**2) * white[i]
    return sigma * noise


# ------------------------------------------------------------------ temperature decay

TAU = np.linspace(150.0, 600.0, 200)
T_E, RATE = 0.8, 0.034


def decay_sample(rng, rho=0.5, sigma=0.05):
    return T_E * np.exp(-RATE * TAU + ar1_noise(rng, TAU.size, rho, sigma))


def test_temperature_decay_recovers_planted_law():
    rng = np.random.default_rng(5)
    fit = fits.fit_temperature_decay(TAU, decay_sample(rng), tau_min=200.0)
    assert_within_sigmas(fit.T_e, T_E)
    assert_within_sigmas(fit.rate, RATE)
    assert fit.window[0] >= 200.0 and fit.window[1] <= 600.0
    assert fit.n_blocks == fits.DEFAULT_N_BLOCKS
    npt.assert_allclose(fit.evaluate(0.0), fit.T_e.value)


@pytest.mark.parametrize("rho", [0.0, 0.5])
def test_temperature_decay_errors_are_calibrated(rho):
    # white noise and AR(1) noise with correlation length ~1.4 records ≪ 21-record blocks
    rng = np.random.default_rng(77)
    results = [fits.fit_temperature_decay(TAU, decay_sample(rng, rho), tau_min=200.0)
               for _ in range(N_REPETITIONS)]
    assert_calibrated([r.rate.value for r in results], [r.rate.sem for r in results], "rate")
    assert_calibrated([np.log(r.T_e.value) for r in results],
                      [r.T_e.sem / r.T_e.value for r in results], "ln T_e")


def test_decay_bad_input():
    rng = np.random.default_rng(1)
    T = decay_sample(rng)
    with pytest.raises(ValueError, match="outside the data range"):
        fits.fit_temperature_decay(TAU, T, tau_min=700.0)
    with pytest.raises(ValueError, match="at least 3"):
        fits.fit_temperature_decay(TAU, T, tau_min=599.0)
    with pytest.raises(ValueError, match="n_blocks"):
        fits.fit_temperature_decay(TAU, T, tau_min=200.0, n_blocks=2)
    with pytest.raises(ValueError, match="positive"):
        fits.fit_temperature_decay(TAU, -T, tau_min=200.0)


# ------------------------------------------------------------------ the t^-2 tail

N_TAIL, B_TAIL, T_E_TAIL = 400, 1.3e-5, -2.0e3
T_TAIL = np.geomspace(1e4, 1e6, 150)


def tail_sample(rng, sigma=0.05):
    clean = B_TAIL * N_TAIL**3 / (T_TAIL - T_E_TAIL) ** 2
    return clean * np.exp(rng.normal(scale=sigma, size=T_TAIL.size))


def test_tail_recovers_planted_B_and_t_e():
    rng = np.random.default_rng(21)
    fit = fits.fit_tail(T_TAIL, tail_sample(rng), N_TAIL, t_min=2e4)
    assert_within_sigmas(fit.B, B_TAIL)
    assert_within_sigmas(fit.t_e, T_E_TAIL)
    npt.assert_allclose(fit.evaluate(5e5), B_TAIL * N_TAIL**3 / (5e5 - T_E_TAIL) ** 2, rtol=0.05)


def test_tail_over_ten_decades_of_time_keeps_t_e():
    # a late window of a small box: records even in τ, so t spans 1e4–1e14 and E^(-1/2) 1e13;
    # the fit must still find t_e (the first pass used to put it at -1e9: a flat model that
    # missed the window's first points by 1e9)
    rng = np.random.default_rng(23)
    t = np.geomspace(3e4, 5e14, 200)
    E = B_TAIL * N_TAIL**3 / (t - T_E_TAIL) ** 2 * np.exp(rng.normal(scale=0.05, size=t.size))
    fit = fits.fit_tail(t, E, N_TAIL, t_min=3e4)
    assert_within_sigmas(fit.B, B_TAIL)
    assert_within_sigmas(fit.t_e, T_E_TAIL)
    npt.assert_allclose(fit.evaluate(t[:3]), B_TAIL * N_TAIL**3 / (t[:3] - T_E_TAIL) ** 2,
                        rtol=0.2)


def test_tail_errors_are_calibrated():
    rng = np.random.default_rng(22)
    results = [fits.fit_tail(T_TAIL, tail_sample(rng), N_TAIL, t_min=2e4)
               for _ in range(N_REPETITIONS)]
    assert_calibrated([r.B.value for r in results], [r.B.sem for r in results], "B")
    assert_calibrated([r.t_e.value for r in results], [r.t_e.sem for r in results], "t_e")


def test_tail_bad_input():
    rng = np.random.default_rng(2)
    E = tail_sample(rng)
    with pytest.raises(ValueError, match="outside the data range"):
        fits.fit_tail(T_TAIL, E, N_TAIL, t_min=2e6)
    with pytest.raises(ValueError, match="N must"):
        fits.fit_tail(T_TAIL, E, 1, t_min=2e4)
    with pytest.raises(ValueError, match="no t\\^-2 tail"):
        fits.fit_tail(T_TAIL, E[::-1], N_TAIL, t_min=2e4)


def test_estimate_deviation():
    assert fits.Estimate(3.0, 0.5).deviation(2.0) == pytest.approx(2.0)
    assert np.isnan(fits.Estimate(3.0, 0.0).deviation(2.0))
