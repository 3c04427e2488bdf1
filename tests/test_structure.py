"""Tests of analysis/measure/structure.py on synthetic states: an ideal homogeneous gas (S(k) = 1,
cluster fraction ≈ 0), planted dense clusters (S(k) peaked at their spacing, the planted cluster
fraction), a planted shear flow on a uniform lattice (density uniform), a planted growing
density wave (its growth rate)."""
import math
from types import SimpleNamespace

import numpy as np
import pytest
from numpy.testing import assert_allclose

from analysis.measure import fourier, structure
from conftest import homogeneous_gas, planted_clusters


# ---------------------------------------------------------------- S(k)
def test_gridded_density_modes_match_the_particle_sums():
    # coherent part: the cell window sinc² ≥ 1 − (kh)²/12 (h = σ/2); incoherent part: each
    # disk's phase error has |k|h/√12 rms, so |Δn_k| ~ (N)^½ |k| h/√12; 5× that bounds it
    state = planted_clusters()
    modes = fourier.mode_numbers(4)
    exact = fourier.particle_modes(state.positions, np.ones(len(state.positions)), state.L, modes)
    gridded = structure.density_modes(state.positions, state.L, modes, method="grid")
    k = np.linalg.norm(fourier.wavevectors(modes, state.L), axis=1)
    h = state.L / structure.counts_grid_side(state.L, modes)
    bound = np.abs(exact) * (k * h) ** 2 / 12 + 5 * np.sqrt(len(state.positions)) * k * h / 12 ** 0.5
    assert np.all(np.abs(gridded - exact) < bound)


def test_density_modes_are_direct_sums_below_the_crossover_and_gridded_above(monkeypatch):
    state = planted_clusters()
    x, L = state.positions, state.L
    more = fourier.mode_numbers(4)                    # 40 modes x 1296 disks: above
    few = more[:1]                                    # 1 mode x 1296 disks: below
    assert len(x) * len(few) <= structure.DIRECT_SUM_MAX_TERMS < len(x) * len(more)
    exact = fourier.particle_modes(x, np.ones(len(x)), L, few)
    np.testing.assert_array_equal(structure.density_modes(x, L, few), exact)
    assert_allclose(structure.density_modes(x, L, more),
                    structure.density_modes(x, L, more, method="grid"), rtol=0, atol=0)
    # S(k) by either method, shell by shell, within the gridded test's bound carried to
    # |n_k|²/N: the window 2(kh)²/12 of S, and 5x the noise 2 S^½ kh/√12 per mode over √M
    direct = structure.structure_factor(x, L, method="direct")
    grid = structure.structure_factor(x, L, method="grid")
    kh = direct.k * L / structure.counts_grid_side(L, structure.shell_modes(L)[0])
    bound = direct.S * kh ** 2 / 6 + 10 * np.sqrt(direct.S) * kh / np.sqrt(12 * direct.n_modes)
    assert np.all(np.abs(grid.S - direct.S) < bound)
    with pytest.raises(ValueError, match="method must be auto, direct or grid"):
        structure.density_modes(x, L, few, method="fast")


def test_structure_factor_plans_no_fftw_and_either_backend_agrees(monkeypatch):
    # S(k) runs on numpy.fft by default (S_K_BACKEND: planning the fine counts grid costs more
    # than pyfftw saves there); the pyfftw backend gives the same S to round-off (1e-12 relative:
    # one transform of integer counts, a few 1e-16 per mode)
    state = planted_clusters()
    pyfftw_sk = structure.structure_factor(state.positions, state.L, backend="pyfftw")

    def refuse(*args):
        raise AssertionError("S(k) planned an FFTW transform by default")

    monkeypatch.setattr(fourier, "_plan_rfft2", refuse)
    monkeypatch.setattr(fourier, "_plans", {})
    numpy_sk = structure.structure_factor(state.positions, state.L)
    assert_allclose(numpy_sk.S, pyfftw_sk.S, rtol=1e-12)


def test_ideal_gas_structure_factor_is_one():
    # Σ_s M_s S_s / N_modes is the mean of M exponential variables of mean 1: sd M^−½
    gas = homogeneous_gas(N=1296)
    sk = structure.structure_factor(gas.positions, gas.L)
    M = sk.n_modes.sum()
    assert abs(np.sum(sk.n_modes * sk.S) / M - 1.0) < 3.0 / math.sqrt(M)
    assert_allclose(sk.S_sem, sk.S / np.sqrt(sk.n_modes))
    # each shell's M|n_k|²/N sum is Gamma(M, 1): none of the shells beyond its 1e-4 tails
    from scipy.stats import gamma
    p = gamma.cdf(sk.S * sk.n_modes, sk.n_modes)
    assert np.all((p > 1e-4) & (p < 1 - 1e-4))
    assert_allclose(sk.k, 2 * np.pi * np.sqrt(sk.shell) / gas.L)
    assert sk.k[0] == pytest.approx(2 * np.pi / gas.L) and np.all(np.diff(sk.k) > 0)


