"""benchmarks/bench_pipeline.py: the efficiency and the stage table from snakemake's job records
(planted metadata; the benchmark itself runs a whole job and is never run in the suite)."""

from __future__ import annotations

import json

import pytest

from benchmarks import bench_pipeline as bp


def plant_metadata(workdir, jobs):
    folder = workdir / ".snakemake" / "metadata"
    folder.mkdir(parents=True)
    for i, (rule, start, end, outputs) in enumerate(jobs):
        for k in range(outputs):     # one file per output, sharing the job's times
            (folder / f"{i}_{k}").write_text(json.dumps({
                "rule": rule, "starttime": start, "endtime": end, "job_hash": i,
                "shellcmd": f"env PYTHONPATH=x py -m analysis.{rule} a 'b c' > log 2>&1"}))
    (folder / "incomplete").write_text(json.dumps({"rule": "simulate", "starttime": None,
                                                   "endtime": None}))


def test_the_efficiency_is_the_wall_over_the_runs_per_core(tmp_path):
    plant_metadata(tmp_path, [("simulate", 0.0, 4.0, 1), ("simulate", 0.0, 6.0, 1),
                              ("analyse", 6.0, 7.0, 1), ("sweep_figures", 7.0, 8.0, 2)])
    jobs = bp.job_records(tmp_path)
    assert [j["rule"] for j in jobs] == ["simulate", "simulate", "analyse", "sweep_figures"]
    result = bp.stage_table(jobs, wall=10.0, cores=2, sessions=7.0, replays={})
    # runs: 4 + 6 s over 2 cores = 5 s; the job took 10 s
    assert result["efficiency"] == pytest.approx(2.0)
    stages = result["stages"]
    assert stages["runs: session (loop, checkpoints, dumps, tables)"] == [7.0, 2]
    assert stages["runs: start-up (process, imports, LAMMPS, initial state)"] == [3.0, 2]
    assert stages["figures"] == [1.0, 1]           # one job, though two output files
    # busy 12 s over 2 cores = 6 s of the 10 s wall
    assert stages["snakemake overhead (wall - busy seconds / cores)"] == [4.0, 0]
    assert "efficiency 2.00" in bp.render(result)


def test_a_replayed_command_is_its_module_and_arguments():
    assert bp.replayed_command("env PYTHONPATH=/r /v/python -m analysis.stages.sweep --runs 'a b' c"
                               " --out s.json > log 2>&1") == (
        "analysis.stages.sweep", ["--runs", "a b", "c", "--out", "s.json"])


def test_bad_options_are_refused_in_one_line(tmp_path, capsys):
    assert bp.main(["--cores", "0"]) == 2
    assert "--cores must be >= 1, got 0" in capsys.readouterr().err
    assert bp.main(["--configfile", str(tmp_path / "none.yaml")]) == 2
    assert "no such file" in capsys.readouterr().err


def test_measurements_compare_side_by_side(tmp_path):
    plant_metadata(tmp_path, [("simulate", 0.0, 4.0, 1), ("sweep", 4.0, 9.0, 1)])
    first = bp.stage_table(bp.job_records(tmp_path), 10.0, 2, 3.0, {})
    second = {**first, "stages": {**first["stages"], "hydrodynamics": [1.0, 3]},
              "efficiency": 1.25}
    for label, result in (("before", first), ("after", second)):
        result.update(label=label, date="today", load_start=1.0, load_end=2.0)
    table = bp.compare([first, second]).splitlines()
    assert "before (today, load 1-2) | after (today, load 1-2)" in table[0]
    assert "| hydrodynamics | 0.0 | 1.0 (3) |" in table
    assert table[-1] == "| **efficiency** (wall / (runs / cores)) | 5.00 | 1.25 |"
