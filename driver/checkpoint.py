"""Checkpoints of a run: LAMMPS restart files plus the driver state, proven before trusted.

Layout (RUN/checkpoint/): `restart.<chunk>.lmp` files and `state.json`:
    {"format": 2, "settings": {...}, "plugin_fingerprint": "...",
     "checkpoints": [newest, previous]}
where each checkpoint is the driver state at a chunk (the table sizes, the dumps written; the
clocks, λ, t, τ and the rate model, are fix ihs/rescale's, in the restart file) plus "restart"
(its file name), "restart_bytes" and "restart_sha256". The settings are the run's own
(RunSettings.to_dict()), so a resume is checked against them even when run.json is gone.

Saving (save(), collective): write_restart to a .tmp name; rank 0 fsyncs it, records its size
and sha256 and reads it back with a separate LAMMPS instance (atom count and step must be the
run's). LAMMPS does not report a failed write: on a full disk it wrote 32768 of 36159 bytes
and carried on, so without the read-back a truncated file became the checkpoint. Only then
is it renamed into place, state.json replaced (tmp + fsync + rename, directory fsynced) and
restart files named by neither entry removed. The previous good checkpoint stays until the
new one is in state.json. A kill at any moment leaves state.json naming verified files.

Loading (load()): each entry, newest first, is checked against its size and sha256 BEFORE
LAMMPS reads it (a restart with two flipped bytes segfaults LAMMPS); a damaged newest one is
reported and the previous one is used. No intact entry: CheckpointError, saying what to do.
"""

from __future__ import annotations

import hashlib
import os
import shutil
from pathlib import Path

from driver.lammps_paths import command_with_path
from driver.rank0 import on_rank0
# state.json's JSON and its atomic write are the project's one pair (run.json uses them too)
from physics.contracts import fsync_directory, read_json, write_json_atomic  # noqa: F401

STATE_FILE = "state.json"
STATE_FORMAT = 2
KEEP = 2            # checkpoints in state.json: the newest and the one before it
# wall-clock minutes between checkpoints (besides every checkpoint_every chunks): the work a
# kill -9 or a node failure can lose, whatever N (`--checkpoint-minutes`)
CHECKPOINT_MINUTES = 10.0


class CheckpointError(RuntimeError):
    """A checkpoint could not be written or none can be trusted."""


def file_sha256(path: Path) -> tuple[int, str]:
    """(size in bytes, sha256 hex) of a file, read in blocks."""
    digest = hashlib.sha256()
    size = 0
    with open(path, "rb") as f:
        while block := f.read(1 << 20):
            digest.update(block)
            size += len(block)
    return size, digest.hexdigest()


def read_back_restart(path: Path, plugin: Path, reader: "RestartReader | None" = None
                      ) -> tuple[int, int]:
    """(atoms, step) of a restart file as a LAMMPS instance on this process alone reads it
    (`reader`'s, or a fresh one); a CheckpointError with LAMMPS' message if it cannot. Only for
    files this run has just written (a file of unknown bytes is checked by its sha256 first:
    corrupt ones can crash LAMMPS); an incomplete one is refused cleanly (every cut of a 36 kB
    restart tried)."""
    own = reader is None
    reader = RestartReader(plugin) if own else reader
    try:
        return reader.read(path)
    finally:
        if own:
            reader.close()


class RestartReader:
    """One LAMMPS instance (this process alone, the plugin loaded) that reads restart files back,
    `clear` between them: a new instance per checkpoint cost 5 ms, a clear 1 ms (13 checkpoints
    per default run). After a failed read it is closed, and the next read starts a new one."""

    def __init__(self, plugin: Path):
        self.plugin = plugin
        self._lmp = None

    def read(self, path: Path) -> tuple[int, int]:
        try:
            if self._lmp is None:
                from mpi4py import MPI

                from driver.lammps_instance import lammps_module
                self._lmp = lammps_module().lammps(
                    comm=MPI.COMM_SELF, cmdargs=["-screen", "none", "-log", "none", "-nocite"])
                command_with_path(self._lmp, "plugin load {path}", self.plugin, "plugin")
            else:
                self._lmp.command("clear")      # keeps the plugin loaded
            command_with_path(self._lmp, "read_restart {path}", path, "restart file")
            return int(self._lmp.get_natoms()), int(self._lmp.extract_global("ntimestep"))
        except Exception as error:
            self.close()
            raise CheckpointError(str(error).strip().splitlines()[0]) from None

    def close(self) -> None:
        if self._lmp is not None:
            self._lmp.close()
            self._lmp = None


def _finished(state: dict, record: dict) -> bool:
    """Whether a checkpoint is at the run's end (the fix's stop decided: it would stop at once);
    entries of a driver that did not record it: at the recorded tau_end."""
    if "finished" in state:
        return bool(state["finished"])
    tau_end = (record.get("settings") or {}).get("tau_end")
    N = (record.get("settings") or {}).get("N", 1)
    return tau_end is not None and state["tau"] >= tau_end - 1.0 / N


