"""Figure 6: the N-sweep of the t^-2 tail and of the early shear-mode growth (PNG + PDF).

Left: kinetic energy per particle E(t) versus real time t (log-log) for every N (each seed a
thin line), with each run's fitted tail B N³/(t − t_e)² over its fit window (RUN/analysis.json;
the seeds' t_e differ too much for a seed-mean curve to follow any one run). Middle:
B·N³ versus N: the seed means, the fit at the theory's slope 3, the fit with a free exponent,
the zeroth-order theory and the 1D hydrodynamics of each N with each stress closure
(Navier–Stokes, shear-flow rheology) where summary.json holds it. Right: the shear-mode growth
rates z⊥(k) of every N (fitted to the seed mean) against γ0 − D⊥k², with a note when the seed
scatter dominates the panel.

    python -m analysis sweep-figures --summary results/default/summary.json \
        --runs RUN ... --out results/default/figures/fig6_sweep
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from analysis.present.figures.style import (HYDRO_LINESTYLES, HYDRO_NAMES, panel_note,
                                            plain_log_ticks, plt, save_figure, sequence_colours)
from analysis.io.reading import read_settings, read_timeseries
from analysis.fitting.fits import Estimate, TailFit
from analysis.models import theory
from analysis.models.theory import TAIL_SIZE_EXPONENT
from analysis.models.hydrodynamics import CLOSURE_SUFFIX, CLOSURES, NAVIER_STOKES, RHEOLOGY
from physics.contracts import DIMENSION, number

# the middle panel's curve of each closure: a colour and marker free in that panel
HYDRO_MARKS = {NAVIER_STOKES: ("C1", "s"), RHEOLOGY: ("C4", "D")}


def _value(entry) -> float:
    """{"mean", "sem"} with nulls -> mean as float (nan for null)."""
    mean = entry.get("mean") if isinstance(entry, dict) else None
    return float("nan") if mean is None else float(mean)


def _sem(entry) -> float:
    sem = entry.get("sem") if isinstance(entry, dict) else None
    return float("nan") if sem is None else float(sem)


def run_tail(run_dir) -> TailFit | None:
    """The run's own fitted tail and its fit window, from RUN/analysis.json (None if absent)."""
    path = Path(run_dir) / "analysis.json"
    if not path.is_file():
        return None
    analysis = json.loads(path.read_text())
    B, t_e = analysis.get("B"), analysis.get("t_e")
    if not (B and t_e) or B.get("value") is None or t_e.get("value") is None:
        return None
    window = B.get("window") or [np.nan, np.nan]
    return TailFit(B=Estimate(B["value"], _sem(B)), t_e=Estimate(t_e["value"], _sem(t_e)),
                   N=int(read_settings(run_dir)["N"]), d=DIMENSION,
                   window=(number(window[0]), number(window[1])), n_points=0, n_blocks=0)


def _colours_by_N(summary: dict) -> dict:
    """One colour per N of the sweep (dark to light), the same in every panel."""
    Ns = sorted({int(s["N"]) for s in summary["runs"]})
    return dict(zip(Ns, sequence_colours(len(Ns))))


