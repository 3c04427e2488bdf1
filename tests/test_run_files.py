"""Tests of driver/run_files.py: the dumps in each format read back by the analysis."""

import numpy as np
import pytest

from analysis.io.reading import read_frames
from driver.run_files import RunFiles
from driver.settings import RunSettings
from physics.contracts import DUMP_FORMATS, dump_name


@pytest.mark.parametrize("dump_format", sorted(DUMP_FORMATS))
def test_a_dump_in_either_format_reads_back_to_float32(tmp_path, dump_format):
    s = RunSettings(N=100, tau_end=2.0, dump_tau=(1.0,), dump_format=dump_format)
    rng = np.random.default_rng(3)
    # the gathered 3D arrays LAMMPS gives (z = 0)
    x = np.column_stack([rng.uniform(0.0, s.box_length, (s.N, 2)), np.zeros(s.N)])
    v = np.column_stack([rng.normal(0.0, 1.0, (s.N, 2)), np.zeros(s.N)])
    files = RunFiles(tmp_path, s, is_root=True)
    files.prepare(resume=False)
    files.open(truncate_to=None)
    values = {"log_lambda": np.log(2.0), "tau": 1.01, "t": 0.3, "lambda": 2.0, "E": 0.25}
    files.write_dump(1.0, 17, x, v, values)
    files.close()
    assert sorted(p.name for p in (tmp_path / "dumps").iterdir()) == \
        sorted(["frames.csv", dump_name(1.0, dump_format)])
    (frame,) = read_frames(tmp_path)
    # float32 rounding of values up to L (positions) and ~3 (velocities): 6e-8 relative
    np.testing.assert_allclose(frame.positions, x[:, :2], rtol=0, atol=1e-6 * s.box_length)
    np.testing.assert_allclose(frame.velocities, v[:, :2] / 2.0, rtol=0, atol=1e-6 * np.abs(v).max())
    assert (frame.step, frame.tau, frame.lam) == (17, 1.01, 2.0)


def test_a_fresh_start_removes_old_dumps_of_both_formats(tmp_path):
    (tmp_path / "dumps").mkdir()
    for fmt in DUMP_FORMATS:
        (tmp_path / "dumps" / dump_name(1.0, fmt)).write_text("old")
    RunFiles(tmp_path, RunSettings(N=100), is_root=True).prepare(resume=False)
    assert list((tmp_path / "dumps").iterdir()) == []
