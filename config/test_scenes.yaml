# Tiny two-scene configuration (seconds; tests/test_pipeline.py runs it end to end): the scenes
# layout, per-scene accuracy and N: auto, on config/test.yaml's tiny settings. Not physics.
# Use: snakemake --profile profiles/local --configfile config/test.yaml config/test_scenes.yaml

results: results/test_scenes
seeds: [1]
auto_N: {n_inside: 1, n_above: 0, n_below: 0, N_min: 20, N_max: 200}
scenes:
  - {phi: 0.4, alpha: 0.85, N: [30]}
  - {phi: 0.4, alpha: 0.5, N: auto, kappa: 0.05, steps_per_contact: 10, calibrate: true}
figure_runs: []
theory_figures: false
