"""Tests of analysis/fitting/clock_fits.py on synthetic collision clocks (t, τ) with planted rates.

Tolerances: single fits must land within 3 standard errors of the planted value (a 0.3%
two-sided miss rate per check for Gaussian estimates). Calibration checks compare, over 200
seeded repetitions, the scatter (standard deviation) of an estimate with the root-mean-square of
its reported sem; with 200 repetitions the scatter itself is known to ~5%, so the allowed
mismatch is 20%.
"""

import numpy as np
import numpy.testing as npt
import pytest

from analysis.fitting import clock_fits
from conftest import N_REPETITIONS, assert_calibrated, assert_within_sigmas


TAU = np.linspace(150.0, 600.0, 200)
T_E, RATE = 0.8, 0.034


def collision_clock(rng, omega_of_tau, tau_end, n_particles, record_tau):
    """Records (t, τ) of a cooling gas's collision sequence: the energy is lost per collision,
    so the rate depends on the count. The wait before system collision c is exponential with
    mean 2/(N ω(τ_c)), τ_c = 2c/N (a pure-birth process); records at whole collision counts."""
    n_collisions = int(n_particles * tau_end / 2)
    tau_c = 2.0 * np.arange(n_collisions) / n_particles
    waits = rng.exponential(size=n_collisions) * 2.0 / (n_particles * omega_of_tau(tau_c))
    event_t = np.cumsum(waits)
    counts = np.unique(np.rint(np.asarray(record_tau) * n_particles / 2).astype(int))
    counts = counts[(counts >= 1) & (counts <= n_collisions)]
    return np.concatenate([[0.0], event_t[counts - 1]]), np.concatenate(
        [[0.0], 2.0 * counts / n_particles])


OMEGA0 = 4.137


def late_clock(rng, n_particles=400):
    # shear state: dτ/dt = ω0 sqrt(T_e) exp(−rτ/2)
    return collision_clock(rng, lambda tau: OMEGA0 * np.sqrt(T_E) * np.exp(-RATE * tau / 2),
                           600.0, n_particles, np.arange(0.25, 600.0, 0.25))


def test_temperature_from_collision_rate_recovers_T_e():
    rng = np.random.default_rng(8)
    t, tau = late_clock(rng)
    fit = clock_fits.temperature_from_collision_rate(t, tau, OMEGA0, tau_min=200.0)
    assert_within_sigmas(fit.T_e, T_E)
    assert_within_sigmas(fit.rate, RATE)
    assert fit.window[0] >= 200.0


def test_temperature_from_collision_rate_errors_are_calibrated():
    rng = np.random.default_rng(9)
    results = [clock_fits.temperature_from_collision_rate(*late_clock(rng), OMEGA0, tau_min=200.0)
               for _ in range(N_REPETITIONS)]
    assert_calibrated([r.rate.value for r in results], [r.rate.sem for r in results], "rate")
    # unbiased: the mean over repetitions within 3 of its standard errors
    T_e = np.array([r.T_e.value for r in results])
    assert abs(T_e.mean() - T_E) < 3 * T_e.std(ddof=1) / np.sqrt(T_e.size)


def haff_clock(rng, gamma0=0.0694, n_particles=400):
    # Haff: dτ/dt = ω0 exp(−γ0 τ)
    record_tau = np.unique(np.concatenate([np.geomspace(0.005, 1.0, 30),
                                           np.arange(1.0, 5.0 + 1e-9, 0.25)]))
    return collision_clock(rng, lambda tau: OMEGA0 * np.exp(-gamma0 * tau), 5.0, n_particles,
                           record_tau)


def test_initial_collision_frequency_recovers_omega0_and_is_calibrated():
    rng = np.random.default_rng(12)
    results = [clock_fits.initial_collision_frequency(*haff_clock(rng), 0.0694, tau_max=5.0)
               for _ in range(N_REPETITIONS)]
    values = np.array([r.value for r in results])
    assert_calibrated(values, [r.sem for r in results], "omega0")
    assert abs(values.mean() - OMEGA0) < 3 * values.std(ddof=1) / np.sqrt(values.size)
    assert_within_sigmas(results[0], OMEGA0)


def test_collision_rate_of_a_linear_clock():
    t = np.array([0.0, 1.0, 1.0, 3.0])
    tau = np.array([0.0, 2.0, 2.0, 6.0])
    tau_mid, omega = clock_fits.collision_frequency_series(t, tau)
    npt.assert_allclose(omega, [2.0, 2.0])
    npt.assert_allclose(tau_mid, [1.0, 4.0])
    tau_mid, omega = clock_fits.collision_frequency_series(t, tau, min_dtau=5.0)  # merged into one interval
    npt.assert_allclose(omega, [2.0])


def test_clock_bad_input():
    with pytest.raises(ValueError, match="omega0"):
        clock_fits.temperature_from_collision_rate(TAU, TAU, 0.0, tau_min=200.0)
    with pytest.raises(ValueError, match="at least 3"):
        clock_fits.temperature_from_collision_rate(TAU, TAU, 1.0, tau_min=590.0)
    with pytest.raises(ValueError, match="gamma0"):
        clock_fits.initial_collision_frequency(TAU, TAU, 0.0, tau_max=5.0)
