"""Per-run figures (docs/physics.md, figures 3, 4, 5, 7, Haff's law, shear growth rates).

    python -m analysis figures RUN --out DIR

writes DIR/{fig3_snapshot, fig4_shear_profile, fig5_energy_temperature,
fig7_density_temperature, haff, shear_growth}.{png,pdf}; shear_growth is skipped (with a
message) when the run has too few early dumps. Theory (analysis/models/theory.py) is drawn beside the
simulation in every panel, and in figs 4, 5 and 7 the 1D granular hydrodynamics
(analysis/models/hydrodynamics.py, Garzó–Dufty coefficients, no fit) with each of its two stress
closures, Navier–Stokes and the shear-flow rheology, as a curve of its own: each solved once
per run to the run's final τ and shared by the three figures (`hydro_histories`, cached); a
closure whose solve fails or is not finite is left out with a message. Their profiles are
drawn against the MD's coordinate through the shear phase, ψ = k0s + θ with the MD's fitted θ.
Units: σ = m = T0 = 1.
"""

from __future__ import annotations

import argparse
import functools
import sys
from pathlib import Path

import numpy as np

from analysis.present.figures.style import (HYDRO_LINESTYLES, HYDRO_NAMES, legend_outside,
                                            name_the_run, panel_note, plain_log_ticks, plt,
                                            save_figure)
from analysis.io import reading
from analysis.io.entries import is_entry
from analysis.fitting import growth_fits, shear_fits
from analysis.measure import frame_measures, windows
from analysis.measure.fields import CoarseGrainedFields
from analysis.models import hydrodynamics, theory
# the stored 1D hydrodynamics, through its product's reader (hydro.json, <closure>.npz)
from analysis.stages import hydro_product
from analysis.stages.hydro_product import missing_products
from analysis.present.report import load_or_analyse
from physics.contracts import MASS, T0

THEORY_STYLE = {"color": "k", "linestyle": "--", "linewidth": 1.2}
# a colour per closure that no other curve of figs 4 and 5 uses (fig 7 colours by quantity)
HYDRO_COLOURS = {hydrodynamics.NAVIER_STOKES: "C2", hydrodynamics.RHEOLOGY: "C4"}
HYDRO_LINEWIDTH = 1.6
HANDLE_LENGTH = 3.0   # legend lines long enough to show the closures' patterns apart


def hydro_style(history, colour=None) -> dict:
    """The line style of a HydroHistory's closure (colour: the figure's own, else the closure's)."""
    closure = history.scene.closure
    return {"color": colour or HYDRO_COLOURS[closure], "linestyle": HYDRO_LINESTYLES[closure],
            "linewidth": HYDRO_LINEWIDTH}


def hydro_name(history) -> str:
    return HYDRO_NAMES[history.scene.closure]


@functools.lru_cache(maxsize=8)
def hydro_history(N, phi, alpha, tau_end, closure=hydrodynamics.NAVIER_STOKES):
    """The 1D hydrodynamics of the scene with one stress closure to tau_end (one solve per
    scene and closure, cached)."""
    scene = hydrodynamics.Scene(N=int(N), phi=float(phi), alpha=float(alpha), closure=closure)
    return hydrodynamics.ShearHydrodynamics(scene).run(float(tau_end))


def _is_finite(history) -> bool:
    """Every number a figure draws from the solution is finite (else: no curve, no legend)."""
    _, dn, dT, u = hydrodynamics.phase_profiles(history)
    return all(np.all(np.isfinite(a)) for a in (history.tau, history.T_bar, history.E, dn, dT, u))


def stored_history(product, N, phi, alpha, closure):
    """The solution of one closure in a hydrodynamics product folder (analysis/stages/hydro_product.py),
    or its error raised as ValueError: drawn as solved, not solved again."""

    error = hydro_product.read_product(product)["closures"][closure].get("error")
    if error is not None:
        raise ValueError(error)
    return hydro_product.load_history(hydro_product.history_file(product, closure), N, phi,
                                      alpha, closure)


