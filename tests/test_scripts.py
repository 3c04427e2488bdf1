"""scripts/main.sh, scripts/test.sh and scripts/stale_lock.py: paths are taken from the caller's
directory, and the lock a killed snakemake leaves behind is removed only when that is safe.

main.sh calls cost a bootstrap check (~0.5 s) and a snakemake dry run (~3-10 s); the kill -9
test runs one small simulation through the pipeline (~20-40 s).
"""
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
MAIN = str(ROOT / "scripts" / "main.sh")
STALE_LOCK = str(ROOT / "scripts" / "stale_lock.py")


@pytest.fixture
def tmp_path():
    """A private temporary folder (pytest's own is pruned by the machine's other sessions)."""
    import shutil
    path = Path(tempfile.mkdtemp(prefix="ihs_scripts_test_"))
    yield path
    shutil.rmtree(path, ignore_errors=True)


def main_sh(cwd, *args, timeout=600):
    return subprocess.run(["bash", MAIN, *args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout)


def planned_simulations(output: str) -> int:
    table = output.split("Job stats:", 1)[1].splitlines()
    for line in table[3:]:
        parts = line.split()
        if len(parts) == 2 and parts[0] == "simulate":
            return int(parts[1])
    return 0


def test_main_sh_takes_the_configfile_from_the_callers_directory(tmp_path):
    # a file that exists only in the caller's directory is found ...
    (tmp_path / "my.yaml").write_text("results: mine\nN: [30]\nseeds: [1]\nfigure_runs: []\n")
    mine = main_sh(tmp_path, "-n", "--configfile", "my.yaml")
    out = mine.stdout + mine.stderr
    assert mine.returncode == 0, out[-3000:]
    assert planned_simulations(out) == 1
    # ... the results folder is relative to the caller's directory, as snakemake's own (a dry
    # run writes nothing into it: snakemake's own folder is the caller's) ...
    assert (tmp_path / ".snakemake").is_dir()
    assert not (tmp_path / "mine").exists() and not (ROOT / "mine").exists()
    # ... and the caller's config.yaml is the caller's, not the project's (3 runs, not 6)
    (tmp_path / "config.yaml").write_text("results: theirs\nN: [30]\nseeds: [1, 2, 3]\n"
                                          "figure_runs: []\n")
    theirs = main_sh(tmp_path, "-n", "--configfile", "config.yaml")
    assert theirs.returncode == 0, (theirs.stdout + theirs.stderr)[-3000:]
    assert planned_simulations(theirs.stdout + theirs.stderr) == 3
    # a --profile given replaces the local one (snakemake would merge both)
    slurm = main_sh(tmp_path, "-n", "--configfile", "config.yaml", "--profile",
                    str(ROOT / "profiles" / "slurm"))
    assert f"Using profile {ROOT / 'profiles' / 'slurm'} for" in slurm.stdout + slurm.stderr


def test_a_local_run_never_asks_slurm(tmp_path):
    # The SLURM executor plugin runs `scontrol show config` when snakemake imports it, which
    # waits ~10 s on a machine whose slurm.conf names a controller that is down. A stand-in
    # scontrol on the caller's PATH records whether it was called: a local main.sh run must
    # not call it; with the SLURM profile it is the real one (the stand-in here) that answers.
    # The plugin asks scontrol only where `sinfo` and a status command (squeue) are on PATH (a
    # SLURM machine), so stand-ins for both make this machine one whether or not SLURM is
    # installed here.
    fake = tmp_path / "bin"
    fake.mkdir()
    calls = tmp_path / "scontrol_calls"
    (fake / "scontrol").write_text(f"#!/bin/sh\necho \"$@\" >> {calls}\nexit 1\n")
    for stand_in in ("sinfo", "squeue"):
        (fake / stand_in).write_text("#!/bin/sh\nexit 1\n")
    for stand_in in ("scontrol", "sinfo", "squeue"):
        (fake / stand_in).chmod(0o755)
    (tmp_path / "my.yaml").write_text("results: mine\nN: [30]\nseeds: [1]\nfigure_runs: []\n")
    env = {**os.environ, "PATH": f"{fake}:{os.environ['PATH']}"}
    run = subprocess.run(["bash", MAIN, "-n", "--configfile", "my.yaml"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=600, env=env)
    assert run.returncode == 0, (run.stdout + run.stderr)[-3000:]
    assert not calls.exists(), calls.read_text()
    slurm = subprocess.run(["bash", MAIN, "-n", "--configfile", "my.yaml", "--profile",
                            str(ROOT / "profiles" / "slurm")], cwd=tmp_path,
                           capture_output=True, text=True, timeout=600, env=env)
    assert calls.exists() and "show config" in calls.read_text(), (slurm.stdout
                                                                   + slurm.stderr)[-3000:]


def test_main_sh_names_a_missing_configfile(tmp_path):
    # snakemake's own answer is a 25-line FileNotFoundError traceback
    (tmp_path / "good.yaml").write_text("results: mine\n")
    for args in (["--configfile", "good.yaml", "typo.yaml"], ["--configfile=typo.yaml"]):
        result = main_sh(tmp_path, "-n", *args)
        assert result.returncode == 2
        assert result.stderr.strip().splitlines()[-1] == (
            f"[main.sh] error: --configfile typo.yaml: no such file (a relative path is taken "
            f"from {tmp_path}, the directory main.sh runs in)")
        assert "Traceback" not in result.stderr


def test_test_sh_takes_test_paths_from_the_callers_directory(tmp_path):
    # -n 0: one process (xdist would start a worker per core for a few tests). A folder "0"
    # in the second call's directory: test.sh must pass the value of -n as it is, not as a path
    (tmp_path / "0").mkdir()
    result = subprocess.run(
        ["bash", str(ROOT / "scripts" / "test.sh"), "test_settings.py", "-q", "-n", "0", "-k",
         "test_defaults_are_valid or test_settings", "--junitxml", str(tmp_path / "out.xml")],
        cwd=ROOT / "tests", capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, (result.stdout + result.stderr)[-3000:]
    assert " passed" in result.stdout
    assert (tmp_path / "out.xml").is_file()
    # and a relative --junitxml is the caller's
    relative = subprocess.run(
        ["bash", str(ROOT / "scripts" / "test.sh"),
         os.path.relpath(ROOT / "tests" / "test_settings.py", tmp_path), "-q", "-x", "-n", "0",
         "--junitxml", "report.xml"],
        cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert relative.returncode == 0, relative.stdout[-2000:]   # 4: pytest found no such file
    assert (tmp_path / "report.xml").is_file()


# ------------------------------------------------------------------ the stale-lock check

def locked_folder(path, owner_host=None):
    locks = path / ".snakemake" / "locks"
    locks.mkdir(parents=True)
    (locks / "0.input.lock").write_text("x\n")
    if owner_host is not None:
        (path / ".snakemake" / "main_sh.owner").write_text(f"{owner_host} 2147483600\n")
    return locks / "0.input.lock"


def stale_lock(path):
    return subprocess.run([sys.executable, STALE_LOCK, str(path)], capture_output=True,
                          text=True, timeout=60)


def test_a_lock_left_by_a_dead_snakemake_of_this_host_is_removed(tmp_path):
    lock = locked_folder(tmp_path, owner_host=socket.gethostname())
    result = stale_lock(tmp_path)
    assert result.returncode == 0
    assert not lock.exists()
    assert "removed the stale snakemake lock" in result.stderr


def test_a_lock_held_by_a_live_snakemake_is_kept(tmp_path):
    lock = locked_folder(tmp_path, owner_host=socket.gethostname())
    fake = tmp_path / "bin" / "snakemake"       # a process that looks like snakemake, here
    fake.parent.mkdir()
    fake.write_text("#!/bin/sh\nsleep 60\n")
    fake.chmod(0o755)
    proc = subprocess.Popen([str(fake)], cwd=tmp_path)
    try:
        time.sleep(0.3)
        result = stale_lock(tmp_path)
    finally:
        proc.kill()
        proc.wait()
    assert result.returncode == 1
    assert lock.exists()
    assert f"running snakemake (pid {proc.pid})" in result.stderr


@pytest.mark.parametrize("owner", [None, "another-host"])
def test_a_lock_with_no_record_or_from_another_host_is_kept(tmp_path, owner):
    lock = locked_folder(tmp_path, owner_host=owner)
    result = stale_lock(tmp_path)
    assert result.returncode == 0          # snakemake itself then reports the lock
    assert lock.exists()
    assert "--unlock" in result.stderr


def test_no_lock_nothing_to_say(tmp_path):
    result = stale_lock(tmp_path)
    assert result.returncode == 0 and result.stderr == ""


SMALL_CONFIG = ("results: res\nN: [1000]\nseeds: [1]\ntau_end: 1500\ndump_tau: [1, 1500]\n"
                "preset: null\nkappa: 0.05\nsteps_per_contact: 10\nfigure_runs: []\n"
                "theory_figures: false\n")
SMALL_RUN = Path("res") / "runs" / "N1000" / "seed1"


def snakemake_pid(workdir) -> int:
    """The pid main.sh recorded for its snakemake (.snakemake/main_sh.owner: host pid)."""
    return int((workdir / ".snakemake" / "main_sh.owner").read_text().split()[1])


def start_small_pipeline(tmp_path):
    """main.sh on one N = 1000 run (from another directory, with --directory), returned once
    its simulation writes rows; (process, command)."""
    (tmp_path / "small.yaml").write_text(SMALL_CONFIG)
    command = ["bash", MAIN, str(SMALL_RUN / "run.complete"), "--directory", str(tmp_path),
               "--configfile", str(tmp_path / "small.yaml")]
    first = subprocess.Popen(command, cwd=ROOT, stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True)
    timeseries = tmp_path / SMALL_RUN / "timeseries.csv"
    deadline = time.monotonic() + 120
    while not (timeseries.is_file() and timeseries.stat().st_size > 0):
        assert first.poll() is None, first.stdout.read()[-3000:]
        assert time.monotonic() < deadline, "the simulation did not start"
        time.sleep(0.1)
    return first, command


# slow: a whole pipeline run through main.sh, interrupted and resumed; CI runs it
@pytest.mark.slow
@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_an_interrupted_pipeline_says_so_and_resumes_with_the_same_command(tmp_path, signum):
    # before: snakemake let the simulation run on (SIGTERM) and ended "At least one job did
    # not complete successfully"; now the driver checkpoints and main.sh's last line says why
    first, command = start_small_pipeline(tmp_path)
    first.send_signal(signum)
    out = first.communicate(timeout=120)[0]
    assert first.returncode == 128 + signum, out[-3000:]
    last = out.strip().splitlines()[-1]
    assert last.startswith(f"[main.sh] interrupted by {signal.Signals(signum).name}") and \
        "run the same command to resume" in last, last
    record = json.loads((tmp_path / SMALL_RUN / "run.json").read_text())
    assert record["status"] == "interrupted" and record["signal"] == signal.Signals(signum).name
    again = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert again.returncode == 0, (again.stdout + again.stderr)[-3000:]
    record = json.loads((tmp_path / SMALL_RUN / "run.json").read_text())
    assert record["status"] == "complete"


# slow: a whole pipeline run through main.sh, interrupted and resumed; CI runs it
@pytest.mark.slow
def test_the_pipeline_resumes_with_the_same_command_after_kill_9(tmp_path):
    """README: a killed pipeline resumes with the same command. kill -9 of snakemake (the pid
    main.sh records) while a simulation runs; the same command then removes the lock, waits for the
    orphaned job if it still runs, and finishes the run (before: LockException, --unlock)."""
    # from another directory, with --directory (where snakemake takes its lock)
    first, command = start_small_pipeline(tmp_path)
    marker = SMALL_RUN / "run.complete"
    os.kill(snakemake_pid(tmp_path), signal.SIGKILL)      # main.sh's child
    first.wait()
    assert list((tmp_path / ".snakemake" / "locks").glob("*.lock")), "expected a left lock"

    again = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=600)
    out = again.stdout + again.stderr
    assert again.returncode == 0, out[-3000:]
    assert "removed the stale snakemake lock" in out
    # the orphaned driver (a kill -9 of snakemake leaves its jobs running; ~7 s here) was waited
    # for, so the rerun job found its folder free
    assert "still run" in out and "waiting for them to finish" in out, out[-3000:]
    assert (tmp_path / marker).is_file()
    run = json.loads((tmp_path / "res" / "runs" / "N1000" / "seed1" / "run.json").read_text())
    assert run["status"] == "complete"
    assert not list((tmp_path / ".snakemake" / "locks").glob("*.lock"))
