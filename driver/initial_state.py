"""Initial state of the freely cooling gas: non-overlapping disks, Maxwellian velocities.

Pure numpy, deterministic from the seed. The driver builds it on rank 0 and broadcasts it, so the
state is the same for any MPI rank count.

Positions (periodic square box [0, L)^2, L from N and phi):
* phi <= RSA_MAX_PHI: random sequential addition (batches of candidates tested with the cell
  list of driver/periodic_neighbours.py);
* above: a square lattice melted with hard-disk Monte Carlo sweeps (all disks move at once; a
  move is kept when the new position overlaps no current disk and no other kept move).
The square lattice caps phi below PHI_MAX_LATTICE(N) = pi N / (4 ceil(sqrt N)^2) (pi/4 for a
perfect square N); that is the limit `max_packing_fraction` reports and validation uses.

Velocities: Gaussian at T0, total momentum removed, then rescaled so that
E = (1/N) sum 1/2 v^2 = T0 exactly (d = 2, m = 1).

    state = InitialState(N=400, phi=0.4, seed=1).compute()
    state.positions  (N, 2)   state.velocities (N, 2)   state.box_length
"""

from __future__ import annotations

import math

import numpy as np

from driver.periodic_neighbours import cross_pairs, pairs
from physics.gas import box_length
from physics.units import DIAMETER, T0

RSA_MAX_PHI = 0.45    # above this random addition slows down sharply (its jamming limit is 0.547)
MC_SWEEPS = 200       # lattice melting: ~10 lattice spacings of mean displacement at phi = 0.6
MC_TARGET_ACCEPTANCE = 0.4


def max_packing_fraction(N: int) -> float:
    """Largest phi (exclusive) the lattice start can pack for N disks in a square box."""
    _check_N(N)
    side = math.ceil(math.sqrt(N))
    return math.pi * N / (4.0 * side * side)


def _check_N(N) -> None:
    if isinstance(N, bool) or not isinstance(N, (int, np.integer)) or N < 2:
        raise ValueError(f"N must be an integer >= 2 (number of disks), got {N!r}")


def check_packing(N: int, phi: float) -> None:
    """Refuse a packing fraction the initial-state builder cannot pack (ValueError)."""
    _check_N(N)
    phi_max = max_packing_fraction(N)
    if not (isinstance(phi, (int, float, np.floating)) and 0.0 < phi < phi_max):
        raise ValueError(
            f"phi must be in (0, {phi_max:.6g}) for N = {N} (the square-lattice start "
            f"pi N/(4 ceil(sqrt N)^2) caps it), got {phi!r}")


def overlapping_pairs(positions: np.ndarray, L: float, diameter: float = DIAMETER) -> np.ndarray:
    """Index pairs (i < j) closer than one diameter under periodic boundaries."""
    return pairs(_wrap(positions, L), L, diameter * (1.0 - 1e-12))


def _wrap(positions: np.ndarray, L: float) -> np.ndarray:
    # np.mod can round a tiny negative coordinate up to exactly L, outside the box
    wrapped = np.mod(positions, L)
    wrapped[wrapped >= L] = 0.0
    return wrapped


class InitialState:
    """Non-overlapping random disks and Maxwellian velocities (zero momentum, E = T0 exactly)."""

    def __init__(self, N: int, phi: float, seed: int, T0: float = T0,
                 mc_sweeps: int = MC_SWEEPS):
        check_packing(N, phi)
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
        if not (T0 > 0.0 and math.isfinite(T0)):
            raise ValueError(f"T0 must be a finite temperature > 0, got {T0!r}")
        if mc_sweeps < 0:
            raise ValueError(f"mc_sweeps must be >= 0, got {mc_sweeps!r}")
        self.N, self.phi, self.seed, self.T0 = int(N), float(phi), int(seed), float(T0)
        self.mc_sweeps = int(mc_sweeps)
        self.box_length = float(box_length(self.N, self.phi, DIAMETER))
        self._positions = None
        self._velocities = None
        self.method = "rsa" if self.phi <= RSA_MAX_PHI else "lattice+mc"

    def compute(self) -> "InitialState":
        # independent streams: the velocity draw does not depend on how positions were made
        pos_seed, vel_seed = np.random.SeedSequence(self.seed).spawn(2)
        if self.method == "rsa":
            self._positions = _random_sequential_addition(self.N, self.box_length,
                                                          np.random.default_rng(pos_seed))
        else:
            self._positions = _melted_lattice(self.N, self.box_length, self.mc_sweeps,
                                              np.random.default_rng(pos_seed))
        self._velocities = maxwellian_velocities(self.N, self.T0, np.random.default_rng(vel_seed))
        return self

    @property
    def positions(self) -> np.ndarray:
        """(N, 2) positions in [0, L)."""
        return self._result(self._positions)

    @property
    def velocities(self) -> np.ndarray:
        """(N, 2) velocities, total momentum zero, (1/N) sum v^2/2 = T0."""
        return self._result(self._velocities)

    @staticmethod
    def _result(value):
        if value is None:
            raise RuntimeError("call compute() first")
        return value


