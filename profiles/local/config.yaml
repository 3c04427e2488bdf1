# Local profile: .venv/bin/snakemake --profile profiles/local [--configfile config/test.yaml]
# Two cores; simulations reserve one core per MPI rank (threads = ranks).
cores: 2
printshellcmds: true
rerun-incomplete: true     # a killed simulate job is rerun; the driver resumes its checkpoint
keep-going: true           # one failed run does not stop the others
show-failed-logs: true
latency-wait: 5
