"""Growth rates of the shear modes' power: z of each mode from its noise-driven growth
1 + β g(τ; z), and the line z = γ0 − D⊥ k² through them.

Pure numpy (scipy's least squares) on plain arrays, as analysis/fitting/fits.py. Error model: the powers
are fitted in log space (their noise is multiplicative); with given sems the covariance is
absolute, inflated when the scatter exceeds them, else it comes from the residual scatter.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from analysis.fitting.fits import Estimate, as_1d, window_mask


@dataclass(frozen=True)
class GrowthRateFit:
    """z(k) from the early-time noise-driven growth of each mode's power, and z = γ0 − D⊥ k²
    fitted to it."""

    k: np.ndarray
    z: np.ndarray
    z_sem: np.ndarray
    gamma0: Estimate
    D_perp: Estimate
    window: tuple[float, float]
    n_points: int


# ---------------------------------------------------------------- shear-mode growth rates

def growth_from_noise(tau, z):
    """g(τ; z) = (e^{2zτ} − 1)/(2z) (τ at z = 0): the shape of a linear mode's excess power
    when noise of constant strength drives it. From d|ũ|²/dτ = 2z|ũ|² + Q with |ũ|²(0) = S the
    excess is (2zS + Q)·g(τ; z): linear in τ at first, e^{2zτ} only once 2zτ >> 1."""
    tau = np.asarray(tau, dtype=float)
    if abs(z) < 1e-12:            # the limit, to second order
        return tau * (1.0 + z * tau)
    return np.expm1(2.0 * z * tau) / (2.0 * z)


LOG_BETA_BOUND = 30.0      # |ln β| searched: β from 1e-13 to 1e13 of the floor
LOG_BETA_START = -2.0      # every ln β search starts here (β ≈ 0.14 of the floor)


@np.errstate(over="ignore", invalid="ignore")    # a z whose g overflows: cost inf (below)
def _profile_log_beta(t, y, w, grid, iterations=200):
    """ln β minimising ½ Σ w²(y − ln(1 + β g(t; z)))² at each z of grid, and that cost, all z at
    once: damped Gauss–Newton in ln β from LOG_BETA_START within ±LOG_BETA_BOUND (one
    parameter, a model monotone in it), stopped when no step exceeds 1e-12. One 1D least
    squares per grid point (scipy's, 201 per fit) cost the sweep seconds for what is a coarse
    search. A z whose g overflows (e^{2zτ} over a long window) has cost inf, never the least."""
    g = np.array([growth_from_noise(t, z) for z in grid])           # (Z, n)

    def cost_of(b):
        r = w * (y - np.log1p(np.exp(b)[:, None] * g))
        return 0.5 * np.sum(r * r, axis=1), r

    b = np.full(len(grid), LOG_BETA_START)
    cost, r = cost_of(b)
    for _ in range(iterations):
        e = np.exp(b)[:, None] * g
        jac = -w * e / (1.0 + e)                                    # d r / d ln β
        step = -np.sum(jac * r, axis=1) / np.maximum(np.sum(jac * jac, axis=1), 1e-300)
        for _ in range(30):                   # halve the step until the cost does not rise
            trial = np.clip(b + step, -LOG_BETA_BOUND, LOG_BETA_BOUND)
            new_cost, new_r = cost_of(trial)
            worse = new_cost > cost
            if not worse.any():
                break
            step = np.where(worse, 0.5 * step, step)
        moved = np.abs(trial - b)
        b, cost, r = trial, new_cost, new_r
        if moved.max() <= 1e-12:
            break
    return b, np.where(np.isfinite(cost), cost, np.inf)


def _log_power_fit(tau, power, power_sem, z_fixed=None, z_bound=1.0):
    """Least squares of ln(power) against ln(1 + β g(τ; z)); free (z, ln β), or ln β alone."""
    from scipy.optimize import least_squares

    tau = as_1d("tau", tau)
    power = as_1d("power", power)
    sigma = np.ones_like(power) if power_sem is None else as_1d("power_sem", power_sem) / power
    keep = np.isfinite(power) & (power > 0) & np.isfinite(tau) & np.isfinite(sigma) & (sigma > 0)
    n_free = 1 if z_fixed is not None else 2
    if keep.sum() < n_free + 1:
        raise ValueError(f"{int(keep.sum())} usable mode powers; at least {n_free + 1} are "
                         f"needed")
    t, y, w = tau[keep], np.log(power[keep]), 1.0 / sigma[keep]

    def residual(p):
        z = z_fixed if z_fixed is not None else p[0]
        return w * (y - np.log1p(math.exp(p[-1]) * growth_from_noise(t, z)))

    if z_fixed is not None:
        start, lower, upper = [LOG_BETA_START], [-LOG_BETA_BOUND], [LOG_BETA_BOUND]
    else:
        # the problem is not convex in z: the global minimum on a grid, then refined
        grid = np.linspace(-z_bound, z_bound, 201)
        log_beta, cost = _profile_log_beta(t, y, w, grid)
        i = int(np.argmin(cost))
        start = [grid[i], log_beta[i]]
        lower, upper = [-z_bound, -LOG_BETA_BOUND], [z_bound, LOG_BETA_BOUND]
    best = least_squares(residual, x0=start, bounds=(lower, upper), xtol=1e-14, ftol=1e-14,
                         gtol=1e-14)
    dof = t.size - n_free
    # with given sems the covariance is absolute, inflated when the scatter exceeds them
    chi2_dof = 2.0 * best.cost / dof if dof > 0 else np.nan
    scale = max(chi2_dof, 1.0) if power_sem is not None else chi2_dof
    cov = scale * np.linalg.pinv(best.jac.T @ best.jac)
    return best.x, cov


def fit_noise_driven_growth(tau, power, power_sem=None, z_bound=0.3) -> tuple[Estimate, Estimate]:
    """power(τ) ≃ 1 + β·g(τ; z) (growth_from_noise) → (z, β).

    power is a mode's |ũ_k|² over its incoherent floor (1 for uncorrelated particles), e.g. the
    mean over seeds with its sem; fitted in log space (its noise is multiplicative).
    """
    (z, log_beta), cov = _log_power_fit(tau, power, power_sem, z_bound=z_bound)
    if abs(z) >= z_bound * (1.0 - 1e-6):
        # at the bound: the data do not follow the model (e.g. a mode power below 1 throughout,
        # which 1 + β g cannot reach): no measurement, not one with a bound's error bar
        nan = float("nan")
        return Estimate(nan, nan), Estimate(nan, nan)
    beta = math.exp(log_beta)
    return (Estimate(float(z), float(np.sqrt(cov[0, 0]))),
            Estimate(beta, float(beta * np.sqrt(cov[1, 1]))))


def fit_noise_strength(tau, power, z, power_sem=None) -> Estimate:
    """β of power ≃ 1 + β·g(τ; z) at a given z (e.g. the theory's, to draw it over one run)."""
    (log_beta,), cov = _log_power_fit(tau, power, power_sem, z_fixed=float(z))
    beta = math.exp(log_beta)
    return Estimate(beta, float(beta * np.sqrt(cov[0, 0])))


def fit_growth_rates(tau, mode_power, k, mode_power_sem=None, tau_min=None,
                     tau_max=None) -> GrowthRateFit:
    """z(k) of each mode from its power history (fit_noise_driven_growth), then the line
    z = γ0 − D⊥ k² through them (weighted by the z errors).

    mode_power and mode_power_sem have shape (len(tau), len(k)); at least two distinct k are
    needed. A pure exponential through the coherent amplitude √(power − 1) would overestimate z
    (2x at z = 0.052 over τ = 1 … 20): the excess grows linearly at first.
    """
    tau = as_1d("tau", tau)
    k = as_1d("k", k)
    power = np.asarray(mode_power, dtype=float)
    if power.shape != (tau.size, k.size):
        raise ValueError(f"mode_power must have shape (len(tau), len(k)) = "
                         f"{(tau.size, k.size)}, got {power.shape}")
    sem = None if mode_power_sem is None else np.asarray(mode_power_sem, dtype=float)
    if sem is not None and sem.shape != power.shape:
        raise ValueError(f"mode_power_sem must have the shape of mode_power {power.shape}, "
                         f"got {sem.shape}")
    if k.size < 2 or np.unique(k).size < 2:
        raise ValueError(f"k: need at least 2 distinct wave numbers, got {k.size}")
    window = window_mask(tau, tau_min, tau_max, min_points=3, name="tau")
    rates = [fit_noise_driven_growth(tau[window], power[window, j],
                                     None if sem is None else sem[window, j])[0]
             for j in range(k.size)]
    z = np.array([r.value for r in rates])
    z_sem = np.array([r.sem for r in rates])
    gamma0, D_perp = fit_dispersion_line(k, z, z_sem)
    return GrowthRateFit(k=k, z=z, z_sem=z_sem, gamma0=gamma0, D_perp=D_perp,
                         window=(float(tau[window].min()), float(tau[window].max())),
                         n_points=int(window.sum()))


def fit_dispersion_line(k, z, z_sem) -> tuple[Estimate, Estimate]:
    """(γ0, D⊥) of z = γ0 − D⊥k² through growth rates z ± z_sem (weighted; two points: the line
    through them, errors from the two rates). Points without a finite rate and error are left
    out; with fewer than two left, both are NaN."""
    k, z, z_sem = (np.asarray(a, dtype=float) for a in (k, z, z_sem))
    keep = np.isfinite(k) & np.isfinite(z) & np.isfinite(z_sem)
    k, z, z_sem = k[keep], z[keep], z_sem[keep]
    if np.unique(k).size < 2:
        nan = float("nan")
        return Estimate(nan, nan), Estimate(nan, nan)
    design = np.column_stack([np.ones_like(k), -(k**2)])
    if np.all(z_sem > 0) and k.size > 2:
        weight = 1.0 / z_sem**2
        cov = np.linalg.inv(design.T @ (design * weight[:, None]))
        coefficients = cov @ design.T @ (weight * z)
    else:
        coefficients = np.linalg.solve(design[:2], z[:2]) if k.size == 2 else \
            np.linalg.lstsq(design, z, rcond=None)[0]
        pinv = np.linalg.pinv(design)
        cov = pinv @ np.diag(z_sem**2) @ pinv.T
    return (Estimate(float(coefficients[0]), float(np.sqrt(cov[0, 0]))),
            Estimate(float(coefficients[1]), float(np.sqrt(cov[1, 1]))))
