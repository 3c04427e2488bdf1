# Shared paths and helpers. Every setting is read from `config` here (one place), after the
# schema has checked types and ranges; the cross-field checks the schema cannot express are below.
import json
import os
import re
import shlex
import shutil
import sys
from pathlib import Path

# Paths: no absolute path of the clone is a rule's input, output or param, so a project moved
# (or copied) with its results reruns nothing (snakemake's input and params triggers compare
# them as text). Files of the project are named relative to the working directory
# (project_file); the interpreter, the plugin and the bootstrap script are absolute but enter
# the shell commands as globals ({PY}, {PLUGIN:q}, {BOOTSTRAP:q}), not as params (the code
# trigger compares the unformatted command). Every path in a command is shell-quoted ({...:q}).
ROOT = Path(workflow.basedir).resolve()  # the project root (where the Snakefile is)
RESULTS = config["results"].rstrip("/")


def project_file(path):
    """A file of the project (a path in it, or relative to its root), relative to the working
    directory (see above)."""
    return os.path.relpath(ROOT / path)


PLUGIN = str(ROOT / "build" / "plugin" / "ihsdiskplugin.so")
# The output of rule build_plugin is a stamp, not the plugin. Snakemake deletes the outputs of a
# failed job, and a failed build must leave the last good plugin in place (scripts/bootstrap.sh
# installs a new one only after it passed its check).
PLUGIN_BUILT = project_file("build/plugin/build.done")
BOOTSTRAP = str(ROOT / "scripts" / "bootstrap.sh")
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))
from workflow import plan_checks  # noqa: E402  (the package workflow/, not snakemake's object)
from physics.contracts import DEFAULT_DUMP_FORMAT, HYDRO_JSON  # noqa: E402


def project_python():
    """The project venv's interpreter; the snakemake one if the venv lives elsewhere."""
    venv = ROOT / ".venv" / "bin" / "python"
    return str(venv) if venv.exists() else sys.executable


# The project packages (driver, analysis) are not installed: put the root on the path, so the
# workflow also runs from another working directory (snakemake --directory).
PY = f"env PYTHONPATH={shlex.quote(str(ROOT))} {shlex.quote(project_python())}"


def check_paths():
    """The results folder and the plugin go into LAMMPS commands (driver/lammps_paths.py), and
    the results folder into every output pattern (where snakemake reads braces as wildcards):
    refused here, before anything is planned, if they hold a character these cannot take."""
    from driver.lammps_paths import LammpsPathError, check_lammps_path

    braces = [c for c in "{}" if c in RESULTS]
    if braces:
        raise ValueError(f"config 'results': {RESULTS!r} contains {braces[0]!r}, which snakemake "
                         "reads as a wildcard (allowed: a path without braces)")
    try:
        check_lammps_path(RESULTS, "config 'results':")
        check_lammps_path(PLUGIN, "the project folder: plugin")
    except LammpsPathError as exc:
        raise ValueError(str(exc)) from None


check_paths()


# The analysis code (and the physics base it builds on) is an input of each job that runs it.
# An edit reruns the analyses and figures (seconds); the simulations follow physics/ by the
# numbers they take from it (simulate_settings_record below), not by its text.
ANALYSIS_CODE = sorted(project_file(p) for d in ("analysis", "physics")
                       for p in (ROOT / d).rglob("*.py"))


# --- the plan: scenes, accuracy settings, runs and the config's checks (workflow/plan.py) ----
# A scene is one N-sweep at fixed (phi, alpha) with its folder (runs/, figures/, logs/ in it):
# without `scenes:` the config is one scene whose folder is <results> itself (the short paths a
# user types: <results>/runs/N400/seed1), with it <results>/scenes/<id>. Every check before
# anything is planned or written: a refused config leaves the results folder as it was. The
# checks that start LAMMPS or read every run.json run in the main snakemake process only.
from workflow import plan as _plan  # noqa: E402

PLAN = _plan.Plan(config, RESULTS, PLUGIN, ROOT)
MULTI_SCENE = PLAN.multi_scene
SCENES = PLAN.scenes
SCENE_BY_ID = PLAN.scene_by_id
accuracy = PLAN.accuracy
run_settings = PLAN.run_settings
run_dir = PLAN.run_dir
launcher = PLAN.launcher
check_existing_runs = PLAN.check_existing_runs

ACCURACY = SCENES[0]["accuracy"]
if config.get("stiff_limit") and config["stiff_limit"].get("tolerance") is None:
    # judged against the accuracy target when one is set
    from analysis.stages.stiff_limit import DEFAULT_TOLERANCE

    config["stiff_limit"]["tolerance"] = ACCURACY.get("accuracy") or DEFAULT_TOLERANCE
