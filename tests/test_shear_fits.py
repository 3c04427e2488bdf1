"""Tests of analysis/fitting/shear_fits.py on synthetic shear states and profiles with planted answers.

Tolerances: single fits must land within 3 standard errors of the planted value (a 0.3%
two-sided miss rate per check for Gaussian estimates). Calibration checks compare, over 200
seeded repetitions, the scatter (standard deviation) of an estimate with the root-mean-square of
its reported sem; with 200 repetitions the scatter itself is known to ~5%, so the allowed
mismatch is 20%.
"""

import numpy as np
import numpy.testing as npt
import pytest

from analysis.fitting import shear_fits
from conftest import N_REPETITIONS, assert_calibrated, assert_within_sigmas


# ------------------------------------------------------------------ shear state

L_BOX = 28.025
N_PART = 400


def shear_sample(rng, amplitude, theta, flow_axis, T=1.0):
    positions = rng.uniform(0, L_BOX, size=(N_PART, 2))
    velocities = rng.normal(scale=np.sqrt(T), size=(N_PART, 2))
    k0 = 2 * np.pi / L_BOX
    velocities[:, flow_axis] += amplitude * np.cos(k0 * positions[:, 1 - flow_axis] + theta)
    return positions, velocities


@pytest.mark.parametrize("flow_axis", [0, 1])
def test_shear_state_recovers_planted_flow(flow_axis):
    rng = np.random.default_rng(10 + flow_axis)
    A, theta = 1.5, 0.7
    positions, velocities = shear_sample(rng, A, theta, flow_axis)
    fit = shear_fits.fit_shear_state(positions, velocities, L_BOX)
    assert fit.flow_axis == flow_axis
    assert fit.gradient_axis == 1 - flow_axis
    assert_within_sigmas(fit.amplitude, A)
    assert_within_sigmas(fit.phase, theta)
    assert_within_sigmas(fit.T_bar, 1.0)
    # A/v̄0 with v̄0 = sqrt(2 T̄): planted 1.5/sqrt(2)
    assert_within_sigmas(fit.scaled_amplitude, A / np.sqrt(2.0))
    # the rejected state carries only noise: amplitude ~ a few sem
    assert fit.other_amplitude.value < 4 * fit.other_amplitude.sem


def test_shear_state_given_temperature_is_used():
    rng = np.random.default_rng(3)
    positions, velocities = shear_sample(rng, 2.0, -2.0, 0, T=4.0)
    fit = shear_fits.fit_shear_state(positions, velocities, L_BOX, T_bar=4.0)
    assert fit.T_bar.value == 4.0 and fit.T_bar.sem == 0.0
    assert_within_sigmas(fit.scaled_amplitude, 2.0 / np.sqrt(8.0))
    npt.assert_allclose(fit.profile([0.0]), fit.amplitude.value * np.cos(fit.phase.value))


def test_shear_state_errors_are_calibrated():
    rng = np.random.default_rng(123)
    A, theta = 0.8, 1.1
    results = [shear_fits.fit_shear_state(*shear_sample(rng, A, theta, 0), L_BOX)
               for _ in range(N_REPETITIONS)]
    assert_calibrated([r.amplitude.value for r in results],
                      [r.amplitude.sem for r in results], "A")
    assert_calibrated([r.phase.value for r in results], [r.phase.sem for r in results], "theta")
    assert_calibrated([r.scaled_amplitude.value for r in results],
                      [r.scaled_amplitude.sem for r in results], "A/v0")


def test_shear_state_bad_input():
    rng = np.random.default_rng(0)
    positions, velocities = shear_sample(rng, 1.0, 0.0, 0)
    with pytest.raises(ValueError, match="positions"):
        shear_fits.fit_shear_state(positions[:5], velocities[:5], L_BOX)
    with pytest.raises(ValueError, match="shape"):
        shear_fits.fit_shear_state(positions, velocities[:, :1], L_BOX)
    with pytest.raises(ValueError, match="L"):
        shear_fits.fit_shear_state(positions, velocities, -1.0)
    with pytest.raises(ValueError, match="T_bar"):
        shear_fits.fit_shear_state(positions, velocities, L_BOX, T_bar=0.0)