def hydro_histories(N, phi, alpha, tau_end, product=None) -> tuple:
    """The solutions of both closures (hydrodynamics.CLOSURES) that solved to finite numbers,
    solved to tau_end, or read from the hydrodynamics product folder `product`; a closure that
    did not is named on stderr and left out of the figures."""
    histories = []
    for closure in hydrodynamics.CLOSURES:
        try:
            history = (hydro_history(N, phi, alpha, tau_end, closure) if product is None
                       else stored_history(product, N, phi, alpha, closure))
        except (ValueError, FloatingPointError) as error:
            print(f"figs 4, 5, 7: no {HYDRO_NAMES[closure]} curve ({error})", file=sys.stderr)
            continue
        if not _is_finite(history):
            print(f"figs 4, 5, 7: no {HYDRO_NAMES[closure]} curve (its solution is not finite)",
                  file=sys.stderr)
            continue
        histories.append(history)
    return tuple(histories)


def _hydro_against(history, k0, theta, L):
    """The hydro profiles (δñ, δT̃, u/v̄0) at the MD's coordinate s = (ψ − θ)/k0 mod L, sorted."""
    psi, dn, dT, u = hydrodynamics.phase_profiles(history)
    s = np.mod((psi - theta) / k0, L)
    order = np.argsort(s)
    s, dn, dT, u = s[order], dn[order], dT[order], u[order]
    # closed periodically, so the curve spans [0, L)
    wrap = lambda a: np.concatenate([a[-1:], a, a[:1]])   # noqa: E731
    return np.concatenate([s[-1:] - L, s, s[:1] + L]), wrap(dn), wrap(dT), wrap(u)
SNAPSHOT_CELL_SIDE = 4.0  # σ: ~8 disks per arrow, so the arrows show the flow, not the noise


def _new_axes(ax, figsize=None):
    if ax is not None:
        return ax.figure, ax
    fig, ax = plt.subplots(figsize=figsize)
    return fig, ax


def plot_snapshot(frame, ax=None):
    """Figure 3: disk positions and the coarse-grained flow field (arrows)."""
    fig, ax = _new_axes(ax, figsize=(5.6, 5.2))
    L = frame.box_length
    fields = CoarseGrainedFields(cell_side=SNAPSHOT_CELL_SIDE).compute(frame.positions,
                                                                      frame.velocities, L)
    # disk diameter σ = 1 drawn to scale: marker size in points² from the axes' data scale
    ax.set_xlim(0, L)
    ax.set_ylim(0, L)
    ax.set_aspect("equal")
    fig.canvas.draw()
    points_per_sigma = ax.get_window_extent().width / L * 72.0 / fig.dpi
    ax.scatter(frame.positions[:, 0], frame.positions[:, 1], s=points_per_sigma**2,
               color="0.75", edgecolors="0.45", linewidths=0.3)
    cx, cy = np.meshgrid(fields.cell_centers, fields.cell_centers, indexing="ij")  # [i, j] = x, y
    flow = np.nan_to_num(fields.scaled_flow)  # empty cells: no arrow
    # the largest arrow spans about one cell side
    reference = float(np.ceil(np.max(np.hypot(flow[..., 0], flow[..., 1]), initial=1.0)))
    arrows = ax.quiver(cx, cy, flow[..., 0], flow[..., 1], color="C3", pivot="middle",
                       angles="xy", scale_units="xy", scale=reference / fields.cell_side,
                       width=0.005)
    # the arrow scale as a key above the axes, right: an arrow one cell side long is |ũ| = reference
    ax.quiverkey(arrows, 0.80, 1.035, reference, f"|ũ| = {reference:g}", labelpos="E",
                 coordinates="axes", fontproperties={"size": 9})
    ax.set_xlabel("x (σ)")
    ax.set_ylabel("y (σ)")
    ax.set_title(f"τ = {frame.tau:.4g}: flow ũ = u/v̄0 in {fields.cell_side:.2g}σ cells",
                 fontsize=10, loc="left")
    ax.grid(False)
    return fig


