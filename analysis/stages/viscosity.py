"""The viscosity the simulations have: the shear stress P_xy of the late shear state, per strip.

For each late dump (τ >= TAU_FIT_MIN) the dumped state is rebuilt in a LAMMPS instance with the
run's own pair style settings (run.json: alpha, contact_time, dt, diameter, calibrate, skin) and
its velocities at the run's sim scale (v_real·λ of frames.csv, so the collision rate and the
contact fraction κ are the run's; for hard disks a uniform velocity scale changes nothing but
the clock). It is run on for a window of `window_tau` collisions per particle, the velocities
rescaled every `sample_tau` to T̄ = T_ref as the driver does, and in strips normal to the
gradient (as analysis/measure/fields.py's profiles) the x–y component of the pressure tensor is measured:

    P_fg(s) = [Σ_{i∈s} m (v_f,i − u(s_i))(v_g,i − ū_g) + W_fg(s)] / (h L)

(f the flow axis, g the gradient axis, h = L/n_strips), the kinetic part from samples every
`sample_tau`, the collisional virial W_fg(s) = Σ_{i∈s} ½Σ_j r_ij,f F_ij,g from LAMMPS'
`compute stress/atom NULL virial` summed per strip by `compute chunk/atom bin/1d` + `fix
ave/chunk` at every step (so no contact is missed). The flow u(s) is the least-squares fit of
v_f to harmonics 0 … FLOW_HARMONICS of k0 at each sample; the strip's shear rate is the exact
strip mean of its derivative, γ̇_s = [u(s + h/2) − u(s − h/2)]/h. Then η_eff(s) = −P_fg(s)/γ̇_s.

Compared, strip by strip at the strip's n and T:
* the Navier–Stokes η of Garzó & Dufty (analysis/models/transport.py, the `_hydro` model) and of
  elastic Enskog (Gass; theory.py's zeroth order);
* the non-Newtonian shear viscosity of uniform shear flow (USF): the Grad / BGK second-moment
  solution of steady USF with a thermostat that fixes T, the scheme of Santos, Garzó & Dufty,
  Phys. Rev. E 69, 061303 (2004) ("Inherent rheology of a granular fluid in uniform shear
  flow"): with ã = γ̇η_NS/p, η(ã)/η_NS = (1 + X)^−2, X(1 + X)² = 2ã²/d
  (hydrodynamics.bgk_viscosity_factor, derived there in d dimensions). Stated honestly: the
  paper's text could not be read here (no access beyond abstracts); the cubic is re-derived from
  the Grad/BGK moment equations, where the shear rate enters only through the thermostat that
  balances viscous heating, and it is applied to the whole Enskog η (at φ = 0.4 collisional
  transfer is most of η and thins less), so it bounds the shear thinning from above;
  "non_newtonian_kinetic" applies it to η − d/(d+2)η_b only, the part of Enskog's η that follows
  the kinetic stress (η_b's term is the collisional transfer of a local-equilibrium pair
  distribution: it does not depend on the velocity distribution's anisotropy).

* the hydrodynamics' non-Newtonian closure, analysis/models/rheology.py ("rheology"), at the strip's φ
  and a* = |γ̇|/ω.
The normal stress difference P_ff − P_gg per strip, kinetic (Σ m[(v_f − u)² − (v_g − ū_g)²],
each component's fit degrees of freedom restored) plus collisional (W_ff − W_gg of the same
per-atom virial), over the strip's Enskog pressure p, beside the closure's N1/p at the strip's
a* (`strips()`, `--phase-table` columns "N1/p", "N1/p rheology").

The shear mode feels the viscosity weighted by γ̇²: projecting ∂y(η ∂y u) on cos(k0y + θ)
gives the rate k0²·2⟨η sin²(k0y + θ)⟩/(m n̄). Hence the summary numbers, with γ̇_k0 the shear
rate of the flow's k0 part (the mode whose amplitude A the decay rate refers to),
    η_mode = Σ_s P_s(−γ̇_k0,s) / Σ_s γ̇_k0,s²,
    ratio to a model: Σ_s P_s(−γ̇_k0,s) / Σ_s η_model,s γ̇_s γ̇_k0,s
and the effective D⊥ = η_mode/(m n̄ ω̄), ω̄ the collision rate per particle counted in the window
(the τ clock of the decay rate). The mode's momentum is (2/L)∫n u cos(k0y + θ) = n̄FA with the
inertia F = ⟨n u_k0²⟩/(n̄⟨u_k0²⟩) (1 + δñ/2: the dense strips are where the flow is fastest), so
the stress makes A decay at −d ln A/dτ = k0² D⊥_mode, D⊥_mode = η_mode/(m n̄ F ω̄): with A/v̄0
stationary that is the decay rate's r/(2k0²) (zeroth order: r = 2x = 2D⊥k0²,
docs/hydrodynamics.md), a check of the momentum balance with nothing fitted. Errors: the scatter between dumps (one dump's window is
one sample). Nothing is fitted to the answer.

    python -m analysis viscosity RUN [RUN ...] [--phase-table]   (mean ± s.e. over the runs)
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from analysis.io import reading
from analysis.fitting import fits, shear_fits
from analysis.measure.windows import PROFILE_BINS, TAU_FIT_MIN
from analysis.models import rheology, theory, transport
from analysis.models.hydrodynamics import bgk_viscosity_factor
from physics.contracts import DIMENSION, MASS, positions_in_box, requires_compute

WINDOW_TAU = 10.0      # collisions per particle per dump: ~1e4 steps, ~0.3 s at N = 400
SAMPLE_TAU = 0.1       # kinetic samples and velocity rescaling every Δτ
# Above this N the group is skipped: its rebuild runs each late dump WINDOW_TAU on in one
# LAMMPS process of the analysis job (not the run's ranks), ~0.3 s × N/400 a dump: ~15 s a dump
# at 2·10⁴, ~2 min at 10⁵, ~20 min at 10⁶, more than the whole large scene's run costs.
N_MAX = 20000
FLOW_HARMONICS = 3     # u(s) fitted on k0 … 3k0 (the hydro profile's harmonics beyond are < 1%)
STEEP_FRACTION = 0.5   # per-strip ratios are summarised over strips with |γ̇| > this × max
REQUIRED_SETTINGS = ("alpha", "contact_time", "dt", "diameter", "L", "N")


class NoShearState(ValueError):
    """The run has nothing to measure (no late dump, or no LAMMPS settings in run.json)."""


# --------------------------------------------------------------------------------------------
# The kinetic part and the flow of one sample (pure numpy: tested without LAMMPS)
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class StripSample:
    """One configuration binned in strips along the gradient axis."""

    counts: np.ndarray        # particles per strip
    kinetic_stress: np.ndarray  # Σ m (v_f − u)(v_g − ū_g) / (h L) per strip
    kinetic_normal_difference: np.ndarray  # Σ m [(v_f − u)² − (v_g − ū_g)²] / (h L) per strip
    temperature: np.ndarray   # m Σ|v − u|² / (d count) per strip (NaN if < 2 particles)
    shear_rate: np.ndarray    # strip mean of du/ds
    shear_rate_k0: np.ndarray  # the same of the fitted flow's k0 part alone
    flow_k0_squared: np.ndarray  # strip mean of (the k0 part of u)²
    T_bar: float              # spatial mean of the strips' T (docs/physics.md §3)


def flow_fit(s, v_flow, k0, harmonics=FLOW_HARMONICS):
    """Coefficients c of u(s) = c0 + Σ_j c_{2j−1} cos(jk0s) + c_{2j} sin(jk0s) (least squares)."""
    design = _flow_design(s, k0, harmonics)
    return np.linalg.lstsq(design, v_flow, rcond=None)[0]


def _flow_design(s, k0, harmonics):
    s = np.asarray(s, dtype=float)
    columns = [np.ones_like(s)]
    for j in range(1, harmonics + 1):
        columns += [np.cos(j * k0 * s), np.sin(j * k0 * s)]
    return np.column_stack(columns)


def strip_sample(positions, velocities, L, flow_axis, n_strips=PROFILE_BINS,
                 harmonics=FLOW_HARMONICS, mass=MASS) -> StripSample:
    """Counts, kinetic stress, temperature and shear rate per strip of one configuration."""
    if flow_axis not in (0, 1):
        raise ValueError(f"flow_axis must be 0 (flow along x) or 1, got {flow_axis!r}")
    if int(n_strips) != n_strips or n_strips < 2:
        raise ValueError(f"n_strips must be an integer >= 2, got {n_strips!r}")
    # N >= 2 harmonics + 2: the flow fit's 2 harmonics + 1 coefficients must leave degrees of
    # freedom for the stress and the temperature (f_factor, dof_factor below divide by them)
    positions, L = positions_in_box(positions, L, n_min=2 * harmonics + 2)
    velocities = np.asarray(velocities, dtype=float)
    g = 1 - flow_axis
    k0 = 2 * np.pi / L
    s = positions[:, g]
    coefficients = flow_fit(s, velocities[:, flow_axis], k0, harmonics)
    u = _flow_design(s, k0, harmonics) @ coefficients
    c_f = velocities[:, flow_axis] - u
    c_g = velocities[:, g] - velocities[:, g].mean()
    strip = np.minimum((s * (n_strips / L)).astype(int), n_strips - 1)
    counts = np.bincount(strip, minlength=n_strips)
    h = L / n_strips
    kinetic = mass * np.bincount(strip, weights=c_f * c_g, minlength=n_strips) / (h * L)
    # the fit took 2·harmonics + 1 degrees of freedom of v_f, the mean one of v_g
    dof_factor = DIMENSION * len(s) / (DIMENSION * len(s) - (2 * harmonics + 2))
    # per component for P_ff − P_gg (unequal losses would read as a normal stress of ~6T/N)
    f_factor, g_factor = len(s) / (len(s) - (2 * harmonics + 1)), len(s) / (len(s) - 1)
    normal = mass * np.bincount(strip, weights=f_factor * c_f ** 2 - g_factor * c_g ** 2,
                                minlength=n_strips) / (h * L)
    sq = np.bincount(strip, weights=c_f ** 2 + c_g ** 2, minlength=n_strips)
    with np.errstate(invalid="ignore", divide="ignore"):
        T = np.where(counts >= 2, mass * sq * dof_factor / (DIMENSION * counts), np.nan)
    edges = np.arange(n_strips + 1) * h
    design = _flow_design(edges, k0, harmonics)
    u_edges = design @ coefficients
    u_k0 = design[:, 1:3] @ coefficients[1:3]
    # (a cos k0s + b sin k0s)² = A² cos²(k0s + φ), φ = atan2(−b, a): its exact strip mean
    A2, phase = coefficients[1] ** 2 + coefficients[2] ** 2, math.atan2(-coefficients[2],
                                                                         coefficients[1])
    u2 = A2 * (0.5 + np.diff(np.sin(2 * (k0 * edges + phase))) / (4 * k0 * h))
    return StripSample(counts=counts, kinetic_stress=kinetic, kinetic_normal_difference=normal,
                       temperature=T,
                       shear_rate=np.diff(u_edges) / h, shear_rate_k0=np.diff(u_k0) / h,
                       flow_k0_squared=u2, T_bar=float(np.nanmean(T)))


def mode_inertia(counts, flow_k0_squared):
    """F = ⟨n u_k0²⟩/(n̄⟨u_k0²⟩) over equal strips: the k0 mode's momentum (2/L)∫n u cos(k0y + θ)
    over n̄A (1 + δñ/2 for n = n̄(1 + δñ cos 2(k0y + θ)))."""
    counts = np.asarray(counts, dtype=float)
    u2 = np.asarray(flow_k0_squared, dtype=float)
    return float(np.sum(counts * u2) / (np.mean(counts) * np.sum(u2)))


# --------------------------------------------------------------------------------------------
# LAMMPS: the dumped state rebuilt and run on for a window
# --------------------------------------------------------------------------------------------
def check_settings(settings):
    missing = [k for k in REQUIRED_SETTINGS if settings.get(k) is None]
    if missing:
        raise NoShearState(f"run.json lacks {', '.join(missing)}: the state cannot be rebuilt "
                           f"in LAMMPS (not a run made by python -m driver run)")


def rebuild(positions, velocities, settings, lmp=None):
    """A LAMMPS instance holding the given 2D state (sim velocities) with the run's pair style,
    integrator and neighbour settings (driver.scene's builder, the lines the driver runs), and
    the per-atom virial."""
    from driver.lammps_instance import new_lammps
    from driver.scene import box_commands, interaction_commands

    check_settings(settings)
    lmp = new_lammps() if lmp is None else lmp
    L = float(settings["L"])
    N = len(positions)
    for command in box_commands(L):
        lmp.command(command)
    x = np.zeros((N, 3))
    x[:, :2] = positions_in_box(positions, L, n_min=2)[0]   # a collision needs two disks
    v = np.zeros((N, 3))
    v[:, :2] = velocities
    lmp.create_atoms(N, list(range(1, N + 1)), [1] * N, x.ravel().tolist(), v.ravel().tolist())
    # the run's own pair style, integrator and neighbour settings (driver.scene: the driver's)
    for command in interaction_commands(settings) + [
            "compute virial_atom all stress/atom NULL virial",
            "thermo_style custom step c_cp[1]", "thermo_modify norm no", "thermo 0"]:
        lmp.command(command)
    return lmp


def add_strip_virial(lmp, L, gradient_axis, n_strips, every):
    """Per-strip sums of the per-atom virial W_xy, W_xx, W_yy (= −stress/atom[4], [1], [2]),
    averaged over the `every` steps before each multiple of `every` (fix ave/chunk, norm none:
    sums over atoms)."""
    axis = "xy"[gradient_axis]
    lmp.command(f"compute strips all chunk/atom bin/1d {axis} 0.0 {L / n_strips!r} units box "
                f"nchunk every ids every")
    lmp.command(f"fix strip_virial all ave/chunk 1 {every} {every} strips c_virial_atom[4] "
                f"c_virial_atom[1] c_virial_atom[2] norm none ave one")


def read_strip_virial(lmp, n_strips, column=2):
    """W_xy per strip (sim units), the average of fix ave/chunk's last `every` steps; column 3
    W_xx, 4 W_yy."""
    # fix ave/chunk's global array: columns coordinate, count, then the values
    return np.array([-lmp.extract_fix("strip_virial", 0, 2, row, column)
                     for row in range(n_strips)])


def read_strip_normal_virial(lmp, n_strips, flow_axis):
    """W_ff − W_gg per strip (f the flow axis, g the gradient axis): the collisional part of
    the normal stress difference P_ff − P_gg times the strip's area."""
    W_xx, W_yy = (read_strip_virial(lmp, n_strips, column) for column in (3, 4))
    return W_xx - W_yy if flow_axis == 0 else W_yy - W_xx


def _collisions(lmp):
    """Cumulative binary collisions of the pair style (compute pair ihs/disk, c_cp[1])."""
    return float(lmp.numpy.extract_compute("cp", 0, 1)[0])


def _state(lmp, N):
    x = lmp.numpy.extract_atom("x")[:N, :2].copy()
    v = lmp.numpy.extract_atom("v")[:N]
    return x, v


@dataclass(frozen=True)
class Window:
    """One dump's window, per strip averages over its samples (sim units at T̄ ≈ T_ref)."""

    tau: float
    phase: float              # θ of the dump's shear fit (u_f ≈ A cos(k0 s + θ))
    flow_axis: int
    counts: np.ndarray
    temperature: np.ndarray
    shear_rate: np.ndarray
    kinetic_stress: np.ndarray
    collisional_stress: np.ndarray
    normal_stress_difference: np.ndarray   # P_ff − P_gg per strip, kinetic + collisional
    T_bar: float
    collision_rate: float     # per particle per sim time, counted in the window
    segments: int
    mode_sums: dict           # Σ_s of the window means: "P_gamma" −Pγ̇_k0, "gamma2" γ̇_k0², and
                              # per model ηγ̇γ̇_k0
    mode_inertia: float       # ⟨n u_k0²⟩/(n̄⟨u_k0²⟩): the k0 mode's momentum over n̄A
    trace: np.ndarray         # per segment: Σ_s −P_kinetic γ̇, Σ_s −P_collisional γ̇, Σ_s γ̇²


def run_window(frame, settings, n_strips=PROFILE_BINS, window_tau=WINDOW_TAU,
               sample_tau=SAMPLE_TAU, harmonics=FLOW_HARMONICS, models=None) -> Window:
    """Rebuild one dump at its sim scale and measure the strips' stress over a window."""
    alpha, phi = float(settings["alpha"]), float(settings["phi"])
    T_ref = float(settings.get("T_ref", 1.0))
    L = float(frame.box_length)
    N = frame.n_particles
    shear = shear_fits.fit_shear_state(frame.positions, frame.velocities, L)
    flow_axis = shear.flow_axis
    lam = float(frame.lam) if np.isfinite(frame.lam) else 1.0
    velocities = frame.velocities * lam
    # the run's sim scale at this dump: T̄ at T_ref (as the driver's rescaling keeps it)
    T_start = strip_sample(frame.positions, velocities, L, flow_axis, n_strips, harmonics).T_bar
    velocities = velocities * math.sqrt(T_ref / T_start)
    omega_ref = float(settings.get("omega_ref") or theory.collision_frequency(phi, T=T_ref))
    steps_per_sample = max(1, int(round(sample_tau / (omega_ref * float(settings["dt"])))))
    segments = max(1, int(round(window_tau / sample_tau)))
    models = models or _models(alpha)
    lmp = rebuild(frame.positions, velocities, settings)
    try:
        add_strip_virial(lmp, L, 1 - flow_axis, n_strips, steps_per_sample)
        lmp.command("run 0 post no")
        h = L / n_strips
        trace = []
        acc = {k: np.zeros(n_strips)
               for k in ("counts", "T", "rate", "rate_k0", "u2", "kin", "col", "n1")}
        valid = np.zeros(n_strips)
        collisions_start = _collisions(lmp)
        sim_time = 0.0
        x, v = _state(lmp, N)
        before = strip_sample(x, v[:, :2], L, flow_axis, n_strips, harmonics)
        for _ in range(segments):
            lmp.command(f"run {steps_per_sample} pre no post no")
            sim_time += steps_per_sample * float(settings["dt"])
            x, v = _state(lmp, N)
            after = strip_sample(x, v[:, :2], L, flow_axis, n_strips, harmonics)
            collisional = read_strip_virial(lmp, n_strips) / (h * L)
            normal = (0.5 * (before.kinetic_normal_difference + after.kinetic_normal_difference)
                      + read_strip_normal_virial(lmp, n_strips, flow_axis) / (h * L))
            # the segment's kinetic quantities: the mean of its two ends (trapezoid)
            counts = 0.5 * (before.counts + after.counts)
            T = 0.5 * (before.temperature + after.temperature)
            rate = 0.5 * (before.shear_rate + after.shear_rate)
            rate_k0 = 0.5 * (before.shear_rate_k0 + after.shear_rate_k0)
            u2 = 0.5 * (before.flow_k0_squared + after.flow_k0_squared)
            kinetic = 0.5 * (before.kinetic_stress + after.kinetic_stress)
            # a strip with < 2 disks at either end has no temperature: left out of this
            # segment's sums (small N: ~6 disks per strip at N = 100)
            ok = np.isfinite(T)
            total = np.where(ok, kinetic + collisional, 0.0)
            rate_ok = np.where(ok, rate, 0.0)
            trace.append((float(np.sum(-np.where(ok, kinetic, 0.0) * rate_ok)),
                          float(np.sum(-np.where(ok, collisional, 0.0) * rate_ok)),
                          float(np.sum(rate_ok ** 2))))
            for key, value in zip(acc, (counts, T, rate, rate_k0, u2, kinetic, collisional,
                                        normal)):
                acc[key] += value if key == "counts" else np.where(ok, value, 0.0)
            valid += ok
            # rescale to T̄ = T_ref, as the driver does between its chunks
            factor = math.sqrt(T_ref / after.T_bar)
            v[:, :2] *= factor
            before = strip_sample(x, v[:, :2], L, flow_axis, n_strips, harmonics)
        collisions = _collisions(lmp) - collisions_start
    finally:
        lmp.close()
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = {k: a / segments if k in ("counts", "u2") else
                np.where(valid > 0, a / valid, np.nan) for k, a in acc.items()}
    # The mode sums: the momentum balance of the k0 mode projected on its own shear rate,
    # dA/dt ∝ Σ_s P_s γ̇_k0,s, so η_mode = Σ(−P γ̇_k0)/Σ γ̇_k0² and a model's Σ η γ̇ γ̇_k0 (its
    # stress −ηγ̇ projected alike); from the window means: squaring a sample's γ̇ would add the
    # flow fit's sampling noise (~(2T/N)^½ per coefficient, times jk0) and read η low
    ok = valid > 0
    P, rate, rate_k0 = (mean["kin"] + mean["col"])[ok], mean["rate"][ok], mean["rate_k0"][ok]
    n_strip, T_strip = mean["counts"][ok] / (h * L), mean["T"][ok]
    # the mode's inertia: its momentum (2/L)∫n u cos(k0y + θ) over n̄A, ⟨n u_k0²⟩/(n̄⟨u_k0²⟩),
    # 1 + δñ/2 for a density δñ cos 2(k0y + θ) (dense where the flow is fastest)
    inertia = mode_inertia(mean["counts"], mean["u2"])
    sums = {"P_gamma": float(np.sum(-P * rate_k0)), "gamma2": float(np.sum(rate_k0 ** 2)),
            **{name: float(np.sum(model(n_strip, T_strip, rate) * rate * rate_k0))
               for name, model in models.items()}}
    return Window(tau=float(frame.tau), phase=float(shear.phase.value), flow_axis=flow_axis,
                  counts=mean["counts"], temperature=mean["T"], shear_rate=mean["rate"],
                  kinetic_stress=mean["kin"], collisional_stress=mean["col"],
                  normal_stress_difference=mean["n1"],
                  T_bar=float(np.nanmean(mean["T"])),
                  collision_rate=float(2.0 * collisions / (N * sim_time)), segments=segments,
                  mode_sums=sums, mode_inertia=inertia, trace=np.array(trace))


def _phi_of(n):
    return np.asarray(n, dtype=float) * np.pi / 4.0     # 2D: φ = nπσ²/4


def rheology_at(alpha, n, T, rate, name):
    """The closure's (analysis/models/rheology.py) property `name` at the strips' φ and a* = |γ̇|/ω
    (NaN for a strip without a temperature)."""
    phi, T, rate = np.broadcast_arrays(_phi_of(n), np.asarray(T, dtype=float),
                                       np.asarray(rate, dtype=float))
    out = np.full(phi.shape, np.nan)
    ok = np.isfinite(phi) & np.isfinite(T) & (T > 0) & (phi > 0)
    a_star = np.abs(rate[ok]) / theory.collision_frequency(phi[ok], T[ok])
    out[ok] = getattr(rheology.UniformShearRheology(alpha, phi[ok]).compute(a_star), name)
    return out


def _models(alpha):
    """η(n, T, γ̇) of each compared model (σ = m = 1)."""
    phi_of = _phi_of

    def garzo_dufty(n, T, rate):
        return transport.coefficients(phi_of(n), T, alpha, transport.GARZO_DUFTY).shear_viscosity

    def elastic_enskog(n, T, rate):
        return transport.coefficients(phi_of(n), T, alpha,
                                      transport.ELASTIC_ENSKOG).shear_viscosity

    def non_newtonian(n, T, rate):
        c = transport.coefficients(phi_of(n), T, alpha, transport.GARZO_DUFTY)
        a_tilde = np.abs(rate) * c.shear_viscosity / c.pressure
        return c.shear_viscosity * bgk_viscosity_factor(a_tilde)

    def non_newtonian_kinetic(n, T, rate):
        # the USF factor on the part of η that follows the kinetic stress only: Enskog's
        # η = η_k[1 + 2^{d−1}φχ(1+α)/(d+2)] + d/(d+2)·η_b, the last term the collisional
        # transfer of a local-equilibrium pair distribution, which does not thin
        c = transport.coefficients(phi_of(n), T, alpha, transport.GARZO_DUFTY)
        a_tilde = np.abs(rate) * c.shear_viscosity / c.pressure
        maxwellian = DIMENSION / (DIMENSION + 2.0) * c.bulk_viscosity
        return (c.shear_viscosity - maxwellian) * bgk_viscosity_factor(a_tilde) + maxwellian

    def usf_rheology(n, T, rate):
        # the hydrodynamics' non-Newtonian closure at the strip's φ and a* = |γ̇|/ω (NaN where
        # the strip has no temperature: T = 1 stands in for transport's range check)
        eta_gd = transport.coefficients(phi_of(n), np.nan_to_num(T, nan=1.0), alpha,
                                        transport.GARZO_DUFTY).shear_viscosity
        return eta_gd * rheology_at(alpha, n, T, rate, "viscosity_ratio")

    return {"garzo_dufty": garzo_dufty, "elastic_enskog": elastic_enskog,
            "non_newtonian": non_newtonian, "non_newtonian_kinetic": non_newtonian_kinetic,
            "rheology": usf_rheology}


# --------------------------------------------------------------------------------------------
# The run: every late dump, summarised
# --------------------------------------------------------------------------------------------
class ShearViscosity:
    """η_eff(y) of a run's late shear state against Enskog and the USF rheology.

    Parameters here, `compute(run_dir)` does the work (seconds at N = 400), results as
    properties. tau_min: the late window (analysis/measure/windows.py TAU_FIT_MIN); max_dumps: use only the last
    so many late dumps (None: all)."""

    def __init__(self, n_strips=PROFILE_BINS, window_tau=WINDOW_TAU, sample_tau=SAMPLE_TAU,
                 tau_min=TAU_FIT_MIN, max_dumps=None, harmonics=FLOW_HARMONICS):
        if int(n_strips) != n_strips or n_strips < 4:
            raise ValueError(f"n_strips must be an integer >= 4, got {n_strips!r}")
        for name, value in (("window_tau", window_tau), ("sample_tau", sample_tau)):
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive number of collisions per "
                                 f"particle, got {value!r}")
        if sample_tau > window_tau:
            raise ValueError(f"sample_tau ({sample_tau}) must not exceed window_tau "
                             f"({window_tau})")
        if max_dumps is not None and (int(max_dumps) != max_dumps or max_dumps < 1):
            raise ValueError(f"max_dumps must be an integer >= 1 (or None), got {max_dumps!r}")
        self.n_strips, self.window_tau, self.sample_tau = int(n_strips), window_tau, sample_tau
        self.tau_min, self.max_dumps, self.harmonics = tau_min, max_dumps, harmonics
        self._windows = None

    def compute(self, run_dir, frames=None, settings=None, progress=None):
        settings = reading.read_settings(run_dir) if settings is None else settings
        check_settings(settings)
        frames = reading.read_frames(run_dir, precision="float64") if frames is None else frames
        late = [f for f in frames if f.tau >= self.tau_min]
        if self.max_dumps is not None:
            late = late[-self.max_dumps:]
        if len(late) < 2:
            raise NoShearState(f"{len(late)} dumps with τ >= {self.tau_min:g}: the late shear "
                               f"state needs at least 2 (one window each)")
        self.settings = settings
        self.N, self.phi, self.alpha = int(settings["N"]), float(settings["phi"]), \
            float(settings["alpha"])
        self.L = float(settings["L"])
        self._windows = []
        for i, frame in enumerate(late):
            self._windows.append(run_window(frame, settings, self.n_strips, self.window_tau,
                                            self.sample_tau, self.harmonics))
            if progress is not None:
                progress(i + 1, len(late))
        self._computed = True
        return self

    # ------------------------------------------------------------------ results
    @property
    @requires_compute
    def windows(self) -> list[Window]:
        return self._windows

    @property
    def k0(self):
        return 2 * np.pi / self.L

    def _per_window(self, f):
        values = np.array([f(w) for w in self.windows], dtype=float)
        sem = values.std(ddof=1) / math.sqrt(values.size) if values.size > 1 else float("nan")
        return fits.Estimate(float(values.mean()), float(sem))

    def viscosity_ratio(self, model="garzo_dufty") -> fits.Estimate:
        """η_mode over the model's η at the strips' (n, T) weighted alike (Σ P(−γ̇)/Σ η γ̇²)."""
        return self._per_window(lambda w: w.mode_sums["P_gamma"] / w.mode_sums[model])

    @property
    def D_perp(self) -> fits.Estimate:
        """η_mode/(m n̄ ω̄): the measured viscosity the shear mode feels, as a D⊥ per collision
        (the zeroth order's definition, uniform density)."""
        n_bar = self.N / self.L ** 2
        return self._per_window(lambda w: w.mode_sums["P_gamma"] / w.mode_sums["gamma2"]
                                / (MASS * n_bar * w.collision_rate))

    @property
    def D_perp_mode(self) -> fits.Estimate:
        """η_mode/(m n̄ F ω̄), F the mode's inertia (Window.mode_inertia): −d ln A/dτ over k0²
        that the measured stress gives the k0 mode; the decay rate's r/(2k0²) if A/v̄0 is
        stationary and P_xy is all that acts on it."""
        n_bar = self.N / self.L ** 2
        return self._per_window(lambda w: w.mode_sums["P_gamma"] / w.mode_sums["gamma2"]
                                / (MASS * n_bar * w.mode_inertia * w.collision_rate))

    @property
    def mode_inertia(self) -> fits.Estimate:
        """F = ⟨n u_k0²⟩/(n̄⟨u_k0²⟩) over the windows (1 + δñ/2 for δñ cos 2(k0y + θ))."""
        return self._per_window(lambda w: w.mode_inertia)

    @property
    def reduced_shear_rate(self) -> fits.Estimate:
        """a* = |γ̇|/ω_Enskog(n, T), γ̇²-weighted over the strips (Navier–Stokes assumes a* ≪ 1)."""
        def one(w):
            n = w.counts / (self.L ** 2 / self.n_strips)
            omega = theory.collision_frequency(n * np.pi / 4, w.temperature)
            a = np.abs(w.shear_rate) / omega
            return float(np.nansum(a * w.shear_rate ** 2) / np.nansum(w.shear_rate ** 2))
        return self._per_window(one)

    @property
    def kinetic_fraction(self) -> fits.Estimate:
        """The kinetic part's share of the mode-weighted stress."""
        return self._per_window(lambda w: float(
            np.nansum(-w.kinetic_stress * w.shear_rate)
            / np.nansum(-(w.kinetic_stress + w.collisional_stress) * w.shear_rate)))

    def strips(self) -> dict:
        """Per strip, in the frame of the shear phase ψ = k0 s + θ (binned as the strips):
        n/n̄, T/T̄, a*, η_eff/η_GD, η_eff/η_elastic-Enskog, η_eff/η_USF (both variants), mean
        and sem over the windows. Strips with |γ̇| < STEEP_FRACTION·max are kept but flagged (steep False)."""
        models = _models(self.alpha)
        h = self.L / self.n_strips
        edges = np.linspace(-np.pi, np.pi, self.n_strips + 1)
        columns = {k: [[] for _ in range(self.n_strips)] for k in
                   ("n_over_n_bar", "T_over_T_bar", "reduced_shear_rate",
                    "eta_over_garzo_dufty", "eta_over_elastic_enskog", "eta_over_non_newtonian",
                    "eta_over_non_newtonian_kinetic", "eta_over_rheology",
                    "normal_stress_over_p", "normal_stress_rheology_over_p", "steep")}
        for w in self.windows:
            centres = (np.arange(self.n_strips) + 0.5) * h
            psi = np.angle(np.exp(1j * (self.k0 * centres + w.phase)))
            n = w.counts / (h * self.L)
            P = w.kinetic_stress + w.collisional_stress
            eta_eff = -P / w.shear_rate
            steep = np.abs(w.shear_rate) > STEEP_FRACTION * np.nanmax(np.abs(w.shear_rate))
            omega = theory.collision_frequency(n * np.pi / 4, w.temperature)
            row = {"n_over_n_bar": n / (self.N / self.L ** 2),
                   "T_over_T_bar": w.temperature / w.T_bar,
                   "reduced_shear_rate": np.abs(w.shear_rate) / omega,
                   **{f"eta_over_{name}": eta_eff / model(n, w.temperature, w.shear_rate)
                      for name, model in models.items()},
                   # (P_ff − P_gg)/p, measured and the closure's, p the Enskog pressure
                   "normal_stress_over_p": w.normal_stress_difference / theory.pressure(
                       n, w.temperature, n * np.pi / 4, self.alpha),
                   "normal_stress_rheology_over_p": rheology_at(
                       self.alpha, n, w.temperature, w.shear_rate, "normal_stress_difference"),
                   "steep": steep.astype(float)}
            bins = np.clip(np.digitize(psi, edges) - 1, 0, self.n_strips - 1)
            for j, b in enumerate(bins):
                for key in columns:
                    columns[key][b].append(row[key][j])
        out = {"psi": (0.5 * (edges[1:] + edges[:-1])).tolist()}
        for key, cells in columns.items():
            out[key] = [float(np.mean(c)) if c else None for c in cells]
            if key != "steep":
                out[key + "_sem"] = [float(np.std(c, ddof=1) / math.sqrt(len(c)))
                                     if len(c) > 1 else None for c in cells]
        return out

    def steep_strip_ratio(self, model="garzo_dufty") -> fits.Estimate:
        """Mean over the steep strips (|γ̇| > STEEP_FRACTION max) of η_eff(s)/η_model(s)."""
        model_fn = _models(self.alpha)[model]
        h = self.L / self.n_strips

        def one(w):
            steep = np.abs(w.shear_rate) > STEEP_FRACTION * np.nanmax(np.abs(w.shear_rate))
            n = w.counts / (h * self.L)
            eta = -(w.kinetic_stress + w.collisional_stress) / w.shear_rate
            return float(np.nanmean((eta / model_fn(n, w.temperature, w.shear_rate))[steep]))
        return self._per_window(one)