PLAN.check(main=workflow.is_main_process)
NS = SCENES[0]["N"]     # the sizes of the first (one) scene
SEEDS = sorted(config["seeds"])
RANKS = config["ranks"]
for _scene in SCENES:    # the sizes N: auto picked, and what did not fit (cost bound)
    if _scene["auto"] is not None:
        _notes = "; ".join(_scene["auto"].notes)
        print(f"N auto at phi = {_scene['phi']:g}, alpha = {_scene['alpha']:g}: N = "
              f"{_scene['N']}" + (f" ({_notes})" if _notes else ""), file=sys.stderr)


include: "stiff_limit_grid.smk"  # the stiff-limit grid, checked here too


wildcard_constraints:
    N=r"\d+",
    seed=r"\d+",
    # the folder of one of the config's scenes: the per-scene rules are written once over it
    scene_dir="|".join(re.escape(scene["dir"]) for scene in SCENES),

SCENE_BY_DIR = {scene["dir"]: scene for scene in SCENES}


def implicit_scene(scene):
    """The one scene of a config without `scenes:` (its folder is the results folder)."""
    return scene["dir"] == RESULTS


def scene_of(wildcards):
    """The scene of a per-scene job (its wildcard scene_dir)."""
    return SCENE_BY_DIR[wildcards.scene_dir]


def all_run_dirs():
    return [run_dir(N, s, scene) for scene in SCENES for N in scene["N"] for s in SEEDS]


def hydro_dir(scene, N):
    """The 1D hydrodynamics product of one scene and N (rule hydrodynamics; read by the sweep
    and the run figures, so neither solves it again): one layout, with or without `scenes:`."""
    return f"{RESULTS}/hydro/{scene['id']}/N{N}"


def all_hydro_dirs():
    return [hydro_dir(scene, N) for scene in SCENES for N in scene["N"]]


def scene_run_dirs(scene):
    """The run folders of one scene."""
    return [run_dir(N, s, scene) for N in scene["N"] for s in SEEDS]


def sweep_figure_runs(scene):
    """The run arguments of figure 6 of one scene: its run folders, and for a scene of
    `scenes:` the --scene selection of its part of summary.json after them (in the one
    argument, so that the implicit scene's command stays that of earlier results folders:
    snakemake's code trigger would redraw their figure 6)."""
    if implicit_scene(scene):
        return scene_run_dirs(scene)
    return [*scene_run_dirs(scene), "--scene", str(scene["phi"]), str(scene["alpha"])]


def driver_settings(accuracy_settings=None, scene=None):
    """The driver options shared by every run of a scene (N and seed come from the
    wildcards); the scene is the first unless given, its accuracy settings unless given (the
    stiff-limit grid)."""
    scene = SCENES[0] if scene is None else scene
    acc = scene["accuracy"] if accuracy_settings is None else accuracy_settings
    args = [
        f"--phi {scene['phi']}",
        f"--alpha {scene['alpha']}",
        f"--kappa {acc['kappa']}",
        f"--steps-per-contact {acc['steps_per_contact']}",
        f"--calibrate {'yes' if acc['calibrate'] else 'no'}",
        *([f"--accuracy {acc['accuracy']}"] if acc.get("accuracy") is not None else []),
        f"--tau-end {scene['tau_end']}",
        "--dump-tau " + " ".join(str(t) for t in scene["dump_tau"]),
    ]
    if config.get("chunk_tau") is not None:
        args.append(f"--chunk-tau {config['chunk_tau']}")
    # the driver's default is not passed, so the plans (and settings records) of text runs stay
    if config.get("dump_format", DEFAULT_DUMP_FORMAT) != DEFAULT_DUMP_FORMAT:
        args.append(f"--dump-format {config['dump_format']}")
    return " ".join(args)


def mpi_prefix(wildcards, resources):
    """'<launcher> -n <tasks>' for MPI runs; nothing for one rank (the SLURM executor refuses
    mpi jobs with tasks = 1, so one-rank runs are plain jobs)."""
    if resources.mpi:
        return f"{resources.mpi} -n {resources.tasks}"
    return ""


def analysis_options():
    """Options of `python -m analysis.stages.analyse` set by the config (else its defaults)."""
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
    if MULTI_SCENE:
        snapshot["resolved"]["scenes"] = [
            {"id": sc["id"], "phi": sc["phi"], "alpha": sc["alpha"], "N": sc["N"],
             "tau_end": sc["tau_end"], "dump_tau": sc["dump_tau"], **sc["accuracy"]}
            for sc in SCENES]
    return snapshot


