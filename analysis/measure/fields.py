"""Coarse-grained hydrodynamic fields of a 2D particle configuration on a square cell grid.

Each particle goes to the cell holding it (nearest-cell binning); cell (i, j) covers
x ∈ [i h, (i+1) h), y ∈ [j h, (j+1) h), h = L / n. Arrays are indexed [i, j] (x first; use ``.T``
for ``imshow``). Per cell c with N_c particles:

* density     n_c = N_c / h²
* flow        u_c = Σ m v / Σ m (mean velocity; NaN in empty cells)
* temperature T_c = m Σ |v − u_c|² / (d (N_c − 1))   (NaN for N_c < 2)

The N_c − 1 (not N_c) is the degrees of freedom left after the cell's own mean is removed: with
N_c ≈ 2–4 disks per cell the plain mean would read T low by the factor (1 − 1/N_c), i.e. by
25–50 %. T̄ pools all cells the same way, T̄ = m Σ_j |v_j − u_c(j)|² / (d (N − N_occupied)),
which is unbiased for a gas at rest or in uniform flow at every cell size. It is the mean of T_c
weighted by N_c − 1, i.e. close to the density-weighted mean; that differs from the plain spatial
mean of T(r) only through the δn·δT correlation, second order in the fluctuation amplitudes.

Cell size (see ``T_bar_versus_cell_size`` and tests/test_fields.py): a flow gradient inside a
cell is read as heat. For a shear flow u_x = A cos(k0 y) on cells aligned with the wave the bias
is exactly  ΔT = m A² (1 − sinc²(k0 h / 2)) / (2 d)  ≈ m A² k0² h² / (24 d)
(``shear_temperature_bias``). At the reference scene's late shear state (A = A0 v̄0, A0 = 2.51,
k0 = 0.224, so ΔT/T̄ ≈ A0² k0² h² / 24 = 0.013 h²) this is 5 % at h = 2σ and 10 % at h = 2.8σ,
while the statistical error of T̄ at N = 400 grows as the cells shrink (fewer degrees of
freedom N − N_occupied). Measured with ``T_bar_versus_cell_size`` on 300 synthetic N = 400
frames, L = 28.025, T = 1, uniform positions, shear with random phase: a Maxwell gas at rest
gives T̄ = 1 within 0.5 % at every h from 1σ to 14σ (sd 0.049 at h = 14σ, 0.063 at 2σ, 0.096 at 1σ); the shear state gives mean T̄ =
1.050 at h = 2σ (formula 1.053), 1.098 at 2.8σ (1.102), 1.013 at 1σ (1.013), and a root-mean-square
error of 0.099 (1σ), 0.086 (1.47σ), 0.079 (1.75σ), 0.084 (2σ), 0.095 (2.34σ), 0.115 (2.8σ). The
optimum is flat around 1.75–2σ; the default cell side is 2σ, its larger end, which gives ~2 disks
per cell at φ = 0.4 and 14 × 14 cells at N = 400 (readable flow arrows, fewer empty cells).
For the late-time T̄ the shear fit (analysis/fitting/shear_fits.py) removes the flow without this bias, and
takes the spatial mean of T(r) over strips along the gradient (docs/physics.md §3) instead of this
density-weighted one, which reads 5% low in the late shear state at N = 400.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from physics.contracts import DIMENSION, MASS, positions_in_box, requires_compute
from physics.gas import thermal_speed

DEFAULT_CELL_SIDE = 2.0   # σ; the reason is in the module docstring


@dataclass(frozen=True)
class Profile:
    """Density and temperature profiles along one axis, in n_bins strips."""
    axis: int               # 0: profile versus x, 1: versus y
    centers: np.ndarray     # (n_bins,) strip centres along the axis
    counts: np.ndarray      # (n_bins,) particles per strip
    delta_n: np.ndarray     # δñ = n/n̄ − 1
    delta_T: np.ndarray     # δT̃ = T/T̄ − 1 (NaN where a strip has too few particles)
    delta_n_sem: np.ndarray  # ideal-gas (Poisson) standard error of δñ (an upper bound for a dense gas)
    delta_T_sem: np.ndarray  # Maxwellian standard error of δT̃, sqrt(2 / (d · dof))
    T_bar: float            # the pooled T of the same strips, so Σ dof_s δT̃_s = 0


class CoarseGrainedFields:
    """n(r), u(r), T(r) on an n × n grid; freud style: parameters here, ``compute`` does the work.

    cells_per_side: grid size n; if None it is chosen per box as round(L / cell_side) (>= 1).
    """

    def __init__(self, cells_per_side=None, cell_side=DEFAULT_CELL_SIDE, mass=MASS):
        if cells_per_side is not None and (int(cells_per_side) != cells_per_side
                                           or cells_per_side < 1):
            raise ValueError(f"cells_per_side must be an integer >= 1 (or None), got {cells_per_side!r}")
        if not (np.isfinite(cell_side) and cell_side > 0):
            raise ValueError(f"cell_side must be a finite length > 0 (σ), got {cell_side!r}")
        if not (np.isfinite(mass) and mass > 0):
            raise ValueError(f"mass must be > 0, got {mass!r}")
        self._requested_cells = None if cells_per_side is None else int(cells_per_side)
        self._requested_side = float(cell_side)
        self.mass = float(mass)
        self._computed = False

    # ------------------------------------------------------------------ work
    def compute(self, positions, velocities, L):
        """Bin the particles and compute every field. Returns self."""
        positions, velocities, L = _validated(positions, velocities, L)
        n = self._requested_cells or max(1, int(round(L / self._requested_side)))
        h = L / n
        ij = _cell_indices(positions, n, L)
        cell = ij[:, 0] * n + ij[:, 1]
        counts = np.bincount(cell, minlength=n * n)
        mom = np.stack([np.bincount(cell, weights=velocities[:, c], minlength=n * n)
                        for c in range(DIMENSION)], axis=-1) * self.mass
        with np.errstate(invalid="ignore", divide="ignore"):
            flow = mom / (self.mass * counts[:, None])
        deviation = velocities - flow[cell]
        sq = np.bincount(cell, weights=np.einsum("ij,ij->i", deviation, deviation),
                         minlength=n * n) * self.mass
        dof = np.maximum(counts - 1, 0)
        with np.errstate(invalid="ignore", divide="ignore"):
            temperature = np.where(dof > 0, sq / (DIMENSION * dof), np.nan)
        self._n, self._h, self._L = n, h, L
        self._positions, self._velocities = positions, velocities
        self._cell = cell
        self._counts = counts.reshape(n, n)
        self._momentum = mom.reshape(n, n, DIMENSION)
        self._flow = flow.reshape(n, n, DIMENSION)
        self._temperature = temperature.reshape(n, n)
        self._dof = int(dof.sum())
        self._T_bar = sq.sum() / (DIMENSION * self._dof) if self._dof > 0 else np.nan
        self._computed = True
        return self

    # ------------------------------------------------------------------ results
    @property
    @requires_compute
    def cells_per_side(self) -> int:
        return self._n

    @property
    @requires_compute
    def cell_side(self) -> float:
        return self._h

    @property
    @requires_compute
    def box_length(self) -> float:
        return self._L

    @property
    @requires_compute
    def cell_centers(self) -> np.ndarray:
        """(n,) centre coordinate of the cells along x (and, the same, along y)."""
        return (np.arange(self._n) + 0.5) * self._h

    @property
    @requires_compute
    def counts(self) -> np.ndarray:
        return self._counts

    @property
    @requires_compute
    def density(self) -> np.ndarray:
        """(n, n) number density N_c / h²."""
        return self._counts / self._h**2

    @property
    @requires_compute
    def momentum(self) -> np.ndarray:
        """(n, n, 2) Σ m v per cell (not divided by the area; zero in empty cells)."""
        return self._momentum

    @property
    @requires_compute
    def flow(self) -> np.ndarray:
        """(n, n, 2) u = momentum / mass per cell; NaN in empty cells."""
        return self._flow

    @property
    @requires_compute
    def temperature(self) -> np.ndarray:
        """(n, n) T_c = m Σ|v − u_c|² / (d (N_c − 1)); NaN where N_c < 2."""
        return self._temperature

    @property
    @requires_compute
    def degrees_of_freedom(self) -> int:
        """N − N_occupied: the number of independent velocity deviations per component in T̄."""
        return self._dof

    @property
    @requires_compute
    def T_bar(self) -> float:
        """Pooled temperature with the cell flows removed (see module docstring)."""
        return float(self._T_bar)

    @property
    @requires_compute
    def T_bar_sem(self) -> float:
        """Standard error of T̄ for Maxwellian velocities: T̄ sqrt(2 / (d · dof))."""
        return float(self._T_bar * np.sqrt(2.0 / (DIMENSION * self._dof)))

    @property
    def v0_bar(self) -> float:
        """Thermal speed v̄0 = (2 T̄ / m)^½ (theory.thermal_speed)."""
        return float(thermal_speed(self.T_bar, self.mass))

    @property
    def scaled_flow(self) -> np.ndarray:
        """(n, n, 2) ũ = u / v̄0."""
        return self.flow / self.v0_bar

    @property
    @requires_compute
    def flow_at_particles(self) -> np.ndarray:
        """(N, 2) the flow of each particle's cell."""
        return self._flow.reshape(-1, DIMENSION)[self._cell]

    # ------------------------------------------------------------------ profiles
    @requires_compute
    def profile_along(self, axis, n_bins, particle_flow=None) -> Profile:
        """δñ and δT̃ versus one coordinate ('x'/0 or 'y'/1) in n_bins strips of the computed frame.

        The flow removed from each particle is, by default, the mean velocity of its strip: for a
        shear flow along the strips (u_x(y) with axis 'y') that removes the flow exactly, up to the
        within-strip gradient bias above with h = L / n_bins, at the cost of one degree of freedom
        per strip. Give ``particle_flow`` (N, 2) (e.g. a fitted A cos(k0 y + θ) evaluated at the
        particles) to remove that instead; then no degrees of freedom are used.
        """
        axis = _axis_index(axis)
        if int(n_bins) != n_bins or n_bins < 1:
            raise ValueError(f"n_bins must be an integer >= 1, got {n_bins!r}")
        n_bins = int(n_bins)
        L, N = self._L, len(self._positions)
        strip = np.minimum((self._positions[:, axis] * (n_bins / L)).astype(np.int64), n_bins - 1)
        counts = np.bincount(strip, minlength=n_bins)
        if particle_flow is None:
            sums = np.stack([np.bincount(strip, weights=self._velocities[:, c], minlength=n_bins)
                             for c in range(DIMENSION)], axis=-1)
            with np.errstate(invalid="ignore", divide="ignore"):
                u = (sums / counts[:, None])[strip]
            dof = np.maximum(counts - 1, 0)
        else:
            u = np.asarray(particle_flow, dtype=np.float64)
            if u.shape != self._velocities.shape:
                raise ValueError(f"particle_flow must have shape {self._velocities.shape}, got {u.shape}")
            dof = counts
        dev = self._velocities - u
        sq = np.bincount(strip, weights=np.einsum("ij,ij->i", dev, dev), minlength=n_bins) * self.mass
        T_bar = sq.sum() / (DIMENSION * dof.sum())
        with np.errstate(invalid="ignore", divide="ignore"):
            T = np.where(dof > 0, sq / (DIMENSION * dof), np.nan)
            mean_count = N / n_bins
            delta_T_sem = np.where(dof > 0, np.sqrt(2.0 / (DIMENSION * dof)), np.nan)
        return Profile(axis=axis, centers=(np.arange(n_bins) + 0.5) * (L / n_bins), counts=counts,
                       delta_n=counts / mean_count - 1.0,
                       delta_T=T / T_bar - 1.0,
                       delta_n_sem=np.full(n_bins, np.sqrt(1.0 / mean_count)),
                       delta_T_sem=delta_T_sem, T_bar=float(T_bar))


