"""The stiff (hard-disk) limit of every number the sweep reports, and the production setting's
distance from it.

The pipeline's stiff-limit stage (workflow/rules/stiff_limit.smk) reruns the sweep's reference
N over a grid of contact fractions κ (and optionally steps per contact n_c at one κ), at the
sweep's seeds, τ_end, dumps and calibration; every run is analysed by analysis/stages/analyse.py (the
sweep's own measurement, read through analysis.stages.sweep.load_run). Here, per observable X:

Fit.  X(κ, n_c) = X0 + a κ (+ b/n_c) by weighted least squares over the grid points' seed
means, weights n_k/s² (n_k seeds at point k, s² the seed variance pooled over the points: at
fixed N it is taken to be the same at every κ, since one point alone has only n_k − 1 = 1–3
degrees of freedom). The b/n_c term is fitted when the grid has >= 2 values of n_c and kept
only where it is resolved (|b| > 2σ_b); otherwise n_c is taken to be converged (calibrate
tunes the dashpot to the time step). Every estimate (X0, a, the distance) is then a linear
combination Σ_k c_k X̄_k of the point means.

Errors.  Two models, chosen per observable by the measured cross-κ correlation of the seeds:
- independent: Var = s² Σ_k c_k²/n_k, scaled by χ²/dof of the fit when that exceeds 1 (Birge);
- paired (common random numbers: seed s has the same initial state at every κ, since the driver
  builds it from N, φ and the seed alone): per seed e_s = Σ_k c_k X_{s,k}, the estimate the
  mean of e_s and its error std(e_s)/√n. The shared part of the seed scatter cancels in the
  slope and the distance (Σ_k c_k = 0) and stays in X0 (Σ_k c_k = 1: a real seed-to-seed part).
  Used only where the correlation survives: r̄ >= PAIRED_MIN_CORRELATION with >= 3 complete
  seeds. r̄ is the mean over pairs of grid points of the Pearson correlation, across seeds, of
  the seeds' deviations from the point means. At r̄ = 0.5 pairing halves the variance of a
  difference of two points (2s²(1 − r)); below that it buys little and its n − 1 degrees of
  freedom are fewer than the pooled model's.

Production.  The production setting (the sweep's κ, n_c; always a grid point, reusing the
sweep's run folders at the seeds they share) has mean X̄_p and sem from the seeds; its distance
from the limit is d = X̄_p − X0 (a linear combination too, so its error includes the
covariance of X̄_p with X0).

Verdict (tolerance t relative, the user's stiff_limit.tolerance; T = t |X0|; σ = error of d):
    "within"     if |d| + 2σ <= T     (the 2σ band of the distance lies inside the tolerance)
    "beyond"     if |d| − 2σ >  T     (it lies outside)
    "unresolved" otherwise, or when d, σ or X0 is not finite (more seeds would tell).

    python -m analysis stiff-limit --plan            the error and cost of candidate grids
    python -m analysis stiff-limit --table SUMMARY   a summary.json's stiff_limit as a table
"""

from __future__ import annotations

import argparse
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from analysis.fitting import least_squares
from analysis.fitting.fits import relative_distance

# The observables of summary.json "stiff_limit" (names as in summary.json runs[]).
OBSERVABLES = ("collision_rate", "cooling_rate", "shear_amplitude_over_v0", "E_over_T",
               "decay_rate", "T_e_fit", "B", "t_e", "dT_dn_ratio")
SIGMAS = 2.0                    # verdicts and the b/n_c term at 2 standard errors
PAIRED_MIN_CORRELATION = 0.5    # the paired model where the cross-κ seed correlation is above
PAIRED_MIN_SEEDS = 3
VERDICTS = ("within", "beyond", "unresolved")
DEFAULT_TOLERANCE = 0.01        # stiff_limit.tolerance without an accuracy target
# The rates an accuracy target bounds (driver/trade_table.py OBSERVABLES): target_held is on these
TARGET_OBSERVABLES = ("collision_rate", "cooling_rate")


