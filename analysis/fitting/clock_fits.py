"""Rates of the collision clock: ω = Δτ/Δt over the records (t, τ), T̄(τ) from the measured ω(t)
through dτ/dt = ω0 (T̄/T0)^½, and ω0 = ω(t = 0) under Haff's law.

Pure numpy on plain arrays, as analysis/fitting/fits.py, whose block-mean error model these fits share.
"""

from __future__ import annotations

import numpy as np

from analysis.fitting.fits import (DEFAULT_N_BLOCKS, Estimate, ExponentialDecayFit, as_1d,
                                   check_n_blocks, fit_temperature_decay, window_mask)


def _clock(t, tau):
    t = as_1d("t", t)
    tau = as_1d("tau", tau)
    if t.shape != tau.shape:
        raise ValueError(f"t and tau must have the same length, got {t.size} and {tau.size}")
    keep = np.isfinite(t) & np.isfinite(tau)
    return t[keep], tau[keep]


def rate_intervals(t, tau, min_dtau=0.0):
    """Consecutive record intervals merged until each spans at least min_dtau in τ.

    Returns (tau_start, tau_end, dt) of each interval (zero-length ones dropped). Why merge:
    records sit at whole collision counts, so Δt over n collisions is a sum of waiting times and
    Δτ/Δt overestimates ω by ~n/(n − 1); intervals of many collisions make that negligible.
    """
    t, tau = _clock(t, tau)
    if min_dtau < 0:
        raise ValueError(f"min_dtau must be >= 0, got {min_dtau}")
    starts, ends = [], []
    i = 0
    for j in range(1, tau.size):
        if tau[j] - tau[i] >= min_dtau and tau[j] > tau[i] and t[j] > t[i]:
            starts.append(i)
            ends.append(j)
            i = j
    starts, ends = np.array(starts, dtype=int), np.array(ends, dtype=int)
    return tau[starts], tau[ends], t[ends] - t[starts]


def collision_frequency_series(t, tau, min_dtau=0.0):
    """ω = Δτ/Δt over record intervals (merged to >= min_dtau), at the τ midpoints."""
    tau0, tau1, dt = rate_intervals(t, tau, min_dtau)
    return 0.5 * (tau0 + tau1), (tau1 - tau0) / dt


def _exponential_mean_point(tau0, tau1, half_rate):
    """τ* where ω(τ*) equals the interval mean Δτ/Δt for ω ∝ exp(−half_rate·τ)."""
    x = half_rate * (tau1 - tau0)
    if abs(half_rate) < 1e-12:
        return 0.5 * (tau0 + tau1)
    return tau0 + np.log(np.expm1(x) / x) / half_rate


RATE_INTERVAL_TAU = 5.0  # τ per interval in ω(t) fits: ~N·5/2 collisions, ratio bias ~2/(5N)


def temperature_from_collision_rate(t, tau, omega0, tau_min, tau_max=None, T0=1.0,
                                    min_dtau=RATE_INTERVAL_TAU,
                                    n_blocks=DEFAULT_N_BLOCKS) -> ExponentialDecayFit:
    """T_e and r from the measured ω(t), through dτ/dt = ω0 (T̄/T0)^½.

    Each interval (>= min_dtau in τ) gives T̄ = T0 (Δτ/(ω0 Δt))², placed at the τ* where the
    exponential law's ω equals its interval mean (exact for T̄ = T_e e^{−rτ}; r is iterated).
    """
    if not omega0 > 0:
        raise ValueError(f"omega0 must be > 0, got {omega0}")
    tau0, tau1, dt = rate_intervals(t, tau, min_dtau)
    lo = -np.inf if tau_min is None else tau_min
    hi = np.inf if tau_max is None else tau_max
    inside = (tau0 >= lo) & (tau1 <= hi)
    if inside.sum() < 3:
        raise ValueError(f"window [{lo}, {hi}] on tau holds {int(inside.sum())} intervals of "
                         f">= {min_dtau} collisions per particle; at least 3 are needed "
                         f"(data range [{tau.min() if np.size(tau) else np.nan}, "
                         f"{np.max(tau) if np.size(tau) else np.nan}])")
    tau0, tau1, dt = tau0[inside], tau1[inside], dt[inside]
    T_from_omega = T0 * ((tau1 - tau0) / (omega0 * dt)) ** 2
    rate = 0.0
    for _ in range(3):  # τ* depends on r, r on τ*: converges in ~2 passes
        tau_star = _exponential_mean_point(tau0, tau1, 0.5 * rate)
        fit = fit_temperature_decay(tau_star, T_from_omega, None, None, n_blocks)
        rate = fit.rate.value
    return ExponentialDecayFit(amplitude=fit.amplitude, rate=fit.rate,
                               window=(float(tau0[0]), float(tau1[-1])),
                               n_points=fit.n_points, n_blocks=fit.n_blocks)


def initial_collision_frequency(t, tau, gamma0, tau_max, n_blocks=DEFAULT_N_BLOCKS) -> Estimate:
    """ω0 = ω(t = 0) from the records with τ <= tau_max, assuming Haff's law.

    Haff: exp(γ0 τ) = 1 + γ0 ω0 t, so over any interval ω0 = Δexp(γ0τ)/(γ0 Δt). The value uses
    the whole window (its ratio bias ~ 1/collisions is negligible); the sem is the scatter of
    n_blocks equal-τ sub-windows' estimates over sqrt(n_blocks).
    """
    n_blocks = check_n_blocks(n_blocks)
    t, tau = _clock(t, tau)
    if not gamma0 > 0:
        raise ValueError(f"gamma0 must be > 0, got {gamma0}")
    mask = window_mask(tau, None, tau_max, min_points=n_blocks + 1, name="tau")
    t, tau = t[mask], tau[mask]
    targets = np.linspace(tau[0], tau[-1], n_blocks + 1)
    edges = np.unique(np.searchsorted(tau, targets).clip(0, tau.size - 1))
    if edges.size < 3:
        raise ValueError(f"tau: the window [0, {tau_max}] holds too few distinct records")

    def estimate(i, j):
        return np.expm1(gamma0 * (tau[j] - tau[i])) * np.exp(gamma0 * tau[i]) / (
            gamma0 * (t[j] - t[i]))

    blocks = np.array([estimate(i, j) for i, j in zip(edges[:-1], edges[1:])])
    return Estimate(float(estimate(0, tau.size - 1)),
                    float(blocks.std(ddof=1) / np.sqrt(blocks.size)))
