"""analysis/io/reading.py: run folders and LAMMPS dumps (ARCHITECTURE.md formats)."""

import json

import numpy as np
import numpy.testing as npt
import pytest

from analysis.io.reading import (Frame, read_frame, read_frames, read_settings, read_timeseries,
                                 wrap_into_box)
from physics.contracts import TIMESERIES_COLUMNS

FLOAT32_REL = 2.0**-24  # float32 round-to-nearest: relative error <= half an ulp

# Atoms out of id order; atom 1 sits outside the box (dumps are wrapped only at re-neighbouring).
TINY_DUMP = """ITEM: TIMESTEP
1200
ITEM: NUMBER OF ATOMS
3
ITEM: BOX BOUNDS pp pp pp
0 10.5
0 10.5
-0.5 0.5
ITEM: ATOMS id type x y z vx vy vz
3 1 1.1234567890123457 2.5 0 0.12345678901234568 -1.0000000000000001e-07 0
1 1 10.600000000000001 -0.10000000000000001 0 1.0000000001 2 0
2 1 5 5 0 -3 4 0
"""
TINY_IDS = np.array([1, 2, 3])
TINY_POSITIONS = np.array([[10.600000000000001 - 10.5, 10.5 - 0.10000000000000001], [5.0, 5.0],
                           [1.1234567890123457, 2.5]])
TINY_VELOCITIES = np.array([[1.0000000001, 2.0], [-3.0, 4.0],
                            [0.12345678901234568, -1.0000000000000001e-07]])


@pytest.fixture
def tiny_dump(tmp_path):
    path = tmp_path / "tiny.dump"
    path.write_text(TINY_DUMP)
    return path


def test_read_frame_sorts_by_id_wraps_and_keeps_float32_precision(tiny_dump):
    frame = read_frame(tiny_dump, tau=3.0, t=4.0, lam=5.0, E=6.0)
    assert isinstance(frame, Frame)
    npt.assert_array_equal(frame.ids, TINY_IDS)
    assert frame.step == 1200 and frame.box_length == 10.5 and frame.n_particles == 3
    assert (frame.tau, frame.t, frame.lam, frame.E) == (3.0, 4.0, 5.0, 6.0)
    assert frame.positions.dtype == np.float64 and frame.velocities.shape == (3, 2)
    assert np.all((frame.positions >= 0) & (frame.positions < frame.box_length))
    # Positions are float32 of values up to L: absolute error <= L * 2^-24 (plus the wrap).
    npt.assert_allclose(frame.positions, TINY_POSITIONS, rtol=0, atol=2 * 10.5 * FLOAT32_REL)
    npt.assert_allclose(frame.velocities, TINY_VELOCITIES, rtol=FLOAT32_REL, atol=0)


def test_read_frame_float64_is_exact(tiny_dump):
    frame = read_frame(tiny_dump, precision="float64")
    npt.assert_array_equal(frame.velocities, TINY_VELOCITIES)  # %.17g round-trips doubles
    npt.assert_allclose(frame.positions, TINY_POSITIONS, rtol=0, atol=4e-15)  # wrap: x - L


@pytest.mark.parametrize("bad_bounds, match", [("0.1 10.5\n0 10.5", "origin"),
                                               ("0 10.5\n0 11", "square")])
def test_read_frame_refuses_other_boxes(tmp_path, bad_bounds, match):
    path = tmp_path / "bad.dump"
    path.write_text(TINY_DUMP.replace("0 10.5\n0 10.5", bad_bounds))
    with pytest.raises(ValueError, match=match):
        read_frame(path)


def test_read_frame_refuses_extra_header_sections(tmp_path):
    path = tmp_path / "timed.dump"
    path.write_text(TINY_DUMP.replace("ITEM: TIMESTEP\n1200\n", "ITEM: TIMESTEP\n1200\nITEM: TIME\n0.5\n"))
    with pytest.raises(ValueError, match="dump_modify time"):
        read_frame(path)


def test_read_frame_refuses_dump_without_velocities(tmp_path):
    lines = TINY_DUMP.replace(" vx vy vz", "").splitlines()
    text = "\n".join(lines[:9] + [" ".join(l.split()[:5]) for l in lines[9:]]) + "\n"
    path = tmp_path / "novel.dump"
    path.write_text(text)
    with pytest.raises(ValueError, match="vx"):
        read_frame(path)


