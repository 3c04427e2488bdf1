# Shared paths and helpers. Every setting is read from `config` here (one place), after the
# schema has checked types and ranges; the cross-field checks the schema cannot express are below.
import json
import os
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


ACCURACY_KEYS = ("kappa", "steps_per_contact", "calibrate")
_SAID = set()     # the accuracy notes printed


def accuracy(source=None, where="config"):
    """kappa, steps_per_contact and calibrate after applying the preset (a preset wins).
    source: the config (default) or a scene's keys merged over it (scene_accuracy)."""
    source = config if source is None else source
    if source.get("accuracy") is not None:      # a target wins over preset and the keys
        from driver.settings import accuracy_setting

        chosen, note = accuracy_setting(source["accuracy"], float(source["alpha"]),
                                        float(source["phi"]), f"{where} 'accuracy'")
        if note and note not in _SAID:        # once, though the config is read several times
            _SAID.add(note)
            print(note, file=sys.stderr)
        return chosen
    name = source.get("preset")
    if name is None:
        return {key: source.get(key, False) for key in ACCURACY_KEYS}
    table = config.get("presets", {})
    if name not in table:
        raise ValueError(
            f"{where} 'preset': {name!r} has no entry in 'presets' (defined: {sorted(table)})"
        )
    return {key: table[name].get(key, False) for key in ACCURACY_KEYS}


# --- scenes -------------------------------------------------------------------------------
# A scene is one N-sweep at fixed (phi, alpha). Without `scenes:` the config is one scene of
# the top-level phi, alpha, N with the runs in <results>/runs/ (the layout of one sweep);
# with it, each scene's runs are in <results>/scenes/<id>/runs/. A key a scene does not set is
# the top-level one.
MULTI_SCENE = bool(config.get("scenes"))
SCENE_DEFAULTS = ("N", "tau_end", "dump_tau")


def scene_id(phi, alpha):
    return f"phi{float(phi):g}_alpha{float(alpha):g}"


def scene_accuracy(raw, where):
    """A scene's accuracy: its accuracy target if it sets one; else its preset if it names one;
    else, if it sets any of kappa, steps_per_contact, calibrate, those over the top-level values
    (the top-level accuracy and preset then do not apply); else the top-level accuracy (a
    target chosen at the scene's alpha and phi)."""
    scene = {**config, "phi": raw["phi"], "alpha": raw["alpha"]}
    if "preset" in raw or "accuracy" in raw:
        return accuracy({**scene, "accuracy": None, **raw}, where)
    if any(key in raw for key in ACCURACY_KEYS):
        return accuracy({**scene, "preset": None, "accuracy": None, **raw}, where)
    return accuracy(scene, where)


def scene_sizes(N, phi, alpha, where):
    """The scene's sizes: the list as given, or N auto resolved by analysis/measure/regimes.py
    auto_sizes with the config's auto_N; refused when the window holds no size."""
    if N != "auto":
        return sorted(N), None
    from analysis.measure import regimes

    if float(alpha) >= 1.0:
        raise ValueError(f"{where} 'alpha': {alpha} has no instability window for N: auto "
                         "(allowed with N: auto: 0 < alpha < 1)")
    auto_rule = config.get("auto_N") or {}
    try:
        choice = regimes.auto_sizes(phi, alpha, **auto_rule)
    except ValueError as exc:
        raise ValueError(f"config 'auto_N': {exc}") from None
    if not choice.inside:
        m2 = regimes.K_MARGIN ** 2
        raise ValueError(
            f"{where} 'N': auto finds no size inside the window at phi = {phi}, alpha = "
            f"{alpha}: k*_H < k0 < k*_perp is {choice.window.N_shear:.0f} < N < "
            f"{choice.window.N_heat:.0f}, and with the margin it needs N in "
            f"[{choice.window.N_shear * m2:.0f}, {choice.window.N_heat / m2:.0f}] within "
            f"auto_N's [N_min, N_max] = [{auto_rule.get('N_min', regimes.N_MIN_DEFAULT)}, "
            f"{auto_rule.get('N_max', regimes.N_MAX_DEFAULT)}] (allowed: N_min and N_max around "
            f"that interval, or a list of N)")
    return choice.sizes, choice