def plot_energy_tails(ax, summary: dict, run_dirs) -> None:
    """E(t) of every run, coloured by N, with each run's fitted tail over its fit window (runs
    whose tail the sweep did not use: no fit drawn)."""
    colours = _colours_by_N(summary)
    # runs the sweep kept out of the tail (stalled, or not the stationary shear state): their
    # E(t) is drawn, their tail fit is not
    no_tail = {Path(path).resolve() for path, why in
               summary.get("sweep", {}).get("skipped", {}).items() if "tail" in why}
    labelled = set()
    for run in run_dirs:
        N = int(read_settings(run)["N"])
        series = read_timeseries(run)
        t, E = series["t"], series["E"]
        keep = (t > 0) & (E > 0)
        label = f"N = {N}" if N not in labelled else None
        labelled.add(N)
        ax.plot(t[keep], E[keep], color=colours.get(N, "grey"), lw=0.9, alpha=0.8, label=label)
        tail = None if Path(run).resolve() in no_tail else run_tail(run)
        if tail is None or not np.all(np.isfinite(tail.window)):
            continue
        lo, hi = max(tail.window[0], tail.t_e.value), tail.window[1]
        if hi > lo > 0:
            t_fit = np.geomspace(lo, hi, 100)[1:]  # [1:]: not at t_e itself
            ax.plot(t_fit, tail.evaluate(t_fit), color="k", ls="--", lw=0.9)
    ax.plot([], [], color="k", ls="--", lw=0.9, label=r"fit $B N^3/(t-t_e)^2$")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"real time $t$  [$\sigma (m/T_0)^{1/2}$]")
    ax.set_ylabel(r"kinetic energy per particle $E$  [$T_0$]")
    ax.legend(loc="lower left")


def plot_size_scaling(ax, summary: dict) -> None:
    """B·N³ versus N (seed sems), slope-3 line through the mean B, the fitted exponent, and the
    hydrodynamics' B·N³ of each closure where summary.json holds it (runs "B_<suffix>", the
    exponent sweep "exponent_<suffix>")."""
    N = np.array([s["N"] for s in summary["runs"]], dtype=float)
    scale = N ** TAIL_SIZE_EXPONENT
    B = np.array([_value(s["B"]) for s in summary["runs"]])
    B_sem = np.array([_sem(s["B"]) for s in summary["runs"]])
    ok = np.isfinite(B) & (B > 0)
    # open markers over capped bars, above the lines: a bar smaller than a marker still shows
    ax.errorbar(N[ok], (B * scale)[ok], yerr=np.nan_to_num((B_sem * scale)[ok]), fmt="o",
                color="C0", mfc="none", capsize=4, elinewidth=1.4, zorder=4,
                label="simulation (seed mean ± sem)")
    sweep = summary["sweep"]
    grid = np.geomspace(N.min() * 0.9, N.max() * 1.1, 50)
    B_mean = _value(sweep["B"])
    if np.isfinite(B_mean) and B_mean > 0:
        ax.plot(grid, B_mean * grid ** TAIL_SIZE_EXPONENT, color="k", ls="--",
                label=rf"fit at the theory's slope {TAIL_SIZE_EXPONENT:g}: $B$ = {B_mean:.3g}")
    if sweep.get("B_theory"):
        ax.plot(grid, sweep["B_theory"] * grid ** TAIL_SIZE_EXPONENT, color="C3", ls=":",
                label=rf"theory (zeroth order): $B$ = {sweep['B_theory']:.3g}")
    for closure in CLOSURES:
        plot_hydro_size_scaling(ax, summary, closure, N, scale)
    p, p_sem = _value(sweep["exponent"]), _sem(sweep["exponent"])
    if np.isfinite(p) and ok.sum() >= 2:
        # the fitted line through the weighted centre: refit the intercept at slope p
        weights = 1.0 / np.maximum(np.nan_to_num(B_sem[ok] / B[ok], nan=1.0), 1e-12) ** 2
        log_c = np.sum(weights * (np.log(B[ok] * scale[ok]) - p * np.log(N[ok]))) / weights.sum()
        ax.plot(grid, np.exp(log_c) * grid**p, color="C2",
                label=rf"fit, free exponent: {p:.2f} ± {p_sem:.2f}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    plain_log_ticks(ax.xaxis, N)
    ax.set_xlabel(r"number of disks $N$")
    ax.set_ylabel(r"tail amplitude $B N^3$  [$m\sigma^2$]")
    # below the panel: up to seven entries, which inside would sit on the points
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), fontsize=8)


def hydro_size_label(closure, exponent=float("nan")) -> str:
    """The legend entry of a closure's B·N³ curve (its exponent when the sweep has one)."""
    label = f"{HYDRO_NAMES[closure]} (no fit)"
    return label + (f": exponent {exponent:.2f}" if np.isfinite(exponent) else "")


