"""Theory-only figures (docs/physics.md): 1, dispersion relations; 2, the Landau energy.

CLI: python -m analysis theory-figures --out DIR [--phi 0.4 --alpha 0.85 --N 400]
writes DIR/fig1_dispersion.{png,pdf} and DIR/fig2_landau.{png,pdf}.
"""
import argparse
from pathlib import Path

import numpy as np
from matplotlib.ticker import FuncFormatter

from analysis.models import theory as th
from analysis.present.figures.style import plt, save_figure

K_AXIS_MIN_EXTENT = 0.7  # σ⁻¹: at the reference scene covers k0(N = 50) = 0.63 and both thresholds
TOP_LABEL_GAP = 0.07     # fraction of the k axis between two labelled N ticks (~4 digits wide)
H_UNIT = 1e-3  # σ⁻² per collision: the scale of the Landau energy at the reference scene
H_LABEL = r"$H$ ($10^{-3}\,\sigma^{-2}$ per collision)"


def _figure_and_axes(ax):
    if ax is None:
        fig, ax = plt.subplots()
        return fig, ax
    return ax.figure, ax


def plot_dispersion(phi, alpha, ax=None, N_values=th.STABILITY_PLOT_N, D=None, k_max=None):
    """Figure 1: Re z⊥, z_H, z± versus k, thresholds k*⊥, k*_H and k0(N) marked.

    The longitudinal modes use elastic Enskog transport; z⊥ uses D (Enskog by default) and is also
    drawn with the paper's D⊥ = 0.334 for comparison. Returns the figure.
    """
    fig, ax = _figure_and_axes(ax)
    k_perp = th.k_perp_star(phi, alpha, D=D)
    k_heat = th.k_heat_star(phi, alpha)
    k0_values = np.array([th.k0(N, phi) for N in N_values])
    if k_max is None:
        k_max = max(K_AXIS_MIN_EXTENT, 1.3 * k_perp, 1.1 * k0_values.max())
    k = np.linspace(0.0, k_max, 701)
    modes = th.dispersion_relations(k, phi, alpha, D=D)
    # Vertical scale: γ0, or for elastic disks (γ0 = 0) the shear decay at the axis end.
    rate_scale = th.gamma0(alpha) or 0.25 * th.D_perp_enskog(phi) * k_max ** 2

    # Vortices without clusters: the window the Landau theory is for.
    ax.axvspan(k_heat, k_perp, color="tab:green", alpha=0.08, lw=0)
    ax.axhline(0.0, color="k", lw=0.8)
    ax.plot(k, modes.z_perp.real, color="tab:blue", label=r"$z_\perp$ (shear)")
    ax.plot(k, th.z_perp(k, phi, alpha, D=th.D_PERP_PAPER), color="tab:blue", ls=":", lw=1.2,
            label=rf"$z_\perp$, $D_\perp={th.D_PERP_PAPER}$ (paper)")
    ax.plot(k, modes.z_H.real, color="tab:red", label=r"$z_H$ (heat)")
    ax.plot(k, modes.z_plus.real, color="tab:purple", ls="--", label=r"Re $z_+$ (sound)")
    ax.plot(k, modes.z_minus.real, color="tab:orange", ls="-.", label=r"Re $z_-$ (sound)")

    for k_star, name, colour in ((k_perp, r"$k^*_\perp$", "tab:blue"),
                                 (k_heat, r"$k^*_H$", "tab:red")):
        ax.axvline(k_star, color=colour, lw=0.9, ls="--", alpha=0.7)
        ax.annotate(f"{name} = {k_star:.3f}", (k_star, 1.3 * rate_scale), xytext=(3, 0),
                    textcoords="offset points", color=colour, fontsize=9, va="center")

    ax.set_xlim(0.0, k_max)
    ax.set_ylim(-2.2 * rate_scale, 1.45 * rate_scale)
    ax.set_xlabel(r"wave number $k$ ($\sigma^{-1}$)")
    ax.set_ylabel(r"growth rate Re $z(k)$ (per collision)")
    ax.set_title(rf"Linear stability of the cooling state, $\phi={phi}$, $\alpha={alpha}$",
                 pad=26)

    # k0(N) of the boxes, as ticks on a top axis and dots on the shear-mode curve.
    ax.plot(k0_values, th.z_perp(k0_values, phi, alpha, D=D), "o", color="tab:blue", ms=3.5,
            label=r"$k_0(N)$ on $z_\perp$")
    top = ax.twiny()
    top.set_xlim(ax.get_xlim())
    # Label a tick only if it is TOP_LABEL_GAP of the axis from the last labelled one, starting
    # from the largest N (the crowded end), so the labels never run together ("1000600" at a
    # gap of 0.03 σ⁻¹, 3 px apart).
    labels = [""] * len(k0_values)
    last = np.inf
    for i in np.argsort(k0_values):
        if abs(k0_values[i] - last) >= TOP_LABEL_GAP * k_max:
            labels[i], last = str(N_values[i]), k0_values[i]
    top.set_xticks(k0_values)
    top.set_xticklabels(labels, fontsize=8)
    top.set_xlabel(r"$N$ with $k_0 = 2\pi/L$", fontsize=9, labelpad=6)
    top.grid(False)
    ax.legend(loc="lower left", ncol=2)
    return fig


