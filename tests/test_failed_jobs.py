"""workflow/failed_jobs.py: a failed job's reason reaches the console (its log's last lines under
the job's name), also with the local profile's quiet console."""

import sys
from pathlib import Path
from types import SimpleNamespace

from snakemake.settings.enums import Quietness

ROOT = Path(__file__).resolve().parents[1]
sys.path.append(str(ROOT / "workflow"))
import failed_jobs  # noqa: E402


def test_the_tail_of_a_log_is_its_last_lines(tmp_path):
    log = tmp_path / "a.log"
    log.write_text("".join(f"line {i}\n" for i in range(30)))
    assert failed_jobs.log_tail(log, 3) == ["line 27", "line 28", "line 29"]
    assert len(failed_jobs.log_tail(log)) == failed_jobs.TAIL_LINES
    (tmp_path / "empty.log").write_text("")
    assert failed_jobs.log_tail(tmp_path / "empty.log") == ["(the log is empty)"]
    assert failed_jobs.log_tail(tmp_path / "missing.log")[0].startswith("(no log: ")


def test_the_report_names_each_failed_job_above_its_log(tmp_path):
    log = tmp_path / "N30_seed1.log"
    log.write_text("progress\nValueError: phi must be in (0, 0.75]\n")
    job = SimpleNamespace(rule=SimpleNamespace(name="simulate"),
                          wildcards_dict={"N": "30", "seed": "1"}, log=[log])
    plain = SimpleNamespace(rule=SimpleNamespace(name="sweep"), wildcards_dict={}, log=[])
    jobs = failed_jobs.failed_jobs(SimpleNamespace(failed=[plain, job]))
    assert jobs == [("simulate (N=30, seed=1)", [str(log)]), ("sweep", [])]
    assert failed_jobs.report(jobs).splitlines() == [
        f"Failed: simulate (N=30, seed=1); last lines of {log}:",
        "    progress",
        "    ValueError: phi must be in (0, 0.75]",
        "Failed: sweep (the rule declares no log)"]
    assert failed_jobs.failed_jobs(SimpleNamespace()) == []     # no such set: nothing to say


def test_the_logs_are_printed_only_where_snakemake_does_not_print_them():
    settings = SimpleNamespace
    # the local profile: quiet rules hides snakemake's error block with its logs
    assert not failed_jobs.snakemake_shows_logs(
        settings(show_failed_logs=True, quiet={Quietness.RULES, Quietness.HOST}))
    # the SLURM profile (not quiet about rules): snakemake prints the whole logs itself
    assert failed_jobs.snakemake_shows_logs(settings(show_failed_logs=True, quiet=None))
    assert not failed_jobs.snakemake_shows_logs(settings(show_failed_logs=False, quiet=None))


def test_a_failing_run_prints_its_reason_with_the_local_profile(snakemake_workdir):
    from conftest import PIPELINE_CONFIGS, snakemake

    # a planted failure: a run.json that is not JSON, which the driver refuses in a second
    run = snakemake_workdir / "results" / "test" / "runs" / "N30" / "seed1"
    run.mkdir(parents=True)
    (run / "run.json").write_text("{not json")
    result = snakemake(snakemake_workdir, "results/test/runs/N30/seed1/run.complete",
                       "--profile", str(ROOT / "profiles" / "local"), *PIPELINE_CONFIGS["test"])
    out = result.stdout + result.stderr
    assert result.returncode != 0
    # paths as snakemake has them: relative to its working directory
    log = "results/test/logs/simulate/N30_seed1.log"
    # the scene folder is a wildcard of every per-run rule (one layout: workflow/rules/)
    assert (f"Failed: simulate (scene_dir=results/test, N=30, seed=1); last lines of {log}:"
            in out), out[-3000:]
    assert ("    python -m driver run: results/test/runs/N30/seed1/run.json is not valid JSON"
            in out), out[-3000:]
