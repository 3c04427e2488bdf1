# The pair-style plugin, built by the idempotent bootstrap script (cmake is incremental).
# Runs only if the .so is missing or a plugin source is newer than it.


localrules:
    build_plugin,


rule build_plugin:
    input:
        sources=sorted(str(p) for p in (ROOT / "plugins").glob("*") if p.is_file()),
    output:
        PLUGIN,
    log:
        f"{RESULTS}/logs/build_plugin.log",
    params:
        script=str(ROOT / "scripts" / "bootstrap.sh"),
    shell:
        "bash {params.script} > {log} 2>&1"