def test_planted_clusters_peak_at_their_spacing():
    # 4 clusters on a lattice of spacing L/2: S peaks at k = 2π/(L/2), shell 2, where the
    # lattice sum gives S ≈ N f_c² W² (f_c = 112/1296, W the square cluster's form factor)
    state = planted_clusters()
    sk = structure.structure_factor(state.positions, state.L)
    assert sk.peak_k == pytest.approx(2 * np.pi / state.planted["spacing"], rel=1e-9)
    assert sk.S.max() > 5.0


def test_coarsening_length_of_flat_and_clustered_S():
    # flat S: 2π over the mode-weighted mean |k| below k_cut, exactly
    gas = homogeneous_gas(N=1296)
    sk = structure.structure_factor(gas.positions, gas.L)
    flat = structure.StructureFactor(sk.k, np.ones_like(sk.S), sk.S_sem, sk.n_modes, sk.shell,
                                     sk.N, sk.L)
    use = sk.k <= structure.COARSENING_K_CUT
    assert structure.coarsening_length(flat) == pytest.approx(
        2 * np.pi * sk.n_modes[use].sum() / np.sum(sk.n_modes[use] * sk.k[use]))
    # clusters at spacing L/2 read longer than the homogeneous gas, below the box
    clustered = structure.coarsening_length(
        structure.structure_factor(*(lambda s: (s.positions, s.L))(planted_clusters())))
    assert structure.coarsening_length(sk) < clustered < gas.L
    with pytest.raises(ValueError, match="k_cut"):
        structure.coarsening_length(sk, k_cut=0.01)


@pytest.mark.parametrize("kwargs, name", [({"k_max": 0.01}, "k_max"), ({"k_max": -1}, "k_max"),
                                          ({"L": 0.0}, "L")])
def test_structure_factor_bad_input(kwargs, name):
    gas = homogeneous_gas(N=100)
    args = {"positions": gas.positions, "L": gas.L, **kwargs}
    with pytest.raises(ValueError, match=name):
        structure.structure_factor(**args)


# ---------------------------------------------------------------- cells and clusters
@pytest.mark.parametrize("mean_count", [0.7, 6.25, 40.0, 400.0])
def test_poisson_fraction_moments_match_the_pmf_by_recursion(mean_count):
    # an independent pmf: p_0 = e^-μ, p_k = p_(k-1) μ/k, summed over every k (the tail beyond
    # t + 20√μ + 50 is below 1e-30 of the sum); the closed form agrees to round-off (1e-10 relative)
    threshold = int(math.floor(mean_count + 3 * math.sqrt(mean_count))) + 1
    n_cells, N = 64, 64 * mean_count
    p, first, second = math.exp(-mean_count), 0.0, 0.0
    for k in range(1, int(mean_count + 40 * math.sqrt(mean_count) + 100)):
        p *= mean_count / k
        if k >= threshold:
            first, second = first + k * p, second + k * k * p
    mean, sd = structure._poisson_fraction_moments(mean_count, threshold, n_cells, N)
    assert mean == pytest.approx(n_cells * first / N, rel=1e-10)
    assert sd == pytest.approx(math.sqrt(n_cells * (second - first ** 2)) / N, rel=1e-10)


def test_ideal_gas_cluster_fraction_is_its_poisson_expectation():
    # 40 gases of N = 1296: the mean cluster fraction matches the Poisson-cell expectation
    # within 3 standard errors (cells are not quite independent: N is fixed, a 1% effect)
    fractions = []
    for seed in range(40):
        gas = homogeneous_gas(N=1296, seed=200 + seed)
        c = structure.cluster_measure(gas.positions, gas.L)
        fractions.append(c.cluster_fraction)
    fractions = np.array(fractions)
    assert c.cells_per_side == 10 and c.threshold_count == 24
    assert abs(fractions.mean() - c.homogeneous_fraction_mean) < \
        3 * c.homogeneous_fraction_sd / math.sqrt(fractions.size)
    assert c.homogeneous_fraction_mean < 0.01
    assert abs(c.density_contrast / c.homogeneous_contrast - 1) < 3 * math.sqrt(0.5 / 99)


