# The large-system scene (issue 25): boxes of 10^4 and 10^5 disks at phi 0.4, alpha 0.85, two
# MPI ranks, gz dumps, to the tau where their late regime (clusters) is reached; the two box
# sizes show where the finite box takes over the coarsening. Its summary.json carries, per
# size, `coarsening` (the growth exponents of xi and ell, the decay exponents of E and T) and
# `regime_history` (the regime of every dump). Cost on two cores: docs/large-systems.md.
# Use: bash scripts/main.sh --configfile config/large.yaml

results: results/large
N: [10000, 100000]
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
ranks: 2                          # two ranks pay off from N ~ 4000
launcher: .venv/bin/mpiexec
figure_runs: []                   # the per-run figures of 10^5 disks are not drawn
theory_figures: false
stiff_limit:                      # the kappa -> 0 grid is a 400-disk study
  enabled: false
convergence:
  enabled: false
  args: []