def resolve_scenes():
    """Every scene as a dict: id, phi, alpha, N (sorted), tau_end, dump_tau, accuracy, dir
    (the folder holding its runs/), where (how errors name it), auto (regimes.SizeChoice or
    None)."""
    if not MULTI_SCENE:
        raw_scenes = [{"phi": config["phi"], "alpha": config["alpha"]}]
    else:
        raw_scenes = config["scenes"]
    scenes, seen = [], {}
    for i, raw in enumerate(raw_scenes):
        where = f"config 'scenes'[{i}]" if MULTI_SCENE else "config"
        phi, alpha = raw["phi"], raw["alpha"]     # as the config spells them (run.json)
        ident = scene_id(phi, alpha)
        if ident in seen:
            raise ValueError(f"{where}: phi = {phi:g}, alpha = {alpha:g} is also scene "
                             f"{seen[ident]} (allowed: one scene per (phi, alpha); list all "
                             f"its sizes under that scene's N)")
        seen[ident] = i
        values = {key: raw.get(key, config[key]) for key in SCENE_DEFAULTS}
        Ns, auto = scene_sizes(values["N"], phi, alpha, where)
        scenes.append({"id": ident, "phi": phi, "alpha": alpha, "N": Ns,
                       "tau_end": values["tau_end"], "dump_tau": list(values["dump_tau"]),
                       "accuracy": scene_accuracy(raw, where) if MULTI_SCENE else accuracy(),
                       "dir": f"{RESULTS}/scenes/{ident}" if MULTI_SCENE else RESULTS,
                       "where": where, "auto": auto})
    return scenes


def check_config():
    """Cross-field rules; each error names the field and the allowed range."""
    accuracy()
    for scene in SCENES:
        where, tau_end = scene["where"], scene["tau_end"]
        bad = [t for t in scene["dump_tau"] if t > tau_end]
        if bad:
            raise ValueError(
                f"{where} 'dump_tau': {bad} lie beyond tau_end = {tau_end} "
                "(allowed: 0 < dump_tau <= tau_end)"
            )
        fit_min = config.get("tau_fit_min")
        if fit_min is not None and fit_min >= tau_end:
            raise ValueError(
                f"config 'tau_fit_min': {fit_min} is not below tau_end = {tau_end}"
                + (f" of scene {scene['id']}" if MULTI_SCENE else "")
                + " (allowed: 0 < tau_fit_min < tau_end, or null)"
            )
    all_N = sorted({N for scene in SCENES for N in scene["N"]})
    missing = [n for n in config.get("figure_runs", []) if n not in all_N]
    if missing:
        shown = all_N if MULTI_SCENE else config["N"]
        raise ValueError(
            f"config 'figure_runs': {missing} are not in N = {shown} "
            "(allowed: values of N" + (" of some scene)" if MULTI_SCENE else ")")
        )
    if MULTI_SCENE and config["stiff_limit"]["enabled"]:
        raise ValueError(
            "config 'stiff_limit': enabled with several scenes; the stage reruns one (phi, "
            "alpha) (allowed with scenes: stiff_limit: {enabled: false}; run it on a one-scene "
            "config)")


def check_run_settings(accuracy_settings):
    """Every run's settings through the driver's own validation (driver/settings.py), so that a
    config the driver would refuse (kappa too large for a dilute gas, chunk_tau > 10, ...) fails
    here, before any job starts, instead of in each simulate job."""
    for scene in SCENES:
        for N in scene["N"]:
            try:
                run_settings(N, min(config["seeds"]), scene["accuracy"], scene)
            except ValueError as exc:
                # the driver's refusal names what to change (e.g. calibrate, more steps per
                # contact at a low alpha): set it for this scene
                raise ValueError(f"{scene['where']}, the run with N = {N}: {exc}") from None