def target_held(observables: dict):
    """True if every TARGET_OBSERVABLES verdict is "within", False if one is "beyond", else
    None (unresolved, or not measured)."""
    found = [observables[n]["verdict"] for n in TARGET_OBSERVABLES if n in observables]
    if len(found) < len(TARGET_OBSERVABLES) or "unresolved" in found and "beyond" not in found:
        return None
    return "beyond" not in found


@dataclass(frozen=True)
class Point:
    """One grid setting."""

    kappa: float
    steps_per_contact: int


def verdict(distance, error, tolerance, limit) -> str:
    """The module docstring's rule at SIGMAS standard errors."""
    values = (distance, error, tolerance, limit)
    if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in values):
        return "unresolved"
    band = tolerance * abs(limit)
    if abs(distance) + SIGMAS * error <= band:
        return "within"
    if abs(distance) - SIGMAS * error > band:
        return "beyond"
    return "unresolved"


def design(points, with_nc) -> np.ndarray:
    """The columns 1, κ (, 1/n_c) of the model X0 + aκ (+ b/n_c) at the grid points."""
    columns = [np.ones(len(points)), np.array([p.kappa for p in points], dtype=float)]
    if with_nc:
        columns.append(np.array([1.0 / p.steps_per_contact for p in points]))
    return np.stack(columns, axis=1)


def coefficient_map(points, counts, with_nc) -> np.ndarray:
    """L with (X0, a[, b]) = L @ point means, for weights ∝ counts (pooled variance)."""
    return least_squares.coefficient_map(design(points, with_nc), counts)


def cross_kappa_correlation(table) -> float:
    """Mean over pairs of grid points of the correlation across seeds of the seeds' deviations
    (table: seeds x points, complete rows only); NaN with < 3 seeds or < 2 points."""
    table = np.asarray(table, dtype=float)
    if table.ndim != 2 or table.shape[0] < 3 or table.shape[1] < 2:
        return float("nan")
    r = []
    for i in range(table.shape[1]):
        for j in range(i + 1, table.shape[1]):
            a, b = table[:, i] - table[:, i].mean(), table[:, j] - table[:, j].mean()
            norm = math.sqrt(float(a @ a) * float(b @ b))
            if norm > 0:
                r.append(float(a @ b) / norm)
    return float(np.mean(r)) if r else float("nan")


