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

    def best_log_beta(z):
        fit = least_squares(lambda p: residual([z, p[0]]), x0=[-2.0], bounds=([-30.0], [30.0]))
        return fit.x[0], fit.cost

    if z_fixed is not None:
        start, lower, upper = [-2.0], [-30.0], [30.0]
    else:
        # the problem is not convex in z: the global minimum on a grid, then refined
        grid = np.linspace(-z_bound, z_bound, 201)
        costs = [best_log_beta(z) for z in grid]
        i = int(np.argmin([c for _, c in costs]))
        start = [grid[i], costs[i][0]]
        lower, upper = [-z_bound, -30.0], [z_bound, 30.0]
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
