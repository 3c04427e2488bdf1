"""The constitutive-law figure of `python -m analysis constitutive`: per (α, N) group the binned
strips' η_eff/η_GD and N1/p against a* (points ± 1 s.e.) beside the shear-flow rheology's
curves at the group's mean strip φ (lines).

    python -m analysis constitutive-figure --json STEM.json --out STEM    # STEM.png, STEM.pdf
"""
import argparse
import json
import sys
from pathlib import Path

from analysis.present.figures.style import legend_outside, plt, save_figure, sequence_colours


def constitutive_figure(groups):
    """groups: the "groups" of the command's JSON (bins, curve, alpha, N)."""
    fig, (eta_ax, n1_ax) = plt.subplots(1, 2, figsize=(10.0, 4.2))
    for colour, g in zip(sequence_colours(len(groups)), groups):
        label = f"α = {g['alpha']:g}, N = {g['N']}"
        rows = [r for r in g["bins"] if r["eta_over_gd"] is not None]
        eta_ax.errorbar([r["reduced_shear_rate"] for r in rows], [r["eta_over_gd"] for r in rows],
                        yerr=[r["eta_over_gd_sem"] or 0.0 for r in rows], fmt="o", ms=4,
                        color=colour, capsize=2, label=f"{label}, measured")
        rows = [r for r in g["bins"] if r["n1_over_p"] is not None]
        n1_ax.errorbar([r["reduced_shear_rate"] for r in rows], [r["n1_over_p"] for r in rows],
                       yerr=[r["n1_over_p_sem"] or 0.0 for r in rows], fmt="o", ms=4,
                       color=colour, capsize=2, label=f"{label}, measured")
        c = g["curve"]
        eta_ax.plot(c["a_star"], c["eta_over_gd"], "-", color=colour, lw=1.2,
                    label=f"{label}, rheology at φ = {c['phi']:.3f}")
        n1_ax.plot(c["a_star"], c["n1_over_p"], "-", color=colour, lw=1.2,
                   label=f"{label}, rheology")
    eta_ax.axhline(1.0, color="0.5", lw=0.8, ls="--")
    eta_ax.set_xlabel("reduced shear rate a* = |∂u/∂y|/ω (dimensionless)")
    eta_ax.set_ylabel("η_eff / η_Garzó–Dufty (dimensionless)")
    eta_ax.set_title("shear viscosity, steep strips")
    n1_ax.axhline(0.0, color="0.5", lw=0.8, ls="--")
    n1_ax.set_xlabel("reduced shear rate a* = |∂u/∂y|/ω (dimensionless)")
    n1_ax.set_ylabel("(P_xx − P_yy) / p (dimensionless)")
    n1_ax.set_title("normal stress difference, all strips")
    legend_outside(n1_ax, fontsize=7)
    fig.suptitle("the constitutive law per strip: points ± 1 s.e. (bins of a*), lines the "
                 "uniform-shear-flow rheology (no fit)", fontsize=9)
    return fig


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m analysis constitutive-figure",
        description="The constitutive-law figure (PNG + PDF) from the table of "
                    "`python -m analysis constitutive`.")
    parser.add_argument("--json", required=True, help="STEM.json of python -m analysis constitutive")
    parser.add_argument("--out", required=True, metavar="STEM",
                        help="output path without suffix; writes STEM.png and STEM.pdf")
    args = parser.parse_args(argv)
    path = Path(args.json)
    try:
        groups = json.loads(path.read_text())["groups"]
    except (OSError, ValueError, KeyError, TypeError) as error:
        parser.error(f"--json {path}: not a table of python -m analysis constitutive ({error})")
    fig = constitutive_figure(groups)
    png, pdf = save_figure(fig, args.out)
    plt.close(fig)
    print(f"wrote {png} and {pdf}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
