"""driver/signals.py and the driver's stop on SIGTERM, SIGINT, SIGHUP (1 and 2 MPI ranks): a
checkpoint, run.json "interrupted", one line, exit status 128 + the signal, and a resume."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from mpi4py import MPI

from conftest import RESUME_CLI, assert_same_outputs
from driver.checkpoint import read_json
from driver.signals import STOP_SIGNALS, StopSignals, exit_code, signal_name

ROOT = Path(__file__).resolve().parent.parent
# the resume tests' run (conftest.py), with a checkpoint at every chunk (so the stop's
# checkpoint is a scheduled one and the resume bitwise) or at none after the start (the stop
# writes its own)
# (to tau 40, not the resume tests' 10: a run that ends ~0.3 s after run.json could end before
# the signal on a fast machine; this one runs for seconds)
CLI = [*RESUME_CLI[:RESUME_CLI.index("--tau-end") + 1], "40",
       *RESUME_CLI[RESUME_CLI.index("--tau-end") + 2:]]


def test_exit_codes_and_names_are_the_shells():
    assert exit_code(signal.SIGTERM) == 143 and exit_code(signal.SIGINT) == 130
    assert [signal_name(s) for s in STOP_SIGNALS] == ["SIGTERM", "SIGINT", "SIGHUP"]


def test_a_caught_signal_is_kept_and_the_handlers_restored():
    before = signal.getsignal(signal.SIGTERM)
    with StopSignals() as signals:
        assert signals.received(MPI.COMM_WORLD) == 0
        os.kill(os.getpid(), signal.SIGHUP)
        os.kill(os.getpid(), signal.SIGTERM)     # the first one is kept
        assert signals.received(MPI.COMM_WORLD) == signal.SIGHUP
    assert signal.getsignal(signal.SIGTERM) is before


def test_in_process_a_signal_raises_after_the_checkpoint(tmp_path, monkeypatch):
    # a caller running runs in a loop (analysis/stages/convergence.py) stops too, not on with a cut run
    from driver.run import CoolingRun
    from driver.settings import RunSettings
    from driver.signals import RunInterrupted
    # the dump at tau 1 makes a stop there, the first
    settings = RunSettings(N=100, seed=6, kappa=0.02, steps_per_contact=20, tau_end=20.0,
                           dump_tau=(1.0,), checkpoint_every=100000)
    stops = []
    progress = CoolingRun._progress

    def signal_at_the_first_stop(self):      # the signal, as if it came during a LAMMPS run
        stops.append(self.chunk)
        if len(stops) == 1:
            os.kill(os.getpid(), signal.SIGTERM)
        progress(self)
    monkeypatch.setattr(CoolingRun, "_progress", signal_at_the_first_stop)
    with pytest.raises(RunInterrupted, match="interrupted by SIGTERM") as stop:
        CoolingRun(settings, tmp_path, progress_seconds=1e9).compute()
    assert stop.value.signum == signal.SIGTERM and len(stops) == 1
    assert json.loads((tmp_path / "run.json").read_text())["status"] == "interrupted"
    assert read_json(tmp_path / "checkpoint" / "state.json")["checkpoints"][0]["kind"] == \
        "SIGTERM"


def driver(out, *extra, ranks=1):
    mpiexec = [str(ROOT / ".venv" / "bin" / "mpiexec"), "-n", str(ranks)] if ranks > 1 else []
    return [*mpiexec, sys.executable, "-m", "driver", "run", "--out", str(out), *CLI,
            "--ranks", str(ranks), *extra]


def children(pid):
    """The processes whose parent is `pid` (from /proc)."""
    found = []
    for entry in os.listdir("/proc"):
        try:
            stat = (Path("/proc") / entry / "stat").read_text()
        except (OSError, ValueError):
            continue
        if entry.isdigit() and int(stat.rsplit(")", 1)[1].split()[1]) == pid:
            found.append(int(entry))
    return found


def signal_mid_run(out, signum, *extra, ranks=1, to="launcher"):
    """Starts the driver, sends `signum` 0.05 s after it wrote run.json (to the launched
    process, rank 0 only or every rank), returns (return code, stderr). (Its handlers are in
    place before run.json is written; the run of CLI lasts seconds after it, so the signal lands
    mid-run on a fast machine too.)"""
    process = subprocess.Popen(driver(out, *extra, ranks=ranks), cwd=ROOT,
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    while time.time() < deadline and not (out / "run.json").is_file():
        time.sleep(0.005)
    time.sleep(0.05)
    targets = [process.pid]
    if to != "launcher":
        ranks_pids = sorted(rank for proxy in children(process.pid) for rank in children(proxy))
        targets = ranks_pids[:1] if to == "rank 0" else ranks_pids
    for pid in targets:
        os.kill(pid, signum)
    stderr = process.stderr.read()
    return process.wait(timeout=120), stderr


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    out = tmp_path_factory.mktemp("whole")
    assert subprocess.run(driver(out, "--checkpoint-every", "1"), cwd=ROOT).returncode == 0
    return out


def assert_stopped_by(out, rc, stderr, signum):
    name = signal_name(signum)
    assert rc == 128 + signum, stderr
    assert "Traceback" not in stderr
    line = [text for text in stderr.splitlines() if "interrupted" in text]
    assert len(line) == 1 and name in line[0] and "run the same command" in line[0], stderr
    record = json.loads((out / "run.json").read_text())
    assert record["status"] == "interrupted" and record["signal"] == name
    newest = read_json(out / "checkpoint" / "state.json")["checkpoints"][0]
    # the checkpoint is where it stopped, before the end
    assert newest["tau"] == record["tau_reached"] < record["tau_end"]
    return newest


@pytest.mark.parametrize("signum", STOP_SIGNALS, ids=signal_name)
def test_a_signal_checkpoints_stops_and_the_same_command_resumes_bitwise(uninterrupted, tmp_path,
                                                                         signum):
    rc, stderr = signal_mid_run(tmp_path, signum, "--checkpoint-every", "1")
    assert_stopped_by(tmp_path, rc, stderr, signum)
    done = subprocess.run(driver(tmp_path, "--checkpoint-every", "1"), cwd=ROOT,
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    record = json.loads((tmp_path / "run.json").read_text())
    assert record["status"] == "complete" and "resumed_off_schedule_tau" not in record
    assert_same_outputs(uninterrupted, tmp_path)


@pytest.mark.parametrize("to", ["launcher", "rank 0", "every rank"])
def test_two_ranks_stop_together_wherever_the_signal_lands(tmp_path, to):
    # no scheduled checkpoint after the start: the stop writes its own (noinit), at its chunk;
    # a longer run (the last option given counts): 2 ranks take ~2 s to start, and a run to
    # tau 100 could end (1.1 s, loaded machine) before the signal, 0.2 s after run.json, landed
    longer = ("--checkpoint-every", "100000", "--tau-end", "200")
    rc, stderr = signal_mid_run(tmp_path, signal.SIGTERM, *longer, ranks=2, to=to)
    newest = assert_stopped_by(tmp_path, rc, stderr, signal.SIGTERM)
    assert newest["kind"] == "SIGTERM" and newest["chunk"] > 0
    done = subprocess.run(driver(tmp_path, *longer, ranks=2), cwd=ROOT,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert f"resumed at chunk {newest['chunk']}," in done.stderr
    assert "not bitwise" in done.stderr       # the set-up a resume makes there (driver/run.py)
    # and run.json keeps it
    record = json.loads((tmp_path / "run.json").read_text())
    assert record["status"] == "complete" and record["resumed_off_schedule_tau"] == [newest["tau"]]
