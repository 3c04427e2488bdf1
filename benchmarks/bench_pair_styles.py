"""Cost of pair_style ihs/disk against LAMMPS' granular and gran/hooke on the same 2D gas.

phi = 0.4, kappa = 0.01, dt = t_c/10, velocities rescaled to T = 1 after every chunk as the driver
does (benchmarks/gas_timing.py: same lattice start, warm-up and chunks for every style; styles
interleaved, median CPU time of --repeats). Prints microseconds per atom-step and the ratio to
ihs/disk measured in the same run (these machines vary +-25% between runs: compare ratios).

    .venv/bin/python benchmarks/bench_pair_styles.py [--time 3] [--sizes 20 64] [--ranks 1 2]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))

from gas_timing import STYLES, interleaved, time_gas  # noqa: E402


def worker(args) -> None:
    from mpi4py import MPI
    comm = MPI.COMM_WORLD
    jobs = {label: (lambda label=label: time_gas(label, alpha=0.85, kappa=0.01, steps_per_contact=10,
                                                 cells=args.cells, sim_time=args.time, comm=comm))
            for label in STYLES}
    result = {label: t.us_per_atom_step for label, t in interleaved(jobs, args.repeats).items()}
    if comm.rank == 0:
        print(json.dumps(result))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--time", type=float, default=3.0, help="simulated time per timing (T = 1 units)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--sizes", type=int, nargs="+", default=[20, 64], help="lattice cells per side (N = n^2)")
    parser.add_argument("--ranks", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--cells", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        return worker(args)

    mpiexec = Path(sys.executable).parent / "mpiexec"
    rows = []
    for cells in args.sizes:
        for ranks in args.ranks:
            cmd = [str(mpiexec), "-n", str(ranks), sys.executable, __file__, "--worker", "--cells", str(cells),
                   "--time", str(args.time), "--repeats", str(args.repeats)]
            out = subprocess.run(cmd, check=True, capture_output=True, text=True, cwd=ROOT).stdout
            result = json.loads(out.strip().splitlines()[-1])
            rows.append((cells * cells, ranks, result))
            print(f"  measured N={cells * cells} ranks={ranks}", file=sys.stderr)

    print("CPU µs per atom-step (dt = t_c/10, kappa = 0.01, rescaled to T = 1); ratios are to ihs/disk + atomic + fix nve/disk")
    print("| N | ranks | ihs/disk + nve/disk | ihs/disk + nve | ihs/disk sphere + nve | granular + nve "
          "| gran/hooke + nve | granular / ihs | gran/hooke / ihs | nve / nve/disk |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for n, ranks, r in rows:
        base = r["ihs_disk"]
        print(f"| {n} | {ranks} | {base:.4f} | {r['ihs']:.4f} | {r['ihs_sphere']:.4f} | {r['granular']:.4f} | "
              f"{r['granhooke']:.4f} | {r['granular'] / base:.2f} | {r['granhooke'] / base:.2f} | "
              f"{r['ihs'] / base:.2f} |")


if __name__ == "__main__":
    main()
