"""driver/rescaling.py: exact bookkeeping of λ, real time and real energies."""

import math
from decimal import Decimal, getcontext

import numpy as np
import pytest
from numpy.testing import assert_allclose

from driver.rescaling import (CollisionRateModel, CompensatedSum, RescalingState,
                              rescaling_factor)

EPS = np.finfo(float).eps


def test_compensated_sum_is_exact_where_a_plain_sum_fails():
    total = CompensatedSum()
    for x in [1.0, 1e100, 1.0, -1e100]:
        total.add(x)
    assert total.value == 2.0
    terms = np.random.default_rng(0).uniform(0, 1, 100000) * 1e-3
    total = CompensatedSum()
    for x in terms:
        total.add(float(x))
    assert total.value == math.fsum(terms)


def test_lambda_is_the_exact_product_of_many_factors():
    # 20000 chunks whose factors multiply to a growth of ~1e5 (a full run), random order
    rng = np.random.default_rng(1)
    factors = np.exp(rng.normal(math.log(1e5) / 20000, 0.02, 20000))
    state = RescalingState()
    for s in factors:
        state.rescale(float(s))
    exact = math.fsum(math.log(float(s)) for s in factors)
    assert abs(state.log_lambda - exact) <= 2 * EPS * abs(exact)
    assert_allclose(state.lambda_, math.exp(exact), rtol=4 * EPS * abs(exact))


def test_real_time_is_the_exact_sum_of_lambda_dt():
    # reference in 40-digit decimals from the exact log sums; exp turns the rounding of
    # log λ (|log λ| ε ≈ 2.6e-15 at λ = 1e5) into the relative error of each term
    getcontext().prec = 40
    rng = np.random.default_rng(2)
    n = 5000
    factors = np.exp(rng.normal(math.log(1e5) / n, 0.01, n))
    steps = rng.integers(1, 1000, n)
    dt = 2.4169825239620676e-4
    state = RescalingState()
    log_lam = Decimal(0)
    reference = Decimal(0)
    for s, k in zip(factors, steps):
        state.advance(int(k), dt, 0.0, 400)
        reference += log_lam.exp() * int(k) * Decimal(dt)
        state.rescale(float(s))
        log_lam += Decimal(math.log(float(s)))
    assert abs(Decimal(state.time) / reference - 1) < Decimal(20 * EPS * math.log(1e5))


def test_real_quantities_stay_finite_far_below_T_1e_minus_20():
    state = RescalingState()
    state.rescale(1e160)             # λ² = 1e320 overflows a double; the log form does not
    energy = state.real_energy(1.0)
    assert 0 < energy < 1e-300 and math.isfinite(energy)
    assert_allclose(energy, 1e-320, rtol=1e-3)        # a subnormal: ~3 digits left
    state = RescalingState()
    state.rescale(1e10)              # T_real ~ 1e-20
    state.advance(100, 1e-3, 2.0, 400)
    assert_allclose(state.real_energy(1.0), 1e-20, rtol=1e-14)
    assert_allclose(state.time, 1e10 * 0.1, rtol=1e-15)
    assert_allclose(state.dissipated, 2.0 / 400 / 1e20, rtol=1e-14)
    assert_allclose(state.real_velocity_factor(), 1e-10, rtol=1e-15)


def test_state_round_trip_is_exact():
    state = RescalingState()
    for s in (1.01, 1.3, 0.99):
        state.advance(17, 1e-3, 0.25, 100)
        state.rescale(s)
    copy = RescalingState.from_state(state.state())
    assert copy.state() == state.state()
    assert (copy.log_lambda, copy.time, copy.dissipated) == \
        (state.log_lambda, state.time, state.dissipated)


@pytest.mark.parametrize("s", [0.0, -1.0, math.nan, math.inf])
def test_bad_factor_is_refused(s):
    with pytest.raises(ValueError, match="rescaling factor s"):
        RescalingState().rescale(s)


def test_rate_model_has_no_lag_bias_during_cooling():
    # Exact homogeneous cooling: ω = c sqrt(E), E = exp(-2 γ0 τ). Feeding the chunk averages,
    # the smoothed ratio must stay at c; the only error is the trapezoid mean of sqrt(E) over
    # a chunk, (γ0 Δτ)²/12 ≈ 2.5e-5 relative at Δτ = 0.25, γ0 = 0.069.
    c, gamma0, dtau = 4.137, 0.0694, 0.25
    model = CollisionRateModel(c, smoothing_tau=2.0)
    tau = 0.0
    for _ in range(400):
        e0, e1 = math.exp(-2 * gamma0 * tau), math.exp(-2 * gamma0 * (tau + dtau))
        # sim time for Δτ: ∫ dτ / (c sqrt(E)) over the chunk
        dt_sim = math.expm1(gamma0 * dtau) / (gamma0 * c * math.sqrt(e0))
        model.update(dtau, dt_sim, e0, e1)
        tau += dtau
    assert_allclose(model.ratio, c, rtol=3 * (gamma0 * dtau) ** 2 / 12)


def test_rate_model_is_unbiased_for_chunks_of_few_collisions():
    # Constant rate c = 4 (E = 1), N = 400, chunks expecting one collision each (Poisson).
    # The smoothing window holds ~N smoothing_tau / 2 = 400 collisions (5% noise); the mean
    # over 15000 chunks averages ~37 independent windows: SE 0.8%, tested at 3 SE.
    rng = np.random.default_rng(3)
    c, N, dt = 4.0, 400, 0.5 / 400
    model = CollisionRateModel(5.0, smoothing_tau=2.0)    # a wrong prior, forgotten
    ratios = []
    for i in range(20000):
        model.update(2.0 * rng.poisson(c * dt * N / 2) / N, dt, 1.0, 1.0)
        ratios.append(model.ratio)
    assert abs(np.mean(ratios[5000:]) / c - 1) < 3 * 0.05 / math.sqrt(37)


def test_rate_model_state_round_trip():
    model = CollisionRateModel(4.0, 2.0)
    model.update(0.3, 0.07, 1.0, 0.9)
    copy = CollisionRateModel(1.0, 2.0, sums=model.state())
    assert copy.ratio == model.ratio and copy.state() == model.state()


def test_rescaling_rules():
    kw = dict(omega_ref=4.0, T_ref=1.0, omega_sim=2.0, energy_sim=0.25)
    assert rescaling_factor("omega", **kw) == 2.0
    assert rescaling_factor("energy", **kw) == 2.0
    assert rescaling_factor("none", **kw) == 1.0
    with pytest.raises(ValueError, match="rescale rule"):
        rescaling_factor("temperature", **kw)


def test_omega_rule_caps_the_sim_energy():
    # a gas that hardly collides (omega_sim tiny) must not be inflated without bound
    from driver.rescaling import MAX_ENERGY_OVER_T_REF, rescaling_factor
    s = rescaling_factor("omega", omega_ref=4.0, T_ref=1.0, omega_sim=1e-6, energy_sim=2.0)
    assert abs(s * s * 2.0 - MAX_ENERGY_OVER_T_REF) < 1e-9
    # an ordinary gas is rescaled to the reference collision rate exactly
    assert rescaling_factor("omega", omega_ref=4.0, T_ref=1.0, omega_sim=3.2, energy_sim=0.8) == 4.0 / 3.2
