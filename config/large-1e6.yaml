# The large-system scene at 10^6 disks, for a SLURM cluster (docs/large-systems.md):
#   .venv/bin/snakemake --profile profiles/slurm --configfile config/large-1e6.yaml
# The same scene as config/large.yaml; its predicted cost: docs/cluster.md, "Cost model".

results: results/large-1e6
N: [1000000]
seeds: [1]
phi: 0.4
alpha: 0.85
preset: fast                      # the cheapest preset (2% on the rates): the laws here are
                                  # power laws over decades, not per-cent numbers
tau_end: 400
dump_tau: [1, 2, 5, 10, 20, 50, 100, 150, 200, 300, 400]
dump_format: gz                   # the same text, gzip-compressed (docs/large-systems.md)
chunk_tau: null
tau_fit_min: 50                   # the coarsening window: xi, ell grow from tau ~ 50 at this N
ranks: 64                         # the cost model's suggestion at 10^6 disks (docs/cluster.md)
launcher: srun                    # inside the SLURM allocation (docs/cluster.md: PMI-2)
figure_runs: []                   # the per-run figures of 10^6 disks are not drawn
theory_figures: false
stiff_limit:                      # the kappa -> 0 grid is a 400-disk study
  enabled: false
convergence:
  enabled: false
  args: []
