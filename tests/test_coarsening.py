"""Tests of analysis/measure/coarsening.py: ξ from the transverse velocity structure factor of planted
flows with a known spectrum, ℓ from S(k) of planted clusters, the power-law exponents of
planted laws."""
import math

import numpy as np
import pytest

from analysis.measure import coarsening, fourier, structure
from conftest import homogeneous_gas, planted_clusters

PHI = 0.4


def jittered_lattice(side, rng, jitter=0.5):
    """side² disks on a square lattice at φ = 0.4, each moved by up to ±jitter σ."""
    L = math.sqrt(side ** 2 * math.pi / (4 * PHI))
    grid = (np.arange(side) + 0.5) * (L / side)
    lattice = np.stack(np.meshgrid(grid, grid, indexing="ij"), axis=-1).reshape(-1, 2)
    return lattice + rng.uniform(-jitter, jitter, lattice.shape), L


def planted_flow(spectrum, side=64, T=0.1, seed=3):
    """Positions on a jittered lattice; velocities = Maxwell noise at T plus, for every mode
    vector k (half plane) of the complete shells up to XI_K_CUT, a transverse wave
    ê⊥(k) a(k) cos(k·r + φ_k) with a(k)² = spectrum(|k|) and random phases. Returns the frame
    and the ξ the planted spectrum has by the module's definition: each wave puts N² a²/4 in
    |u⊥_k|², i.e. S⊥ − 1 = N a²/(4T) (the floor's normalisation cancels in ξ). The lattice is
    jittered by ±σ/2 (a stratified gas): an unjittered one beats against the σ/2 counts grid,
    and a uniform random gas couples every wave into every shell through its density noise."""
    rng = np.random.default_rng(seed)
    positions, L = jittered_lattice(side, rng)
    modes, _ = structure.shell_modes(L, coarsening.XI_K_CUT)
    k_vectors = fourier.wavevectors(modes, L)
    k = np.linalg.norm(k_vectors, axis=1)
    e_perp = np.column_stack([-k_vectors[:, 1], k_vectors[:, 0]]) / k[:, None]
    amplitude = np.sqrt(spectrum(k))
    phases = rng.uniform(0, 2 * np.pi, k.size)
    waves = np.cos(positions @ k_vectors.T + phases) * amplitude            # (N, M)
    velocities = rng.normal(0, math.sqrt(T), positions.shape) + waves @ e_perp
    xi = 2 * np.pi * np.sum(amplitude ** 2) / np.sum(k * amplitude ** 2)
    return positions, velocities, L, xi


@pytest.mark.parametrize("k_c", [0.15, 0.3])
def test_planted_spectrum_gives_its_correlation_length(k_c):
    # a(k)² = 0.04 exp(−(k/k_c)²). Tolerance 3%: the counts grid's cell-centre binning
    # lowers a wave's power by ≤ (kh)²/12 = 2% at k = 1σ⁻¹ (structure.py, h = σ/2), and the
    # thermal noise and the jitter's cross terms add ~1% (measured: 2.0% and 1.0% off).
    positions, velocities, L, xi = planted_flow(lambda k: 0.04 * np.exp(-(k / k_c) ** 2))
    measured = coarsening.velocity_correlation_length(positions, velocities, L)
    assert measured == pytest.approx(xi, rel=0.03)


def test_one_planted_shell_reads_its_wavelength():
    # only |n|² = 4 (k = 4π/L) carries a flow: ξ = 2π/k = L/2 (2%: binning and noise; 0.4%
    # measured)
    positions, velocities, L, xi = planted_flow(
        lambda k: np.where(np.isclose(k, 4 * np.pi / 89.67, rtol=1e-3), 0.09, 0.0))
    assert xi == pytest.approx(L / 2, rel=1e-3)
    assert coarsening.velocity_correlation_length(positions, velocities, L) == \
        pytest.approx(L / 2, rel=0.02)


def test_a_gas_without_flow_reads_one_and_no_length():
    # uncorrelated velocities: S⊥ = 1 in every shell on average (each shell mean of M
    # exponentials: within 4 S/√M of 1); the excess has no sign, so ξ is undefined or noise
    gas = homogeneous_gas(N=4096, seed=4)
    s_perp = coarsening.transverse_structure_factor(gas.positions, gas.velocities, gas.L)
    assert np.all(np.abs(s_perp.S - 1) < 4 / np.sqrt(s_perp.n_modes))
    assert abs(np.sum(s_perp.n_modes * (s_perp.S - 1))) < 4 * math.sqrt(s_perp.n_modes.sum())