def plot_hydro_size_scaling(ax, summary: dict, closure, N, scale) -> None:
    """The 1D hydrodynamics' B·N³ of each N with one closure (summary "B_<suffix>"): a
    prediction, nothing fitted; no curve (and no legend entry) with fewer than 2 finite B."""
    suffix = CLOSURE_SUFFIX[closure]
    B = np.array([number(s.get(f"B_{suffix}")) for s in summary["runs"]])
    has = np.isfinite(B) & (B > 0)
    if has.sum() < 2:
        return
    colour, marker = HYDRO_MARKS[closure]
    exponent = number(summary["sweep"].get(f"exponent_{suffix}"))
    ax.plot(N[has], (B * scale)[has], color=colour, ls=HYDRO_LINESTYLES[closure], marker=marker,
            ms=4, label=hydro_size_label(closure, exponent))


# The panel is called noise-dominated when the typical one-s.e. error of a rate exceeds half
# the largest rate the theory allows (γ0): then the points cannot tell growth from decay.
NOISE_FRACTION = 0.5
GROWTH_AXIS = (-0.15, 0.2)  # per collision: the theory's range (γ0 = 0.069 at α = 0.85) with room


def plot_growth_rates(ax, summary: dict) -> None:
    """z⊥(k) fitted to the seed-mean power of the early shear modes, every N, against
    γ0 − D⊥k² (Enskog D⊥), the line fitted through all N where the sweep has one, and a note
    when the seed scatter dominates. Points beyond the axis range are drawn at its edge as
    triangles."""
    runs = [s for s in summary["runs"] if s.get("growth", {}).get("z")]
    colours = _colours_by_N(summary)
    low, high = GROWTH_AXIS
    k_max, sems, outside, seed_counts = 0.0, [], 0, set()
    for s in runs:
        g = s["growth"]
        k = np.asarray(g["k"], dtype=float)
        # a rate that could not be measured is null in the JSON: NaN, not drawn
        z = np.array([number(v) for v in g["z"]])
        z_sem = np.array([number(v) for v in g["z_sem"]])
        k_max = max(k_max, float(k.max()))
        sems.extend(z_sem[np.isfinite(z_sem)])
        seed_counts.add(int(g["seeds"]))
        colour = colours[int(s["N"])]
        inside = np.isfinite(z) & (z >= low) & (z <= high)
        ax.errorbar(k[inside], z[inside], yerr=z_sem[inside], fmt="o", ms=4, color=colour,
                    label=f"N = {s['N']} ({g['seeds']} seeds)")
        for kj, zj in zip(k[np.isfinite(z) & ~inside], z[np.isfinite(z) & ~inside]):
            outside += 1
            ax.plot(kj, high if zj > high else low, "^" if zj > high else "v", color=colour,
                    ms=6, clip_on=False)
    if runs:
        phi, alpha = runs[0]["phi"], runs[0]["alpha"]
        grid = np.linspace(0.0, 1.1 * max(k_max, theory.k_perp_star(phi, alpha)), 200)
        ax.plot(grid, theory.z_perp(grid, phi, alpha), color="k", ls="--", lw=1.0,
                label=f"theory γ0 − D⊥k², D⊥ = {theory.D_perp_enskog(phi):.3f} (Enskog)")
        pooled = summary.get("sweep", {}).get("growth") or {}
        g0, D = _value(pooled.get("gamma0")), _value(pooled.get("D_perp"))
        if np.isfinite(g0) and np.isfinite(D):
            ax.plot(grid, g0 - D * grid**2, color="C2", lw=1.2,
                    label=f"fit over all N: γ0 = {g0:.3f} ± {_sem(pooled['gamma0']):.3f}, "
                          f"D⊥ = {D:.2f} ± {_sem(pooled['D_perp']):.2f}")
        typical = float(np.median(sems)) if sems else float("nan")
        g0_theory = theory.gamma0(alpha)
        if np.isfinite(typical) and typical > NOISE_FRACTION * g0_theory:
            seeds = "/".join(str(n) for n in sorted(seed_counts))
            note = (f"noise-dominated: {seeds} seeds, typical error ±{typical:.2f}\n"
                    f"per collision (theory's largest rate γ0 = {g0_theory:.3f});\n"
                    "more seeds resolve it (the paper preset has 5)")
            if outside:
                note += f"\n{outside} point(s) beyond the axis: triangles"
            panel_note(ax, note)
        elif outside:
            panel_note(ax, f"{outside} point(s) beyond the axis: triangles")
        ax.set_ylim(low, high)
    else:
        ax.text(0.5, 0.5, "no growth rates\n(too few seeds or early dumps)", ha="center",
                va="center", transform=ax.transAxes)
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_xlabel(r"wave number $k$  [$1/\sigma$]")
    ax.set_ylabel(r"shear-mode growth rate $z_\perp$  [per collision]")
    if ax.get_legend_handles_labels()[0]:     # nothing drawn (no rates): no empty legend
        ax.legend(loc="lower left", fontsize=8)


