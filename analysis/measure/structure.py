"""Clustering measurements of one 2D frame (or a few): the density structure factor S(k), a
coarsening length, the density PDF of coarse cells, the fraction of disks in dense clusters,
and density-mode powers over time for growth rates against the theory's heat mode z_H(k).

Conventions (analysis/measure/fourier.py): n_k = Σ_j e^{−ik·r_j} at allowed k = 2π(n_x, n_y)/L, one of
each ± pair.

* S(k) = ⟨|n_k|²⟩/N over the mode vectors of one shell, the allowed k of equal |n|² (so each
  shell's k is exact: 2 or 4 vectors in the half plane at |n|² = 1, 2, 4, …, 8 at 25, …; rebin
  for a smoother plot), up to |n| = n_max = ⌊k_max L/2π⌋ only (complete shells). n_k is read off
  a transform (numpy.fft, S_K_BACKEND) of the particle counts on a fine grid (GRID_CELL_SIDE):
  each disk moved to its cell's centre keeps |e^{−ik·r}| = 1, so an uncorrelated (ideal) gas
  reads S = 1 exactly on average at every k, and a coherent density wave loses the factor
  sinc²(k_x h/2)sinc²(k_y h/2) ≥ 1 − (kh)²/12: 0.2% at k = 0.5σ⁻¹, 1.9% at k = 1.5σ⁻¹
  (h = σ/2). The sem of a shell is that of a Gaussian random field, S/√M for M mode vectors
  (each |n_k|²/N exponential with mean S).
  A dense homogeneous hard-disk gas has S(k → 0) = T/(∂p/∂n)_T ≈ 0.15 at φ = 0.4, not 1.
* Coarsening length ℓ = 2π/k1, k1 = Σ M_s k_s S_s / Σ M_s S_s over the shells with k_s ≤ k_cut
  (the first moment of S at small k, default k_cut = COARSENING_K_CUT = 1σ⁻¹, below the liquid
  structure, above k*_H). For a flat S it reads the cutoff's value, 2π over the mean |k| of the
  modes below k_cut (3π/k_cut = 9.4σ at k_cut = 1σ⁻¹ for L ≫ 1/k_cut); it grows above that only once the
  small-k shells rise above the background, i.e. it measures clusters, not the homogeneous gas.
* Cells for the PDF and the clusters: side ≈ CLUSTER_CELL_SIDE = 5σ (L/round(L/5σ)): ~13 disks
  per cell at φ = 0.4, so that one disk changes φ_cell by 0.03 only.
* Cluster rule: a cell is dense when its count exceeds the homogeneous mean by z = 3 Poisson
  standard deviations, N_c > N̄_c + 3 N̄_c^½ (N_c ≥ 24, φ_cell ≳ 0.75, at φ = 0.4 with 5σ cells), and the
  cluster fraction is the fraction of disks in dense cells. The Poisson (ideal-gas) spread is an
  upper bound for a homogeneous dense gas, whose S(k) < 1 at these wavelengths, so the
  homogeneous expectation and spread of that fraction computed for Poisson cells
  (``homogeneous_fraction_mean``, ``_sd``) bound a real homogeneous gas's from above.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from analysis.fitting import fits, growth_fits
from analysis.measure import fourier
from analysis.measure.fields import CoarseGrainedFields
from physics.contracts import positions_in_box
from physics.gas import unit_ball_volume

GRID_CELL_SIDE = 0.5        # σ: the counts grid of S(k) (the coherent bias above)
DEFAULT_K_MAX = 1.5         # σ⁻¹: S(k) up to here by default (clusters live at k ≲ k*_H < 0.5)
COARSENING_K_CUT = 1.0      # σ⁻¹
CLUSTER_CELL_SIDE = 5.0     # σ
CLUSTER_Z = 3.0             # Poisson standard deviations above the mean for a dense cell
# The counts grid's transform is a small part of S(k) (binning the disks dominates), and
# FFTW_MEASURE's plan of a 178² or 561² grid costs more than all the frames of a run save:
# numpy.fft here (benchmarks/bench_fft.py, docs/performance.md §7).
S_K_BACKEND = "numpy"
# Below this many terms (disks × modes) n_k is the exact particle sum, above it the counts
# grid: the grid costs ~4e-4–9e-4 s a frame at N <= 400 (binning and a >= 56² transform), the
# direct sum less up to 1.4e3 terms (S(k) of 100 disks) and, in 2 of 3 timings, more from
# 4.8e3 (200 disks; benchmarks/bench_analysis_scaling.py --crossover, docs/large-systems.md).
# On an idle machine the crossover lies between 4.8e3 (direct 1.3x faster, 0.2 ms a frame)
# and 2.2e4 terms (grid 2.6x faster): kept at 2000, where either costs < 1 ms a frame.
DIRECT_SUM_MAX_TERMS = 2000
DISK_AREA = unit_ball_volume(2) * 0.25   # π(σ/2)², σ = 1


@dataclass(frozen=True)
class StructureFactor:
    """S(k) of one frame in shells of |n| (module docstring)."""
    k: np.ndarray          # (n_shells,) |k| = 2π|n|/L of the shell (σ⁻¹)
    S: np.ndarray          # (n_shells,) ⟨|n_k|²⟩/N
    S_sem: np.ndarray      # (n_shells,) S/√M, the sampling error of a Gaussian random field
    n_modes: np.ndarray    # (n_shells,) M, mode vectors (half plane) per shell
    shell: np.ndarray      # (n_shells,) |n|² of the shell's mode vectors
    N: int
    L: float

    @property
    def peak_k(self) -> float:
        """k of the largest S (the shell nearest the dominant density wavelength)."""
        return float(self.k[int(np.argmax(self.S))])


@dataclass(frozen=True)
class ClusterMeasure:
    """Coarse-cell density statistics and the dense-cluster fraction of one frame."""
    cell_side: float
    cells_per_side: int
    phi_cells: np.ndarray            # (n, n) packing fraction of each cell
    mean_count: float                # N̄_c = N / n²
    threshold_count: int             # a cell is dense when N_c >= this
    phi_threshold: float             # the same in packing fraction
    cluster_fraction: float          # disks in dense cells / N
    density_contrast: float          # sd(N_c)/N̄_c
    homogeneous_contrast: float      # N̄_c^−½: the Poisson value (an upper bound, see module)
    homogeneous_fraction_mean: float  # E[cluster_fraction] for Poisson cells
    homogeneous_fraction_sd: float    # its standard deviation

    def pdf(self, bins=20, phi_range=(0.0, 0.9069)):
        """(centres, density) of the histogram of φ_cell, normalised to unit area."""
        density, edges = np.histogram(self.phi_cells.ravel(), bins=bins, range=phi_range,
                                      density=True)
        return 0.5 * (edges[1:] + edges[:-1]), density


# ---------------------------------------------------------------------- S(k)

def _positions_and_box(positions, L):
    # N >= 2: one disk has no structure (S(k) = 1 at every k, no pairs for a length)
    return positions_in_box(positions, L, n_min=2)


def _n_max(L, k_max):
    if not (np.isfinite(k_max) and k_max > 0):
        raise ValueError(f"k_max must be a finite wave number > 0 (σ⁻¹), got {k_max!r}")
    n_max = int(math.floor(k_max * L / (2.0 * math.pi)))
    if n_max < 1:
        raise ValueError(f"k_max = {k_max} is below the box's smallest wave number "
                         f"k0 = {2 * math.pi / L:.4g}: k_max must be >= k0")
    return n_max


def density_modes(positions, L, modes, backend=S_K_BACKEND, method="auto") -> np.ndarray:
    """(M,) n_k = Σ_j e^{−ik·r_j} for integer mode numbers (M, 2): method "direct" (the exact
    sum), "grid" (from the gridded counts, the bias of the module docstring) or "auto" (direct
    up to DIRECT_SUM_MAX_TERMS disks × modes, where it is the cheaper)."""
    positions, L = _positions_and_box(positions, L)
    modes = np.atleast_2d(np.asarray(modes))
    if method not in ("auto", "direct", "grid"):
        raise ValueError(f"method must be auto, direct or grid, got {method!r}")
    if method == "direct" or (method == "auto"
                              and len(positions) * len(modes) <= DIRECT_SUM_MAX_TERMS):
        return fourier.particle_modes(positions, np.ones(len(positions)), L, modes)
    n_grid = counts_grid_side(L, modes)
    counts = CoarseGrainedFields(n_grid).compute(positions, np.zeros_like(positions), L).counts
    fft = fourier.grid_fft(n_grid, 1, backend).compute(counts.astype(np.float64))
    return fft.modes(modes, L)[:, 0]


def counts_grid_side(L, modes) -> int:
    """Cells per side of the counts grid: GRID_CELL_SIDE, and fine enough not to alias modes."""
    return max(2 * int(np.abs(modes).max()) + 2, int(math.ceil(L / GRID_CELL_SIDE)))


def shell_modes(L, k_max=DEFAULT_K_MAX):
    """(modes (M, 2), |n|² of each) of the complete shells up to k_max: those S(k) reads."""
    n_max = _n_max(L, k_max)
    modes = fourier.mode_numbers(n_max)
    shell_of_mode = (modes ** 2).sum(axis=1)
    keep = shell_of_mode <= n_max ** 2
    return modes[keep], shell_of_mode[keep]


def structure_factor(positions, L, k_max=DEFAULT_K_MAX, backend=S_K_BACKEND,
                     method="auto") -> StructureFactor:
    """S(k) of one frame in shells of |n| up to k_max (module docstring; method: density_modes)."""
    positions, L = _positions_and_box(positions, L)
    modes, shell_of_mode = shell_modes(L, k_max)
    power = np.abs(density_modes(positions, L, modes, backend, method)) ** 2 / len(positions)
    shells, index, M = np.unique(shell_of_mode, return_inverse=True, return_counts=True)
    S = np.bincount(index, weights=power) / M
    k = 2.0 * np.pi * np.sqrt(shells) / L
    return StructureFactor(k=k, S=S, S_sem=S / np.sqrt(M), n_modes=M, shell=shells,
                           N=len(positions), L=L)


def coarsening_length(sk: StructureFactor, k_cut=COARSENING_K_CUT) -> float:
    """ℓ = 2π/k1, k1 the first moment of S over the shells with k ≤ k_cut (module docstring)."""
    if not (np.isfinite(k_cut) and k_cut > 0):
        raise ValueError(f"k_cut must be a finite wave number > 0 (σ⁻¹), got {k_cut!r}")
    use = sk.k <= k_cut
    if not np.any(use):
        raise ValueError(f"k_cut = {k_cut} is below the smallest shell k = {sk.k[0]:.4g}")
    weight = sk.n_modes[use] * sk.S[use]
    return float(2.0 * np.pi * weight.sum() / np.sum(weight * sk.k[use]))


# ---------------------------------------------------------------------- cells and clusters

def _poisson_fraction_moments(mean_count, threshold, n_cells, N):
    """Mean and sd of Σ_c N_c 1[N_c ≥ t]/N for n_cells independent Poisson(mean_count) cells."""
    # the pmf in closed form: scipy.stats' import alone costs an analysis process 0.5-1 s
    m = np.arange(threshold, int(threshold + 20 * math.sqrt(mean_count) + 50))
    log_factorial = np.array([math.lgamma(k + 1.0) for k in m])
    p = np.exp(m * math.log(mean_count) - mean_count - log_factorial)
    first, second = float(np.sum(m * p)), float(np.sum(m ** 2 * p))
    return n_cells * first / N, math.sqrt(max(n_cells * (second - first ** 2), 0.0)) / N


def cluster_measure(positions, L, cell_side=CLUSTER_CELL_SIDE, z=CLUSTER_Z) -> ClusterMeasure:
    """φ per coarse cell, the density contrast, and the fraction of disks in dense cells."""
    positions, L = _positions_and_box(positions, L)
    if not (np.isfinite(cell_side) and 0 < cell_side <= L):
        raise ValueError(f"cell_side must be a length in (0, L = {L:.4g}] (σ), got {cell_side!r}")
    if not (np.isfinite(z) and z > 0):
        raise ValueError(f"z (Poisson standard deviations) must be > 0, got {z!r}")
    fields = CoarseGrainedFields(cell_side=cell_side).compute(
        positions, np.zeros_like(positions), L)
    counts = fields.counts
    n_cells, N = counts.size, len(positions)
    mean_count = N / n_cells
    threshold = int(math.floor(mean_count + z * math.sqrt(mean_count))) + 1
    dense = counts >= threshold
    h = fields.cell_side
    hom_mean, hom_sd = _poisson_fraction_moments(mean_count, threshold, n_cells, N)
    return ClusterMeasure(cell_side=h, cells_per_side=fields.cells_per_side,
                          phi_cells=counts * DISK_AREA / h ** 2, mean_count=mean_count,
                          threshold_count=threshold, phi_threshold=threshold * DISK_AREA / h ** 2,
                          cluster_fraction=float(counts[dense].sum() / N),
                          density_contrast=float(counts.std() / mean_count),
                          homogeneous_contrast=1.0 / math.sqrt(mean_count),
                          homogeneous_fraction_mean=hom_mean, homogeneous_fraction_sd=hom_sd)


# ---------------------------------------------------------------------- growth of density modes

def density_mode_history(frames, n_shells=3, backend=S_K_BACKEND):
    """τ (F,), shell k (n_shells,) and S(k, τ) (F, n_shells) of the smallest shells of frames.

    frames: objects with .tau, .positions, .box_length (analysis.io.reading frames), one box.
    """
    if int(n_shells) != n_shells or n_shells < 1:
        raise ValueError(f"n_shells must be an integer >= 1, got {n_shells!r}")
    frames = list(frames)
    if not frames:
        raise ValueError("frames: need at least one frame")
    L = frames[0].box_length
    k_max = 2.0 * np.pi * (int(n_shells) + 1) / L    # |n| ≤ n_shells + 1 holds ≥ n_shells shells
    rows = [structure_factor(f.positions, L, k_max=k_max, backend=backend) for f in frames]
    k = rows[0].k[:n_shells]
    return (np.array([f.tau for f in frames]), k, np.array([r.S[:n_shells] for r in rows]),
            np.array([r.S_sem[:n_shells] for r in rows]))


LINEAR_DELTA_N = 0.2        # a density wave's amplitude δñ up to which it counts as linear


def density_growth_rates(tau, S, S_sem=None, N=None, tau_min=None, delta_n_max=LINEAR_DELTA_N,
                         z_bound=0.3):
    """z of each shell's density power S(k, τ)/S(k, τ_a) ≃ 1 + β g(τ − τ_a; z)
    (growth_fits.fit_noise_driven_growth: a linear mode driven by noise), over the linear stage:
    from the first frame with τ ≥ tau_min (τ_a: after the initial state's own relaxation; a
    lattice-like start has S ≪ 1 and first relaxes to the gas's level) while the mode's
    amplitude δñ = 2(S/N)^½ stays ≤ delta_n_max (N given; beyond it the wave saturates).
    |n_k|² grows as e^{2zτ}: z compares with Re z_H(k) (theory.dispersion_relations) where the
    heat mode dominates the density (k < k*_H). Returns a list of fits.Estimate, one per shell
    (NaN where fewer than 3 frames are left or the model does not fit)."""
    tau = np.asarray(tau, dtype=float)
    S = np.asarray(S, dtype=float)
    if S.ndim != 2 or S.shape[0] != tau.size or tau.size < 3:
        raise ValueError(f"S must have shape (len(tau) >= 3, n_shells), got {S.shape} with "
                         f"{tau.size} times")
    if N is not None and not (int(N) == N and N >= 2):
        raise ValueError(f"N must be an integer >= 2 (the frames' disks), got {N!r}")
    if not (np.isfinite(delta_n_max) and delta_n_max > 0):
        raise ValueError(f"delta_n_max must be an amplitude > 0, got {delta_n_max!r}")
    start = tau >= (-np.inf if tau_min is None else tau_min)
    rates = []
    for j in range(S.shape[1]):
        use = start.copy()
        if N is not None:
            over = np.flatnonzero(start & (2.0 * np.sqrt(S[:, j] / N) > delta_n_max))
            if over.size:
                use[over[0]:] = False          # the linear stage ends at the first excess
        if use.sum() < 3:
            nan = float("nan")
            rates.append(fits.Estimate(nan, nan))
            continue
        t, power = tau[use], S[use, j] / S[use, j][0]
        sem = None if S_sem is None else np.asarray(S_sem, dtype=float)[use, j] / S[use, j][0]
        z, _ = growth_fits.fit_noise_driven_growth(t - t[0], power, sem, z_bound=z_bound)
        rates.append(z)
    return rates
