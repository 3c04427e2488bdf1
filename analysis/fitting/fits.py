"""Block-mean fits along a time series: the straight line, the exponential law
T̄(τ) ≃ T_e exp(−rτ), and the tail E(t) ≃ B N^{6/d}/(t − t_e)²; the `Estimate` of every fit.

Pure numpy on plain arrays (no run-folder or theory imports), so every fit can be tested on
synthetic data with a planted answer. Each fit returns a small frozen dataclass holding
`Estimate`s (value and standard error) and the window of data it used. The other fit modules
build on this one and share its input checks: clock_fits (rates of the collision clock (t, τ)),
shear_fits (the shear state and its half-period profiles), growth_fits (the growth rates of the
shear modes' power).

Error model
-----------
Fits along a time series (exponential decays, the t^-2 tail, T̄ from the collision rate) face
correlated records. They use *block means*: the records in the window are cut into `n_blocks`
contiguous blocks, each block is replaced by its mean (x, y), and the straight line is fitted to
the block means with the standard error from their residual scatter (n_blocks - 2 degrees of
freedom). This is honest when the noise correlation length is short compared with a block
(checked in tests/test_fits.py for white and AR(1) noise: reported sem within 20% of the true
scatter). It is NOT honest for random-walk-like noise (an integrated fluctuating rate, a
cumulative clock such as t(τ) in the tail fit): then it underestimates (by ~2-3x for a pure
random walk with 8 blocks, measured). A residual-correlation diagnostic was tried and found too
weak at 8 blocks to flag it reliably, so none is reported.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from analysis.fitting.least_squares import weighted_least_squares

DEFAULT_N_BLOCKS = 8  # block means per time-series fit; >= 3 needed for a line plus a scatter


@dataclass(frozen=True)
class Estimate:
    """A measured number with its standard error."""

    value: float
    sem: float

    def deviation(self, reference: float) -> float:
        """(value - reference) in units of the standard error (nan if sem is 0 or not finite)."""
        if not np.isfinite(self.sem) or self.sem <= 0:
            return float("nan")
        return float((self.value - reference) / self.sem)

    def as_dict(self) -> dict:
        return {"value": float(self.value), "sem": float(self.sem)}


@dataclass(frozen=True)
class LinearFit:
    """y = intercept + slope * x fitted to block means; covariance of (intercept, slope)."""

    intercept: float
    slope: float
    covariance: np.ndarray
    window: tuple[float, float]
    n_points: int
    n_blocks: int

    @property
    def intercept_sem(self) -> float:
        return float(np.sqrt(self.covariance[0, 0]))

    @property
    def slope_sem(self) -> float:
        return float(np.sqrt(self.covariance[1, 1]))


@dataclass(frozen=True)
class ExponentialDecayFit:
    """y ≃ amplitude · exp(−rate · x) inside `window` (log-linear fit, block means)."""

    amplitude: Estimate
    rate: Estimate
    window: tuple[float, float]
    n_points: int
    n_blocks: int

    @property
    def T_e(self) -> Estimate:
        """For T̄(τ) ≃ T_e exp(−rτ) the amplitude is T_e."""
        return self.amplitude

    def evaluate(self, x):
        return self.amplitude.value * np.exp(-self.rate.value * np.asarray(x, dtype=float))


@dataclass(frozen=True)
class TailFit:
    """E(t) ≃ B N^{6/d} / (t − t_e)² inside `window`."""

    B: Estimate
    t_e: Estimate
    N: int
    d: int
    window: tuple[float, float]
    n_points: int
    n_blocks: int

    def evaluate(self, t):
        t = np.asarray(t, dtype=float)
        return self.B.value * self.N ** (6.0 / self.d) / (t - self.t_e.value) ** 2


# ------------------------------------------- input checks and windows (every fit module)

def as_1d(name: str, values) -> np.ndarray:
    array = np.asarray(values, dtype=float)
    if array.ndim != 1:
        raise ValueError(f"{name} must be a 1-D array, got shape {array.shape}")
    return array


def window_mask(x: np.ndarray, x_min: float | None, x_max: float | None, min_points: int,
                name: str = "x") -> np.ndarray:
    """Boolean mask of x_min <= x <= x_max; clear errors for empty or too small windows."""
    lo = -np.inf if x_min is None else float(x_min)
    hi = np.inf if x_max is None else float(x_max)
    if lo >= hi:
        raise ValueError(f"window on {name}: min ({lo}) must be below max ({hi})")
    finite = np.isfinite(x)
    if finite.any() and (lo > np.nanmax(x) or hi < np.nanmin(x)):
        raise ValueError(f"window [{lo}, {hi}] on {name} lies outside the data range "
                         f"[{np.nanmin(x)}, {np.nanmax(x)}]")
    mask = finite & (x >= lo) & (x <= hi)
    count = int(mask.sum())
    if count < min_points:
        raise ValueError(f"window [{lo}, {hi}] on {name} holds {count} points; "
                         f"at least {min_points} are needed")
    return mask


def check_n_blocks(n_blocks: int) -> int:
    if int(n_blocks) != n_blocks or n_blocks < 3:
        raise ValueError(f"n_blocks must be an integer >= 3, got {n_blocks}")
    return int(n_blocks)


# ---------------------------------------------------------------- the line-fitting engine

def _weighted_line(x: np.ndarray, y: np.ndarray, weights: np.ndarray):
    """Weighted least squares y = a + b x; covariance scaled by the residual scatter."""
    fit = weighted_least_squares(np.column_stack([np.ones_like(x), x]), y,
                                 weights / weights.mean())
    return fit.coefficients, fit.covariance(floor=None)


def fit_line_block_means(x, y, x_min=None, x_max=None, n_blocks=DEFAULT_N_BLOCKS,
                         relative_noise=False) -> LinearFit:
    """Straight line through block means of (x, y) for x_min <= x <= x_max.

    With fewer points than blocks every point is its own block. `relative_noise=True` weights
    the block means by 1/ŷ² (noise proportional to the line itself, e.g. multiplicative noise
    on a quantity that was linearised).
    """
    x = as_1d("x", x)
    y = as_1d("y", y)
    if x.shape != y.shape:
        raise ValueError(f"x and y must have the same length, got {x.size} and {y.size}")
    n_blocks = check_n_blocks(n_blocks)
    mask = window_mask(x, x_min, x_max, min_points=3) & np.isfinite(y)
    if mask.sum() < 3:
        raise ValueError(f"window holds {int(mask.sum())} finite points; at least 3 are needed")
    xs, ys = x[mask], y[mask]
    order = np.argsort(xs)
    xs, ys = xs[order], ys[order]
    blocks = np.array_split(np.arange(xs.size), min(n_blocks, xs.size))
    xb = np.array([xs[b].mean() for b in blocks])
    yb = np.array([ys[b].mean() for b in blocks])
    if relative_noise:
        # two passes: weights from the data, then from the first line's prediction. (Equal
        # weights in the first pass let the largest y set the intercept: over a window where y
        # grows 1e13-fold, as E^(-1/2) in a late tail, the line then missed the first points
        # by 1e9.)
        coefficients, covariance = _weighted_line(xb, yb, 1.0 / yb**2)
        predicted = coefficients[0] + coefficients[1] * xb
        coefficients, covariance = _weighted_line(xb, yb, 1.0 / predicted**2)
    else:
        coefficients, covariance = _weighted_line(xb, yb, np.ones_like(xb))
    return LinearFit(intercept=float(coefficients[0]), slope=float(coefficients[1]),
                     covariance=covariance, window=(float(xs[0]), float(xs[-1])),
                     n_points=int(xs.size), n_blocks=len(blocks))


# ---------------------------------------------------------------- exponential laws

def fit_exponential_decay(x, y, x_min=None, x_max=None,
                          n_blocks=DEFAULT_N_BLOCKS) -> ExponentialDecayFit:
    """y ≃ amplitude · exp(−rate · x): line through block means of ln y versus x."""
    y = as_1d("y", y)
    if np.any(y[np.isfinite(y)] <= 0):
        raise ValueError("y must be positive for a log-linear fit")
    line = fit_line_block_means(x, np.log(y), x_min, x_max, n_blocks)
    log_amplitude = line.intercept
    amplitude = np.exp(log_amplitude)
    return ExponentialDecayFit(
        amplitude=Estimate(float(amplitude), float(amplitude * line.intercept_sem)),
        rate=Estimate(-line.slope, line.slope_sem),
        window=line.window, n_points=line.n_points, n_blocks=line.n_blocks)


def fit_temperature_decay(tau, T_bar, tau_min, tau_max=None,
                          n_blocks=DEFAULT_N_BLOCKS) -> ExponentialDecayFit:
    """T̄ ≃ T_e exp(−r τ) for tau_min <= τ <= tau_max → T_e (the amplitude) and r."""
    return fit_exponential_decay(tau, T_bar, tau_min, tau_max, n_blocks)


# ---------------------------------------------------------------- the t^-2 tail

def fit_tail(t, E, N, t_min, t_max=None, d=2, n_blocks=DEFAULT_N_BLOCKS) -> TailFit:
    """E(t) ≃ B N^{6/d}/(t − t_e)² for t >= t_min → B and t_e.

    E^{−1/2} = (t − t_e)/(B N^{6/d})^{1/2} is exactly linear in t: line through block means,
    weighted for relative (multiplicative) noise; errors by the delta method.
    """
    if int(N) != N or N < 2:
        raise ValueError(f"N must be an integer >= 2, got {N}")
    E = as_1d("E", E)
    if np.any(E[np.isfinite(E)] <= 0):
        raise ValueError("E must be positive")
    line = fit_line_block_means(t, E ** -0.5, t_min, t_max, n_blocks, relative_noise=True)
    a, s = line.intercept, line.slope
    if s <= 0:
        raise ValueError("E^(-1/2) does not grow with t in the window: no t^-2 tail to fit")
    scale = float(N) ** (6.0 / d)
    B = 1.0 / (s**2 * scale)
    t_e = -a / s
    grad_B = np.array([0.0, -2.0 * B / s])
    grad_te = np.array([-1.0 / s, a / s**2])
    cov = line.covariance
    return TailFit(B=Estimate(B, float(np.sqrt(grad_B @ cov @ grad_B))),
                   t_e=Estimate(t_e, float(np.sqrt(grad_te @ cov @ grad_te))),
                   N=int(N), d=int(d), window=line.window, n_points=line.n_points,
                   n_blocks=line.n_blocks)


# A deviation counts as resolved beyond this many standard errors (the report's readings).
RESOLVED_SEM = 3.0


def relative_distance(distance: dict, limit: dict) -> dict:
    """The distance over |X0| ({"mean", "sem"}, a fraction: 0.01 is 1 %); the error is the
    distance's over |X0| (X0's own error is a second-order part of it). NaN without a limit."""
    X0 = limit.get("mean")
    if not (isinstance(X0, (int, float)) and math.isfinite(X0) and X0 != 0):
        return {"mean": float("nan"), "sem": float("nan")}
    return {"mean": distance["mean"] / abs(X0), "sem": distance["sem"] / abs(X0)}
