"""Seconds per frame and peak memory of each per-frame analysis group against N.

    .venv/bin/python -m benchmarks.bench_analysis_scaling [--N 10000 100000 1000000]
        [--out results/large/benchmarks/analysis_scaling.json] [--crossover]

One synthetic frame per N (φ = 0.4: uniform positions, Maxwellian velocities and the box's
shear wave at 2× the thermal speed), written as a gz dump and read back through
analysis/io/trajectory.py, then each group's per-frame kernel
(analysis/measure/frame_measures.py) timed on it.
Time: CPU seconds of this process (time.process_time: on a shared machine wall time mostly
measures the other jobs), one call (best of --repeat below 10⁶ disks). Memory: the peak of the
call's Python allocations (tracemalloc; numpy's arrays included), over the frame itself.
A group whose direct Fourier sums need more than MAX_TERMS disks × modes (gigabytes of phases)
is not run and says so. --crossover: S(k) by direct sums against the counts grid at small N,
the measurement behind analysis/measure/structure.py DIRECT_SUM_MAX_TERMS.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np

from analysis.io import trajectory
from analysis.measure import coarsening, fourier, regimes, structure
from analysis.measure import frame_measures
from driver.run_files import RunFiles
from driver.settings import RunSettings
from physics.gas import box_length

SIZES = (10_000, 100_000, 1_000_000)
PHI = 0.4
ALPHA = 0.85
MAX_TERMS = 3e8            # disks × modes of a direct sum: ~5 GB of complex phases a mode block
CROSSOVER_SIZES = (50, 100, 200, 400, 1000, 2000)
DEFAULT_OUT = Path("results/large/benchmarks/analysis_scaling.json")


def synthetic_run(folder, N, seed=1, dumps=1) -> RunSettings:
    """A run folder of N disks with `dumps` dumps evenly to τ = 600 (one: at 600), each the same
    shear-wave gas, written by the driver's own RunFiles (gz)."""
    taus = tuple(float(t) for t in np.linspace(600.0 / dumps, 600.0, dumps))
    s = RunSettings(N=N, phi=PHI, alpha=ALPHA, tau_end=600.0, dump_tau=taus, dump_format="gz")
    rng = np.random.default_rng(seed)
    L = s.box_length
    x = rng.uniform(0.0, L, (N, 2))
    v = rng.normal(0.0, 1.0, (N, 2))
    v[:, 0] += 2.0 * np.cos(2.0 * np.pi * x[:, 1] / L)
    zeros = np.zeros((N, 1))
    files = RunFiles(folder, s, is_root=True)
    files.prepare(resume=False)
    files.open(truncate_to=None)
    for i, tau in enumerate(taus):
        files.write_dump(tau, 1000 * (i + 1), np.hstack([x, zeros]), np.hstack([v, zeros]),
                         {"log_lambda": 0.0, "tau": tau, "t": tau / 6.0, "lambda": 1.0,
                          "E": 1.0})
    files.close()
    return s


def growth_terms(frame) -> float:
    """Disks × modes of the growth group's direct transverse sums at this box."""
    groups, k_star = frame_measures.shear_mode_numbers(PHI, ALPHA)
    L = frame.box_length
    return frame.n_particles * sum(len(m) for n_sq, m in groups.items()
                                   if 2 * np.pi * np.sqrt(n_sq) / L < k_star)


def groups_of(frame) -> dict:
    """The per-frame work of each analysis group (analysis/stages/analyse.py) on one frame."""
    shear = frame_measures.shear_fit_of(frame)
    return {
        "shear state (final_state, temperature_decay, late_state)":
            lambda: frame_measures.shear_fit_of(frame),
        "profiles (final_state)": lambda: frame_measures.profiles_of(frame, shear),
        "regime (regime_history)": lambda: regimes.classify_frames([frame]),
        "S(k), ell (coarsening_history)":
            lambda: coarsening.density_length(frame.positions, frame.box_length),
        "xi from S_perp (coarsening_history)":
            lambda: coarsening.velocity_correlation_length(frame.positions, frame.velocities,
                                                           frame.box_length),
        "transverse modes (growth, direct sums)":
            None if growth_terms(frame) > MAX_TERMS else
            (lambda: frame_measures.transverse_mode_power(
                frame, frame_measures.unstable_shear_modes(PHI, ALPHA, frame.box_length)[1])),
    }


