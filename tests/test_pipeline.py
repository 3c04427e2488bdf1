"""The Snakemake pipeline: lint, dry runs of the shipped configs (local and SLURM), refusal of
bad configs, and an end-to-end run of config/test.yaml (CI runs it: ~1-3 min).

Every snakemake call runs with --directory in a temporary folder, so the tests neither write
into the project's results/ nor take the project's .snakemake lock. A call costs ~5-20 s
(snakemake start-up and DAG building on a loaded 2-core machine).
"""
import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from conftest import PIPELINE_CONFIGS, job_counts, snakemake
from physics.contracts import HYDRO_JSON

ROOT = Path(__file__).resolve().parents[1]
# The only lint left: no conda env/container per rule. Justified: the project venv (pinned in
# requirements.lock, built by scripts/bootstrap.sh) is the one environment of every rule.
# conda: the project's venv is the environment. The three globals: absolute paths of the clone
# (interpreter, plugin, bootstrap script) enter the commands as globals, not params, so that a
# moved clone reruns nothing (snakemake's params trigger compares params as text; its code
# trigger compares the command before they are filled in: workflow/rules/common.smk)
ACCEPTED_LINTS = {"Specify a conda environment or container for each rule."} | {
    f"Shell command directly uses variable {name} from outside of the rule"
    for name in ("PY", "PLUGIN", "BOOTSTRAP")}

# a path in a planned command, as the rules quote it (shlex.quote: '...' where it has a space)
WORD = r"(?:'[^']*'|\S+)"
PYTHON_WORD = r"(?:'[^']*python'|\S+python)"


@pytest.fixture
def tmp_path(snakemake_workdir):
    """Every test here runs snakemake: conftest's private folder, not pytest's tmp_path."""
    return snakemake_workdir


def first_job_block(output: str, rule: str) -> str:
    # indented when the job is part of a group job (the SLURM profile groups simulations)
    match = re.search(rf"^\s*(?:local)?rule {rule}:\n(.*?)(?:\n\n|\Z)", output, re.M | re.S)
    assert match, f"no job of rule {rule} in the dry run"
    return match.group(1)


def resources_of(block: str) -> dict:
    line = re.search(r"^\s*resources: (.*)$", block, re.M).group(1)
    out = {}
    for item in line.split(", "):
        key, _, value = item.partition("=")
        out[key] = int(value) if value.isdigit() else value
    return out


def test_lint_is_clean_but_for_the_justified_conda_lint(tmp_path):
    result = snakemake(tmp_path, "--lint")
    lints = set(re.findall(r"^    \* (.*?):?$", result.stdout + result.stderr, re.M))
    assert lints, "expected the lint report (at least the conda lint)"
    assert lints <= ACCEPTED_LINTS, f"unexpected lints: {lints - ACCEPTED_LINTS}"


def test_default_config_dry_run_plans_every_run(tmp_path):
    result = snakemake(tmp_path, "-n", "--profile", str(ROOT / "profiles" / "local"))
    assert result.returncode == 0, result.stderr[-3000:]
    counts = job_counts(result.stdout + result.stderr)
    # config.yaml: N in {100, 200, 400} x seeds {1, 2}
    expected = {"simulate": 6, "analyse": 6, "sweep": 1, "sweep_figures": 1, "theory_figures": 1,
                "run_figures": 1, "config_snapshot": 1}
    assert {rule: counts.get(rule) for rule in expected} == expected, result.stdout[-3000:]


def test_test_config_dry_run_with_slurm_profile_renders_a_one_task_job(tmp_path):
    from snakemake_executor_plugin_slurm.submit_string import get_submit_command

    result = snakemake(tmp_path, "-n", "-p", "--profile", str(ROOT / "profiles" / "slurm"),
                       *PIPELINE_CONFIGS["test"])
    assert result.returncode == 0, result.stderr[-3000:]
    out = result.stdout + result.stderr
    assert job_counts(out)["simulate"] == 4
    block = first_job_block(out, "simulate")
    resources = resources_of(block)
    assert resources["tasks"] == 1 and not resources.get("mpi")  # plain job: mpi empty
    # one rank: no launcher in front of python
    shell = re.search(r"^Shell command: (.*)$", out, re.M).group(1)
    assert "srun" not in shell.split("-m driver")[0]
    sbatch = render_sbatch(get_submit_command, resources, threads=1)
    assert "--ntasks=1" in sbatch and "--cpus-per-task=1" in sbatch


