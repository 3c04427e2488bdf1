"""The job-step side of the `slurm-bounded` executor: snakemake-executor-plugin-slurm-jobstep
with this Python quoted in each step's command line.

Inside a SLURM job, snakemake runs each rule through the jobstep executor, which names
`sys.executable` bare in the srun command, as the submitting side does in the sbatch one. A
project under a folder with a space in its name then ran `/path/with space/.venv/bin/python`
as two words ("/path/with: not found"). The `slurm-bounded` executor hands its jobs to this one
(`--executor slurm-bounded-jobstep`); nothing else differs from the plugin.
"""
import shlex

from snakemake_executor_plugin_slurm_jobstep import Executor as JobstepExecutor
from snakemake_executor_plugin_slurm_jobstep import ExecutorSettings  # noqa: F401  (the plugin's)
from snakemake_executor_plugin_slurm_jobstep import common_settings  # noqa: F401  (the plugin's)


class Executor(JobstepExecutor):
    def get_python_executable(self):
        return shlex.quote(super().get_python_executable())