def test_planted_clusters_fraction_as_planted():
    # every cluster cell (28 disks) is above the threshold (24); gas cells (Poisson 12.3) add
    # disks only when they fluctuate over it, which the homogeneous mean + 3 sd bounds
    state = planted_clusters()
    c = structure.cluster_measure(state.positions, state.L)
    planted = state.planted["cluster_fraction"]
    assert c.cell_side == pytest.approx(state.planted["cell_side"])
    assert planted <= c.cluster_fraction <= planted + c.homogeneous_fraction_mean \
        + 3 * c.homogeneous_fraction_sd
    centres, pdf = c.pdf(bins=18)
    assert np.sum(pdf) * (centres[1] - centres[0]) == pytest.approx(1.0)
    assert pdf[centres > c.phi_threshold].sum() > 0


def test_planted_shear_has_uniform_density(synthetic_run):
    # jittered lattice: every coarse cell holds its area's share; S(k) far below 1 at small k
    frame = synthetic_run.frames[-1]
    c = structure.cluster_measure(frame["positions"], synthetic_run.L)
    assert c.cluster_fraction == 0.0
    assert c.density_contrast < c.homogeneous_contrast
    sk = structure.structure_factor(frame["positions"], synthetic_run.L, k_max=0.8)
    assert np.all(sk.S < 1.0 - 3.0 * sk.S_sem)


def test_cluster_measure_bad_input():
    gas = homogeneous_gas(N=100)
    with pytest.raises(ValueError, match="cell_side"):
        structure.cluster_measure(gas.positions, gas.L, cell_side=2 * gas.L)
    with pytest.raises(ValueError, match="z"):
        structure.cluster_measure(gas.positions, gas.L, z=0)


# ---------------------------------------------------------------- growth of density modes
def _growing_wave_frames(z, taus, side=100, eps0=0.05, seed=3):
    """Density 1 + ε(τ) cos(k0 x), ε = ε0 e^{zτ}: a jittered side × side lattice mapped through
    the inverse of the x-distribution (so the sampling noise is far below Poisson's)."""
    rng = np.random.default_rng(seed)
    N = side * side
    L = math.sqrt(N * math.pi / (4 * 0.4))
    k0 = 2 * math.pi / L
    frames = []
    for tau in taus:
        eps = eps0 * math.exp(z * tau)
        u = (np.arange(N) % side + 0.5 + rng.uniform(-0.1, 0.1, N)) * (L / side)
        y = (np.arange(N) // side + 0.5 + rng.uniform(-0.1, 0.1, N)) * (L / side)
        x = u.copy()
        for _ in range(30):   # Newton on F(x) = x + (ε/k0) sin(k0 x) = u
            x -= (x + eps / k0 * np.sin(k0 * x) - u) / (1 + eps * np.cos(k0 * x))
        frames.append(SimpleNamespace(tau=tau, positions=np.column_stack([x, y]), box_length=L))
    return frames


def test_density_growth_rate_of_a_planted_wave():
    # the first shell (modes (1,0), (0,1)): S = (N ε²/4 + s)/2, s the lattice's small floor, so
    # S/S(0) = 1 + β g(τ; z) with β = 2z(Nε0²/4)/(Nε0²/4 + s): the model exactly while s is
    # constant. The fit's z within 3 of its sem (from the scatter), the sem below 1% of z
    z = 0.08
    taus = np.linspace(0.0, 20.0, 11)
    tau, k, S, S_sem = structure.density_mode_history(_growing_wave_frames(z, taus), n_shells=2)
    assert_allclose(tau, taus)
    assert k[0] == pytest.approx(2 * math.pi / _growing_wave_frames(z, [0])[0].box_length)
    # no sems: the planted wave is coherent, not the Gaussian field S_sem assumes
    rates = structure.density_growth_rates(tau, S[:, :1])
    assert rates[0].sem < 0.01 * z
    assert abs(rates[0].value - z) < 3 * rates[0].sem


def test_density_growth_stops_at_the_linear_limit():
    # the shell's rms δñ = 2(S/N)^½ is ε/√2 here (one of its two modes carries the wave):
    # ε0 = 0.25 e^{0.08τ} passes 0.2 at τ = 1.6, so with N given only τ = 0 is linear, too
    # few for a rate (NaN); without N every frame is used (ε ≤ 0.56 < 1 by τ = 10)
    taus = np.linspace(0.0, 10.0, 11)
    frames = _growing_wave_frames(0.08, taus, eps0=0.25)
    tau, k, S, _ = structure.density_mode_history(frames, n_shells=1)
    N = len(frames[0].positions)
    assert math.isnan(structure.density_growth_rates(tau, S, N=N)[0].value)
    assert abs(structure.density_growth_rates(tau, S)[0].value - 0.08) < 0.005
    # tau_min drops the early frames
    late = structure.density_growth_rates(tau, S, tau_min=5.0)[0]
    assert abs(late.value - 0.08) < 3 * late.sem + 1e-3
    with pytest.raises(ValueError, match="N must be"):
        structure.density_growth_rates(tau, S, N=1.5)
