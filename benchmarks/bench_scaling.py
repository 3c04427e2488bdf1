"""Cost of the production scene and of the per-frame analysis against N (and MPI ranks).

1. Simulation: driver/scene.py's CoolingGasScene (lammps_inputs/in.cooling_gas: pair ihs/disk,
   fix nve/disk, neighbour skin; φ = 0.4, α = 0.85 at the 1 % target's setting, SCENE), from
   the driver's initial state, without fix ihs/rescale (it ends a run at its stops: the timed
   runs would stop early). Microseconds per atom-step after a warm-up, the fastest of
   3 timings, for every N on 1 and 2 ranks, all in one invocation, the rank counts interleaved
   per N (these shared machines vary ±25% and more between runs: compare the ratios).
2. Analysis: what one dump costs in analysis/ on a synthetic frame of N disks (uniform
   positions, Maxwellian velocities plus a k0 shear): reading the dump (analysis/io/reading.py),
   CoarseGrainedFields, the gridded FFT modes (analysis/measure/fourier.py, pyfftw), the exact particle
   modes of the 24 smallest k, and fit_shear_state (analysis/fitting/shear_fits.py). Median of repeats.

    .venv/bin/python benchmarks/bench_scaling.py [--sizes 400 1600 6400 25600 100000]
        [--ranks 1 2] [--atom-steps 3e7] [--skip-sim] [--skip-analysis]

The 1e5 initial state (random sequential addition) takes ~20 s on rank 0 before its timing.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

SIZES = (400, 1600, 6400, 25600, 100_000)
RANKS = (1, 2)
ATOM_STEPS = 3e7           # per timing: ~1–2 s at 0.05 µs per atom-step
WARMUP_FRACTION = 0.2      # neighbour lists and caches settle first (not timed)
MIN_STEPS = 100
# the setting the 1 % accuracy target picks at alpha 0.85, phi 0.4 (driver/trade_table.json)
SCENE_TARGET = 0.01
REPEATS = 3                # timings per (N, ranks); the fastest is reported
ANALYSIS_REPEATS = 5


# ------------------------------------------------------------------------------ simulation
def scene_settings(N):
    from driver.settings import RunSettings, accuracy_setting
    chosen, _ = accuracy_setting(SCENE_TARGET, RunSettings.alpha, RunSettings.phi)
    return RunSettings(N=N, **chosen)


def simulation_worker(sizes, atom_steps) -> None:
    """On every rank of COMM_WORLD: time the production scene for each N; rank 0 prints JSON.

    Each N is timed REPEATS times (steps / REPEATS each) and the fastest is kept: on a shared
    machine the minimum is the cost of the code, the rest is other processes' load."""
    from mpi4py import MPI
    from driver.scene import CoolingGasScene
    comm = MPI.COMM_WORLD
    results = {}
    with tempfile.TemporaryDirectory(prefix="bench_scaling_") as tmp:
        tmp = comm.bcast(tmp, root=0)
        for N in sizes:
            settings = scene_settings(N)
            scene = CoolingGasScene(settings, Path(tmp) / f"log_{N}_{comm.Get_rank()}.lammps",
                                    comm, rescale=False)
            steps = max(MIN_STEPS, int(atom_steps / N / REPEATS))
            scene.setup()
            scene.run(max(1, int(WARMUP_FRACTION * steps * REPEATS)))
            timings = []
            for _ in range(REPEATS):
                comm.Barrier()
                start = time.perf_counter()
                scene.run(steps)
                comm.Barrier()
                timings.append(comm.bcast(time.perf_counter() - start, root=0))
            scene.close()
            results[N] = {"us_per_atom_step": min(timings) / (steps * N) * 1e6,
                          "spread": max(timings) / min(timings), "steps": steps}
    if comm.Get_rank() == 0:
        print(json.dumps(results))


def cpu_ticks() -> tuple[int, int]:
    """(steal, total) CPU ticks of the machine so far (/proc/stat; zeros where there is none).
    On a virtual machine the host may take CPU time away ("steal"); a 2-rank run, whose ranks
    wait for each other every step, is hit by it on either core."""
    try:
        fields = [int(x) for x in Path("/proc/stat").read_text().split("\n")[0].split()[1:9]]
    except (OSError, ValueError):
        return 0, 0
    return fields[7], sum(fields)