def test_paper_config_with_mpi_renders_srun_and_ntasks(tmp_path):
    """SLURM dry run of the paper config at 2 ranks per run.

    No SLURM here: the dry run shows the resources and shell command the executor would get,
    and the sbatch line is rendered by the executor plugin's own get_submit_command from those
    resources (what cannot be checked: sbatch accepting it on a real cluster).
    """
    from snakemake_executor_plugin_slurm.submit_string import get_submit_command

    result = snakemake(tmp_path, "-n", "-p", "--profile", str(ROOT / "profiles" / "slurm"),
                       *PIPELINE_CONFIGS["paper"], "--config", "ranks=2", "launcher=srun")
    assert result.returncode == 0, result.stderr[-3000:]
    out = result.stdout + result.stderr
    counts = job_counts(out)
    assert counts["simulate"] == 7 * 5  # 7 sizes x 5 seeds
    block = first_job_block(out, "simulate")
    resources = resources_of(block)
    assert resources["tasks"] == 2 and resources["mpi"] == "srun"
    assert resources["cpus_per_task"] == 1
    assert re.search(rf"srun -n 2 env PYTHONPATH={WORD} {PYTHON_WORD} -m driver run", out)
    import yaml
    balanced = yaml.safe_load((ROOT / "config.yaml").read_text())["presets"]["balanced"]
    # the 'balanced' preset of config.yaml was applied
    assert (f"--kappa {balanced['kappa']} --steps-per-contact {balanced['steps_per_contact']} "
            f"--calibrate {'yes' if balanced['calibrate'] else 'no'}") in out
    # threads (= ranks, the local core count) is printed only when > 1; sbatch ignores it here
    # because cpus_per_task = 1 is set: one core per MPI task
    threads = re.search(r"^\s*threads: (\d+)$", block, re.M)
    sbatch = render_sbatch(get_submit_command, resources, int(threads.group(1)) if threads else 2)
    assert "--ntasks=2" in sbatch and "--cpus-per-task=1" in sbatch
    # the profile's default resources reach sbatch
    defaults = yaml.safe_load((ROOT / "profiles" / "slurm" / "config.yaml").read_text())
    defaults = defaults["default-resources"]
    assert f"-t {defaults['runtime']}" in sbatch
    assert f"--mem-per-cpu {defaults['mem_mb_per_cpu']}" in sbatch
    # SIGTERM before the time limit, so that the drivers checkpoint (driver/signals.py)
    assert re.search(r" --signal=TERM@\d+", sbatch), sbatch


class _Resources(dict):
    __getattr__ = dict.__getitem__


class _StubJob:
    def __init__(self, resources, threads):
        self.resources = _Resources(resources)
        self.threads = threads


def render_sbatch(get_submit_command, resources, threads):
    params = {"run_uuid": "uuid", "slurm_logfile": "slurm.log", "comment_str": "rule_simulate",
              "account": f"-A '{resources.get('slurm_account', '')}'",
              "partition": f"-p '{resources.get('slurm_partition', '')}'", "workdir": "/work"}
    resources = {k: v for k, v in resources.items() if v != "<TBD>"}
    return get_submit_command(_StubJob(resources, threads), params)


# one refusal of each source through snakemake (the wiring: refused before anything ran); the
# plan's refusals one by one: tests/test_plan.py, the schema's: tests/test_config_check.py
@pytest.mark.parametrize("override, message", [
    ("phi: 0.9", "'phi'"),                                   # schema: above 0.75
    ("dump_tau: [1, 20]", "config 'dump_tau'"),              # the plan: beyond tau_end = 10
])
def test_bad_config_is_refused_naming_the_field(tmp_path, override, message):
    # a YAML file, as a user writes one (--config lists work too: tests/test_config_check.py)
    bad = tmp_path / "bad.yaml"
    bad.write_text(override + "\n")
    result = snakemake(tmp_path, "-n", "--configfile", str(ROOT / "config" / "test.yaml"),
                       str(bad))
    assert result.returncode != 0
    assert message in result.stdout + result.stderr, result.stdout + result.stderr
    assert not (tmp_path / "results").exists()  # refused before anything ran


