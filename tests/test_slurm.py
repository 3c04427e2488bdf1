"""The pipeline on a real SLURM cluster through profiles/slurm (marker `slurm`, deselected by
default; CI runs `bash scripts/slurm_cluster.sh start` then `bash scripts/test.sh -m slurm`).

The cluster is the single-node SLURM of scripts/slurm_cluster.sh (Debian's SLURM 22.05, no
accounting, MpiDefault=pmi2, bound to 127.0.0.1). The fixture starts it (idempotent, ~1 s when
installed); where it cannot (not root, no apt-get) the tests FAIL with its message: they never
skip. Each test runs snakemake in a temporary folder, so nothing is written into results/.

- ranks 1: the tiny config (config/test.yaml) through SLURM equals a local run byte for byte
  (timeseries.csv: the same binary, settings and seed give the same trajectory), and every
  run.json names the SLURM job it ran in.
- ranks 2: each run is a 2-task SLURM job whose ranks srun starts through PMI-2; run.json
  records the MPI world size the driver measured (2).
- srun without PMI (--mpi=none starts two 1-rank singletons, the issue's silent failure): the
  driver refuses the world size, the job fails (SLURM state FAILED), and snakemake's output
  names the job's SLURM log and prints the driver's reason.
- a run at its job's time limit: SLURM's SIGTERM (the profile's --signal) makes the driver
  checkpoint and stop (run.json "interrupted"); the same command then completes the run.
- the project and its results under folders with spaces in their names: the jobs run (each
  job's command line quotes the venv's Python).
- a partition the cluster lacks: the workflow stops before any submission, naming the setting
  (workflow/rules/slurm.smk).
- jobs that vanish from the queue (the controller restarted without its job records): the
  profile's executor (workflow/executor, slurm-bounded) decides them within a bounded time, a
  job whose outputs exist as finished, one without as failed with its job id; snakemake ends
  instead of waiting for ever (plugin 2.8 alone waits without end).
"""
import json
import re
import time
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).parent / "snakemake")
CLUSTER = ROOT / "scripts" / "slurm_cluster.sh"
TEST_CONFIG = ROOT / "config" / "test.yaml"
TIMEOUT_S = 600  # one pipeline run takes ~1 min here; a hang fails instead of blocking CI

pytestmark = pytest.mark.slurm


@pytest.fixture(scope="module")
def slurm_cluster():
    """The local SLURM cluster, started if needed; a failure to start fails the test."""
    result = subprocess.run(["bash", str(CLUSTER), "start"], capture_output=True, text=True,
                            timeout=300)
    if result.returncode != 0:
        pytest.fail(f"no SLURM cluster: `bash scripts/slurm_cluster.sh start` failed "
                    f"(exit {result.returncode}):\n{result.stderr[-2000:]}", pytrace=False)
    return result.stderr


@pytest.fixture
def workdir():
    """A private folder (not pytest's tmp_path, which other pytest sessions may prune)."""
    path = Path(tempfile.mkdtemp(prefix="ihs_slurm_test_"))
    yield path
    shutil.rmtree(path, ignore_errors=True)


def snakemake(workdir, *args, profile="slurm", timeout=TIMEOUT_S):
    command = [SNAKEMAKE, "--snakefile", str(ROOT / "Snakefile"), "--directory", str(workdir),
               "--profile", str(ROOT / "profiles" / profile), *args]
    return subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=timeout)


def write_config(workdir, **changes) -> Path:
    config = yaml.safe_load(TEST_CONFIG.read_text())
    config.update(changes)
    path = workdir / "config.yaml"
    path.write_text(yaml.safe_dump(config))
    return path


def run_folders(workdir, config):
    return [workdir / config["results"] / "runs" / f"N{N}" / f"seed{s}"
            for N in config["N"] for s in config["seeds"]]


def slurm_job(job_id) -> dict:
    """`scontrol show job` as {key: value} (a finished job stays MinJobAge = 300 s)."""
    out = subprocess.run(["scontrol", "show", "job", str(job_id)], capture_output=True,
                         text=True, check=True).stdout
    return dict(re.findall(r"(\w+)=(\S+)", out))


def test_tiny_config_through_slurm_equals_a_local_run(slurm_cluster, workdir):
    config = yaml.safe_load(TEST_CONFIG.read_text())
    slurm_dir, local_dir = workdir / "slurm", workdir / "local"
    result = snakemake(slurm_dir, "--configfile", str(TEST_CONFIG))
    assert result.returncode == 0, result.stderr[-4000:]
    assert (slurm_dir / config["results"] / "summary.json").exists()
    # the same runs locally, simulations only
    markers = [str(d.relative_to(slurm_dir) / "run.complete")
               for d in run_folders(slurm_dir, config)]
    local = snakemake(local_dir, *markers, "--configfile", str(TEST_CONFIG), profile="local")
    assert local.returncode == 0, local.stderr[-4000:]
    jobs = set()
    for folder in run_folders(slurm_dir, config):
        twin = local_dir / folder.relative_to(slurm_dir)
        assert (folder / "timeseries.csv").read_bytes() == (twin / "timeseries.csv").read_bytes(), \
            f"{folder.name}: SLURM and local timeseries differ"
        record = json.loads((folder / "run.json").read_text())
        assert record["status"] == "complete" and record["ranks"] == 1
        assert record["scheduler"] == "slurm" and re.fullmatch(r"\d+", str(record["job_id"]))
        assert json.loads((twin / "run.json").read_text())["scheduler"] == "none"
        jobs.add(record["job_id"])
    # the profile bundles up to 5 runs per job: the 4 runs of the tiny config share one
    assert len(jobs) == 1, f"expected one grouped SLURM job for 4 runs, got {sorted(jobs)}"
    job = slurm_job(jobs.pop())
    assert job["JobState"] == "COMPLETED" and job["NumTasks"] == "1", job


