"""The constitutive law of the late shear state, tested on runs: per strip, the measured shear
viscosity over Navier–Stokes', η_eff/η_GD, and the measured normal stress difference
N1/p = (P_ff − P_gg)/p, against the strip's reduced shear rate a* = |γ̇|/ω, beside the
uniform-shear-flow rheology of analysis/models/rheology.py at the same strip's φ and a* (the
hydrodynamics' `rheology` closure; nothing is fitted).

The strips are analysis/stages/viscosity.py's (each late dump rebuilt and run on for `window_tau`):
every (window, strip) is one point. Runs are grouped by (α, N); a group's points are put in
`bins` bins of a* holding equal numbers of points, and per bin the mean ± s.e. over its points
is given of the measurement and the rheology's value at each point's φ and a* (so the two are
compared at the same states). η_eff = −P_fg/γ̇ is read only in the steep strips
(|γ̇| > viscosity.STEEP_FRACTION × the window's max: where γ̇ → 0 the ratio is noise over
zero); N1 in every strip. p is the Enskog pressure at the strip's n and T.

    python -m analysis constitutive RUN... --out STEM [--tau-min 200 [...]] [--window-tau 10]
        writes STEM.json (the table), STEM.png and STEM.pdf (the figure) and prints the table
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from analysis.models import theory, transport
from analysis.models.rheology import UniformShearRheology
from analysis.stages.viscosity import (STEEP_FRACTION, WINDOW_TAU, NoShearState, ShearViscosity,
                                rheology_at)
from analysis.measure.windows import TAU_FIT_MIN
from physics.contracts import encode_json

BINS = 5   # a* bins per group: ~30 points each with 3 runs × 9 dumps × ~6 steep strips
POINT_KEYS = ("reduced_shear_rate", "phi", "eta_over_gd", "eta_over_gd_rheology", "steep",
              "n1_over_p", "n1_over_p_rheology")


def window_points(window, alpha, L, n_strips) -> dict:
    """Per strip of one viscosity.Window: a*, φ, η_eff/η_GD measured and the rheology's,
    N1/p measured and the rheology's, and whether the strip is steep (η read there)."""
    h = L / n_strips
    n = window.counts / (h * L)
    T, rate = window.temperature, window.shear_rate
    ok = np.isfinite(T) & (T > 0) & (n > 0)
    phi = n * np.pi / 4.0
    out = {key: np.full(n.shape, np.nan) for key in POINT_KEYS}
    out["phi"][ok] = phi[ok]
    out["reduced_shear_rate"][ok] = np.abs(rate[ok]) / theory.collision_frequency(phi[ok], T[ok])
    eta_gd = transport.coefficients(phi[ok], T[ok], alpha, transport.GARZO_DUFTY).shear_viscosity
    stress = window.kinetic_stress + window.collisional_stress
    out["eta_over_gd"][ok] = -stress[ok] / rate[ok] / eta_gd
    out["eta_over_gd_rheology"][ok] = rheology_at(alpha, n[ok], T[ok], rate[ok],
                                                  "viscosity_ratio")
    out["n1_over_p"][ok] = window.normal_stress_difference[ok] / theory.pressure(
        n[ok], T[ok], phi[ok], alpha)
    out["n1_over_p_rheology"][ok] = rheology_at(alpha, n[ok], T[ok], rate[ok],
                                                "normal_stress_difference")
    out["steep"] = (ok & (np.abs(rate) > STEEP_FRACTION * np.nanmax(np.abs(rate)))).astype(float)
    return out


def pooled(points_list) -> dict:
    """The points of several windows (window_points dicts) as one dict of flat arrays."""
    return {key: np.concatenate([p[key] for p in points_list]) for key in POINT_KEYS}


def _mean_sem(values):
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    if values.size == 0:
        return None, None
    sem = float(values.std(ddof=1) / math.sqrt(values.size)) if values.size > 1 else None
    return float(values.mean()), sem


def _gap(measured, model):
    return None if measured is None or model is None else 100.0 * (model / measured - 1.0)