def test_a_good_override_file_passes(tmp_path):
    # the same mechanism with valid values plans jobs: the refusals above are the values'
    good = tmp_path / "good.yaml"
    good.write_text("dump_tau: [1, 2, 10]\ntau_fit_min: 5\nfigure_runs: [30]\n")
    result = snakemake(tmp_path, "-n", "--configfile", str(ROOT / "config" / "test.yaml"),
                       str(good))
    assert result.returncode == 0, result.stderr
    assert job_counts(result.stdout)["simulate"] == 4


def merged_test_config(overrides=None):
    """config.yaml with config/test.yaml over it, as snakemake merges them."""
    import yaml
    from snakemake.utils import update_config
    config = {}
    for name in ("config.yaml", "config/test.yaml"):
        update_config(config, yaml.safe_load((ROOT / name).read_text()))
    update_config(config, overrides or {})
    return config


def fake_finished_runs(workdir, config):
    """run.json of every run of `config` as a finished driver leaves it (settings, status), and
    the folder's config snapshot and a theory figure: a results folder made earlier."""
    from driver.settings import RunSettings
    results = workdir / config["results"]
    for N in config["N"]:
        for seed in config["seeds"]:
            settings = RunSettings(N=N, seed=seed, phi=config["phi"], alpha=config["alpha"],
                                   kappa=config["kappa"], calibrate=config["calibrate"],
                                   steps_per_contact=config["steps_per_contact"],
                                   tau_end=config["tau_end"], dump_tau=tuple(config["dump_tau"]))
            folder = results / "runs" / f"N{N}" / f"seed{seed}"
            folder.mkdir(parents=True)
            (folder / "run.json").write_text(json.dumps({**settings.to_dict(),
                                                         "status": "complete"}))
            (folder / "run.complete").write_text("complete\n")
    (results / "config.yaml").write_text("alpha: 0.85\n")
    (results / "figures" / "theory").mkdir(parents=True)
    (results / "figures" / "theory" / "fig1.png").write_bytes(b"old figure")


def folder_state(folder):
    return {str(p.relative_to(folder)): (p.stat().st_mtime_ns, p.read_bytes())
            for p in sorted(folder.rglob("*")) if p.is_file()}


def test_changed_run_setting_on_an_existing_folder_is_refused_before_anything_is_written(tmp_path):
    """alpha = 0.9 over runs made at 0.85 (a copied folder: no .snakemake metadata): refused at
    plan time naming the field, the folder and the way out; nothing in it is rewritten (before,
    the config snapshot and theory figures were redone for 0.9 while the runs stayed at 0.85)."""
    fake_finished_runs(tmp_path, merged_test_config())
    before = folder_state(tmp_path / "results")
    change = tmp_path / "alpha.yaml"
    change.write_text("alpha: 0.9\n")
    result = snakemake(tmp_path, "-c1", "--configfile", str(ROOT / "config" / "test.yaml"),
                       str(change))
    out = result.stdout + result.stderr
    assert result.returncode != 0
    assert "results/test holds runs made with other settings" in out, out[-3000:]
    assert "alpha = 0.85 in run.json, 0.9 in the config" in out
    assert "new `results:` folder" in out
    assert folder_state(tmp_path / "results") == before
    # the same settings plan no simulation (the runs are finished) and are not refused
    same = snakemake(tmp_path, "-n", "--configfile", str(ROOT / "config" / "test.yaml"))
    assert same.returncode == 0, same.stderr[-3000:]


def test_the_simulate_rule_passes_the_rank_count_to_the_driver(tmp_path):
    result = snakemake(tmp_path, "-n", "-p", "--configfile", str(ROOT / "config" / "test.yaml"),
                       "--config", "ranks=2")
    assert result.returncode == 0, result.stderr[-3000:]
    assert re.search(rf"mpiexec'? -n 2 env PYTHONPATH={WORD} {WORD} -m driver run .*--ranks 2 ",
                     result.stdout), result.stdout[-3000:]


@pytest.mark.parametrize("name, N, ranks, runs", [("large", 100000, 2, 2),
                                                   ("large-1e6", 1000000, 64, 1)])