def D_perp_from_decay_rate(rate, L):
    """r/(2k0²): the D⊥ a decay rate r of T̄(τ) reads as in the zeroth order (r = 2D⊥k0²)."""
    return rate / (2.0 * (2 * np.pi / L) ** 2)


MODELS = ("garzo_dufty", "elastic_enskog", "non_newtonian", "non_newtonian_kinetic", "rheology")
PHASE_COLUMNS = (("n_over_n_bar", "n/n̄"), ("T_over_T_bar", "T/T̄"), ("reduced_shear_rate", "a*"),
                 ("eta_over_garzo_dufty", "η_eff/η_GD"),
                 ("eta_over_elastic_enskog", "η_eff/η_Enskog"),
                 ("eta_over_non_newtonian", "η_eff/η_USF"),
                 ("eta_over_non_newtonian_kinetic", "η_eff/η_USF,kin"),
                 ("eta_over_rheology", "η_eff/η_rheology"),
                 ("normal_stress_over_p", "N1/p"), ("normal_stress_rheology_over_p",
                                                     "N1/p rheology"))


def _decay_D(run, L):
    """r/(2k0²) from the run's analysis.json T_decay_rate, None without one."""
    try:
        rate = json.loads((Path(run) / "analysis.json").read_text())["T_decay_rate"]["value"]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return None if rate is None else D_perp_from_decay_rate(rate, L)


