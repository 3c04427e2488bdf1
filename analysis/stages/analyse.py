"""Measure every quantity of docs/physics.md §4 from one run folder and compare with the theory.

    python -m analysis analyse RUN [--tau-fit-min 200]      → RUN/analysis.json

`analyse_run(run_dir)` returns {key: entry} where every entry is
    {"value", "sem", "window", "window_of", "theory", "theory_label", "label"}
("window" = [lo, hi] of the data used, in the variable "window_of"; null where no window
applies; "theory" null where the theory has no number; optional "theory_sem" when the
reference is itself measured, "theory_paper" for the paper's quoted value). Signs: dT_dn_ratio
is signed, the theory −|δT̃/δñ| (dense regions cold). Besides the entries, the key "meta"
holds the run's N, φ, α, final τ, and "skipped" the groups that could not be measured, with the
reason (e.g. a short run has no τ > 200 window). "regime_history" holds every dump's regime
(analysis/measure/regimes.py), "late_regime" the run's regime from its late dumps (the means the
sweep reads, with their window), "coarsening_history" ξ, ℓ, T̄ per dump and the coarsening exponents
(analysis/measure/coarsening.py) are entries beside their predictions. The group "viscosity" (analysis/stages/viscosity.py)
re-simulates VISCOSITY_WINDOW_TAU collisions per particle after each late dump in LAMMPS to
measure P_xy per strip (eta_eff, D_perp_measured_viscosity); it is skipped, with the reason, for
a folder whose run.json cannot be rebuilt (no contact_time, dt, …) or with no late dumps.

Partial data is refused: a folder that is not the complete run its run.json describes (status
not "complete", τ short of the end, a listed dump missing or cut, timeseries.csv empty or not
monotone: reading.partial_reasons) raises PartialRun, naming each problem. With
allow_partial=True (CLI --allow-partial) what is readable is analysed, and meta says
"partial": true with the reasons in "partial_reasons".

Where T̄ comes from: the residual of the shear fit (shear_fits.fit_shear_state) per dump, i.e. the
thermal velocities with the fitted k0 shear mode removed. Unlike coarse-grained cells, this reads
no shear gradient as heat (analysis/measure/fields.py quantifies that bias); the cell value is recorded
as "T_bar_cells" for comparison.

The dumps are read once, streamed through one MDAnalysis Universe (analysis/measure/frame_measures.py
FrameTable): each dump is measured once (shear fit, E, clusters, ξ, ℓ, early mode power) and
every group reads those numbers; only the last dump and, for the viscosity, the late ones are
kept whole.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

# the defaults of the per-run analysis (the CLI overrides them)
from analysis.measure.windows import (EARLY_RATES_WINDOW, ENERGY_DECAY_DECADES, GROWTH_TAU_MAX,
                                      HAFF_TAU_MAX, PROFILE_BINS, TAU_FIT_MIN,
                                      VISCOSITY_WINDOW_TAU)
from analysis.io import reading, trajectory
from analysis.io.entries import is_entry  # noqa: F401  (re-exported: the entry's reader)
from analysis.io.reading import PartialRun, RunFolderError  # noqa: F401  (PartialRun re-exported)
from analysis.fitting import clock_fits, fits, growth_fits, shear_fits
from analysis.measure import coarsening, frame_measures, regimes
from analysis.models import theory, transport
from analysis.stages import viscosity
from physics.contracts import MASS, T0, finite_or_none, write_json_atomic



# ---------------------------------------------------------------- entries

def entry(value, sem=None, window=None, window_of=None, theory=None, theory_label=None,
          label="", theory_sem=None):
    """One analysis.json entry; an `fits.Estimate` may be passed as value.

    theory_sem: set when the reference is itself a measurement (a consistency check).
    """
    if isinstance(value, fits.Estimate):
        value, sem = value.value, value.sem
    item = {"value": value if isinstance(value, str) else finite_or_none(value),
            "sem": finite_or_none(sem),
            "window": None if window is None else [finite_or_none(w) for w in window],
            "window_of": window_of, "theory": finite_or_none(theory), "theory_label": theory_label,
            "label": label}
    if theory_sem is not None:
        item["theory_sem"] = finite_or_none(theory_sem)
    return item


# ---------------------------------------------------------------- per-frame measurements
# The kernels of one dump and the one pass over a run's dumps live in
# analysis/measure/frame_measures.py; every group below reads its FrameTable.

def temperature_history(measures):
    """τ and T̄ (Estimate) of every measured dump (FrameMeasure), T̄ from its shear fit."""
    return np.array([m.tau for m in measures]), [m.shear.T_bar for m in measures]


# ---------------------------------------------------------------- groups of quantities

def _final_state(frame, measure, N, phi, alpha, n_bins):
    """The last dump (`frame`, whole) with its FrameMeasure."""
    shear = measure.shear
    E = measure.energy
    T = shear.T_bar
    v0 = np.sqrt(2.0 * T.value / MASS)
    E_over_T = E / T.value
    fields, profile = frame_measures.profiles_of(frame, shear, n_bins)
    gradient = "y" if shear.gradient_axis == 1 else "x"
    profiles = shear_fits.fit_density_temperature_profiles(
        profile.centers, profile.delta_n, profile.delta_T, shear.k0, shear.phase.value)
    at = f"at τ = {frame.tau:g}"
    return {
        "shear_flow_axis": entry(shear.flow_direction,
                                 label=f"direction of the shear flow {at} (varies along "
                                       f"{gradient})"),
        "shear_amplitude_over_v0": entry(shear.scaled_amplitude,
                                         theory=theory.shear_amplitude(N, phi, alpha),
                                         theory_label="A0",
                                         label=f"A/v̄0 {at}"),
        "shear_amplitude": entry(shear.amplitude, label=f"A {at} (σ/time)"),
        "shear_phase": entry(shear.phase, label=f"θ {at} (rad)"),
        "other_shear_amplitude": entry(shear.other_amplitude,
                                       label=f"amplitude of the other shear state {at} (σ/time)"),
        "E_over_T": entry(E_over_T, sem=E_over_T * T.sem / T.value,
                          theory=theory.energy_over_temperature(N, phi, alpha),
                          theory_label="dγ0/(2x)", label=f"E/T̄ {at}"),
        "T_bar": entry(T, label=f"T̄ {at} (T0)"),
        "T_bar_cells": entry(fields.T_bar, sem=fields.T_bar_sem,
                             label=f"T̄ from {fields.cells_per_side}² cells {at} (T0)"),
        "E": entry(E, sem=0.0, label=f"E per particle {at} (T0)"),
        "v0": entry(v0, sem=0.5 * v0 * T.sem / T.value, label=f"v̄0 {at} (σ/time)"),
        "dT_dn_ratio": entry(profiles.ratio, window=profiles.density.window, window_of=gradient,
                             theory=-theory.density_temperature_ratio(phi, alpha),
                             theory_label="−|δT̃/δñ| (opposite phase)",
                             label=f"δT̃/δñ amplitude ratio {at}"),
        "dn_amplitude": entry(profiles.density.amplitude, window=profiles.density.window,
                              window_of=gradient,
                              label=f"δñ amplitude on +cos2(k0{gradient}+θ) {at}"),
        "dT_amplitude": entry(profiles.temperature.amplitude, window=profiles.density.window,
                              window_of=gradient,
                              label=f"δT̃ amplitude on +cos2(k0{gradient}+θ) {at}"),
        "dn_phase_shift": entry(profiles.density.phase_shift, theory=0.0,
                                theory_label="in phase",
                                label=f"δñ phase shift {at} (rad)"),
        "dT_phase_shift": entry(profiles.temperature.phase_shift, theory=0.0,
                                theory_label="in phase",
                                label=f"δT̃ phase shift {at} (rad)"),
    }


def _temperature_decay(measures, N, phi, alpha, tau_fit_min):
    tau, T = temperature_history(measures)
    decay = fits.fit_temperature_decay(tau, [t.value for t in T], tau_min=tau_fit_min)
    return {
        "T_e_fit": entry(decay.T_e, window=decay.window, window_of="tau",
                         label="T_e from T̄(τ) ≃ T_e exp(−rτ) at the dumps (T0)"),
        "T_decay_rate": entry(decay.rate, window=decay.window, window_of="tau",
                              theory=theory.temperature_decay_rate(N, phi, alpha),
                              theory_label="2x", label="r of T̄(τ) at the dumps (per collision)"),
    }


def _temperature_from_omega(timeseries, N, phi, alpha, tau_fit_min, T_e_fit=None):
    """T_e and r from ω(t); compared with the dumps' T_e fit when there is one."""
    omega0 = theory.collision_frequency(phi, T=T0)
    from_omega = clock_fits.temperature_from_collision_rate(timeseries["t"], timeseries["tau"],
                                                            omega0, tau_min=tau_fit_min, T0=T0)
    reference = {} if T_e_fit is None else {"theory": T_e_fit["value"],
                                            "theory_sem": T_e_fit["sem"],
                                            "theory_label": "T_e of the T̄ fit"}
    return {
        "T_e_from_omega": entry(from_omega.T_e, window=from_omega.window, window_of="tau",
                                label="T_e from ω(t), dτ/dt = ω0 (T̄/T0)^½ (T0)", **reference),
        "T_decay_rate_from_omega": entry(from_omega.rate, window=from_omega.window,
                                         window_of="tau",
                                         theory=theory.temperature_decay_rate(N, phi, alpha),
                                         theory_label="2x", label="r from ω(t) (per collision)"),
    }