def run_settings(N, seed, accuracy_settings, scene=None):
    """The driver's RunSettings of one run of this config (what run.json records); scene:
    the first (the only one without `scenes:`) unless given."""
    from driver.settings import RunSettings

    scene = SCENES[0] if scene is None else scene
    optional = {} if config.get("chunk_tau") is None else {"chunk_tau": config["chunk_tau"]}
    return RunSettings(N=N, seed=seed, phi=scene["phi"], alpha=scene["alpha"],
                       tau_end=scene["tau_end"], dump_tau=tuple(scene["dump_tau"]),
                       **accuracy_settings, **optional)


def check_restitution_guard():
    """A scene the pair style's restitution guard would refuse in every one of its jobs (an
    uncalibrated dashpot at too few steps per contact for its alpha: e.g. alpha = 0.5 needs
    59 at restitution_tolerance 0.01) is refused here, with the guard's own message: the
    installed plugin is asked once per (alpha, steps_per_contact) of the uncalibrated scenes
    (the discrete collision depends on nothing else). Not checked before the plugin is built
    (the jobs then report it)."""
    todo = {}
    for scene in SCENES:
        acc = scene["accuracy"]
        if not acc["calibrate"]:
            todo.setdefault((float(scene["alpha"]), int(acc["steps_per_contact"])), scene)
    if not todo or not Path(PLUGIN).is_file():
        return
    from driver.lammps_instance import new_lammps
    from driver.plugin import load_plugin

    for (alpha, nc), scene in todo.items():
        lmp = new_lammps(plugin=False)
        try:
            load_plugin(lmp, Path(PLUGIN))
            for line in ["units lj", "dimension 2", "atom_style atomic",
                         "region box block 0 5 0 5 -0.5 0.5", "create_box 1 box", "mass 1 1.0",
                         "comm_modify vel yes", "pair_style ihs/disk calibrate no",
                         f"pair_coeff * * restitution {alpha} contact_time 1.0 diameter 1.0",
                         f"timestep {1.0 / nc!r}", "run 0"]:
                lmp.command(line)
        except Exception as exc:    # LAMMPS raises a bare Exception with the style's message
            message = str(exc).replace("ERROR: ", "").split(" (plugins/")[0]
            raise ValueError(
                f"{scene['where']} 'calibrate': false at alpha = {alpha:g} and "
                f"steps_per_contact = {nc}: the pair style refuses it ({message}). Allowed: "
                f"calibrate: true, or the steps per contact it names") from None
        finally:
            lmp.close()


def check_existing_runs(accuracy_settings, runs=None):
    """A results folder keeps one set of run settings: a run folder whose run.json records
    other settings than this config's is refused here, before anything is written (the driver
    would refuse it anyway, job by job, after the config snapshot and the theory figures had
    been redone for the new settings). Read from run.json itself, so a copied results folder
    or a deleted .snakemake folder is judged the same. runs: (folder, N, seed, accuracy
    settings) of other run families (the stiff-limit grid); default the sweep's runs."""
    from driver.run_record import extends

    if runs is None:
        runs = [(run_dir(N, seed, scene), N, seed, scene["accuracy"], scene)
                for scene in SCENES for N in scene["N"] for seed in config["seeds"]]
    clashes = []
    for folder, N, seed, accuracy_settings, *scene in runs:
        path = Path(folder) / "run.json"
        if not path.is_file():
            continue
        try:
            recorded = json.loads(path.read_text())
        except (OSError, ValueError):
            # that run's job reports it (the driver names the file and what to do); the
            # other runs go on
            continue
        if not isinstance(recorded, dict):
            continue
        wanted = run_settings(N, seed, accuracy_settings, *scene).to_dict()
        if extends(recorded, wanted):     # a larger tau_end: the driver carries the run on
            continue
        differs = [f"{k} = {recorded.get(k)!r} in run.json, {v!r} in the config"
                   for k, v in wanted.items() if recorded.get(k) != v]
        if differs:
            clashes.append(f"{Path(folder).relative_to(RESULTS)} ({', '.join(differs)})")
    if clashes:
        more = f" and {len(clashes) - 1} more" if len(clashes) > 1 else ""
        raise ValueError(
            f"config: {RESULTS} holds runs made with other settings: {clashes[0]}{more}. "
            f"A results folder keeps one set of run settings: set a new `results:` folder for "
            f"these settings, or delete {Path(runs[0][0]).parent.parent} to redo the runs here")