def binned(points, bins=BINS) -> list[dict]:
    """Per a* bin (equal numbers of points): a* and φ, η/η_GD measured (steep strips) and the
    rheology's, N1/p measured (every strip) and the rheology's, mean ± s.e. over the points;
    gap_% = 100 (rheology/measured − 1)."""
    if int(bins) != bins or bins < 1:
        raise ValueError(f"bins must be an integer >= 1, got {bins!r}")
    a = points["reduced_shear_rate"]
    ok = np.isfinite(a)
    if ok.sum() < bins:
        raise ValueError(f"{int(ok.sum())} strips with a temperature: fewer than bins = {bins}")
    edges = np.quantile(a[ok], np.linspace(0.0, 1.0, int(bins) + 1))
    which = np.clip(np.searchsorted(edges, a, side="right") - 1, 0, int(bins) - 1)
    rows = []
    for b in range(int(bins)):
        cell = ok & (which == b)
        steep = cell & (points["steep"] > 0)
        row = {"a_star_low": float(edges[b]), "a_star_high": float(edges[b + 1]),
               "strips": int(cell.sum()), "steep_strips": int(steep.sum())}
        for key, mask in (("reduced_shear_rate", cell), ("phi", cell),
                          ("eta_over_gd", steep), ("eta_over_gd_rheology", steep),
                          ("n1_over_p", cell), ("n1_over_p_rheology", cell)):
            row[key], row[key + "_sem"] = _mean_sem(points[key][mask])
        row["eta_gap_percent"] = _gap(row["eta_over_gd"], row["eta_over_gd_rheology"])
        row["n1_gap_percent"] = _gap(row["n1_over_p"], row["n1_over_p_rheology"])
        rows.append(row)
    return rows


def group_summary(points) -> dict:
    """Over a group's steep strips: η_eff/η_rheology and η_eff/η_GD; over every strip the
    pooled N1/p measured over the rheology's (Σ measured / Σ rheology)."""
    steep = points["steep"] > 0
    ratio = points["eta_over_gd"] / points["eta_over_gd_rheology"]
    eta_r, eta_r_sem = _mean_sem(ratio[steep])
    eta_gd, eta_gd_sem = _mean_sem(points["eta_over_gd"][steep])
    ok = np.isfinite(points["n1_over_p"]) & np.isfinite(points["n1_over_p_rheology"])
    n1 = float(np.sum(points["n1_over_p"][ok]) / np.sum(points["n1_over_p_rheology"][ok])) \
        if ok.any() else None
    return {"eta_over_rheology": eta_r, "eta_over_rheology_sem": eta_r_sem,
            "eta_over_gd": eta_gd, "eta_over_gd_sem": eta_gd_sem,
            "n1_measured_over_rheology": n1}


def curve(alpha, phi, a_max, points=60) -> dict:
    """The rheology's η/η_GD and N1/p against a* at one φ (the figure's lines)."""
    a = np.linspace(0.0, a_max, points)
    model = UniformShearRheology(alpha, phi).compute(a)
    return {"phi": float(phi), "a_star": a.tolist(),
            "eta_over_gd": np.asarray(model.viscosity_ratio).tolist(),
            "n1_over_p": np.asarray(model.normal_stress_difference).tolist()}


def _fmt(value, sem=None, digits=3):
    if value is None:
        return "—"
    return f"{value:.{digits}f}" + ("" if sem is None else f" ± {sem:.{digits}f}")


def format_table(groups) -> str:
    """The groups' bins as one markdown table."""
    lines = ["| α | N | a* bin | φ | η/η_GD measured | η/η_GD rheology | gap | "
             "N1/p measured | N1/p rheology | gap |", "|---" * 10 + "|"]
    for g in groups:
        for r in g["bins"]:
            lines.append(
                f"| {g['alpha']:g} | {g['N']} | {r['a_star_low']:.3f}–{r['a_star_high']:.3f} | "
                f"{_fmt(r['phi'])} | {_fmt(r['eta_over_gd'], r['eta_over_gd_sem'])} | "
                f"{_fmt(r['eta_over_gd_rheology'])} | {_fmt(r['eta_gap_percent'], digits=1)} % | "
                f"{_fmt(r['n1_over_p'], r['n1_over_p_sem'], 4)} | "
                f"{_fmt(r['n1_over_p_rheology'], digits=4)} | "
                f"{_fmt(r['n1_gap_percent'], digits=0)} % |")
    lines.append("")
    for g in groups:
        s = g["summary"]
        lines.append(f"- α {g['alpha']:g}, N {g['N']} ({len(g['runs'])} runs, "
                     f"{g['windows']} windows at τ {g['tau_window'][0]:g}–"
                     f"{g['tau_window'][1]:g}): steep strips η_eff/η_rheology "
                     f"{_fmt(s['eta_over_rheology'], s['eta_over_rheology_sem'])}, "
                     f"η_eff/η_GD {_fmt(s['eta_over_gd'], s['eta_over_gd_sem'])}; "
                     f"N1 measured/rheology {_fmt(s['n1_measured_over_rheology'], digits=2)}")
    return "\n".join(lines)


