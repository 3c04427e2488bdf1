"""The stiff-limit figure: every observable of summary.json "stiff_limit" against κ (PNG + PDF).

One panel per observable: the seed mean at each grid point (one standard error; the production
setting ringed, other n_c as squares), the fitted X0 + aκ (at the production n_c where a b/n_c
term was fitted) and its limit X0 at κ = 0 with its error, the tolerance band ±t|X0| around it
shaded, and the verdict in the title.

    python -m analysis.present.figures.stiff_limit_figures --summary results/default/summary.json \\
        --out results/default/figures/stiff_limit
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

from matplotlib.ticker import MaxNLocator

from analysis.present.figures.style import plt, save_figure
from analysis.fitting.fits import relative_distance

# Axis labels with units (σ = m = T0 = 1; time in σ(m/T0)^½).
LABELS = {
    "collision_rate": r"collision rate / Enskog's, $\tau$ 1–6",
    "cooling_rate": r"cooling rate / Haff's, $\tau$ 1–6",
    "shear_amplitude_over_v0": r"$A/\bar v_0$ (final dump)",
    "E_over_T": r"$E/\bar T$ (final dump)",
    "decay_rate": r"decay rate $r$ of $\bar T$ (per collision)",
    "T_e_fit": r"$T_e$ ($T_0$)",
    "B": r"tail amplitude $B$ ($m\sigma^2$)",
    "t_e": r"$t_e$ ($\sigma\sqrt{m/T_0}$)",
    "dT_dn_ratio": r"$\delta\tilde T/\delta\tilde n$",
}


# Panel titles: the observable's symbol, not its summary.json key.
SYMBOLS = {
    "collision_rate": r"collision rate $\omega/\omega_E$",
    "cooling_rate": r"cooling rate / Haff's",
    "shear_amplitude_over_v0": r"$A/\bar v_0$",
    "E_over_T": r"$E/\bar T$",
    "decay_rate": r"decay rate $r$",
    "T_e_fit": r"$T_e$",
    "B": r"$B$",
    "t_e": r"$t_e$",
    "dT_dn_ratio": r"$\delta\tilde T/\delta\tilde n$",
}


def _num(x) -> float:
    return float("nan") if x is None else float(x)


def stiff_limit_figure(stiff: dict):
    names = list(stiff["observables"])
    cols = 3
    rows = math.ceil(len(names) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.6 * cols, 3.6 * rows), squeeze=False,
                             layout="constrained")
    production = stiff.get("production", {})
    kappa_p, nc_p = production.get("kappa"), production.get("steps_per_contact")
    kappa_max = max(stiff["kappas"])
    for ax, name in zip(axes.flat, names):
        obs = stiff["observables"][name]
        points = obs.get("points", [])
        for point in points:
            at_production = (point["kappa"] == kappa_p and point["steps_per_contact"] == nc_p)
            other_nc = point["steps_per_contact"] != nc_p
            ax.errorbar(point["kappa"], _num(point["mean"]), yerr=_num(point["sem"]),
                        marker="s" if other_nc else "o", color="C1" if other_nc else "C0",
                        capsize=3, ms=5, ls="none")
            if at_production:
                ax.plot(point["kappa"], _num(point["mean"]), marker="o", ms=11, mfc="none",
                        mec="k", ls="none")
        limit = obs["limit"]
        X0, X0_sem = _num(limit.get("mean")), _num(limit.get("sem"))
        if math.isfinite(X0):
            kappa = np.linspace(0.0, 1.05 * kappa_max, 50)
            slope = _num((obs.get("slope_kappa") or {}).get("mean"))
            offset = _num((obs.get("slope_inv_steps") or {}).get("mean")) / nc_p \
                if obs.get("slope_inv_steps") else 0.0
            if math.isfinite(slope):
                ax.plot(kappa, X0 + slope * kappa + offset, "k--", lw=1)
            band = stiff["tolerance"] * abs(X0)
            ax.axhspan(X0 - band, X0 + band, color="0.88", zorder=0)
            ax.errorbar(0.0, X0, yerr=X0_sem if math.isfinite(X0_sem) else None, marker="*",
                        ms=11, color="C3", capsize=3, ls="none")
        ax.set_xlim(-0.04 * kappa_max, 1.08 * kappa_max)
        ax.set_xlabel(r"contact fraction $\kappa = t_c\,\omega$")
        ax.set_ylabel(LABELS.get(name, name))
        r = _num(obs.get("cross_kappa_correlation"))
        relative = relative_distance(obs["distance"], limit) if isinstance(
            obs.get("distance"), dict) else {"mean": float("nan"), "sem": float("nan")}
        distance = (f"distance {relative['mean']:+.1%} ± {relative['sem']:.1%}, "
                    if math.isfinite(_num(relative["mean"])) else "")
        ax.set_title(f"{SYMBOLS.get(name, name)}: {obs['verdict']}\n{distance}"
                     f"{obs.get('error_model', '?')} errors, seed r = {r:+.2f}", fontsize=9)
        ax.xaxis.set_major_locator(MaxNLocator(4))
    for ax in list(axes.flat)[len(names):]:
        ax.axis("off")
    fig.suptitle(f"stiff limit at N = {stiff['N']}, seeds {stiff['seeds']}: points ± 1 s.e. "
                 f"(ringed: production; squares: other $n_c$)\ndashed: fit, star: limit "
                 f"$\\kappa\\to 0$, grey: tolerance ±{stiff['tolerance']:g} (relative)",
                 fontsize=9)
    return fig


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m analysis.present.figures.stiff_limit_figures",
                                     description="The stiff-limit figure (PNG + PDF) from "
                                                 "summary.json \"stiff_limit\".")
    parser.add_argument("--summary", required=True, help="summary.json with \"stiff_limit\"")
    parser.add_argument("--out", required=True, metavar="STEM",
                        help="output path without suffix; writes STEM.png and STEM.pdf")
    args = parser.parse_args(argv)
    summary = json.loads(Path(args.summary).read_text())
    if "stiff_limit" not in summary:
        parser.error(f"{args.summary} has no \"stiff_limit\" (the stage was disabled?)")
    fig = stiff_limit_figure(summary["stiff_limit"])
    png, pdf = save_figure(fig, args.out)
    plt.close(fig)
    print(f"wrote {png} and {pdf}")


if __name__ == "__main__":
    main()