class Checkpoint:
    """The checkpoint folder of one run. save() and load() are collective over `comm`.

    settings: the run's settings (a dict, recorded in state.json); plugin: the plugin file the
    read-back check loads; fingerprint: the plugin's, recorded beside the settings."""

    def __init__(self, directory: Path, comm, settings: dict | None = None,
                 plugin: Path | None = None, fingerprint: str | None = None, say=None):
        self.directory = Path(directory)
        self.comm = comm
        self.is_root = comm.Get_rank() == 0
        self.settings = settings
        self.plugin = plugin
        self.fingerprint = fingerprint
        self.say = say if say is not None else (lambda text: None)
        self._good = None           # the last verified checkpoint (loaded or saved)
        self._reader = RestartReader(plugin) if self.is_root else None
        if self.is_root:
            self.directory.mkdir(parents=True, exist_ok=True)
        comm.Barrier()

    def restart_file(self, state: dict) -> Path:
        return self.directory / state["restart"]

    # --- reading ------------------------------------------------------------------------------
    def recorded(self) -> dict | None:
        """state.json as written (None when there is none), read on rank 0, on every rank."""
        return on_rank0(self.comm, lambda: read_json(self.directory / STATE_FILE))

    def load(self, unfinished: bool = False) -> dict | None:
        """The newest intact checkpoint's driver state (None when there is none), the same on
        every rank. unfinished: the newest one before the run's end (to run on past it)."""
        def read():
            record = read_json(self.directory / STATE_FILE)
            if record is None:
                return None
            if "checkpoints" not in record:       # written by a driver before format 2
                return self._legacy(record)
            problems = []
            for state in record["checkpoints"]:
                if unfinished and _finished(state, record):
                    continue
                problem = self._damage(state)
                if problem is None:
                    if problems:
                        self.say(f"warning: {'; '.join(problems)}: resuming from the previous "
                                 f"checkpoint, {state['restart']} (chunk {state['chunk']}, "
                                 f"tau = {state['tau']:.4g})")
                    self._good = state
                    return state
                problems.append(problem)
            raise CheckpointError(
                f"no intact checkpoint{' before the end' if unfinished else ''} in "
                f"{self.directory}: {'; '.join(problems) or 'none is'}. Delete "
                f"{self.directory} to start the run over (its finished dumps are rewritten)")
        return on_rank0(self.comm, read)

    def _damage(self, state: dict) -> str | None:
        """Why a checkpoint cannot be trusted, or None when its file is the one recorded."""
        path = self.restart_file(state)
        if not path.is_file():
            return f"{path.name} is missing"
        size, sha = file_sha256(path)
        if size != state["restart_bytes"]:
            return (f"{path.name} has {size} bytes, {state['restart_bytes']} were written "
                    f"(truncated or overwritten)")
        if sha != state["restart_sha256"]:
            return f"{path.name} is corrupt (its sha256 is not the one recorded when written)"
        return None

    def _legacy(self, state: dict) -> dict:
        if not self.restart_file(state).is_file():
            raise CheckpointError(f"checkpoint {self.directory / STATE_FILE} names "
                                  f"{state['restart']}, which is missing")
        self.say(f"warning: {self.directory / STATE_FILE} was written by an older driver "
                 f"(no checksum): resuming from it unverified")
        self._good = None
        return state

    def close(self) -> None:
        """Close the read-back instance (the run's end; save() opens it again if called)."""
        if self._reader is not None:
            self._reader.close()

    # --- writing ------------------------------------------------------------------------------
    def save(self, scene, state: dict, noinit: bool = False) -> None:
        """write_restart of `scene` and `state` (a JSON-able dict with keys "chunk", "step");
        the restart is verified before it replaces anything (CheckpointError if not, with the
        previous checkpoint left as it was). noinit: LAMMPS left as it was (scene.py)."""
        name = f"restart.{int(state['chunk']):010d}.lmp"
        tmp = self.directory / (name + ".tmp")
        try:
            scene.write_restart(tmp, noinit=noinit)
            failed = None
        except Exception as error:      # LAMMPS noticed the failed write (it does not always)
            failed = str(error).strip().splitlines()[0]
        on_rank0(self.comm, lambda: self._commit(tmp, name, state, failed))

    def _commit(self, tmp: Path, name: str, state: dict, failed: str | None) -> None:
        with open(tmp, "rb") as f:
            os.fsync(f.fileno())
        size, sha = file_sha256(tmp)
        expected = (int(self.settings["N"]) if self.settings else None, int(state["step"]))
        try:
            if failed:
                raise CheckpointError(failed)
            atoms, step = read_back_restart(tmp, self.plugin, self._reader)
            if expected[0] is not None and (atoms, step) != expected:
                raise CheckpointError(f"it holds {atoms} atoms at step {step}, the run "
                                      f"{expected[0]} atoms at step {expected[1]}")
        except CheckpointError as error:
            tmp.unlink(missing_ok=True)
            free = shutil.disk_usage(self.directory).free
            kept = (f"the previous checkpoint ({self._good['restart']}, tau = "
                    f"{self._good['tau']:.4g}) is kept" if self._good else "no checkpoint kept")
            raise CheckpointError(
                f"write_restart wrote an unreadable restart file ({size} bytes; {error}); "
                f"{free} bytes are free in {self.directory}: is the disk full? {kept}; free "
                f"some space and run the same command to resume") from None
        os.replace(tmp, self.directory / name)
        fsync_directory(self.directory)
        entry = {**state, "restart": name, "restart_bytes": size, "restart_sha256": sha}
        kept = [entry] + ([self._good] if self._good and self._good["restart"] != name else [])
        write_json_atomic(self.directory / STATE_FILE,
                          {"format": STATE_FORMAT, "settings": self.settings,
                           "plugin_fingerprint": self.fingerprint, "checkpoints": kept[:KEEP]},
                          sort_keys=True)
        self._good = entry
        names = {c["restart"] for c in kept[:KEEP]}
        for old in self.directory.glob("restart.*.lmp*"):
            if old.name not in names:
                old.unlink()
