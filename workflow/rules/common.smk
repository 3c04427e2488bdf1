# Shared paths and helpers. Every setting is read from `config` here (one place), after the
# schema has checked types and ranges; the cross-field checks the schema cannot express are below.
import sys
from pathlib import Path

ROOT = Path(workflow.basedir).resolve()  # the project root (where the Snakefile is)
RESULTS = config["results"].rstrip("/")
PLUGIN = str(ROOT / "build" / "plugin" / "ihsdiskplugin.so")


def project_python():
    """The project venv's interpreter; the snakemake one if the venv lives elsewhere."""
    venv = ROOT / ".venv" / "bin" / "python"
    return str(venv) if venv.exists() else sys.executable


# The project packages (driver, analysis) are not installed: put the root on the path, so the
# workflow also runs from another working directory (snakemake --directory).
PY = f"env PYTHONPATH={ROOT} {project_python()}"


# The analysis code is an input of each job that runs it. An edit reruns the analyses and
# figures (seconds), never the simulations.
ANALYSIS_CODE = sorted(str(p) for p in (ROOT / "analysis").rglob("*.py"))


ACCURACY_KEYS = ("kappa", "steps_per_contact", "calibrate")


def accuracy():
    """kappa, steps_per_contact and calibrate after applying the preset (a preset wins)."""
    name = config.get("preset")
    if name is None:
        return {key: config.get(key, False) for key in ACCURACY_KEYS}
    table = config.get("presets", {})
    if name not in table:
        raise ValueError(
            f"config 'preset': {name!r} has no entry in 'presets' (defined: {sorted(table)})"
        )
    return {key: table[name].get(key, False) for key in ACCURACY_KEYS}


def check_config():
    """Cross-field rules; each error names the field and the allowed range."""
    bad = [t for t in config["dump_tau"] if t > config["tau_end"]]
    if bad:
        raise ValueError(
            f"config 'dump_tau': {bad} lie beyond tau_end = {config['tau_end']} "
            "(allowed: 0 < dump_tau <= tau_end)"
        )
    fit_min = config.get("tau_fit_min")
    if fit_min is not None and fit_min >= config["tau_end"]:
        raise ValueError(
            f"config 'tau_fit_min': {fit_min} is not below tau_end = {config['tau_end']} "
            "(allowed: 0 < tau_fit_min < tau_end, or null)"
        )
    missing = [n for n in config.get("figure_runs", []) if n not in config["N"]]
    if missing:
        raise ValueError(
            f"config 'figure_runs': {missing} are not in N = {config['N']} "
            "(allowed: values of N)"
        )
    accuracy()


def check_run_settings(accuracy_settings):
    """Every run's settings through the driver's own validation (driver/settings.py), so that a
    config the driver would refuse (kappa too large for a dilute gas, chunk_tau > 10, ...) fails
    here, before any job starts, instead of in each simulate job."""
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))
    from driver.settings import RunSettings

    optional = {} if config.get("chunk_tau") is None else {"chunk_tau": config["chunk_tau"]}
    for N in config["N"]:
        try:
            RunSettings(N=N, seed=min(config["seeds"]), phi=config["phi"], alpha=config["alpha"],
                        tau_end=config["tau_end"], dump_tau=tuple(config["dump_tau"]),
                        **accuracy_settings, **optional)
        except ValueError as exc:
            raise ValueError(f"config, the run with N = {N}: {exc}") from None


check_config()

ACCURACY = accuracy()
check_run_settings(ACCURACY)
NS = sorted(config["N"])
SEEDS = sorted(config["seeds"])
RANKS = config["ranks"]


def launcher():
    """MPI launcher; a relative path (contains '/') is taken from the project root."""
    cmd = config["launcher"]
    if "/" in cmd and not Path(cmd).is_absolute():
        return str(ROOT / cmd)
    return cmd


wildcard_constraints:
    N=r"\d+",
    seed=r"\d+",


def run_dir(N, seed):
    return f"{RESULTS}/runs/N{N}/seed{seed}"


def all_run_dirs():
    return [run_dir(N, s) for N in NS for s in SEEDS]


def driver_settings():
    """The driver options shared by every run (N and seed come from the wildcards)."""
    args = [
        f"--phi {config['phi']}",
        f"--alpha {config['alpha']}",
        f"--kappa {ACCURACY['kappa']}",
        f"--steps-per-contact {ACCURACY['steps_per_contact']}",
        f"--calibrate {'yes' if ACCURACY['calibrate'] else 'no'}",
        f"--tau-end {config['tau_end']}",
        "--dump-tau " + " ".join(str(t) for t in config["dump_tau"]),
    ]
    if config.get("chunk_tau") is not None:
        args.append(f"--chunk-tau {config['chunk_tau']}")
    return " ".join(args)


def mpi_prefix(wildcards, resources):
    """'<launcher> -n <tasks>' for MPI runs; nothing for one rank (the SLURM executor refuses
    mpi jobs with tasks = 1, so one-rank runs are plain jobs)."""
    if resources.mpi:
        return f"{resources.mpi} -n {resources.tasks}"
    return ""


def analysis_options():
    """Options of `python -m analysis.analyse` set by the config (else its defaults)."""
    if config.get("tau_fit_min") is None:
        return ""
    return f"--tau-fit-min {config['tau_fit_min']}"


def figure_N():
    """The N drawn by the theory figures: the first per-run figure N, else the largest N."""
    runs = config.get("figure_runs", [])
    return runs[0] if runs else NS[-1]


def resolved_config():
    """The config as used (preset applied), written next to the results."""
    from snakemake import __version__ as snakemake_version

    snapshot = dict(config)
    snapshot["resolved"] = {**ACCURACY, "N": NS, "seeds": SEEDS, "snakemake": snakemake_version}
    return snapshot


def final_targets():
    targets = [
        f"{RESULTS}/config.yaml",
        f"{RESULTS}/summary.json",
        f"{RESULTS}/figures/fig6_sweep.png",
        f"{RESULTS}/figures/fig6_sweep.pdf",
    ]
    targets += [f"{RESULTS}/figures/runs/N{N}_seed{SEEDS[0]}" for N in config.get("figure_runs", [])]
    if config.get("theory_figures", True):
        targets.append(f"{RESULTS}/figures/theory")
    if config["convergence"]["enabled"]:
        targets.append(f"{RESULTS}/convergence/convergence.json")
    return targets


def config_snapshot_yaml():
    """resolved_config() as YAML text, keys sorted."""
    import yaml

    return yaml.safe_dump(resolved_config(), sort_keys=True, default_flow_style=None)