def check_launcher():
    """The MPI launcher (config 'launcher', used when ranks > 1), checked once here rather than
    failing inside every simulate job."""
    if config["ranks"] <= 1:
        return
    words = shlex.split(launcher())
    cmd = words[0] if words else ""
    if "/" in cmd:
        if not (Path(cmd).is_file() and os.access(cmd, os.X_OK)):
            raise ValueError(
                f"config 'launcher': {config['launcher']!r} ({cmd}) is not an executable file; "
                f"it starts the MPI ranks because ranks = {config['ranks']} > 1 (a relative path "
                f"is taken from the project root, e.g. .venv/bin/mpiexec)")
    elif cmd != "srun" and shutil.which(cmd) is None:
        # srun is exempt: SLURM's own launcher, present where SLURM runs the jobs (the SLURM
        # profile sets it), and a dry run of that profile plans on machines without SLURM
        raise ValueError(
            f"config 'launcher': {cmd!r} is not on PATH; it starts the MPI ranks because "
            f"ranks = {config['ranks']} > 1 (e.g. .venv/bin/mpiexec, or srun on SLURM)")


def launcher():
    """MPI launcher; a relative path (contains '/') is taken from the project root."""
    cmd = config["launcher"]
    words = shlex.split(cmd)
    if words and "/" in words[0] and not Path(words[0]).is_absolute():
        # the launcher's arguments kept; its path quoted (the clone's folder may hold a space)
        return shlex.join([str(ROOT / words[0]), *words[1:]])
    return cmd


def run_dir(N, seed, scene=None):
    """A run's folder: <results>/runs/N<N>/seed<seed> of the one scene, or under
    <results>/scenes/<id>/ with `scenes:`."""
    scene = SCENES[0] if scene is None else scene
    return f"{scene['dir']}/runs/N{N}/seed{seed}"


# Every check before anything is planned or written: a refused config leaves the results
# folder as it was.
SCENES = resolve_scenes()
SCENE_BY_ID = {scene["id"]: scene for scene in SCENES}
check_config()

ACCURACY = accuracy() if not MULTI_SCENE else SCENES[0]["accuracy"]
if config.get("stiff_limit") and config["stiff_limit"].get("tolerance") is None:
    # judged against the accuracy target when one is set
    from analysis.stages.stiff_limit import DEFAULT_TOLERANCE

    config["stiff_limit"]["tolerance"] = ACCURACY.get("accuracy") or DEFAULT_TOLERANCE
check_run_settings(ACCURACY)
check_restitution_guard()
check_existing_runs(ACCURACY)
check_launcher()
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


def all_run_dirs():
    return [run_dir(N, s, scene) for scene in SCENES for N in scene["N"] for s in SEEDS]


def scene_run_dirs(ident):
    """The run folders of scene `ident` (`scenes:`)."""
    scene = SCENE_BY_ID[ident]
    return [run_dir(N, s, scene) for N in scene["N"] for s in SEEDS]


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
    if not MULTI_SCENE:
        return [f"{RESULTS}/figures/runs/N{N}_seed{SEEDS[0]}" for N in config.get("figure_runs", [])]
    return [f"{scene['dir']}/figures/runs/N{N}_seed{SEEDS[0]}" for scene in SCENES
            for N in config.get("figure_runs", []) if N in scene["N"]]


def final_targets():
    targets = [
        f"{RESULTS}/config.yaml",
        f"{RESULTS}/summary.json",
    ]
    if not MULTI_SCENE:   # figure 6 of the one N-sweep, or of each scene
        targets += [f"{RESULTS}/figures/fig6_sweep.png", f"{RESULTS}/figures/fig6_sweep.pdf"]
    else:
        targets += [f"{sc['dir']}/figures/fig6_sweep.{ext}" for sc in SCENES
                    for ext in ("png", "pdf")]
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
    ident = dict(wildcards.items()).get("scene")
    scene = SCENES[0] if ident is None else SCENE_BY_ID[ident]
    N = int(wildcards.N)
    family = f"simulate_N{N}" if ident is None else f"simulate_{ident}_N{N}"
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