def json_path(stem) -> Path:
    """STEM.json beside the figure's STEM.png (a dot in the stem, "alpha0.7", is kept, as
    figures.style.save_figure keeps it)."""
    stem = Path(stem)
    return stem.with_suffix(".json") if stem.suffix in (".json", ".png", ".pdf") else \
        Path(f"{stem}.json")


def _parser():
    parser = argparse.ArgumentParser(prog="python -m analysis constitutive",
                                     description=__doc__.split("\n\n")[0].replace("\n", " "))
    parser.add_argument("run_dirs", nargs="+", metavar="RUN",
                        help="run folders of python -m driver run with late dumps")
    parser.add_argument("--out", required=True, metavar="STEM",
                        help="writes STEM.json, STEM.png and STEM.pdf")
    parser.add_argument("--tau-min", type=float, nargs="+", default=[TAU_FIT_MIN],
                        help="dumps with τ >= this are the late shear state: one value for "
                             "every run or one per run, in their order (default: %(default)s)")
    parser.add_argument("--window-tau", type=float, default=WINDOW_TAU,
                        help="collisions per particle each late dump is run on for "
                             "(default: %(default)g)")
    parser.add_argument("--bins", type=int, default=BINS,
                        help="a* bins per (α, N) group (default: %(default)s)")
    return parser


def main(argv=None):
    parser = _parser()
    args = parser.parse_args(argv)
    for tau_min in args.tau_min:
        if not (math.isfinite(tau_min) and tau_min >= 0):
            parser.error(f"--tau-min must be a number >= 0, got {tau_min!r}")
    if len(args.tau_min) not in (1, len(args.run_dirs)):
        parser.error(f"--tau-min: give one value or one per run ({len(args.run_dirs)}), "
                     f"got {len(args.tau_min)}")
    tau_mins = args.tau_min * len(args.run_dirs) if len(args.tau_min) == 1 else args.tau_min
    if args.bins < 1:
        parser.error(f"--bins must be an integer >= 1, got {args.bins}")
    try:
        ShearViscosity(window_tau=args.window_tau)
    except ValueError as error:
        parser.error(str(error))
    for run in args.run_dirs:
        if not (Path(run) / "run.json").is_file():
            parser.error(f"{run}: no run.json (not a run folder of python -m driver run)")
    groups = {}
    for run, tau_min in zip(args.run_dirs, tau_mins):
        try:
            v = ShearViscosity(window_tau=args.window_tau, tau_min=tau_min).compute(run)
        except NoShearState as error:
            print(f"python -m analysis constitutive: {run}: {error}", file=sys.stderr)
            return 2
        g = groups.setdefault((v.alpha, v.N), {"alpha": v.alpha, "N": v.N, "phi": v.phi,
                                               "runs": [], "points": [], "taus": []})
        g["runs"].append(str(run))
        g["points"] += [window_points(w, v.alpha, v.L, v.n_strips) for w in v.windows]
        g["taus"] += [w.tau for w in v.windows]
        print(f"{run}: {len(v.windows)} windows", file=sys.stderr)
    out = []
    for (alpha, N), g in sorted(groups.items()):
        points = pooled(g["points"])
        try:
            rows = binned(points, args.bins)
        except ValueError as error:
            parser.error(f"α {alpha:g}, N {N}: {error}")
        a_max = float(np.nanmax(points["reduced_shear_rate"]))
        out.append({"alpha": alpha, "N": N, "phi": g["phi"], "runs": g["runs"],
                    "windows": len(g["points"]), "tau_window": [min(g["taus"]), max(g["taus"])],
                    "window_tau": args.window_tau, "bins": rows,
                    "summary": group_summary(points),
                    "curve": curve(alpha, float(np.nanmean(points["phi"])), a_max)})
    stem = Path(args.out)
    stem.parent.mkdir(parents=True, exist_ok=True)
    table = json_path(stem)
    table.write_text(encode_json({"groups": out}))
    print(format_table(out))
    # the figure is drawn from the stored table (a stage draws nothing: ARCHITECTURE.md, layers)
    print(f"wrote {table}; its figure: python -m analysis constitutive-figure --json {table} "
          f"--out {stem}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
