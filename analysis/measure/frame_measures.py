"""What one dump is measured by, and the one pass over a run's dumps that measures each once.

Kernels of one frame (an ``analysis.io.reading.Frame``): ``shear_fit_of`` (the shear state, T̄
from its residual), ``energy_of``, ``profiles_of`` (δñ, δT̃ across the shear), the unstable
shear modes' power (``shear_mode_numbers``, ``transverse_mode_power``).

``FrameTable(phi, alpha, growth_tau_max, keep_from_tau).compute(run_dir)`` streams the run's
dumps through one MDAnalysis Universe (analysis/io/trajectory.py FramePass, one frame in memory)
and keeps, per dump, a ``FrameMeasure``: the shear fit, E, the clusters of its coarse cells
(structure.cluster_measure), ξ and ℓ (coarsening.frame_lengths), and at the early dumps the
shear-mode power. Every group of analysis/stages/analyse.py reads these rows; only the last
frame (the final state) and, when asked, the frames with τ >= keep_from_tau (the viscosity's
LAMMPS rebuild) are kept whole. Results as properties: ``measures``, ``last_frame``,
``kept_frames``, ``mode_k``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from analysis.fitting import shear_fits
from analysis.io import trajectory
from analysis.measure import coarsening, fourier, structure
from analysis.measure.fields import CoarseGrainedFields
from analysis.measure.windows import GROWTH_TAU_MAX, PROFILE_BINS
from analysis.models import theory
from physics.contracts import MASS, requires_compute


# ---------------------------------------------------------------- kernels of one frame

def shear_fit_of(frame) -> shear_fits.ShearStateFit:
    """The shear state of one frame (T̄ from the residual thermal velocities)."""
    return shear_fits.fit_shear_state(frame.positions, frame.velocities, frame.box_length,
                                      mass=MASS)


def energy_of(frame) -> float:
    """Kinetic energy per particle, flow included: (1/N) Σ ½ m v²."""
    return float(0.5 * MASS * np.mean(np.sum(frame.velocities**2, axis=1)))


def profiles_of(frame, shear: shear_fits.ShearStateFit, n_bins=PROFILE_BINS):
    """δñ, δT̃ along the gradient axis with the fitted shear flow removed from each particle."""
    fields = CoarseGrainedFields().compute(frame.positions, frame.velocities, frame.box_length)
    flow = np.zeros_like(frame.velocities)
    flow[:, shear.flow_axis] = shear.profile(frame.positions[:, shear.gradient_axis])
    profile = fields.profile_along(shear.gradient_axis, n_bins, particle_flow=flow)
    return fields, profile


def shear_mode_numbers(phi, alpha, n_max=3):
    """Mode numbers (half plane) grouped by |n|², keeping only unstable k < k*⊥."""
    modes = fourier.mode_numbers(n_max)
    n_squared = (modes**2).sum(axis=1)
    groups = {}
    for n_sq in np.unique(n_squared):
        groups[int(n_sq)] = modes[n_squared == n_sq]
    return groups, theory.k_perp_star(phi, alpha)


def unstable_shear_modes(phi, alpha, L):
    """(k of each unstable |n|², [the mode numbers of each]) in a box of side L."""
    groups, k_star = shear_mode_numbers(phi, alpha)
    kept = [n_sq for n_sq in groups if 2 * np.pi * np.sqrt(n_sq) / L < k_star]
    return (np.array([2 * np.pi * np.sqrt(n_sq) / L for n_sq in kept]),
            [groups[n_sq] for n_sq in kept])


def transverse_mode_power(frame, mode_groups) -> np.ndarray:
    """The power of each group of transverse modes in one frame (one value per group).

    The power is 1 + (|u_k⊥|² − Σ_j v_j⊥²)/(N T̄/m), averaged over the vectors of equal |k|:
    Σ_j v_j⊥² is the incoherent floor (the value for positions uncorrelated with velocities),
    so the power is 1 for noise and 1 + β g(τ; z) while a noise-driven mode grows at z⊥(k)
    (growth_fits.growth_from_noise). T̄ is the coarse-grained temperature (every long-wavelength
    flow removed), so a mode's own flow does not enter its normalisation.
    """
    L = frame.box_length
    fields = CoarseGrainedFields().compute(frame.positions, frame.velocities, L)
    thermal = len(frame.positions) * fields.v0_bar**2 / 2.0     # N T̄/m
    power = np.empty(len(mode_groups))
    for j, modes in enumerate(mode_groups):
        u_k = fourier.particle_modes(frame.positions, frame.velocities, L, modes)
        _, transverse = fourier.longitudinal_transverse(modes, u_k)
        # incoherent floor Σ_j v_j⊥² (= N T̄/m at rest; includes other modes' flow energy)
        k_hat = modes / np.linalg.norm(modes, axis=1, keepdims=True)
        v_perp = frame.velocities[:, None, 1] * k_hat[None, :, 0] \
            - frame.velocities[:, None, 0] * k_hat[None, :, 1]
        floor = np.sum(v_perp**2, axis=0)
        power[j] = 1.0 + np.mean(np.abs(transverse) ** 2 - floor) / thermal
    return power


def is_early(tau, growth_tau_max) -> bool:
    """A dump of the early growth window. A dump's realised τ overshoots its target by a
    fraction of a chunk (< 1%): select by the target, so that every seed has the same dumps."""
    return tau <= growth_tau_max * 1.01


# ---------------------------------------------------------------- the pass over a run

@dataclass(frozen=True)
class FrameMeasure:
    """One dump's numbers, as FrameTable measured them."""
    tau: float
    t: float
    shear: shear_fits.ShearStateFit
    energy: float                              # energy_of: E per particle from the velocities
    clusters: structure.ClusterMeasure
    xi: float                                  # NaN without a coherent flow
    ell: float
    mode_power: np.ndarray | None              # at the early dumps only (is_early)


