"""Tests of analysis/fits.py on synthetic data with planted answers.

Tolerances: single fits must land within 3 standard errors of the planted value (a 0.3%
two-sided miss rate per check for Gaussian estimates). Calibration checks compare, over 200
seeded repetitions, the scatter (standard deviation) of an estimate with the root-mean-square of
its reported sem; with 200 repetitions the scatter itself is known to ~5%, so the allowed
mismatch is 20%.
"""

import numpy as np
import numpy.testing as npt
import pytest

from analysis import fits

N_REPETITIONS = 200
CALIBRATION_TOLERANCE = 0.20


def assert_calibrated(estimates, sems, label):
    scatter = np.std(estimates, ddof=1)
    reported = np.sqrt(np.mean(np.square(sems)))
    assert abs(reported / scatter - 1.0) < CALIBRATION_TOLERANCE, \
        f"{label}: scatter {scatter:.3g} vs reported sem {reported:.3g}"


def assert_within_sigmas(estimate, planted, n_sigma=3.0):
    assert abs(estimate.value - planted) < n_sigma * estimate.sem, \
        f"{estimate.value} ± {estimate.sem} vs planted {planted}"


def ar1_noise(rng, n, rho, sigma):
    """Stationary AR(1) noise of standard deviation sigma and lag-1 correlation rho."""
    white = rng.normal(size=n)
    noise = np.empty(n)
    noise[0] = white[0]
    for i in range(1, n):
        noise[i] = rho * noise[i - 1] + np.sqrt(1 - rho**2) * white[i]
    return sigma * noise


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
    fit = fits.fit_shear_state(positions, velocities, L_BOX)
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
    fit = fits.fit_shear_state(positions, velocities, L_BOX, T_bar=4.0)
    assert fit.T_bar.value == 4.0 and fit.T_bar.sem == 0.0
    assert_within_sigmas(fit.scaled_amplitude, 2.0 / np.sqrt(8.0))
    npt.assert_allclose(fit.profile([0.0]), fit.amplitude.value * np.cos(fit.phase.value))