def test_the_large_scenes_plan_gz_runs_on_their_ranks(tmp_path, name, N, ranks, runs):
    # the plan only (snakemake -n): config/large.yaml's runs (10^4 and 10^5 disks) take
    # minutes on two cores
    result = snakemake(tmp_path, "-n", "-p", "--configfile", str(ROOT / "config" / f"{name}.yaml"))
    assert result.returncode == 0, result.stderr[-3000:]
    counts = job_counts(result.stdout)
    assert counts["simulate"] == counts["analyse"] == runs and "stiff_limit_run" not in counts
    assert re.search(rf" -n {ranks} env PYTHONPATH={WORD} {WORD} -m driver run .*--ranks {ranks} "
                     rf".*--N {N} .*--dump-format gz", result.stdout), result.stdout[-3000:]


# ---------------------------------------------------------------- end to end

# slow: a whole pipeline run (snakemake, simulations, analyses, figures); CI runs it
@pytest.mark.slow
def test_test_config_end_to_end_then_nothing_to_do_and_resume(tmp_path):
    """simulate -> analyse -> figures -> summary on config/test.yaml (~1-5 min on 2 cores)."""
    profile = ["--profile", str(ROOT / "profiles" / "local")]
    # A run killed part-way: start N = 30, seed 1 with the exact command the pipeline will use
    # (from the dry run) and stop it after 2 chunks, leaving a checkpoint and no marker.
    # (no profile: the local one is quiet about rules, the command is the same)
    plan = snakemake(tmp_path, "-n", "-p", *PIPELINE_CONFIGS["test"])
    assert plan.returncode == 0, plan.stderr[-3000:]
    command = re.search(rf"(env PYTHONPATH={WORD} {WORD} -m driver run .*?--out "
                        r"results/test/runs/N30/seed1 .*?) >", plan.stdout + plan.stderr).group(1)
    killed = subprocess.run(f"{command} --stop-after-chunks 2", shell=True, cwd=tmp_path,
                            capture_output=True, text=True, timeout=300)
    assert killed.returncode == 0, killed.stderr[-3000:]
    run_folder = tmp_path / "results" / "test" / "runs" / "N30" / "seed1"
    assert json.loads((run_folder / "run.json").read_text())["status"] != "complete"

    result = snakemake(tmp_path, *profile, *PIPELINE_CONFIGS["test"], timeout=900)
    assert result.returncode == 0, result.stderr[-5000:]
    results = tmp_path / "results" / "test"

    summary = json.loads((results / "summary.json").read_text())
    from analysis.stages.sweep import QUANTITIES
    assert [run["N"] for run in summary["runs"]] == [30, 60]
    for run in summary["runs"]:
        assert run["seeds"] == [1, 2]
        for key in QUANTITIES:
            assert set(run[key]) == {"mean", "sem"}
        for key in ("phi", "alpha", "tau_end", "kappa", "steps_per_contact"):
            assert key in run
    assert set(summary["sweep"]["exponent"]) == {"mean", "sem"}
    # tau_fit_min = 3 reached the analysis: the tail was fitted even in these short runs
    assert all(run["B"]["mean"] is not None for run in summary["runs"])
    for stem in ("fig6_sweep",):
        assert (results / "figures" / f"{stem}.png").is_file()
        assert (results / "figures" / f"{stem}.pdf").is_file()
    assert list((results / "figures" / "theory").glob("*.png"))
    assert list((results / "figures" / "runs" / "N60_seed1").glob("*.png"))
    snapshot = (results / "config.yaml").read_text()
    assert "seeds: [1, 2]" in snapshot and "kappa: 0.05" in snapshot
    run_json = json.loads((results / "runs" / "N30" / "seed1" / "run.json").read_text())
    assert run_json["seed"] == 1 and run_json["status"] == "complete"

    # reproducibility: the same config again has nothing to do
    again = snakemake(tmp_path, "-n", *profile, *PIPELINE_CONFIGS["test"])
    assert again.returncode == 0
    assert "Nothing to be done" in again.stdout + again.stderr

    # the killed run was resumed from its checkpoint, not restarted (snakemake left its folder)
    log = (results / "logs" / "simulate" / "N30_seed1.log").read_text()
    assert "resumed" in log, log[-2000:]

    # The rerun decision follows the results folder itself, not .snakemake/metadata:
    # a copy of the folder (mtimes kept, no .snakemake) has nothing to do ...
    copy = tmp_path / "copy"
    copy.mkdir()
    shutil.copytree(tmp_path / "results", copy / "results")
    copied = snakemake(copy, "-n", *PIPELINE_CONFIGS["test"])
    assert copied.returncode == 0, copied.stderr[-3000:]
    assert "Nothing to be done" in copied.stdout + copied.stderr, copied.stdout[-3000:]
    # ... a run setting changed over it is refused, and nothing in it is rewritten ...
    before = folder_state(copy / "results")
    alpha = copy / "alpha.yaml"
    alpha.write_text("alpha: 0.9\n")
    refused = snakemake(copy, "-c1", *PIPELINE_CONFIGS["test"], str(alpha))
    assert refused.returncode != 0
    assert "alpha = 0.85 in run.json, 0.9 in the config" in refused.stdout + refused.stderr
    assert folder_state(copy / "results") == before
    # ... an analysis setting changed redoes the analyses and what reads them, no simulation
    fit = copy / "fit.yaml"
    fit.write_text("tau_fit_min: 4\nfigure_runs: [30]\n")
    refit = snakemake(copy, "-n", *PIPELINE_CONFIGS["test"], str(fit))
    assert refit.returncode == 0, refit.stderr[-3000:]
    out = refit.stdout + refit.stderr
    counts = job_counts(out)
    assert counts.get("analyse") == 4 and counts.get("sweep") == 1 and "simulate" not in counts
    assert "results/test: made with another config (tau_fit_min 3 -> 4; figure_runs" in out
    # the first figure_runs' figures do not stay beside the new ones
    assert "results/test/figures/runs/N60_seed1: not made by this config: removed" in out
    assert folder_state(copy / "results") == before     # a dry run writes no settings record
    # ... one more seed runs and analyses only the new runs (one per N; the sweep reruns) ...
    seed = copy / "seed.yaml"
    seed.write_text("seeds: [1, 2, 3]\n")
    more = snakemake(copy, "-n", *PIPELINE_CONFIGS["test"], str(seed))
    counts = job_counts(more.stdout + more.stderr)
    assert (counts.get("simulate"), counts.get("analyse"), counts.get("sweep")) == (2, 2, 1)
    # ... and a config that leaves finished runs out (another sweep) is refused, naming them
    fewer = copy / "fewer.yaml"
    fewer.write_text("N: [60]\n")
    refused = snakemake(copy, "-n", *PIPELINE_CONFIGS["test"], str(fewer))
    out = refused.stdout + refused.stderr
    assert refused.returncode != 0
    assert ("results/test holds runs of another sweep that this config leaves out: runs/N30/"
            "seed1 and 1 more (the folder: N = [30, 60], seeds [1, 2]; this config: N = [60]")\
        in out, out[-3000:]
    # and a deleted metadata folder changes nothing
    shutil.rmtree(tmp_path / ".snakemake")
    again = snakemake(tmp_path, "-n", *PIPELINE_CONFIGS["test"])
    assert "Nothing to be done" in again.stdout + again.stderr, again.stdout[-3000:]

    # Damaged products are repaired, not passed on (issue 20): a cut summary.json, a corrupt
    # analysis.json, a dump deleted from a finished run (the driver would call the run
    # complete). The dry run names each repair and writes nothing ...
    run = results / "runs" / "N30" / "seed2"
    dump = run / "dumps" / "tau_00004.00.dump"
    original = {p.relative_to(run): p.read_bytes() for p in [run / "timeseries.csv",
                                                             *(run / "dumps").iterdir()]}
    (results / "summary.json").write_text((results / "summary.json").read_text()[:100])
    (results / "runs" / "N60" / "seed1" / "analysis.json").write_text("{")
    hydro = next((results / "hydro").glob("*/N30")) / HYDRO_JSON   # a directory output's file
    hydro.write_text(hydro.read_text()[:50])
    dump.unlink()
    before = folder_state(results)
    plan = snakemake(tmp_path, "-n", *PIPELINE_CONFIGS["test"])
    out = plan.stdout + plan.stderr
    assert plan.returncode == 0, out[-3000:]
    assert "results/test/summary.json: does not parse" in out
    assert "results/test/runs/N60/seed1/analysis.json: does not parse" in out
    assert f"{hydro.parent.relative_to(tmp_path)}: {HYDRO_JSON} does not parse" in out
    assert ("results/test/runs/N30/seed2: dump 'tau_00004.00.dump' listed in dumps/frames.csv "
            "not found: moved aside to results/test/damaged/runs/N30/seed2") in out, out[-3000:]
    counts = job_counts(out)
    assert (counts.get("simulate"), counts.get("analyse"), counts.get("hydrodynamics"),
            counts.get("sweep")) == (1, 2, 1, 1)
    assert folder_state(results) == before
    # ... the run makes them again, the run redone from its seed byte-identical ...
    fixed = snakemake(tmp_path, *profile, *PIPELINE_CONFIGS["test"], timeout=900)
    assert fixed.returncode == 0, fixed.stderr[-5000:]
    assert {p: (run / p).read_bytes() for p in original} == original
    assert (results / "damaged" / "runs" / "N30" / "seed2" / "run.json").is_file()
    assert json.loads((results / "summary.json").read_text())["runs"]
    assert json.loads(hydro.read_text())["N"] == 30
    for stem in ("fig6_sweep", "stability_diagram"):
        assert (results / "figures" / f"{stem}.png").is_file()
    # ... and then there is nothing to do
    again = snakemake(tmp_path, "-n", *PIPELINE_CONFIGS["test"])
    assert "Nothing to be done" in again.stdout + again.stderr, again.stdout[-3000:]


