"""workflow/plan.py: the plan's refusals as plain calls (milliseconds; tests/test_pipeline.py
keeps one snakemake call per kind of wiring: a refused config, a refused folder)."""
import json
from pathlib import Path

import pytest
import yaml
from snakemake.utils import update_config, validate

from conftest import CommandLog
from workflow.plan import Plan

ROOT = Path(__file__).resolve().parents[1]
PLUGIN = ROOT / "build" / "plugin" / "ihsdiskplugin.so"
SCHEMA = str(ROOT / "workflow" / "schemas" / "config.schema.yaml")


def merged_test_config(overrides=None, files=("config.yaml", "config/test.yaml")):
    """config.yaml with config/test.yaml (and `overrides`) over it, as snakemake merges them,
    the schema's defaults filled in (the Snakefile's validate)."""
    config = {}
    for name in files:
        update_config(config, yaml.safe_load((ROOT / name).read_text()))
    update_config(config, overrides or {})
    validate(config, SCHEMA)
    return config


def plan_of(overrides=None, results="results/test", scenes=False):
    files = ("config.yaml", "config/test.yaml") + (("config/test_scenes.yaml",) if scenes else ())
    return Plan(merged_test_config(overrides, files), results, PLUGIN, ROOT)


def refusal(overrides, scenes=False, main=True) -> str:
    with pytest.raises(ValueError) as error:
        plan_of(overrides, scenes=scenes).check(main=main)
    return str(error.value)


def test_the_test_config_passes_and_plans_its_runs():
    plan = plan_of()
    plan.check()
    assert [s["N"] for s in plan.scenes] == [[30, 60]]
    assert plan.run_dir(60, 2) == "results/test/runs/N60/seed2"
    assert plan.scenes[0]["accuracy"] == {"kappa": 0.05, "steps_per_contact": 10,
                                          "calibrate": True}


@pytest.mark.parametrize("override, message", [
    ({"dump_tau": [1, 20]}, "config 'dump_tau': [20] lie beyond tau_end = 10"),
    ({"tau_fit_min": 10}, "config 'tau_fit_min': 10 is not below tau_end = 10"),
    ({"figure_runs": [400]}, "config 'figure_runs': [400] are not in N = [30, 60]"),
    # the driver's own rules, at plan time: kappa = 0.05 is too soft for a dilute gas ...
    ({"phi": 0.01}, "the run with N = 30: kappa = 0.05 at phi = 0.01"),
    ({"chunk_tau": 20}, "chunk_tau must be in (0, 10]"),       # ... and chunk_tau <= 10
])
def test_a_bad_config_is_refused_naming_the_field(override, message):
    assert message in refusal(override)


@pytest.mark.parametrize("override, message", [
    ({"auto_N": {"N_max": 100}, "scenes": [{"phi": 0.4, "alpha": 0.95, "N": "auto"}]},
     "config 'scenes'[0] 'N': auto finds no size inside the window"),
    ({"scenes": [{"phi": 0.4, "alpha": 0.85}, {"phi": 0.4, "alpha": 0.85, "N": [40]}]},
     "config 'scenes'[1]: phi = 0.4, alpha = 0.85 is also scene 0"),
    ({"stiff_limit": {"enabled": True, "N": 30, "kappas": [0.1]}},
     "config 'stiff_limit': enabled with several scenes"),
    ({"scenes": [{"phi": 0.4, "alpha": 0.85, "tau_end": 5}]}, "config 'scenes'[0] 'dump_tau'"),
    # the driver's rules per scene: kappa 0.05 is too soft at phi = 0.01
    ({"scenes": [{"phi": 0.01, "alpha": 0.85}]}, "config 'scenes'[0], the run with N = 30"),
])
def test_a_bad_scene_is_refused_naming_the_parameter(override, message):
    assert message in refusal(override, scenes=True)


GUARDED = {"scenes": [{"phi": 0.4, "alpha": 0.85},
                      {"phi": 0.4, "alpha": 0.5, "N": [30], "steps_per_contact": 5,
                       "calibrate": False}]}