# ---------------------------------------------------------------------- cell-size study

def T_bar_versus_cell_size(positions, velocities, L, cells_list, mass=MASS) -> dict:
    """T̄ (and its Maxwellian standard error) for each grid size in cells_list.

    Returns {"cells_per_side", "cell_side", "T_bar", "T_bar_sem", "degrees_of_freedom"} as arrays.
    """
    cells = np.asarray(list(cells_list), dtype=np.int64)
    if cells.size == 0:
        raise ValueError("cells_list must hold at least one grid size")
    rows = [CoarseGrainedFields(int(n), mass=mass).compute(positions, velocities, L) for n in cells]
    return {"cells_per_side": cells,
            "cell_side": np.array([f.cell_side for f in rows]),
            "T_bar": np.array([f.T_bar for f in rows]),
            "T_bar_sem": np.array([f.T_bar_sem for f in rows]),
            "degrees_of_freedom": np.array([f.degrees_of_freedom for f in rows])}


def shear_temperature_bias(amplitude, k, cell_side, mass=MASS):
    """ΔT that cells of side h read from a shear flow A cos(k y) inside them (cells aligned with
    the wave, average over cells): m A² (1 − sinc²(k h/2)) / (2d) ≈ m A² k² h² / (24 d).

    Derivation: over a cell [y_c − h/2, y_c + h/2], <cos k y> = cos(k y_c) s with s = sinc(k h/2)
    and <cos² k y> = ½ + ½ cos(2 k y_c) sinc(k h); the variance averaged over y_c is (1 − s²)/2.
    The pooled T̄ uses the sample variance with N_c − 1, whose mean is this variance exactly.
    """
    half = 0.5 * np.asarray(k) * np.asarray(cell_side)
    s = np.sinc(half / np.pi)  # numpy's sinc is sin(πx)/(πx)
    return mass * np.asarray(amplitude) ** 2 * (1.0 - s**2) / (2.0 * DIMENSION)


# ---------------------------------------------------------------------- helpers

def _validated(positions, velocities, L):
    positions, L = positions_in_box(positions, L, n_min=1)   # cells of one disk are cells
    velocities = np.asarray(velocities, dtype=np.float64)
    if velocities.shape != positions.shape:
        raise ValueError(f"velocities must have the shape of positions {positions.shape}, "
                         f"got {velocities.shape}")
    if not np.all(np.isfinite(velocities)):
        raise ValueError("velocities must be finite")
    return positions, velocities, L


def _cell_indices(positions, n, L):
    return np.minimum((positions * (n / L)).astype(np.int64), n - 1)


def _axis_index(axis) -> int:
    names = {"x": 0, "y": 1, 0: 0, 1: 1}
    if axis not in names:
        raise ValueError(f"axis must be 'x', 'y', 0 or 1, got {axis!r}")
    return names[axis]
