# One simulation per N x seed. The run folder is NOT a snakemake output: the driver checkpoints
# into it and resumes by itself when the same command is rerun, so snakemake must never delete
# it. The output is a marker written only after run.json says "status": "complete"; a killed job
# leaves no marker, and the rerun resumes from the checkpoint. One rule for every scene: its
# folder is the wildcard scene_dir (common.smk: the results folder itself without `scenes:`).


rule simulate:
    input:
        # The build first (ancient: a rebuild alone reruns nothing) ...
        built=ancient(PLUGIN_BUILT),
        # ... and what the run depends on: its settings, the plugin's physics fingerprint and
        # the numbers it takes from physics/ (common.smk: simulate_settings_record, one per N).
        # A rebuild that changes the physics gives another record, so the runs are redone
        # (the driver starts a run of another fingerprint over: --plugin-changed restart); a
        # comment edit keeps the fingerprint and reruns nothing. Changed run settings on
        # existing run folders are refused at plan time (common.smk: check_existing_runs).
        settings=simulate_settings_record,
        # a damaged finished run is moved aside and redone (product_checks.smk)
        repair=repair_of("{scene_dir}/runs/N{N}/seed{seed}/run.complete"),
    output:
        marker="{scene_dir}/runs/N{N}/seed{seed}/run.complete",
    log:
        "{scene_dir}/logs/simulate/N{N}_seed{seed}.log",
    params:
        run=lambda wc: run_dir(wc.N, wc.seed, scene_of(wc)),
        settings=lambda wc: driver_settings(scene=scene_of(wc)),
        mpi=mpi_prefix,
    threads: RANKS  # one core per rank (the scheduler's count); SLURM: cpus_per_task=1 below
    resources:
        tasks=RANKS,
        mpi=launcher() if RANKS > 1 else "",
        cpus_per_task=1,
    shell:
        # OMP_NUM_THREADS=1: one thread per rank (snakemake would export threads = ranks).
        # The marker is written only if run.json reports "status": "complete".
        "OMP_NUM_THREADS=1 {params.mpi} {PY} -m driver run --plugin {PLUGIN:q}"
        " --plugin-changed restart --ranks {resources.tasks}"
        " --out {params.run:q} --N {wildcards.N} --seed {wildcards.seed} {params.settings}"
        " > {log:q} 2>&1"
        " && grep -Eq '\"status\"[[:space:]]*:[[:space:]]*\"complete\"' {params.run:q}/run.json"
        " && echo complete > {output.marker:q}"
        " || {{ echo 'simulate: driver failed or run.json not complete (rerun to resume)' >> {log:q}; exit 1; }}"