def fit_observable(points, seeds, values, production, tolerance) -> dict:
    """The stiff limit of one observable (module docstring).

    points: the grid settings (Point, one per column); seeds: one per row; values: seeds x
    points (NaN where a run has no value); production: the Point of the production setting (a
    grid point). Returns the summary entry: limit, production, distance ({"mean", "sem"}:
    absolute, X_prod − X0), relative_distance (the same over |X0|, a fraction), verdict, and
    how they were obtained.
    """
    points = list(points)
    values = np.asarray(values, dtype=float)
    if values.shape != (len(seeds), len(points)):
        raise ValueError(f"values must be seeds x points = {len(seeds)} x {len(points)}, got "
                         f"{values.shape}")
    if production not in points:
        raise ValueError(f"the production setting {production} is not a grid point "
                         f"{points}")
    nan = {"mean": float("nan"), "sem": float("nan")}
    finite = np.isfinite(values)
    counts = finite.sum(axis=0)
    used = [k for k in range(len(points)) if counts[k] >= 1]
    kept_points = [points[k] for k in used]
    p = production_index = points.index(production)
    n_p = int(counts[p])
    means = np.array([values[finite[:, k], k].mean() if counts[k] else np.nan
                      for k in range(len(points))])
    # pooled seed variance over the points
    dof = int(sum(max(c - 1, 0) for c in counts))
    ss = sum(float(np.sum((values[finite[:, k], k] - means[k]) ** 2))
             for k in range(len(points)) if counts[k] > 1)
    s2 = ss / dof if dof > 0 else float("nan")
    production_entry = {"mean": float(means[p]) if n_p else float("nan"),
                        "sem": math.sqrt(s2 / n_p) if n_p and math.isfinite(s2) else
                        float("nan")}
    kappas = {pt.kappa for pt in kept_points}
    out = {"production": production_entry, "points": [
        {"kappa": pt.kappa, "steps_per_contact": pt.steps_per_contact, "n": int(counts[k]),
         "mean": float(means[k]) if counts[k] else float("nan"),
         "sem": math.sqrt(s2 / counts[k]) if counts[k] and math.isfinite(s2) else float("nan")}
        for k, pt in enumerate(points)], "seed_variance_dof": dof}
    if len(kappas) < 2 or production_index not in used or not math.isfinite(s2):
        why = ("fewer than 2 values of κ with a measurement" if len(kappas) < 2 else
               "no production value" if production_index not in used else
               "no seed scatter (one seed per point)")
        return {"limit": nan, **out, "distance": nan, "relative_distance": nan,
                "verdict": "unresolved", "note": why}

    with_nc = len({pt.steps_per_contact for pt in kept_points}) >= 2 and len(kept_points) >= 4
    n_used = counts[used].astype(float)
    y = means[used]
    sigma2 = s2 / n_used

    def solve(with_nc):
        L = coefficient_map(kept_points, n_used, with_nc)
        coef = L @ y
        resid = y - design(kept_points, with_nc) @ coef
        fit_dof = len(y) - L.shape[0]
        chi2 = float(np.sum(resid**2 / sigma2))
        return L, coef, chi2, fit_dof

    L, coef, chi2, fit_dof = solve(with_nc)
    if with_nc:
        b_err = math.sqrt(float(np.sum(L[2] ** 2 * sigma2)))
        if not abs(coef[2]) > SIGMAS * b_err:      # n_c converged within the errors
            with_nc = False
            L, coef, chi2, fit_dof = solve(False)
    birge = max(1.0, chi2 / fit_dof) if fit_dof > 0 else 1.0

    # the estimates as combinations of the (used) point means
    p_used = used.index(production_index)
    unit = np.zeros(len(used))
    unit[p_used] = 1.0
    combos = {"limit": L[0], "slope_kappa": L[1], "distance": unit - L[0]}
    if with_nc:
        combos["slope_inv_steps"] = L[2]

    complete = np.all(finite[:, used], axis=1)
    table = values[complete][:, used]
    r = cross_kappa_correlation(table)
    paired = bool(table.shape[0] >= PAIRED_MIN_SEEDS and math.isfinite(r)
                  and r >= PAIRED_MIN_CORRELATION)
    estimates = {}
    for name, c in combos.items():
        if paired:
            per_seed = table @ c
            estimates[name] = {"mean": float(per_seed.mean()),
                               "sem": float(math.sqrt(birge) * per_seed.std(ddof=1)
                                            / math.sqrt(per_seed.size))}
        else:
            estimates[name] = {"mean": float(c @ y),
                               "sem": float(math.sqrt(birge * np.sum(c**2 * sigma2)))}
    if paired:   # the production entry from the same seeds, for one consistent error model
        per_seed = table[:, p_used]
        production_entry = {"mean": float(per_seed.mean()),
                            "sem": float(per_seed.std(ddof=1) / math.sqrt(per_seed.size))}
    limit, distance = estimates.pop("limit"), estimates.pop("distance")
    return {"limit": limit, **out, "production": production_entry, "distance": distance,
            "relative_distance": relative_distance(distance, limit),
            "verdict": verdict(distance["mean"], distance["sem"], tolerance, limit["mean"]),
            **estimates, "model": "X0 + a*kappa" + (" + b/n_c" if with_nc else ""),
            "error_model": "paired" if paired else "independent",
            "cross_kappa_correlation": r, "chi2": chi2, "dof": fit_dof,
            "seeds_complete": int(table.shape[0])}