def maxwellian_velocities(N: int, T0: float, rng: np.random.Generator) -> np.ndarray:
    v = rng.normal(0.0, math.sqrt(T0), size=(N, 2))
    v -= v.mean(axis=0)
    energy = 0.5 * np.sum(v * v) / N
    v *= math.sqrt(T0 / energy)
    return v


def _random_sequential_addition(N: int, L: float, rng: np.random.Generator,
                                diameter: float = DIAMETER) -> np.ndarray:
    """Disks added one batch of uniform candidates at a time; a candidate is kept when it
    overlaps no placed disk and no earlier kept candidate of its batch."""
    placed = np.empty((0, 2))
    rounds = 0
    while len(placed) < N:
        rounds += 1
        if rounds > 100000:
            raise RuntimeError(f"random addition stalled at {len(placed)} of {N} disks")
        need = N - len(placed)
        candidates = rng.uniform(0.0, L, size=(max(2 * need, 16), 2))
        candidates[candidates >= L] = 0.0
        if len(placed):
            hit, _ = cross_pairs(candidates, placed, L, diameter)
            candidates = candidates[np.bincount(hit, minlength=len(candidates)) == 0]
        if len(candidates) == 0:
            continue
        # within the batch, a later candidate loses to an earlier one it overlaps
        keep = np.ones(len(candidates), dtype=bool)
        for i, j in pairs(candidates, L, diameter):     # sorted by (i, j)
            if keep[i]:
                keep[j] = False
        placed = np.vstack([placed, candidates[keep][:need]])
    return placed


def _melted_lattice(N: int, L: float, sweeps: int, rng: np.random.Generator,
                    diameter: float = DIAMETER) -> np.ndarray:
    side = math.ceil(math.sqrt(N))
    spacing = L / side
    grid = (np.arange(side) + 0.5) * spacing
    gx, gy = np.meshgrid(grid, grid, indexing="ij")
    sites = np.column_stack([gx.ravel(), gy.ravel()])
    # which sites stay empty (non-square N) is random, so the holes are not in one corner
    positions = sites[np.sort(rng.choice(len(sites), size=N, replace=False))]
    step = 0.5 * (spacing - diameter)     # the largest move that never overlaps on the lattice
    for _ in range(sweeps):
        positions, accepted = _mc_sweep(positions, L, step, rng, diameter)
        # adapt the step towards the target acceptance (keeps the sweeps efficient at any phi)
        step *= math.exp(accepted - MC_TARGET_ACCEPTANCE)
        step = min(step, 0.5 * L)
    return positions


def _mc_sweep(positions: np.ndarray, L: float, step: float, rng: np.random.Generator,
              diameter: float):
    """Move every disk at once; keep moves that overlap no current disk and no other kept move."""
    N = len(positions)
    trial = _wrap(positions + rng.uniform(-step, step, size=positions.shape), L)
    moved, old = cross_pairs(trial, positions, L, diameter)
    ok = np.ones(N, dtype=bool)
    ok[moved[moved != old]] = False
    # two kept moves may now overlap each other: drop both (their old positions were checked)
    idx = np.flatnonzero(ok)
    clash = pairs(trial[idx], L, diameter)
    ok[idx[clash.ravel()]] = False
    new = positions.copy()
    new[ok] = trial[ok]
    return new, ok.mean()