def test_the_retired_convergence_rule_is_refused_naming_the_stiff_limit_stage(tmp_path):
    enable = tmp_path / "conv.yaml"
    enable.write_text("convergence:\n  enabled: true\n")
    result = snakemake(tmp_path, "-n", *PIPELINE_CONFIGS["test"], str(enable))
    assert result.returncode != 0
    assert "config 'convergence': the pipeline's convergence rule is retired" in (
        result.stdout + result.stderr)
    assert "stiff_limit" in result.stdout + result.stderr
    assert not (tmp_path / "results").exists()     # refused before anything is written


def test_config_snapshot_of_a_copied_folder_follows_the_config(tmp_path):
    """results/<name>/config.yaml is the config as used, also in a copied results folder (no
    .snakemake/metadata, where snakemake's own params trigger lives)."""
    target = "results/test/config.yaml"
    made = snakemake(tmp_path, "-c1", target, *PIPELINE_CONFIGS["test"])
    assert made.returncode == 0, made.stderr[-3000:]
    copy = tmp_path / "copy"
    copy.mkdir()
    shutil.copytree(tmp_path / "results", copy / "results")     # mtimes kept
    same = snakemake(copy, "-n", target, *PIPELINE_CONFIGS["test"])
    assert "Nothing to be done" in same.stdout + same.stderr, same.stdout[-3000:]
    fit = copy / "fit.yaml"
    fit.write_text("tau_fit_min: 4\n")
    changed = snakemake(copy, "-n", target, *PIPELINE_CONFIGS["test"], str(fit))
    assert changed.returncode == 0, changed.stderr[-3000:]
    out = changed.stdout + changed.stderr
    assert "Job stats:" in out and job_counts(out).get("config_snapshot") == 1, out[-3000:]


