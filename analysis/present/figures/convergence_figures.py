"""The figure of the κ × n_c convergence grid (PNG + PDF) from its stored convergence.json:
per observable, each setting's relative distance from the κ → 0, n_c → ∞ limit against κ, one
line per n_c, with the tolerance band.

    python -m analysis convergence --out DIR        (writes DIR/convergence.json)
    python -m analysis.present.figures.convergence_figures --json DIR/convergence.json \\
        --out DIR/convergence
"""

from __future__ import annotations

import argparse

from analysis.present.figures.style import plt, save_figure
from physics.contracts import number, read_json


def convergence_figure(check: dict):
    """The figure of one convergence.json (its "table", "limits", "tolerance"); null is NaN."""
    names = list(check["limits"])
    fig, axes = plt.subplots(1, len(names), figsize=(4.2 * len(names), 3.6), squeeze=False)
    for ax, name in zip(axes[0], names):
        lim, lim_sem = number(check["limits"][name]["value"]), number(check["limits"][name]["sem"])
        for nc in sorted({r["steps_per_contact"] for r in check["table"]}):
            rows = [r for r in check["table"] if r["steps_per_contact"] == nc]
            ax.errorbar([r["kappa"] for r in rows],
                        [number(r[name + "_distance"]) / lim for r in rows],
                        yerr=[number(r[name + "_distance_sem"]) / abs(lim) for r in rows],
                        marker="o", capsize=3, label=f"$n_c$ = {nc}")
        ax.axhspan(-check["tolerance"], check["tolerance"], color="0.9", label="tolerance")
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_xscale("log")
        ax.set_xlabel(r"contact fraction $\kappa = t_c\,\omega$ (dimensionless)")
        ax.set_ylabel(f"{name}: relative distance from limit")
        ax.set_title(f"{name}: limit {lim:.4f} ± {lim_sem:.4f}", fontsize=9)
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    return fig


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m analysis.present.figures.convergence_figures",
        description="The convergence grid's figure (PNG + PDF) from its convergence.json.")
    parser.add_argument("--json", required=True, help="convergence.json of "
                                                      "`python -m analysis convergence`")
    parser.add_argument("--out", required=True, metavar="STEM",
                        help="output path without suffix; writes STEM.png and STEM.pdf")
    args = parser.parse_args(argv)
    check = read_json(args.json)
    if check is None:
        parser.error(f"--json {args.json}: no such file (run python -m analysis convergence)")
    fig = convergence_figure(check)
    png, pdf = save_figure(fig, args.out)
    plt.close(fig)
    print(f"wrote {png} and {pdf}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
