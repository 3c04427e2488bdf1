# SLURM profile (snakemake-executor-plugin-slurm):
#   .venv/bin/snakemake --profile profiles/slurm --configfile config/paper.yaml
# Needs a shared filesystem with the project and its .venv on the compute nodes.
# Simulations are MPI jobs: the executor turns resources tasks=N into `sbatch --ntasks=N
# --cpus-per-task=1`, and the rule starts ranks with `srun -n N` (resources mpi="srun").
# With ranks: 1 (fastest below N ~ 4000) they are plain one-task jobs.
executor: slurm
jobs: 100                  # jobs queued at once
latency-wait: 60           # shared filesystems lag
rerun-incomplete: true     # a killed run is resubmitted; the driver resumes its checkpoint
keep-going: true
printshellcmds: true
retries: 1                 # one resubmission (e.g. hitting the wall time: it resumes)

# MPI through srun: the config's launcher becomes srun (used only when ranks > 1; the slurm
# executor refuses mpi jobs with one task). A --config on the command line replaces this list,
# so add launcher=srun there too.
config:
  - launcher=srun

# Placeholders: set to your cluster's partition, wall time (minutes) and memory per core (MB).
default-resources:
  slurm_partition: "CHANGE_ME"     # sinfo -s lists partitions
  slurm_account: "CHANGE_ME"       # sacctmgr show assoc user=$USER (or delete the line)
  runtime: 720                     # minutes; a paper-config N = 550 run at 'balanced' fits
  mem_mb_per_cpu: 1000             # MB per core; a run needs well under 1 GB