class FrameTable:
    """One streamed pass over a run's dumps (module docstring)."""

    def __init__(self, phi, alpha, growth_tau_max=GROWTH_TAU_MAX, keep_from_tau=None):
        self._phi, self._alpha = float(phi), float(alpha)
        self._growth_tau_max = float(growth_tau_max)
        self._keep_from_tau = None if keep_from_tau is None else float(keep_from_tau)
        self._computed = False

    def compute(self, run_dir, skip_damaged=False) -> "FrameTable":
        """Measure every dump listed in RUN/dumps/frames.csv, in τ order; the dumps' own errors
        (a missing or cut dump, a step that is not frames.csv's) as reading raises them."""
        rows = trajectory.dump_rows(run_dir, skip_damaged=skip_damaged)
        self._mode_k, groups = unstable_shear_modes(self._phi, self._alpha,
                                                    rows[0]["box_length"])
        last = len(rows) - 1

        def is_late(tau):
            return self._keep_from_tau is not None and tau >= self._keep_from_tau

        def keep(index, row):
            return index == last or is_late(row["tau"])

        def measure(frame):
            power = (transverse_mode_power(frame, groups)
                     if is_early(frame.tau, self._growth_tau_max) else None)
            xi, ell = coarsening.frame_lengths(frame)
            return FrameMeasure(tau=float(frame.tau), t=float(frame.t), shear=shear_fit_of(frame),
                                energy=energy_of(frame),
                                clusters=structure.cluster_measure(frame.positions,
                                                                   frame.box_length),
                                xi=xi, ell=ell, mode_power=power)

        result = trajectory.FramePass(run_dir, {"measure": measure}, rows=rows, keep=keep).run()
        self._measures = list(result.results.table["measure"])
        kept = result.results.kept
        self._last = kept[last]
        # the last dump is kept for last_frame; it is a late frame only if it is late itself
        self._kept = [kept[i] for i in sorted(kept) if is_late(kept[i].tau)]
        self._computed = True
        return self

    @property
    @requires_compute
    def measures(self) -> list[FrameMeasure]:
        """One FrameMeasure per dump, in τ order."""
        return self._measures

    @property
    @requires_compute
    def last_frame(self):
        """The last dump's Frame, whole (the final state)."""
        return self._last

    @property
    @requires_compute
    def kept_frames(self) -> list:
        """The Frames with τ >= keep_from_tau, whole ([] when it was None)."""
        return self._kept

    @property
    @requires_compute
    def mode_k(self) -> np.ndarray:
        """k of each unstable shear mode of FrameMeasure.mode_power (1/σ)."""
        return self._mode_k
