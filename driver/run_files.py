"""The output files of a run folder: timeseries.csv, dumps/frames.csv and the dumps.

    files = RunFiles(out, settings, is_root)
    files.prepare(resume=False); files.open(truncate_to=None)
    files.write_row(row); files.write_dump(tau, step, x, v, values); files.sizes()

Formats: ARCHITECTURE.md. Only rank 0 holds the files: on the other ranks every method does
nothing (sizes() is (0, 0)). A resume truncates the tables to their sizes at the checkpoint and
appends; the dumps after it are rewritten. check_out judges a folder before a run uses it.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from driver.rescaling import FIX_COLUMNS
from driver.run_lock import LOCK_FILE
from driver.settings import RunSettings
# the tables' columns and the dump names are contracts with the analysis and the tests
from physics.contracts import (DUMP_ATOM_COLUMNS, DUMP_GLOB, FRAME_COLUMNS, TIMESERIES_COLUMNS,
                               dump_name, open_dump)


# what the driver writes into a run folder first (the lock) and what a run leaves behind
RUN_MARKERS = (LOCK_FILE, "run.json", "checkpoint", "timeseries.csv")


def check_out(out) -> Path:
    """The run folder `out` as a Path; a ValueError naming the problem when it cannot be one
    (Path("") is ".": an empty --out would write the run into the current directory)."""
    if out is None or (isinstance(out, str) and not out.strip()):
        raise ValueError(f"--out must name a run folder, got {out!r}")
    path = Path(out)
    if path.exists() and not path.is_dir():
        raise ValueError(f"--out {out} exists and is not a folder: give a run folder "
                         f"(created if missing, resumed if it holds a run)")
    for parent in path.absolute().parents:
        if parent.exists():
            if not parent.is_dir():
                raise ValueError(f"--out {out}: {parent} is a file, not a folder")
            break
    # a folder holding other things and none of a run's own files (--out . in the project, or
    # a results folder): the run's files would be mixed into it. One listing of the folder: a
    # rank that starts late sees rank 0's .lock appear, and two looks (markers, then the rest)
    # could see it in the second only and refuse the run rank 0 is making (seen on srun -n 2:
    # rank 1 left, rank 0 waited in its next collective for ever)
    names = {p.name for p in path.iterdir()} if path.is_dir() else set()
    if names and not names & set(RUN_MARKERS):
        others = sorted(names)
        shown = ", ".join(others[:3]) + (", ..." if len(others) > 3 else "")
        raise ValueError(f"--out {out} holds other files ({shown}) and no run (none of "
                         f"{', '.join(RUN_MARKERS)}): give a new or empty folder, or a "
                         f"run folder to resume")
    return path


def _g(x: float) -> str:
    return format(float(x), ".17g")


class RunFiles:
    """The tables and dumps of the run folder `out`, written on rank 0 (is_root) only."""

    def __init__(self, out: Path, settings: RunSettings, is_root: bool):
        self.out = Path(out)
        self.settings = settings
        self.is_root = is_root
        self._tables = None

    def prepare(self, resume: bool) -> None:
        """dumps/ made; a fresh start removes an earlier run's tables, log and dumps."""
        if self.is_root:
            (self.out / "dumps").mkdir(parents=True, exist_ok=True)
            if not resume:
                for name in ("timeseries.csv", "dumps/frames.csv", "log.lammps"):
                    (self.out / name).unlink(missing_ok=True)
                for old in (self.out / "dumps").glob(DUMP_GLOB):
                    old.unlink()

    def open(self, truncate_to) -> None:
        """The tables opened: new with their headers (truncate_to None), or cut to the byte
        sizes (timeseries, frames) of a checkpoint and appended to."""
        self._tables = None
        if not self.is_root:
            return
        paths = (self.out / "timeseries.csv", self.out / "dumps" / "frames.csv")
        headers = (TIMESERIES_COLUMNS, FRAME_COLUMNS)
        tables = []
        for i, (path, header) in enumerate(zip(paths, headers)):
            if truncate_to is None:
                f = open(path, "w")
                f.write(",".join(header) + "\n")
            else:
                with open(path, "r+b") as raw:
                    raw.truncate(int(truncate_to[i]))
                f = open(path, "a")
            tables.append(f)
        self._tables = tables

    def flush(self) -> None:
        if self._tables:
            for f in self._tables:
                f.flush()
                os.fsync(f.fileno())

    def close(self) -> None:
        if self._tables:
            for f in self._tables:
                f.close()
            self._tables = None

    def sizes(self) -> tuple[int, int]:
        """(timeseries, frames) bytes on disk, flushed: what a checkpoint records."""
        if not self._tables:
            return (0, 0)
        self.flush()
        return tuple(f.tell() for f in self._tables)

    def write_row(self, row) -> None:
        """One row of timeseries.csv from a row of the fix (driver.rescaling.FIX_COLUMNS)."""
        if not self.is_root:
            return
        r = dict(zip(FIX_COLUMNS, row))
        step, collisions = int(r["step"]), int(r["collisions"])
        line = (str(step), _g(step * self.settings.dt), _g(r["t"]),
                _g(2.0 * collisions / self.settings.N), _g(r["omega"]), _g(r["E"]),
                _g(math.exp(r["log_lambda"])), _g(r["kappa"]), str(collisions),
                _g(r["dissipated"]))
        self._tables[0].write(",".join(line) + "\n")

    def write_dump(self, target_tau: float, step: int, x, v, values: dict) -> None:
        """The dump named by `target_tau` of the gathered positions x and simulation velocities
        v at `step` (values: the fix's, driver.rescaling.FIX_VECTOR), and its frames.csv row."""
        if not self.is_root:
            return
        s = self.settings
        # the velocities as rescaled at that chunk end, with the λ they were rescaled to
        v = v * math.exp(-values["log_lambda"])
        name = dump_name(target_tau, s.dump_format)
        path = self.out / "dumps" / name
        tmp = path.with_name(name + ".tmp")
        L = _g(s.box_length)
        ids = np.arange(1, s.N + 1)
        with open_dump(tmp, "wt") as f:
            f.write(f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{s.N}\n"
                    f"ITEM: BOX BOUNDS pp pp pp\n0 {L}\n0 {L}\n-0.5 0.5\n"
                    f"ITEM: ATOMS {' '.join(DUMP_ATOM_COLUMNS)}\n")
            data = np.column_stack([ids, np.ones(s.N), x, v])
            np.savetxt(f, data, fmt=["%d", "%d"] + ["%.17g"] * 6)
        os.replace(tmp, path)
        row = (name, str(step), _g(values["tau"]), _g(values["t"]),
               _g(values["lambda"]), _g(values["E"]))
        self._tables[1].write(",".join(row) + "\n")
