# Per-run analysis: RUN/analysis.json (fields, fits, theory values) from the finished run.


rule analyse:
    input:
        marker=f"{RESULTS}/runs/N{{N}}/seed{{seed}}/run.complete",
        code=ANALYSIS_CODE,
        # the analysis options (tau_fit_min) as a file: a change reruns the analyses, also in a
        # copied results folder (common.smk, settings_record)
        settings=settings_record("analysis", {"options": analysis_options()}),
        # a damaged analysis.json is made again (product_checks.smk)
        repair=repair_of(f"{RESULTS}/runs/N{{N}}/seed{{seed}}/analysis.json"),
    output:
        f"{RESULTS}/runs/N{{N}}/seed{{seed}}/analysis.json",
    log:
        f"{RESULTS}/logs/analyse/N{{N}}_seed{{seed}}.log",
    params:
        run=lambda wc: run_dir(wc.N, wc.seed),
        options=analysis_options(),
    shell:
        "{PY} -m analysis.stages.analyse {params.run:q} {params.options} > {log:q} 2>&1"


if MULTI_SCENE:
    # `scenes:`: the same analysis of each scene's runs (simulate.smk: simulate_scene)
    use rule analyse as analyse_scene with:
        input:
            marker=f"{RESULTS}/scenes/{{scene}}/runs/N{{N}}/seed{{seed}}/run.complete",
            code=ANALYSIS_CODE,
            settings=settings_record("analysis", {"options": analysis_options()}),
            repair=repair_of(f"{RESULTS}/scenes/{{scene}}/runs/N{{N}}/seed{{seed}}/analysis.json"),
        output:
            f"{RESULTS}/scenes/{{scene}}/runs/N{{N}}/seed{{seed}}/analysis.json",
        log:
            f"{RESULTS}/logs/analyse/{{scene}}/N{{N}}_seed{{seed}}.log",
        params:
            run=lambda wc: run_dir(wc.N, wc.seed, SCENE_BY_ID[wc.scene]),
            options=analysis_options(),
