# Stiffness-convergence check (included only when config convergence.enabled is true): the
# driver's `convergence` command at the sweep's phi, alpha and calibrate, over its own grid of
# kappa x steps per contact (N and the grid at the command's defaults; config convergence.args
# come last and override any of them, e.g. ["--N", "1000", "--seeds", "1", "2"]).


rule convergence:
    input:
        plugin=PLUGIN,
    output:
        f"{RESULTS}/convergence/convergence.json",
    log:
        f"{RESULTS}/logs/convergence.log",
    params:
        out=f"{RESULTS}/convergence",
        scene=(
            f"--phi {config['phi']} --alpha {config['alpha']}"
            f" --calibrate {'yes' if ACCURACY['calibrate'] else 'no'}"
        ),
        args=" ".join(config["convergence"].get("args", [])),
        py=PY,
    threads: RANKS
    shell:
        "OMP_NUM_THREADS=1 IHS_PLUGIN={input.plugin} {params.py} -m driver convergence"
        " --out {params.out} {params.scene} {params.args} > {log} 2>&1"
