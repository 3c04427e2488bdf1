"""Defaults of the per-run measurements: their τ windows and bins, in one place.

analyse.py (analysis.json), the figures, the viscosity and the hydrodynamics read them from here;
the CLI options of `python -m analysis analyse` override them per run.
"""

TAU_FIT_MIN = 200.0  # late-time window τ > 200 (docs/physics.md §4, N = 400)
HAFF_TAU_MAX = 5.0  # homogeneous cooling: τ < ~5, before the shear mode has grown
GROWTH_TAU_MAX = 20.0  # linear noise-driven growth; by τ = 50 the nonlinear term cuts z(k0) by ~20%
# The early rates (collision rate, cooling rate per collision): after the first collision (the
# random start has a low contact value) and before the shear mode has grown (E includes the
# flow: at N = 400 the flow energy shows in the cooling rate by τ ~ 10)
EARLY_RATES_WINDOW = (1.0, 6.0)
PROFILE_BINS = 16  # strips for δñ(y), δT̃(y): ~25 disks per strip at N = 400
# The measured viscosity (analysis/stages/viscosity.py): collisions per particle re-simulated after each
# late dump. 2 per dump: ~0.08 s per dump at N = 400 (the paper preset's 9 late dumps: 0.7 s a
# run), a run's error ~5% (the scatter between dumps); 0 skips the measurement
VISCOSITY_WINDOW_TAU = 2.0
# E(t) ∝ t^-β over the last decades of real time: Haff's law and the shear state's tail both
# give β → 2 once t is many cooling times; a coarsening cluster state decays slower (~1)
ENERGY_DECAY_DECADES = 1.0
