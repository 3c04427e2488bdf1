# The stiff-limit stage (config stiff_limit, on by default): the sweep's reference N rerun over a
# kappa ladder (and optionally an n_c ladder at one kappa) at the sweep's phi, alpha, calibration,
# tau_end and dumps, over seeds; each run analysed by the sweep's own analysis, less the
# measured viscosity, which the stage does not fit (stiff_limit_analysis_options); rule
# stiff_limit_summary reads their analysis.json and writes stiff_limit/summary.json, which the
# sweep rule copies into summary.json "stiff_limit" (analysis/stages/stiff_limit.py: the
# fit X0 + a kappa (+ b/n_c), the production setting's distance from X0, verdicts). A grid point
# equal to the production setting (same N, kappa, n_c, seed) is the sweep's own run folder.
# Included before sweep.smk (the sweep rule takes its inputs from here), after simulate.smk and
# analyse.smk (its rules are theirs, with other folders: one driver command, one analysis).

# The grid and its plan-time check: stiff_limit_grid.smk (included by common.smk).


wildcard_constraints:
    kappa=r"[0-9.e+-]+",
    nc=r"\d+",


use rule simulate as simulate_stiff_limit with:
    input:
        built=ancient(PLUGIN_BUILT),
        settings=stiff_limit_settings_record,
        repair=repair_of(f"{RESULTS}/stiff_limit/N{{N}}/kappa{{kappa}}_nc{{nc}}/seed{{seed}}/"
                         "run.complete"),
    output:
        marker=f"{RESULTS}/stiff_limit/N{{N}}/kappa{{kappa}}_nc{{nc}}/seed{{seed}}/run.complete",
    log:
        f"{RESULTS}/logs/stiff_limit/N{{N}}_kappa{{kappa}}_nc{{nc}}_seed{{seed}}.log",
    params:
        run=lambda wc: stiff_limit_folder(wc.N, wc.kappa, wc.nc, wc.seed),
        settings=lambda wc: driver_settings(stiff_limit_accuracy(wc.kappa, wc.nc)),
        mpi=mpi_prefix,


use rule analyse as analyse_stiff_limit with:
    input:
        marker=f"{RESULTS}/stiff_limit/N{{N}}/kappa{{kappa}}_nc{{nc}}/seed{{seed}}/run.complete",
        code=ANALYSIS_CODE,
        settings=settings_record("stiff_limit_analysis",
                                 {"options": stiff_limit_analysis_options()}),
        repair=repair_of(f"{RESULTS}/stiff_limit/N{{N}}/kappa{{kappa}}_nc{{nc}}/seed{{seed}}/"
                         "analysis.json"),
    output:
        f"{RESULTS}/stiff_limit/N{{N}}/kappa{{kappa}}_nc{{nc}}/seed{{seed}}/analysis.json",
    log:
        f"{RESULTS}/logs/analyse/stiff_limit_N{{N}}_kappa{{kappa}}_nc{{nc}}_seed{{seed}}.log",
    params:
        run=lambda wc: stiff_limit_folder(wc.N, wc.kappa, wc.nc, wc.seed),
        options=stiff_limit_analysis_options(),


localrules:
    stiff_limit_summary,
    stiff_limit_figure,


rule stiff_limit_summary:
    # the fit against kappa, its own product; the sweep rule only merges it into summary.json
    input:
        analyses=stiff_limit_analyses(),
        production=f"{all_run_dirs()[0]}/run.complete",
        code=ANALYSIS_CODE,
        settings=settings_record("stiff_limit_summary", {
            "options": stiff_limit_product_options()}),
        repair=repair_of(STIFF_LIMIT_SUMMARY),
    output:
        STIFF_LIMIT_SUMMARY,
    log:
        f"{RESULTS}/logs/stiff_limit/summary.log",
    params:
        options=stiff_limit_product_options(),
    shell:
        "{PY} -m analysis.stages.stiff_limit_product {params.options} --out {output:q}"
        " > {log:q} 2>&1"


rule stiff_limit_figure:
    input:
        summary=f"{RESULTS}/summary.json",
        code=ANALYSIS_CODE,
        repair=repair_of(f"{RESULTS}/figures/stiff_limit.png",
                         f"{RESULTS}/figures/stiff_limit.pdf"),
    output:
        png=report(
            f"{RESULTS}/figures/stiff_limit.png",
            caption="../report/stiff_limit.rst",
            category="Stiff limit",
        ),
        pdf=f"{RESULTS}/figures/stiff_limit.pdf",
    log:
        f"{RESULTS}/logs/figures/stiff_limit.log",
    params:
        stem=lambda wc, output: output.png[: -len(".png")],
    shell:
        "{PY} -m analysis.present.figures.stiff_limit_figures --summary {input.summary:q}"
        " --out {params.stem:q} > {log:q} 2>&1"
