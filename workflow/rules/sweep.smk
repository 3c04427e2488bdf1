# The N-sweep: per-N means and sems over seeds, and the exponent of B N^3 versus N.


localrules:
    sweep,


rule sweep:
    input:
        analyses=[f"{d}/analysis.json" for d in all_run_dirs()],
        markers=[f"{d}/run.complete" for d in all_run_dirs()],
        code=ANALYSIS_CODE,
        # the list of runs (an N or seed dropped from the config reruns the sweep)
        settings=settings_record("sweep", {"runs": all_run_dirs()}),
        # the stiff-limit stage's runs (stiff_limit.smk; none when it is disabled)
        stiff_limit=stiff_limit_analyses(),
        stiff_limit_settings=settings_record("stiff_limit_sweep", {
            "options": stiff_limit_sweep_options()}),
        # a damaged summary.json is made again (product_checks.smk)
        repair=repair_of(f"{RESULTS}/summary.json"),
    output:
        report(
            f"{RESULTS}/summary.json",
            caption="../report/summary.rst",
            category="Sweep",
        ),
    log:
        f"{RESULTS}/logs/sweep.log",
    params:
        runs=all_run_dirs(),
        stiff_limit=stiff_limit_sweep_options(),
    shell:
        "{PY} -m analysis.stages.sweep --runs {params.runs:q} {params.stiff_limit} --out {output:q}"
        " > {log:q} 2>&1"
