"""analysis/measure/frame_measures.py: the one streamed pass over a run's dumps measures each
dump once, with the same numbers as the kernels applied to every frame read whole, and keeps
whole only the frames it is asked for."""

import dataclasses

import numpy as np
import pytest

from analysis.io import reading
from analysis.measure import coarsening, frame_measures, regimes
from analysis.measure.windows import GROWTH_TAU_MAX
from conftest import THEORY_RUN, write_theory_run


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    return write_theory_run(tmp_path_factory.mktemp("frame_table_run"))


@pytest.fixture(scope="module")
def frames(run_dir):
    return reading.read_frames(run_dir)


def test_results_are_refused_before_compute():
    table = frame_measures.FrameTable(0.4, 0.85)
    with pytest.raises(RuntimeError, match=r"FrameTable.measures is read before compute\(\)"):
        table.measures


def test_one_pass_gives_the_kernels_numbers_of_every_frame(run_dir, frames):
    # the same MDAnalysis float32 values as reading.read_frames, so equal to the bit
    table = frame_measures.FrameTable(THEORY_RUN.phi, THEORY_RUN.alpha).compute(run_dir)
    measures = table.measures
    assert [m.tau for m in measures] == [f.tau for f in frames]
    k, groups = frame_measures.unstable_shear_modes(THEORY_RUN.phi, THEORY_RUN.alpha,
                                                    frames[0].box_length)
    np.testing.assert_array_equal(table.mode_k, k)
    for m, f in zip(measures, frames):
        assert m.shear == frame_measures.shear_fit_of(f)
        assert m.energy == frame_measures.energy_of(f)
        xi, ell = coarsening.frame_lengths(f)
        assert (m.ell, np.isnan(m.xi)) == (ell, np.isnan(xi))
        assert np.isnan(xi) or m.xi == xi
        assert m.clusters.cluster_fraction == regimes.structure.cluster_measure(
            f.positions, f.box_length).cluster_fraction
        if frame_measures.is_early(f.tau, GROWTH_TAU_MAX):
            np.testing.assert_array_equal(m.mode_power,
                                          frame_measures.transverse_mode_power(f, groups))
        else:
            assert m.mode_power is None
    early = [m for m in measures if m.mode_power is not None]
    assert len(early) >= 3          # the theory run has an early window to test


def test_only_the_last_frame_is_kept_whole_unless_asked(run_dir, frames):
    table = frame_measures.FrameTable(THEORY_RUN.phi, THEORY_RUN.alpha).compute(run_dir)
    assert table.kept_frames == []
    np.testing.assert_array_equal(table.last_frame.positions, frames[-1].positions)
    late = frame_measures.FrameTable(THEORY_RUN.phi, THEORY_RUN.alpha,
                                     keep_from_tau=200.0).compute(run_dir)
    assert [f.tau for f in late.kept_frames] == [f.tau for f in frames if f.tau >= 200.0]


def test_the_classifier_of_measured_numbers_is_the_frames_classifier(frames):
    late = regimes.late_frames(frames)
    by_frames = regimes.classify_frames(late)
    by_numbers = regimes.classify_measured(
        [frame_measures.shear_fit_of(f).scaled_amplitude.value for f in late],
        [regimes.structure.cluster_measure(f.positions, f.box_length) for f in late],
        len(late[-1].positions))
    assert dataclasses.asdict(by_numbers) == dataclasses.asdict(by_frames)
    with pytest.raises(ValueError, match="one A/v̄0 and one cluster measure per frame"):
        regimes.classify_measured([0.1, 0.2], [regimes.structure.cluster_measure(
            late[0].positions, late[0].box_length)], 400)