def _tail(timeseries, N, phi, alpha, tau_fit_min):
    tau, t, E = timeseries["tau"], timeseries["t"], timeseries["E"]
    late = tau >= tau_fit_min
    if not late.any():
        raise ValueError(f"no record with τ >= {tau_fit_min} (last τ = {tau.max():g})")
    tail = fits.fit_tail(t, E, N, t_min=float(t[late].min()))
    return {
        "B": entry(tail.B, window=tail.window, window_of="t",
                   theory=theory.tail_amplitude_B(phi, alpha), theory_label="dγ0T0/(2ω0²x³N³)",
                   label="B of E ≃ B N³/(t − t_e)²") | {"theory_paper": theory.B_PAPER},
        "t_e": entry(tail.t_e, window=tail.window, window_of="t",
                     label="t_e of E ≃ B N³/(t − t_e)² (time)"),
    }


def _energy_decay(timeseries, decades=ENERGY_DECAY_DECADES):
    """β of E ∝ t^−β: the slope of ln E on ln t (block means) over the run's last `decades` of
    real time. No single theory value: 2 for Haff's law and for the shear state's tail at
    t ≫ |t_e|, about 1 where clusters coarsen (docs/stability-diagram.md)."""
    t, E = np.asarray(timeseries["t"], dtype=float), np.asarray(timeseries["E"], dtype=float)
    usable = (t > 0) & (E > 0)
    if usable.sum() < 3:
        raise ValueError("fewer than 3 records with t > 0 and E > 0")
    log_t, log_E = np.log(t[usable]), np.log(E[usable])
    fit = fits.fit_line_block_means(log_t, log_E, x_min=log_t[-1] - decades * math.log(10.0))
    return {"E_decay_exponent": entry(-fit.slope, sem=fit.slope_sem,
                                      window=[math.exp(fit.window[0]), math.exp(fit.window[1])],
                                      window_of="t",
                                      label=f"β of E ∝ t^−β over the last {decades:g} decade(s) "
                                            f"of t (2: Haff, shear tail; ~1: clusters)")}