# ---------------------------------------------------------------- scenes (issue 16)

SCENES_CONFIG = ["--configfile", str(ROOT / "config" / "test.yaml"),
                 str(ROOT / "config" / "test_scenes.yaml")]


# the plan's scene refusals one by one: tests/test_plan.py; here the one that asks the plugin
# (LAMMPS in the main snakemake process), through snakemake
@pytest.mark.parametrize("override, message", [
    # the pair style's restitution guard: alpha 0.5 uncalibrated at 5 steps per contact
    ("scenes: [{phi: 0.4, alpha: 0.85}, {phi: 0.4, alpha: 0.5, N: [30], steps_per_contact: 5, "
     "calibrate: false}]", "config 'scenes'[1] 'calibrate': false at alpha = 0.5 and "
     "steps_per_contact = 5: the pair style refuses it (Pair ihs/disk: timestep"),
])
def test_bad_scene_is_refused_naming_the_parameter(tmp_path, override, message):
    bad = tmp_path / "bad.yaml"
    bad.write_text(override + "\n")
    result = snakemake(tmp_path, "-n", *SCENES_CONFIG, str(bad))
    out = result.stdout + result.stderr
    assert result.returncode != 0
    assert message in out, out[-3000:]
    assert not (tmp_path / "results").exists()  # refused before anything ran


