$schema: "https://json-schema.org/draft/2020-12/schema"
title: ihs-vortex pipeline configuration
description: >
  Settings of one N-sweep of freely cooling inelastic hard disks (units sigma = m = T0 = 1).
  Snakemake validates the merged config against this schema before any job is planned, so a
  bad value is refused with a message naming the field. Ranges follow the physics: phi is a
  2D packing fraction below random close packing, alpha a restitution coefficient, kappa the
  contact fraction t_c*omega (hard-disk limit kappa -> 0), steps_per_contact the integration
  resolution n_c = t_c/dt.
type: object
additionalProperties: false

$defs:
  # Shared by every key that takes it (YAML anchors: one place in this file). The minimum N is
  # the analysis's (analysis/fitting/shear_fits.py MIN_PARTICLES; tests/test_config_schema.py checks).
  size: &size
    type: integer
    minimum: 10
    x-reason: "the per-run analysis fits the shear state to all disks and needs at least 10 (analysis/fitting/shear_fits.py MIN_PARTICLES)"
  restitution: &restitution
    type: number
    exclusiveMinimum: 0
    exclusiveMaximum: 1
    description: Coefficient of normal restitution, in (0, 1).
    x-reason: "alpha = 1 is the elastic gas: it does not cool, so it has no Haff law, no t^-2 tail and no instability for the pipeline to measure"
  scene:
    type: object
    additionalProperties: false
    required: [phi, alpha]
    properties:
      phi: {type: number, exclusiveMinimum: 0, maximum: 0.75, description: "Area fraction, in (0, 0.75]."}
      alpha: *restitution
      N:
        # a list (the array keywords) or the word auto (pattern: strings only)
        type: [array, string]
        minItems: 1
        uniqueItems: true
        items: *size
        pattern: "^auto$"
        description: List of sizes or auto.
      tau_end: {type: number, exclusiveMinimum: 0, description: "Run length in tau, > 0."}
      dump_tau:
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: number, exclusiveMinimum: 0}
        description: Dump times, each in (0, tau_end].
      preset: {type: [string, "null"], enum: [null, fast, balanced, precise], description: "Accuracy preset of this scene (wins over kappa, steps_per_contact, calibrate). A scene without preset that sets any of kappa, steps_per_contact, calibrate takes those over the top-level values, and the top-level preset does not apply to it; a scene that sets none has the top-level accuracy."}
      accuracy: {type: [number, string, "null"], exclusiveMinimum: 0, exclusiveMaximum: 1, pattern: "^(fast|balanced|precise)$", description: "Accuracy target of this scene (as the top-level accuracy; wins over its preset and keys; null here: the scene's preset or keys)."}
      kappa: {type: number, exclusiveMinimum: 0, maximum: 0.1, description: "Contact fraction, in (0, 0.1]."}
      steps_per_contact: {type: integer, minimum: 5, description: "Steps per contact, >= 5."}
      calibrate: {type: boolean, description: "Dashpot calibrated to the time step."}

required: [results, N, seeds, phi, alpha, kappa, steps_per_contact, tau_end, dump_tau, ranks, launcher]

