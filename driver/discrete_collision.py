"""What the plugin reports about its own discrete collision (its start-up log line): the mean
restitution over onset phases and its scatter, for any restitution, steps per contact and
calibration. One reader of that line for the benchmarks and the convergence check, and what it
means for the cooling rate."""

from __future__ import annotations

import re
import tempfile
from pathlib import Path

RESTITUTION_LINE = re.compile(r"discrete restitution ([0-9.eE+-]+) \+- ([0-9.eE+-]+)")
CONTACT_LINE = re.compile(r"stiffness ([0-9.eE+-]+) damping ([0-9.eE+-]+) \(m_eff")


def restitution_from_log(log_path) -> tuple[float, float]:
    """(mean, scatter) of the last 'discrete restitution' line pair ihs/disk wrote to a log."""
    text = Path(log_path).read_text(errors="replace")
    found = RESTITUTION_LINE.findall(text)
    if not found:
        raise ValueError(f"{log_path} has no 'discrete restitution' line from pair ihs/disk")
    mean, sd = found[-1]
    return float(mean), float(sd)


def contact_from_log(log_path) -> dict:
    """{"stiffness", "damping"} of the last pair ihs/disk line in a log: the spring and dashpot
    the plugin integrates (with calibrate yes, the damping tuned to the time step), 10 digits."""
    text = Path(log_path).read_text(errors="replace")
    found = CONTACT_LINE.findall(text)
    if not found:
        raise ValueError(f"{log_path} has no 'stiffness ... damping ...' line from pair ihs/disk")
    stiffness, damping = found[-1]
    return {"stiffness": float(stiffness), "damping": float(damping)}


def discrete_collision_report(alpha: float, steps_per_contact: int, calibrate: bool) -> dict:
    """What the plugin reports for a pair of unit masses at t_c = 1 and this many steps per
    contact: {"mean", "scatter"} of the discrete restitution over onset phases and the
    {"stiffness", "damping"} it integrates (the damping calibrated when calibrate)."""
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
        mean, scatter = restitution_from_log(log)
        return {"mean": mean, "scatter": scatter, **contact_from_log(log)}


def discrete_restitution(alpha: float, steps_per_contact: int, calibrate: bool) -> tuple[float, float]:
    """(mean, scatter) of the discrete collision at this many steps per contact (t_c = 1)."""
    report = discrete_collision_report(alpha, steps_per_contact, calibrate)
    return report["mean"], report["scatter"]


def cooling_rate_error(alpha: float, steps_per_contact: int, calibrate: bool) -> float:
    """Relative error of the cooling rate per collision that the discrete collision causes.

    A collision removes the fraction (1 - e^2) of the normal relative kinetic energy. With the
    onset phase uniform over a step (as in a gas) and e independent of the impact speed (linear
    contact), the mean loss is (1 - <e^2>) <...>, with <e^2> = mean^2 + scatter^2 over phases,
    against (1 - alpha^2) for hard disks. A mean restitution off by eps moves this by
    -2 alpha^2 eps / (1 - alpha^2): five times eps at alpha = 0.85."""
    if not 0.0 < alpha < 1.0:
        raise ValueError(f"alpha must be in (0, 1) for a cooling rate error (alpha = 1 does not cool), got {alpha!r}")
    mean, sd = discrete_restitution(alpha, steps_per_contact, calibrate)
    return (1.0 - (mean * mean + sd * sd)) / (1.0 - alpha * alpha) - 1.0
