"""Restitution of the discrete binary collision against steps per contact, as pair ihs/disk
integrates it (its start-up log line: mean and scatter over 64 onset phases), with and without
`calibrate yes`. Head-on LAMMPS collisions reproduce these per phase to 1e-9
(tests/test_binary_collision.py).

    .venv/bin/python benchmarks/restitution_table.py
"""

import re
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from driver.lammps_instance import new_lammps  # noqa: E402

LINE = re.compile(r"discrete restitution ([0-9.eE+-]+) \+- ([0-9.eE+-]+)")
ALPHAS = (0.1, 0.5, 0.85, 0.99, 1.0)
STEPS = (5, 10, 20, 50, 100, 200)


def discrete(alpha: float, nc: int, calibrate: bool) -> tuple[float, float]:
    with tempfile.TemporaryDirectory() as tmp:
        log = Path(tmp) / "log.lammps"
        lmp = new_lammps(log=log)
        for line in ["units lj", "dimension 2", "atom_style atomic", "region box block 0 5 0 5 -0.5 0.5",
                     "create_box 1 box", "mass 1 1.0", "comm_modify vel yes",
                     f"pair_style ihs/disk restitution_tolerance 1e9 calibrate {'yes' if calibrate else 'no'}",
                     f"pair_coeff * * restitution {alpha} contact_time 1.0 diameter 1.0",
                     f"timestep {1.0 / nc!r}", "run 0"]:
            lmp.command(line)
        lmp.close()
        mean, sd = LINE.findall(log.read_text())[-1]
    return float(mean), float(sd)


def main() -> None:
    for calibrate in (False, True):
        print(f"\nrelative error of the mean restitution (scatter over onset phases), calibrate {'yes' if calibrate else 'no'}")
        print("| α \\ n_c | " + " | ".join(str(n) for n in STEPS) + " |")
        print("|---|" + "---|" * len(STEPS))
        for alpha in ALPHAS:
            cells = []
            for nc in STEPS:
                mean, sd = discrete(alpha, nc, calibrate)
                cells.append(f"{(mean - alpha) / alpha:+.1e} ({sd / alpha:.0e})")
            print(f"| {alpha} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