def _measure(N, P, atom_steps) -> dict:
    mpiexec = Path(sys.executable).parent / "mpiexec"
    cmd = [str(mpiexec), "-n", str(P), sys.executable, __file__, "--worker", "--sizes", str(N),
           "--atom-steps", str(atom_steps)]
    steal0, total0 = cpu_ticks()
    out = subprocess.run(cmd, check=True, capture_output=True, text=True, cwd=ROOT).stdout
    steal1, total1 = cpu_ticks()
    result = json.loads(out.strip().splitlines()[-1])[str(N)]
    result["steal"] = (steal1 - steal0) / (total1 - total0) if total1 > total0 else float("nan")
    return result


def simulation_table(sizes, ranks, atom_steps) -> str:
    # rank counts interleaved per N, so that each ratio compares runs minutes apart at most
    measured = {P: {} for P in ranks}
    for N in sizes:
        for P in ranks:
            measured[P][N] = _measure(N, P, atom_steps)
        print(f"[simulation] N = {N} done", file=sys.stderr, flush=True)
    base = measured[ranks[0]][sizes[0]]["us_per_atom_step"]
    plural = {P: f"{P} rank{'s' if P > 1 else ''}" for P in ranks}
    head = "| N | " + " | ".join(f"µs/atom-step, {plural[P]}" for P in ranks)
    head += " | " + " | ".join(f"{plural[P]} ÷ (N={sizes[0]}, {plural[ranks[0]]})" for P in ranks)
    if len(ranks) > 1:
        head += f" | speed-up {ranks[-1]} vs {ranks[0]} ranks"
    head += " | max/min of the 3 timings | CPU stolen by the host | steps per timing |"
    lines = [head, "|" + " --- |" * (head.count("|") - 1)]
    for N in sizes:
        cost = [measured[P][N]["us_per_atom_step"] for P in ranks]
        cells = [f"{c:.4f}" for c in cost] + [f"{c / base:.2f}" for c in cost]
        if len(ranks) > 1:
            cells.append(f"{cost[0] / cost[-1]:.2f}")
        cells.append(" / ".join(f"{measured[P][N]['spread']:.2f}" for P in ranks))
        cells.append(" / ".join(f"{measured[P][N]['steal']:.0%}" for P in ranks))
        cells.append(str(measured[ranks[0]][N]["steps"]))
        lines.append(f"| {N} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


# -------------------------------------------------------------------------------- analysis
def synthetic_frame(N, phi=0.4, seed=3, scaled_amplitude=2.0):
    """Uniform positions and Maxwellian velocities (T = 1) plus a k0 shear u_x = A cos(k0 y)."""
    from analysis.models.theory import box_length, thermal_speed
    rng = np.random.default_rng(seed)
    L = float(box_length(N, phi))
    positions = rng.uniform(0.0, L, size=(N, 2))
    velocities = rng.normal(0.0, 1.0, size=(N, 2))
    velocities[:, 0] += scaled_amplitude * thermal_speed(1.0) * np.cos(2 * np.pi * positions[:, 1] / L)
    velocities -= velocities.mean(axis=0)
    return positions, velocities, L


def write_dump(path: Path, positions, velocities, L) -> Path:
    """The driver's dump layout (ARCHITECTURE.md): id type x y z vx vy vz, %.17g."""
    N = len(positions)
    with open(path, "w") as f:
        f.write(f"ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n{N}\nITEM: BOX BOUNDS pp pp pp\n"
                f"0 {L:.17g}\n0 {L:.17g}\n-0.5 0.5\nITEM: ATOMS id type x y z vx vy vz\n")
        data = np.column_stack([np.arange(1, N + 1), np.ones(N), positions, np.zeros(N),
                                velocities, np.zeros(N)])
        np.savetxt(f, data, fmt=["%d", "%d"] + ["%.17g"] * 6)
    return path


def _median_seconds(function, repeats=ANALYSIS_REPEATS) -> float:
    function()                        # first call: imports, FFT plans, caches
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def analysis_costs(N, workdir: Path) -> dict:
    from analysis.measure import fourier
    from analysis.measure.fields import CoarseGrainedFields
    from analysis.fitting.shear_fits import fit_shear_state
    from analysis.io.reading import read_frame

    positions, velocities, L = synthetic_frame(N)
    dump = write_dump(workdir / f"frame_{N}.dump", positions, velocities, L)
    fields = CoarseGrainedFields().compute(positions, velocities, L)
    # the 24 smallest k (|n| <= 3), fewer on a grid too small to hold them without aliasing
    modes = fourier.mode_numbers(max(1, min(3, (fields.cells_per_side - 1) // 2)))
    return {
        "read_frame": _median_seconds(lambda: read_frame(dump), repeats=3),
        "fields": _median_seconds(lambda: CoarseGrainedFields().compute(positions, velocities, L)),
        "grid_fft_modes": _median_seconds(lambda: fourier.gridded_flow_modes(fields, modes)),
        "particle_modes": _median_seconds(
            lambda: fourier.particle_modes(positions, velocities, L, modes)),
        "fit_shear_state": _median_seconds(lambda: fit_shear_state(positions, velocities, L)),
        "cells": fields.cells_per_side,
        "n_modes": len(modes),
    }


ANALYSIS_COLUMNS = (("read_frame", "read dump (MDAnalysis)"), ("fields", "CoarseGrainedFields"),
                    ("grid_fft_modes", "gridded FFT modes"),
                    ("particle_modes", "particle modes (24 k)"),
                    ("fit_shear_state", "fit_shear_state"))


def analysis_table(sizes) -> str:
    with tempfile.TemporaryDirectory(prefix="bench_analysis_") as tmp:
        costs = {}
        for N in sizes:
            costs[N] = analysis_costs(N, Path(tmp))
            print(f"[analysis] N = {N} done", file=sys.stderr, flush=True)
    head = ("| N | cells | " + " | ".join(f"{label} (ms)" for _, label in ANALYSIS_COLUMNS)
            + " | total (ms) | total µs per particle |")
    lines = [head, "|" + " --- |" * (head.count("|") - 1)]
    for N in sizes:
        c = costs[N]
        total = sum(c[key] for key, _ in ANALYSIS_COLUMNS)
        cells = [f"{c[key] * 1e3:.3g}" for key, _ in ANALYSIS_COLUMNS]
        lines.append(f"| {N} | {c['cells']}² | " + " | ".join(cells)
                     + f" | {total * 1e3:.3g} | {total / N * 1e6:.3g} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sizes", type=int, nargs="+", default=list(SIZES))
    parser.add_argument("--ranks", type=int, nargs="+", default=list(RANKS))
    parser.add_argument("--atom-steps", type=float, default=ATOM_STEPS,
                        help="atom-steps per timing (steps = this / N, at least 100)")
    parser.add_argument("--skip-sim", action="store_true")
    parser.add_argument("--skip-analysis", action="store_true")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    for N in args.sizes:
        if N < 2:
            raise ValueError(f"--sizes must be >= 2 disks, got {N}")
    if not (args.atom_steps > 0 and math.isfinite(args.atom_steps)):
        raise ValueError(f"--atom-steps must be > 0, got {args.atom_steps}")
    if args.worker:
        simulation_worker(args.sizes, args.atom_steps)
        return 0
    start = time.perf_counter()
    print(f"(load average at start: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores)\n")
    if not args.skip_sim:
        s = scene_settings(400)
        print(f"### Simulation: production scene (ihs/disk + nve/disk), φ = {s.phi}, "
              f"α = {s.alpha}, κ = {s.kappa}, n_c = {s.steps_per_contact}, no fix ihs/rescale\n")
        print(simulation_table(args.sizes, args.ranks, args.atom_steps) + "\n")
    if not args.skip_analysis:
        print("### Analysis per frame (synthetic frame, φ = 0.4, cell side 2σ)\n")
        print(analysis_table(args.sizes) + "\n")
    print(f"(total wall {time.perf_counter() - start:.0f} s; load average at end: "
          f"{os.getloadavg()[0]:.1f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
