"""The 1D hydrodynamics' FFTs: numpy.fft against planned pyfftw, per solve and per transform.

    .venv/bin/python -m benchmarks.bench_hydro_fft [--repeat 2]      # from the project root

Per N at the default grid (hydrodynamics.grid_points) and to τ_end = TAU_END (below), the
whole solve (hydrodynamics.solve) with Scene(fft_backend=...) "numpy" and "pyfftw", the two
interleaved in this one process (per repeat, per N: numpy then pyfftw), best of --repeat; wall
(time.perf_counter) and CPU (time.process_time) seconds, and their ratios numpy/pyfftw (on a
shared machine only the ratios and the CPU times mean much). Per transform: one LineFFT.apply of
the solver's batched (4, M) fields (r2c + c2r, i.e. one ∂y of four fields), best-of CPU time.
"plan" is the CPU time of the size's first FFTW_MEASURE plan of the (4, M) pair (before any
solve, so no wisdom for that size yet), "solves to repay" = plan over the per-solve CPU saving.
"applies" counts the LineFFT.apply calls of one solve (a counter wrapped around both backends
alike); "FFT share" = applies × the per-apply time / the solve's CPU time, for numpy.fft and
pyfftw.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from analysis.measure import fourier
from analysis.models import hydrodynamics, theory
from benchmarks.bench_fft import best_time, repay_frames

SIZES = (100, 400, 1000, 4000)
# the command line's τ_end = 1000 is out of reach at N = 4000: its shear state clusters out of
# the transport table's packing fractions near τ = 600 (a ValueError from analysis/models/transport.py)
TAU_END = 500.0


class ApplyCounter:
    """Counts LineFFT.apply calls while installed (both backends pay the same wrapper)."""

    def __init__(self):
        self.calls, self._apply = 0, fourier.LineFFT.apply

    def __enter__(self):
        original = self._apply

        def counted(fft, f, multiplier):
            self.calls += 1
            return original(fft, f, multiplier)

        fourier.LineFFT.apply = counted
        return self

    def __exit__(self, *exc):
        fourier.LineFFT.apply = self._apply


def timed_solve(N, backend, tau_end, scene_kw):
    scene = hydrodynamics.Scene(N=N, fft_backend=backend, **scene_kw)
    solver = hydrodynamics.ShearHydrodynamics(scene)
    with ApplyCounter() as counter:
        wall, cpu = time.perf_counter(), time.process_time()
        history = solver.run(tau_end)
        hydrodynamics.predictions(history)
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    return {"wall": wall, "cpu": cpu, "applies": counter.calls, "steps": history.steps,
            "M": scene.M}


def per_apply(M, backend, repeat):
    fields = np.random.default_rng(M).normal(size=(4, M))
    ik = 2j * np.pi * np.fft.rfftfreq(M)
    fft = fourier.line_fft(M, 4, backend)
    return best_time(lambda: fft.apply(fields, ik), repeat)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--tau-end", type=float, default=TAU_END)
    args = parser.parse_args()
    scene_kw = {"phi": theory.REFERENCE_SCENE["phi"], "alpha": theory.REFERENCE_SCENE["alpha"]}
    backends = ("numpy", "pyfftw")
    best, plans = {}, {}
    for N in SIZES:
        M = hydrodynamics.Scene(N=N, **scene_kw).M
        plans[N] = time.process_time()
        fourier.line_fft(M, 4, "pyfftw")
        plans[N] = time.process_time() - plans[N]
    for N in SIZES:                     # plans made and caches warm before any timing
        hydrodynamics.solve(N, tau_end=hydrodynamics.TAIL_TAU_MIN + 10, **scene_kw)
    for _ in range(args.repeat):
        for N in SIZES:
            for backend in backends:
                run = timed_solve(N, backend, args.tau_end, scene_kw)
                old = best.get((N, backend))
                best[(N, backend)] = run if old is None else {
                    **run, "wall": min(run["wall"], old["wall"]), "cpu": min(run["cpu"], old["cpu"])}
    print(f"hydro solve to τ = {args.tau_end:g}, φ = {scene_kw['phi']}, α = {scene_kw['alpha']}, "
          f"best of {args.repeat}; per apply = one ∂y of the (4, M) fields")
    print(f"{'N':>5} {'M':>3} {'steps':>6} {'applies':>8} | {'numpy wall':>10} {'CPU s':>6} | "
          f"{'pyfftw wall':>11} {'CPU s':>6} | {'wall ratio':>10} {'CPU ratio':>9} | "
          f"{'µs/apply numpy':>14} {'pyfftw':>6} {'ratio':>5} | {'FFT share numpy':>15} {'pyfftw':>6} | "
          f"{'plan ms':>7} {'solves to repay':>15}")
    for N in SIZES:
        a, b = best[(N, "numpy")], best[(N, "pyfftw")]
        t_a, t_b = (per_apply(a["M"], backend, 5) for backend in backends)
        print(f"{N:>5} {a['M']:>3} {a['steps']:>6} {a['applies']:>8} | {a['wall']:>10.2f} "
              f"{a['cpu']:>6.2f} | {b['wall']:>11.2f} {b['cpu']:>6.2f} | "
              f"{a['wall'] / b['wall']:>10.2f} {a['cpu'] / b['cpu']:>9.2f} | "
              f"{t_a * 1e6:>14.1f} {t_b * 1e6:>6.1f} {t_a / t_b:>5.1f} | "
              f"{a['applies'] * t_a / a['cpu']:>15.0%} {b['applies'] * t_b / b['cpu']:>6.0%} | "
              f"{plans[N] * 1e3:>7.1f} {repay_frames(plans[N], a['cpu'] - b['cpu']):>15}")


if __name__ == "__main__":
    main()
