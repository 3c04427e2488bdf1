"""The pipeline's plan: the scenes of a config, their accuracy settings and runs, and the checks
a config must pass before anything is planned (workflow/rules/common.smk builds one Plan;
plain methods, tested in tests/test_plan.py without snakemake).

The checks that cost more than reading the config (`check_restitution_guard` starts LAMMPS,
`check_existing_runs` reads every run.json, `check_launcher` looks on PATH) run only in the main
snakemake process (`Plan.check(main=workflow.is_main_process)`): a job's inner snakemake (every
SLURM job) trusts the plan it was given.
"""

from __future__ import annotations

import json
import os
import shutil
import shlex
import sys
from pathlib import Path

ACCURACY_KEYS = ("kappa", "steps_per_contact", "calibrate")
SCENE_DEFAULTS = ("N", "tau_end", "dump_tau")


def scene_id(phi, alpha):
    return f"phi{float(phi):g}_alpha{float(alpha):g}"


class Plan:
    """The plan of `config` (schema-checked, defaults filled) for the results folder `results`,
    with the plugin at `plugin` and the project root `root` (a relative launcher is taken from
    it). Builds the scenes (refusing a bad scene); `check` runs the cross-field checks."""

    def __init__(self, config: dict, results: str, plugin, root):
        self.config = config
        self.results = results
        self.plugin = str(plugin)
        self.root = Path(root)
        self.multi_scene = bool(config.get("scenes"))
        self._said = set()     # the accuracy notes printed
        self.scenes = []
        self.scenes = self.resolve_scenes()
        self.scene_by_id = {scene["id"]: scene for scene in self.scenes}

    def check(self, main: bool = True) -> None:
        """Every check of the config before anything is planned or written (a refused config
        leaves the results folder as it was): ValueError with one line naming the key. main:
        this is the main snakemake process (else the costly checks are skipped, see above)."""
        self.check_config()
        accuracy = self.scenes[0]["accuracy"]
        self.check_run_settings(accuracy)
        if main:
            self.check_restitution_guard()
            self.check_existing_runs(accuracy)
            self.check_launcher()



    def accuracy(self, source=None, where="config"):
        """kappa, steps_per_contact and calibrate after applying the preset (a preset wins).
        source: the config (default) or a scene's keys merged over it (scene_accuracy)."""
        source = self.config if source is None else source
        if source.get("accuracy") is not None:      # a target wins over preset and the keys
            from driver.settings import accuracy_setting

            chosen, note = accuracy_setting(source["accuracy"], float(source["alpha"]),
                                            float(source["phi"]), f"{where} 'accuracy'")
            if note and note not in self._said:        # once, though the config is read several times
                self._said.add(note)
                print(note, file=sys.stderr)
            return chosen
        name = source.get("preset")
        if name is None:
            return {key: source.get(key, False) for key in ACCURACY_KEYS}
        table = self.config.get("presets", {})
        if name not in table:
            raise ValueError(
                f"{where} 'preset': {name!r} has no entry in 'presets' (defined: {sorted(table)})"
            )
        return {key: table[name].get(key, False) for key in ACCURACY_KEYS}


    # --- scenes
    # A scene is one N-sweep at fixed (phi, alpha). Without `scenes:` the config is one scene of
    # the top-level phi, alpha, N with the runs in <results>/runs/ (the layout of one sweep);
    # with it, each scene's runs are in <results>/scenes/<id>/runs/. A key a scene does not set is
    # the top-level one.



    def scene_accuracy(self, raw, where):
        """A scene's accuracy: its accuracy target if it sets one; else its preset if it names one;
        else, if it sets any of kappa, steps_per_contact, calibrate, those over the top-level values
        (the top-level accuracy and preset then do not apply); else the top-level accuracy (a
        target chosen at the scene's alpha and phi)."""
        scene = {**self.config, "phi": raw["phi"], "alpha": raw["alpha"]}
        if "preset" in raw or "accuracy" in raw:
            return self.accuracy({**scene, "accuracy": None, **raw}, where)
        if any(key in raw for key in ACCURACY_KEYS):
            return self.accuracy({**scene, "preset": None, "accuracy": None, **raw}, where)
        return self.accuracy(scene, where)


    def scene_sizes(self, N, phi, alpha, where):
        """The scene's sizes: the list as given, or N auto resolved by analysis/measure/regimes.py
        auto_sizes with the config's auto_N; refused when the window holds no size."""
        if N != "auto":
            return sorted(N), None
        from analysis.measure import regimes

        if float(alpha) >= 1.0:
            raise ValueError(f"{where} 'alpha': {alpha} has no instability window for N: auto "
                             "(allowed with N: auto: 0 < alpha < 1)")
        auto_rule = self.config.get("auto_N") or {}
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


    def resolve_scenes(self):
        """Every scene as a dict: id, phi, alpha, N (sorted), tau_end, dump_tau, accuracy, dir
        (the folder holding its runs/), where (how errors name it), auto (regimes.SizeChoice or
        None)."""
        if not self.multi_scene:
            raw_scenes = [{"phi": self.config["phi"], "alpha": self.config["alpha"]}]
        else:
            raw_scenes = self.config["scenes"]
        scenes, seen = [], {}
        for i, raw in enumerate(raw_scenes):
            where = f"config 'scenes'[{i}]" if self.multi_scene else "config"
            phi, alpha = raw["phi"], raw["alpha"]     # as the config spells them (run.json)
            ident = scene_id(phi, alpha)
            if ident in seen:
                raise ValueError(f"{where}: phi = {phi:g}, alpha = {alpha:g} is also scene "
                                 f"{seen[ident]} (allowed: one scene per (phi, alpha); list all "
                                 f"its sizes under that scene's N)")
            seen[ident] = i
            values = {key: raw.get(key, self.config[key]) for key in SCENE_DEFAULTS}
            Ns, auto = self.scene_sizes(values["N"], phi, alpha, where)
            scenes.append({"id": ident, "phi": phi, "alpha": alpha, "N": Ns,
                           "tau_end": values["tau_end"], "dump_tau": list(values["dump_tau"]),
                           "accuracy": self.scene_accuracy(raw, where) if self.multi_scene else self.accuracy(),
                           "dir": f"{self.results}/scenes/{ident}" if self.multi_scene else self.results,
                           "where": where, "auto": auto})
        return scenes


    def check_config(self):
        """Cross-field rules; each error names the field and the allowed range."""
        self.accuracy()
        for scene in self.scenes:
            where, tau_end = scene["where"], scene["tau_end"]
            bad = [t for t in scene["dump_tau"] if t > tau_end]
            if bad:
                raise ValueError(
                    f"{where} 'dump_tau': {bad} lie beyond tau_end = {tau_end} "
                    "(allowed: 0 < dump_tau <= tau_end)"
                )
            fit_min = self.config.get("tau_fit_min")
            if fit_min is not None and fit_min >= tau_end:
                raise ValueError(
                    f"config 'tau_fit_min': {fit_min} is not below tau_end = {tau_end}"
                    + (f" of scene {scene['id']}" if self.multi_scene else "")
                    + " (allowed: 0 < tau_fit_min < tau_end, or null)"
                )
        all_N = sorted({N for scene in self.scenes for N in scene["N"]})
        missing = [n for n in self.config.get("figure_runs", []) if n not in all_N]
        if missing:
            shown = all_N if self.multi_scene else self.config["N"]
            raise ValueError(
                f"config 'figure_runs': {missing} are not in N = {shown} "
                "(allowed: values of N" + (" of some scene)" if self.multi_scene else ")")
            )
        if self.multi_scene and self.config["stiff_limit"]["enabled"]:
            raise ValueError(
                "config 'stiff_limit': enabled with several scenes; the stage reruns one (phi, "
                "alpha) (allowed with scenes: stiff_limit: {enabled: false}; run it on a one-scene "
                "config)")


    def check_run_settings(self, accuracy_settings):
        """Every run's settings through the driver's own validation (driver/settings.py), so that a
        config the driver would refuse (kappa too large for a dilute gas, chunk_tau > 10, ...) fails
        here, before any job starts, instead of in each simulate job."""
        for scene in self.scenes:
            for N in scene["N"]:
                try:
                    self.run_settings(N, min(self.config["seeds"]), scene["accuracy"], scene)
                except ValueError as exc:
                    # the driver's refusal names what to change (e.g. calibrate, more steps per
                    # contact at a low alpha): set it for this scene
                    raise ValueError(f"{scene['where']}, the run with N = {N}: {exc}") from None


    def run_settings(self, N, seed, accuracy_settings, scene=None):
        """The driver's RunSettings of one run of this config (what run.json records); scene:
        the first (the only one without `scenes:`) unless given."""
        from driver.settings import RunSettings

        scene = self.scenes[0] if scene is None else scene
        optional = {} if self.config.get("chunk_tau") is None else {"chunk_tau": self.config["chunk_tau"]}
        if "dump_format" in self.config:      # the simulate rule passes it (common.smk)
            optional["dump_format"] = self.config["dump_format"]
        return RunSettings(N=N, seed=seed, phi=scene["phi"], alpha=scene["alpha"],
                           tau_end=scene["tau_end"], dump_tau=tuple(scene["dump_tau"]),
                           **accuracy_settings, **optional)


    def check_restitution_guard(self):
        """A scene the pair style's restitution guard would refuse in every one of its jobs (an
        uncalibrated dashpot at too few steps per contact for its alpha: e.g. alpha = 0.5 needs
        59 at restitution_tolerance 0.01) is refused here, with the guard's own message: the
        installed plugin is asked once per (alpha, steps_per_contact) of the uncalibrated scenes
        (the discrete collision depends on nothing else). Not checked before the plugin is built
        (the jobs then report it)."""
        todo = {}
        for scene in self.scenes:
            acc = scene["accuracy"]
            if not acc["calibrate"]:
                todo.setdefault((float(scene["alpha"]), int(acc["steps_per_contact"])), scene)
        if not todo or not Path(self.plugin).is_file():
            return
        from driver.lammps_instance import new_lammps
        from driver.plugin import load_plugin
        from driver.scene import box_commands, pair_commands

        for (alpha, nc), scene in todo.items():
            lmp = new_lammps(plugin=False)
            try:
                load_plugin(lmp, Path(self.plugin))
                # the driver's scene (driver.scene), empty: the guard needs only the pair style
                for line in (box_commands(5.0) + pair_commands(alpha, calibrate=False)
                             + [f"timestep {1.0 / nc!r}", "run 0"]):
                    lmp.command(line)
            except Exception as exc:    # LAMMPS raises a bare Exception with the style's message
                message = str(exc).replace("ERROR: ", "").split(" (plugins/")[0]
                raise ValueError(
                    f"{scene['where']} 'calibrate': false at alpha = {alpha:g} and "
                    f"steps_per_contact = {nc}: the pair style refuses it ({message}). Allowed: "
                    f"calibrate: true, or the steps per contact it names") from None
            finally:
                lmp.close()


    def check_existing_runs(self, accuracy_settings, runs=None):
        """A results folder keeps one set of run settings: a run folder whose run.json records
        other settings than this config's is refused here, before anything is written (the driver
        would refuse it anyway, job by job, after the config snapshot and the theory figures had
        been redone for the new settings). Read from run.json itself, so a copied results folder
        or a deleted .snakemake folder is judged the same. runs: (folder, N, seed, accuracy
        settings) of other run families (the stiff-limit grid); default the sweep's runs."""
        from driver.run_record import extends

        if runs is None:
            runs = [(self.run_dir(N, seed, scene), N, seed, scene["accuracy"], scene)
                    for scene in self.scenes for N in scene["N"] for seed in self.config["seeds"]]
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
            wanted = self.run_settings(N, seed, accuracy_settings, *scene).to_dict()
            if extends(recorded, wanted):     # a larger tau_end: the driver carries the run on
                continue
            differs = [f"{k} = {recorded.get(k)!r} in run.json, {v!r} in the config"
                       for k, v in wanted.items() if recorded.get(k) != v]
            if differs:
                clashes.append(f"{Path(folder).relative_to(self.results)} ({', '.join(differs)})")
        if clashes:
            more = f" and {len(clashes) - 1} more" if len(clashes) > 1 else ""
            raise ValueError(
                f"config: {self.results} holds runs made with other settings: {clashes[0]}{more}. "
                f"A results folder keeps one set of run settings: set a new `results:` folder for "
                f"these settings, or delete {Path(runs[0][0]).parent.parent} to redo the runs here")


    def check_launcher(self):
        """The MPI launcher (config 'launcher', used when ranks > 1), checked once here rather than
        failing inside every simulate job."""
        if self.config["ranks"] <= 1:
            return
        words = shlex.split(self.launcher())
        cmd = words[0] if words else ""
        if "/" in cmd:
            if not (Path(cmd).is_file() and os.access(cmd, os.X_OK)):
                raise ValueError(
                    f"config 'launcher': {self.config['launcher']!r} ({cmd}) is not an executable file; "
                    f"it starts the MPI ranks because ranks = {self.config['ranks']} > 1 (a relative path "
                    f"is taken from the project root, e.g. .venv/bin/mpiexec)")
        elif cmd != "srun" and shutil.which(cmd) is None:
            # srun is exempt: SLURM's own launcher, present where SLURM runs the jobs (the SLURM
            # profile sets it), and a dry run of that profile plans on machines without SLURM
            raise ValueError(
                f"config 'launcher': {cmd!r} is not on PATH; it starts the MPI ranks because "
                f"ranks = {self.config['ranks']} > 1 (e.g. .venv/bin/mpiexec, or srun on SLURM)")


    def launcher(self):
        """MPI launcher; a relative path (contains '/') is taken from the project root."""
        cmd = self.config["launcher"]
        words = shlex.split(cmd)
        if words and "/" in words[0] and not Path(words[0]).is_absolute():
            # the launcher's arguments kept; its path quoted (the clone's folder may hold a space)
            return shlex.join([str(self.root / words[0]), *words[1:]])
        return cmd


    def run_dir(self, N, seed, scene=None):
        """A run's folder: <results>/runs/N<N>/seed<seed> of the one scene, or under
        <results>/scenes/<id>/ with `scenes:`."""
        scene = self.scenes[0] if scene is None else scene
        return f"{scene['dir']}/runs/N{N}/seed{seed}"