def test_density_length_of_planted_clusters_is_their_spacing_scale():
    # 4 clusters on a lattice of spacing L/2: ℓ rises well above the homogeneous gas's floor
    # 3π/k_cut (structure.py; 20%: the floor's S ≈ 1 only on average) but stays below L/2: the
    # first moment also weighs the clusters' own size (10σ) and the flat S up to k_cut
    state = planted_clusters()
    ell = coarsening.density_length(state.positions, state.L)
    floor = coarsening.density_length(homogeneous_gas().positions, homogeneous_gas().L)
    assert floor == pytest.approx(3 * math.pi / structure.COARSENING_K_CUT, rel=0.2)
    assert 1.2 * floor < ell < state.L / 2


def test_length_history_per_frame():
    from types import SimpleNamespace
    positions, velocities, L, xi = planted_flow(lambda k: 0.04 * np.exp(-(k / 0.2) ** 2))
    frames = [SimpleNamespace(positions=positions, velocities=velocities, box_length=L,
                              tau=float(tau), t=2.0 * tau) for tau in (1, 2)]
    history = coarsening.length_history(frames)
    assert history["tau"] == [1.0, 2.0] and history["t"] == [2.0, 4.0]
    assert history["xi"] == pytest.approx([xi, xi], rel=0.03)
    assert len(history["ell"]) == 2 and all(e > 0 for e in history["ell"])
    with pytest.raises(ValueError, match="frames"):
        coarsening.length_history([])



def test_length_history_writes_an_undefined_length_as_null(monkeypatch):
    # ξ undefined (no coherent flow) is JSON null in analysis.json, not NaN
    from types import SimpleNamespace
    gas = homogeneous_gas()
    monkeypatch.setattr(coarsening, "velocity_correlation_length", lambda *a, **k: math.nan)
    frame = SimpleNamespace(positions=gas.positions, velocities=gas.velocities,
                            box_length=gas.L, tau=1.0, t=1.0)
    assert coarsening.length_history([frame])["xi"] == [None]


def test_a_gas_without_thermal_motion_is_refused():
    gas = homogeneous_gas()
    with pytest.raises(ValueError, match="thermal"):
        coarsening.transverse_structure_factor(gas.positions, np.ones_like(gas.velocities),
                                               gas.L)


@pytest.mark.parametrize("p", [0.5, -1.0, -1.5])
def test_exact_power_law_is_recovered(p):
    x = np.geomspace(100, 1000, 19)
    estimate, window = coarsening.power_law_exponent(x, 3.0 * x ** p, x_min=200)
    assert estimate.value == pytest.approx(p, abs=1e-12)
    assert window[0] >= 200 and window[1] == pytest.approx(1000)


def test_noisy_power_law_within_its_error():
    # 5% lognormal noise on ξ ∝ τ^½ at 40 dumps, 20 planted sets: the exponent within 6 sem in
    # each (the sem has the 6 degrees of freedom of 8 block means: 6 is Student's 0.1%
    # two-sided point, 5.96), and the mean of the 20 within 3 of its own standard error of 0.5
    rng = np.random.default_rng(8)
    x = np.geomspace(50, 2000, 40)
    values = []
    for _ in range(20):
        y = x ** 0.5 * np.exp(rng.normal(0, 0.05, x.size))
        estimate, _ = coarsening.power_law_exponent(x, y)
        assert abs(estimate.value - 0.5) < 6 * estimate.sem
        values.append(estimate.value)
    assert abs(np.mean(values) - 0.5) < 3 * np.std(values, ddof=1) / math.sqrt(len(values))


def test_power_law_leaves_out_undefined_records_and_refuses_too_few():
    x = np.array([1.0, 2.0, 4.0, 8.0, 16.0])
    y = np.array([np.nan, 2.0, 4.0, -1.0, 16.0])
    estimate, window = coarsening.power_law_exponent(x, y)
    assert estimate.value == pytest.approx(1.0) and window == [2.0, 16.0]
    with pytest.raises(ValueError, match="at least 3"):
        coarsening.power_law_exponent(x[:2], y[:2])
    with pytest.raises(ValueError, match="same length"):
        coarsening.power_law_exponent(x, y[:3])


def test_every_exponent_has_a_variable_and_a_stated_prediction():
    for key, (variable, value, text) in coarsening.PREDICTIONS.items():
        assert variable in ("tau", "t") and (value is None or value > 0) and len(text) > 20
    assert coarsening.EXPONENT_KEYS == tuple(coarsening.PREDICTIONS)


def test_bad_velocities_are_refused():
    gas = homogeneous_gas()
    with pytest.raises(ValueError, match="velocities"):
        coarsening.transverse_structure_factor(gas.positions, gas.velocities[:10], gas.L)