def _haff(timeseries, phi, alpha, haff_tau_max):
    tau, t, E = timeseries["tau"], timeseries["t"], timeseries["E"]
    energy = fits.fit_exponential_decay(tau, E, x_max=haff_tau_max)
    g0_measured = 0.5 * energy.rate.value
    g0 = theory.gamma0(alpha)
    omega0 = clock_fits.initial_collision_frequency(t, tau, g0_measured, tau_max=haff_tau_max)
    return {
        "gamma0_haff": entry(g0_measured, sem=0.5 * energy.rate.sem,
                             window=energy.window, window_of="tau", theory=g0,
                             theory_label="(1 − α²)/(2d)",
                             label="γ0 from E(τ) ≃ E0 exp(−2γ0τ)"),
        "E0_haff": entry(energy.amplitude, window=energy.window, window_of="tau", theory=T0,
                         theory_label="T0", label="E0 of the Haff fit (T0)"),
        "omega0": entry(omega0, window=[0.0, haff_tau_max], window_of="tau",
                        theory=theory.collision_frequency(phi, T=T0), theory_label="Enskog",
                        label="ω at t = 0 from exp(γ0τ) = 1 + γ0ω0t, measured γ0 (per time)"),
    }


def _early_window(timeseries, window):
    tau = np.asarray(timeseries["tau"], dtype=float)
    lo, hi = window
    inside = (tau >= lo) & (tau <= (np.inf if hi is None else hi))
    if inside.sum() < 3:
        raise ValueError(f"the τ window {tuple(window)} holds {int(inside.sum())} records "
                         f"(need >= 3): the run reaches τ = {tau.max():.3g}")
    return (np.asarray(timeseries[k], dtype=float)[inside] for k in ("tau", "t", "E"))