def stiff_limit_summary(runs, production, tolerance, observables=OBSERVABLES) -> dict:
    """summary.json "stiff_limit" from the grid's runs (analysis.stages.sweep.RunResult, one N).

    production: Point of the sweep's setting. The contract keys (docs/stiff-limit.md): N,
    kappas and steps_per_contact (one entry per grid point, parallel lists), seeds, tolerance,
    observables {NAME: {limit, production, distance (absolute), relative_distance (over |X0|),
    verdict, ...}}."""
    if not runs:
        raise ValueError("stiff limit: no runs")
    if not (isinstance(tolerance, (int, float)) and tolerance > 0):
        raise ValueError(f"stiff limit: tolerance must be > 0 (relative), got {tolerance!r}")
    sizes = sorted({r.N for r in runs})
    if len(sizes) != 1:
        raise ValueError(f"stiff limit: the runs must share one N, got {sizes}")
    points = sorted({Point(float(r.settings["kappa"]), int(r.settings["steps_per_contact"]))
                     for r in runs}, key=lambda p: (-p.kappa, p.steps_per_contact))
    seeds = sorted({r.seed for r in runs})
    index = {}
    for r in runs:
        key = (r.seed, Point(float(r.settings["kappa"]), int(r.settings["steps_per_contact"])))
        if key in index:
            raise ValueError(f"stiff limit: two runs of seed {key[0]} at {key[1]}: "
                             f"{index[key].path} and {r.path}")
        index[key] = r
    production = Point(float(production.kappa), int(production.steps_per_contact))
    observables_out = {}
    for name in observables:
        table = np.full((len(seeds), len(points)), np.nan)
        for (seed, point), run in index.items():
            table[seeds.index(seed), points.index(point)] = run.values[name][0]
        observables_out[name] = fit_observable(points, seeds, table, production, tolerance)
    return {"N": sizes[0], "kappas": [p.kappa for p in points],
            "steps_per_contact": [p.steps_per_contact for p in points], "seeds": seeds,
            "tolerance": float(tolerance),
            "production": {"kappa": production.kappa,
                           "steps_per_contact": production.steps_per_contact},
            "sigmas": SIGMAS, "observables": observables_out,
            "target_held": target_held(observables_out)}


def format_table(stiff) -> str:
    """The stiff_limit block as a text table (the sweep's log, the docs)."""
    lines = [f"stiff limit at N = {stiff['N']}: grid (kappa, n_c) = "
             + ", ".join(f"({k:g}, {n})" for k, n in zip(stiff["kappas"],
                                                         stiff["steps_per_contact"]))
             + f", seeds {stiff['seeds']}, tolerance {stiff['tolerance']:g} (relative)",
             f"{'observable':<24} {'limit':>22} {'production':>22} {'distance (rel.)':>20} "
             f"{'r':>6} {'errors':>11}  verdict"]
    for name, o in stiff["observables"].items():
        lim, prod = o["limit"], o["production"]
        relative = relative_distance(o["distance"], lim)
        rel = (relative["mean"], relative["sem"])
        lines.append(f"{name:<24} {_pm(lim):>22} {_pm(prod):>22} "
                     f"{rel[0]:>+9.4f} ± {rel[1]:<8.4f} "
                     f"{_fmt(o.get('cross_kappa_correlation')):>6} "
                     f"{o.get('error_model', '-'):>11}  {o['verdict']}")
    if "target_held" in stiff:          # summaries before it lack it
        # null in summary.json (read back as NaN by the table command): unresolved
        held = {True: "yes", False: "no"}.get(stiff["target_held"], "unresolved")
        lines.append(f"target held ({', '.join(TARGET_OBSERVABLES)} within the tolerance): {held}")
    return "\n".join(lines)