def plot_shear_profile(frame, N, phi, alpha, ax=None, hydro=()):
    """Figure 4: flow component of every particle versus the gradient coordinate, with the fit,
    the zeroth-order A0 and (hydro: HydroHistories, one per closure) the 1D hydrodynamics'
    profiles."""
    fig, ax = _new_axes(ax)
    shear = frame_measures.shear_fit_of(frame)
    v0 = np.sqrt(2.0 * shear.T_bar.value / MASS)
    s = frame.positions[:, shear.gradient_axis]
    flow_component = frame.velocities[:, shear.flow_axis] / v0
    flow_name = "v_x" if shear.flow_axis == 0 else "v_y"
    coord_name = "y" if shear.gradient_axis == 1 else "x"
    ax.plot(s, flow_component, ".", color="0.6", markersize=3, label=f"{flow_name}/v̄0, disks")
    grid = np.linspace(0, frame.box_length, 400)
    a = shear.scaled_amplitude
    ax.plot(grid, shear.profile(grid) / v0, color="C0",
            label=f"fit A cos(k0{coord_name}+θ): A/v̄0 = {a.value:.2f} ± {a.sem:.2f}")
    A0 = theory.shear_amplitude(N, phi, alpha)
    ax.plot(grid, A0 * np.cos(shear.k0 * grid + shear.phase.value), **THEORY_STYLE,
            label=f"theory A0 = {A0:.2f} (fitted θ)")
    for history in hydro:
        hs, _, _, hu = _hydro_against(history, shear.k0, shear.phase.value, frame.box_length)
        ax.plot(hs, hu, **hydro_style(history),
                label=f"{hydro_name(history)}, τ = {history.tau[-1]:.4g} (fitted θ)")
    ax.set_xlabel(f"{coord_name} (σ)")
    ax.set_ylabel(f"{flow_name} / v̄0")
    ax.set_xlim(0, frame.box_length)
    ax.set_title(f"shear profile at τ = {frame.tau:.4g}")
    legend_outside(ax, fontsize=8, handlelength=HANDLE_LENGTH)
    return fig


