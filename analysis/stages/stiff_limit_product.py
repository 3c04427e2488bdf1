"""The stiff-limit summary as its own product: the stage's analysed runs fitted against κ
(analysis/stages/stiff_limit.py), written apart so that the sweep only merges it::

    python -m analysis.stages.stiff_limit_product --runs RUN [RUN ...] --production RUN \
        --tolerance 0.01 --out RESULTS/stiff_limit/summary.json

The file holds {"stiff_limit": <the block summary.json carries>}; `python -m analysis.stages.sweep
--stiff-limit FILE` copies that block into summary.json (stiff_limit.read_block reads either).
The production setting (κ, n_c) is the run.json of --production, one of the sweep's runs.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from analysis.io.reading import read_settings
from analysis.stages import stiff_limit
from analysis.stages.sweep import load_run
from physics.contracts import write_json_atomic

def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m analysis.stages.stiff_limit_product",
                                     description=__doc__.split("\n\n")[0].replace("\n", " "))
    parser.add_argument("--runs", nargs="+", required=True, metavar="RUN",
                        help="analysed runs of the stiff-limit grid (one N)")
    parser.add_argument("--production", required=True, metavar="RUN",
                        help="a run of the sweep: its kappa and steps_per_contact are the "
                             "production setting judged")
    parser.add_argument("--tolerance", type=float, default=stiff_limit.DEFAULT_TOLERANCE,
                        help="relative distance from the hard-disk limit judged "
                             "(default: %(default)g)")
    parser.add_argument("--out", required=True, help="JSON file to write")
    args = parser.parse_args(argv)
    if not (math.isfinite(args.tolerance) and args.tolerance > 0):
        parser.error(f"--tolerance must be > 0, got {args.tolerance:g}")
    try:
        production = read_settings(args.production)
        runs = [load_run(run) for run in args.runs]
        block = stiff_limit.stiff_limit_summary(
            runs, stiff_limit.Point(production["kappa"], production["steps_per_contact"]),
            args.tolerance)
    except (OSError, KeyError, ValueError) as error:
        parser.error(str(error))
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    write_json_atomic(Path(args.out), {stiff_limit.BLOCK: block})
    print(stiff_limit.format_table(block))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