def test_read_frame_refuses_unknown_precision(tiny_dump):
    with pytest.raises(ValueError, match="precision"):
        read_frame(tiny_dump, precision="float16")


def test_wrap_into_box_maps_round_off_below_zero_inside():
    wrapped = wrap_into_box(np.array([[-1e-17, 3.0], [7.0, -2.0]]), 7.0)
    assert np.all((wrapped >= 0) & (wrapped < 7.0))
    npt.assert_array_equal(wrapped[1], [0.0, 5.0])


def test_read_settings_and_timeseries(synthetic_run):
    settings = read_settings(synthetic_run.path)
    assert settings["N"] == synthetic_run.N and settings["status"] == "complete"
    series = read_timeseries(synthetic_run.path)
    assert list(series)[:10] == list(TIMESERIES_COLUMNS)
    lengths = {len(v) for v in series.values()}
    assert len(lengths) == 1 and lengths.pop() > 2
    # The fixture wrote E = exp(-2 g τ) with %.17g: read back to round-off.
    npt.assert_allclose(series["E"], np.exp(-2 * synthetic_run.decay_rate * series["tau"]),
                        rtol=1e-15)
    assert series["tau"][0] == 0.0 and np.all(np.diff(series["tau"]) > 0)


def test_read_timeseries_single_row_and_missing_column(tmp_path):
    header = ",".join(TIMESERIES_COLUMNS)
    (tmp_path / "timeseries.csv").write_text(header + "\n0,0,0,0,4,1,1,0.01,0,0\n")
    series = read_timeseries(tmp_path)
    assert series["omega"].shape == (1,) and series["omega"][0] == 4.0
    (tmp_path / "timeseries.csv").write_text(header.replace(",kappa", "") + "\n0,0,0,0,4,1,1,0,0\n")
    with pytest.raises(ValueError, match="kappa"):
        read_timeseries(tmp_path)


def test_read_frames_attaches_frames_csv_values(synthetic_run):
    frames = read_frames(synthetic_run.path)
    assert [f.tau for f in frames] == [1.0, 2.0]
    for frame, truth in zip(frames, synthetic_run.frames):
        assert frame.step == truth["step"] and frame.t == truth["t"]
        assert frame.lam == truth["lambda"] and frame.E == truth["E"]
        assert frame.box_length == synthetic_run.L and frame.n_particles == synthetic_run.N
        npt.assert_allclose(frame.positions, truth["positions"], rtol=0,
                            atol=synthetic_run.L * FLOAT32_REL)
        npt.assert_allclose(frame.velocities, truth["velocities"], rtol=FLOAT32_REL)
    exact = read_frames(synthetic_run.path, precision="float64")
    for frame, truth in zip(exact, synthetic_run.frames):
        npt.assert_array_equal(frame.positions, truth["positions"])
        npt.assert_array_equal(frame.velocities, truth["velocities"])


def test_read_frames_refuses_step_mismatch(synthetic_run):
    table = synthetic_run.path / "dumps" / "frames.csv"
    lines = table.read_text().splitlines()
    name, step, *rest = lines[1].split(",")
    lines[1] = ",".join([name, str(int(step) + 1), *rest])
    table.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match="step"):
        read_frames(synthetic_run.path)


def test_missing_files_are_named(tmp_path):
    with pytest.raises(FileNotFoundError, match="run.json"):
        read_settings(tmp_path)
    with pytest.raises(FileNotFoundError, match="frames.csv"):
        read_frames(tmp_path)
    (tmp_path / "run.json").write_text(json.dumps({"N": 1}))
    assert read_settings(tmp_path) == {"N": 1}


# --- a run folder against its run.json; read errors name the file (issue 10, case 8) ---------

from analysis.io.reading import RunFolderError, partial_reasons  # noqa: E402


def test_a_complete_run_has_no_partial_reasons(synthetic_run):
    assert partial_reasons(synthetic_run.path) == []


