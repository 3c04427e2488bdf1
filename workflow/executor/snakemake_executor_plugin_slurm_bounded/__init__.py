"""snakemake-executor-plugin-slurm 2.8 with a bounded wait for jobs that vanish from the queue.

The plugin reports a job that its status query does not list as still active, for ever: it
assumes the job "did not make it into slurmdbd yet". Without accounting the status comes from
squeue, and a job leaves squeue MinJobAge seconds after it ended, or at once when the
controller restarts without its saved state; snakemake then waits without end (issue 11).

This executor (`executor: slurm-bounded`, settings `--slurm-bounded-*`, the plugin's own plus
`vanished-after`) is the plugin unchanged except for two things. First, a step after each
status check: a job the plugin still calls active but that squeue has not listed for
`vanished_after` seconds is decided from its outputs, all present: success (it finished
unseen); otherwise the job fails, naming its SLURM job id, its log and the reason. The rule then fails (and is resubmitted by
`retries`; the driver resumes its checkpoint) instead of hanging.

Second, each job's command line names this Python quoted, and the job runs its rules through
the jobstep executor beside this one (`slurm-bounded-jobstep`), which quotes it too. The
executor interface puts `sys.executable` there bare, so a project under a folder with a space
in its name ran `/path/with space/.venv/bin/python` as two words in every job (exit 127, an
empty log). Array jobs (`--slurm-bounded-array-jobs`) are refused: their tasks would be handed
to the plugin's own jobstep executor under its option names.

Found by snakemake because bootstrap.sh puts this folder on the venv's path (a .pth file).
"""
import asyncio
import os
import shlex
import time
from dataclasses import dataclass, field

from snakemake_interface_common.exceptions import WorkflowError

from snakemake_executor_plugin_slurm import Executor as SlurmExecutor
from snakemake_executor_plugin_slurm import ExecutorSettings as SlurmExecutorSettings
from snakemake_executor_plugin_slurm import common_settings  # noqa: F401  (the plugin's own)

# Longer than a status poll can take to list a just-submitted job, shorter than a user waits.
VANISHED_AFTER_S = 300


@dataclass
class ExecutorSettings(SlurmExecutorSettings):
    vanished_after: int = field(
        default=VANISHED_AFTER_S,
        metadata={"help": "Seconds a submitted job may be missing from squeue (neither pending, "
                          "running nor finished) before it is decided: success if all its "
                          "outputs exist, else a failure naming the job. Bounds the wait for a "
                          f"job lost by the controller (default {VANISHED_AFTER_S})."})


class VanishedJobs:
    """When each active job was last seen missing from the queue, and the decision once it has
    been missing for `vanished_after` seconds. Pure bookkeeping (tested without SLURM)."""

    def __init__(self, vanished_after: float):
        if not vanished_after > 0:
            raise ValueError(f"vanished_after must be > 0 seconds, got {vanished_after!r}")
        self.vanished_after = float(vanished_after)
        self._missing_since = {}   # job id -> first time seen missing

    def decide(self, job_id: str, listed: bool, outputs_present: bool, now: float) -> str:
        """'wait' (still active, or not missing long enough), 'finished' or 'vanished'."""
        if listed:
            self._missing_since.pop(job_id, None)
            return "wait"
        since = self._missing_since.setdefault(job_id, now)
        if now - since < self.vanished_after:
            return "wait"
        del self._missing_since[job_id]
        return "finished" if outputs_present else "vanished"

    def missing_for(self, job_id: str, now: float) -> float:
        return now - self._missing_since.get(job_id, now)


async def listed_job_ids(run_uuid: str):
    """The ids squeue lists (any state) for this workflow run's jobs; None if squeue failed
    (a controller that does not answer says nothing about the jobs)."""
    process = await asyncio.create_subprocess_exec(
        "squeue", "--noheader", "--states=all", "--format=%i", "--name", run_uuid,
        stdout=asyncio.subprocess.PIPE, stderr=asyncio.subprocess.DEVNULL)
    out, _ = await process.communicate()
    if process.returncode != 0:
        return None
    return {line.strip() for line in out.decode().split() if line.strip()}


def _listed(job_id: str, listed: set) -> bool:
    # array tasks are listed as <jobid>_<task>; the plugin tracks either form
    return job_id in listed or job_id.split("_", 1)[0] in listed


def jobstep_args(plugin_args: str) -> str:
    """The plugin's arguments for a job's inner snakemake, naming the jobstep executor of this
    folder (and its option prefix) instead of the plugin's."""
    return plugin_args.replace("slurm-jobstep", "slurm-bounded-jobstep")


def _outputs_present(job) -> bool:
    outputs = [str(f) for f in job.output]
    return bool(outputs) and all(os.path.exists(f) for f in outputs)


class Executor(SlurmExecutor):
    def __post_init__(self, *args, **kwargs):
        super().__post_init__(*args, **kwargs)
        self.vanished = VanishedJobs(self.workflow.executor_settings.vanished_after)
        if self.array_jobs:
            raise WorkflowError(
                "executor slurm-bounded: --slurm-bounded-array-jobs is not supported (allowed: "
                "unset); the profile groups short runs into one job instead (group-components)")

    def get_python_executable(self):
        # the only word of the job's command line that the interface does not quote
        return shlex.quote(super().get_python_executable())

    def additional_general_args(self):
        return jobstep_args(super().additional_general_args())

    async def check_active_jobs(self, active_jobs):
        still_active = [j async for j in super().check_active_jobs(active_jobs)]
        if not still_active:
            return
        listed = await listed_job_ids(self.run_uuid)
        now = time.monotonic()
        for j in still_active:
            if listed is None:
                yield j
                continue
            decision = self.vanished.decide(j.external_jobid, _listed(j.external_jobid, listed),
                                            _outputs_present(j.job), now)
            if decision == "wait":
                yield j
            elif decision == "finished":
                self.logger.warning(
                    f"SLURM job {j.external_jobid} left squeue unseen; its outputs are all "
                    "there: taken as finished")
                self.report_job_success(j)
            else:
                log = j.aux.get("slurm_logfile")
                self.report_job_error(
                    j, msg=(f"SLURM job {j.external_jobid} vanished: squeue has not listed it "
                            f"for {self.vanished.vanished_after:g} s and its outputs are "
                            f"missing (a controller restart that lost its state, or a job "
                            f"purged before its end was seen). SLURM log: {log}. "),
                    aux_logs=[str(log)] if log else [])
