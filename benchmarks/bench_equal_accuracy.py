"""Cost at equal accuracy: ihs/disk (calibrated dashpot, fix nve/disk, atom_style atomic) against
LAMMPS' pair_style granular (hooke + coeff_restitution, fix nve, atom_style sphere), side by side.

Equal accuracy here means the same contact fraction kappa and a mean restitution error of the
discrete collision at most `--tolerance` (default 0.5%). granular integrates exactly the discrete
collision of ihs/disk without calibration (same trajectory to round-off, tests/test_pair_gas.py),
so its error at n_c steps per contact is what pair ihs/disk reports for `calibrate no`; the
smallest n_c meeting the tolerance is found that way. ihs/disk runs calibrated at --ihs-steps
(or granular's n_c if that is fewer; the per-collision scatter of the restitution is printed).
Both integrate the same 400-disk gas for the same simulated time; the table gives wall seconds
per unit time and their ratio.

    .venv/bin/python benchmarks/bench_equal_accuracy.py [--alphas 0.85 0.5] [--time 0.3]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from analysis.theory import collision_frequency  # noqa: E402
from driver.discrete_collision import discrete_restitution  # noqa: E402
from driver.lammps_instance import new_lammps  # noqa: E402

STEP_LADDER = (5, 6, 8, 10, 12, 15, 20, 25, 30, 40, 50, 60, 80, 100, 150, 200, 300, 500, 1000)


def smallest_steps(alpha: float, tolerance: float) -> int:
    for nc in STEP_LADDER:
        mean, _ = discrete_restitution(alpha, nc, calibrate=False)
        if abs(mean - alpha) / alpha <= tolerance:
            return nc
    raise ValueError(f"no n_c up to {STEP_LADDER[-1]} meets the tolerance {tolerance} at alpha {alpha}")


def seconds_per_time(style: str, alpha: float, nc: int, kappa: float, sim_time: float) -> float:
    tc = float(kappa / collision_frequency(0.4, 1.0))
    ihs = style == "ihs"
    lmp = new_lammps(plugin=True)
    settings = dict(pairstyle=style, n=20, phi=0.4, seed=7, alpha=alpha, tc=tc, nc=nc, newton="on",
                    skin=0.3, atomstyle="atomic" if ihs else "sphere",
                    integrator="nve/disk" if ihs else "nve")
    for name, value in settings.items():
        lmp.command(f"variable {name} index {value}")
    lmp.file(str(ROOT / "lammps_inputs" / "in.pair_comparison"))
    if ihs:
        lmp.command("pair_style ihs/disk calibrate yes")
        lmp.command(f"pair_coeff * * restitution {alpha} contact_time {tc!r} diameter 1.0")
    lmp.command("thermo 0")
    steps = int(round(sim_time / (tc / nc)))
    lmp.command(f"run {steps // 5}")                    # warm-up (the lattice start melts)
    start = time.perf_counter()
    lmp.command(f"run {steps}")
    elapsed = time.perf_counter() - start
    lmp.close()
    return elapsed / sim_time


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--alphas", type=float, nargs="+", default=[0.85, 0.5])
    p.add_argument("--kappa", type=float, default=0.01)
    p.add_argument("--ihs-steps", type=int, default=10, help="steps per contact of calibrated ihs/disk")
    p.add_argument("--tolerance", type=float, default=0.005)
    p.add_argument("--time", type=float, default=3.0, help="simulated time per timing (T0 = 1 units)")
    args = p.parse_args()
    print(f"N = 400, phi = 0.4, kappa = {args.kappa}; equal accuracy: mean restitution error <= {args.tolerance:.1%}")
    print("| α | granular n_c (its error) | ihs/disk n_c calibrated (error, scatter) | granular s per unit time | ihs/disk s per unit time | granular / ihs |")
    print("|---|---|---|---|---|---|")
    for alpha in args.alphas:
        nc_g = smallest_steps(alpha, args.tolerance)
        err_g = discrete_restitution(alpha, nc_g, False)[0] / alpha - 1
        # never more steps than granular needs: at the same n_c the calibrated error is zero
        nc_i = min(nc_g, args.ihs_steps)
        mean_i, sd_i = discrete_restitution(alpha, nc_i, True)
        g = seconds_per_time("granular", alpha, nc_g, args.kappa, args.time)
        i = seconds_per_time("ihs", alpha, nc_i, args.kappa, args.time)
        print(f"| {alpha} | {nc_g} ({err_g:+.2%}) | {nc_i} ({mean_i / alpha - 1:+.1e}, {sd_i / alpha:.1%}) | "
              f"{g:.3f} | {i:.3f} | {g / i:.2f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
