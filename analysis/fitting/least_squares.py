"""The one weighted-least-squares engine of the analysis: y ≈ A·c with weights w, solved by the
normal equations (AᵀWA) c = AᵀW y. Every linear fit goes through it: fits' block-mean lines,
the sweep's power law, the stiff-limit fit X0 + aκ (+ b/n_c) and the convergence grid's
extrapolation (which is that fit with the grid's weights).

Weights are 1/σ² when the points carry errors, or any relative weights (the covariance is then
scaled by the scatter, covariance(floor=None)). The unscaled covariance (AᵀWA)⁻¹ is the
coefficients' covariance when w = 1/σ² holds; Birge's rule (floor=1.0) widens it by the reduced
χ² when the points scatter more than their errors say.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class WeightedFit:
    coefficients: np.ndarray
    unscaled_covariance: np.ndarray   # (AᵀWA)⁻¹
    chi2: float                       # Σ w (y − A c)²
    dof: int                          # points − coefficients

    def covariance(self, floor: float | None = None) -> np.ndarray:
        """The covariance scaled by the reduced χ²: always with floor None (NaN without a
        degree of freedom), by max(floor, χ²/dof) otherwise (unscaled without one)."""
        if floor is None:
            scale = self.chi2 / self.dof if self.dof > 0 else np.nan
        else:
            scale = max(floor, self.chi2 / self.dof) if self.dof > 0 else 1.0
        return scale * self.unscaled_covariance


def _normal(design, weights):
    design = np.asarray(design, dtype=float)
    weights = np.asarray(weights, dtype=float)
    return design, weights, design.T @ (design * weights[:, None])


def weighted_least_squares(design, y, weights) -> WeightedFit:
    """The fit of y (n) on the columns of design (n × p) with weights (n)."""
    design, weights, normal = _normal(design, weights)
    y = np.asarray(y, dtype=float)
    coefficients = np.linalg.solve(normal, design.T @ (weights * y))
    residual = y - design @ coefficients
    return WeightedFit(coefficients=coefficients, unscaled_covariance=np.linalg.inv(normal),
                       chi2=float(np.sum(weights * residual**2)),
                       dof=int(len(y) - design.shape[1]))


def coefficient_map(design, weights) -> np.ndarray:
    """L (p × n) with coefficients = L @ y: the fit as a linear map of the data, for errors of
    any combination of the coefficients (the stiff limit's paired seeds)."""
    design, weights, normal = _normal(design, weights)
    return np.linalg.solve(normal, (design * weights[:, None]).T)
