# Per-run analysis: RUN/analysis.json (fields, fits, theory values) from the finished run.


rule analyse:
    input:
        marker="{scene_dir}/runs/N{N}/seed{seed}/run.complete",
        code=ANALYSIS_CODE,
        # the analysis options (tau_fit_min) as a file: a change reruns the analyses, also in a
        # copied results folder (common.smk, settings_record)
        settings=settings_record("analysis", {"options": analysis_options()}),
        # a damaged analysis.json is made again (product_checks.smk)
        repair=repair_of("{scene_dir}/runs/N{N}/seed{seed}/analysis.json"),
    output:
        "{scene_dir}/runs/N{N}/seed{seed}/analysis.json",
    log:
        "{scene_dir}/logs/analyse/N{N}_seed{seed}.log",
    params:
        run=lambda wc: run_dir(wc.N, wc.seed, scene_of(wc)),
        options=analysis_options(),
    shell:
        "{PY} -m analysis.stages.analyse {params.run:q} {params.options} > {log:q} 2>&1"