def test_shear_state_errors_are_calibrated():
    rng = np.random.default_rng(123)
    A, theta = 0.8, 1.1
    results = [fits.fit_shear_state(*shear_sample(rng, A, theta, 0), L_BOX)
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
        fits.fit_shear_state(positions[:5], velocities[:5], L_BOX)
    with pytest.raises(ValueError, match="shape"):
        fits.fit_shear_state(positions, velocities[:, :1], L_BOX)
    with pytest.raises(ValueError, match="L"):
        fits.fit_shear_state(positions, velocities, -1.0)
    with pytest.raises(ValueError, match="T_bar"):
        fits.fit_shear_state(positions, velocities, L_BOX, T_bar=0.0)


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
    fit = fits.temperature_from_collision_rate(t, tau, OMEGA0, tau_min=200.0)
    assert_within_sigmas(fit.T_e, T_E)
    assert_within_sigmas(fit.rate, RATE)
    assert fit.window[0] >= 200.0


def test_temperature_from_collision_rate_errors_are_calibrated():
    rng = np.random.default_rng(9)
    results = [fits.temperature_from_collision_rate(*late_clock(rng), OMEGA0, tau_min=200.0)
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
    results = [fits.initial_collision_frequency(*haff_clock(rng), 0.0694, tau_max=5.0)
               for _ in range(N_REPETITIONS)]
    values = np.array([r.value for r in results])
    assert_calibrated(values, [r.sem for r in results], "omega0")
    assert abs(values.mean() - OMEGA0) < 3 * values.std(ddof=1) / np.sqrt(values.size)
    assert_within_sigmas(results[0], OMEGA0)


def test_collision_rate_of_a_linear_clock():
    t = np.array([0.0, 1.0, 1.0, 3.0])
    tau = np.array([0.0, 2.0, 2.0, 6.0])
    tau_mid, omega = fits.collision_rate(t, tau)
    npt.assert_allclose(omega, [2.0, 2.0])
    npt.assert_allclose(tau_mid, [1.0, 4.0])
    tau_mid, omega = fits.collision_rate(t, tau, min_dtau=5.0)  # merged into one interval
    npt.assert_allclose(omega, [2.0])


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
    with pytest.raises(ValueError, match="omega0"):
        fits.temperature_from_collision_rate(TAU, TAU, 0.0, tau_min=200.0)
    with pytest.raises(ValueError, match="at least 3"):
        fits.temperature_from_collision_rate(TAU, TAU, 1.0, tau_min=590.0)
    with pytest.raises(ValueError, match="gamma0"):
        fits.initial_collision_frequency(TAU, TAU, 0.0, tau_max=5.0)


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
    result = fits.fit_density_temperature_profiles(Y_BINS, delta_n, delta_T, K0, theta)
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
    fit = fits.fit_half_period_profile(Y_BINS, values, K0, theta)
    assert_within_sigmas(fit.phase_shift, psi)
    assert_within_sigmas(fit.amplitude, 0.05)
    residual = values - fit.evaluate(Y_BINS)
    assert np.std(residual) < 2 * 0.005


def test_half_period_ratio_errors_are_calibrated():
    rng = np.random.default_rng(33)
    results = [fits.fit_density_temperature_profiles(Y_BINS, *profiles_sample(rng, 0.2), K0, 0.2)
               for _ in range(N_REPETITIONS)]
    assert_calibrated([r.ratio.value for r in results], [r.ratio.sem for r in results], "ratio")
    assert_calibrated([r.density.amplitude.value for r in results],
                      [r.density.amplitude.sem for r in results], "delta n amplitude")


def test_half_period_bad_input():
    with pytest.raises(ValueError, match="at least 5"):
        fits.fit_half_period_profile(Y_BINS[:4], Y_BINS[:4], K0, 0.0)
    with pytest.raises(ValueError, match="same length"):
        fits.fit_half_period_profile(Y_BINS, Y_BINS[:4], K0, 0.0)


# ------------------------------------------------------------------ growth rates

def test_growth_rates_recover_gamma0_and_D():
    # noise-driven modes: power = 1 + β (e^{2zτ} − 1)/(2z), 5% multiplicative noise, given sems
    gamma0, D = 0.0694, 0.34
    k = K0 * np.array([1.0, np.sqrt(2.0), 2.0])
    tau = np.linspace(0.5, 40.0, 80)
    rng = np.random.default_rng(41)
    z_planted = gamma0 - D * k**2
    power = np.column_stack([1.0 + 0.15 * fits.growth_from_noise(tau, z) for z in z_planted])
    power *= np.exp(rng.normal(scale=0.05, size=power.shape))
    fit = fits.fit_growth_rates(tau, power, k, 0.05 * power, tau_max=40.0)
    for j in range(k.size):
        assert abs(fit.z[j] - z_planted[j]) < 3 * fit.z_sem[j]
    assert_within_sigmas(fit.gamma0, gamma0)
    assert_within_sigmas(fit.D_perp, D)


@pytest.mark.parametrize("z", [0.052, 0.035, 0.001, -0.02])
def test_noise_driven_growth_is_recovered_exactly_at_the_dumps(z):
    # the early dumps of the default config, noise-free: round-off only. A pure exponential
    # through the coherent amplitude √(power − 1) gives z = 0.102 for 0.052 (the old bias)
    tau = np.array([1.0, 2.0, 5.0, 10.0, 20.0])
    power = 1.0 + 0.15 * fits.growth_from_noise(tau, z)
    rate, strength = fits.fit_noise_driven_growth(tau, power)
    assert rate.value == pytest.approx(z, abs=1e-7)
    assert strength.value == pytest.approx(0.15, rel=1e-6)
    assert fits.fit_noise_strength(tau, power, z).value == pytest.approx(0.15, rel=1e-6)


def test_growth_from_noise_is_linear_at_first_and_continuous_through_zero():
    tau = np.array([0.0, 1e-3, 1.0, 10.0])
    npt.assert_allclose(fits.growth_from_noise(tau, 1e-13), fits.growth_from_noise(tau, 1e-6),
                        rtol=1e-5)
    npt.assert_allclose(fits.growth_from_noise(tau[:2], 0.05), tau[:2], rtol=1e-4)


def test_growth_rates_bad_input():
    tau = np.linspace(0, 10, 20)
    with pytest.raises(ValueError, match="shape"):
        fits.fit_growth_rates(tau, np.ones((20, 3)), [0.1, 0.2])
    with pytest.raises(ValueError, match="2 distinct"):
        fits.fit_growth_rates(tau, np.ones((20, 1)), [0.1])


def test_estimate_deviation():
    assert fits.Estimate(3.0, 0.5).deviation(2.0) == pytest.approx(2.0)
    assert np.isnan(fits.Estimate(3.0, 0.0).deviation(2.0))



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
    fit = fits.fit_shear_state(positions, velocities, L)
    # inside each of the 16 strips the particles still weight T by density: a residual
    # (1 − sinc²(π/8))·0.105 = 0.005 of the particle mean's bias
    assert abs(fit.T_bar.value - 1.0) < 3 * fit.T_bar.sem + 0.006
    assert local_T.mean() < 0.91                                     # what a particle mean reads
    assert fit.T_bar.sem < 0.01


def test_growth_fit_at_its_bound_is_no_measurement():
    # seed-mean powers below 1 throughout (seen at N = 550, k = 0.38): 1 + β g cannot follow
    # them, the fit runs to the z bound; that is reported as NaN, and the line skips the point
    tau = np.array([1.0, 2.0, 5.0, 10.0, 20.0])
    rate, _ = fits.fit_noise_driven_growth(tau, np.array([0.85, 0.6, 0.7, 0.52, 0.8]))
    assert np.isnan(rate.value) and np.isnan(rate.sem)
    gamma0, D = fits.fit_dispersion_line([0.2, 0.3, 0.4], [0.055, rate.value, 0.015],
                                         [0.01, rate.sem, 0.01])
    npt.assert_allclose(0.055 - 0.015, D.value * (0.4**2 - 0.2**2), rtol=1e-12)