def _over_runs(values):
    values = np.array([v for v in values if v is not None and np.isfinite(v)], dtype=float)
    if values.size == 0:
        return "—"
    if values.size == 1:
        return f"{values[0]:.3f}"
    return f"{values.mean():.3f} ± {values.std(ddof=1) / math.sqrt(values.size):.3f}"


def main(argv=None):
    import time

    parser = argparse.ArgumentParser(prog="python -m analysis viscosity",
                                     description=__doc__.split("\n")[0] + " (η_eff, D⊥), each "
                                     "late dump rebuilt in LAMMPS and run on.")
    parser.add_argument("run_dirs", nargs="+", metavar="RUN",
                        help="run folders written by python -m driver run (with late dumps)")
    parser.add_argument("--window-tau", type=float, default=WINDOW_TAU,
                        help="collisions per particle each late dump is run on for "
                             "(default: %(default)g)")
    parser.add_argument("--sample-tau", type=float, default=SAMPLE_TAU,
                        help="collisions per particle between stress samples and velocity "
                             "rescalings (default: %(default)g)")
    parser.add_argument("--strips", type=int, default=PROFILE_BINS,
                        help="strips along the gradient in which P_xy, n, T are measured "
                             "(default: %(default)s)")
    parser.add_argument("--json", action="store_true", help="print one JSON object per run")
    parser.add_argument("--phase-table", action="store_true",
                        help="also print the per-strip table over the runs, binned by the "
                             "shear phase (markdown)")
    args = parser.parse_args(argv)
    try:
        ShearViscosity(args.strips, args.window_tau, args.sample_tau)
    except ValueError as error:
        parser.error(str(error))
    done = []
    for run in args.run_dirs:
        start = time.perf_counter()
        try:
            v = ShearViscosity(args.strips, args.window_tau, args.sample_tau).compute(run)
        except NoShearState as error:
            print(f"{run}: skipped ({error})", file=sys.stderr)
            continue
        seconds = time.perf_counter() - start
        D_decay = _decay_D(run, v.L)
        done.append((v, D_decay))
        row = {"run": run, "N": v.N, "dumps": len(v.windows),
               **{f"eta_over_{m}": v.viscosity_ratio(m).as_dict() for m in MODELS},
               "D_perp": v.D_perp.as_dict(), "D_perp_mode": v.D_perp_mode.as_dict(),
               "mode_inertia": v.mode_inertia.as_dict(), "D_perp_from_decay_rate": D_decay,
               "reduced_shear_rate": v.reduced_shear_rate.as_dict(),
               "kinetic_fraction": v.kinetic_fraction.as_dict(), "seconds": round(seconds, 2)}
        if args.json:
            print(json.dumps(row))
        else:
            print(f"{run}: {len(v.windows)} dumps, {seconds:.1f} s; η_eff/η_GD "
                  f"{_fmt(v.viscosity_ratio('garzo_dufty'))}, /η_Enskog(α=1) "
                  f"{_fmt(v.viscosity_ratio('elastic_enskog'))}, /η_USF "
                  f"{_fmt(v.viscosity_ratio('non_newtonian'))}, /η_USF(kinetic part) "
                  f"{_fmt(v.viscosity_ratio('non_newtonian_kinetic'))}, /η_rheology "
                  f"{_fmt(v.viscosity_ratio('rheology'))}; D⊥ {_fmt(v.D_perp)}, "
                  f"of the mode (inertia {_fmt(v.mode_inertia)}) {_fmt(v.D_perp_mode)} "
                  f"(decay rate: {'—' if D_decay is None else f'{D_decay:.4f}'}); a* "
                  f"{_fmt(v.reduced_shear_rate)}; kinetic share {_fmt(v.kinetic_fraction)}")
    if len(done) >= 2 and not args.json:
        print(f"mean ± s.e. over the {len(done)} runs: " + "; ".join(
            [f"η_eff/η_{m} {_over_runs([v.viscosity_ratio(m).value for v, _ in done])}"
             for m in MODELS]
            + [f"D⊥ {_over_runs([v.D_perp.value for v, _ in done])}",
               f"inertia F {_over_runs([v.mode_inertia.value for v, _ in done])}",
               f"D⊥ of the mode {_over_runs([v.D_perp_mode.value for v, _ in done])}",
               f"r/(2k0²) {_over_runs([d for _, d in done])}",
               f"a* {_over_runs([v.reduced_shear_rate.value for v, _ in done])}",
               f"kinetic share {_over_runs([v.kinetic_fraction.value for v, _ in done])}"]))
    if args.phase_table and done:
        tables = [v.strips() for v, _ in done]
        print("| ψ (rad) | " + " | ".join(name for _, name in PHASE_COLUMNS) + " | steep |")
        print("|---" * (len(PHASE_COLUMNS) + 2) + "|")
        for j, psi in enumerate(tables[0]["psi"]):
            cells = [_over_runs([t[key][j] for t in tables]) for key, _ in PHASE_COLUMNS]
            steep = _over_runs([t["steep"][j] for t in tables])
            print(f"| {psi:+.2f} | " + " | ".join(cells) + f" | {steep} |")


def _fmt(e):
    return f"{e.value:.4f} ± {e.sem:.4f}"


if __name__ == "__main__":
    main()
