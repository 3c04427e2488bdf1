"""Speed against accuracy on the reference scene (N = 400, phi = 0.4, alpha = 0.85 or --alpha).

For each setting (contact fraction kappa, steps per contact n_c, calibrated dashpot or not) it
measures, in one run on one machine:
- cost: wall seconds of the runs and microseconds per particle-collision;
- error against the kappa -> 0, n_c -> inf limit of the collision rate and the cooling rate per
  collision (short runs to tau_short, several seeds; the restitution's error is exact), from one
  fit over both grids (joint_fit below): X = X0 + a kappa + b D, D the discrete collision's
  known cooling-rate error at (alpha, n_c, calibrate), fitted seed by seed;
- for the settings in --long, the late-time E/T̄ and A/v̄0 at tau_long (analysis.stages.analyse) over
  seeds, against the stiffest long setting.
Prints a Markdown table, writes trade.json and the plot error-vs-cost with its Pareto front.

    .venv/bin/python benchmarks/bench_trade.py --out results/trade            (~15 min on 2 cores)
    .venv/bin/python benchmarks/bench_trade.py --out /tmp/t --quick           (a minute: plumbing)
    .venv/bin/python benchmarks/bench_trade.py --alpha 0.5 --out results/trade_a0.5 \
        --steps-per-contact 60 100 200 ...      (another restitution: the presets per alpha,
                                                 docs/performance.md §3b; at 0.5 the plain
                                                 dashpot needs n_c >= 59, the pair style's guard)
    .venv/bin/python benchmarks/bench_trade.py ... --write-table     (also into the trade table
                                                 driver/trade_table.json the accuracy key reads)
    .venv/bin/python benchmarks/bench_trade.py --write-table --from-trade results/trade*/trade.json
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

from analysis.stages.analyse import collision_rate_ratio, cooling_rate_ratio  # noqa: E402
from analysis.stages.convergence import OBSERVABLES, ConvergenceCheck  # noqa: E402
from analysis.io.reading import read_timeseries  # noqa: E402
from driver.settings import RunSettings  # noqa: E402

GAS_OBSERVABLES = ("collision_rate", "cooling_rate")
PHI = 0.4                     # the scene's area fraction (trade.json files before "phi" had it)
TABLE_KEYS = ("kappa", "steps_per_contact", "calibrate", "steps_per_tau", "us_per_particle_collision",
              *(f"{n}_error{e}" for n in GAS_OBSERVABLES for e in ("", "_sem")))


def table_scene(trade: dict, source: str) -> dict:
    """One scene of driver/trade_table.json from a trade.json: every setting's cost and errors."""
    return dict(alpha=trade["alpha"], phi=trade.get("phi", PHI), N=trade["N"], source=source,
                settings=[{k: row[k] for k in TABLE_KEYS} for row in trade["rows"]])


def write_table(trade_files, table_path) -> None:
    """Each trade.json's scene into the trade table (replacing the one of its alpha and phi)."""
    from driver import trade_table
    path = Path(table_path)
    table = trade_table.load(path) if path.is_file() else {"scenes": []}
    table = dict(table, rule=trade_table.RULE)
    for name in trade_files:
        trade = json.loads(Path(name).read_text())
        stamp = time.strftime("%d %b %Y", time.gmtime(Path(name).stat().st_mtime))
        table = trade_table.merge_scene(table, table_scene(trade, f"bench_trade.py {Path(name).parent.name}/trade.json, {stamp}"))
    print(trade_table.write(table, path))


def short_grid(base, kappas, steps, seeds, calibrate, out, window):
    check = ConvergenceCheck(replace(base, calibrate=calibrate), kappas, steps, seeds, window,
                             out=out / ("calibrated" if calibrate else "plain"))
    return check.compute(progress=sys.stderr)


def seed_values(check, calibrate, seeds, phi, alpha, window):
    """{(kappa, n_c, calibrate): {observable: per-seed values}} read back from a grid's runs (the
    check keeps only seed means; the joint fit needs the seeds, which both grids share)."""
    out = {}
    for kappa in check.kappas:
        for nc in check.steps_per_contact:
            series = [read_timeseries(check.run_folder(kappa, nc, seed)) for seed in seeds]
            out[(kappa, nc, calibrate)] = {
                "collision_rate": np.array([collision_rate_ratio(ts, phi, window) for ts in series]),
                "cooling_rate": np.array([cooling_rate_ratio(ts, alpha, window) for ts in series])}
    return out


