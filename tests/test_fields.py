"""analysis/measure/fields.py: coarse-grained n, u, T and profiles on synthetic gases with planted fields.

Error model: velocities are Gaussian, so T̄ · (d · dof) / T is χ² with d · dof degrees of freedom
and SE(T̄) = T sqrt(2 / (d · dof)); a mean of N_s values of one velocity component has SE
sqrt(T / N_s). Every statistical check allows 3 standard errors (fixed seeds: deterministic).
"""

import numpy as np
import numpy.testing as npt
import pytest

from analysis.measure.fields import (DEFAULT_CELL_SIDE, CoarseGrainedFields,
                                     T_bar_versus_cell_size, shear_temperature_bias)
from analysis.models.theory import thermal_speed
from physics.contracts import DIMENSION

L = 28.025
K0 = 2 * np.pi / L
D = DIMENSION


def maxwell_gas(N, T, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(0, L, (N, 2)), rng.normal(0.0, np.sqrt(T), (N, 2)), rng


def test_maxwell_gas_T_bar_is_unbiased_at_every_cell_size():
    T = 0.37
    positions, velocities, _ = maxwell_gas(4000, T, seed=1)
    for n in (1, 5, 14, 40, 80):   # 4000 down to 0.6 disks per cell
        fields = CoarseGrainedFields(n).compute(positions, velocities, L)
        se = T * np.sqrt(2 / (D * fields.degrees_of_freedom))
        assert abs(fields.T_bar - T) < 3 * se, (n, fields.T_bar, se)
        npt.assert_allclose(fields.T_bar_sem, fields.T_bar * np.sqrt(2 / (D * fields.degrees_of_freedom)))
    npt.assert_allclose(fields.v0_bar, thermal_speed(fields.T_bar))


def test_cell_bookkeeping():
    positions, velocities, _ = maxwell_gas(400, 1.0, seed=2)
    fields = CoarseGrainedFields().compute(positions, velocities, L)
    n = int(round(L / DEFAULT_CELL_SIDE))
    assert fields.cells_per_side == n and fields.density.shape == (n, n)
    npt.assert_allclose(fields.density.sum() * fields.cell_side**2, 400)
    npt.assert_allclose(fields.momentum.sum(axis=(0, 1)), velocities.sum(axis=0), atol=1e-12)
    empty = fields.counts == 0
    assert np.all(np.isnan(fields.flow[empty])) and np.all(np.isfinite(fields.flow[~empty]))
    assert np.all(np.isnan(fields.temperature[fields.counts < 2]))
    assert fields.degrees_of_freedom == 400 - np.count_nonzero(~empty)
    # Each particle's cell flow is the mean of its cell: its deviations sum to zero per cell.
    npt.assert_allclose(fields.flow_at_particles[0], velocities[
        np.all(np.floor(positions / fields.cell_side) == np.floor(positions[0] / fields.cell_side),
               axis=1)].mean(axis=0))
    npt.assert_allclose(fields.cell_centers, (np.arange(n) + 0.5) * L / n)


def test_uniform_flow_is_removed_exactly():
    positions, velocities, _ = maxwell_gas(1000, 1.0, seed=3)
    U = np.array([12.5, -7.0])
    at_rest = CoarseGrainedFields(10).compute(positions, velocities, L)
    moving = CoarseGrainedFields(10).compute(positions, velocities + U, L)
    npt.assert_allclose(moving.T_bar, at_rest.T_bar, rtol=1e-12)
    npt.assert_allclose(moving.temperature, at_rest.temperature, rtol=1e-10)
    npt.assert_allclose(moving.flow, at_rest.flow + U, rtol=1e-12)


def shear_gas(N, T, A, theta, seed):
    positions, velocities, rng = maxwell_gas(N, T, seed)
    velocities[:, 0] += A * np.cos(K0 * positions[:, 1] + theta)
    return positions, velocities


def test_shear_flow_amplitude_and_gradient_bias():
    N, T, theta = 40000, 1.0, 0.6
    A = 2.51 * np.sqrt(2 * T)           # the reference scene's late shear, A0 v̄0
    positions, velocities = shear_gas(N, T, A, theta, seed=4)
    fields = CoarseGrainedFields().compute(positions, velocities, L)
    h, y = fields.cell_side, fields.cell_centers
    # Row means of u_x, projected on the planted wave: a cell row averages cos over its width,
    # so it reads A sinc(k0 h/2) (exact); SE of the projection is sqrt(2 T / N).
    row = fields.momentum[..., 0].sum(axis=0) / fields.counts.sum(axis=0)
    n = fields.cells_per_side
    a_cos = 2 / n * np.sum(row * np.cos(K0 * y + theta))
    a_sin = 2 / n * np.sum(row * np.sin(K0 * y + theta))
    expected = A * np.sinc(K0 * h / 2 / np.pi)
    se = np.sqrt(2 * T / N)
    assert abs(a_cos - expected) < 3 * se and abs(a_sin) < 3 * se
    assert abs(expected - A) > 3 * se   # the window is resolved: the test sees it
    # T̄ = T + the within-cell gradient bias (cells aligned with the wave, n per wavelength).
    bias = shear_temperature_bias(A, K0, h)
    se_T = T * np.sqrt(2 / (D * fields.degrees_of_freedom))
    assert abs(fields.T_bar - (T + bias)) < 3 * se_T
    assert bias > 10 * se_T             # ... and this bias is resolved too
    npt.assert_allclose(fields.scaled_flow, fields.flow / fields.v0_bar)


def test_shear_bias_formula_small_cell_limit():
    # 1 − sinc²(x) = x²/3 − 2x⁴/45 + …, x = k h / 2: the relative deviation from m A² k² h²/(24 d)
    # is −(k h)²/30 to leading order.
    A, k = 3.0, K0
    for h in (0.1, 0.5, 1.0, 2.0):
        leading = A**2 * k**2 * h**2 / (24 * D)
        npt.assert_allclose(shear_temperature_bias(A, k, h) / leading - 1, -(k * h) ** 2 / 30,
                            rtol=0.05, atol=1e-12)


def test_T_bar_versus_cell_size_follows_the_gradient_bias():
    N, T = 20000, 1.0
    A = 3.0
    positions, velocities = shear_gas(N, T, A, theta=2.0, seed=5)
    study = T_bar_versus_cell_size(positions, velocities, L, [4, 7, 14, 28])
    predicted = T + shear_temperature_bias(A, K0, study["cell_side"])
    se = T * np.sqrt(2 / (D * study["degrees_of_freedom"]))
    assert np.all(np.abs(study["T_bar"] - predicted) < 3 * se)
    assert np.all(np.diff(study["T_bar"]) < 0)   # smaller cells, less flow counted as heat
    npt.assert_allclose(study["cell_side"], L / np.array([4, 7, 14, 28]))


def planted_profile_gas(N, T, eps_n, eps_T, A, theta, seed):
    """n(y) ∝ 1 + eps_n cos(2(k0 y + θ)), T(y) = T (1 − eps_T cos(2(k0 y + θ))), u_x = A cos(k0 y + θ)."""
    rng = np.random.default_rng(seed)
    y = np.empty(0)
    while y.size < N:  # rejection sampling of the density profile
        trial = rng.uniform(0, L, 2 * N)
        keep = rng.uniform(0, 1 + eps_n, trial.size) < 1 + eps_n * np.cos(2 * (K0 * trial + theta))
        y = np.concatenate([y, trial[keep]])
    y = y[:N]
    positions = np.stack([rng.uniform(0, L, N), y], axis=1)
    T_local = T * (1 - eps_T * np.cos(2 * (K0 * y + theta)))
    velocities = rng.normal(size=(N, 2)) * np.sqrt(T_local)[:, None]
    flow = np.zeros((N, 2))
    flow[:, 0] = A * np.cos(K0 * y + theta)
    return positions, velocities + flow, flow


def project(profile, theta, n_bins):
    """Amplitude of cos(2(k0 y + θ)) in a binned profile, undoing the bin window sinc(k0 w)."""
    w = L / n_bins
    window = np.sinc(K0 * w / np.pi)
    basis = np.cos(2 * (K0 * profile.centers + theta))
    return (2 / n_bins * np.sum(profile.delta_n * basis) / window,
            2 / n_bins * np.sum(profile.delta_T * basis) / window, window)


def test_profile_along_recovers_planted_density_and_temperature():
    N, T, eps_n, eps_T, A, theta, n_bins = 40000, 1.0, 0.15, 0.2, 3.0, 0.4, 20
    positions, velocities, flow = planted_profile_gas(N, T, eps_n, eps_T, A, theta, seed=6)
    fields = CoarseGrainedFields().compute(positions, velocities, L)
    # (a) remove the planted flow itself: no gradient bias, no degrees of freedom used.
    prof = fields.profile_along("y", n_bins, particle_flow=flow)
    dn, dT, window = project(prof, theta, n_bins)
    se_n = np.sqrt(2 / n_bins) * prof.delta_n_sem[0] / window      # Poisson: uniform random x, y
    se_T = np.sqrt(2 / n_bins) * np.sqrt(2 / (D * N / n_bins)) / window
    assert abs(dn - eps_n) < 3 * se_n and abs(dT + eps_T) < 3 * se_T
    npt.assert_allclose(prof.counts.sum(), N)
    npt.assert_allclose(np.sum(prof.counts * prof.delta_T), 0, atol=1e-8 * N)
    # (b) default: strip means remove the flow; the within-strip gradient adds a uniform
    # ΔT = shear_temperature_bias(A, k0, w), which scales δT̃ by T / (T + ΔT).
    prof_b = fields.profile_along(1, n_bins)
    _, dT_b, _ = project(prof_b, theta, n_bins)
    shrink = T / (T + shear_temperature_bias(A, K0, L / n_bins))
    assert abs(dT_b + eps_T * shrink) < 3 * se_T
    npt.assert_allclose(prof_b.delta_n, prof.delta_n)
    assert prof_b.axis == 1 and prof_b.centers.shape == (n_bins,)


@pytest.mark.parametrize("kwargs, match", [({"cells_per_side": 0}, "cells_per_side"),
                                           ({"cells_per_side": 2.5}, "cells_per_side"),
                                           ({"cell_side": -1.0}, "cell_side"),
                                           ({"mass": 0.0}, "mass")])
def test_bad_parameters_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        CoarseGrainedFields(**kwargs)


def test_bad_inputs_are_refused():
    positions, velocities, _ = maxwell_gas(10, 1.0, seed=7)
    fields = CoarseGrainedFields(3)
    with pytest.raises(RuntimeError, match="compute"):
        fields.T_bar
    with pytest.raises(ValueError, match="positions"):
        fields.compute(positions[:, :1], velocities, L)
    with pytest.raises(ValueError, match="velocities"):
        fields.compute(positions, velocities[:5], L)
    with pytest.raises(ValueError, match="L"):
        fields.compute(positions, velocities, -1.0)
    fields.compute(positions, velocities, L)
    with pytest.raises(ValueError, match="axis"):
        fields.profile_along("z", 4)
    with pytest.raises(ValueError, match="n_bins"):
        fields.profile_along("x", 0)
    with pytest.raises(ValueError, match="particle_flow"):
        fields.profile_along("x", 4, particle_flow=np.zeros((3, 2)))
    with pytest.raises(ValueError, match="cells_list"):
        T_bar_versus_cell_size(positions, velocities, L, [])
