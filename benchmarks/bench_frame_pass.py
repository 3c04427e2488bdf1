"""Peak memory and CPU time of reading a run's dumps: all frames read whole (what the analysis
held before the streamed pass) against the streamed MDAnalysis trajectory (FramePass, one frame
at a time) and the analysis' own pass (FrameTable: every per-dump measurement).

    .venv/bin/python benchmarks/bench_frame_pass.py [--N 10000 100000] [--dumps 8]

A synthetic gz run per N (bench_analysis_scaling.synthetic_run, the same state --dumps times);
each way of reading runs in its own Python process, which reports its peak resident memory
(ru_maxrss) and CPU seconds; "imports only" is the same process reading nothing. Prints a table; the numbers are this machine's, one process at a time.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from benchmarks.bench_analysis_scaling import ALPHA, PHI, synthetic_run  # noqa: E402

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
            synthetic_run(tmp, N, dumps=args.dumps)
            for name, work in WAYS.items():
                m = probe(work, tmp)
                print(f"{N:8d} {args.dumps:5d}  {name:44s} {m['peak_MB']:8.0f} "
                      f"{m['seconds']:7.2f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
