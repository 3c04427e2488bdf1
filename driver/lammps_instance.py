"""Creating LAMMPS instances the way this project needs them (MPI first, plugin loaded)."""

from __future__ import annotations

import os
import sys
import types
from pathlib import Path

PMI_VARIABLES = ("PMI_FD", "PMI_RANK", "PMI_SIZE", "PMI_JOBID")


def forget_lost_pmi(environ=os.environ) -> bool:
    """Drop SLURM's PMI variables when their socket is not open in this process; True if so.

    srun hands each task the PMI socket as an open descriptor (PMI_FD). A program between srun
    and us that closes inherited descriptors (snakemake's job step runs each rule's shell so)
    leaves the variables without the socket, and MPICH's MPI_Init then aborts ("PMI_Init
    returned -1"). A process that only needs itself (the analysis' LAMMPS rebuilds) can start
    as an MPI singleton instead. Must run before mpi4py's MPI is imported."""
    fd = environ.get("PMI_FD")
    if fd is None:
        return False
    try:
        os.fstat(int(fd))
        return False
    except (OSError, ValueError):
        for name in PMI_VARIABLES:
            environ.pop(name, None)
        return True


def lammps_module():
    """The lammps package, mpi4py imported first (it loads libmpi.so.12 for lammps).

    Imported without running lammps.executable: that module, the `lmp` console script's, reads
    the mpich wheel's whole file list through importlib.metadata at import (~0.06 s of every
    driver process's start-up, docs/performance.md §4c) only to put libmpi on LD_LIBRARY_PATH
    for child processes, and a driver process starts none; `lmp` itself is unaffected."""
    from mpi4py import MPI  # noqa: F401
    if "lammps" not in sys.modules:
        sys.modules["lammps.executable"] = types.ModuleType("lammps.executable")
        try:
            import lammps  # noqa: F401
        finally:
            del sys.modules["lammps.executable"]     # a later explicit import gets the real one
    return sys.modules["lammps"]


def new_lammps(comm=None, log: str | Path | None = None, screen: bool = False, plugin: bool = True):
    """A LAMMPS instance on `comm` (default: this process alone) with ihs/disk loaded."""
    forget_lost_pmi()
    lammps = lammps_module().lammps

    from driver.plugin import load_plugin

    args = ["-log", str(log) if log else "none", "-nocite"]
    if not screen:
        args += ["-screen", "none"]
    lmp = lammps(cmdargs=args, comm=comm) if comm is not None else lammps(cmdargs=args)
    if plugin:
        load_plugin(lmp)
    return lmp
