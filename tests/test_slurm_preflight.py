"""The SLURM pre-flight checks of workflow/rules/slurm.smk (its Python part, before `onstart:`),
on the outputs of `sinfo -h -o %P` and `scontrol show config` as SLURM 22.05 prints them. The
checks on a real cluster: tests/test_slurm.py (a partition the cluster lacks)."""
from pathlib import Path

import pytest

SMK = Path(__file__).resolve().parents[1] / "workflow" / "rules" / "slurm.smk"


@pytest.fixture(scope="module")
def checks():
    source = SMK.read_text().split("\nonstart:", 1)[0]
    namespace = {}
    exec(compile(source, str(SMK), "exec"), namespace)
    return namespace


def config_text(**settings):
    base = {"AccountingStorageEnforce": "none", "AccountingStorageType": "accounting_storage/none",
            "MinJobAge": "300 sec"}
    base.update(settings)
    return "\n".join(f"{key:<24}= {value}" for key, value in base.items())


def test_the_test_cluster_needs_nothing(checks):
    assert checks["slurm_problems"]({(None, None)}, "debug*\n", config_text(), "squeue") == []


def test_a_missing_or_unknown_partition_is_named(checks):
    problems = checks["slurm_problems"]({(None, None), ("gpu", None)}, "short\nlong\n",
                                        config_text(), "squeue")
    assert any("'gpu' is not a partition" in p and "short, long" in p for p in problems)
    assert any("no default partition" in p and "slurm_partition" in p for p in problems)


def test_an_enforced_account_must_be_given(checks):
    enforced = config_text(AccountingStorageEnforce="associations,limits",
                           AccountingStorageType="accounting_storage/slurmdbd")
    problems = checks["slurm_problems"]({("debug", None)}, "debug*\n", enforced, "sacct")
    assert len(problems) == 1 and "slurm_account" in problems[0]
    assert checks["slurm_problems"]({("debug", "proj1")}, "debug*\n", enforced, "sacct") == []


@pytest.mark.parametrize("age, expected", [(180, 1), (181, 0), (300, 0)])
def test_finished_jobs_must_outlive_the_longest_poll_interval(checks, age, expected):
    problems = checks["slurm_problems"]({(None, None)}, "debug*\n",
                                        config_text(MinJobAge=f"{age} sec"), "squeue")
    assert len(problems) == expected
    if expected:
        assert "MinJobAge = 180 s" in problems[0] and "MinJobAge >= 300" in problems[0]


def test_with_sacct_a_short_min_job_age_is_fine(checks):
    short = config_text(MinJobAge="60 sec", AccountingStorageType="accounting_storage/slurmdbd")
    assert checks["slurm_problems"]({(None, None)}, "debug*\n", short, "sacct") == []
    problems = checks["slurm_problems"]({(None, None)}, "debug*\n", short, "squeue")
    assert len(problems) == 1 and "slurm-bounded-status-command: sacct" in problems[0]
