"""Fits of the shear state and its profiles: which of the two shear states a dump holds, its
amplitude A, phase θ and A/v̄0 from every particle, and the half-period modulation of δñ(s) and
δT̃(s) along its gradient.

Pure numpy on plain arrays, as analysis/fitting/fits.py. Error model: particle-level fits use ordinary
least squares: the particles' thermal velocities are independent, so the residual scatter gives
the standard errors. Profile fits are weighted by the bins' sems when given, else their errors
come from the residual scatter too.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from analysis.fitting.fits import Estimate, as_1d
from physics.contracts import positions_in_box

MIN_PARTICLES = 10  # a shear fit needs many more particles than its 3 parameters
# Strips for the spatial mean of T: at most 16 (the half-period density and temperature
# modulation is resolved by 8 per half period), at least 10 particles each
SPATIAL_STRIPS_MAX = 16
PARTICLES_PER_STRIP_MIN = 10


@dataclass(frozen=True)
class ShearStateFit:
    """One of the two shear states: ê_x A cos(k0 y + θ) (flow_axis 0) or ê_y A cos(k0 x + θ)."""

    flow_axis: int  # 0: flow u_x varying along y;  1: flow u_y varying along x
    amplitude: Estimate  # A (velocity units)
    phase: Estimate  # θ in (−π, π]
    scaled_amplitude: Estimate  # A / v̄0 with v̄0 = (2 T̄/m)^½
    T_bar: Estimate  # the T̄ used (given, or from the residual thermal velocities)
    other_amplitude: Estimate  # amplitude of the rejected state (should be ~ noise)
    k0: float
    n_particles: int

    @property
    def gradient_axis(self) -> int:
        """The coordinate the flow varies along (1 = y for flow_axis 0)."""
        return 1 - self.flow_axis

    @property
    def flow_direction(self) -> str:
        return "x" if self.flow_axis == 0 else "y"

    def profile(self, coord):
        """A cos(k0 s + θ) at gradient coordinate(s) s."""
        return self.amplitude.value * np.cos(self.k0 * np.asarray(coord, float) + self.phase.value)


@dataclass(frozen=True)
class HalfPeriodFit:
    """values(s) ≃ offset + amplitude · cos(2(k0 s + θ) + phase_shift).

    `amplitude` is signed relative to cos[2(k0 s + θ)] (positive = in phase with it) and
    `phase_shift` lies in (−π/2, π/2]; `cos_coefficient` and `sin_coefficient` are the raw
    linear coefficients of cos[2(k0 s + θ)] and sin[2(k0 s + θ)].
    """

    amplitude: Estimate
    phase_shift: Estimate
    cos_coefficient: Estimate
    sin_coefficient: Estimate
    offset: Estimate
    k0: float
    theta: float
    window: tuple[float, float]
    n_points: int

    def evaluate(self, coord):
        arg = 2.0 * (self.k0 * np.asarray(coord, float) + self.theta)
        return (self.offset.value + self.cos_coefficient.value * np.cos(arg)
                + self.sin_coefficient.value * np.sin(arg))


@dataclass(frozen=True)
class DensityTemperatureFit:
    """Half-period fits of δñ(s) and δT̃(s) and the signed amplitude ratio δT̃/δñ."""

    density: HalfPeriodFit
    temperature: HalfPeriodFit
    ratio: Estimate  # signed: theory says negative (dense regions are cold)


# ---------------------------------------------------------------- the shear state

def _ols(design: np.ndarray, y: np.ndarray):
    coefficients, *_ = np.linalg.lstsq(design, y, rcond=None)
    residual = y - design @ coefficients
    dof = y.size - design.shape[1]
    variance = float(residual @ residual / dof)
    covariance = variance * np.linalg.inv(design.T @ design)
    return coefficients, covariance, residual


def _amplitude_phase(a: float, b: float, cov: np.ndarray):
    """a cos φ + b sin φ = A cos(φ + θ): A = √(a²+b²), θ = atan2(−b, a), delta-method errors."""
    A = float(np.hypot(a, b))
    theta = float(np.arctan2(-b, a))
    grad_A = np.array([a, b]) / A
    grad_theta = np.array([b, -a]) / A**2
    return (Estimate(A, float(np.sqrt(grad_A @ cov @ grad_A))),
            Estimate(theta, float(np.sqrt(grad_theta @ cov @ grad_theta))))


def _spatial_mean_temperature(s, thermal_sq, L, mass) -> Estimate:
    """T̄ = spatial mean of T(r) (docs/physics.md §3): the mean of the strips' temperatures, strips of
    equal width along the gradient coordinate s (the shear state varies along s only). A mean
    over particles would weight the dense, cold strips more: 5% low at N = 400, τ = 600."""
    n_strips = max(1, min(SPATIAL_STRIPS_MAX, s.size // PARTICLES_PER_STRIP_MIN))
    strip = np.minimum((np.mod(s, L) / L * n_strips).astype(int), n_strips - 1)
    counts = np.bincount(strip, minlength=n_strips)
    full = counts >= 2
    sums = np.bincount(strip, weights=thermal_sq, minlength=n_strips)
    squares = np.bincount(strip, weights=thermal_sq**2, minlength=n_strips)
    mean = sums[full] / counts[full]
    var = (squares[full] / counts[full] - mean**2) * counts[full] / (counts[full] - 1)
    value = float(mass * mean.mean())
    sem = float(mass * np.sqrt(np.sum(var / counts[full])) / full.sum())
    return Estimate(value, sem)


def fit_shear_state(positions, velocities, L, T_bar=None, mass=1.0) -> ShearStateFit:
    """Which shear state, its amplitude A and phase θ, and A/v̄0, from every particle.

    For each candidate state, v_flow = c + a cos(k0 s) + b sin(k0 s) is fitted by least squares
    over all particles (s the gradient coordinate); the state with the larger A/sem is chosen.
    T̄ (flow removed) is the spatial mean of the residual thermal velocities' temperature
    (_spatial_mean_temperature) unless given.
    """
    positions, L = positions_in_box(positions, L, n_min=MIN_PARTICLES)
    velocities = np.asarray(velocities, dtype=float)
    if velocities.shape != positions.shape:
        raise ValueError(f"velocities must have the shape of positions {positions.shape}, got "
                         f"{velocities.shape}")
    n = positions.shape[0]
    k0 = 2.0 * np.pi / L

    candidates = []
    for flow_axis in (0, 1):
        s = positions[:, 1 - flow_axis]
        design = np.column_stack([np.ones(n), np.cos(k0 * s), np.sin(k0 * s)])
        coefficients, cov, residual = _ols(design, velocities[:, flow_axis])
        A, theta = _amplitude_phase(coefficients[1], coefficients[2], cov[1:, 1:])
        # thermal velocity: the fitted component's residual and the other, flow-free component
        other = velocities[:, 1 - flow_axis] - velocities[:, 1 - flow_axis].mean()
        thermal_sq = 0.5 * (residual**2 + other**2)      # per particle, per component
        candidates.append((A, theta, thermal_sq, s))
    chosen = 0 if candidates[0][0].value / candidates[0][0].sem >= \
        candidates[1][0].value / candidates[1][0].sem else 1
    A, theta, thermal_sq, s = candidates[chosen]

    if T_bar is None:
        T_est = _spatial_mean_temperature(s, thermal_sq, L, mass)
    else:
        if not T_bar > 0:
            raise ValueError(f"T_bar must be > 0, got {T_bar}")
        T_est = Estimate(float(T_bar), 0.0)
    v0 = np.sqrt(2.0 * T_est.value / mass)
    ratio = A.value / v0
    rel_sem = np.hypot(A.sem / A.value, 0.5 * T_est.sem / T_est.value)
    return ShearStateFit(flow_axis=chosen, amplitude=A, phase=theta,
                         scaled_amplitude=Estimate(float(ratio), float(ratio * rel_sem)),
                         T_bar=T_est, other_amplitude=candidates[1 - chosen][0], k0=float(k0),
                         n_particles=n)


# ---------------------------------------------------------------- half-period profiles

def fit_half_period_profile(coord, values, k0, theta, sem=None) -> HalfPeriodFit:
    """values ≃ c + a cos[2(k0 s + θ)] + b sin[2(k0 s + θ)] (least squares over the bins).

    `sem` (per bin) weights the fit; without it the residual scatter sets the errors.
    """
    coord = as_1d("coord", coord)
    values = as_1d("values", values)
    if coord.shape != values.shape:
        raise ValueError(f"coord and values must have the same length, got "
                         f"{coord.size} and {values.size}")
    if coord.size < 5:
        raise ValueError(f"coord: need at least 5 profile bins for 3 parameters, got {coord.size}")
    arg = 2.0 * (k0 * coord + theta)
    design = np.column_stack([np.ones_like(coord), np.cos(arg), np.sin(arg)])
    if sem is None:
        coefficients, cov, _ = _ols(design, values)
    else:
        weight = 1.0 / np.asarray(sem, dtype=float) ** 2
        normal = design.T @ (design * weight[:, None])
        cov = np.linalg.inv(normal)
        coefficients = cov @ design.T @ (weight * values)
    c, a, b = coefficients
    # signed amplitude relative to cos[2(k0 s + θ)]: a cos + b sin = R cos(arg + ψ), ψ ∈ (−π/2, π/2]
    sign = 1.0 if a >= 0 else -1.0
    R = float(np.hypot(a, b))
    psi = float(np.arctan(-b / a)) if a != 0 else float(np.pi / 2)
    grad_R = np.array([a, b]) / R
    grad_psi = np.array([b, -a]) / R**2
    cab = cov[1:, 1:]
    return HalfPeriodFit(
        amplitude=Estimate(sign * R, float(np.sqrt(grad_R @ cab @ grad_R))),
        phase_shift=Estimate(psi, float(np.sqrt(grad_psi @ cab @ grad_psi))),
        cos_coefficient=Estimate(float(a), float(np.sqrt(cov[1, 1]))),
        sin_coefficient=Estimate(float(b), float(np.sqrt(cov[2, 2]))),
        offset=Estimate(float(c), float(np.sqrt(cov[0, 0]))),
        k0=float(k0), theta=float(theta), window=(float(coord.min()), float(coord.max())),
        n_points=int(coord.size))


def amplitude_ratio(numerator: HalfPeriodFit, denominator: HalfPeriodFit) -> Estimate:
    """Ratio of the cos[2(k0 s + θ)] coefficients, errors added in quadrature (fits independent)."""
    a, b = numerator.cos_coefficient, denominator.cos_coefficient
    ratio = a.value / b.value
    return Estimate(float(ratio), float(abs(ratio) * np.hypot(a.sem / a.value, b.sem / b.value)))


def fit_density_temperature_profiles(coord, delta_n, delta_T, k0, theta,
                                     sem_n=None, sem_T=None) -> DensityTemperatureFit:
    """Half-period fits of δñ(s), δT̃(s) and the signed ratio δT̃/δñ."""
    density = fit_half_period_profile(coord, delta_n, k0, theta, sem_n)
    temperature = fit_half_period_profile(coord, delta_T, k0, theta, sem_T)
    return DensityTemperatureFit(density=density, temperature=temperature,
                                 ratio=amplitude_ratio(temperature, density))
