"""The plugin build (scripts/bootstrap.sh, scripts/plugin_check.py, the build_plugin rule) and the
plugin fingerprint (driver/plugin.py).

Each test builds a temporary copy of the project tree (sources, scripts, driver, workflow; the
project's venv) and edits the copy's plugin sources, never the real plugins/. A build costs
~3-10 s (three files at -O3), its check ~0.5 s.
"""
import hashlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
VENV = Path(sys.executable).parent.parent
# what is not copied: the builds, the venv, results and snakemake's state
NOT_COPIED = {".git", ".venv", "build", "results", ".snakemake", ".pytest_cache"}


def sha256(path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


@pytest.fixture
def tree():
    """A copy of the project (no build, no results) in a private temporary folder."""
    path = Path(tempfile.mkdtemp(prefix="ihs_plugin_build_test_"))
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
    for entry in ROOT.iterdir():
        if entry.name in NOT_COPIED:
            continue
        if entry.is_dir():
            shutil.copytree(entry, path / entry.name, ignore=ignore, symlinks=True)
        else:
            shutil.copy2(entry, path / entry.name)
    yield path
    shutil.rmtree(path, ignore_errors=True)


def bootstrap(tree):
    env = {**os.environ, "IHS_VENV": str(VENV)}
    return subprocess.run(["bash", str(tree / "scripts" / "bootstrap.sh")], cwd=tree, env=env,
                          capture_output=True, text=True, timeout=600)


def plugin(tree) -> Path:
    return tree / "build" / "plugin" / "ihsdiskplugin.so"


def edit(path, old, new):
    text = path.read_text()
    assert text.count(old) == 1, f"{old!r} not once in {path}"
    path.write_text(text.replace(old, new))


def fingerprint(tree) -> str:
    code = ("import sys; from driver.plugin import plugin_fingerprint; "
            f"print(plugin_fingerprint({str(plugin(tree))!r}))")
    return subprocess.run([sys.executable, "-c", code], cwd=tree, capture_output=True, text=True,
                          check=True).stdout.strip()


# the fix's half kick scaled by 1 + 1e-9: every trajectory moves (in its last digits), momentum
# is still conserved and the gas still cools, so the check passes with other numbers
PHYSICS_EDIT = ("dtf = 0.5 * update->dt * force->ftm2v;",
                "dtf = 0.5 * (1.0 + 1e-9) * update->dt * force->ftm2v;")
# kicks 100x too strong: the gas heats up, the check must fail
BROKEN_PHYSICS = ("dtf = 0.5 * update->dt * force->ftm2v;", "dtf = 50.0 * update->dt * force->ftm2v;")


# slow: builds the plugin in a copy of the tree (one or two compiles); CI runs it
@pytest.mark.slow
def test_compile_error_is_shown_in_full_and_the_good_plugin_kept(tree):
    assert bootstrap(tree).returncode == 0
    record_file = tree / "build" / "plugin" / "fingerprint.json"
    good, record = sha256(plugin(tree)), record_file.is_file() and record_file.read_bytes()
    source = tree / "plugins" / "pair_ihs_disk.cpp"
    source.write_text(source.read_text() + "\nthis is not C++;\n")
    result = bootstrap(tree)
    assert result.returncode != 0
    # the compiler's own message, with file and line, reaches the user
    assert "pair_ihs_disk.cpp" in result.stderr and "error:" in result.stderr, result.stderr
    assert "the plugin build failed" in result.stderr
    assert "left as it was" in result.stderr
    assert sha256(plugin(tree)) == good
    assert (record_file.is_file() and record_file.read_bytes()) == record


# slow: builds the plugin in a copy of the tree (one or two compiles); CI runs it
@pytest.mark.slow
def test_a_build_that_fails_its_check_is_not_installed(tree):
    assert bootstrap(tree).returncode == 0
    good, fp = sha256(plugin(tree)), fingerprint(tree)
    edit(tree / "plugins" / "fix_nve_disk.cpp", *BROKEN_PHYSICS)
    result = bootstrap(tree)
    assert result.returncode != 0
    assert "plugin check FAILED" in result.stderr and "failed its check" in result.stderr, \
        result.stderr
    assert sha256(plugin(tree)) == good and fingerprint(tree) == fp


# slow: builds the plugin in a copy of the tree (one or two compiles); CI runs it
@pytest.mark.slow
def test_a_failed_build_through_snakemake_keeps_the_plugin(tree):
    assert bootstrap(tree).returncode == 0
    good = sha256(plugin(tree))
    source = tree / "plugins" / "pair_ihs_disk.cpp"
    source.write_text(source.read_text() + "\nthis is not C++;\n")
    work = tree / "work"
    work.mkdir()
    result = subprocess.run(
        [str(VENV / "bin" / "snakemake"), "build_plugin", "--snakefile", str(tree / "Snakefile"), "--directory", str(work), "-c1",
         "--configfile", str(tree / "config" / "test.yaml")],
        cwd=work, capture_output=True, text=True, timeout=600)
    assert result.returncode != 0
    assert "this is not C++" in result.stdout + result.stderr   # the compiler's message shown
    assert plugin(tree).is_file() and sha256(plugin(tree)) == good


# slow: builds the plugin in a copy of the tree (one or two compiles); CI runs it
@pytest.mark.slow
def test_fingerprint_follows_the_physics_not_the_bytes(tree):
    assert bootstrap(tree).returncode == 0
    first_bytes, first = sha256(plugin(tree)), fingerprint(tree)
    # a comment shifts every line number: other bytes, the same physics
    source = tree / "plugins" / "pair_ihs_disk.cpp"
    source.write_text("// a comment that moves every line below it\n" + source.read_text())
    assert bootstrap(tree).returncode == 0
    assert sha256(plugin(tree)) != first_bytes
    assert fingerprint(tree) == first
    edit(tree / "plugins" / "fix_nve_disk.cpp", *PHYSICS_EDIT)
    assert bootstrap(tree).returncode == 0
    assert fingerprint(tree) != first


def test_a_plugin_outside_the_record_is_fingerprinted_by_its_bytes(tmp_path):
    from driver.plugin import DEFAULT_PLUGIN, plugin_fingerprint
    copy = tmp_path / "ihsdiskplugin.so"
    shutil.copy(DEFAULT_PLUGIN, copy)
    assert plugin_fingerprint(copy) == sha256(copy)
    # a record that lists the file gives its physics fingerprint
    (tmp_path / "fingerprint.json").write_text(json.dumps({"builds": {sha256(copy): "f" * 64}}))
    assert plugin_fingerprint(copy) == "f" * 64
    # a damaged record is no record
    (tmp_path / "fingerprint.json").write_text("{not json")
    assert plugin_fingerprint(copy) == sha256(copy)


def test_recorded_fingerprint_of_a_run_made_before_fingerprints(tmp_path):
    from driver.plugin import recorded_fingerprint
    so = tmp_path / "ihsdiskplugin.so"
    (tmp_path / "fingerprint.json").write_text(json.dumps({"builds": {"a" * 64: "f" * 64}}))
    assert recorded_fingerprint({"plugin_fingerprint": "e" * 64, "plugin_sha256": "a" * 64}, so) \
        == "e" * 64
    # an old run.json recorded the file's sha256 only: the record translates it
    assert recorded_fingerprint({"plugin_sha256": "a" * 64}, so) == "f" * 64
    assert recorded_fingerprint({"plugin_sha256": "b" * 64}, so) == "b" * 64
    assert recorded_fingerprint({}, so) is None


# slow: builds the plugin in a copy of the tree (one or two compiles); CI runs it
@pytest.mark.slow
def test_comment_edit_reruns_nothing_and_a_physics_edit_redoes_the_runs(tree):
    """Through the pipeline: one tiny run, then a comment edit (nothing to do) and a physics
    edit (the run is redone from the start)."""
    assert bootstrap(tree).returncode == 0
    work = tree / "work"
    work.mkdir()
    tiny = work / "tiny.yaml"
    tiny.write_text("N: [30]\nseeds: [1]\ntau_end: 2\ndump_tau: [1, 2]\ntau_fit_min: null\n"
                    "figure_runs: []\n")
    marker = "results/test/runs/N30/seed1/run.complete"

    def snakemake(*args):
        return subprocess.run(
            [str(VENV / "bin" / "snakemake"), marker, *args, "--snakefile",
             str(tree / "Snakefile"), "-c1",
             "--configfile", str(tree / "config" / "test.yaml"), str(tiny)],
            cwd=work, capture_output=True, text=True, timeout=600)
    made = snakemake()
    assert made.returncode == 0, made.stderr[-3000:]

    source = tree / "plugins" / "pair_ihs_disk.cpp"
    source.write_text("// a comment\n" + source.read_text())
    assert bootstrap(tree).returncode == 0
    plan = snakemake("-n")
    assert plan.returncode == 0, plan.stderr[-3000:]
    assert "Nothing to be done" in plan.stdout + plan.stderr, plan.stdout[-3000:]

    edit(tree / "plugins" / "fix_nve_disk.cpp", *PHYSICS_EDIT)
    assert bootstrap(tree).returncode == 0
    redone = snakemake()
    assert redone.returncode == 0, redone.stderr[-3000:]
    log = (work / "results/test/logs/simulate/N30_seed1.log").read_text()
    assert "made with another build of the plugin" in log and "starting it over" in log, log
    run_json = json.loads((work / "results/test/runs/N30/seed1/run.json").read_text())
    assert run_json["plugin_fingerprint"] == fingerprint(tree)
    assert run_json["status"] == "complete"