def test_a_project_and_results_under_folders_with_spaces(slurm_cluster, workdir):
    # the project seen through a folder whose name has a space (a symlink to this checkout,
    # so its venv's Python is that spaced path), the results in another: every job's command
    # line must quote them (plugin 2.8 alone ran the bare Python path: exit 127)
    view = workdir / "a clone view"
    view.symlink_to(ROOT, target_is_directory=True)
    results_dir = workdir / "my results"
    config_file = write_config(workdir, N=[30], seeds=[1], figure_runs=[30])
    command = [str(view / ".venv" / "bin" / "python"), "-m", "snakemake",
               "--snakefile", str(view / "Snakefile"), "--directory", str(results_dir),
               "--profile", str(view / "profiles" / "slurm"), "--configfile", str(config_file),
               "--retries", "0", "results/test/runs/N30/seed1/run.complete"]
    result = subprocess.run(command, cwd=view, capture_output=True, text=True, timeout=TIMEOUT_S)
    assert result.returncode == 0, (result.stdout + result.stderr)[-4000:]
    record = json.loads((results_dir / "results/test/runs/N30/seed1/run.json").read_text())
    assert record["status"] == "complete" and record["scheduler"] == "slurm", record
    assert slurm_job(record["job_id"])["JobState"] == "COMPLETED"


def test_two_ranks_run_as_two_task_mpi_jobs(slurm_cluster, workdir):
    config_file = write_config(workdir, N=[60], seeds=[1, 2], figure_runs=[60], ranks=2)
    config = yaml.safe_load(config_file.read_text())
    # a --config replaces the profile's, so launcher=srun is given again
    markers = [str(d.relative_to(workdir) / "run.complete") for d in run_folders(workdir, config)]
    result = snakemake(workdir, *markers, "--configfile", str(config_file),
                       "--config", "launcher=srun", "ranks=2")
    assert result.returncode == 0, result.stderr[-4000:]
    for folder in run_folders(workdir, config):
        record = json.loads((folder / "run.json").read_text())
        # ranks: the MPI world size the driver measured (it refuses another than --ranks)
        assert record["status"] == "complete" and record["ranks"] == 2, record
        assert record["scheduler"] == "slurm"
        job = slurm_job(record["job_id"])
        assert job["NumTasks"] == "2" and job["JobState"] == "COMPLETED", job


def test_srun_without_pmi_fails_the_job_with_its_log_and_reason(slurm_cluster, workdir):
    config_file = write_config(workdir, N=[30], seeds=[1], figure_runs=[30], ranks=2)
    # --mpi=none: srun starts two singletons of world size 1 (what MpiDefault=none does)
    result = snakemake(workdir, "results/test/runs/N30/seed1/run.complete",
                       "--configfile", str(config_file), "--retries", "0",
                       "--config", "launcher=srun --mpi=none", "ranks=2")
    out = result.stdout + result.stderr
    assert result.returncode != 0, out[-4000:]
    logs = re.findall(r"(\S+/\.snakemake/slurm_logs/\S+?\.log)", out)
    assert logs and all(Path(p).is_file() for p in logs), out[-4000:]
    # the job failed as far as SLURM knows (its log is named by its job id)
    assert slurm_job(Path(logs[0]).stem)["JobState"] == "FAILED"
    # the reason: the driver's refusal, printed from the rule's log (show-failed-logs)
    assert re.search(r"2 MPI ranks asked for \(--ranks\), but the MPI world", out), out[-4000:]
    run = workdir / "results" / "test" / "runs" / "N30" / "seed1"
    assert not (run / "run.complete").exists()


def test_a_partition_the_cluster_lacks_stops_before_any_submission(slurm_cluster, workdir):
    before = subprocess.run(["squeue", "-h", "-o", "%i", "--states=all"], capture_output=True,
                            text=True, check=True).stdout.split()
    result = snakemake(workdir, "--configfile", str(TEST_CONFIG),
                       "--default-resources", "slurm_partition=no_such_partition", "runtime=5")
    out = result.stdout + result.stderr
    assert result.returncode != 0
    assert "slurm_partition 'no_such_partition' is not a partition of this cluster" in out, \
        out[-3000:]
    after = subprocess.run(["squeue", "-h", "-o", "%i", "--states=all"], capture_output=True,
                           text=True, check=True).stdout.split()
    assert set(after) <= set(before), "a job was submitted"


