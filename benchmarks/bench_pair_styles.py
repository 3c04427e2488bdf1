"""Cost of pair_style ihs/disk against LAMMPS' granular and gran/hooke on the same 2D gas.

phi = 0.4, T = 1, contact time 1/100 of the Enskog mean free time, dt = t_c/50, fix nve, same
lattice start and warm-up for every style. Prints microseconds per atom-step and the ratio to
ihs/disk measured in the same run (these machines vary +-25% between runs: compare ratios).

    .venv/bin/python benchmarks/bench_pair_styles.py [--steps 10000] [--sizes 20 64]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
# (label, pair style, atom style): ihs/disk runs with the lean atomic style its scenes use, and
# with sphere like the granular styles need, to separate the pair cost from the atom-style cost
STYLES = [("ihs_disk", "ihs", "atomic", "nve/disk"), ("ihs", "ihs", "atomic", "nve"),
          ("ihs_sphere", "ihs", "sphere", "nve"), ("granular", "granular", "sphere", "nve"),
          ("granhooke", "granhooke", "sphere", "nve")]


def measure(style: str, atomstyle: str, integrator: str, cells: int, steps: int, warmup: int, comm=None) -> float:
    """Wall microseconds per atom-step of `run steps` after a warm-up, on the given communicator."""
    from mpi4py import MPI
    from analysis.theory import collision_frequency
    from driver.lammps_instance import new_lammps

    lmp = new_lammps(comm=comm, plugin=style == "ihs")
    tc = 0.01 / collision_frequency(0.4, 1.0)
    for name, value in dict(pairstyle=style, n=cells, phi=0.4, seed=7, alpha=0.85, tc=tc, nc=50,
                            newton="on", skin=0.3, atomstyle=atomstyle, integrator=integrator).items():
        lmp.command(f"variable {name} index {value}")
    lmp.file(str(ROOT / "lammps_inputs" / "in.pair_comparison"))
    lmp.command(f"thermo {steps}")
    lmp.command(f"run {warmup}")
    (comm or MPI.COMM_WORLD).Barrier()
    start = time.perf_counter()
    lmp.command(f"run {steps}")
    (comm or MPI.COMM_WORLD).Barrier()
    elapsed = time.perf_counter() - start
    natoms = lmp.get_natoms()
    lmp.close()
    return elapsed / (steps * natoms) * 1e6


def worker(args) -> None:
    from mpi4py import MPI
    comm = MPI.COMM_WORLD
    result = {label: measure(style, atomstyle, integrator, args.cells, args.steps, args.warmup, comm)
              for label, style, atomstyle, integrator in STYLES}
    if comm.rank == 0:
        print(json.dumps(result))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=10000)
    parser.add_argument("--warmup", type=int, default=5000)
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
                   "--steps", str(args.steps), "--warmup", str(args.warmup)]
            out = subprocess.run(cmd, check=True, capture_output=True, text=True, cwd=ROOT).stdout
            result = json.loads(out.strip().splitlines()[-1])
            rows.append((cells * cells, ranks, result))
            print(f"  measured N={cells * cells} ranks={ranks}", file=sys.stderr)

    print("µs per atom-step (dt = t_c/50, kappa = 0.01); ratios are to ihs/disk + atomic + fix nve/disk")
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
