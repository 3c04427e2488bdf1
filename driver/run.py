"""The run of the freely cooling gas: LAMMPS from stop to stop, then record, dump, checkpoint.

    run = CoolingRun(settings, out="results/ref_N400").compute()
    run.status            # "complete", "interrupted" (stop_after_chunks) or "already complete"

The clocks and the rescaling run inside LAMMPS (fix ihs/rescale, plugins/): each chunk runs the
steps predicted (from the smoothed collision rate) to reach the next target in τ (the next
record, the next dump or tau_end, or t_end in real time); every chunk end records one row and
rescales all velocities by the factor of the rescaling rule. The fix ends a LAMMPS run at each
dump τ, at the end, at the chunk end of a checkpoint and when a progress line is due; the driver
then writes the rows to timeseries.csv, the dumps, the checkpoint and the progress line. Files
(ARCHITECTURE.md): run.json, timeseries.csv, dumps/frames.csv, dumps/tau_<tau:08.2f>.dump (named
by the target τ; the realised τ is in frames.csv), checkpoint/. Only rank 0 writes Python-side
files.

Resuming: the same command finds RUN/checkpoint/state.json, reads the restart file (which holds
the fix's clocks), truncates the tables to their length at that checkpoint and continues; on the
same rank count the files end bitwise identical to an uninterrupted run (both paths make the
same write_restart calls and set-ups at the same steps, and atoms are never sorted).
The checkpoint is verified before LAMMPS reads it, and its recorded settings (with run.json's,
when there is one) must be this command's (driver/checkpoint.py).

One driver per folder: rank 0 holds an flock on RUN/.lock for the whole run (driver/run_lock.py);
a second driver is refused naming the holder, or waits with lock_wait (--wait-lock).
"""

from __future__ import annotations

import math
import os
import platform
import shutil
import sys
import time
from importlib import metadata
from pathlib import Path

import numpy as np

from driver.checkpoint import STATE_FILE, Checkpoint, read_json, write_json_atomic
from driver.plugin import PLUGIN_CHANGED
from driver.rank0 import on_rank0
from driver.run_lock import LOCK_FILE, RunLock
from driver.rescaling import FINISHED, FIX_COLUMNS, KAPPA_MEAN_FROM_TAU, STALL_RATIO
from driver.settings import RunSettings

TIMESERIES_COLUMNS = ("step", "t_sim", "t", "tau", "omega", "E", "lambda", "kappa",
                      "collisions", "dissipated")
FRAME_COLUMNS = ("file", "step", "tau", "t", "lambda", "E")
# The rescaling holds the measured collision rate, but its estimate starts from Enskog's, which
# is off in a dense gas: the realised κ is 1.6x the set one over τ 1–3 at φ = 0.75 and settles
# within ~10 τ (1.0 over τ 10–20). A run whose mean is this far off did not get the accuracy
# asked for (in practice: a short run of a dense gas).
KAPPA_REALISED_WARN = 0.2


class RunRefused(ValueError):
    """LAMMPS (the pair style) refused the settings at set-up, before any time step."""


class RunWriteError(RuntimeError):
    """A file of the run could not be written (disk full, ...); the checkpoint stays."""


# where the run's clocks are kept (state.json says so: an older driver's are not in its restart)
CLOCKS = "restart file: fix ihs/rescale"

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


def scheduler_job() -> dict:
    """The batch job this process runs in (SLURM's environment), "none" outside one."""
    job = os.environ.get("SLURM_JOB_ID")
    return {"scheduler": "slurm" if job else "none", "job_id": job or "none",
            "job_name": os.environ.get("SLURM_JOB_NAME", "none") if job else "none"}


def settings_differences(recorded: dict, settings: dict) -> str:
    """'name: a there, b here' for each setting that differs ('' when none does)."""
    differs = {k: (recorded.get(k), v) for k, v in settings.items() if recorded.get(k) != v}
    return ", ".join(f"{k}: {a!r} there, {b!r} here" for k, (a, b) in differs.items())


def dump_name(tau: float) -> str:
    return f"tau_{tau:08.2f}.dump"


