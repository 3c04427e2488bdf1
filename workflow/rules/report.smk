# Provenance: the config as used (preset applied) is written into the results folder, next to
# the summary; every simulation also records its own settings in RUN/run.json.


localrules:
    config_snapshot,


rule config_snapshot:
    output:
        report(
            f"{RESULTS}/config.yaml",
            caption="../report/config.rst",
            category="Provenance",
        ),
    log:
        f"{RESULTS}/logs/config_snapshot.log",
    params:
        # the text as a param: any change of the config reruns this rule (rerun trigger "params")
        snapshot=config_snapshot_yaml(),
    shell:
        "printf '%s\\n' {params.snapshot:q} > {output} && echo wrote {output} > {log}"