def test_a_run_at_its_time_limit_checkpoints_and_the_rerun_completes(slurm_cluster, workdir):
    # a run of several minutes in a 2 min job asking for SIGTERM 30 s before the limit (the
    # profile asks 300 s; SLURM may signal up to 60 s early, so 30-90 s in): the driver
    # checkpoints and stops. At test.yaml's kappa 0.05 this run (3e7 particle-collisions)
    # ended within the 2 min on an idle machine; at kappa 0.01 it takes 5x the steps
    # (~7 min idle), so the signal lands mid-run on any machine of this kind
    config_file = write_config(workdir, N=[20000], seeds=[1], figure_runs=[], tau_end=1500,
                               dump_tau=[1, 1500], theory_figures=False, kappa=0.01)
    marker = "results/test/runs/N20000/seed1/run.complete"
    defaults = yaml.safe_load((ROOT / "profiles" / "slurm" / "config.yaml").read_text())
    resources = {**defaults["default-resources"], "slurm_extra": "'--signal=TERM@30'"}

    def with_runtime(minutes):
        return [f"{k}={v}" for k, v in {**resources, "runtime": minutes}.items()]
    cut = snakemake(workdir, marker, "--configfile", str(config_file), "--retries", "0",
                    "--default-resources", *with_runtime(2))
    assert cut.returncode != 0, (cut.stdout + cut.stderr)[-4000:]
    run = workdir / "results" / "test" / "runs" / "N20000" / "seed1"
    record = json.loads((run / "run.json").read_text())
    assert record["status"] == "interrupted" and record["signal"] == "SIGTERM", record
    assert record["tau_reached"] < 1500
    # the rest of the run: ~5.5 min on an idle machine, ~9 min on a slower one or under load,
    # so the bound is the job's own limit (plus 5 min for the plugin's polls), not TIMEOUT_S
    rerun_minutes = 30
    done = snakemake(workdir, marker, "--configfile", str(config_file), "--retries", "0",
                     "--default-resources", *with_runtime(rerun_minutes),
                     timeout=rerun_minutes * 60 + 300)
    assert done.returncode == 0, done.stderr[-4000:]
    assert json.loads((run / "run.json").read_text())["status"] == "complete"


VANISHED_AFTER_S = 10   # the test's grace; the profile's is 300 s


def test_jobs_that_vanish_from_the_queue_end_within_a_bounded_time(slurm_cluster, workdir):
    # two jobs: one has written its output and sleeps on, one sleeps before writing it
    (workdir / "Snakefile").write_text(
        'rule all:\n    input: "early.txt", "late.txt"\n'
        'rule early:\n    output: "early.txt"\n    shell: "touch {output} && sleep 300"\n'
        'rule late:\n    output: "late.txt"\n    shell: "sleep 300 && touch {output}"\n')
    profile = yaml.safe_load((ROOT / "profiles" / "slurm" / "config.yaml").read_text())
    command = [SNAKEMAKE, "--snakefile", str(workdir / "Snakefile"), "--directory", str(workdir),
               "--executor", profile["executor"], "--jobs", "2", "--retries", "0",
               "--keep-going", "--latency-wait", "5",
               "--slurm-bounded-status-command", "squeue",
               "--slurm-bounded-init-seconds-before-status-checks", "2",
               "--slurm-bounded-vanished-after", str(VANISHED_AFTER_S),
               "--default-resources", "runtime=10", "mem_mb_per_cpu=100"]
    process = subprocess.Popen(command, cwd=workdir, stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True)
    try:
        deadline = time.monotonic() + 120
        while not ((workdir / "early.txt").exists() and _running_jobs() >= 2):
            assert time.monotonic() < deadline and process.poll() is None, "jobs did not start"
            time.sleep(0.5)
        forget = subprocess.run(["bash", str(CLUSTER), "forget-jobs"], capture_output=True,
                                text=True, timeout=120)
        assert forget.returncode == 0, forget.stderr
        restarted = time.monotonic()
        # bound: the grace plus the plugin's longest poll interval (180 s) plus shutting down
        out, _ = process.communicate(timeout=VANISHED_AFTER_S + 180 + 60)
        waited = time.monotonic() - restarted
    finally:
        if process.poll() is None:
            process.kill()
    assert process.returncode != 0, out[-3000:]
    assert re.search(r"SLURM job \d+ vanished: squeue has not listed it for 10 s and its "
                     r"outputs are missing", out), out[-3000:]
    assert re.search(r"SLURM job \d+ left squeue unseen; its outputs are all there", out), \
        out[-3000:]
    assert "Error in rule late" in out and "Error in rule early" not in out, out[-3000:]
    assert (workdir / "early.txt").exists() and not (workdir / "late.txt").exists()
    print(f"vanished jobs decided {waited:.0f} s after the controller forgot them")


def _running_jobs() -> int:
    out = subprocess.run(["squeue", "-h", "-t", "RUNNING", "-o", "%i"], capture_output=True,
                         text=True).stdout
    return len(out.split())
