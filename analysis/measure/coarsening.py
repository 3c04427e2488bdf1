"""Coarsening laws of the freely cooling gas: per dump the velocity correlation length ξ(τ) and
the density coarsening length ℓ(τ), their growth exponents, and the decay exponents of E and T̄,
each beside what the literature predicts for 2D inelastic disks (PREDICTIONS).

ξ from the transverse velocity structure factor (not the real-space correlation function): the
theory's statement is about it (van Noije, Ernst, Brito & Orza 1997: the unstable transverse
modes of S⊥(k, τ) narrow as the vorticity diffuses, so their width k ~ (ν τ)^−½), its noise
floor is known (each disk's own thermal part, N T̄/m, so a gas without flow reads S⊥ = 1 at
every k and the excess S⊥ − 1 is the coherent flow alone), and it goes through the same gridded
transform as S(k) (analysis/measure/structure.py), which scales to 10⁵–10⁶ disks. A real-space C(r)
would need the self term removed by hand and a choice of where it "decays".

    S⊥(k) = ⟨|u⊥_k|²⟩ / (N T̄/m) over the shell's mode vectors (T̄ the thermal temperature
    of 2σ cells, analysis/measure/fields.py: the incoherent part of |u⊥_k|², each disk's own),
    u_k = Σ_j v_j e^{−ik·r_j} (disks at their cell centres of the σ/2 counts grid, as for S(k)),
    ξ = 2π/k1, k1 = Σ M_s k_s (S⊥_s − 1) / Σ M_s (S⊥_s − 1) over k_s ≤ k_cut

(structure.coarsening_length's first moment applied to the excess; NaN when the excess has no
positive weight, i.e. no coherent flow). A known bias: u_k is the momentum mode, so a coherent
flow also shows at every other k through the density noise, Σ_j u(r_j) e^{−ik·r_j} ≈ √N u for
an ideal gas, an excess of order (flow energy/T̄)·S(k) per mode. It pulls ξ below the flow's own
scale: the planted N = 400 shear state (A/v̄0 = 2.5, tests/test_analyse.py) reads 0.91-0.96 L. ℓ is structure.coarsening_length of S(k) itself (a flat
S reads its floor 3π/k_cut there, so ℓ measures clusters only once they rise above it).

Exponents: the slope of ln y on ln x by fits.fit_line_block_means (block means of the records
in the window, the sem from their scatter; with fewer records than blocks each is its own).
ξ, ℓ grow and E, T̄ decay as powers of τ (collisions per particle, the clock of the theories
below) or of real time t as each prediction is stated.
"""

from __future__ import annotations

import math

import numpy as np

from analysis.fitting import fits
from analysis.measure import fourier, structure
from analysis.measure.fields import CoarseGrainedFields
from physics.contracts import finite_or_none

XI_K_CUT = structure.COARSENING_K_CUT   # the same shells as ℓ: both lengths on one footing

# exponent key of analysis.json -> (x variable, predicted value or None, the prediction)
PREDICTIONS = {
    "xi_growth_exponent": (
        "tau", 0.5,
        "ξ ∝ τ^½: the velocity correlations grow by the diffusion of vorticity, the unstable "
        "transverse modes narrowing as k ~ (ντ)^−½ (van Noije, Ernst, Brito & Orza, PRL 79, "
        "411 (1997))"),
    "ell_growth_exponent": (
        "tau", None,
        "no prediction adopted: the references give none for the density length of 2D disks"),
    "E_decay_exponent_tau": (
        "tau", 1.0,
        "E ∝ τ^−d/2 = τ^−1 in 2D once the vortices dominate, far into clustering (Brito & "
        "Ernst, Europhys. Lett. 43, 497 (1998)); Haff's law is exponential in τ"),
    "E_decay_exponent": (
        "t", 1.0,
        "E ∝ t^−1 at late times of a 2D gas, the particles moving coherently in clusters "
        "(Nie, Ben-Naim & Chen, PRL 89, 204301 (2002)); 2 for Haff's law and the shear tail"),
    "T_decay_exponent": (
        "t", 1.5,
        "T̄ ∝ t^−3/2: Nie, Ben-Naim & Chen 2002's thermal spread Δv/v ∝ t^−1/4 with E ∝ t^−1; "
        "2 for Haff's law"),
}
# the exponents per run (analysis.json) and per scene (summary.json "coarsening")
EXPONENT_KEYS = tuple(PREDICTIONS)


