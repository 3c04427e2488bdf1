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
        marker=f"{RESULTS}/runs/N{{N}}/seed{{seed}}/run.complete",
        analysis=f"{RESULTS}/runs/N{{N}}/seed{{seed}}/analysis.json",
        hydro=lambda wc: hydro_dir(SCENES[0], wc.N),
        code=ANALYSIS_CODE,
        repair=repair_of(f"{RESULTS}/figures/runs/N{{N}}_seed{{seed}}"),
    output:
        report(
            directory(f"{RESULTS}/figures/runs/N{{N}}_seed{{seed}}"),
            patterns=["{name}.png"],
            caption="../report/run_figures.rst",
            category="Runs",
            subcategory="N = {N}, seed {seed}",
        ),
    log:
        f"{RESULTS}/logs/figures/N{{N}}_seed{{seed}}.log",
    params:
        run=lambda wc: run_dir(wc.N, wc.seed),
    shell:
        "{PY} -m analysis.present.figures.run_figures {params.run:q} --hydro {input.hydro:q}"
        " --out {output:q} > {log:q} 2>&1"


rule sweep_figures:
    input:
        summary=f"{RESULTS}/summary.json",
        markers=[f"{d}/run.complete" for d in all_run_dirs()],
        code=ANALYSIS_CODE,
        settings=settings_record("sweep", {"runs": all_run_dirs()}),
        repair=repair_of(f"{RESULTS}/figures/fig6_sweep.png", f"{RESULTS}/figures/fig6_sweep.pdf"),
    output:
        png=report(
            f"{RESULTS}/figures/fig6_sweep.png",
            caption="../report/fig6.rst",
            category="Sweep",
        ),
        pdf=f"{RESULTS}/figures/fig6_sweep.pdf",
    log:
        f"{RESULTS}/logs/figures/fig6.log",
    params:
        runs=all_run_dirs(),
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


if MULTI_SCENE:
    use rule run_figures as run_figures_scene with:
        input:
            marker=f"{RESULTS}/scenes/{{scene}}/runs/N{{N}}/seed{{seed}}/run.complete",
            analysis=f"{RESULTS}/scenes/{{scene}}/runs/N{{N}}/seed{{seed}}/analysis.json",
            hydro=lambda wc: hydro_dir(SCENE_BY_ID[wc.scene], wc.N),
            code=ANALYSIS_CODE,
            repair=repair_of(f"{RESULTS}/scenes/{{scene}}/figures/runs/N{{N}}_seed{{seed}}"),
        output:
            report(
                directory(f"{RESULTS}/scenes/{{scene}}/figures/runs/N{{N}}_seed{{seed}}"),
                patterns=["{name}.png"],
                caption="../report/run_figures.rst",
                category="Runs",
                subcategory="{scene}, N = {N}, seed {seed}",
            ),
        log:
            f"{RESULTS}/logs/figures/{{scene}}/N{{N}}_seed{{seed}}.log",
        params:
            run=lambda wc: run_dir(wc.N, wc.seed, SCENE_BY_ID[wc.scene]),


if MULTI_SCENE:
    localrules:
        sweep_figures_scene,

    # figure 6 of each scene: its E(t) tails (also where the N^3 tail law does not hold), B N^3
    # and the shear-mode growth, from the scene's part of summary.json (--scene)
    rule sweep_figures_scene:
        input:
            summary=f"{RESULTS}/summary.json",
            markers=lambda wc: [f"{d}/run.complete" for d in scene_run_dirs(wc.scene)],
            code=ANALYSIS_CODE,
            settings=settings_record("sweep", {"runs": all_run_dirs()}),
            repair=repair_of(f"{RESULTS}/scenes/{{scene}}/figures/fig6_sweep.png",
                             f"{RESULTS}/scenes/{{scene}}/figures/fig6_sweep.pdf"),
        output:
            png=report(
                f"{RESULTS}/scenes/{{scene}}/figures/fig6_sweep.png",
                caption="../report/fig6.rst",
                category="Sweep",
                subcategory="{scene}",
            ),
            pdf=f"{RESULTS}/scenes/{{scene}}/figures/fig6_sweep.pdf",
        log:
            f"{RESULTS}/logs/figures/{{scene}}/fig6.log",
        params:
            runs=lambda wc: scene_run_dirs(wc.scene),
            scene=lambda wc: f"{SCENE_BY_ID[wc.scene]['phi']} {SCENE_BY_ID[wc.scene]['alpha']}",
            stem=lambda wc, output: output.png[: -len(".png")],
        shell:
            "{PY} -m analysis.present.figures.sweep_figures --summary {input.summary:q}"
            " --scene {params.scene} --runs {params.runs:q} --out {params.stem:q} > {log:q} 2>&1"