def plot_energy_temperature(timeseries, analysis, N, phi, alpha, ax=None, hydro=()):
    """Figure 5: E(τ) and T̄(τ) (log scale) with Haff's and the shear state's laws, and
    (hydro: HydroHistories, one per closure) the 1D hydrodynamics' E(τ) and T̄(τ) from T0 = 1.
    Every measured number is analysis.json's (`analysis`): T̄ at the dumps
    ("coarsening_history"), the late law ("T_decay_rate", "T_e_fit", with their window) and
    the final E/T̄ ("E_over_T"), not a second measurement here."""
    fig, ax = _new_axes(ax)
    tau, E = timeseries["tau"], timeseries["E"]
    ax.semilogy(tau, E, color="C0", label="E (per particle)")
    dumps = analysis.get("coarsening_history")
    if dumps:
        ax.semilogy(dumps["tau"], dumps["T_bar"], "o", color="C1", label="T̄ at the dumps")
    else:
        print("fig5: no T̄ at the dumps drawn (analysis.json has no coarsening_history)",
              file=sys.stderr)
    g0 = theory.gamma0(alpha)
    early = np.linspace(0, min(tau.max(), 60.0), 100)
    ax.semilogy(early, theory.haff_energy_tau(early, 1.0, g0), color="0.4", linestyle=":",
                label="Haff: E0 exp(−2γ0τ)")
    ratio_theory = theory.energy_over_temperature(N, phi, alpha)
    title = "E and T̄"
    fitted = all(is_entry(analysis.get(key)) and analysis[key].get("value") is not None
                 for key in ("T_decay_rate", "T_e_fit"))
    if fitted:
        r, T_e = analysis["T_decay_rate"]["value"], analysis["T_e_fit"]["value"]
        tau_fit_min = float(analysis["T_decay_rate"]["window"][0])
        late = np.linspace(tau_fit_min * 0.5, tau.max(), 100)
        T_fit = T_e * np.exp(-r * late)
        ax.semilogy(late, T_fit, color="C1", linewidth=1.0,
                    label=f"fit T_e exp(−rτ), τ ≥ {tau_fit_min:.4g}: r = {r:.4f}")
        # the theory's slope 2x, through the fit at the window's start (T_e is free in theory)
        two_x = theory.temperature_decay_rate(N, phi, alpha)
        T_start = T_e * np.exp(-r * tau_fit_min)
        T_law = T_start * np.exp(-two_x * (late - tau_fit_min))
        ax.semilogy(late, T_law, **THEORY_STYLE,
                    label=f"theory slope 2x = {two_x:.4f}, through the fit at τ = {tau_fit_min:.4g}")
        ax.semilogy(late, ratio_theory * T_fit, color="k", linestyle="-.", linewidth=1.2,
                    label="(E/T̄)_theory · fitted T̄")
    else:   # a short run has no late window (analysis.json "skipped" says why)
        print("fig5: no late-time law drawn (analysis.json has no T̄ decay fit)", file=sys.stderr)
    for history in hydro:   # T̄ in the closure's pattern, E thin and solid, both in its colour
        style = hydro_style(history)
        ax.semilogy(history.tau, history.T_bar, **style,
                    label=f"{hydro_name(history)}: T̄ (from T0)")
        ax.semilogy(history.tau, history.E, **{**style, "linestyle": "-", "linewidth": 0.9},
                    label=f"{hydro_name(history)}: E")
    final = analysis.get("E_over_T")
    if is_entry(final) and final["value"] is not None:
        title += (f"; E/T̄ at τ = {analysis['meta']['tau_final']:.4g}: {final['value']:.2f} ± "
                  f"{final['sem']:.2f} (theory {ratio_theory:.2f})")
    ax.set_xlabel("τ (collisions per particle)")
    ax.set_ylabel("energy per particle (T0)")
    ax.set_title(title, fontsize=9)
    legend_outside(ax, fontsize=8, handlelength=HANDLE_LENGTH)
    return fig


def plot_density_temperature(frame, phi, alpha, n_bins=windows.PROFILE_BINS, ax=None, hydro=()):
    """Figure 7: δñ and δT̃ along the gradient, half-period fits, their amplitude ratio, and
    (hydro: HydroHistories, one per closure) the 1D hydrodynamics' δñ, δT̃."""
    fig, ax = _new_axes(ax)
    shear = frame_measures.shear_fit_of(frame)
    _, profile = frame_measures.profiles_of(frame, shear, n_bins)
    result = shear_fits.fit_density_temperature_profiles(profile.centers, profile.delta_n,
                                                   profile.delta_T, shear.k0, shear.phase.value)
    coord_name = "y" if shear.gradient_axis == 1 else "x"
    grid = np.linspace(0, frame.box_length, 400)
    ax.errorbar(profile.centers, profile.delta_n, yerr=profile.delta_n_sem, fmt="o", color="C0",
                markersize=4, label="δñ")
    ax.errorbar(profile.centers, profile.delta_T, yerr=profile.delta_T_sem, fmt="s", color="C3",
                markersize=4, label="δT̃")
    ax.plot(grid, result.density.evaluate(grid), color="C0",
            label="fit δñ: half period, phase from the shear fit")
    ax.plot(grid, result.temperature.evaluate(grid), color="C3", label="fit δT̃: the same")
    ratio_theory = theory.density_temperature_ratio(phi, alpha)
    a_n = result.density.cos_coefficient.value
    ax.plot(grid, -ratio_theory * a_n * np.cos(2 * (shear.k0 * grid + shear.phase.value)),
            **THEORY_STYLE, label=f"theory δT̃ = −{ratio_theory:.2f}·(fitted δñ)")
    for history in hydro:   # the quantity's colour, the closure's pattern
        hs, hdn, hdT, _ = _hydro_against(history, shear.k0, shear.phase.value, frame.box_length)
        ax.plot(hs, hdn, **hydro_style(history, "C0"), label=f"{hydro_name(history)}: δñ")
        ax.plot(hs, hdT, **hydro_style(history, "C3"), label=f"{hydro_name(history)}: δT̃")
    r = result.ratio
    ax.set_title(f"τ = {frame.tau:.4g}: δT̃/δñ = {r.value:.2f} ± {r.sem:.2f} "
                 f"(theory −{ratio_theory:.2f})")
    ax.set_xlabel(f"{coord_name} (σ)")
    ax.set_ylabel("relative deviation")
    ax.set_xlim(0, frame.box_length)
    legend_outside(ax, fontsize=8, handlelength=HANDLE_LENGTH)
    return fig


