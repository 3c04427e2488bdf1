"""run.json of a run folder, and whether a run already in the folder is this command's run.

    record = RunRecord(out, settings, comm, plugin_changed="refuse", say=print)
    previous = record.check_existing(plugin, fingerprint)   # None: nothing (left) to resume
    record.write("running", contact, fingerprint, plugin_sha256)

A run in the folder is checked against this command by both its records, run.json and the
settings in checkpoint/state.json (either may be gone): other settings are refused; another
plugin build or other numbers from physics/ make it "made otherwise", refused or, with
plugin_changed "restart", forgotten (checkpoint, then run.json) and started over.
"""

from __future__ import annotations

import os
import platform
import shutil
import importlib.util
from pathlib import Path

from driver.checkpoint import STATE_FILE
from driver.rank0 import on_rank0
from driver.settings import RunSettings
from physics.contracts import DEFAULT_DUMP_FORMAT, read_json, write_json_atomic


def scheduler_job() -> dict:
    """The batch job this process runs in (SLURM's environment), "none" outside one."""
    job = os.environ.get("SLURM_JOB_ID")
    return {"scheduler": "slurm" if job else "none", "job_id": job or "none",
            "job_name": os.environ.get("SLURM_JOB_NAME", "none") if job else "none"}


# settings added after runs were recorded without them: such a record was made with this value
ADDED_SETTINGS = {"dump_format": DEFAULT_DUMP_FORMAT}


def settings_differences(recorded: dict, settings: dict) -> str:
    """'name: a there, b here' for each setting that differs ('' when none does)."""
    recorded = {**ADDED_SETTINGS, **recorded}
    differs = {k: (recorded.get(k), v) for k, v in settings.items() if recorded.get(k) != v}
    return ", ".join(f"{k}: {a!r} there, {b!r} here" for k, (a, b) in differs.items())


def extends(recorded: dict, settings: dict) -> bool:
    """Whether `settings` are the recorded run's carried further: a larger tau_end and the same
    dumps plus, perhaps, some beyond the recorded tau_end; every other setting equal. Such a run
    resumes from the recorded run's last checkpoint before its end."""
    old, new = recorded.get("tau_end"), settings.get("tau_end")
    if old is None or new is None or not new > old:
        return False
    old_dumps, new_dumps = list(recorded.get("dump_tau") or []), list(settings["dump_tau"])
    if new_dumps[:len(old_dumps)] != old_dumps or min(new_dumps[len(old_dumps):],
                                                      default=new) <= old:
        return False
    others = {k: v for k, v in settings.items() if k not in ("tau_end", "dump_tau")}
    return not settings_differences(recorded, others)


def refused_differences(recorded: dict, settings: dict) -> str:
    """settings_differences, or '' when `settings` extend the recorded run (extends())."""
    return "" if extends(recorded, settings) else settings_differences(recorded, settings)


def versions() -> dict:
    out = {"python": platform.python_version()}
    for package in ("lammps", "numpy", "mpi4py"):
        out[package] = installed_version(package)
    return out


def installed_version(package: str) -> str | None:
    """The installed distribution's version, as importlib.metadata.version gives it, read from
    the <package>-<version>.dist-info folder beside the package (importing importlib.metadata
    costs ~50 ms of every run's start-up); importlib.metadata where there is no such folder."""
    spec = importlib.util.find_spec(package)
    if spec is not None and spec.origin is not None:
        site = Path(spec.origin).resolve().parent.parent
        found = sorted(site.glob(f"{package}-*.dist-info"))
        if len(found) == 1:
            return found[0].name[len(package) + 1:-len(".dist-info")]
    from importlib import metadata
    try:
        return metadata.version(package)
    except metadata.PackageNotFoundError:
        return None


