"""The bounded wait of the project's SLURM executor (workflow/executor), without SLURM: when a
job missing from squeue is decided, and how. The real-cluster test is in tests/test_slurm.py."""
import pytest

from snakemake_executor_plugin_slurm_bounded import VanishedJobs, _listed


def test_a_listed_job_waits_whatever_its_outputs():
    jobs = VanishedJobs(vanished_after=10)
    assert jobs.decide("7", listed=True, outputs_present=True, now=0.0) == "wait"
    assert jobs.decide("7", listed=True, outputs_present=False, now=1e6) == "wait"


def test_a_missing_job_is_decided_only_after_the_grace():
    jobs = VanishedJobs(vanished_after=10)
    assert jobs.decide("7", listed=False, outputs_present=False, now=100.0) == "wait"
    assert jobs.decide("7", listed=False, outputs_present=False, now=109.9) == "wait"
    assert jobs.missing_for("7", now=109.9) == pytest.approx(9.9)
    assert jobs.decide("7", listed=False, outputs_present=False, now=110.0) == "vanished"


def test_a_missing_job_with_all_its_outputs_finished_unseen():
    jobs = VanishedJobs(vanished_after=10)
    jobs.decide("8", listed=False, outputs_present=True, now=0.0)
    assert jobs.decide("8", listed=False, outputs_present=True, now=10.0) == "finished"


def test_reappearing_resets_the_clock():
    # a status query that missed a job once (a busy controller) must not count towards the grace
    jobs = VanishedJobs(vanished_after=10)
    jobs.decide("9", listed=False, outputs_present=False, now=0.0)
    jobs.decide("9", listed=True, outputs_present=False, now=5.0)
    assert jobs.decide("9", listed=False, outputs_present=False, now=12.0) == "wait"
    assert jobs.decide("9", listed=False, outputs_present=False, now=22.0) == "vanished"


def test_array_tasks_are_found_under_their_parent_id():
    assert _listed("12_3", {"12"}) and _listed("12", {"12"}) and not _listed("13", {"12"})


def test_the_grace_must_be_positive():
    with pytest.raises(ValueError, match="vanished_after must be > 0"):
        VanishedJobs(vanished_after=0)


def test_the_profile_uses_this_executor():
    import yaml
    from pathlib import Path
    profile = yaml.safe_load((Path(__file__).resolve().parents[1] / "profiles" / "slurm"
                              / "config.yaml").read_text())
    assert profile["executor"] == "slurm-bounded"
    assert profile["slurm-bounded-status-command"] == "squeue"
    assert profile["slurm-bounded-vanished-after"] > 0


def test_jobs_run_their_rules_through_the_quoting_jobstep_executor():
    # the plugin's own arguments for a job's inner snakemake, then the same naming this folder's
    # jobstep twin (the real run from a folder with a space: tests/test_slurm.py)
    from snakemake_executor_plugin_slurm_bounded import jobstep_args
    assert jobstep_args("--executor slurm-jobstep --jobs 1") == \
        "--executor slurm-bounded-jobstep --jobs 1"
    assert jobstep_args("--executor slurm-jobstep --jobs 1 --slurm-jobstep-pass-command-as-script"
                        ) == ("--executor slurm-bounded-jobstep --jobs 1 "
                              "--slurm-bounded-jobstep-pass-command-as-script")


def test_the_jobstep_twin_is_a_snakemake_executor_plugin():
    # snakemake finds executors by module name; the twin must offer what the plugin offers
    import snakemake_executor_plugin_slurm_bounded_jobstep as twin
    import snakemake_executor_plugin_slurm_jobstep as plugin
    assert issubclass(twin.Executor, plugin.Executor)
    assert twin.ExecutorSettings is plugin.ExecutorSettings
    assert twin.common_settings is plugin.common_settings