def measure_read(folder) -> tuple:
    """The first frame of a run folder and the read's CPU seconds. Its memory is not measured:
    tracemalloc would slow MDAnalysis' Python parser ~20x (minutes a 10⁶-disk frame), and this
    process's peak RSS is set by writing the dump before."""
    t0 = time.process_time()
    frame = next(trajectory.iter_frames(folder))
    return frame, {"seconds": time.process_time() - t0, "peak_MB": None,
                   "note": "memory not measured"}


def measure(fn, repeat) -> dict:
    """CPU seconds (best of repeat) and the peak of the allocations of one more call (MB),
    apart: tracemalloc slows Python's own allocations (MDAnalysis' parser ~20x)."""
    seconds = math.inf
    for _ in range(repeat):
        t0 = time.process_time()
        fn()
        seconds = min(seconds, time.process_time() - t0)
    tracemalloc.start()
    fn()
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return {"seconds": seconds, "peak_MB": peak / 1e6}


def scaling(sizes, repeat) -> list[dict]:
    rows = []
    for N in sizes:
        reps = repeat if N < 1_000_000 else 1
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.process_time()
            synthetic_run(tmp, N)
            write = time.process_time() - t0
            dump = next(Path(tmp, "dumps").glob("*.gz"))
            row = {"N": N, "L": float(box_length(N, PHI)), "dump_MB": dump.stat().st_size / 1e6,
                   "groups": {"write gz dump (driver)": {"seconds": write, "peak_MB": None}}}
            frame, row["groups"]["read (trajectory, gz)"] = measure_read(tmp)
            for name, fn in groups_of(frame).items():
                row["groups"][name] = measure(fn, reps) if fn else {
                    "seconds": None, "peak_MB": None,
                    "note": f"not run: {growth_terms(frame):.1e} disks x modes > {MAX_TERMS:.0e}"}
        rows.append(row)
        print_row(row)
    return rows


def print_row(row):
    print(f"\nN = {row['N']:,}  (L = {row['L']:.0f} σ, gz dump {row['dump_MB']:.1f} MB)")
    print(f"  {'group':58s} {'s/frame':>9s} {'peak MB':>9s}")
    for name, m in row["groups"].items():
        s = "—" if m["seconds"] is None else f"{m['seconds']:.3g}"
        p = "—" if m["peak_MB"] is None else f"{m['peak_MB']:.3g}"
        print(f"  {name:58s} {s:>9s} {p:>9s}  {m.get('note', '')}")


def crossover(repeat) -> list[dict]:
    """S(k) to DEFAULT_K_MAX by direct sums and by the counts grid at small N."""
    rows = []
    print(f"\nS(k) to k = {structure.DEFAULT_K_MAX} σ⁻¹: direct sums against the counts grid "
          f"(CPU s, best of {repeat})")
    print(f"  {'N':>6s} {'modes':>6s} {'terms':>9s} {'direct':>9s} {'grid':>9s}")
    rng = np.random.default_rng(2)
    for N in CROSSOVER_SIZES:
        L = float(box_length(N, PHI))
        x = rng.uniform(0.0, L, (N, 2))
        modes, _ = structure.shell_modes(L)
        times = {}
        for method in ("direct", "grid"):
            fn = lambda m=method: structure.density_modes(x, L, modes, method=m)  # noqa: E731
            fn()
            n, t0 = 0, time.process_time()
            while time.process_time() - t0 < 0.2:
                fn()
                n += 1
            times[method] = (time.process_time() - t0) / n
        rows.append({"N": N, "modes": len(modes), "terms": N * len(modes), **times})
        print(f"  {N:6d} {len(modes):6d} {N * len(modes):9d} {times['direct']:9.2e} "
              f"{times['grid']:9.2e}")
    return rows


def _warm_up() -> str:
    folder = tempfile.mkdtemp(prefix="bench_analysis_warm_")
    synthetic_run(folder, 100)
    return folder


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--N", type=int, nargs="+", default=list(SIZES))
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    parser.add_argument("--crossover", action="store_true")
    args = parser.parse_args(argv)
    if any(n < 2 for n in args.N) or args.repeat < 1:
        parser.error("--N must be >= 2 disks and --repeat >= 1")
    fourier.check_backend(None)
    next(trajectory.iter_frames(_warm_up()))   # MDAnalysis imported, its first use paid
    data = {"phi": PHI, "alpha": ALPHA, "load_average": os.getloadavg()[0],
            "scaling": scaling(args.N, args.repeat)}
    if args.crossover:
        data["crossover"] = crossover(args.repeat)
        data["direct_sum_max_terms"] = structure.DIRECT_SUM_MAX_TERMS
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(data, indent=1) + "\n")
    print(f"\nwrote {args.out}")


if __name__ == "__main__":
    main()