def _rewrite_json(path, **changes):
    path.write_text(json.dumps({**json.loads(path.read_text()), **changes}))


def test_a_run_still_running_is_partial(synthetic_run):
    _rewrite_json(synthetic_run.path / "run.json", status="running")
    reasons = partial_reasons(synthetic_run.path)
    assert len(reasons) == 1 and "status is 'running'" in reasons[0]


def test_a_run_short_of_its_end_is_partial(synthetic_run):
    _rewrite_json(synthetic_run.path / "run.json", tau_end=4.0, dump_tau=[1.0, 2.0, 4.0])
    assert any("before tau_end = 4" in r for r in partial_reasons(synthetic_run.path))
    _rewrite_json(synthetic_run.path / "run.json", tau_reached=3.0)
    reasons = partial_reasons(synthetic_run.path)
    assert any("ends at tau = 2, run.json says the run reached tau = 3" in r for r in reasons)
    # the dump at 4 lies past the data's end: not expected of the data there is
    assert not any("no row for the dumps" in r for r in reasons), reasons


def test_a_header_only_timeseries_is_partial(synthetic_run):
    path = synthetic_run.path / "timeseries.csv"
    path.write_text(path.read_text().splitlines()[0] + "\n")
    assert f"{path}: a header and no rows" in partial_reasons(synthetic_run.path)


def test_a_non_monotone_timeseries_is_partial(synthetic_run):
    # what two drivers writing one folder left: rows of both, interleaved
    path = synthetic_run.path / "timeseries.csv"
    lines = path.read_text().splitlines()
    path.write_text("\n".join(lines + lines[3:6]) + "\n")
    reasons = partial_reasons(synthetic_run.path)
    assert any(f"{path}: tau is not monotone at row {len(lines)}" in r for r in reasons), reasons


def test_a_timeseries_with_nul_bytes_is_named(synthetic_run):
    path = synthetic_run.path / "timeseries.csv"
    with open(path, "ab") as f:
        f.write(b"\0" * 40 + b"\n")
    with pytest.raises(RunFolderError, match=f"{path}: unreadable rows"):
        read_timeseries(synthetic_run.path)
    assert any(str(path) in r for r in partial_reasons(synthetic_run.path))


def test_a_corrupt_run_json_is_named(synthetic_run):
    path = synthetic_run.path / "run.json"
    path.write_text(path.read_text()[:40])
    with pytest.raises(RunFolderError, match=f"{path} is not valid JSON"):
        read_settings(synthetic_run.path)


def test_a_torn_frames_row_is_named(synthetic_run):
    path = synthetic_run.path / "dumps" / "frames.csv"
    lines = path.read_text().splitlines()
    path.write_text("\n".join(lines[:2] + [lines[2][:20]]) + "\n")
    with pytest.raises(RunFolderError, match=rf"{path}, line 3: torn row \(2 of 6 values\)"):
        read_frames(synthetic_run.path)
    reasons = partial_reasons(synthetic_run.path)
    assert any("line 3: torn row" in r for r in reasons)
    assert any("no row for the dumps at tau = 2" in r for r in reasons), reasons
    assert [f.tau for f in read_frames(synthetic_run.path, skip_damaged=True)] == [1.0]


@pytest.mark.parametrize("keep", [0.5, 0.05])          # inside the atoms, inside the header
def test_a_truncated_dump_is_named(synthetic_run, keep):
    path = synthetic_run.path / "dumps" / synthetic_run.frames[1]["file"]
    data = path.read_bytes()
    path.write_bytes(data[:int(len(data) * keep)])
    with pytest.raises(RunFolderError, match=f"{path}: incomplete dump"):
        read_frames(synthetic_run.path)
    assert any(f"{path}: incomplete dump" in r for r in partial_reasons(synthetic_run.path))
    assert [f.tau for f in read_frames(synthetic_run.path, skip_damaged=True)] == [1.0]


def test_a_missing_dump_is_partial(synthetic_run):
    (synthetic_run.path / "dumps" / synthetic_run.frames[0]["file"]).unlink()
    reasons = partial_reasons(synthetic_run.path)
    assert len(reasons) == 1 and "tau_00001.00.dump" in reasons[0] and "not found" in reasons[0]