def test_shear_state_T_bar_is_the_spatial_mean_of_T():
    # dense strips cold (δn = +ε cos 2(k0y), δT = −2.33 ε cos 2(k0y), ε = 0.3): the spatial
    # mean of T(r) is T = 1 exactly; the mean over particles is 1 − 2.33 ε²/2 = 0.895
    rng = np.random.default_rng(8)
    n, L, eps, ratio, A = 40000, 100.0, 0.3, 2.33, 2.0
    k0 = 2 * np.pi / L
    y = rng.uniform(0.0, L, 4 * n)
    y = y[rng.uniform(0.0, 1.0 + eps, y.size) < 1.0 + eps * np.cos(2 * k0 * y)][:n]
    positions = np.column_stack([rng.uniform(0.0, L, y.size), y])
    local_T = 1.0 - ratio * eps * np.cos(2 * k0 * y)
    velocities = rng.normal(size=positions.shape) * np.sqrt(local_T)[:, None]
    velocities[:, 0] += A * np.cos(k0 * y + 0.4)
    fit = shear_fits.fit_shear_state(positions, velocities, L)
    # inside each of the 16 strips the particles still weight T by density: a residual
    # (1 − sinc²(π/8))·0.105 = 0.005 of the particle mean's bias
    assert abs(fit.T_bar.value - 1.0) < 3 * fit.T_bar.sem + 0.006
    assert local_T.mean() < 0.91                                     # what a particle mean reads
    assert fit.T_bar.sem < 0.01


# ------------------------------------------------------------------ half-period profiles

K0 = 2 * np.pi / L_BOX
Y_BINS = (np.arange(32) + 0.5) * L_BOX / 32


def profiles_sample(rng, theta, a_n=0.04, ratio=-2.33, noise=0.01):
    arg = 2 * (K0 * Y_BINS + theta)
    delta_n = a_n * np.cos(arg) + rng.normal(scale=noise, size=Y_BINS.size)
    delta_T = ratio * a_n * np.cos(arg) + rng.normal(scale=noise, size=Y_BINS.size)
    return delta_n, delta_T


def test_half_period_profiles_ratio_and_phase():
    rng = np.random.default_rng(31)
    theta = 0.4
    delta_n, delta_T = profiles_sample(rng, theta)
    result = shear_fits.fit_density_temperature_profiles(Y_BINS, delta_n, delta_T, K0, theta)
    assert_within_sigmas(result.density.amplitude, 0.04)
    assert_within_sigmas(result.temperature.amplitude, -2.33 * 0.04)
    assert_within_sigmas(result.density.phase_shift, 0.0)
    assert_within_sigmas(result.temperature.phase_shift, 0.0)
    assert_within_sigmas(result.ratio, -2.33)


def test_half_period_phase_shift_detected():
    # a profile shifted by ψ = 0.3 rad relative to cos[2(k0 y + θ)]
    rng = np.random.default_rng(32)
    theta, psi = -1.0, 0.3
    values = 0.05 * np.cos(2 * (K0 * Y_BINS + theta) + psi) + rng.normal(scale=0.005,
                                                                         size=Y_BINS.size)
    fit = shear_fits.fit_half_period_profile(Y_BINS, values, K0, theta)
    assert_within_sigmas(fit.phase_shift, psi)
    assert_within_sigmas(fit.amplitude, 0.05)
    residual = values - fit.evaluate(Y_BINS)
    assert np.std(residual) < 2 * 0.005


def test_half_period_ratio_errors_are_calibrated():
    rng = np.random.default_rng(33)
    results = [shear_fits.fit_density_temperature_profiles(Y_BINS, *profiles_sample(rng, 0.2),
                                                           K0, 0.2)
               for _ in range(N_REPETITIONS)]
    assert_calibrated([r.ratio.value for r in results], [r.ratio.sem for r in results], "ratio")
    assert_calibrated([r.density.amplitude.value for r in results],
                      [r.density.amplitude.sem for r in results], "delta n amplitude")


def test_half_period_bad_input():
    with pytest.raises(ValueError, match="at least 5"):
        shear_fits.fit_half_period_profile(Y_BINS[:4], Y_BINS[:4], K0, 0.0)
    with pytest.raises(ValueError, match="same length"):
        shear_fits.fit_half_period_profile(Y_BINS, Y_BINS[:4], K0, 0.0)