def collision_rate_ratio(timeseries, phi, window=EARLY_RATES_WINDOW) -> float:
    """Δτ / (ω_E(T0) ∫ √(E/T0) dt) over the τ window (records of timeseries.csv): the collision
    frequency over Enskog's at E = T, 1 for inelastic hard disks (soft disks: first order in
    κ below)."""
    tau, t, E = _early_window(timeseries, window)
    expected = theory.collision_frequency(phi, T=T0) * np.trapezoid(np.sqrt(E / T0), t)
    return float((tau[-1] - tau[0]) / expected)


def cooling_rate_ratio(timeseries, alpha, window=EARLY_RATES_WINDOW) -> float:
    """−d ln E/dτ (least squares over the τ window) over Haff's 2γ0 = (1 − α²)/2: 1 for
    inelastic hard disks in homogeneous cooling."""
    tau, _, E = _early_window(timeseries, window)
    slope = np.polyfit(tau, np.log(E), 1)[0]
    return float(-slope / (2.0 * theory.gamma0(alpha)))


def early_rates(timeseries, phi, alpha, window=EARLY_RATES_WINDOW) -> dict:
    """Both early rates: the one implementation (analysis.json, hence the sweep and the
    stiff-limit stage, and analysis.stages.convergence's grid read these)."""
    return {"collision_rate": collision_rate_ratio(timeseries, phi, window),
            "cooling_rate": cooling_rate_ratio(timeseries, alpha, window)}


def _early_rates(timeseries, phi, alpha):
    rates = early_rates(timeseries, phi, alpha)
    window = list(EARLY_RATES_WINDOW)
    return {
        "collision_rate": entry(rates["collision_rate"], window=window, window_of="tau",
                                theory=1.0, theory_label="Enskog",
                                label="collision frequency over Enskog's at E = T"),
        "cooling_rate": entry(rates["cooling_rate"], window=window, window_of="tau",
                              theory=1.0, theory_label="Haff",
                              label="−d ln E/dτ over Haff's (1 − α²)/2"),
    }


def _late_state_averages(measures, N, phi, alpha, tau_fit_min):
    """A/v̄0 and E/T̄ averaged over the dumps with τ >= tau_fit_min (both constant there in
    theory); the sem is the scatter between dumps, so it includes the state's fluctuations."""
    late = [m for m in measures if m.tau >= tau_fit_min]
    if len(late) < 3:
        raise ValueError(f"{len(late)} dumps with τ >= {tau_fit_min}; at least 3 are needed")
    scaled = np.array([m.shear.scaled_amplitude.value for m in late])
    ratio = np.array([m.energy / m.shear.T_bar.value for m in late])
    window = [late[0].tau, late[-1].tau]

    def mean_sem(values):
        return values.mean(), values.std(ddof=1) / np.sqrt(values.size)

    # the premise of the E tail: E ∝ T̄ in the late state. Measured as the change of E/T̄ over
    # the window from a log-linear fit through the late dumps (1 when stationary)
    taus = np.array([m.tau for m in late])
    drift = fits.fit_exponential_decay(taus, ratio)
    span = taus[-1] - taus[0]
    change = math.exp(-drift.rate.value * span)
    return {
        "E_over_T_change": entry(change, sem=change * span * drift.rate.sem, window=window,
                                 window_of="tau", theory=1.0, theory_label="stationary",
                                 label="E/T̄ at the window's end over its start (log-linear "
                                       "fit through the late dumps)"),
        "shear_amplitude_over_v0_late": entry(*mean_sem(scaled), window=window, window_of="tau",
                                              theory=theory.shear_amplitude(N, phi, alpha),
                                              theory_label="A0",
                                              label=f"A/v̄0, mean over {len(late)} late dumps"),
        "E_over_T_late": entry(*mean_sem(ratio), window=window, window_of="tau",
                               theory=theory.energy_over_temperature(N, phi, alpha),
                               theory_label="dγ0/(2x)",
                               label=f"E/T̄, mean over {len(late)} late dumps"),
    }


