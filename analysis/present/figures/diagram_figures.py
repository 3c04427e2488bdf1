"""The stability diagram (issue 16): measured regimes of every (φ, α, N) beside the linear
theory's thresholds, from summary.json "scenes" (analysis/stages/sweep.py). PNG + PDF each.

stability_diagram: one panel per φ, k0 = 2π/L (log) against α; a marker per size, its shape
and colour the measured regime (analysis/measure/regimes.py classifier, the late dumps), ringed in black
where it is not the theory's, framed by a red square where some seed showed clusters at an
earlier dump that the late state no longer has (summary "transient_clusters"); the curves k*⊥(α) (shear mode) and k*_H(α) (heat mode) of analysis/models/theory.py
at that φ, the three theory regions shaded; the right axis reads k0 as N at that φ.
stability_diagram_phi (when some α has several φ): one panel per such α, k0 against φ with
k*⊥(φ), k*_H(φ).

    python -m analysis.present.figures.diagram_figures --summary results/diagram/summary.json \
        --out results/diagram/figures/stability_diagram
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from analysis.models import theory
from analysis.present.figures.style import plt, save_figure

# measured regime -> (marker, colour, legend label); the theory regions use the same colours
REGIME_STYLE = {
    "homogeneous": ("o", "#1f77b4", "homogeneous"),
    "shear": ("^", "#ff7f0e", "shear state"),
    "clusters": ("s", "#d62728", "clusters"),
    "mixed": ("X", "#7f7f7f", "seeds disagree"),
    None: (".", "#bbbbbb", "not classified"),
}
ALPHA_CURVE = (0.3, 0.995)      # α range of the threshold curves (α = 1 has none)
PHI_CURVE = (0.02, 0.7)
SHADE = 0.08


TRANSIENT_LABEL = "clusters at some τ (a seed), late state not clusters"


def transient_clusters(entry) -> bool:
    """Some seed showed clusters at a dump (summary "transient_clusters", analysis/stages/sweep.py)
    while the size's late regime is not "clusters": the transient clustering near k*_H."""
    return bool((entry.get("transient_clusters") or {}).get("appeared")) \
        and entry.get("regime_measured") != "clusters"


def _regime_key(entry):
    regime = entry.get("regime_measured")
    return regime if regime in REGIME_STYLE else None


def _theory_curves(ax, x, k_perp, k_heat, y_range):
    """k*⊥ and k*_H against x, the regions between them shaded in the regimes' colours."""
    lo, hi = y_range
    ax.fill_between(x, k_perp, hi, color=REGIME_STYLE["homogeneous"][1], alpha=SHADE, lw=0)
    ax.fill_between(x, k_heat, k_perp, color=REGIME_STYLE["shear"][1], alpha=SHADE, lw=0)
    ax.fill_between(x, lo, k_heat, color=REGIME_STYLE["clusters"][1], alpha=SHADE, lw=0)
    ax.plot(x, k_perp, "k-", lw=1.4, label=r"$k^*_\perp$ (shear mode, theory)")
    ax.plot(x, k_heat, "k--", lw=1.4, label=r"$k^*_H$ (heat mode, theory)")


def _markers(ax, entries, x_key):
    """One marker per entry at (entry[x_key], k0), the measured regime's style; disagreements
    with the theory's regime ringed."""
    for regime, (marker, colour, label) in REGIME_STYLE.items():
        chosen = [e for e in entries if _regime_key(e) == regime]
        if chosen:
            ax.scatter([e[x_key] for e in chosen], [e["k0"] for e in chosen], marker=marker,
                       s=46, color=colour, edgecolor="k", linewidths=0.4, zorder=3,
                       label=f"measured: {label}")
    transient = [e for e in entries if transient_clusters(e)]
    if transient:      # the late state alone hides clusters that formed and dissolved
        ax.scatter([e[x_key] for e in transient], [e["k0"] for e in transient], marker="s",
                   s=110, facecolor="none", edgecolor=REGIME_STYLE["clusters"][1],
                   linewidths=1.3, zorder=4, label=TRANSIENT_LABEL)
    wrong = [e for e in entries if e.get("regime_measured") is not None
             and e["regime_measured"] != e["regime_theory"]]
    if wrong:
        ax.scatter([e[x_key] for e in wrong], [e["k0"] for e in wrong], s=170,
                   facecolor="none", edgecolor="k", linewidths=1.0, zorder=4,
                   label="measured ≠ theory")


def _k_range(entries, curves):
    values = np.concatenate([[e["k0"] for e in entries], *[np.ravel(c) for c in curves]])
    values = values[np.isfinite(values) & (values > 0)]
    return float(values.min()) / 1.4, float(values.max()) * 1.4