def sweep_figure(summary: dict, run_dirs):
    # taller than one row of panels: the middle legend sits below its panel
    fig, (left, middle, right) = plt.subplots(1, 3, figsize=(16.0, 5.8))
    plot_energy_tails(left, summary, run_dirs)
    plot_size_scaling(middle, summary)
    plot_growth_rates(right, summary)
    fig.tight_layout()
    return fig


def scene_summary(summary: dict, phi: float, alpha: float) -> dict:
    """The one-sweep view ({"runs", "sweep"}) of scene (φ, α) of a summary of several scenes
    (analysis/stages/sweep.py: "runs" of every scene, "sweeps" one per scene)."""
    runs = [r for r in summary["runs"] if r["phi"] == phi and r["alpha"] == alpha]
    sweeps = [s for s in summary.get("sweeps", []) if s["phi"] == phi and s["alpha"] == alpha]
    if not runs or len(sweeps) != 1:
        scenes = sorted({(r["phi"], r["alpha"]) for r in summary["runs"]})
        raise ValueError(f"no scene phi = {phi:g}, alpha = {alpha:g} in the summary "
                         f"(scenes: {scenes})")
    return {"runs": runs, "sweep": {k: v for k, v in sweeps[0].items()
                                    if k not in ("phi", "alpha")}}


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="python -m analysis sweep-figures",
        description="Figure 6: E(t) tails for every N, B N^3 versus N, and the shear-mode "
                    "growth rates z(k); writes STEM.png and STEM.pdf.")
    parser.add_argument("--summary", required=True,
                        help="the sweep's summary.json (written by python -m analysis sweep)")
    parser.add_argument("--runs", nargs="+", required=True, metavar="RUN",
                        help="run folders of the sweep (each with timeseries.csv and "
                             "analysis.json)")
    parser.add_argument("--out", required=True, metavar="STEM",
                        help="output path without suffix; writes STEM.png and STEM.pdf")
    parser.add_argument("--scene", nargs=2, type=float, metavar=("PHI", "ALPHA"),
                        help="with a summary of several scenes: draw this (phi, alpha) one")
    args = parser.parse_args(argv)
    summary = json.loads(Path(args.summary).read_text())
    if args.scene:
        try:
            summary = scene_summary(summary, *args.scene)
        except ValueError as error:
            parser.error(f"--scene: {error}")
    elif "sweep" not in summary:
        parser.error(f"{args.summary} holds several scenes: choose one with --scene PHI ALPHA")
    fig = sweep_figure(summary, args.runs)
    png, pdf = save_figure(fig, args.out)
    plt.close(fig)
    print(f"wrote {png} and {pdf}")


if __name__ == "__main__":
    main()