def plot_haff(timeseries, phi, alpha, haff_tau_max=windows.HAFF_TAU_MAX, ax=None):
    """E(t)/E0 versus t at early times against Haff's law (1 + γ0ω0t)^−2."""
    fig, ax = _new_axes(ax)
    tau, t, E = timeseries["tau"], timeseries["t"], timeseries["E"]
    early = tau <= haff_tau_max
    E0 = E[0]
    omega0 = theory.collision_frequency(phi, T=T0)
    g0 = theory.gamma0(alpha)
    ax.plot(t[early], E[early] / E0, "o", markersize=3, color="C0", label="simulation E/E0")
    grid = np.linspace(0, t[early].max(), 200)
    ax.plot(grid, theory.haff_energy(grid, 1.0, omega0, g0), **THEORY_STYLE,
            label=f"Haff (1 + γ0ω0t)⁻², γ0 = {g0:.4f}, ω0 = {omega0:.3f}")
    ax.set_xlabel("t (σ (m/T0)^½)")
    ax.set_ylabel("E(t)/E0")
    ax.set_title(f"homogeneous cooling, τ ≤ {haff_tau_max:g}")
    ax.legend(loc="upper right")
    return fig


def plot_shear_growth(mode_power, phi, alpha, ax=None):
    """The power of each unstable shear mode at the early dumps (1 = noise), as analysis.json
    "mode_power" holds it, with the theory's z⊥(k) drawn through it as 1 + β g(τ; z⊥) (β fitted
    per mode, z fixed: the drawing's one fit, of a parameter the analysis does not report). z⊥
    itself is fitted by the sweep to the mean over seeds. None without "mode_power" (the growth
    group was skipped: < 3 early dumps or no unstable k)."""
    if not mode_power:
        return None
    tau, k = np.asarray(mode_power["tau"], dtype=float), np.asarray(mode_power["k"], dtype=float)
    power = np.asarray(mode_power["power"], dtype=float).reshape(tau.size, k.size)
    fig, ax = _new_axes(ax)
    grid = np.linspace(0.0, tau.max(), 200)
    for j, kj in enumerate(k):
        colour = f"C{j % 10}"
        ax.semilogy(tau, power[:, j], "o", color=colour, label=f"k = {kj:.3f}/σ")
        z = float(theory.z_perp(kj, phi, alpha))
        try:
            beta = growth_fits.fit_noise_strength(tau, power[:, j], z).value
        except ValueError:
            continue
        ax.semilogy(grid, 1.0 + beta * growth_fits.growth_from_noise(grid, z), color=colour,
                    linestyle="--", linewidth=1.0)
    ax.plot([], [], color="0.3", linestyle="--",
            label="1 + β g(τ; z⊥ of the theory), noise strength β fitted")
    ax.axhline(1.0, color="0.5", linewidth=0.8)
    ax.set_xlabel("τ (collisions per particle)")
    ax.set_ylabel("shear-mode power over its noise level (1 = noise)")
    plain_log_ticks(ax.yaxis, [0.5, 1, 2, 5, 10, 20, 50, 100, 200, 500, 1000])
    ax.set_title("early growth of the shear modes (one run)")
    ax.legend(loc="upper left", fontsize=8)
    # one run is one realisation of the noise: each power scatters by about its own size
    panel_note(ax, "one run: each point scatters by about its own size;\n"
                   "z⊥ is fitted by the sweep to the seed mean (fig 6)", corner="lower right")
    return fig