class RunRecord:
    """run.json of the folder `out` and the checks of the run already there. check_existing,
    made_otherwise and write are collective over `comm` (rank 0 reads and writes)."""

    def __init__(self, out: Path, settings: RunSettings, comm, plugin_changed: str, say):
        self.out = Path(out)
        self.settings = settings
        self.comm = comm
        self.is_root = comm.Get_rank() == 0
        self.plugin_changed = plugin_changed
        self.say = say
        self.extending = False      # check_existing found the run there carried further

    def check_existing(self, plugin: Path, fingerprint: str) -> dict | None:
        """run.json of the run in the folder when it is this command's run, None when there
        is none or it was made otherwise and forgotten; a ValueError when it is refused."""
        from driver.plugin import recorded_fingerprint
        previous, checkpointed = on_rank0(self.comm, self._read_records)
        if previous is None and checkpointed is None:
            return None
        mine = self.settings.to_dict()
        # both records are checked: run.json may be gone, and state.json carries the settings
        # the checkpoint was made with (else a resume under other settings makes a hybrid run)
        for where, record in (("run.json", previous), (f"checkpoint/{STATE_FILE}", checkpointed)):
            text = refused_differences(record, mine) if record is not None else ""
            if text:
                raise ValueError(f"{self.out} holds a run with other settings ({where}: {text}); "
                                 f"use another --out or delete it (only a larger tau_end, with "
                                 f"dumps added beyond the old one, carries a run further)")
        self.extending = any(record is not None and extends(record, mine)
                             for record in (previous, checkpointed))
        if self.extending and previous is not None and previous.get("status") == "complete":
            self._check_extensible(previous)
        made_by = recorded_fingerprint(previous if previous is not None else checkpointed, plugin)
        if made_by != fingerprint:
            what = (f"plugin fingerprint {made_by[:12]}…" if made_by else "no plugin fingerprint")
            return self.made_otherwise(
                "another build of the plugin", what,
                f"{what}; {plugin} is {fingerprint[:12]}…: its trajectory is not this "
                f"plugin's")
        # the numbers the run took from physics/ (box length, Enskog rate, t_c, dt): an edit of
        # a formula that changes one makes it another run, as another plugin build does
        # (a key an older driver did not record is not judged)
        changed = "" if previous is None else settings_differences(
            previous, {k: v for k, v in self.settings.derived().items() if k in previous})
        if changed:
            return self.made_otherwise("other numbers from physics/", changed, changed)
        return previous

    def _check_extensible(self, previous: dict) -> None:
        """A complete run is carried further only when tau_end ended it (not a stall, t_end or
        E_end, which would end it again at once)."""
        reached, old_end = previous.get("tau_reached"), previous["tau_end"]
        if reached is None or reached < old_end - 1.0 / self.settings.N:
            raise ValueError(f"{self.out} holds a run that ended at tau = {reached} before its "
                             f"tau_end = {old_end} ({previous.get('stop_reason')}): a larger "
                             f"tau_end would not carry it further; use another --out")

    def made_otherwise(self, made_with: str, said: str, refused: str) -> None:
        """A run in the folder made with another plugin build or other physics numbers:
        refused (plugin_changed "refuse"), or forgotten and started over ("restart")."""
        if self.plugin_changed == "refuse":
            raise ValueError(f"{self.out} holds a run made with {made_with} ({refused}). Use "
                             f"another --out, or --plugin-changed restart to start it over")
        self.say(f"{self.out}: made with {made_with} ({said}): starting it over")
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

    def write(self, status: str, contact: dict, fingerprint: str, plugin_sha256: str,
              summary: dict | None = None) -> None:
        """run.json: the settings, derived values, the pair style's contact constants, status,
        provenance and (when complete) the summary (rank 0; the others do nothing)."""
        if not self.is_root:
            return
        s = self.settings
        # ranks: the MPI world size measured here (the driver refuses to run on another count
        # than --ranks); the job of the session that wrote this file
        data = {**s.to_dict(), **s.derived(), **contact, "status": status,
                "ranks": self.comm.Get_size(), "plugin_fingerprint": fingerprint,
                "plugin_sha256": plugin_sha256,
                "versions": versions(), **scheduler_job()}
        if summary:
            data.update(summary)
        write_json_atomic(self.out / "run.json", data, sort_keys=True)
