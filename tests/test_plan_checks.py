"""workflow/plan_checks.py: the settings records, the product checks on planted folders, one sweep
per results folder, and the writability check (the pipeline's plan-time checks as functions;
tests/test_pipeline.py runs them end to end)."""
import json
import os
from pathlib import Path

import pytest

from conftest import write_synthetic_run
from workflow import plan_checks


# ---------------------------------------------------------------- settings records
def test_a_record_is_named_by_its_content():
    path, text = plan_checks.record_path("res/settings", "analysis", {"options": "--tau-fit-min 3"})
    again, _ = plan_checks.record_path("res/settings", "analysis", {"options": "--tau-fit-min 3"})
    other, _ = plan_checks.record_path("res/settings", "analysis", {"options": "--tau-fit-min 4"})
    assert path == again != other
    assert plan_checks.RECORD_NAME.match(Path(path).name)["family"] == "analysis"
    assert json.loads(text) == {"options": "--tau-fit-min 3"}


def test_writing_a_record_removes_the_familys_older_records_only(tmp_path):
    settings = tmp_path / "settings"
    old, old_text = plan_checks.record_path(settings, "simulate_N30", {"x": 1})
    plan_checks.write_record(old, old_text)
    legacy = [settings / "simulate_N30.json", settings / "simulate.json"]   # before digests
    for path in legacy:
        path.write_text("{}\n")
    # other families, one whose name starts with this one's, one with dots in its name
    keep = [plan_checks.record_path(settings, "simulate_N300", {"x": 1}),
            plan_checks.record_path(settings, "stiff_limit_N30_kappa0.05_nc10", {"x": 1})]
    for path, text in keep:
        plan_checks.write_record(path, text)
    new, new_text = plan_checks.record_path(settings, "simulate_N30", {"x": 2})
    plan_checks.write_record(new, new_text)
    # an old record left behind would make outputs of x = 2 look up to date when x = 1 is back
    assert not Path(old).exists() and not any(path.exists() for path in legacy)
    assert Path(new).read_text() == new_text
    assert all(Path(path).exists() for path, _ in keep)
    assert not list(settings.glob("*.tmp.*"))


# ---------------------------------------------------------------- product checks
def test_json_damage(tmp_path):
    good, cut, listed = tmp_path / "a.json", tmp_path / "b.json", tmp_path / "c.json"
    good.write_text('{"runs": []}')
    cut.write_text('{"runs": [1, 2')        # a truncated summary.json
    listed.write_text("[1]")
    assert plan_checks.json_damage(good) is None
    assert plan_checks.json_damage(tmp_path / "missing.json") is None   # its rule makes it
    assert plan_checks.json_damage(cut).startswith("does not parse")
    assert plan_checks.json_damage(listed) == "holds a JSON list, not an object"
    binary = tmp_path / "d.json"
    binary.write_bytes(b"\xff\xfe{")
    assert plan_checks.json_damage(binary).startswith("does not parse")


def test_json_folder_damage(tmp_path):
    from physics.contracts import HYDRO_JSON
    folder = tmp_path / "hydro" / "N30"
    assert plan_checks.json_folder_damage(folder, HYDRO_JSON) is None     # its rule makes it
    folder.mkdir(parents=True)
    assert plan_checks.json_folder_damage(folder, HYDRO_JSON) == f"{HYDRO_JSON} is missing"
    (folder / HYDRO_JSON).write_text('{"N": 3')
    assert plan_checks.json_folder_damage(folder, HYDRO_JSON).startswith(
        f"{HYDRO_JSON} does not parse")
    (folder / HYDRO_JSON).write_text('{"N": 30}')
    assert plan_checks.json_folder_damage(folder, HYDRO_JSON) is None


def test_yaml_damage(tmp_path):
    snapshot = tmp_path / "config.yaml"
    snapshot.write_text("alpha: 0.85\nN: [30, 60]\n")
    assert plan_checks.yaml_damage(snapshot) is None
    snapshot.write_text("alpha: 0.85\nN: [30, 6")
    assert plan_checks.yaml_damage(snapshot).startswith("does not parse")