def plot_landau(phi, alpha, N, ax=None, D=None, n_grid=201):
    """Figure 2: the Landau energy H on the (S_k0,x, S_k0,y) plane (left) and a cut (right).

    The dashed circle is the ring of minima Q* = k0²A0²/2. Returns the figure. If ``ax`` is given
    only the contour map is drawn into it.
    """
    Q_star, H_star = th.landau_minimum(N, phi, alpha, D=D)
    radius = np.sqrt(Q_star) if Q_star > 0 else 0.5 * th.k0(N, phi)
    extent = 1.45 * radius
    s = np.linspace(-extent, extent, n_grid)
    S_x, S_y = np.meshgrid(s, s)
    # H is of order 1e-3 σ⁻²: plot it in units of 1e-3 so ticks stay readable.
    H = th.landau_energy(S_x, S_y, N, phi, alpha, D=D) / H_UNIT

    if ax is None:
        fig, (ax, cut) = plt.subplots(1, 2, figsize=(10.0, 4.2),
                                      gridspec_kw={"width_ratios": [1.15, 1.0]})
    else:
        fig, cut = ax.figure, None

    # Colour scale from the ring of minima to a little above the central hump (H = 0), so the
    # Mexican-hat shape is visible; the outer wall is saturated.
    H_low = H_star / H_UNIT if H_star < 0 else H.min()
    H_high = 0.6 * abs(H_low) if H_star < 0 else np.percentile(H, 90)
    levels = np.linspace(H_low, H_high, 25)
    filled = ax.contourf(S_x, S_y, H, levels=levels, cmap="viridis", extend="max")
    filled.set_rasterized(True)  # keeps the PDF small; lines and text stay vector
    ax.contour(S_x, S_y, H, levels=levels[::3], colors="k", linewidths=0.4, alpha=0.5)
    ring = np.linspace(0, 2 * np.pi, 361)
    if Q_star > 0:
        ax.plot(radius * np.cos(ring), radius * np.sin(ring), "w--", lw=1.2,
                label=rf"minima $|S| = k_0A_0/\sqrt{{2}} = {radius:.3f}\,\sigma^{{-1}}$")
        ax.legend(loc="upper right", fontsize=8, labelcolor="w")
    ax.set_aspect("equal")
    ax.grid(False)
    ax.set_xlabel(r"$S_{k_0,x}$ ($\sigma^{-1}$)")
    ax.set_ylabel(r"$S_{k_0,y}$ ($\sigma^{-1}$)")
    ax.set_title(rf"Landau energy, $N={N}$, $\phi={phi}$, $\alpha={alpha}$")
    ax.plot(0.0, 0.0, "+", color="w", ms=8)
    # "+ 0.0" turns a printed −0.0 into 0.0
    fig.colorbar(filled, ax=ax, label=H_LABEL,
                 format=FuncFormatter(lambda value, _: f"{round(value, 1) + 0.0:.1f}"))

    if cut is not None:
        cut.axhline(0.0, color="k", lw=0.8)
        cut.plot(s, th.landau_energy(s, 0.0, N, phi, alpha, D=D) / H_UNIT, color="tab:blue",
                 label=r"$H(S_{k_0,x}, 0)$")
        if Q_star > 0:
            cut.axvline(radius, color="tab:red", ls="--", lw=0.9)
            cut.axvline(-radius, color="tab:red", ls="--", lw=0.9,
                        label=rf"$\pm k_0A_0/\sqrt{{2}}$, $A_0 = {th.shear_amplitude(N, phi, alpha, D=D):.2f}$")
            cut.axhline(H_star / H_UNIT, color="tab:gray", ls=":", lw=0.9,
                        label=rf"$H^* = {H_star / H_UNIT:.2f}\times10^{{-3}}\,\sigma^{{-2}}$")
        cut.set_xlabel(r"$S_{k_0,x}$ ($\sigma^{-1}$)")
        cut.set_ylabel(H_LABEL)
        cut.set_title("cut along $S_{k_0,y} = 0$")
        cut.legend(loc="upper center", fontsize=8)
    fig.tight_layout()
    return fig


def make_theory_figures(out, phi=th.REFERENCE_SCENE["phi"], alpha=th.REFERENCE_SCENE["alpha"],
                        N=th.REFERENCE_SCENE["N"]):
    """Write fig1_dispersion and fig2_landau (PNG + PDF) into ``out``; return the four paths."""
    out = Path(out)
    paths = []
    for stem, fig in (("fig1_dispersion", plot_dispersion(phi, alpha)),
                      ("fig2_landau", plot_landau(phi, alpha, N))):
        paths.extend(save_figure(fig, out / stem))
        plt.close(fig)
    return paths


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="python -m analysis theory-figures",
        description="Figures 1 (dispersion relations with thresholds and k0(N)) and 2 (the "
                    "Landau energy in the S_k0 plane) from the zeroth-order theory alone; "
                    "writes fig1_dispersion and fig2_landau as PNG and PDF. Units "
                    "sigma = m = T0 = 1.")
    parser.add_argument("--out", required=True, type=Path, metavar="DIR",
                        help="output folder (created if missing)")
    parser.add_argument("--phi", type=float, default=th.REFERENCE_SCENE["phi"],
                        help="area (packing) fraction phi, dimensionless "
                             "(default: %(default)s)")
    parser.add_argument("--alpha", type=float, default=th.REFERENCE_SCENE["alpha"],
                        help="coefficient of normal restitution alpha, dimensionless "
                             "(default: %(default)s)")
    parser.add_argument("--N", type=int, default=th.REFERENCE_SCENE["N"],
                        help="number of disks whose k0 = 2 pi/L sets the Landau energy of "
                             "figure 2 (default: %(default)s)")
    args = parser.parse_args(argv)
    for path in make_theory_figures(args.out, args.phi, args.alpha, args.N):
        print(path)


if __name__ == "__main__":
    main()
