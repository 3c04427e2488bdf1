"""Time per 2D transform, planned pyfftw vs numpy.fft, and the end-to-end cost of one frame.

    .venv/bin/python -m benchmarks.bench_fft [--repeat 5]      # from the project root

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

from analysis.fields import CoarseGrainedFields
from analysis.fourier import (GridFFT, gridded_flow_modes, longitudinal_transverse, mode_numbers,
                              particle_modes)
from analysis.reading import read_frame

GRIDS = (14, 16, 32, 64, 128, 256)   # 14²: the default grid at N = 400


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
    frame_table(args.repeat)


if __name__ == "__main__":
    main()