def transverse_structure_factor(positions, velocities, L, k_max=XI_K_CUT,
                                backend=structure.S_K_BACKEND) -> structure.StructureFactor:
    """S⊥(k) of one frame in the shells of structure.shell_modes (module docstring); 1 for
    velocities uncorrelated with positions, its sem that of a Gaussian field, S⊥/√M."""
    positions, L = structure._positions_and_box(positions, L)
    velocities = np.asarray(velocities, dtype=np.float64)
    if velocities.shape != positions.shape or not np.all(np.isfinite(velocities)):
        raise ValueError(f"velocities must be finite with the positions' shape "
                         f"{positions.shape}, got {velocities.shape}")
    modes, shell_of_mode = structure.shell_modes(L, k_max)
    fields = CoarseGrainedFields(structure.counts_grid_side(L, modes), mass=1.0).compute(
        positions, velocities, L)
    _, transverse = fourier.longitudinal_transverse(
        modes, fourier.gridded_flow_modes(fields, modes, backend=backend))
    # the thermal floor N T̄/m: T̄ pooled over the fields' 2σ cells, the flow removed (the
    # whole Σ_j (v_j·ê⊥)² would count the coherent flow's energy in every shell's floor)
    floor = len(positions) * CoarseGrainedFields(mass=1.0).compute(positions, velocities,
                                                                   L).T_bar
    if not floor > 0:
        raise ValueError("velocities: no thermal motion (T̄ = 0 in every cell), so S⊥ has no "
                         "noise floor to be measured against")
    shells, index, M = np.unique(shell_of_mode, return_inverse=True, return_counts=True)
    S = np.bincount(index, weights=np.abs(transverse) ** 2) / M / floor
    return structure.StructureFactor(k=2.0 * np.pi * np.sqrt(shells) / L, S=S,
                                     S_sem=S / np.sqrt(M), n_modes=M, shell=shells,
                                     N=len(positions), L=L)


def velocity_correlation_length(positions, velocities, L, k_cut=XI_K_CUT,
                                backend=structure.S_K_BACKEND) -> float:
    """ξ = 2π/k1 of the coherent excess S⊥ − 1 (module docstring); NaN without a coherent
    flow (the excess has no positive first moment)."""
    s_perp = transverse_structure_factor(positions, velocities, L, k_cut, backend)
    use = s_perp.k <= k_cut
    weight = s_perp.n_modes[use] * (s_perp.S[use] - 1.0)
    if not (weight.sum() > 0 and np.sum(weight * s_perp.k[use]) > 0):
        return float("nan")
    import dataclasses
    excess = dataclasses.replace(s_perp, S=s_perp.S - 1.0)
    return structure.coarsening_length(excess, k_cut)


def density_length(positions, L, k_cut=structure.COARSENING_K_CUT,
                   backend=structure.S_K_BACKEND) -> float:
    """ℓ = structure.coarsening_length of the frame's S(k) up to k_cut."""
    return structure.coarsening_length(
        structure.structure_factor(positions, L, k_max=k_cut, backend=backend), k_cut)


def frame_lengths(frame, backend=structure.S_K_BACKEND) -> tuple[float, float]:
    """(ξ, ℓ) of one frame (an object with .positions, .velocities, .box_length); ξ NaN where
    it is undefined."""
    return (velocity_correlation_length(frame.positions, frame.velocities, frame.box_length,
                                        backend=backend),
            density_length(frame.positions, frame.box_length, backend=backend))


def length_history(frames, backend=structure.S_K_BACKEND) -> dict:
    """{"tau", "t", "xi", "ell"}: lists over frames (objects with .tau, .t and what
    frame_lengths reads); None (JSON null) where ξ is undefined."""
    frames = list(frames)
    if not frames:
        raise ValueError("frames: need at least one frame")
    lengths = [frame_lengths(f, backend) for f in frames]
    return lengths_table([f.tau for f in frames], [f.t for f in frames], lengths)


def lengths_table(tau, t, lengths) -> dict:
    """length_history's dict from τ, t and the (ξ, ℓ) of each frame."""
    return {"tau": [float(x) for x in tau], "t": [float(x) for x in t],
            "xi": [finite_or_none(xi) for xi, _ in lengths],
            "ell": [ell for _, ell in lengths]}


def power_law_exponent(x, y, x_min=None, x_max=None, n_blocks=fits.DEFAULT_N_BLOCKS):
    """(Estimate of p in y ∝ x^p, [x_lo, x_hi] used): the slope of ln y on ln x through block
    means (fits.fit_line_block_means) over x_min <= x <= x_max; records with x or y not finite
    and positive are left out (ξ undefined, a dump before the clock starts)."""
    x, y = fits.as_1d("x", x), fits.as_1d("y", y)
    if x.shape != y.shape:
        raise ValueError(f"x and y must have the same length, got {x.size} and {y.size}")
    usable = np.isfinite(x) & (x > 0) & np.isfinite(y) & (y > 0)
    if usable.sum() < 3:
        raise ValueError(f"{int(usable.sum())} records with x > 0 and y > 0; at least 3 are "
                         f"needed for a power law")
    line = fits.fit_line_block_means(
        np.log(x[usable]), np.log(y[usable]), None if x_min is None else math.log(x_min),
        None if x_max is None else math.log(x_max), n_blocks)
    used = x[usable][(np.log(x[usable]) >= line.window[0]) & (np.log(x[usable]) <= line.window[1])]
    return fits.Estimate(line.slope, line.slope_sem), [float(used.min()), float(used.max())]
