"""Checkpoints of a run: a LAMMPS restart file plus the driver state, written atomically.

Layout (RUN/checkpoint/): `restart.<chunk>.lmp` and `state.json`, which names its restart file.
Order of writing: restart to a .tmp name, renamed; then state.json via tmp + os.replace; then
older restart files are removed. A kill at any moment leaves state.json pointing at a complete
restart file (the previous checkpoint or the new one).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from driver.rank0 import on_rank0

STATE_FILE = "state.json"


def write_json_atomic(path: Path, data: dict) -> None:
    """Write JSON so that a reader sees the old file or the new one, never a partial one."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w") as f:
        json.dump(data, f, indent=1, sort_keys=True)
        f.write("\n")
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def read_json(path: Path) -> dict | None:
    path = Path(path)
    if not path.is_file():
        return None
    with open(path) as f:
        return json.load(f)


class Checkpoint:
    """The checkpoint folder of one run. save() and load() are collective over `comm`."""

    def __init__(self, directory: Path, comm):
        self.directory = Path(directory)
        self.comm = comm
        self.is_root = comm.Get_rank() == 0
        if self.is_root:
            self.directory.mkdir(parents=True, exist_ok=True)
        comm.Barrier()

    def restart_file(self, state: dict) -> Path:
        return self.directory / state["restart"]

    def load(self) -> dict | None:
        """The last complete driver state (None when there is none), the same on every rank."""
        def read():
            state = read_json(self.directory / STATE_FILE)
            if state is not None and not self.restart_file(state).is_file():
                raise RuntimeError(f"checkpoint {self.directory / STATE_FILE} names "
                                   f"{state['restart']}, which is missing")
            return state
        return on_rank0(self.comm, read)

    def save(self, scene, state: dict) -> None:
        """write_restart of `scene` and `state` (a JSON-able dict with key "chunk")."""
        name = f"restart.{int(state['chunk']):010d}.lmp"
        tmp = self.directory / (name + ".tmp")
        scene.write_restart(tmp)
        if self.is_root:
            os.replace(tmp, self.directory / name)
            write_json_atomic(self.directory / STATE_FILE, {**state, "restart": name})
            for old in self.directory.glob("restart.*.lmp*"):
                if old.name != name:
                    old.unlink()
        self.comm.Barrier()
