"""Tests of analysis/io/trajectory.py: a run's dumps (text or gz) streamed through one MDAnalysis
Universe, and its per-frame pass, against today's reader (analysis/io/reading.py)."""

import json

import numpy as np
import pytest

from analysis.measure import frame_measures
from analysis.io import reading
from analysis.io import trajectory
from physics.contracts import dump_name, open_dump


def gzip_run(run):
    """The synthetic run's dumps rewritten as .gz (as the driver writes them with dump_format
    gz), frames.csv and run.json saying so."""
    dumps = run.path / "dumps"
    table = (dumps / "frames.csv").read_text()
    for frame in run.frames:
        text = (dumps / frame["file"]).read_text()
        name = dump_name(frame["tau"], "gz")
        with open_dump(dumps / name, "wt") as f:
            f.write(text)
        (dumps / frame["file"]).unlink()
        table = table.replace(frame["file"], name)
        frame["file"] = name
    (dumps / "frames.csv").write_text(table)
    settings = json.loads((run.path / "run.json").read_text())
    (run.path / "run.json").write_text(json.dumps({**settings, "dump_format": "gz"}))
    return run


@pytest.fixture(params=["text", "gz"])
def planted(request, synthetic_run):
    return synthetic_run if request.param == "text" else gzip_run(synthetic_run)


def test_the_streamed_frames_are_todays_frames(planted, synthetic_run):
    streamed = list(trajectory.iter_frames(planted.path))
    today = reading.read_frames(planted.path)
    assert len(streamed) == len(today) == 2
    for a, b in zip(streamed, today):
        # the same MDAnalysis float32 values, so equal to the bit
        np.testing.assert_array_equal(a.positions, b.positions)
        np.testing.assert_array_equal(a.velocities, b.velocities)
        np.testing.assert_array_equal(a.ids, b.ids)
        assert (a.tau, a.t, a.lam, a.E, a.step, a.box_length) == \
            (b.tau, b.t, b.lam, b.E, b.step, b.box_length)
    assert reading.partial_reasons(planted.path) == []


def test_float32_is_within_its_rounding_of_the_planted_float64(planted):
    """The measurement behind the module's choice of float32: positions to 1e-6 L (float32
    keeps 24 bits, 6e-8 relative, of values up to L), velocities and E to 1e-6 relative."""
    for frame, truth in zip(trajectory.iter_frames(planted.path), planted.frames):
        x = reading.wrap_into_box(truth["positions"], frame.box_length)
        assert np.abs(frame.positions - x).max() <= 1e-6 * frame.box_length
        v = truth["velocities"]
        assert np.abs(frame.velocities - v).max() <= 1e-6 * np.abs(v).max()
        assert frame_measures.energy_of(frame) == pytest.approx(truth["E"], rel=1e-6)


def test_the_frame_pass_table_matches_todays_per_frame_numbers(planted):
    measures = {"E_dump": frame_measures.energy_of,
                "T_bar": lambda f: frame_measures.shear_fit_of(f).T_bar.value}
    result = trajectory.FramePass(planted.path, measures).run().results
    today = reading.read_frames(planted.path)
    assert result.frames == 2
    np.testing.assert_array_equal(result.table["tau"], [f.tau for f in today])
    np.testing.assert_array_equal(result.table["step"], [f.step for f in today])
    assert result.table["E_dump"] == [frame_measures.energy_of(f) for f in today]
    assert result.table["T_bar"] == [frame_measures.shear_fit_of(f).T_bar.value for f in today]


def test_a_cut_gz_dump_is_named_incomplete(synthetic_run):
    run = gzip_run(synthetic_run)
    path = run.path / "dumps" / run.frames[1]["file"]
    path.write_bytes(path.read_bytes()[:-40])
    with pytest.raises(reading.RunFolderError, match=f"{path}: incomplete dump"):
        trajectory.dump_rows(run.path)
    assert any(f"{path}: incomplete dump" in r for r in reading.partial_reasons(run.path))
    assert [f.tau for f in trajectory.iter_frames(run.path, skip_damaged=True)] == [1.0]


def test_a_gz_run_missing_a_dump_names_the_gz_file(synthetic_run):
    run = gzip_run(synthetic_run)
    table = run.path / "dumps" / "frames.csv"
    table.write_text("\n".join(table.read_text().splitlines()[:2]) + "\n")
    reasons = reading.partial_reasons(run.path)
    assert len(reasons) == 1 and "no row for the dumps at tau = 2" in reasons[0]
