# The pair-style plugin, built by the idempotent bootstrap script (cmake is incremental).
# Runs only if the .so is missing or a plugin source is newer than it.


localrules:
    build_plugin,


rule build_plugin:
    input:
        # what the build reads (not plugins/README.md: a doc edit must not rerun every run)
        sources=sorted(
            str(p)
            for p in (ROOT / "plugins").glob("*")
            if p.suffix in (".cpp", ".h") or p.name == "CMakeLists.txt"
        ),
    output:
        PLUGIN,
    log:
        f"{RESULTS}/logs/build_plugin.log",
    params:
        script=str(ROOT / "scripts" / "bootstrap.sh"),
    shell:
        "bash {params.script} > {log} 2>&1"