def _viscosity(run_dir, settings, frames, N, phi, alpha, tau_fit_min, window_tau,
               decay_rate=None):
    """η_eff of the late shear state from the strips' P_xy (analysis/stages/viscosity.py), its ratio
    to the Navier–Stokes models at the strips' n, T, and the D⊥ it gives beside the one the
    decay rate of T̄ reads as (r/(2k0²))."""
    if not window_tau:
        raise ValueError("viscosity window 0 (--viscosity-window-tau 0): not measured")
    if N > viscosity.N_MAX:
        raise ValueError(f"N = {N} > {viscosity.N_MAX} (analysis/stages/viscosity.py N_MAX): the "
                         f"LAMMPS rebuild of each late dump costs ~0.3 s x N/400 "
                         f"({0.3 * N / 400:.0f} s a dump here) in one process; not measured")
    try:
        measured = viscosity.ShearViscosity(window_tau=window_tau, tau_min=tau_fit_min,
                                            sample_tau=min(viscosity.SAMPLE_TAU, window_tau))
        measured.compute(run_dir, frames=frames, settings=settings)
    except RuntimeError as error:     # LAMMPS or the plugin missing or refusing the state
        raise ValueError(f"the LAMMPS rebuild failed: {error}") from None
    window = [measured.windows[0].tau, measured.windows[-1].tau]
    at = f"{len(measured.windows)} late dumps, {window_tau:g} collisions per particle each"
    out = {}
    for model, label in (("garzo_dufty", "Garzó–Dufty η"), ("elastic_enskog", "Enskog (α = 1) η"),
                         ("non_newtonian", "USF Grad/BGK η(ã)"),
                         ("non_newtonian_kinetic", "USF Grad/BGK η(ã) on η − d/(d+2)η_b")):
        out[f"viscosity_ratio_{model}"] = entry(
            measured.viscosity_ratio(model), window=window, window_of="tau", theory=1.0,
            theory_label=f"{label} at the strips' n, T",
            label=f"η_eff/η from P_xy per strip, γ̇²-weighted ({at})")
    D_decay = None
    if decay_rate is not None and decay_rate.get("value") is not None:
        L = float(settings["L"])
        D_decay = {"value": viscosity.D_perp_from_decay_rate(decay_rate["value"], L),
                   "sem": viscosity.D_perp_from_decay_rate(decay_rate["sem"] or 0.0, L)}
        out["D_perp_from_decay_rate"] = entry(
            D_decay["value"], sem=D_decay["sem"], window=decay_rate.get("window"),
            window_of="tau",
            label=f"r/(2k0²): the D⊥ the decay rate of T̄ reads as (σ² per collision; zeroth "
                  f"order: Enskog's {theory.D_perp_enskog(phi):.3f}, the gap of T_decay_rate)")
    out["D_perp_measured_viscosity"] = entry(
        measured.D_perp, window=window, window_of="tau",
        label=f"η_mode/(m n̄ ω) from P_xy per strip (σ² per collision; Garzó–Dufty at n̄: "
              f"{transport.D_perp_of_model(phi, alpha):.3f}; {at})")
    out["mode_inertia"] = entry(measured.mode_inertia, window=window, window_of="tau",
                                label="⟨n u_k0²⟩/(n̄⟨u_k0²⟩): the k0 mode's momentum over n̄A")
    out["D_perp_mode_from_stress"] = entry(
        measured.D_perp_mode, window=window, window_of="tau",
        theory=None if D_decay is None else D_decay["value"],
        theory_sem=None if D_decay is None else D_decay["sem"],
        theory_label="r/(2k0²) of this run" if D_decay else None,
        label="η_mode/(m n̄ F ω): −d ln A/dτ over k0² by the measured stress and the mode's "
              "inertia F (σ² per collision)")
    out["reduced_shear_rate"] = entry(measured.reduced_shear_rate, window=window,
                                      window_of="tau",
                                      label="a* = |γ̇|/ω_Enskog(n, T) per strip, γ̇²-weighted")
    out["viscosity_kinetic_fraction"] = entry(measured.kinetic_fraction, window=window,
                                              window_of="tau",
                                              label="kinetic share of the γ̇²-weighted P_xy")
    out["eta_eff_strips"] = {**measured.strips(),
                             "label": "per shear-phase bin ψ = k0s + θ: mean (and sem) over "
                                      "the late dumps of n/n̄, T/T̄, a*, η_eff/η of each model; "
                                      "steep: share of entries with |γ̇| > half its max"}
    return out