properties:
  results:
    type: string
    minLength: 1
    description: >
      Results folder (relative to the working directory: where snakemake or scripts/main.sh is
      run, or --directory; or absolute). Everything the pipeline writes goes below it. It keeps
      one set of run settings: runs recorded there with other settings are refused at plan time.
  N:
    # a list (the array keywords apply) or the word auto (pattern applies to strings only)
    type: [array, string]
    minItems: 1
    uniqueItems: true
    items: *size
    pattern: "^auto$"
    description: >
      Numbers of disks, one simulation per N and seed (phi fixed, so the box side grows as
      N^(1/2)); or auto: sizes picked from the theory's window at (phi, alpha) by the rule of
      auto_N (analysis/measure/regimes.py auto_sizes).
  scenes:
    type: array
    minItems: 1
    items: {$ref: "#/$defs/scene"}
    description: >
      Several (phi, alpha) scenes, each an N-sweep at fixed phi and alpha (the stability
      diagram, docs/stability-diagram.md). Absent (the default): one scene of the top-level
      phi, alpha and N, with the runs in <results>/runs/N<N>/seed<seed>. Given: each scene's
      runs in <results>/scenes/phi<phi>_alpha<alpha>/runs/N<N>/seed<seed>; a key a scene does
      not set is the top-level one (N, tau_end, dump_tau, preset, kappa, steps_per_contact,
      calibrate); every scene has the top-level seeds. One <results>/summary.json covers
      every scene.
  auto_N:
    type: object
    additionalProperties: false
    description: >
      The rule of N auto (analysis/measure/regimes.py auto_sizes). With N_shear, N_heat the sizes at
      which k0 = 2 pi/L equals k*_perp(phi, alpha) and k*_H(phi, alpha) (analysis/models/theory.py
      size_window) and m = 1.15 the margin in k0 (m^2 in N: near a threshold the growth rate
      D(k0^2 - k*^2) vanishes and a finite run cannot decide): n_inside sizes geometrically
      spaced over [N_shear m^2, N_heat / m^2] (theory: the shear state), n_above over
      [N_min, N_shear / m^2] (homogeneous), n_below over [N_heat m^2, N_max] (clusters); N_max
      is the cost bound. Sizes an interval cannot hold are left out (printed at plan time);
      a scene with no size inside the window is refused.
    properties:
      n_inside: {type: integer, minimum: 1, description: "Sizes inside the window (>= 1)."}
      n_above: {type: integer, minimum: 0, description: "Sizes with k0 above k*_perp (>= 0)."}
      n_below: {type: integer, minimum: 0, description: "Sizes with k0 below k*_H (>= 0)."}
      N_min: {<<: *size, description: "Smallest size."}
      N_max: {<<: *size, description: "Largest size (the cost bound, > N_min)."}
  seeds:
    type: array
    minItems: 1
    uniqueItems: true
    items: {type: integer, minimum: 0}
    description: Random seeds of the initial states (positions and Maxwellian velocities); statistics over seeds.
  phi:
    type: number
    exclusiveMinimum: 0
    maximum: 0.75
    description: Area (packing) fraction N*pi/(4 L^2), in (0, 0.75].
  alpha: *restitution
  preset:
    type: [string, "null"]
    enum: [null, fast, balanced, precise]
    default: null
    description: >
      Accuracy preset. null uses kappa, steps_per_contact and calibrate as given; a name takes
      them from the `presets` table instead (the preset wins over the top-level values).
  accuracy:
    type: [number, string, "null"]
    exclusiveMinimum: 0           # numbers (a relative bound)
    exclusiveMaximum: 1
    pattern: "^(fast|balanced|precise)$"   # strings: driver/settings.py PRESET_TARGETS (tested)
    default: null
    description: >
      Accuracy target: a relative error bound on the reported collision rate and cooling rate
      per collision, a number in (0, 1), or a preset name (its target: driver/settings.py
      PRESET_TARGETS, e.g. balanced is 1 %). Set, it picks the cheapest kappa,
      steps_per_contact, calibrate of the trade table (driver/trade_table.json, written by
      benchmarks/bench_trade.py --write-table) meeting it at each scene's alpha and phi
      (met when |error| + 2 sem <= target for both rates) and wins over preset and those keys;
      an alpha between measured ones takes the nearest measured below (said in one line), a
      phi or alpha below the table is refused. null: preset or the keys as given. Runs record
      it in run.json; stiff_limit.tolerance null then judges against it.
  presets:
    type: object
    description: Accuracy presets, name -> {kappa, steps_per_contact, calibrate} (measured in README).
    additionalProperties: false
    patternProperties:
      "^(fast|balanced|precise)$":
        type: object
        additionalProperties: false
        required: [kappa, steps_per_contact, calibrate]
        properties:
          kappa: {type: number, exclusiveMinimum: 0, maximum: 0.1}
          steps_per_contact: {type: integer, minimum: 5}
          calibrate: {type: boolean}
  kappa:
    type: number
    exclusiveMinimum: 0
    maximum: 0.1
    description: Contact fraction t_c*omega (contact time over mean free time), in (0, 0.1]; hard disks are kappa -> 0 (the driver's limit, driver/settings.py MAX_KAPPA).
  calibrate:
    type: boolean
    default: false
    description: Dashpot calibrated to the time step so the discrete collision has restitution alpha (pair_style ihs/disk calibrate yes).
  steps_per_contact:
    type: integer
    minimum: 5
    description: Time steps per contact duration n_c = t_c/dt, >= 5.
  tau_end:
    type: number
    exclusiveMinimum: 0
    description: Length of each run in collisions per particle tau, > 0.
  dump_tau:
    type: array
    minItems: 1
    uniqueItems: true
    items: {type: number, exclusiveMinimum: 0}
    description: Values of tau at which particle snapshots are dumped (each in (0, tau_end]).
  dump_format:
    type: string
    enum: [text, gz]
    default: text
    description: Format of the dumps, text or gz (the same text gzip-compressed, for large N; physics/contracts.py DUMP_FORMATS).
  chunk_tau:
    type: [number, "null"]
    exclusiveMinimum: 0
    default: null
    description: Largest tau interval between velocity rescalings/records; null leaves the driver default.
  tau_fit_min:
    type: [number, "null"]
    exclusiveMinimum: 0
    default: null
    description: >
      Start (in tau) of the late-time fit windows of the per-run analysis (T_e, the t^-2 tail);
      null leaves the analysis default (tau > 200, docs/physics.md). Must be below tau_end.
  ranks:
    type: integer
    minimum: 1
    description: MPI ranks per simulation (one core each). 1 is fastest below N ~ 2000-6000 (README, scaling), and at any N when the host takes CPU time away.
  launcher:
    type: string
    minLength: 1
    description: >
      MPI launcher used when ranks > 1 (a relative path is taken from the project root,
      e.g. .venv/bin/mpiexec; the SLURM profile sets srun). Checked at plan time: a path must
      be an executable file, a bare name must be on PATH (srun excepted: it exists where SLURM
      runs the jobs).
  figure_runs:
    type: array
    uniqueItems: true
    items: *size
    default: []
    description: Values of N (each one of N) whose first-seed run gets the per-run figures (3, 4, 5, 7).
  theory_figures:
    type: boolean
    default: true
    description: Draw the theory figures (1, 2) for phi, alpha and the largest N in the list.
  stiff_limit:
    type: object
    additionalProperties: false
    default: {enabled: false}
    description: >
      The stiff-limit stage (docs/stiff-limit.md): N rerun over a kappa ladder (and an optional
      n_c ladder at one kappa) at the sweep's phi, alpha, calibrate, tau_end and dumps; every
      reported number fitted as X0 + a*kappa (+ b/n_c), the production setting's distance from
      X0 judged against the tolerance (summary.json "stiff_limit", figures/stiff_limit.png).
      The production setting is always a grid point; where it equals a sweep run (same N,
      kappa, n_c, seed) that run folder is used.
    properties:
      enabled: {type: boolean, default: false, description: Run the stage.}
      N:
        <<: *size
        description: Disks per run of the grid (the sweep's reference size, e.g. 400).
      kappas:
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: number, exclusiveMinimum: 0, maximum: 0.1}
        description: >
          Contact fractions of the kappa ladder, each in (0, 0.1], run at the production n_c
          (the production kappa is added; >= 2 different kappas are needed for the fit). A
          run at kappa costs kappa_p/kappa production runs.
      steps_per_contact:
        type: array
        uniqueItems: true
        items: {type: integer, minimum: 5}
        default: []
        description: Steps per contact of the optional n_c ladder (each >= 5), run at nc_kappa.
      nc_kappa:
        type: [number, "null"]
        exclusiveMinimum: 0
        maximum: 0.1
        default: null
        description: The kappa of the n_c ladder; null is the production kappa.
      seeds:
        type: [array, "null"]
        minItems: 1
        uniqueItems: true
        items: {type: integer, minimum: 0}
        default: null
        description: >
          Seeds run at every grid point (the same initial state at every kappa); null is the
          sweep's seeds. Errors are from their scatter; >= 3 for the paired error model.
      tolerance:
        type: [number, "null"]
        exclusiveMinimum: 0
        maximum: 1
        default: null
        description: >
          Relative distance |X_production - X0|/|X0| judged: "within" when distance + 2 sem <=
          tolerance, "beyond" when distance - 2 sem > tolerance, else "unresolved". null: the
          accuracy target when one is set, else 0.01 (analysis/stages/stiff_limit.py
          DEFAULT_TOLERANCE); summary.json stiff_limit target_held says whether the collision
          and cooling rates were within it.
    if: {properties: {enabled: {const: true}}}
    then: {required: [N, kappas]}
  convergence:
    type: object
    additionalProperties: false
    default: {enabled: false}
    description: >
      Retired: enabled true is refused at plan time. The stiff-limit stage (stiff_limit)
      replaces the pipeline's convergence rule; the early-rate grid alone is
      `python -m analysis convergence`.
    properties:
      enabled: {type: boolean, default: false}
      args:
        type: array
        items: {type: string}
        default: []
        description: Unused (the retired rule's extra arguments).