def _nan_for_null(obj):
    """summary.json writes NaN as null: back to NaN for the table."""
    if obj is None:
        return float("nan")
    if isinstance(obj, dict):
        return {k: _nan_for_null(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_nan_for_null(v) for v in obj]
    return obj


def _finite(x) -> bool:
    return isinstance(x, (int, float)) and math.isfinite(x)


def _fmt(x) -> str:
    return f"{x:+.2f}" if _finite(x) else "nan"


def _pm(e) -> str:
    m, s = e.get("mean"), e.get("sem")
    if not _finite(m):
        return "nan"
    return f"{m:.5g} ± {s:.2g}" if _finite(s) else f"{m:.5g}"


# ---------------------------------------------------------------- planning a grid

def plan(kappas, seeds, production_kappa=0.01, production_seeds=5):
    """(error of X0, error of the distance, cost) of a κ ladder at one n_c with `seeds` seeds
    per point: errors in units of one run's seed scatter s (independent model, equal weights:
    √(Σ_k c_k²/n)); cost in production runs of the same N and τ_end (a run at κ costs κ_p/κ of
    one at κ_p, steps per τ ∝ n_c/κ), the production point free for the first
    production_seeds seeds (the sweep's own runs)."""
    kappas = [float(k) for k in kappas]
    points = [Point(k, 10) for k in kappas]
    L = coefficient_map(points, [seeds] * len(points), with_nc=False)
    factor = math.sqrt(float(np.sum(L[0] ** 2)) / seeds)
    unit = np.array([1.0 if k == production_kappa else 0.0 for k in kappas])
    distance_factor = math.sqrt(float(np.sum((unit - L[0]) ** 2)) / seeds) if unit.any() \
        else math.sqrt(factor**2 + 1.0 / seeds)
    cost = sum(seeds * production_kappa / k for k in kappas if k != production_kappa)
    cost += max(0, seeds - production_seeds) if production_kappa in kappas else 0
    return factor, distance_factor, cost


CANDIDATE_LADDERS = ((0.04, 0.02, 0.01), (0.02, 0.01, 0.005), (0.04, 0.02, 0.01, 0.005),
                     (0.04, 0.01), (0.04, 0.02, 0.01, 0.005, 0.0025))


BLOCK = "stiff_limit"       # the block's name, in summary.json and in the stage's own file


def read_block(path) -> dict:
    """The "stiff_limit" block of a JSON file (summary.json, or the one of
    analysis.stages.stiff_limit_product); a ValueError naming the file when it has none."""
    path = Path(path)
    try:
        block = json.loads(path.read_text()).get(BLOCK)
    except (OSError, ValueError, AttributeError) as error:
        raise ValueError(f"{path}: not a JSON object with a {BLOCK!r} block ({error})") from None
    if not isinstance(block, dict):
        raise ValueError(f"{path} has no {BLOCK!r} object (the stage was disabled?)")
    return block


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m analysis stiff-limit",
                                     description=__doc__.split("\n\n")[0].replace("\n", " "))
    what = parser.add_mutually_exclusive_group(required=True)
    what.add_argument("--plan", action="store_true",
                      help="print the error factor and cost of candidate κ ladders")
    what.add_argument("--table", metavar="SUMMARY",
                      help="print the \"stiff_limit\" block of a summary.json as a table")
    parser.add_argument("--seeds", type=int, nargs="+", default=[2, 4, 5, 8, 10],
                        help="--plan: seeds per grid point to try (default: %(default)s)")
    parser.add_argument("--production-kappa", type=float, default=0.01,
                        help="--plan: the production contact fraction κ, a grid point when on "
                             "the ladder (default: %(default)g)")
    parser.add_argument("--production-seeds", type=int, default=5,
                        help="--plan: seeds of the sweep's own runs at N (reused; default: "
                             "%(default)s, the paper preset)")
    args = parser.parse_args(argv)
    if args.table:
        try:
            print(format_table(_nan_for_null(read_block(args.table))))
        except ValueError as error:
            parser.error(str(error))
        return 0
    print("error of X0 and of the distance, in units of one run's seed scatter s; cost in "
          f"production runs at N (kappa_p = {args.production_kappa:g}, the sweep's "
          f"{args.production_seeds} seeds reused)")
    print(f"{'kappas':<32} {'seeds':>5} {'err X0/s':>9} {'err d/s':>9} {'cost':>7}")
    for ladder in CANDIDATE_LADDERS:
        for seeds in args.seeds:
            f, fd, cost = plan(ladder, seeds, args.production_kappa, args.production_seeds)
            print(f"{str(list(ladder)):<32} {seeds:>5} {f:>9.3f} {fd:>9.3f} {cost:>7.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