def test_N_auto_plans_the_theory_sizes(tmp_path):
    from analysis.measure import regimes

    auto = tmp_path / "auto.yaml"
    auto.write_text("N: auto\nfigure_runs: []\nauto_N: {n_inside: 2, n_above: 1, n_below: 1, "
                    "N_max: 1000}\n")
    result = snakemake(tmp_path, "-n", "--configfile", str(ROOT / "config" / "test.yaml"),
                       str(auto))
    out = result.stdout + result.stderr
    assert result.returncode == 0, out[-3000:]
    sizes = regimes.auto_sizes(0.4, 0.85, n_inside=2, n_above=1, n_below=1, N_max=1000).sizes
    assert f"N auto at phi = 0.4, alpha = 0.85: N = {sizes}" in out
    assert job_counts(out)["simulate"] == len(sizes) * 2       # test.yaml: seeds 1, 2
    for N in sizes:       # one scene: the layout of one sweep
        assert f"results/test/runs/N{N}/seed1/run.complete" in out


# slow: a whole pipeline run (snakemake, simulations, analyses, figures); CI runs it
@pytest.mark.slow
def test_two_scenes_end_to_end(tmp_path):
    """config/test_scenes.yaml over config/test.yaml: a listed N at α 0.85 and N: auto at α 0.5
    with its own accuracy; the scenes layout, one summary.json with the scenes contract, the
    diagram figure; then nothing to do (seconds of simulation)."""
    from analysis.measure import regimes

    result = snakemake(tmp_path, "--profile", str(ROOT / "profiles" / "local"), *SCENES_CONFIG,
                       timeout=900)
    assert result.returncode == 0, result.stderr[-5000:]
    results = tmp_path / "results" / "test_scenes"
    (N_auto,) = regimes.auto_sizes(0.4, 0.5, n_inside=1, n_above=0, n_below=0,
                                   N_max=200).sizes
    run_a = results / "scenes" / "phi0.4_alpha0.5" / "runs" / f"N{N_auto}" / "seed1"
    run_b = results / "scenes" / "phi0.4_alpha0.85" / "runs" / "N30" / "seed1"
    settings_a = json.loads((run_a / "run.json").read_text())
    assert (settings_a["alpha"], settings_a["kappa"], settings_a["calibrate"]) == (0.5, 0.05, True)
    assert json.loads((run_b / "run.json").read_text())["alpha"] == 0.85
    assert not (results / "runs").exists()

    summary = json.loads((results / "summary.json").read_text())
    assert "sweep" not in summary
    assert [(s["alpha"], s["N"]) for s in summary["runs"]] == [
        (0.5, N_auto), (0.85, 30)]
    assert [(s["phi"], s["alpha"]) for s in summary["sweeps"]] == [(0.4, 0.5), (0.4, 0.85)]
    scenes = summary["scenes"]
    assert [(e["alpha"], e["N"]) for e in scenes] == [(0.5, N_auto), (0.85, 30)]
    assert [e["regime_theory"] for e in scenes] == ["shear", "homogeneous"]
    for e in scenes:
        assert {"phi", "alpha", "N", "regime_measured", "regime_theory", "k0", "kstar_perp",
                "kstar_H"} <= set(e)
        assert e["regime_measured"] in regimes.REGIMES   # every run classified
    agreement = summary["regime_agreement"]
    assert agreement["total"] == 2
    assert agreement["agree"] == sum(e["regime_measured"] == e["regime_theory"] for e in scenes)
    for ext in ("png", "pdf"):
        assert (results / "figures" / f"stability_diagram.{ext}").stat().st_size > 1000
        for scene in ("phi0.4_alpha0.5", "phi0.4_alpha0.85"):    # figure 6 of each scene
            assert (results / "scenes" / scene / "figures" / f"fig6_sweep.{ext}").is_file()

    again = snakemake(tmp_path, "-n", *SCENES_CONFIG)
    assert "Nothing to be done" in again.stdout + again.stderr, again.stdout[-3000:]


