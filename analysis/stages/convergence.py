"""Stiffness-convergence check: how far a soft-disk setting is from inelastic hard disks.

Runs the freely cooling scene on a grid of contact fractions kappa and steps per contact n_c
(several seeds each), measures the observables that carry the physics, fits each one as
    X(kappa, n_c) = X0 + a * kappa + b / n_c        (both leading corrections are first order)
and reports every setting's distance from the limit X0 with its error, flagging those further
than a tolerance the user sets.

    python -m analysis convergence --out results/convergence --N 400 --phi 0.4 --alpha 0.85 \\
        --kappas 0.04 0.02 0.01 --steps-per-contact 10 20 50 --seeds 1 2 3 4 5 6 7 8 --tau-end 6

Observables (all dimensionless, all -> a known value for IHS where theory has one):
- restitution: mean restitution of the discrete binary collision over onset phases, as the
  pair style reports it at start-up (exact for the setting; IHS: alpha);
- collision_rate: Δτ / (ω_E ∫ sqrt(E) dt) over the window, the collision frequency in units of
  the Enskog value at the current temperature (E = T in the homogeneous state; theory: 1);
- cooling_rate: −d ln E / dτ over the window over (1 − α²)/2 (Haff; theory: 1).
A setting's distance from the limit is the fitted correction a κ + b/n_c (error from the fit
covariance); the limit itself carries the statistical error of the fit.

The two gas observables are analysis.stages.analyse.collision_rate_ratio / cooling_rate_ratio on the run's
timeseries.csv as analysis.io.reading reads it: one implementation, the one analysis.json carries.
The check runs its grid through the driver (driver.run.CoolingRun, imported where it runs); the
driver imports nothing from analysis. For every number the sweep reports, at the
sweep's own settings, use the pipeline's stiff-limit stage (config stiff_limit, on by default;
docs/stiff-limit.md); this command stays as the benchmarks' early-rate κ × n_c grid.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from analysis.io.reading import read_timeseries
from analysis.fitting.least_squares import weighted_least_squares
from analysis.measure.windows import EARLY_RATES_WINDOW
from analysis.stages import stiff_limit
from analysis.stages.analyse import collision_rate_ratio, cooling_rate_ratio
from physics.contracts import write_json_atomic


OBSERVABLES = ("restitution", "collision_rate", "cooling_rate")
# The discrete collision converges to the nominal restitution by construction (the damping is
# inverted from alpha), so its limit is known exactly and is not extrapolated; it is also
# deterministic (no seed scatter) and jumps with n_c, which no smooth fit would describe.
KNOWN_LIMITS = {"restitution": 1.0}
# τ window of the gas observables: after the first collision (the random start has a low contact
# value) and before the shear mode has grown (E includes the flow: at N = 400 the flow energy is
# visible in the cooling rate by τ ~ 10)
DEFAULT_WINDOW = EARLY_RATES_WINDOW


# --- measurements on one run folder ---------------------------------------------------------

def discrete_restitution_of_run(folder: Path) -> float:
    """The mean restitution of the run's discrete collision, as its pair style published it
    (run.json "discrete_restitution", written by driver.run from Pair::extract). A run.json of
    an older driver lacks it: then the same collision at t_c = 1 (K dt² and C dt, all the
    discrete collision depends on, are the same at any t_c), from the plugin."""
    info = json.loads((Path(folder) / "run.json").read_text())
    if "discrete_restitution" in info:
        return float(info["discrete_restitution"])
    from driver.discrete_collision import discrete_restitution
    return discrete_restitution(info["alpha"], info["steps_per_contact"], info["calibrate"])[0]


# --- the grid -------------------------------------------------------------------------------

@dataclass
class ConvergenceCheck:
    """Parameters of the check; compute() runs it; results are in .table and .limits."""

    base: object                               # driver.settings.RunSettings of the scene
    kappas: tuple = (0.04, 0.02, 0.01)
    steps_per_contact: tuple = (10, 20, 50)
    seeds: tuple = (1, 2, 3)
    window: tuple = DEFAULT_WINDOW
    tolerance: float = 0.01                    # relative distance from the limit that is flagged
    out: Path = Path("results/convergence")
    table: list = field(default_factory=list, init=False)
    limits: dict = field(default_factory=dict, init=False)

    def __post_init__(self):
        if len(set(self.kappas)) < 2:
            raise ValueError(f"kappas needs at least two different values to extrapolate, got {self.kappas}")
        if not self.tolerance > 0:
            raise ValueError(f"tolerance must be > 0 (relative), got {self.tolerance}")
        if not self.seeds:
            raise ValueError("seeds must not be empty")
        for k in self.kappas:
            replace(self.base, kappa=k)            # validates each setting before any compute
        for n in self.steps_per_contact:
            replace(self.base, steps_per_contact=n)
        self._check_window()
        self.out = Path(self.out)

    def _check_window(self) -> None:
        """The window must hold >= 3 of the records the runs will write (the early rates' need),
        known from the record spacing before any run. A record is written within half a
        spacing of its planned τ, either side, and close early ones can share a chunk: only
        planned records half a chunk inside the window are counted."""
        lo, hi = self.window
        end = self.base.tau_end
        if not (0.0 <= lo < hi and (end is None or hi <= end)):
            raise ValueError(f"window must be (tau_min, tau_max) with 0 <= tau_min < tau_max "
                             f"<= tau_end = {end}, got {tuple(self.window)}")
        margin = 0.5 * self.base.chunk_tau
        records, index = 0, 1
        while (tau := self.base.record_tau(index)) <= hi - margin:
            records += tau >= lo + margin
            index += 1
        if records < 3:
            raise ValueError(f"window {tuple(self.window)} holds {records} records of the runs "
                             f"(need >= 3; records are {self.base.chunk_tau} apart late): "
                             f"widen it")

    def run_folder(self, kappa, nc, seed) -> Path:
        return self.out / f"kappa{kappa:g}_nc{nc}_seed{seed}"

    def compute(self, comm=None, progress=sys.stderr) -> "ConvergenceCheck":
        from driver.run import CoolingRun
        if comm is None:
            from mpi4py import MPI
            comm = MPI.COMM_WORLD
        rows = []
        settings_list = [(k, n) for k in self.kappas for n in self.steps_per_contact]
        for i, (kappa, nc) in enumerate(settings_list):
            values = {name: [] for name in OBSERVABLES}
            wall = 0.0
            for seed in self.seeds:
                settings = replace(self.base, kappa=kappa, steps_per_contact=nc, seed=seed, dump_tau=())
                folder = self.run_folder(kappa, nc, seed)
                start = time.perf_counter()
                # the check is of this build of the plugin: runs made by another are redone
                run = CoolingRun(settings, folder, comm, progress_seconds=1e9,
                                 plugin_changed="restart").compute()
                if run.status == "already complete":     # a rerun of the check reuses the runs
                    wall += json.loads((folder / "run.json").read_text()).get("wall_seconds_last_session", 0.0)
                else:
                    wall += time.perf_counter() - start
                ts = read_timeseries(folder)
                values["restitution"].append(discrete_restitution_of_run(folder)
                                             / self.base.alpha)
                values["collision_rate"].append(collision_rate_ratio(ts, self.base.phi, self.window))
                values["cooling_rate"].append(cooling_rate_ratio(ts, self.base.alpha, self.window))
            row = dict(kappa=kappa, steps_per_contact=nc, seeds=len(self.seeds), wall_seconds=wall)
            for name, v in values.items():
                v = np.asarray(v)
                row[name] = float(v.mean())
                row[name + "_sem"] = float(v.std(ddof=1) / math.sqrt(len(v))) if len(v) > 1 else float("nan")
            row["restitution_sem"] = 0.0      # the same discrete collision for every seed
            rows.append(row)
            if comm.Get_rank() == 0 and progress is not None:
                print(f"[convergence] {i + 1}/{len(settings_list)} kappa={kappa:g} n_c={nc}: "
                      + ", ".join(f"{n}={row[n]:.4f}" for n in OBSERVABLES)
                      + f" ({wall:.1f} s)", file=progress, flush=True)
        self.table = rows
        self.limits = {name: (dict(value=KNOWN_LIMITS[name], sem=0.0, known=True)
                              if name in KNOWN_LIMITS else extrapolate(rows, name))
                       for name in OBSERVABLES}
        for row in rows:
            for name in OBSERVABLES:
                lim = self.limits[name]
                if lim.get("known"):
                    # exact per setting: the discrete collision is deterministic
                    d, err = row[name] - lim["value"], 0.0
                else:
                    # the fitted correction a*kappa + b/n_c: it uses every setting, so it is far
                    # better determined than one setting's mean minus the limit
                    d, err = model_distance(lim, row["kappa"], row["steps_per_contact"])
                row[name + "_distance"] = d
                row[name + "_distance_sem"] = err
                row[name + "_flag"] = classify(d, err, self.tolerance * abs(lim["value"]))
        return self

    # --- output -----------------------------------------------------------------------------
    def write(self) -> None:
        self.out.mkdir(parents=True, exist_ok=True)
        summary = dict(tolerance=self.tolerance, window=list(self.window), limits=self.limits,
                       table=self.table, settings=_settings_dict(self.base),
                       model="X = X0 + a*kappa + b/steps_per_contact (weighted least squares)")
        write_json_atomic(self.out / "convergence.json", summary, indent=2)   # NaN as null
        (self.out / "convergence.md").write_text(self.format_table())

    def format_table(self) -> str:
        head = ("| kappa | n_c | " + " | ".join(f"{n}: value, distance from limit (rel.)" for n in OBSERVABLES)
                + " | wall s |")
        lines = [head, "|" + "---|" * (3 + len(OBSERVABLES))]
        for row in self.table:
            cells = []
            for name in OBSERVABLES:
                lim = self.limits[name]["value"]
                flag = {"within": "", "beyond": " ⚠", "unresolved": " ?"}[row[name + "_flag"]]
                cells.append(f"{row[name]:.4f}: {row[name + '_distance'] / lim:+.4f} ± "
                             f"{row[name + '_distance_sem'] / abs(lim):.4f}{flag}")
            lines.append(f"| {row['kappa']:g} | {row['steps_per_contact']} | " + " | ".join(cells)
                         + f" | {row['wall_seconds']:.1f} |")
        lines.append("")
        lines.append("limits (kappa -> 0, n_c -> inf): " + ", ".join(
            f"{n} = {self.limits[n]['value']:.4f} ± {self.limits[n]['sem']:.4f}" for n in OBSERVABLES))
        lines.append(f"⚠: further from the limit than the tolerance {self.tolerance:g} (relative) by more "
                     f"than 2 standard errors; ?: unresolved (the 2-sigma band straddles the tolerance)")
        return "\n".join(lines) + "\n"


def model_distance(limit: dict, kappa: float, steps: int) -> tuple[float, float]:
    """a*kappa (+ b/n_c) of a fitted limit, with its standard error from the fit covariance."""
    g = np.array([0.0, kappa] + ([1.0 / steps] if "slope_inv_steps" in limit else []))
    coef = np.array([limit["value"], limit["slope_kappa"]]
                    + ([limit["slope_inv_steps"]] if "slope_inv_steps" in limit else []))
    cov = np.asarray(limit["cov"])
    return float(g @ coef), float(math.sqrt(max(g @ cov @ g, 0.0)))


def classify(distance: float, error: float, tolerance: float) -> str:
    """'within' when the 2-sigma band lies inside the tolerance, 'beyond' when it lies outside,
    'unresolved' when the statistics cannot tell (add seeds or a longer window)."""
    if abs(distance) + 2.0 * error <= tolerance:
        return "within"
    if abs(distance) - 2.0 * error > tolerance:
        return "beyond"
    return "unresolved"


def _settings_dict(settings) -> dict:
    return settings.to_dict() if hasattr(settings, "to_dict") else dict(vars(settings))


def extrapolate(rows: list, name: str) -> dict:
    """Weighted least squares of X = X0 + a kappa + b / n_c; X0 with its standard error.

    With one n_c only the b term is dropped. Weights are 1/sem² where the seeds give one,
    otherwise equal; the error is scaled by the reduced chi² when that exceeds one."""
    points = [stiff_limit.Point(r["kappa"], r["steps_per_contact"]) for r in rows]
    y = np.array([r[name] for r in rows])
    sem = np.array([r[name + "_sem"] for r in rows])
    A = stiff_limit.design(points, with_nc=len({p.steps_per_contact for p in points}) > 1)
    weighted = bool(np.all(np.isfinite(sem)) and np.all(sem > 0))
    fit = weighted_least_squares(A, y, 1.0 / sem**2 if weighted else np.ones_like(y))
    coef = fit.coefficients
    # Birge's rule with the seeds' errors; the scatter alone without them
    cov = fit.covariance(floor=1.0 if weighted else None) if fit.dof > 0 \
        else fit.unscaled_covariance
    out = dict(value=float(coef[0]), sem=float(math.sqrt(max(cov[0, 0], 0.0))),
               slope_kappa=float(coef[1]), cov=cov.tolist())
    if A.shape[1] == 3:
        out["slope_inv_steps"] = float(coef[2])
    return out


# --- command line ---------------------------------------------------------------------------

def main(argv=None) -> int:
    from driver.settings import RunSettings
    defaults = RunSettings()
    p = argparse.ArgumentParser(prog="python -m analysis convergence", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", default="results/convergence", metavar="DIR",
                   help="folder for the grid's runs and convergence.{json,md}; its figure: "
                        "python -m analysis.present.figures.convergence_figures "
                        "(default: %(default)s)")
    p.add_argument("--N", type=int, default=defaults.N,
                   help="number of disks of every run (default: %(default)s)")
    p.add_argument("--phi", type=float, default=defaults.phi,
                   help="area (packing) fraction (default: %(default)s)")
    p.add_argument("--alpha", type=float, default=defaults.alpha,
                   help="coefficient of normal restitution (default: %(default)s)")
    p.add_argument("--kappas", type=float, nargs="+", default=[0.04, 0.02, 0.01],
                   metavar="KAPPA", help="contact fractions t_c*omega of the grid "
                                         "(default: %(default)s)")
    p.add_argument("--steps-per-contact", type=int, nargs="+", default=[10, 20, 50],
                   metavar="NC", help="steps per contact n_c of the grid (default: %(default)s)")
    p.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5, 6, 7, 8],
                   metavar="SEED", help="initial states run at every setting; errors are over "
                                        "seeds (default: %(default)s)")
    p.add_argument("--tau-end", type=float, default=DEFAULT_WINDOW[1],
                   help="collisions per particle of every run (default: %(default)s)")
    p.add_argument("--window", type=float, nargs=2, default=None, metavar=("TAU_MIN", "TAU_MAX"),
                   help=f"τ window of the gas observables (default {DEFAULT_WINDOW[0]} to tau_end)")
    p.add_argument("--tolerance", type=float, default=0.01,
                   help="relative distance from the kappa -> 0, n_c -> infinity limit above "
                        "which a setting is flagged (default: %(default)s, i.e. 1%%)")
    p.add_argument("--calibrate", choices=("yes", "no"), default="no",
                   help="pair_style ihs/disk calibrate: dashpot tuned to the time step "
                        "(default: %(default)s)")
    args = p.parse_args(argv)
    try:
        base = replace(defaults, N=args.N, phi=args.phi, alpha=args.alpha, tau_end=args.tau_end,
                       dump_tau=(), calibrate=args.calibrate == "yes")
        window = tuple(args.window) if args.window else (DEFAULT_WINDOW[0], args.tau_end)
        check = ConvergenceCheck(base, tuple(args.kappas), tuple(args.steps_per_contact),
                                 tuple(args.seeds), window, args.tolerance, Path(args.out))
    except ValueError as error:
        print(f"python -m analysis convergence: {error}", file=sys.stderr)
        return 2
    from mpi4py import MPI
    check.compute(MPI.COMM_WORLD)
    if MPI.COMM_WORLD.Get_rank() == 0:
        check.write()
        print(check.format_table())
    return 0


if __name__ == "__main__":
    sys.exit(main())
