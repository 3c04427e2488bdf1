"""The N-sweep: per-N statistics over seeds and the size exponent of the t^-2 tail.

Reads run folders (``RUN/run.json`` for the settings, ``RUN/analysis.json`` for the measured
quantities), groups them by N, and writes the sweep summary::

    python -m analysis sweep --runs RUN [RUN ...] --out results/summary.json

Summary layout (read by other tools; keep the names)::

    {"runs": [ {"N", "phi", "alpha", "seeds", "tau_end", "kappa", "steps_per_contact",
                "<key>": {"mean", "sem"}, "<key>_theory": value, ...}, ... one per N ],
     "sweep": {"exponent": {"mean", "sem"}, "exponent_theory", "B": {"mean", "sem"},
               "B_theory", "B_paper", "chi2", "dof", "N_fit", ["note"], ["skipped"],
               "exponent_hydro", "N_fit_hydro", "exponent_rheology", "N_fit_rheology",
               "exponent_measured_viscosity", "N_fit_measured_viscosity"},
     "scenes": [ {"phi", "alpha", "N", "regime_measured", "regime_theory", "k0",
                  "kstar_perp", "kstar_H", "seeds", "regime_seeds", ["regime_history"],
                  ["transient_clusters"], ["coarsening"], ...}, ... one per (φ, α, N) ],
     ["coarsening"]: the one scenes entry's, when there is one,
     "regime_agreement": {"agree", "total"}}

Scenes: the runs may come from several (φ, α) scenes, each an N-sweep at fixed φ and α (the
pipeline's config `scenes:`). The settings of SWEEP_SETTINGS must agree within a scene (its
accuracy and τ_end may differ from another scene's). "runs" then holds one entry per (φ, α, N),
sorted by φ, α, N; "sweep" (the N-sweep's fit) is there for one scene only, and several scenes
give "sweeps": [{"phi", "alpha", <sweep keys>}, ... one per scene] instead.

Regimes (analysis/measure/regimes.py): every run is classified from its late dumps
(τ ≥ LATE_FROM·τ_last) by its analysis (analysis.json "late_regime"; the sweep reads no dump; an
analysis.json without it, from an older analysis, leaves the seed unclassified with the reason
"analyse the run again" in "regime_note"); a size's "regime_measured" is the regime most of
its seeds show ("mixed" when none has more than half of them; null when no seed could be
classified, with the reason in "regime_note"), beside the linear theory's regime of its k0.
"regime_agreement" counts the sizes whose measured regime is the theory's, over the sizes
measured. Each scenes entry also carries the seed mean of "E_decay_exponent" (β of E ∝ t^−β
over the last decade of t, analysis.json): how E(t) decays in that regime.
Regimes in time: where the runs' analysis.json have "regime_history" (every dump classified
alone), the entry lists it per seed and says in "transient_clusters" whether some dump had
clusters, from which τ, and whether the last dump no longer has them (regime_history_entry):
near k*_H clusters form and dissolve before the late dumps the regime is read from.
Coarsening: "coarsening" holds, per exponent of analysis/measure/coarsening.py (ξ, ℓ growth; E, T̄
decay), the seed statistics below with the union of the seeds' windows and the literature's
prediction (coarsening_entry).

Hydrodynamics (analysis/models/hydrodynamics.py, `hydro=True`, the default of the command line): per N
the 1D granular Navier–Stokes solution of the same (φ, α, N) to the runs' τ_end, read as the runs
are read, as plain numbers beside the measured ones: "<key>_hydro" for shear_amplitude_over_v0,
E_over_T, decay_rate (of T̄(τ)), B, dT_dn_ratio, dn_amplitude, dT_amplitude, plus D_perp_hydro
and "hydro" (model, grid points, steps, t_e, the change of E/T̄ over the late window,
the largest reduced shear rate a* = |∂yu_x|/ω).
B_hydro follows the runs' stationarity rule (STATIONARY_CHANGE_MAX). sweep "exponent_hydro" is
the slope of ln(B_hydro·N³) on ln N over the sizes of the measured fit (N_fit; all sizes with a
B_hydro if that has fewer than 2): a deterministic solution has no standard error. The same
solver with the non-Newtonian stress of analysis/models/rheology.py (closure "rheology") gives
"<key>_rheology", "rheology" (its meta) and sweep "exponent_rheology", "N_fit_rheology", read
alike; neither takes anything from the runs but α, φ, N and τ_end. E_over_T is E over the
spatial mean of T(y) (as the runs' E/T̄), E_over_T_thermal over the density-weighted mean.

The measured viscosity (analysis/stages/viscosity.py, analysis.json group "viscosity"): per N the seed
means of VISCOSITY_QUANTITIES (NaN where a run has none: a short run, or the group switched
off), and the zeroth-order theory evaluated with the D⊥ the measured shear stress gives the k0
mode (D_perp_mode_from_stress) in place of Enskog's: "<key>_measured_viscosity" for
shear_amplitude_over_v0, E_over_T, decay_rate and B. Nothing in it is fitted to the shear state:
D⊥ comes from P_xy and the shear rate alone. sweep "exponent_measured_viscosity" is the slope of
ln(B_measured_viscosity·N³) on ln N over the measured fit's sizes, as for the hydrodynamics.

Statistics: over the seeds of one N, "mean" is the seed mean and "sem" the standard error of
that mean, std(ddof=1)/sqrt(n). With a single seed there is no spread to use: the run's own
standard error (from analysis.json) is reported instead. A quantity whose analysis group was
skipped (analysis.json "skipped", e.g. no τ > 200 window in a short run) is NaN (null in the
JSON), and the reasons are listed under sweep "skipped"; a quantity missing without such a
reason is an error. A run that stalled, or whose E/T̄ is not stationary over the late window
(STATIONARY_CHANGE_MAX), keeps its other quantities but not B and t_e: the tail law assumes both.

The exponent: the tail E ≃ B N^{6/d}/(t − t_e)² has amplitude B·N³ (d = 2); the theory says B
does not depend on N, so B·N³ ∝ N³. We fit ln(B·N³) = p ln N + c by weighted least squares,
weights 1/σ² with σ = sem(B)/B (the log's standard error). The covariance is the absolute one
from those sems, inflated by sqrt(χ²/dof) when the scatter between sizes exceeds them (Birge
ratio; a scatter below the sems is not used to shrink the error). sweep "B" is the
inverse-variance mean of the per-N B (the tail amplitude if the exponent is 3). With few seeds
the per-N sems are themselves uncertain (2 seeds: one degree of freedom each), and so are the
weights and the exponent's error.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from analysis.io.reading import read_settings
from analysis.fitting import growth_fits
from analysis.fitting.least_squares import weighted_least_squares
from analysis.measure import coarsening, regimes
from analysis.models import hydrodynamics, theory
from analysis.models.theory import TAIL_SIZE_EXPONENT
from analysis.stages import hydro_product, stiff_limit
from analysis.stages.hydro_product import missing_products
from physics.contracts import number, requires_compute, write_json_atomic

# Quantities of analysis.json carried into the summary (E, T_bar, v0 are at the final τ).
QUANTITIES = ("shear_amplitude_over_v0", "E_over_T", "T_e_fit", "T_e_from_omega", "t_e", "B",
              "dT_dn_ratio", "T_bar", "E", "v0", "decay_rate", "collision_rate", "cooling_rate")
# Of the measured viscosity (analysis.json group "viscosity"), carried when a run has them.
VISCOSITY_QUANTITIES = ("D_perp_mode_from_stress", "D_perp_from_decay_rate",
                        "viscosity_ratio_garzo_dufty", "mode_inertia", "reduced_shear_rate")
# Carried per N when the runs have it (an analysis.json of an older analysis has not).
OPTIONAL_QUANTITIES = ("E_decay_exponent",)
# Summary names that analysis.json spells otherwise (decay_rate: r of T̄ ≃ T_e e^{−rτ}, τ > 200)
ANALYSIS_KEYS = {"decay_rate": "T_decay_rate"}
# Settings that must agree between all runs of one sweep (phi, alpha fixed; N varies).
SWEEP_SETTINGS = ("phi", "alpha", "tau_end", "kappa", "steps_per_contact")
STALL_EXCLUDED = ("B", "t_e")      # quantities of the tail, meaningless once collisions stop
# The tail E ≃ B N³/(t − t_e)² needs E ∝ T̄ (the stationary shear state, docs/physics.md §4). A run
# whose E/T̄ changes by more than this factor over the late window is not in that state and does
# not enter B, t_e or the N³ fit. Measured in the paper sweep (τ 200–1000): N >= 200 change by
# 0.87x to 1.26x (0.78x to 1.3x in an earlier run), N = 100 and 150 (k0 near k*⊥, the flow
# outgrows T̄) by 3.4x to 390x (up to 3e4 in the earlier run).
STATIONARY_CHANGE_MAX = 2.0


@dataclass(frozen=True)
class RunResult:
    """One analysed run: its settings and, per quantity, (value, sem) and the theory value."""

    path: Path
    N: int
    seed: int
    settings: dict
    values: dict   # key -> (value, sem)
    theory: dict   # key -> theory value (only keys that have one)
    skipped: dict  # analysis groups that could not be measured -> reason
    mode_power: dict | None = None  # early shear-mode power history (analysis.json), if any
    regime_history: list | None = None  # every dump's regime (analysis.json), if any
    coarsening: dict | None = None  # the coarsening exponents' entries (analysis.json), if any
    late_regime: dict | None = None  # the late dumps' regime (analysis.json), if any
    late_regime_skipped: str | None = None  # why the analysis could not classify them


def load_run(run_dir) -> RunResult:
    """Read RUN/run.json and RUN/analysis.json; missing files or keys are a ValueError."""
    run_dir = Path(run_dir)
    settings = read_settings(run_dir)
    for key in ("N", "seed") + SWEEP_SETTINGS:
        if key not in settings:
            raise ValueError(f"{run_dir}/run.json has no setting {key!r}")
    path = run_dir / "analysis.json"
    if not path.is_file():
        raise ValueError(f"{path} does not exist: analyse the run first "
                         "(python -m analysis analyse RUN)")
    analysis = json.loads(path.read_text())
    skipped = dict(analysis.get("skipped") or {})
    # the regime is not a quantity: its reason goes to "regime_note", not to sweep "skipped"
    late_regime_skipped = skipped.pop("late_regime", None)
    missing = [k for k in QUANTITIES if ANALYSIS_KEYS.get(k, k) not in analysis]
    if missing and not skipped:
        raise ValueError(f"{path} lacks the quantities {missing} (needed: {list(QUANTITIES)})")
    values, theory = {}, {}
    for key in QUANTITIES:
        if ANALYSIS_KEYS.get(key, key) not in analysis:  # its group was skipped (e.g. a run
            values[key] = (float("nan"), float("nan"))     # too short for τ > 200)
            continue
        entry = analysis[ANALYSIS_KEYS.get(key, key)]
        if not isinstance(entry, dict) or "value" not in entry:
            raise ValueError(f"{path}: quantity {key!r} must be an object with a 'value', "
                             f"got {entry!r}")
        values[key] = (number(entry["value"]), number(entry.get("sem")))
        # theory value: inside the quantity ("theory") or beside it ("<key>_theory"); a
        # reference with its own sem is another measurement (a consistency check), not theory
        reference = entry.get("theory", analysis.get(f"{key}_theory"))
        if isinstance(reference, dict):
            reference = reference.get("value")
        if reference is not None and "theory_sem" not in entry:
            theory[key] = float(reference)
    for key in VISCOSITY_QUANTITIES + OPTIONAL_QUANTITIES:   # NaN where the run has none
        entry = analysis.get(key)
        values[key] = ((number(entry.get("value")), number(entry.get("sem")))
                       if isinstance(entry, dict) else (float("nan"), float("nan")))
    skipped = dict(skipped)
    stop = str(settings.get("stop_reason", ""))
    change = number((analysis.get("E_over_T_change") or {}).get("value"))
    not_stationary = math.isfinite(change) and not (
        1.0 / STATIONARY_CHANGE_MAX <= change <= STATIONARY_CHANGE_MAX)
    if stop.startswith("stalled") or not_stationary:
        # the gas stopped colliding before tau_end, or its late state is not the stationary
        # shear state: E does not follow the (t - t_e)^-2 tail of the theory, so this run does
        # not enter B, t_e or the N^3 fit (the other quantities stay, measured)
        for key in STALL_EXCLUDED:
            values[key] = (float("nan"), float("nan"))
        skipped["tail"] = stop if stop.startswith("stalled") else (
            f"E/T̄ changed by {change:.3g}x over the late window (allowed "
            f"1/{STATIONARY_CHANGE_MAX:g} to {STATIONARY_CHANGE_MAX:g}x): not the stationary "
            f"shear state of the E tail")
    return RunResult(path=run_dir, N=int(settings["N"]), seed=int(settings["seed"]),
                     settings={k: settings[k] for k in SWEEP_SETTINGS}, values=values,
                     theory=theory, skipped=skipped, mode_power=analysis.get("mode_power"),
                     regime_history=analysis.get("regime_history"),
                     late_regime=analysis.get("late_regime"),
                     late_regime_skipped=late_regime_skipped,
                     coarsening=_coarsening_entries(analysis))


def _coarsening_entries(analysis) -> dict:
    return {key: analysis[key] for key in coarsening.EXPONENT_KEYS
            if isinstance(analysis.get(key), dict)}


def seed_statistics(values, sems) -> tuple[float, float]:
    """Mean over seeds and its standard error (one seed: its own sem). NaN values are dropped."""
    values = np.asarray(values, dtype=float)
    sems = np.asarray(sems, dtype=float)
    keep = np.isfinite(values)
    values, sems = values[keep], sems[keep]
    if values.size == 0:
        return float("nan"), float("nan")
    if values.size == 1:
        return float(values[0]), float(sems[0])
    return float(values.mean()), float(values.std(ddof=1) / math.sqrt(values.size))


@dataclass(frozen=True)
class PowerLawFit:
    """y ≃ prefactor · N^exponent from a weighted fit of ln y on ln N."""

    exponent: float
    exponent_sem: float
    log_prefactor: float
    log_prefactor_sem: float
    chi2: float
    dof: int
    N: tuple


def seed_entry(group, key) -> dict:
    """{"mean", "sem"} of one quantity over the runs (seeds) of one N (seed_statistics)."""
    mean, sem = seed_statistics([r.values[key][0] for r in group],
                                [r.values[key][1] for r in group])
    return {"mean": mean, "sem": sem}


def measured_in_some_seed(group, key) -> bool:
    return any(math.isfinite(r.values[key][0]) for r in group)


def fit_power_law(N, y, y_sem) -> PowerLawFit:
    """Weighted least squares ln y = p ln N + c, σ(ln y) = y_sem/y (see module docstring).

    Points with a non-finite or non-positive y or y_sem are left out; at least 2 must remain.
    """
    N = np.asarray(N, dtype=float)
    y = np.asarray(y, dtype=float)
    y_sem = np.asarray(y_sem, dtype=float)
    if not (N.shape == y.shape == y_sem.shape):
        raise ValueError(f"N, y and y_sem must have the same length, got {N.size}, {y.size}, "
                         f"{y_sem.size}")
    keep = np.isfinite(y) & (y > 0) & np.isfinite(y_sem) & (y_sem > 0) & (N > 0)
    if keep.sum() < 2:
        raise ValueError(f"a power-law fit needs >= 2 sizes with positive values and sems, "
                         f"got {int(keep.sum())}")
    if np.unique(N[keep]).size < 2:
        raise ValueError("a power-law fit needs >= 2 different N")
    x, ly, sigma = np.log(N[keep]), np.log(y[keep]), y_sem[keep] / y[keep]
    fit = weighted_least_squares(np.column_stack([x, np.ones_like(x)]), ly, 1.0 / sigma**2)
    coefficients, covariance = fit.coefficients, fit.covariance(floor=1.0)   # Birge's rule
    return PowerLawFit(exponent=float(coefficients[0]),
                       exponent_sem=float(np.sqrt(covariance[0, 0])),
                       log_prefactor=float(coefficients[1]),
                       log_prefactor_sem=float(np.sqrt(covariance[1, 1])),
                       chi2=fit.chi2, dof=fit.dof, N=tuple(int(n) for n in N[keep]))


def shear_mode_growth(group) -> dict | None:
    """z⊥(k) of one N from the seed-mean power of its early shear modes
    (growth_fits.fit_growth_rates with the seeds' sem), and the line z = γ0 − D⊥k² through them.
    None without power tables; {"note": why} when they cannot be fitted (one seed, one k, dumps
    that differ)."""
    tables = [r.mode_power for r in group if r.mode_power]
    if not tables:
        return None
    k = tables[0]["k"]
    taus = [np.asarray(t["tau"], dtype=float) for t in tables]
    # the dumps are at the same target τ; the realised ones differ by less than a chunk
    same = all(len(t["k"]) == len(k) and np.allclose(t["k"], k, rtol=1e-12)
               and t_run.shape == taus[0].shape and np.allclose(t_run, taus[0], rtol=0.05,
                                                                 atol=0.3)
               for t, t_run in zip(tables, taus))
    if not same:
        return {"note": "the seeds' early dumps or mode sets differ: no seed mean"}
    tau = np.mean(taus, axis=0)
    if len(tables) < 2:
        return {"note": "one seed: the power of a single realisation is too noisy to fit"}
    power = np.array([t["power"] for t in tables])
    mean = power.mean(axis=0)
    sem = power.std(axis=0, ddof=1) / math.sqrt(len(tables))
    phi, alpha = group[0].settings["phi"], group[0].settings["alpha"]
    z_theory = [float(theory.z_perp(kj, phi, alpha)) for kj in k]
    if len(k) == 1:       # k0 alone is unstable: its z, no line
        try:
            z, _ = growth_fits.fit_noise_driven_growth(tau, mean[:, 0], sem[:, 0])
        except ValueError as error:
            return {"note": str(error), "k": list(k)}
        return {"k": list(k), "z": [z.value], "z_sem": [z.sem], "z_theory": z_theory,
                "window": [float(tau.min()), float(tau.max())], "seeds": len(tables)}
    try:
        fit = growth_fits.fit_growth_rates(tau, mean, k, sem)
    except ValueError as error:
        return {"note": str(error), "k": list(k)}
    return {"k": list(k), "z": fit.z.tolist(), "z_sem": fit.z_sem.tolist(),
            "z_theory": z_theory,
            "gamma0": {"mean": fit.gamma0.value, "sem": fit.gamma0.sem},
            "gamma0_theory": float(theory.gamma0(alpha)),
            "D_perp": {"mean": fit.D_perp.value, "sem": fit.D_perp.sem},
            "D_perp_theory": float(theory.D_perp_enskog(phi)), "window": list(fit.window),
            "seeds": len(tables)}


def pooled_growth(sizes) -> dict | None:
    """z = γ0 − D⊥k² through the growth rates of every N (the theory's z⊥ depends on k only),
    from the points with a finite, positive error; None with fewer than 3."""
    k, z, z_sem = [], [], []
    for size in sizes:
        growth = size.get("growth") or {}
        for kj, zj, ej in zip(growth.get("k", []), growth.get("z", []), growth.get("z_sem", [])):
            if ej is not None and math.isfinite(ej) and ej > 0 and math.isfinite(zj):
                k.append(kj), z.append(zj), z_sem.append(ej)
    if len(k) < 3:
        return None
    gamma0, D_perp = growth_fits.fit_dispersion_line(k, z, z_sem)
    phi, alpha = sizes[0]["phi"], sizes[0]["alpha"]
    return {"gamma0": {"mean": gamma0.value, "sem": gamma0.sem},
            "gamma0_theory": float(theory.gamma0(alpha)),
            "D_perp": {"mean": D_perp.value, "sem": D_perp.sem},
            "D_perp_theory": float(theory.D_perp_enskog(phi)), "points": len(k)}


def _weighted_mean(values, sems) -> tuple[float, float]:
    """Inverse-variance mean of the finite entries with positive sems (nan if none)."""
    values = np.asarray(values, dtype=float)
    sems = np.asarray(sems, dtype=float)
    keep = np.isfinite(values) & np.isfinite(sems) & (sems > 0)
    if not keep.any():
        return float("nan"), float("nan")
    w = 1.0 / sems[keep] ** 2
    return float(np.sum(w * values[keep]) / w.sum()), float(1.0 / math.sqrt(w.sum()))


def _paper_B() -> float | None:
    """The paper's quoted theory B, if the theory module provides it."""
    value = getattr(theory, "B_PAPER", None)
    return None if value is None else float(value)


# The measured quantities the hydrodynamics predicts (summary keys "<key>_hydro", and
# "<key>_rheology" for the non-Newtonian closure). E_over_T is over T̄ = the spatial mean of the
# strips' T, as analyse.py's E/T̄; E_over_T_thermal over the density-weighted mean.
HYDRO_QUANTITIES = ("shear_amplitude_over_v0", "E_over_T", "decay_rate", "B", "dT_dn_ratio",
                    "dn_amplitude", "dT_amplitude", "E_over_T_thermal")


# (N, φ, α, τ_end, closure) -> solve()'s entry or the error, from the pipeline's hydrodynamics
# products (--hydro, analysis/stages/hydro_product.py): read, not solved again
STORED_HYDRO = {}


def use_hydro_products(folders) -> None:
    """Take the 1D solutions of these product folders instead of solving them."""
    for folder in folders:
        product = hydro_product.read_product(folder)
        key = (product["N"], product["phi"], product["alpha"], product["tau_end"])
        for closure, result in product["closures"].items():
            STORED_HYDRO[(*key, closure)] = (
                ValueError(result["error"]) if "error" in result else
                {k: float("nan") if v is None else v for k, v in result.items()})


@lru_cache(maxsize=None)
def _hydro_solution(N, phi, alpha, tau_end, closure=None):
    """One 1D solve per (N, φ, α, τ_end, closure) and process (the figures and the summary
    share it), or its stored product (use_hydro_products); closure None:
    hydrodynamics.NAVIER_STOKES."""
    import time

    stored = STORED_HYDRO.get((N, phi, alpha, tau_end, closure or hydrodynamics.NAVIER_STOKES))
    if isinstance(stored, Exception):
        raise stored
    if stored is not None:
        return stored, 0.0

    start = time.perf_counter()
    result = hydrodynamics.solve(N, phi, alpha, tau_end,
                                 closure=closure or hydrodynamics.NAVIER_STOKES)
    return result, time.perf_counter() - start


def hydro_entry(N, phi, alpha, tau_end, closure=None) -> dict:
    """The "<key>_hydro" (or, closure "rheology", "<key>_rheology") numbers of one N (module
    docstring); NaN with a note if the 1D solution cannot be read like a run (too short for the
    late window, or it left Navier–Stokes)."""
    closure = closure or hydrodynamics.NAVIER_STOKES
    suffix = hydrodynamics.CLOSURE_SUFFIX[closure]
    try:
        result, _ = _hydro_solution(int(N), float(phi), float(alpha), float(tau_end), closure)
    except (ValueError, FloatingPointError) as error:
        return {**{f"{k}_{suffix}": float("nan") for k in HYDRO_QUANTITIES},
                suffix: {"note": str(error)}}
    entry = {f"{k}_{suffix}": float(result[f"{k}_{suffix}"]) for k in HYDRO_QUANTITIES}
    if closure == hydrodynamics.NAVIER_STOKES:
        entry["D_perp_hydro"] = result["D_perp_hydro"]
    change = result[f"E_over_T_change_{suffix}"]
    meta = {"model": result["hydro_model"], "grid_points": result["hydro_grid_points"],
            "steps": result["hydro_steps"],   # no wall time: summary.json is byte-reproducible
            "t_e": result[f"t_e_{suffix}"], "E_over_T_change": change,
            "tau_end": result[f"tau_end_{suffix}"],
            "reduced_shear_rate_max": result[f"reduced_shear_rate_max_{suffix}"]}
    if not 1.0 / STATIONARY_CHANGE_MAX <= change <= STATIONARY_CHANGE_MAX:
        entry[f"B_{suffix}"] = float("nan")   # the runs' rule: no tail law outside the stationary state
        meta["note"] = (f"E/T̄ changed by {change:.3g}x over the late window: not the stationary "
                        f"shear state of the E tail")
    entry[suffix] = meta
    return entry


def model_exponent(sizes, N_fit, suffix) -> dict:
    """Slope of ln(B_<suffix>·N^{6/d}) on ln N over N_fit (all sizes with a B_<suffix> if N_fit
    has fewer than 2 of them): {"exponent_<suffix>", "N_fit_<suffix>"}, {} with < 2 sizes. A
    model's B has no scatter between seeds, so the slope has no standard error."""
    B = {s["N"]: s.get(f"B_{suffix}", float("nan")) for s in sizes}
    usable = [N for N in sizes_with_finite(B) if N in N_fit]
    if len(usable) < 2:
        usable = sizes_with_finite(B)
    if len(usable) < 2:
        return {}
    N = np.array(usable, dtype=float)
    y = np.log(np.array([B[n] for n in usable]) * N ** TAIL_SIZE_EXPONENT)
    return {f"exponent_{suffix}": float(np.polyfit(np.log(N), y, 1)[0]),
            f"N_fit_{suffix}": [int(n) for n in usable]}


def measured_viscosity_entry(N, phi, alpha, D_perp) -> dict:
    """The zeroth-order theory at this N with the measured D⊥ (module docstring); {} when the
    runs measured none."""
    if not (math.isfinite(D_perp) and D_perp > 0):
        return {}
    return {"shear_amplitude_over_v0_measured_viscosity":
                float(theory.shear_amplitude(N, phi, alpha, D=D_perp)),
            "E_over_T_measured_viscosity":
                float(theory.energy_over_temperature(N, phi, alpha, D=D_perp)),
            "decay_rate_measured_viscosity":
                float(theory.temperature_decay_rate(N, phi, alpha, D=D_perp)),
            "B_measured_viscosity": float(theory.tail_amplitude_B(phi, alpha, D=D_perp))}


def sizes_with_finite(values: dict) -> list:
    return sorted(N for N, v in values.items() if v is not None and math.isfinite(v) and v > 0)


class SizeSweep:
    """Per-N statistics over seeds and the size exponent of B·N^{6/d}, per (φ, α) scene, and
    each size's measured regime beside the theory's (module docstring).

    compute(runs) takes RunResults (or run folders); results are the properties `sizes`
    (one dict per (φ, α, N), summary layout), `exponent_fit` (PowerLawFit or None, of the first
    scene) and `summary`.
    """

    def __init__(self, hydro=False, classify=True):
        self._hydro = bool(hydro)   # solve the 1D hydrodynamics per N (a few seconds each)
        self._classify = bool(classify)   # the measured regimes (analysis.json late_regime)
        self._scenes = None

    def compute(self, runs):
        runs = [r if isinstance(r, RunResult) else load_run(r) for r in runs]
        if not runs:
            raise ValueError("runs must hold at least one run folder")
        by_scene = {}
        for run in runs:
            key = (float(run.settings["phi"]), float(run.settings["alpha"]))
            by_scene.setdefault(key, []).append(run)
        self._scenes = [_SceneSweep(by_scene[key], self._hydro, self._classify)
                        for key in sorted(by_scene)]
        self._computed = True
        return self

    @property
    @requires_compute
    def sizes(self) -> list[dict]:
        return [size for scene in self._scenes for size in scene.sizes]

    @property
    @requires_compute
    def exponent_fit(self) -> PowerLawFit | None:
        return self._scenes[0].fit

    @property
    @requires_compute
    def summary(self) -> dict:
        summary = {"runs": self.sizes}
        if len(self._scenes) == 1:
            summary["sweep"] = self._scenes[0].sweep
        else:
            summary["sweeps"] = [{"phi": sc.phi, "alpha": sc.alpha, **sc.sweep}
                                 for sc in self._scenes]
        entries = [entry for scene in self._scenes for entry in scene.regimes]
        measured = [e for e in entries if e["regime_measured"] is not None]
        summary["scenes"] = entries
        if len(entries) == 1 and "coarsening" in entries[0]:   # one (φ, α, N): top level too
            summary["coarsening"] = entries[0]["coarsening"]
        summary["regime_agreement"] = {
            "agree": sum(e["regime_measured"] == e["regime_theory"] for e in measured),
            "total": len(measured)}
        return summary


class _SceneSweep:
    """One (φ, α) scene: per-N statistics, the B·N³ fit, the regimes (SizeSweep.compute)."""

    def __init__(self, runs, hydro, classify):
        _check_same_settings(runs)
        self.phi = float(runs[0].settings["phi"])
        self.alpha = float(runs[0].settings["alpha"])
        by_N = {}
        for run in runs:
            by_N.setdefault(run.N, []).append(run)
        sizes, regimes = [], []
        for N in sorted(by_N):
            group = sorted(by_N[N], key=lambda r: r.seed)
            seeds = [r.seed for r in group]
            if len(set(seeds)) != len(seeds):
                raise ValueError(f"runs: N = {N} at phi = {self.phi:g}, alpha = "
                                 f"{self.alpha:g} has repeated seeds {seeds}")
            entry = {"N": N, **{k: group[0].settings[k] for k in ("phi", "alpha")},
                     "seeds": seeds,
                     **{k: group[0].settings[k] for k in ("tau_end", "kappa",
                                                           "steps_per_contact")}}
            for key in QUANTITIES:
                entry[key] = seed_entry(group, key)
                if key in group[0].theory:
                    entry[f"{key}_theory"] = group[0].theory[key]
            for key in OPTIONAL_QUANTITIES:
                if measured_in_some_seed(group, key):
                    entry[key] = seed_entry(group, key)
            if measured_in_some_seed(group, "D_perp_mode_from_stress"):
                entry.update({key: seed_entry(group, key) for key in VISCOSITY_QUANTITIES})
                entry.update(measured_viscosity_entry(
                    N, entry["phi"], entry["alpha"], entry["D_perp_mode_from_stress"]["mean"]))
            growth = shear_mode_growth(group)
            if growth is not None:
                entry["growth"] = growth
            if hydro:
                for closure in hydrodynamics.CLOSURES:
                    entry.update(hydro_entry(N, entry["phi"], entry["alpha"], entry["tau_end"],
                                             closure))
            sizes.append(entry)
            regimes.append(regime_entry(N, self.phi, self.alpha, group, classify))
            if "E_decay_exponent" in entry:    # how E(t) decays in that regime
                regimes[-1]["E_decay_exponent"] = entry["E_decay_exponent"]
            laws = coarsening_entry(group)
            if laws:
                regimes[-1]["coarsening"] = laws
        self.sizes, self.regimes = sizes, regimes
        B_theory = next((s["B_theory"] for s in sizes if "B_theory" in s), None)

        Ns = np.array([s["N"] for s in sizes], dtype=float)
        B = np.array([s["B"]["mean"] for s in sizes])
        B_sem = np.array([s["B"]["sem"] for s in sizes])
        scale = Ns ** TAIL_SIZE_EXPONENT
        try:
            fit, fit_note = fit_power_law(Ns, B * scale, B_sem * scale), None
        except ValueError as error:  # too few usable sizes: report why, keep the rest
            fit, fit_note = None, str(error)
        self.fit = fit
        B_mean = _weighted_mean(B, B_sem)
        sweep = {
            "exponent": {"mean": fit.exponent if fit else float("nan"),
                         "sem": fit.exponent_sem if fit else float("nan")},
            "exponent_theory": TAIL_SIZE_EXPONENT,
            "B": {"mean": B_mean[0], "sem": B_mean[1]},  # inverse-variance mean over N
            "B_theory": B_theory,
            "B_paper": _paper_B(),
            "chi2": fit.chi2 if fit else float("nan"),
            "dof": fit.dof if fit else 0,
            "N_fit": list(fit.N) if fit else [],
        }
        growth = pooled_growth(sizes)
        if growth is not None:
            sweep["growth"] = growth
        if hydro:
            for suffix in hydrodynamics.CLOSURE_SUFFIX.values():
                sweep.update(model_exponent(sizes, list(fit.N) if fit else [], suffix))
        sweep.update(model_exponent(sizes, list(fit.N) if fit else [], "measured_viscosity"))
        if fit_note:
            sweep["note"] = fit_note
        skipped = {str(r.path): r.skipped for r in runs if r.skipped}
        if skipped:  # why some quantities are null: run folder -> {group: reason}
            sweep["skipped"] = skipped
        self.sweep = sweep


MIXED = "mixed"     # the seeds of one size disagree and none has more than half of them


def measured_regime(regimes_of_seeds) -> str | None:
    """The regime more than half of the classified seeds show, MIXED if none, None if no seed
    was classified (None entries)."""
    known = [r for r in regimes_of_seeds if r is not None]
    if not known:
        return None
    best = max(set(known), key=known.count)
    return best if 2 * known.count(best) > len(known) else MIXED


def late_regime_of(run) -> regimes.RegimeMeasurement:
    """The run's late-dump regime as its analysis.json holds it; a ValueError saying why when it
    holds none (the group was skipped, or an older analysis wrote the file)."""
    if run.late_regime is None:
        raise ValueError(run.late_regime_skipped or (
            f"{run.path}/analysis.json has no \"late_regime\" (written by an older analysis): "
            f"analyse the run again"))
    return regimes.RegimeMeasurement.from_dict(run.late_regime)


def regime_entry(N, phi, alpha, group, classify=True) -> dict:
    """The "scenes" entry of one (φ, α, N): theory (k0 against k*⊥, k*_H) and, per seed, the
    classifier of analysis/measure/regimes.py on the run's late dumps as its analysis stored it
    (late_regime_of; means over seeds of its measured A/v̄0 and cluster fraction beside their
    thresholds)."""
    entry = {"phi": phi, "alpha": alpha, "N": int(N),
             "regime_measured": None,
             "regime_theory": regimes.theory_regime(N, phi, alpha),
             "k0": float(theory.k0(N, phi)),
             "kstar_perp": float(theory.k_perp_star(phi, alpha)),
             "kstar_H": float(theory.k_heat_star(phi, alpha)),
             "seeds": [r.seed for r in group]}
    measures, notes = [], []
    for run in group:
        if not classify:
            notes.append("not classified (--no-regimes)")
            measures.append(None)
            continue
        try:
            measures.append(late_regime_of(run))
        except ValueError as error:   # not classified: say why, keep the rest
            notes.append(f"seed {run.seed}: {error}")
            measures.append(None)
    entry["regime_seeds"] = [m.regime if m else None for m in measures]
    entry.update(regime_history_entry(group))
    entry["regime_measured"] = measured_regime(entry["regime_seeds"])
    done = [m for m in measures if m is not None]
    if done:
        for key in ("shear_amplitude_over_v0", "shear_threshold", "cluster_fraction",
                    "cluster_threshold"):
            entry[key] = float(np.mean([getattr(m, key) for m in done]))
    if notes:
        entry["regime_note"] = "; ".join(dict.fromkeys(notes))
    return entry


def regime_history_entry(group) -> dict:
    """Each seed's regime at every dump (analysis.json regime_history; None for a run analysed
    without it), and whether clusters appeared at some dump, from which τ and whether they
    dissolved by the last (regimes.cluster_episode), per seed in the order of "seeds"; {}
    when no seed has a history."""
    histories = [r.regime_history or None for r in group]
    if not any(histories):
        return {}
    episodes = [regimes.cluster_episode(h) if h else None for h in histories]
    appeared = [e["appeared"] for e in episodes if e]
    return {"regime_history": histories,
            "transient_clusters": {
                "appeared": any(appeared),
                "seeds_appeared": sum(appeared),
                "seeds_dissolved": sum(bool(e and e["dissolved"]) for e in episodes),
                "first_tau": [e["first_tau"] if e else None for e in episodes],
                "dissolved": [e["dissolved"] if e else None for e in episodes]}}


def coarsening_entry(group) -> dict:
    """Per exponent of coarsening.PREDICTIONS the seed statistics of the runs' analysis.json
    entries ({"mean", "sem"}, seed_statistics), the union of their windows, and the
    prediction; {} when no run has any."""
    out = {}
    for key, (variable, prediction, reference) in coarsening.PREDICTIONS.items():
        items = [r.coarsening[key] for r in group if r.coarsening and key in r.coarsening]
        if not items:
            continue
        mean, sem = seed_statistics([number(i.get("value")) for i in items],
                                    [number(i.get("sem")) for i in items])
        windows = [i["window"] for i in items if i.get("window") and None not in i["window"]]
        out[key] = {"mean": mean, "sem": sem,
                    "window": [min(w[0] for w in windows), max(w[1] for w in windows)]
                    if windows else None,
                    "window_of": variable, "seeds": sum(math.isfinite(number(i.get("value")))
                                                        for i in items),
                    "prediction": prediction, "prediction_label": reference}
    return out


def _check_same_settings(runs):
    first = runs[0]
    for run in runs[1:]:
        for key in SWEEP_SETTINGS:
            a, b = first.settings[key], run.settings[key]
            same = (np.allclose(a, b, rtol=1e-12, atol=0) if isinstance(a, (int, float))
                    and isinstance(b, (int, float)) else a == b)
            if not same:
                raise ValueError(f"runs: setting {key!r} differs between {first.path} ({a}) "
                                 f"and {run.path} ({b}); a sweep varies N only")


def write_summary(summary: dict, path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return write_json_atomic(path, summary)   # JSON has no NaN/inf: they are written as null


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m analysis sweep", description=__doc__.split(
        "\n")[0])
    parser.add_argument("--runs", nargs="+", required=True, help="run folders (analysed)")
    parser.add_argument("--out", required=True, help="summary JSON to write")
    parser.add_argument("--no-hydro", action="store_true",
                        help="skip the 1D hydrodynamics per N (the *_hydro numbers)")
    parser.add_argument("--stiff-limit", metavar="FILE",
                        help="the stiff-limit summary of python -m "
                             "analysis.stages.stiff_limit_product: copied into summary "
                             "\"stiff_limit\"")
    parser.add_argument("--hydro", nargs="+", default=[], metavar="DIR",
                        help="the 1D hydrodynamics as solved by python -m analysis.stages.hydro_product"
                             " (one folder per N): read instead of solved again")
    parser.add_argument("--no-regimes", action="store_true",
                        help="leave the measured regimes out (analysis.json \"late_regime\")")
    args = parser.parse_args(argv)
    if missing_products(args.hydro):
        parser.error(f"--hydro {missing_products(args.hydro)[0]}: no hydro.json there (allowed: "
                     f"folders written by python -m analysis.stages.hydro_product)")
    use_hydro_products(args.hydro)
    try:   # before any compute: a bad file is a one-line error
        stiff = stiff_limit.read_block(args.stiff_limit) if args.stiff_limit else None
    except ValueError as error:
        parser.error(f"--stiff-limit: {error}")
    sweep = SizeSweep(hydro=not args.no_hydro, classify=not args.no_regimes).compute(args.runs)
    summary = sweep.summary
    if stiff is not None:
        summary[stiff_limit.BLOCK] = stiff
    write_summary(summary, args.out)
    fit = sweep.exponent_fit
    if fit:
        print(f"exponent of B N^3 vs N: {fit.exponent:.3f} ± {fit.exponent_sem:.3f} "
              f"(theory {TAIL_SIZE_EXPONENT:g}; chi2/dof = {fit.chi2:.2f}/{fit.dof})")
    elif "sweep" in summary:
        print(f"exponent not fitted: {summary['sweep']['note']}")
    hydro = summary.get("sweep", {}).get("exponent_hydro")
    if hydro is not None:
        print(f"exponent of B_hydro N^3 vs N (1D Navier–Stokes): {hydro:.3f} over N = "
              f"{summary['sweep']['N_fit_hydro']}")
    agreement = summary["regime_agreement"]
    print(f"regimes: measured = theory in {agreement['agree']} of {agreement['total']} sizes "
          f"measured")
    notes = [e["regime_note"] for e in summary["scenes"] if "regime_note" in e]
    if notes:   # e.g. an analysis.json older than "late_regime": say so, not only in the JSON
        print(f"regimes: {len(notes)} sizes with unclassified seeds, e.g. {notes[0]}",
              file=sys.stderr)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
