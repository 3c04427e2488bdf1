"""benchmarks/bench_scaling.py: the simulation is timed at the 1 % target's setting."""

from __future__ import annotations


def test_scene_is_the_one_percent_targets_setting():
    from benchmarks.bench_scaling import SCENE_TARGET, scene_settings
    from driver.settings import accuracy_setting
    chosen, _ = accuracy_setting(SCENE_TARGET, 0.85, 0.4)
    s = scene_settings(4000)
    assert SCENE_TARGET == 0.01 and s.N == 4000 and (s.alpha, s.phi) == (0.85, 0.4)
    assert (s.kappa, s.steps_per_contact, s.calibrate) == (
        chosen["kappa"], chosen["steps_per_contact"], chosen["calibrate"])
