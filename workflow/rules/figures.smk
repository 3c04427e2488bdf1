# Figures: theory (1, 2), per run (3, 4, 5, 7) and the sweep (6). PNG + PDF each.


localrules:
    sweep_figures,
    theory_figures,


rule theory_figures:
    input:
        code=ANALYSIS_CODE,
        settings=settings_record("theory", {"phi": SCENES[0]["phi"], "alpha": SCENES[0]["alpha"],
                                            "N": figure_N()}),
        # a damaged or missing figure is made again (product_checks.smk)
        repair=repair_of(f"{RESULTS}/figures/theory"),
    output:
        report(
            directory(f"{RESULTS}/figures/theory"),
            patterns=["{name}.png"],
            caption="../report/theory_figures.rst",
            category="Theory",
        ),
    log:
        f"{RESULTS}/logs/figures/theory.log",
    params:
        phi=SCENES[0]["phi"],     # several scenes: the first one's
        alpha=SCENES[0]["alpha"],
        N=figure_N(),
    shell:
        "{PY} -m analysis.present.figures.theory_figures --out {output:q}"
        " --phi {params.phi} --alpha {params.alpha} --N {params.N} > {log:q} 2>&1"


rule run_figures:
    input:
        marker="{scene_dir}/runs/N{N}/seed{seed}/run.complete",
        analysis="{scene_dir}/runs/N{N}/seed{seed}/analysis.json",
        hydro=lambda wc: hydro_dir(scene_of(wc), wc.N),
        code=ANALYSIS_CODE,
        repair=repair_of("{scene_dir}/figures/runs/N{N}_seed{seed}"),
    output:
        report(
            directory("{scene_dir}/figures/runs/N{N}_seed{seed}"),
            patterns=["{name}.png"],
            caption="../report/run_figures.rst",
            category="Runs",
            subcategory="{scene_dir}: N = {N}, seed {seed}",
        ),
    log:
        "{scene_dir}/logs/figures/N{N}_seed{seed}.log",
    params:
        run=lambda wc: run_dir(wc.N, wc.seed, scene_of(wc)),
    shell:
        "{PY} -m analysis.present.figures.run_figures {params.run:q} --hydro {input.hydro:q}"
        " --out {output:q} > {log:q} 2>&1"


rule sweep_figures:
    # figure 6 of each scene: its E(t) tails (also where the N^3 tail law does not hold), B N^3
    # and the shear-mode growth, from the scene's part of summary.json
    input:
        summary=f"{RESULTS}/summary.json",
        markers=lambda wc: [f"{d}/run.complete" for d in scene_run_dirs(scene_of(wc))],
        code=ANALYSIS_CODE,
        settings=settings_record("sweep", {"runs": all_run_dirs()}),
        repair=repair_of("{scene_dir}/figures/fig6_sweep.png", "{scene_dir}/figures/fig6_sweep.pdf"),
    output:
        png=report(
            "{scene_dir}/figures/fig6_sweep.png",
            caption="../report/fig6.rst",
            category="Sweep",
            subcategory="{scene_dir}",
        ),
        pdf="{scene_dir}/figures/fig6_sweep.pdf",
    log:
        "{scene_dir}/logs/figures/fig6.log",
    params:
        runs=lambda wc: sweep_figure_runs(scene_of(wc)),
        stem=lambda wc, output: output.png[: -len(".png")],
    shell:
        "{PY} -m analysis.present.figures.sweep_figures --summary {input.summary:q}"
        " --runs {params.runs:q} --out {params.stem:q} > {log:q} 2>&1"


localrules:
    diagram_figures,


rule diagram_figures:
    # the stability diagram from summary.json "scenes" (one scene too: its column of sizes)
    input:
        summary=f"{RESULTS}/summary.json",
        code=ANALYSIS_CODE,
        repair=repair_of(*diagram_figure_files()),
    output:
        png=report(
            f"{RESULTS}/figures/stability_diagram.png",
            caption="../report/stability_diagram.rst",
            category="Stability diagram",
        ),
        pdf=f"{RESULTS}/figures/stability_diagram.pdf",
        extra=diagram_figure_files()[2:],    # k0 against phi, when an alpha has several phi
    log:
        f"{RESULTS}/logs/figures/stability_diagram.log",
    params:
        stem=lambda wc, output: output.png[: -len(".png")],
    shell:
        "{PY} -m analysis.present.figures.diagram_figures --summary {input.summary:q}"
        " --out {params.stem:q} > {log:q} 2>&1"

