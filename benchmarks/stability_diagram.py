"""A small measured stability diagram: for each α at one φ, the auto-N sizes (analysis/measure/regimes.py)
run with the fast preset, each classified (means over its last two dumps, τ_end·0.75 and τ_end)
beside the theory's regime.

    .venv/bin/python benchmarks/stability_diagram.py --out /tmp/stability_diagram

Prints one table row per run as it finishes (φ, α, N, k0, k*⊥, k*_H, regime theory, regime
measured, the measured A/v̄0 and cluster fraction with their thresholds, CPU s) and writes
OUT/scenes.json with the same rows. Runs go to OUT/a<α>_N<N>; an existing complete run is
reused (the driver resumes a folder). tau_end = TAU_SCALE/γ0 per α (600 at α = 0.85, where the
shear state is reached by τ ~ 300; the same number of e-folds of γ0 elsewhere).
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from analysis.measure import regimes, structure  # noqa: E402
from analysis.models import theory
from analysis.io.reading import read_frames  # noqa: E402

FAST_PRESET = {"kappa": 0.02, "steps_per_contact": 5, "calibrate": "yes"}
TAU_SCALE = 41.6          # tau_end·γ0: 600 at α = 0.85
DUMP_FRACTIONS = (0.25, 0.5, 0.75, 1.0)
LATE_FROM = 0.6           # classify from the means over the last two dumps (0.75, 1 τ_end)


def run_one(out, N, phi, alpha, seed, tau_end):
    """The driver as a child process; returns its CPU seconds (user + sys of children)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    dumps = [f"{f * tau_end:.6g}" for f in DUMP_FRACTIONS]
    command = [sys.executable, "-m", "driver", "run", "--out", str(out), "--N", str(N),
               "--phi", str(phi), "--alpha", str(alpha), "--seed", str(seed),
               "--kappa", str(FAST_PRESET["kappa"]),
               "--steps-per-contact", str(FAST_PRESET["steps_per_contact"]),
               "--calibrate", FAST_PRESET["calibrate"], "--tau-end", f"{tau_end:.6g}",
               "--dump-tau", *dumps, "--progress-seconds", "60"]
    subprocess.run(command, cwd=ROOT, check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def measure(run_dir, N, phi, alpha):
    result = regimes.classify_run(run_dir, late_from=LATE_FROM)
    last = read_frames(run_dir)[-1]
    sk = structure.structure_factor(last.positions, last.box_length)
    try:
        ell = structure.coarsening_length(sk)
    except ValueError:      # k0 above k_cut: the box is smaller than the lengths it measures
        ell = float("nan")
    return result, ell, float(last.tau)


GROWTH_TAU_MIN = 20.0      # the initial state's S(k) (lattice-like, S ≪ 1) relaxes by then


def growth_table(out, N, phi, alpha, seeds, tau_end, n_shells=4, dump_every=5.0):
    """Density-mode growth, runs with dumps every dump_every τ: S(k, τ) averaged over seeds
    (sem: their scatter), z per shell from structure.density_growth_rates over τ ≥
    GROWTH_TAU_MIN while the mean δñ ≤ 0.2, beside Re z_H(k); and the log-linear rate ½ d ln S/dτ
    over the same frames."""
    import numpy as np

    from analysis.fitting import fits

    dumps = np.arange(0.0, tau_end + 1e-9, dump_every)
    histories, cpu = [], 0.0
    for seed in seeds:
        run_dir = out / f"growth_a{alpha:g}_N{N}_seed{seed}"
        command = [sys.executable, "-m", "driver", "run", "--out", str(run_dir), "--N", str(N),
                   "--phi", str(phi), "--alpha", str(alpha), "--seed", str(seed),
                   "--kappa", str(FAST_PRESET["kappa"]),
                   "--steps-per-contact", str(FAST_PRESET["steps_per_contact"]),
                   "--calibrate", FAST_PRESET["calibrate"], "--tau-end", f"{tau_end:.6g}",
                   "--dump-tau", *[f"{t:.6g}" for t in dumps], "--progress-seconds", "60"]
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        subprocess.run(command, cwd=ROOT, check=True, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu += (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        tau, k, S, _ = structure.density_mode_history(read_frames(run_dir), n_shells)
        histories.append(S)
    S = np.mean(histories, axis=0)
    S_sem = np.std(histories, axis=0, ddof=1) / np.sqrt(len(seeds)) if len(seeds) > 1 else None
    rates = structure.density_growth_rates(tau, S, S_sem, N=N, tau_min=GROWTH_TAU_MIN)
    z_H = theory.dispersion_relations(k, phi, alpha).z_H.real
    print(f"# density-mode growth, N = {N}, alpha = {alpha}, {len(seeds)} seeds, dumps every "
          f"{dump_every:g} to tau {tau[-1]:.0f}; CPU {cpu:.1f} s")
    print(f"{'k':>6} {'Re z_H':>7} {'z (1+bg)':>9} {'sem':>6} {'z loglin':>9} {'sem':>6} "
          f"{'tau window':>11}")
    for j in range(k.size):
        use = tau >= GROWTH_TAU_MIN
        over = np.flatnonzero(use & (2 * np.sqrt(S[:, j] / N) > structure.LINEAR_DELTA_N))
        if over.size:
            use[over[0]:] = False
        window = f"{tau[use][0]:.0f}-{tau[use][-1]:.0f}" if use.sum() else "-"
        if use.sum() >= 3:
            loglin = fits.fit_exponential_decay(tau[use], S[use, j], n_blocks=int(use.sum()))
            z_lin, z_lin_sem = -0.5 * loglin.rate.value, 0.5 * loglin.rate.sem
        else:
            z_lin = z_lin_sem = float("nan")
        print(f"{k[j]:6.3f} {z_H[j]:7.4f} {rates[j].value:9.4f} {rates[j].sem:6.4f} "
              f"{z_lin:9.4f} {z_lin_sem:6.4f} {window:>11}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True, help="folder for the runs")
    parser.add_argument("--phi", type=float, default=0.4)
    parser.add_argument("--alphas", type=float, nargs="+", default=[0.5, 0.85])
    parser.add_argument("--n-inside", type=int, default=1)
    parser.add_argument("--n-above", type=int, default=2)
    parser.add_argument("--n-below", type=int, default=2)
    parser.add_argument("--N-max", type=int, default=2500)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--seeds", type=int, nargs="+", default=None,
                        help="with --growth: average S(k, τ) over these seeds")
    parser.add_argument("--growth", nargs=3, metavar=("N", "ALPHA", "TAU_END"), default=None,
                        help="instead of the diagram: one run with dumps every 5 τ and its "
                             "density-mode growth rates beside z_H(k)")
    args = parser.parse_args(argv)
    if args.growth:
        N, alpha, tau_end = int(args.growth[0]), float(args.growth[1]), float(args.growth[2])
        growth_table(args.out, N, args.phi, alpha, args.seeds or [args.seed], tau_end)
        return 0

    header = (f"{'phi':>4} {'alpha':>5} {'N':>5} {'k0':>6} {'k*perp':>6} {'k*H':>6} "
              f"{'theory':>11} {'measured':>11} {'A/v0':>6} {'>A_thr':>6} {'f_cl':>6} "
              f"{'>f_thr':>6} {'ell':>5} {'tau':>5} {'CPU s':>6}")
    print(header, flush=True)
    rows, total_cpu, start = [], 0.0, time.time()
    for alpha in args.alphas:
        choice = regimes.auto_sizes(args.phi, alpha, n_inside=args.n_inside,
                                    n_above=args.n_above, n_below=args.n_below,
                                    N_max=args.N_max)
        for note in choice.notes:
            print(f"# alpha {alpha}: {note}", flush=True)
        tau_end = TAU_SCALE / float(theory.gamma0(alpha))
        for N in choice.sizes:
            run_dir = args.out / f"a{alpha:g}_N{N}"
            cpu = run_one(run_dir, N, args.phi, alpha, args.seed, tau_end)
            total_cpu += cpu
            result, ell, tau = measure(run_dir, N, args.phi, alpha)
            row = {"phi": args.phi, "alpha": alpha, "N": N,
                   "k0": float(theory.k0(N, args.phi)),
                   "kstar_perp": float(theory.k_perp_star(args.phi, alpha)),
                   "kstar_H": float(theory.k_heat_star(args.phi, alpha)),
                   "regime_theory": regimes.theory_regime(N, args.phi, alpha),
                   "regime_measured": result.regime, "tau": tau, "cpu_s": cpu,
                   "coarsening_length": ell, **result.as_dict()}
            rows.append(row)
            print(f"{args.phi:4.2f} {alpha:5.2f} {N:5d} {row['k0']:6.3f} "
                  f"{row['kstar_perp']:6.3f} {row['kstar_H']:6.3f} {row['regime_theory']:>11} "
                  f"{result.regime:>11} {result.shear_amplitude_over_v0:6.3f} "
                  f"{result.shear_threshold:6.3f} {result.cluster_fraction:6.3f} "
                  f"{result.cluster_threshold:6.3f} {ell:5.1f} {tau:5.0f} {cpu:6.1f}",
                  flush=True)
    agree = sum(r["regime_theory"] == r["regime_measured"] for r in rows)
    print(f"# agreement {agree}/{len(rows)}; CPU {total_cpu:.0f} s (children), wall "
          f"{time.time() - start:.0f} s", flush=True)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "scenes.json").write_text(json.dumps(
        {"scenes": rows, "regime_agreement": {"agree": agree, "total": len(rows)},
         "preset": FAST_PRESET, "tau_scale": TAU_SCALE}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
