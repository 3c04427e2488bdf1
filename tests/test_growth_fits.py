"""Tests of analysis/fitting/growth_fits.py on synthetic mode-power histories with planted growth
rates.

Tolerance: single fits must land within 3 standard errors of the planted value (a 0.3%
two-sided miss rate per check for Gaussian estimates).
"""

import numpy as np
import numpy.testing as npt
import pytest

from analysis.fitting import growth_fits
from conftest import assert_within_sigmas


L_BOX = 28.025
K0 = 2 * np.pi / L_BOX


# ------------------------------------------------------------------ growth rates

def test_growth_rates_recover_gamma0_and_D():
    # noise-driven modes: power = 1 + β (e^{2zτ} − 1)/(2z), 5% multiplicative noise, given sems
    gamma0, D = 0.0694, 0.34
    k = K0 * np.array([1.0, np.sqrt(2.0), 2.0])
    tau = np.linspace(0.5, 40.0, 80)
    rng = np.random.default_rng(41)
    z_planted = gamma0 - D * k**2
    power = np.column_stack([1.0 + 0.15 * growth_fits.growth_from_noise(tau, z) for z in z_planted])
    power *= np.exp(rng.normal(scale=0.05, size=power.shape))
    fit = growth_fits.fit_growth_rates(tau, power, k, 0.05 * power, tau_max=40.0)
    for j in range(k.size):
        assert abs(fit.z[j] - z_planted[j]) < 3 * fit.z_sem[j]
    assert_within_sigmas(fit.gamma0, gamma0)
    assert_within_sigmas(fit.D_perp, D)


@pytest.mark.parametrize("z", [0.052, 0.035, 0.001, -0.02])
def test_noise_driven_growth_is_recovered_exactly_at_the_dumps(z):
    # the early dumps of the default config, noise-free: round-off only. A pure exponential
    # through the coherent amplitude √(power − 1) gives z = 0.102 for 0.052 (the old bias)
    tau = np.array([1.0, 2.0, 5.0, 10.0, 20.0])
    power = 1.0 + 0.15 * growth_fits.growth_from_noise(tau, z)
    rate, strength = growth_fits.fit_noise_driven_growth(tau, power)
    assert rate.value == pytest.approx(z, abs=1e-7)
    assert strength.value == pytest.approx(0.15, rel=1e-6)
    assert growth_fits.fit_noise_strength(tau, power, z).value == pytest.approx(0.15, rel=1e-6)


def test_growth_from_noise_is_linear_at_first_and_continuous_through_zero():
    tau = np.array([0.0, 1e-3, 1.0, 10.0])
    npt.assert_allclose(growth_fits.growth_from_noise(tau, 1e-13),
                        growth_fits.growth_from_noise(tau, 1e-6), rtol=1e-5)
    npt.assert_allclose(growth_fits.growth_from_noise(tau[:2], 0.05), tau[:2], rtol=1e-4)


def test_growth_rates_bad_input():
    tau = np.linspace(0, 10, 20)
    with pytest.raises(ValueError, match="shape"):
        growth_fits.fit_growth_rates(tau, np.ones((20, 3)), [0.1, 0.2])
    with pytest.raises(ValueError, match="2 distinct"):
        growth_fits.fit_growth_rates(tau, np.ones((20, 1)), [0.1])


def test_growth_fit_at_its_bound_is_no_measurement():
    # seed-mean powers below 1 throughout (seen at N = 550, k = 0.38): 1 + β g cannot follow
    # them, the fit runs to the z bound; that is reported as NaN, and the line skips the point
    tau = np.array([1.0, 2.0, 5.0, 10.0, 20.0])
    rate, _ = growth_fits.fit_noise_driven_growth(tau, np.array([0.85, 0.6, 0.7, 0.52, 0.8]))
    assert np.isnan(rate.value) and np.isnan(rate.sem)
    gamma0, D = growth_fits.fit_dispersion_line([0.2, 0.3, 0.4], [0.055, rate.value, 0.015],
                                         [0.01, rate.sem, 0.01])
    npt.assert_allclose(0.055 - 0.015, D.value * (0.4**2 - 0.2**2), rtol=1e-12)


def test_profiled_log_beta_matches_a_least_squares_per_grid_point():
    # the grid search of the free fit solves every z of its grid at once; scipy's bounded least
    # squares, one z at a time, is the independent reference. scipy stops within ~1e-7 of the
    # minimum in ln β (measured: 5e-8 at most here), where the cost is flat to second order:
    # ln β within 1e-6, the cost within 1e-12 relative (measured: 4e-16)
    from scipy.optimize import least_squares

    rng = np.random.default_rng(7)
    tau = np.array([0.0, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0])
    power = (1.0 + 0.3 * growth_fits.growth_from_noise(tau, 0.04)) \
        * np.exp(rng.normal(scale=0.1, size=tau.size))
    y, w = np.log(power), np.full(tau.size, 10.0)
    grid = np.linspace(-0.3, 0.3, 41)
    log_beta, cost = growth_fits._profile_log_beta(tau, y, w, grid)
    for z, b, c in zip(grid, log_beta, cost):
        g = growth_fits.growth_from_noise(tau, z)
        bound = growth_fits.LOG_BETA_BOUND
        ref = least_squares(lambda p: w * (y - np.log1p(np.exp(p[0]) * g)),
                            x0=[growth_fits.LOG_BETA_START], bounds=([-bound], [bound]),
                            xtol=1e-15, ftol=1e-15, gtol=1e-15)
        assert b == pytest.approx(ref.x[0], abs=1e-6)
        assert c == pytest.approx(ref.cost, rel=1e-12)


def test_a_grid_point_whose_growth_overflows_is_not_the_start():
    # over τ up to 2000 the grid's z = ±1 gives e^{4000}: inf and NaN costs there are skipped,
    # and the fit still finds the planted slow growth (within 3 s.e.)
    rng = np.random.default_rng(3)
    tau = np.linspace(0.0, 2000.0, 30)
    power = (1.0 + 0.1 * growth_fits.growth_from_noise(tau, 0.001)) \
        * np.exp(rng.normal(scale=0.05, size=tau.size))
    (z, _), cov = growth_fits._log_power_fit(tau, power, 0.05 * power, z_bound=1.0)
    assert abs(z - 0.001) < 3 * np.sqrt(cov[0, 0])