def _growth(table, growth_tau_max):
    """The power history of the unstable shear modes at the early dumps. One run holds one
    realisation of each mode (two independent vectors per |k|), too few to fit z⊥(k) alone: the
    sweep fits it to the mean over seeds (analysis/stages/sweep.py)."""
    early = [m for m in table.measures if frame_measures.is_early(m.tau, growth_tau_max)]
    if len(early) < 3:
        raise ValueError(f"{len(early)} dumps with τ <= {growth_tau_max}; at least 3 are "
                         f"needed")
    k = table.mode_k
    if k.size < 1:
        raise ValueError("no unstable shear mode (k0 >= k*⊥)")
    power = np.array([m.mode_power for m in early])
    return {"mode_power": {"tau": [m.tau for m in early], "k": k.tolist(),
                           "power": power.tolist(),
                           "label": "|ũ_k⊥|² over its incoherent floor, per unstable |k|, "
                                    "at the early dumps (1 for noise)"}}


def _classified(measures, N):
    """regimes.classify_frames of the dumps `measures` (FrameMeasure), from their numbers."""
    return regimes.classify_measured([m.shear.scaled_amplitude.value for m in measures],
                                     [m.clusters for m in measures], N)


def _regime_history(measures, N):
    """Every dump's regime on its own (analysis/measure/regimes.py regime_history): clusters near a
    threshold can come and go before the late dumps the run's regime is read from."""
    return {"regime_history": [{"tau": float(m.tau), **_classified([m], N).as_dict()}
                               for m in measures]}


def _late_regime(measures, N):
    """The run's regime from its late dumps (regimes.classify_frames of regimes.late_frames), with
    the window it was read from: the sweep reads it here instead of the dumps."""
    late = regimes.late_frames(measures)
    return {"late_regime": {**_classified(late, N).as_dict(),
                            "late_from": regimes.LATE_FROM, "window": [late[0].tau, late[-1].tau],
                            "window_of": "tau"}}


def _coarsening_history(measures):
    """ξ(τ), ℓ(τ) (analysis/measure/coarsening.py) and T̄ (shear-fit residual) at every dump."""
    history = coarsening.lengths_table([m.tau for m in measures], [m.t for m in measures],
                                       [(m.xi, m.ell) for m in measures])
    history["T_bar"] = [t.value for t in temperature_history(measures)[1]]
    history["label"] = ("per dump: ξ from the transverse velocity structure factor, ℓ from "
                        "S(k) (σ), T̄ from the shear fit's residual (T0)")
    return {"coarsening_history": history}


