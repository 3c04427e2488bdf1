"""Speed against accuracy on the reference scene (N = 400, phi = 0.4, alpha = 0.85 or --alpha).

For each setting (contact fraction kappa, steps per contact n_c, calibrated dashpot or not) it
measures, in one run on one machine:
- cost: wall seconds of the runs and microseconds per particle-collision;
- error against the kappa -> 0, n_c -> inf limit (analysis.convergence: X0 + a kappa + b/n_c fitted on
  the uncalibrated grid) of the restitution, the collision rate and the cooling rate per
  collision (short runs to tau_short, several seeds);
- for the settings in --long, the late-time E/T̄ and A/v̄0 at tau_long (analysis.analyse) over
  seeds, against the stiffest long setting.
Prints a Markdown table, writes trade.json and the plot error-vs-cost with its Pareto front.

    .venv/bin/python benchmarks/bench_trade.py --out results/trade            (~15 min on 2 cores)
    .venv/bin/python benchmarks/bench_trade.py --out /tmp/t --quick           (a minute: plumbing)
    .venv/bin/python benchmarks/bench_trade.py --alpha 0.5 --out results/trade_a0.5 ...
                                                (another restitution: the presets per alpha)
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from analysis.convergence import OBSERVABLES, ConvergenceCheck  # noqa: E402
from driver.settings import RunSettings  # noqa: E402


def short_grid(base, kappas, steps, seeds, calibrate, out, window):
    check = ConvergenceCheck(replace(base, calibrate=calibrate), kappas, steps, seeds, window,
                             out=out / ("calibrated" if calibrate else "plain"))
    return check.compute(progress=sys.stderr)


def long_runs(base, settings, seeds, tau_long, out):
    """E/T̄ and A/v̄0 at tau_long per (kappa, n_c, calibrate), mean and sem over seeds."""
    from analysis.analyse import analyse_run
    from driver.run import CoolingRun
    rows = []
    for kappa, nc, calibrate in settings:
        values = {"E_over_T": [], "shear_amplitude_over_v0": []}
        wall, steps = 0.0, 0
        for seed in seeds:
            s = replace(base, kappa=kappa, steps_per_contact=nc, calibrate=calibrate, seed=seed,
                        tau_end=tau_long, dump_tau=(tau_long,))
            folder = out / f"long_kappa{kappa:g}_nc{nc}_cal{int(calibrate)}_seed{seed}"
            # a benchmark measures this build: runs left by another are redone
            CoolingRun(s, folder, progress_seconds=1e9, plugin_changed="restart").compute()
            info = json.loads((folder / "run.json").read_text())
            wall += info["wall_seconds_last_session"]       # the session that completed it
            steps += info["steps"]
            result = analyse_run(folder)
            for name in values:
                values[name].append(result[name]["value"])
        row = dict(kappa=kappa, steps_per_contact=nc, calibrate=calibrate, wall_seconds=wall,
                   seconds_per_run=wall / len(seeds), seconds_per_step=wall / steps)
        for name, v in values.items():
            v = np.asarray(v, dtype=float)
            row[name] = float(v.mean())
            row[name + "_sem"] = float(v.std(ddof=1) / math.sqrt(len(v))) if len(v) > 1 else float("nan")
        rows.append(row)
        print(f"[trade] long kappa={kappa:g} n_c={nc} cal={calibrate}: E/T={row['E_over_T']:.3f}"
              f"±{row['E_over_T_sem']:.3f} A/v0={row['shear_amplitude_over_v0']:.3f} "
              f"({row['seconds_per_run']:.1f} s/run)", file=sys.stderr, flush=True)
    return rows


def pareto_front(points):
    """Indices of points not dominated in (cost, error): lower is better in both."""
    order = sorted(range(len(points)), key=lambda i: (points[i][0], points[i][1]))
    front, best = [], math.inf
    for i in order:
        if points[i][1] < best:
            front.append(i)
            best = points[i][1]
    return front


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", default="results/trade")
    p.add_argument("--N", type=int, default=400)
    p.add_argument("--alpha", type=float, default=0.85, help="restitution of the scene")
    p.add_argument("--kappas", type=float, nargs="+", default=[0.04, 0.02, 0.01, 0.005])
    p.add_argument("--steps-per-contact", type=int, nargs="+", default=[10, 20, 50])
    p.add_argument("--calibrated-steps", type=int, nargs="+", default=[5, 10])
    p.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5, 6])
    p.add_argument("--tau-short", type=float, default=6.0)
    p.add_argument("--tau-long", type=float, default=600.0)
    p.add_argument("--long", type=str, nargs="*", default=["0.02:10:1", "0.01:10:1", "0.005:20:0"],
                   help="kappa:n_c:calibrate settings run to tau_long for E/T and A/v0")
    p.add_argument("--long-seeds", type=int, nargs="+", default=[1, 2, 3])
    p.add_argument("--quick", action="store_true", help="tiny grid for checking the plumbing")
    args = p.parse_args()
    if args.quick:
        args.N, args.kappas, args.steps_per_contact, args.calibrated_steps = 100, [0.04, 0.02], [10, 20], [5]
        args.seeds, args.tau_short, args.tau_long, args.long, args.long_seeds = [1, 2], 5.0, 30.0, ["0.04:10:1"], [1, 2]
    out = Path(args.out)
    base = RunSettings(N=args.N, phi=0.4, alpha=args.alpha, tau_end=args.tau_short, dump_tau=())
    window = (1.0, args.tau_short)
    started = time.perf_counter()
    plain = short_grid(base, tuple(args.kappas), tuple(args.steps_per_contact), tuple(args.seeds), False, out, window)
    calibrated = short_grid(base, tuple(args.kappas), tuple(args.calibrated_steps), tuple(args.seeds), True, out, window)
    limits = plain.limits
    long_settings = [(float(k), int(n), bool(int(c))) for k, n, c in (s.split(":") for s in args.long)]
    long_rows = long_runs(replace(base, dump_tau=()), long_settings, tuple(args.long_seeds), args.tau_long, out)
    # Cost: the short runs are dominated by start-up, so a setting's cost is its exact step count
    # per collision times the wall seconds per step measured on the long runs (same scene, same
    # machine, same session); the spread of that per-step cost over the long settings is printed.
    per_step = np.array([r["seconds_per_step"] for r in long_rows])
    seconds_per_step = float(per_step.mean())
    rows = []
    for calibrate, check in ((False, plain), (True, calibrated)):
        for r in check.table:
            row = dict(r, calibrate=calibrate)
            steps_per_tau = []
            for seed in args.seeds:
                info = json.loads((check.run_folder(r["kappa"], r["steps_per_contact"], seed) / "run.json").read_text())
                steps_per_tau.append(info["steps"] / info["tau_reached"])
            row["steps_per_tau"] = float(np.mean(steps_per_tau))
            row["us_per_particle_collision"] = row["steps_per_tau"] * seconds_per_step / (args.N / 2) * 1e6
            row["seconds_to_tau_long"] = row["steps_per_tau"] * seconds_per_step * args.tau_long
            for name in OBSERVABLES:
                lim = check.limits[name]["value"]
                row[name + "_error"] = r[name + "_distance"] / lim
                row[name + "_error_sem"] = r[name + "_distance_sem"] / abs(lim)
            rows.append(row)
    total = time.perf_counter() - started

    # error measure of the front: the worst of the two gas observables (what the 1% goal is on)
    points = [(row["us_per_particle_collision"], max(abs(row["collision_rate_error"]), abs(row["cooling_rate_error"])))
              for row in rows]
    front = pareto_front(points)
    for i, row in enumerate(rows):
        row["pareto"] = i in front
    out.mkdir(parents=True, exist_ok=True)
    print(f"seconds per step at N = {args.N}: {seconds_per_step:.3e} (long runs: "
          + ", ".join(f"{x:.3e}" for x in per_step) + ")")
    (out / "trade.json").write_text(json.dumps(dict(limits=limits, rows=rows, long=long_rows,
                                                    seconds_per_step=seconds_per_step,
                                                    total_seconds=total, N=args.N, alpha=args.alpha, seeds=args.seeds,
                                                    tau_short=args.tau_short, tau_long=args.tau_long), indent=2))
    print_table(rows, limits, long_rows)
    plot(rows, out / "trade")
    print(f"\ntotal wall time {total:.0f} s", file=sys.stderr)
    return 0


def print_table(rows, limits, long_rows):
    print("| κ | n_c | calibrated | steps per τ | µs per collision | s to τ = 600 | restitution err | collision rate err | cooling rate err | Pareto |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in sorted(rows, key=lambda r: r["us_per_particle_collision"]):
        print(f"| {r['kappa']:g} | {r['steps_per_contact']} | {'yes' if r['calibrate'] else 'no'} | "
              f"{r['steps_per_tau']:.0f} | {r['us_per_particle_collision']:.1f} | {r['seconds_to_tau_long']:.1f} | "
              f"{r['restitution_error']:+.4f} | "
              f"{r['collision_rate_error']:+.4f} ± {r['collision_rate_error_sem']:.4f} | "
              f"{r['cooling_rate_error']:+.4f} ± {r['cooling_rate_error_sem']:.4f} | {'★' if r['pareto'] else ''} |")
    print("errors: the fitted correction a κ + b/n_c of each grid (analysis.convergence) relative to its limit, ± 1 s.e.")
    print("\nlimits (κ → 0, n_c → ∞), plain grid: " + ", ".join(f"{n} = {limits[n]['value']:.4f} ± {limits[n]['sem']:.4f}" for n in OBSERVABLES))
    if long_rows:
        print("\n| κ | n_c | calibrated | s per run to τ_long | E/T̄ | A/v̄0 |")
        print("|---|---|---|---|---|---|")
        for r in long_rows:
            print(f"| {r['kappa']:g} | {r['steps_per_contact']} | {'yes' if r['calibrate'] else 'no'} | "
                  f"{r['seconds_per_run']:.1f} | {r['E_over_T']:.3f} ± {r['E_over_T_sem']:.3f} | "
                  f"{r['shear_amplitude_over_v0']:.3f} ± {r['shear_amplitude_over_v0_sem']:.3f} |")


def plot(rows, stem):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from analysis.figures.style import save_figure
    fig, ax = plt.subplots(figsize=(6, 4.2))
    for calibrate, marker in ((False, "o"), (True, "s")):
        sel = [r for r in rows if r["calibrate"] == calibrate]
        cost = [r["us_per_particle_collision"] for r in sel]
        err = [max(abs(r["collision_rate_error"]), abs(r["cooling_rate_error"])) for r in sel]
        ax.scatter(cost, err, marker=marker, label="calibrated dashpot" if calibrate else "plain dashpot")
        for r, c, e in zip(sel, cost, err):
            ax.annotate(f"κ={r['kappa']:g}, n={r['steps_per_contact']}", (c, e), fontsize=6)
    front = sorted((r for r in rows if r["pareto"]), key=lambda r: r["us_per_particle_collision"])
    ax.plot([r["us_per_particle_collision"] for r in front],
            [max(abs(r["collision_rate_error"]), abs(r["cooling_rate_error"])) for r in front], "k--", label="Pareto front")
    ax.axhline(0.01, color="0.6", lw=0.8, label="1% goal")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("cost: wall µs per collision (steps × measured s/step, N = 400, 1 core)")
    ax.set_ylabel("max relative error: collision rate, cooling rate")
    ax.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, str(stem))
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