def whole_figure(stem):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from analysis.present.figures.style import save_figure
    fig = plt.figure(figsize=(1, 1))
    paths = save_figure(fig, stem)
    plt.close(fig)
    return paths


def test_figure_damage_of_cut_and_whole_files(tmp_path):
    png, pdf = whole_figure(tmp_path / "fig")
    assert plan_checks.figure_damage(png) is None and plan_checks.figure_damage(pdf) is None
    for path in (png, pdf):
        data = path.read_bytes()
        path.write_bytes(data[: len(data) // 2])
        assert "is not a whole" in plan_checks.figure_damage(path)
    assert plan_checks.figure_damage(tmp_path / "none.png") is None


def test_figure_folder_damage(tmp_path):
    folder = tmp_path / "theory"
    assert plan_checks.figure_folder_damage(folder) is None           # missing: its rule runs
    folder.mkdir()
    assert plan_checks.figure_folder_damage(folder) == "holds no figure"
    whole_figure(folder / "fig1")
    whole_figure(folder / "fig2")
    assert plan_checks.figure_folder_damage(folder) is None
    (folder / "fig2.pdf").unlink()
    assert plan_checks.figure_folder_damage(folder) == "fig2.pdf is missing (its PNG is there)"


def test_html_damage(tmp_path):
    page = tmp_path / "summary.html"
    page.write_text("<html><body>table</body></html>\n")
    assert plan_checks.html_damage(page) is None
    page.write_text("<html><body>tab")
    assert "cut short" in plan_checks.html_damage(page)


@pytest.fixture
def finished_run(tmp_path):
    """conftest's synthetic run (run.json "complete", two whole dumps) with its marker."""
    run = write_synthetic_run(tmp_path / "runs" / "N400" / "seed7")
    (run.path / plan_checks.MARKER).write_text("complete\n")
    return run.path


def test_a_whole_finished_run_is_trusted(finished_run):
    assert plan_checks.run_damage(finished_run) is None


def test_a_finished_run_with_a_dump_missing_or_cut_is_redone(finished_run):
    dump = finished_run / "dumps" / "tau_00002.00.dump"
    data = dump.read_bytes()
    dump.write_bytes(data[: len(data) - 200])       # cut by a full disk
    reason, redo = plan_checks.run_damage(finished_run)
    assert redo and "tau_00002.00.dump: incomplete dump" in reason
    assert str(finished_run) not in reason           # named inside the run folder
    dump.unlink()
    reason, redo = plan_checks.run_damage(finished_run)
    assert redo and "tau_00002.00.dump" in reason and "not found" in reason


def test_a_finished_run_is_judged_without_its_marker_too(finished_run):
    # run.json "complete" and no marker: the simulate job would see "already complete"
    (finished_run / plan_checks.MARKER).unlink()
    (finished_run / "dumps" / "frames.csv").unlink()
    reason, redo = plan_checks.run_damage(finished_run)
    assert redo and "frames.csv is missing" in reason


def test_a_corrupt_or_missing_run_json_beside_a_marker_is_redone(finished_run):
    record = finished_run / "run.json"
    record.write_text('{"N": 400, "sta')
    reason, redo = plan_checks.run_damage(finished_run)
    assert redo and reason.startswith("run.json does not parse")
    record.unlink()
    assert plan_checks.run_damage(finished_run) == ("run.json is missing", True)


def test_a_marker_beside_an_unfinished_run_drops_the_marker_only(finished_run):
    record = finished_run / "run.json"
    record.write_text(json.dumps({**json.loads(record.read_text()), "status": "running"}))
    reason, redo = plan_checks.run_damage(finished_run)
    assert not redo and "status is 'running'" in reason     # the driver resumes it


def test_an_unfinished_run_is_left_to_the_driver(finished_run):
    (finished_run / plan_checks.MARKER).unlink()
    record = finished_run / "run.json"
    record.write_text(json.dumps({**json.loads(record.read_text()), "status": "running"}))
    (finished_run / "dumps" / "tau_00002.00.dump").unlink()
    assert plan_checks.run_damage(finished_run) is None


def test_apply_repair_moves_the_run_aside_and_removes_stale_figures(tmp_path, finished_run):
    results = tmp_path
    target = plan_checks.moved_aside_path(results, finished_run)
    assert target == results / "damaged" / "runs" / "N400" / "seed7"
    stale = results / "figures" / "runs" / "N30_seed1"
    stale.mkdir(parents=True)
    (stale / "fig3.png").write_bytes(b"x")
    plan_checks.apply_repair({"move": str(finished_run), "to": str(target), "remove": []})
    plan_checks.apply_repair({"move": None, "remove": [str(stale)]})
    assert not finished_run.exists() and (target / "run.json").is_file()
    assert not stale.exists()


def test_a_run_is_redone_once_only(tmp_path, finished_run):
    line, target = plan_checks.run_repair(tmp_path, finished_run, "run.json is missing")
    assert target == tmp_path / "damaged" / "runs" / "N400" / "seed7"
    assert line == (f"{finished_run}: run.json is missing: moved aside to {target} (when the "
                    f"jobs start); the run is redone from its seed")
    target.mkdir(parents=True)       # redone once already, and damaged again
    line, again = plan_checks.run_repair(tmp_path, finished_run, "run.json is missing")
    assert again is None and "redone once already" in line and f"delete {target}" in line


# ---------------------------------------------------------------- one sweep per folder
def test_runs_left_out_of_the_config(tmp_path):
    results = tmp_path / "results"
    for rel in ("runs/N30/seed1", "runs/N30/seed2", "runs/N60/seed1",
                "scenes/phi0.4_alpha0.5/runs/N40/seed1"):
        (results / rel).mkdir(parents=True)
        (results / rel / "run.json").write_text("{}")
    (results / "runs" / "N90" / "seed1").mkdir(parents=True)     # no run.json: not a run
    wanted = [f"{results}/runs/N30/seed1", f"{results}/runs/N30/seed2",
              f"{results}/runs/N60/seed1", f"{results}/runs/N60/seed2"]
    assert plan_checks.runs_left_out(results, wanted) == [
        f"{results}/scenes/phi0.4_alpha0.5/runs/N40/seed1"]
    assert plan_checks.runs_left_out(results, wanted[:1]) == [
        f"{results}/runs/N30/seed2", f"{results}/runs/N60/seed1",
        f"{results}/scenes/phi0.4_alpha0.5/runs/N40/seed1"]
    assert plan_checks.sizes_and_seeds(plan_checks.folder_runs(results)) == ([30, 40, 60], [1, 2])


def test_unwritable_names_the_nearest_existing_folder_once(tmp_path):
    (tmp_path / "results").mkdir()
    outputs = [tmp_path / "results" / "summary.json", tmp_path / "results" / "runs" / "N30" / "x",
               tmp_path / "elsewhere" / "y"]
    # root writes anywhere (chmod cannot show it): the permission answer is given
    read_only = str(tmp_path / "results")
    access = lambda path, mode: str(path) != read_only       # noqa: E731
    assert plan_checks.unwritable(outputs, access=access) == [read_only]
    assert plan_checks.unwritable(outputs) == []
    if os.geteuid() != 0:
        os.chmod(read_only, 0o555)
        try:
            assert plan_checks.unwritable(outputs) == [read_only]
        finally:
            os.chmod(read_only, 0o755)


def test_a_read_only_results_folder_is_said_in_one_line(tmp_path):
    results = tmp_path / "results" / "test"
    assert plan_checks.read_only_line(results) is None        # not there yet: made by the run
    results.mkdir(parents=True)
    assert plan_checks.read_only_line(results) is None
    line = plan_checks.read_only_line(results, access=lambda path, mode: False)
    assert line.startswith(f"{results} cannot be written (read-only)") and "\n" not in line