def _coarsening(history, timeseries, tau_fit_min):
    """The coarsening exponents over the late window τ >= tau_fit_min, each with the
    literature's prediction in "prediction", "prediction_label" (coarsening.PREDICTIONS): ξ, ℓ ∝ τ^p from the dumps, E ∝ τ^−β from the
    timeseries, T̄ ∝ t^−β from the dumps (E ∝ t^−β is _energy_decay's)."""
    if history is None:
        raise ValueError("no coarsening_history (its group was skipped)")
    tau, t = np.asarray(history["tau"], dtype=float), np.asarray(history["t"], dtype=float)
    late_t = t[tau >= tau_fit_min]
    series = {"xi_growth_exponent": (tau, history["xi"], tau_fit_min, 1.0, "ξ ∝ τ^p"),
              "ell_growth_exponent": (tau, history["ell"], tau_fit_min, 1.0, "ℓ ∝ τ^p"),
              "E_decay_exponent_tau": (timeseries["tau"], timeseries["E"], tau_fit_min, -1.0,
                                       "E ∝ τ^−β"),
              "T_decay_exponent": (t, history["T_bar"],
                                   float(late_t.min()) if late_t.size else None, -1.0,
                                   "T̄ ∝ t^−β")}
    out = {}
    for key, (x, y, x_min, sign, law) in series.items():
        variable, prediction, reference = coarsening.PREDICTIONS[key]
        try:
            if x_min is None:
                raise ValueError(f"no dump with τ >= {tau_fit_min:g}")
            estimate, window = coarsening.power_law_exponent(x, np.asarray(y, dtype=float),
                                                             x_min=x_min)
        except ValueError as error:
            out[key] = entry(None, label=f"{law}: not measured ({error})")
            continue
        # the literature's law for large boxes beside it, not as "theory": a box that settles
        # into the shear state reads its finite size, which the report must not call a fault
        out[key] = entry(sign * estimate.value, sem=estimate.sem, window=window,
                         window_of=variable,
                         label=f"{law} over the late window (τ >= {tau_fit_min:g})") | {
            "prediction": prediction, "prediction_label": reference}
    return out


# ---------------------------------------------------------------- the whole run

def analyse_run(run_dir, tau_fit_min=TAU_FIT_MIN, haff_tau_max=HAFF_TAU_MAX,
                growth_tau_max=GROWTH_TAU_MAX, profile_bins=PROFILE_BINS,
                allow_partial=False, viscosity_window_tau=VISCOSITY_WINDOW_TAU) -> dict:
    """Every §4 quantity of one run folder (ARCHITECTURE.md formats) with its theory value.
    A folder that is not a complete run raises PartialRun unless allow_partial."""
    if not (math.isfinite(viscosity_window_tau) and viscosity_window_tau >= 0):
        raise ValueError(f"viscosity_window_tau must be >= 0 collisions per particle (0 skips "
                         f"the measured viscosity), got {viscosity_window_tau!r}")
    settings = reading.read_settings(run_dir)
    partial = reading.partial_reasons(run_dir, settings)
    if partial and not allow_partial:
        raise PartialRun(f"{run_dir} is not a complete run: {'; '.join(partial)}. Analyse it "
                         f"anyway with --allow-partial (analysis.json then says partial)")
    timeseries = reading.read_timeseries(run_dir)
    N, phi, alpha = int(settings["N"]), float(settings["phi"]), float(settings["alpha"])
    # one streamed pass over the dumps; whole frames kept only for the viscosity's rebuild
    rebuilds = bool(viscosity_window_tau) and N <= viscosity.N_MAX
    table = frame_measures.FrameTable(phi, alpha, growth_tau_max,
                                      keep_from_tau=tau_fit_min if rebuilds else None)
    try:
        table.compute(run_dir, skip_damaged=allow_partial)
    except trajectory.NoReadableDump:
        raise reading.RunFolderError(f"run folder {run_dir} has no readable dumps") from None
    measures, final = table.measures, table.last_frame
    result = {"meta": {"run_dir": str(run_dir), "N": N, "phi": phi, "alpha": alpha,
                       "tau_final": float(final.tau), "tau_fit_min": tau_fit_min,
                       "haff_tau_max": haff_tau_max, "growth_tau_max": growth_tau_max,
                       "status": settings.get("status"), "partial": bool(partial),
                       **({"partial_reasons": partial} if partial else {})},
              "skipped": {}}
    groups = {
        "final_state": lambda: _final_state(final, measures[-1], N, phi, alpha, profile_bins),
        "temperature_decay": lambda: _temperature_decay(measures, N, phi, alpha, tau_fit_min),
        "temperature_from_omega": lambda: _temperature_from_omega(
            timeseries, N, phi, alpha, tau_fit_min, result.get("T_e_fit")),
        "tail": lambda: _tail(timeseries, N, phi, alpha, tau_fit_min),
        "haff": lambda: _haff(timeseries, phi, alpha, haff_tau_max),
        "energy_decay": lambda: _energy_decay(timeseries),
        "early_rates": lambda: _early_rates(timeseries, phi, alpha),
        "late_state": lambda: _late_state_averages(measures, N, phi, alpha, tau_fit_min),
        "growth": lambda: _growth(table, growth_tau_max),
        "regime_history": lambda: _regime_history(measures, N),
        "late_regime": lambda: _late_regime(measures, N),
        "coarsening_history": lambda: _coarsening_history(measures),
        "coarsening": lambda: _coarsening(result.get("coarsening_history"), timeseries,
                                          tau_fit_min),
        "viscosity": lambda: _viscosity(run_dir, settings, table.kept_frames, N, phi, alpha,
                                        tau_fit_min, viscosity_window_tau,
                                        result.get("T_decay_rate")),
    }
    uses_timeseries = ("temperature_from_omega", "tail", "haff", "early_rates", "energy_decay",
                       "coarsening")
    for name, measure in groups.items():
        if name in uses_timeseries and timeseries["tau"].size < 2:   # partial: header only
            result["skipped"][name] = f"timeseries.csv has {timeseries['tau'].size} rows"
            continue
        try:  # a short or early-stopped run lacks some windows: record why, keep the rest
            result.update(measure())
        except ValueError as error:
            result["skipped"][name] = str(error)
    return result