@pytest.mark.skipif(not PLUGIN.is_file(), reason="needs the built plugin (scripts/bootstrap.sh)")
def test_the_restitution_guard_asks_the_plugin_in_the_main_process_only(monkeypatch):
    # alpha 0.5 uncalibrated at 5 steps per contact: the pair style's own message
    assert ("config 'scenes'[1] 'calibrate': false at alpha = 0.5 and steps_per_contact = 5: "
            "the pair style refuses it (Pair ihs/disk: timestep") in refusal(GUARDED, scenes=True)
    # a job's inner snakemake starts no LAMMPS at plan time
    import driver.lammps_instance

    def no_lammps(*args, **kwargs):
        raise AssertionError("LAMMPS started outside the main process")

    monkeypatch.setattr(driver.lammps_instance, "new_lammps", no_lammps)
    plan_of(GUARDED, scenes=True).check(main=False)


def test_the_restitution_guard_asks_the_drivers_scene_builder(monkeypatch, tmp_path):
    # one text of the pair style (driver.scene): the guard runs the lines the driver runs
    import driver.lammps_instance
    import driver.plugin
    from driver import scene

    lmp = CommandLog()
    monkeypatch.setattr(driver.lammps_instance, "new_lammps", lambda plugin=False: lmp)
    monkeypatch.setattr(driver.plugin, "load_plugin", lambda lmp, path: None)
    monkeypatch.setattr(scene, "pair_commands", lambda alpha, **kw: [f"pair {alpha} {kw}"])
    plugin = tmp_path / "ihsdiskplugin.so"
    plugin.write_text("")
    files = ("config.yaml", "config/test.yaml", "config/test_scenes.yaml")
    Plan(merged_test_config(GUARDED, files), "results/test", plugin, ROOT).check_restitution_guard()
    assert "pair 0.5 {'calibrate': False}" in lmp.commands
    assert lmp.commands[:8] == scene.box_commands(5.0)


@pytest.mark.parametrize("launcher, message", [
    (".venv/bin/mpiexec-missing", "is not an executable file"),
    ("no-such-mpirun", "is not on PATH"),
])
def test_a_wrong_mpi_launcher_is_refused_with_more_than_one_rank(launcher, message):
    text = refusal({"ranks": 2, "launcher": launcher})
    assert "config 'launcher'" in text and message in text and "ranks = 2" in text
    plan_of({"launcher": launcher}).check()     # one rank: the launcher is not used


def finished_runs(results: Path, plan: Plan) -> None:
    """run.json of every run of `plan` as a finished driver leaves it."""
    for scene in plan.scenes:
        for N in scene["N"]:
            for seed in plan.config["seeds"]:
                folder = results / f"runs/N{N}/seed{seed}"
                folder.mkdir(parents=True)
                record = plan.run_settings(N, seed, scene["accuracy"], scene).to_dict()
                (folder / "run.json").write_text(json.dumps({**record, "status": "complete"}))


def test_gz_runs_are_the_gz_configs_own_runs(tmp_path):
    # a driver given --dump-format gz (the simulate rule's option) records "gz": the same
    # config planned again over its finished runs (one more N, a rerun) must not refuse them
    results = tmp_path / "results"
    finished_runs(results, plan_of(results=str(results)))
    for record in results.glob("runs/*/*/run.json"):
        record.write_text(json.dumps({**json.loads(record.read_text()), "dump_format": "gz"}))
    Plan(merged_test_config({"dump_format": "gz"}), str(results), PLUGIN, ROOT).check()
    with pytest.raises(ValueError, match="dump_format = 'gz' in run.json, 'text' in the config"):
        Plan(merged_test_config(), str(results), PLUGIN, ROOT).check()


def test_runs_of_other_settings_are_refused_in_the_main_process_only(tmp_path):
    results = tmp_path / "results"
    finished_runs(results, plan_of(results=str(results)))
    changed = Plan(merged_test_config({"alpha": 0.9}), str(results), PLUGIN, ROOT)
    with pytest.raises(ValueError) as error:
        changed.check()
    assert "holds runs made with other settings" in str(error.value)
    assert "alpha = 0.85 in run.json, 0.9 in the config" in str(error.value)
    assert "new `results:` folder" in str(error.value)
    changed.check(main=False)       # a job's inner snakemake reads no run.json
    # a larger tau_end carries the runs on (driver/run_record.py extends): not refused
    Plan(merged_test_config({"tau_end": 20}), str(results), PLUGIN, ROOT).check()