def _g(x: float) -> str:
    return format(float(x), ".17g")


class CoolingRun:
    """Runs (or resumes) one freely cooling gas into the folder `out`."""

    def __init__(self, settings: RunSettings, out, comm=None, progress_seconds: float = 5.0,
                 stop_after_chunks: int | None = None, plugin=None, progress_stream=None,
                 plugin_changed: str = "refuse", lock_wait: float = 0.0):
        if comm is None:
            from mpi4py import MPI
            comm = MPI.COMM_WORLD
        if stop_after_chunks is not None and stop_after_chunks < 1:
            raise ValueError(f"stop_after_chunks must be >= 1 or None, got {stop_after_chunks!r}")
        if not progress_seconds > 0:
            raise ValueError(f"progress_seconds must be > 0, got {progress_seconds!r}")
        if plugin_changed not in PLUGIN_CHANGED:
            raise ValueError(f"plugin_changed must be one of {PLUGIN_CHANGED}, "
                             f"got {plugin_changed!r}")
        self.plugin_changed = plugin_changed
        if not (isinstance(lock_wait, (int, float)) and lock_wait >= 0):
            raise ValueError(f"lock_wait must be a number of seconds >= 0, got {lock_wait!r}")
        self.lock_wait = float(lock_wait)
        self.settings = settings
        # rank 0 judges the folder (it is the one that writes it), every rank gets its answer
        self.out = on_rank0(comm, lambda: check_out(out))
        self.comm = comm
        self.is_root = comm.Get_rank() == 0
        self.progress_seconds = float(progress_seconds)
        self.stop_after_chunks = stop_after_chunks
        self.plugin = plugin
        self.progress_stream = progress_stream if progress_stream is not None else sys.stderr
        self.status = None

    # --- public -------------------------------------------------------------------------------
    def compute(self) -> "CoolingRun":
        # one driver per folder for the whole run: two would interleave their rows (seen: NUL
        # bytes, torn rows, "complete" twice); taken before anything in the folder is read
        lock = RunLock(self.out, self.lock_wait, say=self._say)
        on_rank0(self.comm, lambda: lock.acquire() and None)
        try:
            return self._compute_locked()
        except OSError as error:
            # e.g. a full disk met by a table row or a dump (a checkpoint is verified apart):
            # the rows after the last checkpoint are cut on resume, the dumps rewritten
            raise RunWriteError(
                f"{self.out}: a file of the run could not be written ({error}); the last "
                f"checkpoint is kept: free some space (if the disk is full) and run the same "
                f"command to resume") from None
        finally:
            if self.is_root:        # local: an error on one rank must not wait for the others
                lock.release()

    def _compute_locked(self) -> "CoolingRun":
        wall0 = time.perf_counter()
        previous = self._check_existing()
        if previous is not None and previous.get("status") == "complete":
            self.status = "already complete"
            self._say(f"{self.out}: run already complete, nothing to do")
            return self
        state = self._open_checkpoint().load()
        if state is not None and state.get("clocks") != CLOCKS and int(state["chunk"]) > 0:
            # a checkpoint of the driver that kept λ, t and τ in Python: its restart file does
            # not hold them (fix ihs/rescale would start them again mid-run)
            self._made_otherwise(
                "the driver that kept the clocks in Python (its checkpoint's restart file does "
                "not hold them)", "an older driver's checkpoint",
                f"checkpoint/{STATE_FILE} has no clocks in its restart file")
            state = self._open_checkpoint().load()
        self._prepare_folder(resume=state is not None)
        from driver.scene import CoolingGasScene
        if state is None:
            try:
                self.scene = CoolingGasScene(self.settings, self.out / "log.lammps", self.comm,
                                             plugin=self._plugin_file)
                # the pair style checks its coefficients and the time step at this set-up
                self.scene.setup()
            except Exception as error:
                if isinstance(error, ValueError):
                    raise
                # nothing is written yet, so the corrected command starts cleanly
                raise RunRefused(f"LAMMPS refused the settings before any time step: "
                                 f"{str(error).strip()}") from None
            self._read_contact()
            self._write_run_json("running")
            self._start_fresh()
        else:
            self.scene = CoolingGasScene(self.settings, self.out / "log.lammps", self.comm,
                                         restart=self.checkpoint.restart_file(state),
                                         plugin=self._plugin_file)
            self._resume(state)
            self._read_contact()
            self._say(f"{self.out}: resumed at chunk {self.chunk}, tau = {self.tau:.4g}")
        try:
            self._loop(wall0)
        finally:
            self._close_tables()
            self.scene.close()
        return self

    def _open_checkpoint(self) -> Checkpoint:
        self.checkpoint = Checkpoint(self.out / "checkpoint", self.comm,
                                     settings=self.settings.to_dict(), plugin=self._plugin_file,
                                     fingerprint=self._fingerprint, say=self._say)
        return self.checkpoint

    # the fix's values (driver.rescaling.FIX_VECTOR), read after each LAMMPS run
    @property
    def tau(self) -> float:
        return self.values["tau"]

    @property
    def chunk(self) -> int:
        return int(self.values["chunks"])

    @property
    def energy(self) -> float:
        return self.values["E"]

    # --- set-up -------------------------------------------------------------------------------
    def _check_existing(self) -> dict | None:
        from driver.plugin import PluginError, plugin_fingerprint, plugin_path, \
            plugin_file_sha256, recorded_fingerprint
        try:
            plugin = self._plugin_file = plugin_path(self.plugin)   # the file the scene loads
        except PluginError as error:
            raise RunRefused(str(error)) from None
        # the physics fingerprint (a comment edit keeps it); the file's bytes for provenance
        def identify():
            sha = plugin_file_sha256(plugin)
            return plugin_fingerprint(plugin, sha), sha
        self._fingerprint, self._plugin_sha256 = on_rank0(self.comm, identify)
        previous, checkpointed = on_rank0(self.comm, self._read_records)
        if previous is None and checkpointed is None:
            return None
        mine = self.settings.to_dict()
        # both records are checked: run.json may be gone, and state.json carries the settings
        # the checkpoint was made with (else a resume under other settings makes a hybrid run)
        for where, record in (("run.json", previous), (f"checkpoint/{STATE_FILE}", checkpointed)):
            text = settings_differences(record, mine) if record is not None else ""
            if text:
                raise ValueError(f"{self.out} holds a run with other settings ({where}: {text}); "
                                 f"use another --out or delete it")
        made_by = recorded_fingerprint(previous if previous is not None else checkpointed, plugin)
        if made_by != self._fingerprint:
            what = (f"plugin fingerprint {made_by[:12]}…" if made_by else "no plugin fingerprint")
            return self._made_otherwise(
                "another build of the plugin", what,
                f"{what}; {plugin} is {self._fingerprint[:12]}…: its trajectory is not this "
                f"plugin's")
        # the numbers the run took from physics/ (box length, Enskog rate, t_c, dt): an edit of
        # a formula that changes one makes it another run, as another plugin build does
        # (a key an older driver did not record is not judged)
        changed = "" if previous is None else settings_differences(
            previous, {k: v for k, v in self.settings.derived().items() if k in previous})
        if changed:
            return self._made_otherwise("other numbers from physics/", changed, changed)
        return previous

    def _made_otherwise(self, made_with: str, said: str, refused: str) -> None:
        """A run in the folder made with another plugin build or other physics numbers:
        refused (plugin_changed "refuse"), or forgotten and started over ("restart")."""
        if self.plugin_changed == "refuse":
            raise ValueError(f"{self.out} holds a run made with {made_with} ({refused}). Use "
                             f"another --out, or --plugin-changed restart to start it over")
        self._say(f"{self.out}: made with {made_with} ({said}): starting it over")
        self._discard_run()
        return None

    def _read_records(self) -> tuple[dict | None, dict | None]:
        """run.json and the settings recorded in checkpoint/state.json (each None if absent),
        with an error naming the file and what to do when one is unreadable."""
        try:
            previous = read_json(self.out / "run.json")
        except ValueError as error:
            raise ValueError(f"{error}: delete it to resume from the checkpoint (whose own "
                             f"record of the settings is checked), or use another --out") from None
        try:
            state = read_json(self.out / "checkpoint" / STATE_FILE)
        except ValueError as error:
            raise ValueError(f"{error}: delete {self.out / 'checkpoint'} to start the run "
                             f"over, or use another --out") from None
        if state is None:
            return previous, None
        if "settings" not in state:           # a driver before state.json format 2
            if previous is None:
                raise ValueError(f"{self.out / 'checkpoint' / STATE_FILE} records no settings "
                                 f"(older driver) and run.json is gone: nothing to check a "
                                 f"resume against; delete {self.out / 'checkpoint'} to start "
                                 f"the run over")
            return previous, None
        return previous, {**state["settings"],
                          "plugin_fingerprint": state.get("plugin_fingerprint")}

    def _discard_run(self) -> None:
        """Forget a run: its checkpoint first (a checkpoint without run.json would be resumed
        unchecked), then run.json; the tables and dumps are truncated by the fresh start. On
        rank 0, its error raised on every rank."""
        def discard():
            if (self.out / "checkpoint").exists():
                shutil.rmtree(self.out / "checkpoint")
            (self.out / "run.json").unlink(missing_ok=True)
        on_rank0(self.comm, discard)

    def _prepare_folder(self, resume: bool) -> None:
        if self.is_root:
            (self.out / "dumps").mkdir(parents=True, exist_ok=True)
            if not resume:
                for name in ("timeseries.csv", "dumps/frames.csv", "log.lammps"):
                    (self.out / name).unlink(missing_ok=True)
                for old in (self.out / "dumps").glob("tau_*.dump"):
                    old.unlink()
        self.comm.Barrier()

    def _start_fresh(self) -> None:
        # the fix started its clocks at the set-up: E_sim of the initial state, λ = 1
        self.values = self.scene.fix_values()
        self.dump_index = 0
        self.last_checkpoint_chunk = -1
        self._open_tables(truncate_to=None)
        v = self.values
        self._write_row((0, 0.0, 0.0, math.nan, v["E"], v["log_lambda"], math.nan, 0.0))
        self._write_due_dumps()
        self._save_checkpoint()

    def _resume(self, state: dict) -> None:
        self.dump_index = int(state["dump_index"])
        if self.scene.step != int(state["step"]):
            raise RuntimeError(f"restart file is at step {self.scene.step}, driver state at "
                               f"{state['step']}: the checkpoint is inconsistent")
        if int(state["ranks"]) != self.comm.Get_size():
            self._say(f"warning: resuming on {self.comm.Get_size()} ranks a run checkpointed on "
                      f"{state['ranks']}: results will not be bitwise those of one session")
        self._open_tables(truncate_to=(state["timeseries_bytes"], state["frames_bytes"]))
        self.scene.setup()
        self.values = self.scene.fix_values()
        if self.chunk != int(state["chunk"]):
            raise RuntimeError(f"restart file is at chunk {self.chunk}, driver state at "
                               f"{state['chunk']}: the checkpoint is inconsistent")
        self.last_checkpoint_chunk = self.chunk

    # --- the loop -----------------------------------------------------------------------------
    def _loop(self, wall0: float) -> None:
        s = self.settings
        self._progress_wall = time.perf_counter()
        self._session = (time.perf_counter(), self.tau)
        first_chunk = self.chunk
        while not self._finished():
            halt = (self.chunk // s.checkpoint_every + 1) * s.checkpoint_every
            if self.stop_after_chunks is not None:
                halt = min(halt, first_chunk + self.stop_after_chunks)
            self.scene.run_to_stop(halt_chunk=halt, halt_seconds=max(
                0.0, self.progress_seconds - (time.perf_counter() - self._progress_wall)))
            self.values = self.scene.fix_values()
            for row in self.scene.take_rows():
                self._write_row(row)
            self._write_due_dumps()
            if self.chunk % s.checkpoint_every == 0 and self.last_checkpoint_chunk != self.chunk:
                self._save_checkpoint()
            self._progress()
            if (self.stop_after_chunks is not None
                    and self.chunk - first_chunk >= self.stop_after_chunks):
                self._flush_tables()
                self.status = "interrupted"
                self._say(f"{self.out}: stopped after {self.chunk - first_chunk} chunks "
                          f"(stop_after_chunks), tau = {self.tau:.4g}")
                return
        if self.last_checkpoint_chunk != self.chunk:
            self._save_checkpoint()
        self._flush_tables()
        self.status = "complete"
        wall = time.perf_counter() - wall0
        v = self.values
        kappa_mean = v["kappa_realised_mean"]
        summary = {"tau_reached": self.tau, "t_reached": v["t"],
                   "E_reached": self.energy, "lambda_reached": v["lambda"],
                   "steps": self.scene.step, "chunks": self.chunk,
                   "kappa_realised_mean": kappa_mean, "wall_seconds_last_session": wall,
                   "stop_reason": self._stop_reason()}
        if FINISHED[int(v["finished"])] == "stalled":
            self._say(f"{self.out}: {summary['stop_reason']}")
        self.scene.log(f"driver: complete at tau = {self.tau:.6g}, realised kappa "
                       f"(mean over tau > {KAPPA_MEAN_FROM_TAU}) = {kappa_mean:.6g}")
        self._write_run_json("complete", summary)
        self._say(f"{self.out}: complete, tau = {self.tau:.6g}, t = {v['t']:.6g}, "
                  f"E = {self.energy:.4g}, realised kappa = {kappa_mean:.4g}, "
                  f"wall {wall:.1f} s")
        if abs(kappa_mean / s.kappa - 1.0) > KAPPA_REALISED_WARN:
            self._say(f"warning: the realised kappa {kappa_mean:.4g} is {kappa_mean / s.kappa:.2f}x "
                      f"the set kappa = {s.kappa}: the rescaling starts from Enskog's collision "
                      f"rate, which is off at phi = {s.phi}, and corrects it over ~10 collisions "
                      f"per particle; the early part of this run is softer (or stiffer) than "
                      f"asked for")

    def _finished(self) -> bool:
        """fix ihs/rescale decided (tau_end, t_end, E_end, or the stall rule below)."""
        return FINISHED[int(self.values["finished"])] is not None

    def _stop_reason(self) -> str:
        # the stall rule (in the fix, with STALL_RATIO from driver/rescaling.py): the gas's
        # omega/sqrt(E), smoothed over ~2 collisions per particle, fell below STALL_RATIO of
        # Enskog's at T0
        if FINISHED[int(self.values["finished"])] == "stalled":
            return (f"stalled at tau = {self.tau:.6g}: the gas stopped colliding "
                    f"(omega/sqrt(E) fell below {STALL_RATIO:g} of its initial value; "
                    f"the energy is in a collision-free flow)")
        return "reached the stop criterion"

    @property
    def _tolerance(self) -> float:
        # τ moves in steps of 2/N: a target is reached within half a collision's worth
        return 1.0 / self.settings.N

    # --- outputs ------------------------------------------------------------------------------
    def _open_tables(self, truncate_to) -> None:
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

    def _flush_tables(self) -> None:
        if self._tables:
            for f in self._tables:
                f.flush()
                os.fsync(f.fileno())

    def _close_tables(self) -> None:
        if self._tables:
            for f in self._tables:
                f.close()
            self._tables = None

    def _table_sizes(self) -> tuple[int, int]:
        if not self._tables:
            return (0, 0)
        self._flush_tables()
        return tuple(f.tell() for f in self._tables)

    def _write_row(self, row) -> None:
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

    def _write_due_dumps(self) -> None:
        # the fix ended the run at the chunk end that reached the dump's τ (its dump index)
        dumps = self.settings.dump_tau
        while self.dump_index < int(self.values["dump_index"]):
            self._write_dump(dumps[self.dump_index])
            self.dump_index += 1

    def _write_dump(self, target_tau: float) -> None:
        x, v = self.scene.gather()       # collective
        if not self.is_root:
            return
        s, values = self.settings, self.values
        # the velocities as rescaled at that chunk end, with the λ they were rescaled to
        v = v * math.exp(-values["log_lambda"])
        name = dump_name(target_tau)
        path = self.out / "dumps" / name
        tmp = path.with_name(name + ".tmp")
        L = _g(s.box_length)
        ids = np.arange(1, s.N + 1)
        with open(tmp, "w") as f:
            f.write(f"ITEM: TIMESTEP\n{self.scene.step}\nITEM: NUMBER OF ATOMS\n{s.N}\n"
                    f"ITEM: BOX BOUNDS pp pp pp\n0 {L}\n0 {L}\n-0.5 0.5\n"
                    f"ITEM: ATOMS id type x y z vx vy vz\n")
            data = np.column_stack([ids, np.ones(s.N), x, v])
            np.savetxt(f, data, fmt=["%d", "%d"] + ["%.17g"] * 6)
        os.replace(tmp, path)
        row = (name, str(self.scene.step), _g(self.tau), _g(values["t"]),
               _g(values["lambda"]), _g(self.energy))
        self._tables[1].write(",".join(row) + "\n")

    def _state(self) -> dict:
        sizes = self._table_sizes()
        sizes = self.comm.bcast(sizes, root=0)
        # the clocks are the fix's, in the restart file; these are the driver's own
        return {"chunk": self.chunk, "step": self.scene.step, "dump_index": self.dump_index,
                "clocks": CLOCKS,
                "timeseries_bytes": sizes[0], "frames_bytes": sizes[1],
                "ranks": self.comm.Get_size(), "tau": self.tau, "t": self.values["t"]}

    def _save_checkpoint(self) -> None:
        self.checkpoint.save(self.scene, self._state())
        self.last_checkpoint_chunk = self.chunk
        # Leave LAMMPS as a resumed run finds it: forces of a set-up at this step (the fix
        # takes its bases there), as after read_restart
        self.scene.setup()

    def _read_contact(self) -> None:
        """The spring and dashpot the plugin integrates and the mean restitution (and scatter)
        of its discrete collision, as the pair style publishes them: one formula, the plugin's,
        and the calibrated damping when calibrated."""
        self._contact = self.scene.contact()

    def _write_run_json(self, status: str, summary: dict | None = None) -> None:
        if not self.is_root:
            return
        s = self.settings
        # ranks: the MPI world size measured here (the driver refuses to run on another count
        # than --ranks); the job of the session that wrote this file
        data = {**s.to_dict(), **s.derived(), **self._contact, "status": status,
                "ranks": self.comm.Get_size(), "plugin_fingerprint": self._fingerprint,
                "plugin_sha256": self._plugin_sha256,
                "versions": _versions(), **scheduler_job()}
        if summary:
            data.update(summary)
        write_json_atomic(self.out / "run.json", data)

    # --- progress -----------------------------------------------------------------------------
    def _say(self, text: str) -> None:
        if self.is_root:
            print(text, file=self.progress_stream, flush=True)

    def _progress(self) -> None:
        now = time.perf_counter()
        # rank 0's clock decides, so that every rank issues the same LAMMPS commands
        if not self.comm.bcast(now - self._progress_wall >= self.progress_seconds, root=0):
            return
        self._progress_wall = now
        s, v = self.settings, self.values
        wall0, tau0 = self._session
        rate = (self.tau - tau0) / max(now - wall0, 1e-9)
        eta = ""
        if s.tau_end is not None and rate > 0:
            eta = f", ETA {(s.tau_end - self.tau) / rate:.0f} s"
        line = (f"tau {self.tau:.2f}, t {v['t']:.4g}, E_real {self.energy:.3e}, "
                f"lambda {v['lambda']:.4g}, kappa {v['kappa']:.4f} (set {s.kappa}), "
                f"step {self.scene.step}{eta}")
        self.scene.log(f"driver: {line}")
        self._say(f"[driver] {line}")
        self._flush_tables()


def _versions() -> dict:
    out = {"python": platform.python_version()}
    for package in ("lammps", "numpy", "mpi4py"):
        try:
            out[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            out[package] = None
    return out
