"""Creating LAMMPS instances the way this project needs them (MPI first, plugin loaded)."""

from __future__ import annotations

from pathlib import Path

from mpi4py import MPI  # noqa: F401  (must come before lammps: it loads libmpi.so.12)
from lammps import lammps

from driver.plugin import load_plugin


def new_lammps(comm=None, log: str | Path | None = None, screen: bool = False, plugin: bool = True):
    """A LAMMPS instance on `comm` (default: this process alone) with ihs/disk loaded."""
    args = ["-log", str(log) if log else "none", "-nocite"]
    if not screen:
        args += ["-screen", "none"]
    lmp = lammps(cmdargs=args, comm=comm) if comm is not None else lammps(cmdargs=args)
    if plugin:
        load_plugin(lmp)
    return lmp
