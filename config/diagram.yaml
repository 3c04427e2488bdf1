# The stability diagram (issue 16, docs/stability-diagram.md): at phi = 0.4, four restitutions,
# sizes picked by the theory (N: auto) inside the window k*_H < k0 < k*_perp and on both sides
# of it, each run classified (homogeneous / shear state / clusters) beside the linear theory.
# Use: bash scripts/main.sh --configfile config/diagram.yaml     (measured cost: the doc)
# Keys not given here come from config.yaml.

results: results/diagram
seeds: [1, 2, 3]                  # odd: a majority per size (2 seeds tie as "mixed")
phi: 0.4
N: auto                           # every scene: auto_N's rule
auto_N:                           # 7 sizes per scene: 2 homogeneous, 2 shear, 3 clusters
  n_inside: 2
  n_above: 2
  n_below: 3
  N_min: 20                       # at alpha = 0.5 the homogeneous side is N < 27
  N_max: 4000                     # the cost bound (N = 4000 at alpha 0.95: ~30 s a run)
# tau_end = 41.6/gamma0 per alpha (600 at alpha = 0.85: the same number of e-folds of the
# cooling everywhere); dumps early (the analysis' shear-mode growth, tau <= 50) and at 0.25,
# 0.45, 0.75, 1 tau_end: the classifier reads the late ones (tau >= 0.5 tau_last: 0.75 and 1).
# Accuracy: the fast preset (kappa 0.02, 5 steps per contact, calibrate yes) per scene. At
# alpha = 0.5 the uncalibrated dashpot is refused at 5 steps per contact by the pair style's
# restitution guard; calibrate yes tunes it to the time step (exact restitution), which the
# guard's message names.
scenes:
  - {phi: 0.4, alpha: 0.5,  preset: fast, tau_end: 222,
     dump_tau: [1, 2, 5, 10, 20, 50, 55.5, 99.9, 166.5, 222]}
  - {phi: 0.4, alpha: 0.7,  preset: fast, tau_end: 326,
     dump_tau: [1, 2, 5, 10, 20, 50, 81.5, 146.7, 244.5, 326]}
  - {phi: 0.4, alpha: 0.85, preset: fast, tau_end: 600,
     dump_tau: [1, 2, 5, 10, 20, 50, 150, 270, 450, 600]}
  - {phi: 0.4, alpha: 0.95, preset: fast, tau_end: 1707,
     dump_tau: [1, 2, 5, 10, 20, 50, 426.75, 768.15, 1280.25, 1707]}
tau_fit_min: null
ranks: 1
figure_runs: []
theory_figures: false
stiff_limit:                      # one (phi, alpha) only: off with scenes
  enabled: false
