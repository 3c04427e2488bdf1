# The N-sweep: per-N means and sems over seeds, and the exponent of B N^3 versus N.


localrules:
    sweep,


rule hydrodynamics:
    # needs no run: solved beside the simulations (analysis/stages/hydro_product.py)
    input:
        code=ANALYSIS_CODE,
        repair=repair_of(f"{RESULTS}/hydro/{{scene}}/N{{N}}"),   # a damaged hydro.json
    output:
        directory(f"{RESULTS}/hydro/{{scene}}/N{{N}}"),
    wildcard_constraints:
        scene=r"phi[0-9.e+-]+_alpha[0-9.e+-]+",
    log:
        f"{RESULTS}/logs/hydro/{{scene}}_N{{N}}.log",
    params:
        phi=lambda wc: SCENE_BY_ID[wc.scene]["phi"],
        alpha=lambda wc: SCENE_BY_ID[wc.scene]["alpha"],
        tau_end=lambda wc: SCENE_BY_ID[wc.scene]["tau_end"],
    shell:
        "{PY} -m analysis.stages.hydro_product --N {wildcards.N} --phi {params.phi}"
        " --alpha {params.alpha} --tau-end {params.tau_end} --out {output:q} > {log:q} 2>&1"


rule sweep:
    input:
        analyses=[f"{d}/analysis.json" for d in all_run_dirs()],
        markers=[f"{d}/run.complete" for d in all_run_dirs()],
        hydro=all_hydro_dirs(),
        code=ANALYSIS_CODE,
        # the list of runs (an N or seed dropped from the config reruns the sweep)
        settings=settings_record("sweep", {"runs": all_run_dirs()}),
        # the stiff-limit stage's summary (stiff_limit.smk; none when it is disabled)
        stiff_limit=stiff_limit_summaries(),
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
        "{PY} -m analysis.stages.sweep --runs {params.runs:q} --hydro {input.hydro:q}"
        " {params.stiff_limit} --out {output:q}"
        " > {log:q} 2>&1"
