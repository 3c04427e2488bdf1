"""Does the gas cool as driver.discrete_collision.cooling_rate_error says? A paired check.

The equal-accuracy comparison with pair_style granular (bench_equal_accuracy.py) rests on that
function: the time-step error of the cooling rate per collision is (1 - <e^2>)/(1 - alpha^2) - 1
over onset phases. Here the plain and the calibrated dashpot run the same initial states (N = 400,
phi = 0.4, alpha = 0.85, same kappa and n_c, tau 0-6); the ratio of their cooling rates per
collision (analysis.stages.convergence, window tau 1-6) must be the ratio the function predicts, within
its standard error over seeds. Pairing cancels most of the seed-to-seed scatter of the state.

    .venv/bin/python benchmarks/check_cooling_rate_error.py [--steps-per-contact 5] [--seeds 64]
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from analysis.stages.analyse import collision_rate_ratio, cooling_rate_ratio  # noqa: E402
from analysis.io.reading import read_timeseries  # noqa: E402
from driver.discrete_collision import cooling_rate_error  # noqa: E402
from driver.run import CoolingRun  # noqa: E402
from driver.settings import RunSettings  # noqa: E402

ALPHA, PHI = 0.85, 0.4


def paired_rates(nc: int, kappa: float, seeds, out: Path) -> dict:
    rates = {(cal, name): [] for cal in (False, True) for name in ("cooling", "collision")}
    for seed in seeds:
        for cal in (False, True):
            s = RunSettings(N=400, phi=PHI, alpha=ALPHA, seed=seed, kappa=kappa, steps_per_contact=nc,
                            calibrate=cal, tau_end=6.0)
            folder = out / f"cal{int(cal)}_seed{seed}"
            CoolingRun(s, folder, progress_seconds=1e9, plugin_changed="restart").compute()
            ts = read_timeseries(folder)
            rates[(cal, "cooling")].append(cooling_rate_ratio(ts, ALPHA))
            rates[(cal, "collision")].append(collision_rate_ratio(ts, PHI))
        print(f"  seed {seed} done", file=sys.stderr, flush=True)
    return {key: np.asarray(v) for key, v in rates.items()}


def mean_sem(x: np.ndarray) -> tuple[float, float]:
    return float(x.mean()), float(x.std(ddof=1) / math.sqrt(len(x)))


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--steps-per-contact", type=int, default=5)
    p.add_argument("--kappa", type=float, default=0.01)
    p.add_argument("--seeds", type=int, default=64)
    args = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        r = paired_rates(args.steps_per_contact, args.kappa, range(1, args.seeds + 1), Path(tmp))
    cooling, sem_c = mean_sem(r[(False, "cooling")] / r[(True, "cooling")] - 1.0)
    collision, sem_w = mean_sem(r[(False, "collision")] / r[(True, "collision")] - 1.0)
    nc = args.steps_per_contact
    predicted = (1 + cooling_rate_error(ALPHA, nc, False)) / (1 + cooling_rate_error(ALPHA, nc, True)) - 1
    print(f"N = 400, phi = {PHI}, alpha = {ALPHA}, kappa = {args.kappa}, n_c = {nc}, {args.seeds} seeds, tau 1-6")
    print("| quantity | plain / calibrated − 1, measured | predicted | (measured − predicted) / s.e. |")
    print("|---|---|---|---|")
    print(f"| cooling rate per collision | {cooling:+.2%} ± {sem_c:.2%} | {predicted:+.2%} | "
          f"{(cooling - predicted) / sem_c:+.1f} |")
    print(f"| collision rate | {collision:+.2%} ± {sem_w:.2%} | 0 (Δt acts only in contacts) | "
          f"{collision / sem_w:+.1f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
