"""benchmarks/bench_frame_pass.py: the analysis' pass reads every dump of its synthetic run
(dumps and frames.csv, no run.json), and it prints one row per way of reading."""

from __future__ import annotations

from analysis.io import reading
from analysis.measure import frame_measures


def test_the_synthetic_run_is_measured_by_the_pass(tmp_path):
    from benchmarks.bench_analysis_scaling import ALPHA, PHI, synthetic_run
    synthetic_run(tmp_path, 200, dumps=3)
    assert len(reading.read_frames(tmp_path)) == 3
    table = frame_measures.FrameTable(PHI, ALPHA).compute(tmp_path)
    assert [m.tau for m in table.measures] == [200.0, 400.0, 600.0]


def test_the_table_has_a_row_per_way_of_reading(capsys):
    from benchmarks.bench_frame_pass import WAYS, main
    assert main(["--N", "100", "--dumps", "2"]) == 0
    rows = [line for line in capsys.readouterr().out.splitlines()[1:] if line.strip()]
    assert [name in row for name, row in zip(WAYS, rows)] == [True] * len(WAYS)
    assert all(float(row.split()[-2]) > 0 for row in rows)     # a peak memory in MB