def run_figure_dirs():
    """The per-run figure folders of figure_runs (first seed), of every scene holding the N."""
    return [f"{scene['dir']}/figures/runs/N{N}_seed{SEEDS[0]}" for scene in SCENES
            for N in config.get("figure_runs", []) if N in scene["N"]]


def final_targets():
    targets = [
        f"{RESULTS}/config.yaml",
        f"{RESULTS}/summary.json",
    ]
    # figure 6 of each scene
    targets += [f"{sc['dir']}/figures/fig6_sweep.{ext}" for sc in SCENES for ext in ("png", "pdf")]
    targets += diagram_figure_files()
    targets += run_figure_dirs()
    if config.get("theory_figures", True):
        targets.append(f"{RESULTS}/figures/theory")
    if config["stiff_limit"]["enabled"]:
        targets += [f"{RESULTS}/figures/stiff_limit.png", f"{RESULTS}/figures/stiff_limit.pdf"]
    return targets


def config_snapshot_yaml():
    """resolved_config() as YAML text, keys sorted."""
    import yaml

    return yaml.safe_dump(resolved_config(), sort_keys=True, default_flow_style=None)


# --- what each rule's outputs were made with ------------------------------------------------
# Snakemake's own params trigger lives in .snakemake/metadata, which a copied results folder
# lacks and which may be deleted. So the settings each family of outputs depends on are also a
# file inside the results folder and an input of its rules, named by its content
# (settings/<family>.<digest>.json, workflow/plan_checks.py): a changed setting names a record
# that does not exist yet; its job (rule write_settings_record, settings_records.smk) is forced,
# so what reads the record is made again, also without .snakemake/metadata (a missing file
# alone would not rerun outputs that exist). Planning writes nothing (a dry run, a read-only
# folder): the record is written by that job.

SETTINGS_DIR = f"{RESULTS}/settings"
RECORDS = {}     # record path -> its text, for rule write_settings_record


def settings_record(family, values):
    """Path of the file recording `values`, the settings of one family of outputs."""
    path, text = plan_checks.record_path(SETTINGS_DIR, family, values)
    RECORDS[path] = text
    if not Path(path).exists():
        force_files([path])       # product_checks.smk
    return path


def simulate_settings_record(wildcards):
    """What the runs of one N (of one scene with `scenes:`) depend on: the driver options, the
    plugin's physics fingerprint and the numbers they take from physics/ (box length, Enskog
    rate, contact time, dt: RunSettings.derived()). One record per N: an N or a seed added to
    the config reruns no other run (and so no other analysis). A formula edit that changes a
    number reruns those simulations (the driver starts a run made with other numbers over:
    --plugin-changed restart); a comment edit reruns nothing."""
    scene = scene_of(wildcards)
    N = int(wildcards.N)
    # the implicit scene's record keeps the name of folders made before scenes existed
    family = f"simulate_N{N}" if implicit_scene(scene) else f"simulate_{scene['id']}_N{N}"
    return settings_record(family, {
        "driver": driver_settings(scene=scene), "plugin_fingerprint": _fingerprint(),
        "physics": run_settings(N, min(SEEDS), scene["accuracy"], scene).derived()})


def diagram_figure_files():
    """The stability diagram (analysis/present/figures/diagram_figures.py): k0 against alpha at each
    phi; and k0 against phi at each alpha that has several phi (PNG + PDF each)."""
    stems = ["stability_diagram"]
    alphas = [sc["alpha"] for sc in SCENES]
    if any(alphas.count(a) > 1 for a in alphas):
        stems.append("stability_diagram_phi")
    return [f"{RESULTS}/figures/{stem}.{ext}" for stem in stems for ext in ("png", "pdf")]


def plugin_fingerprint_now():
    """The installed plugin's physics fingerprint (driver/plugin.py), 'not built' without one:
    a rebuild that keeps it (a comment edit) reruns nothing, one that changes it reruns every
    simulation (the driver then starts the runs of the other build over)."""
    from driver.plugin import plugin_fingerprint

    return plugin_fingerprint(PLUGIN) if Path(PLUGIN).is_file() else "not built"


# the settings records' rule; product checks, one sweep per results folder, a read-only folder
include: "settings_records.smk"
include: "product_checks.smk"


if workflow.is_main_process:
    check_one_sweep()
    say_config_changes()
    say_read_only()


# SLURM runs: a check of the cluster's needs before the first submission (executor slurm only)
include: "slurm.smk"
