# Stiffness-convergence check (included only when config convergence.enabled is true).
# Stub: the driver's `convergence` command is wired by passing its options in
# config convergence.args; the output contract is RESULTS/convergence/convergence.json.


rule convergence:
    input:
        plugin=PLUGIN,
    output:
        f"{RESULTS}/convergence/convergence.json",
    log:
        f"{RESULTS}/logs/convergence.log",
    params:
        out=f"{RESULTS}/convergence",
        args=" ".join(config["convergence"].get("args", [])),
        py=PY,
    threads: RANKS
    shell:
        "OMP_NUM_THREADS=1 IHS_PLUGIN={input.plugin} {params.py} -m driver convergence"
        " --out {params.out} {params.args} > {log} 2>&1"
