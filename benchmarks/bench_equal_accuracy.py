"""Cost at equal accuracy: ihs/disk (calibrated dashpot, fix nve/disk, atom_style atomic) against
LAMMPS' pair_style granular (hooke + coeff_restitution, fix nve, atom_style sphere), side by side.

What "equal accuracy" means here. Both styles integrate the same linear spring-dashpot (granular
is ihs/disk without calibration: the same trajectory to round-off, tests/test_pair_gas.py), so at
the same contact fraction kappa they have the same kappa error. What differs is the time-step
error, and the observable it reaches is the cooling rate per collision, through the restitution
of the discrete collision: driver.discrete_collision.cooling_rate_error, exact for this contact
law (mean and scatter over onset phases). Each style gets the smallest steps per contact n_c
FROM WHICH ON that error stays within --tolerance: the plain dashpot's error changes sign near
n_c = 8 at alpha = 0.85, and an accidental zero is not accuracy. The collision frequency has no
resolved time-step error (convergence check: slope 0.003 +- 0.1 per 1/n_c), so it adds no
condition.

Default tolerance 0.4%: the room that kappa = 0.01 (the balanced preset) leaves in issue #6's 1%
at alpha = 0.85, where the kappa error of the cooling rate per collision is +0.56 kappa.

Cost: the rescaled gas of benchmarks/gas_timing.py (N = 400, phi = 0.4, the driver's chunks), the
two styles interleaved, median CPU time of --repeats; per particle collision from the collisions
ihs/disk counts (the same gas at the same kappa collides at the same rate in both: n_c changes
it only inside contacts; measured plain/calibrated at n_c = 5: -0.10 +- 0.21%). Each style
runs at its fastest neighbour skin of --skins (granular gains 1.2x from 0.25 to 0.1, ihs/disk
hardly depends on it).

    .venv/bin/python benchmarks/bench_equal_accuracy.py [--alphas 0.85 0.5 0.3] [--repeats 3]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from driver.discrete_collision import cooling_rate_error  # noqa: E402
from gas_timing import interleaved, time_gas  # noqa: E402

STEP_LADDER = (5, 6, 7, 8, 10, 12, 15, 20, 25, 30, 40, 50, 60, 80, 100, 150, 200, 300, 500)


def converged_steps(alpha: float, calibrate: bool, tolerance: float) -> tuple[int, float]:
    """Smallest n_c of the ladder from which on |cooling-rate error| <= tolerance, and its error."""
    errors = [cooling_rate_error(alpha, nc, calibrate) for nc in STEP_LADDER]
    if abs(errors[-1]) > tolerance:
        raise ValueError(f"no n_c up to {STEP_LADDER[-1]} meets the tolerance {tolerance} at alpha {alpha}")
    k = len(errors) - 1
    while k > 0 and abs(errors[k - 1]) <= tolerance:
        k -= 1
    return STEP_LADDER[k], errors[k]


def fastest(timings: dict, style: str):
    """The timing of `style` at its fastest skin, and that skin."""
    (_, skin), best = min(((key, t) for key, t in timings.items() if key[0] == style),
                          key=lambda kt: kt[1].cpu_seconds / kt[1].sim_time)
    return best, skin


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--alphas", type=float, nargs="+", default=[0.85, 0.5, 0.3])
    p.add_argument("--kappa", type=float, default=0.01)
    p.add_argument("--tolerance", type=float, default=0.004,
                   help="bound on the time-step error of the cooling rate per collision")
    p.add_argument("--time", type=float, default=3.0, help="simulated time per timing (T = 1 units)")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--skins", type=float, nargs="+", default=[0.1, 0.15, 0.25], help="neighbour skins (sigma)")
    args = p.parse_args()
    print(f"N = 400, phi = 0.4, kappa = {args.kappa}, velocities rescaled to T = 1 each chunk; equal "
          f"accuracy: time-step error of the cooling rate per collision <= {args.tolerance:.1%} for every "
          f"n_c from the one used on")
    print("| α | granular n_c (its error) | ihs/disk calibrated n_c (its error) | granular µs per collision "
          "| ihs/disk µs per collision | granular / ihs | per step |")
    print("|---|---|---|---|---|---|---|")
    for alpha in args.alphas:
        nc_g, err_g = converged_steps(alpha, False, args.tolerance)
        nc_i, err_i = converged_steps(alpha, True, args.tolerance)
        common = dict(alpha=alpha, kappa=args.kappa, sim_time=args.time)
        jobs = {}
        for skin in args.skins:
            jobs[("granular", skin)] = lambda skin=skin: time_gas("granular", steps_per_contact=nc_g,
                                                                  skin=skin, **common)
            jobs[("ihs", skin)] = lambda skin=skin: time_gas("ihs_disk", steps_per_contact=nc_i, skin=skin,
                                                             calibrate=True, **common)
        t = interleaved(jobs, args.repeats)
        g, skin_g = fastest(t, "granular")
        i, skin_i = fastest(t, "ihs")
        rate = i.collisions / i.sim_time                    # collisions per unit time, both gases
        us_g = g.cpu_seconds / g.sim_time / rate * 1e6
        us_i = i.cpu_seconds / i.sim_time / rate * 1e6
        print(f"| {alpha} | {nc_g} ({err_g:+.2%}) | {nc_i} ({err_i:+.2%}) | {us_g:.2f} (skin {skin_g:g}) | "
              f"{us_i:.2f} (skin {skin_i:g}) | "
              f"**{us_g / us_i:.2f}** | {g.us_per_atom_step / i.us_per_atom_step:.2f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
