"""Peak memory and CPU time of reading a run's dumps: all frames read whole (what the analysis
held before the streamed pass) against the streamed MDAnalysis trajectory (FramePass, one frame
at a time) and the analysis' own pass (FrameTable: every per-dump measurement).

    .venv/bin/python benchmarks/bench_frame_pass.py [--N 10000 100000] [--dumps 8]

A synthetic gz run per N (bench_analysis_scaling.synthetic_run's state, written --dumps times by
the driver's RunFiles); each way of reading runs in its own Python process, which reports its
peak resident memory (ru_maxrss) and CPU seconds; "imports only" is the same process reading
nothing. Prints a table; the numbers are this machine's, one process at a time.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from driver.run_files import RunFiles  # noqa: E402
from driver.settings import RunSettings  # noqa: E402

PHI, ALPHA = 0.4, 0.85
WAYS = {
    "imports only": "pass",
    "all frames whole (reading.read_frames)": "frames = reading.read_frames(RUN)",
    "streamed (trajectory.FramePass)": "trajectory.FramePass(RUN).run()",
    "analysis pass (frame_measures.FrameTable)":
        f"frame_measures.FrameTable({PHI}, {ALPHA}).compute(RUN)",
}
PROBE = """
import json, resource, sys, time
from analysis.io import reading, trajectory
from analysis.measure import frame_measures
RUN = sys.argv[1]
t0 = time.process_time()
{work}
print(json.dumps({{"seconds": time.process_time() - t0,
                  "peak_MB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}}))
"""


def synthetic_run(folder, N, dumps, seed=1):
    """A gz run folder of N disks with `dumps` dumps (the same shear-wave gas each time)."""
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


def probe(work, run) -> dict:
    out = subprocess.run([sys.executable, "-c", PROBE.format(work=work), str(run)],
                         capture_output=True, text=True, cwd=ROOT, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--N", type=int, nargs="+", default=[10_000, 100_000])
    parser.add_argument("--dumps", type=int, default=8)
    args = parser.parse_args(argv)
    if any(n < 100 for n in args.N) or args.dumps < 2:
        parser.error("--N must be >= 100 disks and --dumps >= 2")
    print(f"{'N':>8} {'dumps':>5}  {'way of reading':44s} {'peak MB':>8} {'CPU s':>7}")
    for N in args.N:
        with tempfile.TemporaryDirectory() as tmp:
            synthetic_run(tmp, N, args.dumps)
            for name, work in WAYS.items():
                m = probe(work, tmp)
                print(f"{N:8d} {args.dumps:5d}  {name:44s} {m['peak_MB']:8.0f} "
                      f"{m['seconds']:7.2f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