def joint_fit(values, alpha):
    """The kappa -> 0, n_c -> inf limit of each gas observable from both grids at once, and each
    setting's distance from it.

    Model: X = X0 + a kappa + b D, D = driver.discrete_collision.cooling_rate_error(alpha, n_c,
    calibrate), the relative cooling-rate error of the discrete collision (its mean restitution
    and its scatter over onset phases), known exactly per setting. Why not a b/n_c term per grid
    (analysis.stages.convergence): the calibrated dashpot's error goes as 1/n_c^2 (exact mean, phase
    scatter^2; -0.87/-0.18/-0.04 % at n_c 5/10/20, alpha 0.5), so b/n_c fitted on its n_c = 5, 10
    moves its limit by ~+0.5 %; the plain one's is not 1/n_c below n_c ~ 50 at alpha <= 0.7. D has
    the right shape for both, and the limit and the kappa slope are the same physics for both.
    Fitted seed by seed (every setting runs the same initial states, whose values are 0.5-0.9
    correlated across settings): means and standard errors over seeds, so the correlation is in
    the errors. chi2 of the seed-mean residuals checks the model; above 1 it widens the errors of
    the distances and slopes by sqrt(chi2/dof)."""
    from driver.discrete_collision import cooling_rate_error
    settings = list(values)
    D = np.array([cooling_rate_error(alpha, nc, cal) for _, nc, cal in settings])
    A = np.stack([np.ones(len(settings)), np.array([k for k, _, _ in settings]), D], axis=1)
    fits, distances = {}, {}
    for name in GAS_OBSERVABLES:
        Y = np.stack([values[s][name] for s in settings])          # settings x seeds
        n_seeds = Y.shape[1]
        coef, *_ = np.linalg.lstsq(A, Y, rcond=None)                # 3 x seeds
        dist = A[:, 1:] @ coef[1:]                                  # settings x seeds
        resid = Y - A @ coef
        sem = lambda x: x.std(axis=-1, ddof=1) / math.sqrt(n_seeds)  # noqa: E731
        x0 = float(coef[0].mean())
        r_mean, r_sem = resid.mean(axis=1), sem(resid)
        chi2 = float(np.sum((r_mean / r_sem) ** 2) / (len(settings) - 3))
        # a model that misses the data by more than the seed scatter widens its errors (as
        # analysis.stages.convergence.extrapolate does)
        widen = math.sqrt(max(chi2, 1.0))
        fits[name] = dict(value=x0, sem=float(sem(coef[0])), slope_kappa=float(coef[1].mean()),
                          slope_kappa_sem=float(sem(coef[1]) * widen), slope_D=float(coef[2].mean()),
                          slope_D_sem=float(sem(coef[2]) * widen), chi2_per_dof=chi2)
        for i, s in enumerate(settings):
            raw = Y[i] - coef[0]                                    # the setting's own value - X0
            distances[(s, name)] = dict(error=float(dist[i].mean() / x0),
                                        error_sem=float(sem(dist[i]) * widen / abs(x0)),
                                        raw_error=float(raw.mean() / x0),
                                        raw_error_sem=float(sem(raw) / abs(x0)), D=float(D[i]))
    return fits, distances


