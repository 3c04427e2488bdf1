"""The predictive route of issue 24 read against the measurement: the 1D hydrodynamics with the
shear-flow rheology (summary.json `runs[].<key>_rheology`, `sweep.exponent_rheology`), nothing
fitted, beside the seed means of the same N. The goal: within GOAL (relative) of the measured
A/v̄0, E/T̄, decay rate and B at N >= GOAL_N_MIN, and ν within EXPONENT_GOAL.

A miss is a known gap of the theory, named with its number, never a fault of the run: below
GOAL_N_MIN the shear state is weak and noise-driven, which a deterministic 1D solution cannot
have; at N >= GOAL_N_MIN what the model leaves out is named (docs/hydrodynamics.md, "The
non-Newtonian closure": beyond molecular chaos in the dense strips, the collisional transfer's
nonlinear terms, Burnett-order heat flux).
"""
from __future__ import annotations

import math

from analysis.fitting.fits import RESOLVED_SEM   # within it the two agree, as in the report

GOAL = 0.05            # the goal: 5 % of the measured value
GOAL_N_MIN = 300       # ... at N >= 300 (φ 0.4, α 0.85)
EXPONENT_GOAL = 0.1    # ν within 0.1 of the measured exponent
QUANTITIES = (("shear_amplitude_over_v0", "A/v̄0"), ("E_over_T", "E/T̄"),
              ("decay_rate", "decay rate of T̄"), ("B", "B"))
SMALL_SYSTEM = ("a small system's weak, noise-driven shear state (the deterministic 1D "
                "hydrodynamics has no fluctuations)")
BEYOND_MODEL = ("what the Enskog–BGK rheology leaves out: velocity correlations beyond "
                "molecular chaos in the dense strips, the collisional transfer beyond its "
                "Navier–Stokes form, Burnett-order heat flux")


def _finite(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def reading(measured, sem, predicted, N) -> str:
    """"within the 5 % goal (+x %)", "agrees within 3 s.e. (+x %)" or "known gap: ... (+x %
    off, the goal 5 %)" for one quantity of one N."""
    if not (_finite(measured) and _finite(predicted)) or measured == 0:
        return "not comparable (no finite measured or predicted value)"
    gap = predicted / measured - 1.0
    if abs(gap) <= GOAL:
        return f"within the {GOAL:.0%} goal ({gap:+.1%})"
    if _finite(sem) and sem > 0 and abs(predicted - measured) <= RESOLVED_SEM * sem:
        return f"agrees within {RESOLVED_SEM:g} s.e. ({gap:+.1%})"
    physics = SMALL_SYSTEM if N < GOAL_N_MIN else BEYOND_MODEL
    return f"known gap: {physics} ({gap:+.1%} off, the goal {GOAL:.0%})"


def exponent_reading(measured, sem, predicted) -> str:
    if not (_finite(measured) and _finite(predicted)):
        return "not comparable (no fitted exponent)"
    gap = predicted - measured
    if abs(gap) <= EXPONENT_GOAL:
        return f"within the {EXPONENT_GOAL:g} goal ({gap:+.2f})"
    if _finite(sem) and sem > 0 and abs(gap) <= RESOLVED_SEM * sem:
        return f"agrees within {RESOLVED_SEM:g} s.e. ({gap:+.2f})"
    return f"known gap: {BEYOND_MODEL} ({gap:+.2f} off, the goal {EXPONENT_GOAL:g})"


def run_of(summary: dict, N, phi=None, alpha=None) -> dict | None:
    """The summary's per-N entry of this run (matching φ, α when given)."""
    for run in summary.get("runs", []):
        if run.get("N") == N and all(want is None or run.get(key) is None
                                     or math.isclose(run[key], want)
                                     for key, want in (("phi", phi), ("alpha", alpha))):
            return run
    return None


def lines(summary: dict, N, phi=None, alpha=None, source="summary.json") -> list[str]:
    """The route's reading at N: one line per quantity and one for ν. ValueError (one line,
    naming the file) when the summary has no such N or no `_rheology` keys."""
    run = run_of(summary, N, phi, alpha)
    if run is None:
        raise ValueError(f"{source} has no runs[] entry with N = {N}"
                         + ("" if phi is None else f", φ = {phi:g}, α = {alpha:g}"))
    if not any(f"{key}_rheology" in run for key, _ in QUANTITIES):
        raise ValueError(f"{source}: runs[N = {N}] has no <key>_rheology numbers (a summary "
                         "of python -m analysis sweep without --no-hydro)")
    out = [f"the predictive route (1D hydrodynamics, shear-flow rheology; nothing fitted) "
           f"against the seed mean of N = {N} in {source}:"]
    for key, name in QUANTITIES:
        entry = run.get(key) or {}
        measured, sem = entry.get("mean"), entry.get("sem")
        predicted = run.get(f"{key}_rheology")
        out.append(f"- {name}: measured {_number(measured)} ± {_number(sem)}, rheology "
                   f"{_number(predicted)} (Navier–Stokes {_number(run.get(f'{key}_hydro'))}): "
                   + reading(measured, sem, predicted, N))
    sweep = summary.get("sweep") or {}
    exponent = sweep.get("exponent") or {}
    out.append(f"- ν of B·N³ ∝ N^ν: measured {_number(exponent.get('mean'))} ± "
               f"{_number(exponent.get('sem'))}, rheology "
               f"{_number(sweep.get('exponent_rheology'))}: "
               + exponent_reading(exponent.get("mean"), exponent.get("sem"),
                                  sweep.get("exponent_rheology")))
    return out


def _number(x) -> str:
    return f"{x:.4g}" if _finite(x) else "—"