def make_run_figures(run_dir, hydro=None) -> dict:
    """{name: matplotlib figure} of every per-run figure; a skipped figure maps to None.
    hydro: the scene's hydrodynamics product folder (else solved here, to the final τ)."""
    settings = reading.read_settings(run_dir)
    # the figures draw a complete run only (a header-only timeseries.csv ended in a numpy error)
    partial = reading.partial_reasons(run_dir, settings)
    if partial:
        raise reading.PartialRun(f"{run_dir} is not a complete run: {'; '.join(partial)}. The "
                                 f"figures need a complete run (python -m analysis analyse "
                                 f"--allow-partial measures what is readable)")
    timeseries = reading.read_timeseries(run_dir)
    final = reading.read_last_frame(run_dir)    # figs 3, 4, 7 draw its disks
    analysis, _ = load_or_analyse(run_dir)     # the numbers the figures draw, measured once
    N, phi, alpha = int(settings["N"]), float(settings["phi"]), float(settings["alpha"])
    hydro = hydro_histories(N, phi, alpha, round(float(final.tau), 6),   # shared by figs 4, 5, 7
                            product=hydro)
    figures = {
        "fig3_snapshot": plot_snapshot(final),
        "fig4_shear_profile": plot_shear_profile(final, N, phi, alpha, hydro=hydro),
        "fig5_energy_temperature": plot_energy_temperature(timeseries, analysis, N, phi, alpha,
                                                           hydro=hydro),
        "fig7_density_temperature": plot_density_temperature(final, phi, alpha, hydro=hydro),
        "haff": plot_haff(timeseries, phi, alpha),
        "shear_growth": plot_shear_growth(analysis.get("mode_power"), phi, alpha),
    }
    for fig in figures.values():
        if fig is not None:
            name_the_run(fig, N, int(settings["seed"]))
    if figures["shear_growth"] is None:
        why = (analysis.get("skipped") or {}).get("growth", "analysis.json has no mode_power")
        print(f"shear_growth: skipped ({why})", file=sys.stderr)
    return figures


def write_run_figures(run_dir, out_dir, hydro=None) -> list[Path]:
    """Every per-run figure of one run folder into out_dir (PNG + PDF); returns the paths."""
    written = []
    for name, fig in make_run_figures(run_dir, hydro).items():
        if fig is None:
            continue
        written.extend(save_figure(fig, Path(out_dir) / name))
        plt.close(fig)
    return written


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m analysis figures",
                                     description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run_dir", metavar="RUN",
                        help="a run folder written by python -m driver run (run.json, "
                             "timeseries.csv, dumps/)")
    parser.add_argument("--out", required=True, metavar="DIR",
                        help="folder for the PNG and PDF files (created if missing)")
    parser.add_argument("--hydro", metavar="DIR", default=None,
                        help="the scene's 1D hydrodynamics as python -m analysis.stages.hydro_product "
                             "wrote it: drawn instead of solved again")
    args = parser.parse_args(argv)
    if args.hydro is not None and missing_products([args.hydro]):
        parser.error(f"--hydro {args.hydro}: no hydro.json there (allowed: a folder written by "
                     f"python -m analysis.stages.hydro_product)")
    for path in write_run_figures(args.run_dir, args.out, args.hydro):
        print(path)


if __name__ == "__main__":
    main()
