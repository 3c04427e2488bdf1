"""What the plugin reports about its own discrete collision (its start-up log line): the mean
restitution over onset phases and its scatter, for any restitution, steps per contact and
calibration. One reader of that line for the benchmarks and the convergence check."""

from __future__ import annotations

import re
import tempfile
from pathlib import Path

RESTITUTION_LINE = re.compile(r"discrete restitution ([0-9.eE+-]+) \+- ([0-9.eE+-]+)")


def restitution_from_log(log_path) -> tuple[float, float]:
    """(mean, scatter) of the last 'discrete restitution' line pair ihs/disk wrote to a log."""
    text = Path(log_path).read_text(errors="replace")
    found = RESTITUTION_LINE.findall(text)
    if not found:
        raise ValueError(f"{log_path} has no 'discrete restitution' line from pair ihs/disk")
    mean, sd = found[-1]
    return float(mean), float(sd)


def discrete_restitution(alpha: float, steps_per_contact: int, calibrate: bool) -> tuple[float, float]:
    """(mean, scatter) of the discrete collision at this many steps per contact (t_c = 1)."""
    from driver.lammps_instance import new_lammps
    with tempfile.TemporaryDirectory() as tmp:
        log = Path(tmp) / "log.lammps"
        lmp = new_lammps(log=log)
        for line in ["units lj", "dimension 2", "atom_style atomic", "region box block 0 5 0 5 -0.5 0.5",
                     "create_box 1 box", "mass 1 1.0", "comm_modify vel yes",
                     f"pair_style ihs/disk restitution_tolerance 1e9 calibrate {'yes' if calibrate else 'no'}",
                     f"pair_coeff * * restitution {alpha} contact_time 1.0 diameter 1.0",
                     f"timestep {1.0 / steps_per_contact!r}", "run 0"]:
            lmp.command(line)
        lmp.close()
        return restitution_from_log(log)
