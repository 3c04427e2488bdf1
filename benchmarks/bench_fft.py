"""Time per 2D transform, planned pyfftw vs numpy.fft, and the end-to-end cost of one frame.

    .venv/bin/python -m benchmarks.bench_fft [--repeat 5]      # from the project root

The S(k) part times structure.structure_factor (counts on a GRID_CELL_SIDE grid, one transform)
with either backend against the exact particle sums of the same modes (fourier.particle_modes,
N × modes complex exponentials; left out above DIRECT_SUM_MAX_N, where they need gigabytes),
and the CPU time of the grid's first FFTW_MEASURE plan ("plan"; "frames to repay" = plan over
the per-frame saving, "never" where pyfftw saves nothing).
Both backends are timed through GridFFT.compute (fill + transform + copy of a (n, n, 2) real
field), in the same run so the ratios are meaningful. Times are CPU time of this process
(time.process_time, best of --repeat): on a shared machine wall-clock times mostly measure the
other jobs. The frame part writes one synthetic 400-disk dump (%.17g) and times each analysis stage.
"""

from __future__ import annotations

import argparse
import tempfile
import time
import timeit
from pathlib import Path

import numpy as np

from analysis.measure.fields import CoarseGrainedFields
from analysis.measure.fourier import (GridFFT, grid_fft, gridded_flow_modes,
                                      longitudinal_transverse, mode_numbers, particle_modes)
from analysis.measure import structure
from analysis.io.reading import read_frame
from physics.gas import box_length

GRIDS = (14, 16, 32, 64, 128, 256)   # 14²: the default grid at N = 400
SK_SIZES = (400, 4000, 40000)
DIRECT_SUM_MAX_N = 4000


def best_time(fn, repeat, min_total=0.05):
    """Best-of-repeat seconds per call, each repeat looping long enough to be timed."""
    timer = timeit.Timer(fn, timer=time.process_time)
    number, _ = timer.autorange()
    number = max(1, int(number * min_total / 0.2))
    return min(timer.repeat(repeat=repeat, number=number)) / number


def fft_table(repeat):
    print("grid    numpy.fft [µs]   pyfftw planned [µs]   numpy/pyfftw")
    rng = np.random.default_rng(0)
    for n in GRIDS:
        grid = rng.normal(size=(n, n, 2))
        ffts = {b: GridFFT(n, backend=b) for b in ("numpy", "pyfftw")}
        times = {b: best_time(lambda f=f: f.compute(grid), repeat) for b, f in ffts.items()}
        print(f"{n:3d}²   {times['numpy'] * 1e6:12.1f}   {times['pyfftw'] * 1e6:18.1f}"
              f"   {times['numpy'] / times['pyfftw']:10.2f}")


def structure_factor_table(repeat):
    print(f"\nS(k) to k = {structure.DEFAULT_K_MAX} σ⁻¹, φ = 0.4: "
          "grid n² = ⌈L/GRID_CELL_SIDE⌉², time [ms]")
    print("    N   grid   modes   numpy.fft   pyfftw   numpy/pyfftw     plan   frames to repay"
          f"   exact sums   exact/{structure.S_K_BACKEND}")
    rng = np.random.default_rng(2)
    for N in SK_SIZES:
        L = float(box_length(N, 0.4))
        positions = rng.uniform(0, L, (N, 2))
        modes, _ = structure.shell_modes(L)
        n_grid = structure.counts_grid_side(L, modes)
        plan = time.process_time()
        grid_fft(n_grid, 1, "pyfftw")          # this size's first plan in the process
        plan = time.process_time() - plan
        times = {b: best_time(lambda b=b: structure.structure_factor(positions, L, backend=b),
                              repeat) for b in ("numpy", "pyfftw")}
        row = (f"{N:5d}   {n_grid:4d}   {len(modes):5d}   {times['numpy'] * 1e3:9.2f}"
               f"   {times['pyfftw'] * 1e3:6.2f}   {times['numpy'] / times['pyfftw']:12.2f}"
               f"   {plan * 1e3:6.1f}   {repay_frames(plan, times['numpy'] - times['pyfftw']):>15}")
        if N <= DIRECT_SUM_MAX_N:
            exact = best_time(lambda: particle_modes(positions, np.ones(N), L, modes), repeat)
            row += f"   {exact * 1e3:10.2f}   {exact / times[structure.S_K_BACKEND]:11.1f}"
        print(row)


def repay_frames(plan_seconds, saving_per_call):
    """Calls after which a plan has paid for itself ("never" if a call saves nothing)."""
    return "never" if saving_per_call <= 0 else f"{plan_seconds / saving_per_call:.2g}"


def write_dump(path, positions, velocities, L):
    head = ["ITEM: TIMESTEP", "0", "ITEM: NUMBER OF ATOMS", str(len(positions)),
            "ITEM: BOX BOUNDS pp pp pp", f"0 {L:.17g}", f"0 {L:.17g}", "-0.5 0.5",
            "ITEM: ATOMS id type x y z vx vy vz"]
    body = [f"{i + 1} 1 {r[0]:.17g} {r[1]:.17g} 0 {v[0]:.17g} {v[1]:.17g} 0"
            for i, (r, v) in enumerate(zip(positions, velocities))]
    Path(path).write_text("\n".join(head + body) + "\n")


def frame_table(repeat):
    N, L = 400, 28.025
    rng = np.random.default_rng(1)
    positions = rng.uniform(0, L, (N, 2))
    velocities = rng.normal(size=(N, 2))
    velocities[:, 0] += 3.5 * np.cos(2 * np.pi * positions[:, 1] / L)
    modes = mode_numbers(2)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "tau_00600.00.dump"
        write_dump(path, positions, velocities, L)
        frame = read_frame(path)
        fields = CoarseGrainedFields().compute(frame.positions, frame.velocities, L)
        gridded_flow_modes(fields, modes)  # plan once, as a run's analysis does

        def analyse_frame():
            fr = read_frame(path)
            f = CoarseGrainedFields().compute(fr.positions, fr.velocities, fr.box_length)
            g = gridded_flow_modes(f, modes)
            p = particle_modes(fr.positions, fr.velocities, fr.box_length, modes)
            longitudinal_transverse(modes, p)
            f.profile_along("y", 16)
            return g

        stages = {
            "read_frame (MDAnalysis, float32)": lambda: read_frame(path),
            "read_frame (precision='float64')": lambda: read_frame(path, precision="float64"),
            f"CoarseGrainedFields().compute ({fields.cells_per_side}² cells)":
                lambda: CoarseGrainedFields().compute(frame.positions, frame.velocities, L),
            f"gridded_flow_modes ({len(modes)} modes, pyfftw)": lambda: gridded_flow_modes(fields, modes),
            f"particle_modes ({len(modes)} modes, exact)":
                lambda: particle_modes(frame.positions, frame.velocities, L, modes),
            "profile_along('y', 16)": lambda: fields.profile_along("y", 16),
            "end to end: read + fields + modes + profile": analyse_frame,
        }
        print(f"\none {N}-disk frame                               time [ms]")
        for name, fn in stages.items():
            print(f"{name:48s} {best_time(fn, repeat) * 1e3:8.3f}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    fft_table(args.repeat)
    structure_factor_table(args.repeat)
    frame_table(args.repeat)


if __name__ == "__main__":
    main()
