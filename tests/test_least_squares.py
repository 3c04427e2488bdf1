"""The one weighted-least-squares engine (analysis/fitting/least_squares.py)."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from analysis.fitting.least_squares import coefficient_map, weighted_least_squares

RNG = np.random.default_rng(7)
X = np.linspace(0.0, 1.0, 9)
DESIGN = np.column_stack([np.ones_like(X), X, X**2])
SIGMA = 0.01 + 0.02 * X
Y = 1.0 + 2.0 * X - 0.5 * X**2 + SIGMA * RNG.standard_normal(X.size)


def test_the_fit_is_numpy_polyfit_with_weights_one_over_sigma_squared():
    # polyfit's w multiplies the residuals (w = 1/σ); cov="unscaled" is (AᵀWA)⁻¹. The two
    # solve the same problem by other factorisations: 1e-12 is rounding on O(1) numbers
    fit = weighted_least_squares(DESIGN, Y, 1.0 / SIGMA**2)
    reference, covariance = np.polyfit(X, Y, 2, w=1.0 / SIGMA, cov="unscaled")
    assert_allclose(fit.coefficients, reference[::-1], rtol=1e-12)
    assert_allclose(fit.unscaled_covariance, covariance[::-1, ::-1], rtol=1e-10)
    residual = Y - DESIGN @ fit.coefficients
    assert fit.chi2 == pytest.approx(np.sum((residual / SIGMA) ** 2), rel=1e-12)
    assert fit.dof == X.size - 3


def test_the_covariance_rules():
    fit = weighted_least_squares(DESIGN, Y, 1.0 / SIGMA**2)
    reduced = fit.chi2 / fit.dof
    assert_allclose(fit.covariance(None), reduced * fit.unscaled_covariance, rtol=1e-15)
    assert_allclose(fit.covariance(1.0), max(1.0, reduced) * fit.unscaled_covariance,
                    rtol=1e-15)
    # Birge's floor: errors 100x too large never shrink the covariance below (AᵀWA)⁻¹
    loose = weighted_least_squares(DESIGN, Y, 1e-4 / SIGMA**2)
    assert_allclose(loose.covariance(1.0), loose.unscaled_covariance, rtol=1e-15)
    exact = weighted_least_squares(DESIGN[:3], Y[:3], np.ones(3))      # no degree of freedom
    assert np.all(np.isnan(exact.covariance(None)))
    assert_allclose(exact.covariance(1.0), exact.unscaled_covariance, rtol=1e-15)


def test_the_coefficient_map_is_the_fit_as_a_linear_map():
    weights = 1.0 / SIGMA**2
    L = coefficient_map(DESIGN, weights)
    assert_allclose(L @ Y, weighted_least_squares(DESIGN, Y, weights).coefficients, rtol=1e-12)
