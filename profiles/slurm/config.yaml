# SLURM profile (snakemake-executor-plugin-slurm 2.8), a guide in docs/cluster.md:
#   .venv/bin/snakemake --profile profiles/slurm --configfile config/paper.yaml
# Needs a shared filesystem with the project and its .venv on the compute nodes. Works on a
# cluster without accounting (no slurmdbd) as it is; tested end to end on a single-node SLURM
# 22.05 (scripts/slurm_cluster.sh, tests/test_slurm.py).
# The executor is the slurm plugin plus a bounded wait for a job that vanished from the queue
# (workflow/executor/; its settings are the plugin's, spelled slurm-bounded-*).
executor: slurm-bounded
jobs: 100                  # jobs queued at once
latency-wait: 60           # shared filesystems lag
rerun-incomplete: true     # a killed run is resubmitted; the driver resumes its checkpoint
keep-going: true
printshellcmds: true
show-failed-logs: true     # a failed job prints its rule log; the SLURM log path is printed too
retries: 1                 # one resubmission (e.g. hitting the wall time: it resumes)

# Job status through squeue, not sacct: sacct needs accounting storage (slurmdbd), and without
# it every status query fails and snakemake waits forever for jobs that have long finished.
# squeue sees a finished job for MinJobAge seconds (SLURM's default 300 s). The plugin falls
# back to sacct by itself when MinJobAge is below 3x the first-check delay and sacct exists.
slurm-bounded-status-command: squeue
# First status check 2 s after a submission, and again 2 s after any job finished (plugin
# default 40 s: most runs here take seconds); while nothing finishes the checks back off by
# 10 s up to 180 s. Measured (docs/cluster.md): 10 short runs took 40 s with 2 s, 73 s with 10 s.
slurm-bounded-init-seconds-before-status-checks: 2

# A job missing from squeue for 300 s (neither pending, running nor finished: a controller
# restart that lost its state) is decided from its outputs: all there, finished; else failed,
# naming the job and its log. Without this snakemake would wait for it for ever.
slurm-bounded-vanished-after: 300

# Many short runs: each run's simulate, analyse (and figure) jobs form one group ('run'); 5 such
# groups go into one SLURM job (--group-components): one submission, one snakemake start-up
# and one status-poll wait per 5 runs instead of per job (docs/cluster.md: measured overhead).
# Inside the job the rules run one at a time (job_slots, 1 per group submission), so the job
# asks for one run's tasks and cores (not their sum) and for the sum of their runtimes. For
# long runs (hours) set run=1: one job per run and its analysis.
groups:
  - simulate=run
  - analyse=run
  - run_figures=run
group-components:
  - run=5
resources:
  - job_slots=1
set-resource-scopes:
  - job_slots=local

# MPI through srun: the config's launcher becomes srun (used only when ranks > 1; the slurm
# executor refuses mpi jobs with one task). srun starts the ranks through PMI-2 (MPICH);
# a cluster whose MpiDefault is none needs `srun --mpi=pmi2` (launcher="srun --mpi=pmi2").
# A --config on the command line replaces this list, so add launcher=srun there too.
config:
  - launcher=srun

# Partition and account: by default the cluster's default partition (the one sinfo marks
# with '*') and no account. Where the cluster needs them, the workflow stops before any
# submission and names the setting; set them here or on the command line
# (--default-resources slurm_partition=NAME slurm_account=NAME).
default-resources:
  # slurm_partition: "NAME"        # sinfo -s lists the partitions
  # slurm_account: "NAME"          # sacctmgr show assoc user=$USER format=account
  runtime: 120                     # minutes per run (a group of 5 asks for 5x); paper runs take < 1 min
  mem_mb_per_cpu: 1000             # MB per core; a run needs well under 1 GB
  job_slots: 1                     # see groups above
  # SIGTERM to the job steps (the rules under srun, so the drivers) 300 s before the time
  # limit: each driver checkpoints at its next chunk end and stops (run.json "interrupted");
  # the resubmission (retries) resumes it. SLURM may signal up to 60 s earlier than asked.
  slurm_extra: "'--signal=TERM@300'"