def test_one_scene_and_scenes_plan_the_same_rules_in_one_layout(tmp_path):
    """Every rule is written once over the scene's folder: a config without `scenes:` is one
    scene whose folder is the results folder (the paths earlier folders have, so they plan
    nothing new), `scenes:` puts each under scenes/<id>/; the same rules plan both."""
    for name in ("one", "two"):
        (tmp_path / name).mkdir()
    one = snakemake(tmp_path / "one", "-n", "-p", *PIPELINE_CONFIGS["test"])
    two = snakemake(tmp_path / "two", "-n", "-p", *SCENES_CONFIG)
    assert one.returncode == 0 and two.returncode == 0, (one.stderr + two.stderr)[-3000:]
    one_out, two_out = one.stdout + one.stderr, two.stdout + two.stderr
    for out in (one_out, two_out):    # (test_scenes draws no run or theory figures)
        rules = set(job_counts(out))
        assert {"simulate", "analyse", "sweep_figures"} <= rules, rules
        assert not [rule for rule in rules if rule.endswith("_scene")], rules
    for path in ("results/test/runs/N30/seed1/run.complete",
                 "results/test/runs/N30/seed1/analysis.json",
                 "results/test/figures/runs/N60_seed1", "results/test/figures/fig6_sweep.png",
                 "results/test/logs/simulate/N30_seed1.log"):
        assert path in one_out, path
    scene = "results/test_scenes/scenes/phi0.4_alpha0.85"
    for path in (f"{scene}/runs/N30/seed1/run.complete", f"{scene}/figures/fig6_sweep.png",
                 f"{scene}/logs/simulate/N30_seed1.log"):
        assert path in two_out, path
    # figure 6 of the implicit scene: the command of earlier folders (no code-trigger redraw)
    (command,) = re.findall(r"-m analysis\.present\.figures\.sweep_figures .*", one_out)
    assert "--scene" not in command
    assert "--scene 0.4 0.85" in two_out


# slow: a whole pipeline run (snakemake, simulations, analyses, figures); CI runs it
@pytest.mark.slow
def test_one_scene_summary_has_the_scenes_contract(tmp_path):
    """config/test.yaml (the scalar form): summary.json's scenes and regime_agreement, one entry
    per N, beside the per-N runs of the one sweep."""
    result = snakemake(tmp_path, "-c2", "results/test/summary.json", *PIPELINE_CONFIGS["test"],
                       timeout=900)
    assert result.returncode == 0, result.stderr[-5000:]
    summary = json.loads((tmp_path / "results" / "test" / "summary.json").read_text())
    assert "sweep" in summary and "sweeps" not in summary
    assert [(e["phi"], e["alpha"], e["N"]) for e in summary["scenes"]] == [(0.4, 0.85, 30),
                                                                           (0.4, 0.85, 60)]
    assert all(e["seeds"] == [1, 2] and len(e["regime_seeds"]) == 2 for e in summary["scenes"])
    assert summary["regime_agreement"]["total"] == 2


def test_an_accuracy_target_picks_each_scenes_setting_at_plan_time(snakemake_workdir):
    # accuracy: 0.01 over three scenes: alpha 0.5 is measured (balanced), alpha 0.9 is not
    # (the setting of 0.85, said once), a scene's own preset wins over the top-level target
    from conftest import dry_run_over_test_config
    text = ("accuracy: 0.01\nseeds: [1]\nfigure_runs: []\ntheory_figures: false\nscenes:\n"
            "  - {phi: 0.4, alpha: 0.5, N: [30]}\n  - {phi: 0.4, alpha: 0.9, N: [30]}\n"
            "  - {phi: 0.4, alpha: 0.85, N: [30], preset: precise}\n")
    code, out = dry_run_over_test_config(snakemake_workdir, text, "-p")
    assert code == 0, out
    commands = {a: line for line in out.splitlines() if "-m driver run" in line
                for a in ("0.5", "0.9", "0.85") if f"--alpha {a} " in line}
    assert "--kappa 0.01 --steps-per-contact 10 --calibrate yes --accuracy 0.01" in commands["0.5"]
    assert "--kappa 0.01 --steps-per-contact 5 --calibrate yes --accuracy 0.01" in commands["0.9"]
    assert "--kappa 0.005 --steps-per-contact 10" in commands["0.85"]
    assert "--accuracy" not in commands["0.85"]
    assert out.count("alpha = 0.9 is not in the trade table: using the setting measured at "
                     "alpha = 0.85") == 1