def write_analysis(run_dir, **options) -> Path:
    result = analyse_run(run_dir, **options)
    path = Path(run_dir) / "analysis.json"
    return write_json_atomic(path, result, indent=2)  # a reader never sees a half-written file


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m analysis analyse", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run_dir", help="run folder (run.json, timeseries.csv, dumps/)")
    # the measurement windows (analysis/measure/windows.py): flag, type, default, meaning
    for flag, kind, default, meaning in (
            ("--tau-fit-min", float, TAU_FIT_MIN, "start of the late-time window, in "
             "collisions per particle τ: the T̄ and E-tail fits and the late means use τ >= "
             "this"),
            ("--haff-tau-max", float, HAFF_TAU_MAX, "end of the homogeneous-cooling window of "
             "the Haff fit, in τ"),
            ("--growth-tau-max", float, GROWTH_TAU_MAX, "last dump (in τ) of the early "
             "shear-mode power, the linear growth window"),
            ("--profile-bins", int, PROFILE_BINS, "strips along the gradient for the δñ, δT̃ "
             "profiles and the viscosity"),
            ("--viscosity-window-tau", float, VISCOSITY_WINDOW_TAU, "collisions per particle "
             "re-simulated after each late dump for the measured viscosity (0: skip it)")):
        parser.add_argument(flag, type=kind, default=default,
                            help=meaning + " (default: %(default)s)")
    parser.add_argument("--allow-partial", action="store_true",
                        help="analyse a folder that is not a complete run (still running, "
                             "cut short, a dump missing): analysis.json meta then says "
                             "\"partial\": true with the reasons")
    args = parser.parse_args(argv)
    if not (math.isfinite(args.viscosity_window_tau) and args.viscosity_window_tau >= 0):
        parser.error(f"--viscosity-window-tau must be >= 0 (0 skips it), got "
                     f"{args.viscosity_window_tau:g}")
    try:
        path = write_analysis(args.run_dir, tau_fit_min=args.tau_fit_min,
                              haff_tau_max=args.haff_tau_max,
                              growth_tau_max=args.growth_tau_max,
                              profile_bins=args.profile_bins, allow_partial=args.allow_partial,
                              viscosity_window_tau=args.viscosity_window_tau)
    except (RunFolderError, PartialRun, FileNotFoundError) as error:
        print(f"python -m analysis analyse: {error}", file=sys.stderr)
        return 2
    result = json.loads(path.read_text())
    if result["meta"]["partial"]:
        print(f"warning: {args.run_dir} is partial: {'; '.join(result['meta']['partial_reasons'])}",
              file=sys.stderr)
    print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
