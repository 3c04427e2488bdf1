"""Restitution of the discrete binary collision against steps per contact, as pair ihs/disk
integrates it (its start-up log line: mean and scatter over 64 onset phases), with and without
`calibrate yes`. Head-on LAMMPS collisions reproduce these per phase to 1e-9
(tests/test_binary_collision.py).

    .venv/bin/python benchmarks/restitution_table.py
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from driver.discrete_collision import discrete_restitution  # noqa: E402

ALPHAS = (0.1, 0.5, 0.85, 0.99, 1.0)
STEPS = (5, 10, 20, 50, 100, 200)


def main() -> None:
    for calibrate in (False, True):
        print(f"\nrelative error of the mean restitution (scatter over onset phases), calibrate {'yes' if calibrate else 'no'}")
        print("| α \\ n_c | " + " | ".join(str(n) for n in STEPS) + " |")
        print("|---|" + "---|" * len(STEPS))
        for alpha in ALPHAS:
            cells = []
            for nc in STEPS:
                mean, sd = discrete_restitution(alpha, nc, calibrate)
                cells.append(f"{(mean - alpha) / alpha:+.1e} ({sd / alpha:.0e})")
            print(f"| {alpha} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