def _size_axis(ax, phi):
    """A right axis reading k0 as N at packing fraction φ (theory.size_at_wavenumber, the
    inverse of theory.k0; clipped away from 0, where matplotlib probes the transform)."""
    def to_N(k):
        return theory.size_at_wavenumber(np.maximum(np.asarray(k, dtype=float), 1e-9), phi)

    def to_k(N):
        return theory.k0(np.maximum(np.asarray(N, dtype=float), 1e-9), phi)

    right = ax.secondary_yaxis("right", functions=(to_N, to_k))
    right.set_ylabel(f"number of disks N at φ = {phi:g}")
    return right


def alpha_figure(scenes: list[dict]):
    """k0 against α, one panel per φ (module docstring)."""
    phis = sorted({e["phi"] for e in scenes})
    fig, axes = plt.subplots(1, len(phis), figsize=(6.4 * len(phis), 4.8), squeeze=False)
    for ax, phi in zip(axes[0], phis):
        entries = [e for e in scenes if e["phi"] == phi]
        alpha = np.linspace(*ALPHA_CURVE, 200)
        k_perp = theory.k_perp_star(phi, alpha)
        k_heat = theory.k_heat_star(phi, alpha)
        y_range = _k_range(entries, [])
        _theory_curves(ax, alpha, k_perp, k_heat, y_range)
        _markers(ax, entries, "alpha")
        ax.set_yscale("log")
        ax.set_ylim(*y_range)
        ax.set_xlim(min(ALPHA_CURVE[0], min(e["alpha"] for e in entries) - 0.05), 1.0)
        ax.set_xlabel("restitution coefficient α (dimensionless)")
        ax.set_ylabel(r"smallest wavenumber $k_0 = 2\pi/L$ ($\sigma^{-1}$)")
        agree = [e for e in entries if e.get("regime_measured") is not None]
        same = sum(e["regime_measured"] == e["regime_theory"] for e in agree)
        ax.set_title(f"φ = {phi:g}: measured = theory in {same} of {len(agree)} sizes")
        _size_axis(ax, phi)
        ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    return fig


def phi_figure(scenes: list[dict]):
    """k0 against φ, one panel per α that has several φ; None if no α has."""
    alphas = sorted(a for a in {e["alpha"] for e in scenes}
                    if len({e["phi"] for e in scenes if e["alpha"] == a}) > 1)
    if not alphas:
        return None
    fig, axes = plt.subplots(1, len(alphas), figsize=(6.0 * len(alphas), 4.8), squeeze=False)
    for ax, alpha in zip(axes[0], alphas):
        entries = [e for e in scenes if e["alpha"] == alpha]
        phi = np.linspace(*PHI_CURVE, 200)
        k_perp = theory.k_perp_star(phi, alpha)
        k_heat = np.array([theory.k_heat_star(p, alpha) for p in phi])
        y_range = _k_range(entries, [])
        _theory_curves(ax, phi, k_perp, k_heat, y_range)
        _markers(ax, entries, "phi")
        ax.set_yscale("log")
        ax.set_ylim(*y_range)
        ax.set_xlabel("area fraction φ (dimensionless)")
        ax.set_ylabel(r"smallest wavenumber $k_0 = 2\pi/L$ ($\sigma^{-1}$)")
        ax.set_title(f"α = {alpha:g}")
        ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    return fig


def write_figures(summary: dict, stem) -> list[Path]:
    """stability_diagram at `stem` and, where some α has several φ, `stem`_phi; the paths."""
    scenes = summary.get("scenes")
    if not scenes:
        raise ValueError("summary has no \"scenes\" (written by analysis/stages/sweep.py)")
    written = []
    fig = alpha_figure(scenes)
    written += save_figure(fig, stem)
    plt.close(fig)
    fig = phi_figure(scenes)
    if fig is not None:
        written += save_figure(fig, f"{stem}_phi")
        plt.close(fig)
    return [Path(p) for p in written]


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m analysis.present.figures.diagram_figures",
                                     description="The stability diagram (PNG + PDF) from "
                                                 "summary.json \"scenes\".")
    parser.add_argument("--summary", required=True, help="summary.json with \"scenes\"")
    parser.add_argument("--out", required=True, metavar="STEM",
                        help="output path without suffix: STEM.png/.pdf, and STEM_phi.png/.pdf "
                             "when some alpha has several phi")
    args = parser.parse_args(argv)
    summary = json.loads(Path(args.summary).read_text())
    try:
        paths = write_figures(summary, args.out)
    except ValueError as error:
        parser.error(f"{args.summary}: {error}")
    print("wrote " + ", ".join(str(p) for p in paths))


if __name__ == "__main__":
    main()
