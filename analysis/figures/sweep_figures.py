"""Figure 6: the N-sweep of the t^-2 tail (PNG + PDF).

Left: kinetic energy per particle E(t) versus real time t (log-log) for every N (each seed a
thin line), with each run's fitted tail B N³/(t − t_e)² over its fit window (RUN/analysis.json;
the seeds' t_e differ too much for a seed-mean curve to follow any one run). Middle:
B·N³ versus N with the theory slope 3 and the fitted power law. Right: the shear-mode growth
rates z⊥(k) of every N (fitted to the seed mean) against γ0 − D⊥k².

    python -m analysis.figures.sweep_figures --summary results/summary.json --runs RUN ... \
        --out results/figures/fig6_sweep
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from analysis.figures.style import plt, save_figure
from analysis.fits import Estimate, TailFit
from analysis.reading import read_settings, read_timeseries
from analysis.sweep import DIMENSION, TAIL_SIZE_EXPONENT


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
                   window=(_number(window[0]), _number(window[1])), n_points=0, n_blocks=0)


def _number(x) -> float:
    return float("nan") if x is None else float(x)


def _colours_by_N(summary: dict) -> dict:
    """One viridis colour per N of the sweep, the same in every panel."""
    Ns = sorted({int(s["N"]) for s in summary["runs"]})
    return {N: plt.cm.viridis(i / max(len(Ns) - 1, 1)) for i, N in enumerate(Ns)}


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
    """B·N³ versus N (seed sems), slope-3 line through the mean B, and the fitted exponent."""
    N = np.array([s["N"] for s in summary["runs"]], dtype=float)
    scale = N ** TAIL_SIZE_EXPONENT
    B = np.array([_value(s["B"]) for s in summary["runs"]])
    B_sem = np.array([_sem(s["B"]) for s in summary["runs"]])
    ok = np.isfinite(B) & (B > 0)
    ax.errorbar(N[ok], (B * scale)[ok], yerr=np.nan_to_num((B_sem * scale)[ok]), fmt="o",
                color="C0", capsize=3, label="simulation (seed mean ± sem)")
    sweep = summary["sweep"]
    grid = np.geomspace(N.min() * 0.9, N.max() * 1.1, 50)
    B_mean = _value(sweep["B"])
    if np.isfinite(B_mean) and B_mean > 0:
        ax.plot(grid, B_mean * grid ** TAIL_SIZE_EXPONENT, color="k", ls="--",
                label=rf"slope {TAIL_SIZE_EXPONENT:g} (theory), $B$ = {B_mean:.3g}")
    if sweep.get("B_theory"):
        ax.plot(grid, sweep["B_theory"] * grid ** TAIL_SIZE_EXPONENT, color="C3", ls=":",
                label=rf"theory $B$ = {sweep['B_theory']:.3g}")
    p, p_sem = _value(sweep["exponent"]), _sem(sweep["exponent"])
    if np.isfinite(p) and ok.sum() >= 2:
        # the fitted line through the weighted centre: refit the intercept at slope p
        weights = 1.0 / np.maximum(np.nan_to_num(B_sem[ok] / B[ok], nan=1.0), 1e-12) ** 2
        log_c = np.sum(weights * (np.log(B[ok] * scale[ok]) - p * np.log(N[ok]))) / weights.sum()
        ax.plot(grid, np.exp(log_c) * grid**p, color="C1",
                label=rf"fit: exponent {p:.2f} ± {p_sem:.2f}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"number of disks $N$")
    ax.set_ylabel(r"tail amplitude $B N^3$  [$m\sigma^2$]")
    ax.legend(loc="upper left")


def plot_growth_rates(ax, summary: dict) -> None:
    """z⊥(k) fitted to the seed-mean power of the early shear modes, every N, against
    γ0 − D⊥k² (Enskog D⊥)."""
    from analysis import theory

    runs = [s for s in summary["runs"] if s.get("growth", {}).get("z")]
    colours = _colours_by_N(summary)
    k_max = 0.0
    for s in runs:
        g = s["growth"]
        k = np.asarray(g["k"], dtype=float)
        k_max = max(k_max, float(k.max()))
        # a rate that could not be measured is null in the JSON: NaN, not drawn
        ax.errorbar(k, [_number(z) for z in g["z"]], yerr=[_number(e) for e in g["z_sem"]],
                    fmt="o", ms=4,
                    color=colours[int(s["N"])], label=f"N = {s['N']} ({g['seeds']} seeds)")
    if runs:
        phi, alpha = runs[0]["phi"], runs[0]["alpha"]
        grid = np.linspace(0.0, 1.1 * max(k_max, theory.k_perp_star(phi, alpha)), 200)
        ax.plot(grid, theory.z_perp(grid, phi, alpha), color="k", ls="--", lw=1.0,
                label=f"γ0 − D⊥k², D⊥ = {theory.D_perp(phi):.3f} (Enskog)")
        ax.set_ylim(-0.1, 0.15)
    else:
        ax.text(0.5, 0.5, "no growth rates\n(too few seeds or early dumps)", ha="center",
                va="center", transform=ax.transAxes)
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_xlabel(r"wave number $k$  [$1/\sigma$]")
    ax.set_ylabel(r"shear-mode growth rate $z_\perp$  [per collision]")
    ax.legend(loc="lower left", fontsize=8)


def sweep_figure(summary: dict, run_dirs):
    fig, (left, middle, right) = plt.subplots(1, 3, figsize=(16.0, 4.2))
    plot_energy_tails(left, summary, run_dirs)
    plot_size_scaling(middle, summary)
    plot_growth_rates(right, summary)
    fig.tight_layout()
    return fig


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m analysis.figures.sweep_figures",
                                     description="Figure 6: E(t) tails and B N^3 versus N.")
    parser.add_argument("--summary", required=True, help="summary JSON (python -m analysis.sweep)")
    parser.add_argument("--runs", nargs="+", required=True, help="run folders of the sweep")
    parser.add_argument("--out", required=True, help="path stem; writes STEM.png and STEM.pdf")
    args = parser.parse_args(argv)
    summary = json.loads(Path(args.summary).read_text())
    fig = sweep_figure(summary, args.runs)
    png, pdf = save_figure(fig, args.out)
    plt.close(fig)
    print(f"wrote {png} and {pdf}")


if __name__ == "__main__":
    main()