def long_runs(base, settings, seeds, tau_long, out):
    """E/T̄ and A/v̄0 at tau_long per (kappa, n_c, calibrate), mean and sem over seeds."""
    from analysis.stages.analyse import analyse_run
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
    p.add_argument("--write-table", metavar="TABLE", nargs="?", const="driver/trade_table.json",
                   help="also write this run's scene into the trade table the accuracy key "
                        "reads (default path: driver/trade_table.json)")
    p.add_argument("--from-trade", metavar="TRADE_JSON", nargs="+",
                   help="with --write-table: run nothing, write these trade.json files' scenes")
    args = p.parse_args()
    if args.from_trade:
        write_table(args.from_trade, args.write_table or "driver/trade_table.json")
        return 0
    if args.quick:
        args.N, args.kappas, args.steps_per_contact, args.calibrated_steps = 100, [0.04, 0.02], [10, 20], [5]
        args.seeds, args.tau_short, args.tau_long, args.long, args.long_seeds = [1, 2], 5.0, 30.0, ["0.04:10:1"], [1, 2]
    out = Path(args.out)
    base = RunSettings(N=args.N, phi=PHI, alpha=args.alpha, tau_end=args.tau_short, dump_tau=())
    window = (1.0, args.tau_short)
    started = time.perf_counter()
    plain = short_grid(base, tuple(args.kappas), tuple(args.steps_per_contact), tuple(args.seeds), False, out, window)
    calibrated = short_grid(base, tuple(args.kappas), tuple(args.calibrated_steps), tuple(args.seeds), True, out, window)
    values = seed_values(plain, False, args.seeds, base.phi, args.alpha, window)
    values.update(seed_values(calibrated, True, args.seeds, base.phi, args.alpha, window))
    joint, distances = joint_fit(values, args.alpha)
    limits = dict(joint, restitution=plain.limits["restitution"])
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
            row["restitution_error"] = r["restitution_distance"]     # exact: the discrete collision
            row["restitution_error_sem"] = 0.0
            for name in GAS_OBSERVABLES:
                d = distances[((r["kappa"], r["steps_per_contact"], calibrate), name)]
                row[name + "_error"], row[name + "_error_sem"] = d["error"], d["error_sem"]
                row[name + "_raw_error"], row[name + "_raw_error_sem"] = d["raw_error"], d["raw_error_sem"]
                row["discrete_cooling_error"] = d["D"]
                # the per-grid b/n_c fit of analysis.stages.convergence, kept for comparison
                lim = check.limits[name]["value"]
                row[name + "_grid_fit_error"] = r[name + "_distance"] / lim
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
    grid_limits = dict(plain=plain.limits, calibrated=calibrated.limits)
    (out / "trade.json").write_text(json.dumps(dict(limits=limits, grid_limits=grid_limits,
                                                    window=list(window), rows=rows, long=long_rows,
                                                    seconds_per_step=seconds_per_step,
                                                    total_seconds=total, N=args.N, alpha=args.alpha, phi=PHI, seeds=args.seeds,
                                                    tau_short=args.tau_short, tau_long=args.tau_long), indent=2))
    print_table(rows, limits, long_rows, grid_limits, args.tau_long)
    plot(rows, out / "trade")
    if args.write_table:
        write_table([out / "trade.json"], args.write_table)
    print(f"\ntotal wall time {total:.0f} s", file=sys.stderr)
    return 0


def print_table(rows, limits, long_rows, grid_limits, tau_long):
    print(f"| κ | n_c | calibrated | steps per τ | µs per collision | s to τ = {tau_long:g} | restitution err "
          "| D (discrete collision) | collision rate err | cooling rate err | Pareto |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in sorted(rows, key=lambda r: r["us_per_particle_collision"]):
        print(f"| {r['kappa']:g} | {r['steps_per_contact']} | {'yes' if r['calibrate'] else 'no'} | "
              f"{r['steps_per_tau']:.0f} | {r['us_per_particle_collision']:.1f} | {r['seconds_to_tau_long']:.1f} | "
              f"{r['restitution_error']:+.4f} | {r['discrete_cooling_error']:+.4f} | "
              f"{r['collision_rate_error']:+.4f} ± {r['collision_rate_error_sem']:.4f} | "
              f"{r['cooling_rate_error']:+.4f} ± {r['cooling_rate_error_sem']:.4f} | {'★' if r['pareto'] else ''} |")
    print("errors: the fitted correction a κ + b D of the joint fit (both grids, seed by seed) relative to its limit, ± 1 s.e. over seeds")
    print("\nlimits (κ → 0, n_c → ∞), joint fit: " + ", ".join(
        f"{n} = {limits[n]['value']:.4f} ± {limits[n]['sem']:.4f} (a = {limits[n]['slope_kappa']:+.3f} ± "
        f"{limits[n]['slope_kappa_sem']:.3f}, b = {limits[n]['slope_D']:+.3f} ± {limits[n]['slope_D_sem']:.3f}, "
        f"chi2/dof = {limits[n]['chi2_per_dof']:.2f})" for n in GAS_OBSERVABLES))
    for grid, lims in grid_limits.items():
        print(f"for comparison, {grid} grid alone (X0 + a κ + b/n_c): " + ", ".join(
            f"{n} = {lims[n]['value']:.4f} ± {lims[n]['sem']:.4f}" for n in GAS_OBSERVABLES))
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
    from analysis.present.figures.style import save_figure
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
