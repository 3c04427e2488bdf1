"""driver/settings.py: defaults, validation before any compute, derived quantities, records."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from physics.gas import box_length, collision_frequency
from driver.settings import (DEFAULT_DUMP_TAU, DEFAULT_PRESET, PRESETS, RunSettings,
                             default_dump_tau)

ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]


def test_defaults_are_valid_and_derived_values_follow_their_definitions():
    s = RunSettings()
    assert_allclose(s.box_length, box_length(s.N, s.phi))
    assert_allclose(s.omega_ref, collision_frequency(s.phi, s.T_ref))
    # kappa is the contact fraction at T_ref by construction
    assert_allclose(s.contact_time * collision_frequency(s.phi, s.T_ref), s.kappa, rtol=1e-15)
    assert_allclose(s.dt * s.steps_per_contact, s.contact_time, rtol=1e-15)


@pytest.mark.parametrize("change, name", [
    ({"alpha": 0.0}, "alpha"), ({"alpha": 1.01}, "alpha"),
    ({"kappa": 0.0}, "kappa"), ({"kappa": 0.11}, "kappa"), ({"N": 1000, "phi": 0.01, "kappa": 0.02}, "overlap by"),
    ({"steps_per_contact": 4}, "steps_per_contact"), ({"steps_per_contact": 5.5}, "steps_per_contact"),
    ({"N": 1}, "N"), ({"phi": 0.0}, "phi"), ({"phi": math.pi / 4}, "phi"),
    ({"seed": -1}, "seed"), ({"T_ref": 0.0}, "T_ref"),
    ({"tau_end": None}, "stop criterion"), ({"tau_end": -1.0}, "tau_end"),
    ({"E_end": 2.0}, "E_end"), ({"dump_tau": (700.0,)}, "dump_tau"),
    ({"chunk_tau": 0.0}, "chunk_tau"), ({"record_tau_first": 1.0}, "record_tau_first"),
    ({"records_per_decade": 0}, "records_per_decade"), ({"rescale": "temperature"}, "rescale"),
    ({"smoothing_tau": 0.0}, "smoothing_tau"), ({"checkpoint_every": 0}, "checkpoint_every"),
    ({"skin": 0.0}, "skin"), ({"phi": 0.76}, r"phi must be in \(0, 0.75\]"),
    ({"dump_tau": (1.0, 2.0, 1.0)}, "distinct"),
    ({"dump_format": "xtc"}, r"dump_format must be one of \['gz', 'text'\]"),
])
def test_bad_settings_are_refused_naming_the_parameter(change, name):
    with pytest.raises(ValueError, match=name):
        RunSettings(**change)


def test_steps_per_contact_message_gives_range_and_reason():
    with pytest.raises(ValueError, match=r">= 5 .*time-step error is measured"):
        RunSettings(steps_per_contact=3)


def test_other_stop_criteria_replace_tau_end():
    assert RunSettings(tau_end=None, t_end=10.0).t_end == 10.0
    assert RunSettings(tau_end=None, E_end=1e-3).E_end == 1e-3


def test_dump_list_is_sorted():
    assert RunSettings(dump_tau=(600, 1, 50)).dump_tau == (1.0, 50.0, 600.0)


def test_records_are_log_spaced_early_then_chunk_tau_apart():
    s = RunSettings(chunk_tau=0.25, record_tau_first=0.01, records_per_decade=10)
    taus = np.array([s.record_tau(i) for i in range(1, 200)])
    spacing = np.diff(taus)
    assert taus[0] == 0.01
    assert np.all(spacing > 0)
    assert np.all(spacing <= s.chunk_tau * (1 + 1e-12))
    assert_allclose(taus[1] / taus[0], 10 ** 0.1)                   # early: log spaced
    assert_allclose(spacing[-50:], s.chunk_tau)                      # late: chunk_tau apart


def test_dict_round_trip():
    s = RunSettings(N=100, dump_tau=(1, 2), rescale="energy", t_end=5.0)
    assert RunSettings.from_dict(s.to_dict()) == s


def test_defaults_are_the_pipelines_run():
    # a run by hand (`python -m driver run --out RUN --N 400`) got kappa 0.02, n_c 20, no
    # calibration and no dumps: no preset, 25 s against 2.9 s, and no analysis. The presets,
    # the default preset and the dumps live here; config.yaml's are the same values
    import yaml
    config = yaml.safe_load((ROOT / "config.yaml").read_text())
    assert config["presets"] == PRESETS and config["preset"] == DEFAULT_PRESET
    assert tuple(float(x) for x in config["dump_tau"]) == DEFAULT_DUMP_TAU
    assert {k: config[k] for k in PRESETS[DEFAULT_PRESET]} == PRESETS[DEFAULT_PRESET]
    s = RunSettings()
    assert {k: getattr(s, k) for k in PRESETS[DEFAULT_PRESET]} == PRESETS[DEFAULT_PRESET]
    assert s.dump_tau == DEFAULT_DUMP_TAU and s.tau_end == config["tau_end"]
    # the analysis needs >= 3 dumps up to the growth window and >= 3 in the late fit window
    from analysis.measure.windows import GROWTH_TAU_MAX, TAU_FIT_MIN
    assert sum(x <= GROWTH_TAU_MAX for x in s.dump_tau) >= 3
    assert sum(x > TAU_FIT_MIN for x in s.dump_tau) >= 3


def test_default_dumps_stop_at_tau_end():
    # a shorter run by hand keeps the dumps it reaches (not a refusal of the default)
    assert RunSettings(tau_end=10.0).dump_tau == (1.0, 2.0, 5.0, 10.0)
    assert RunSettings(tau_end=0.5).dump_tau == ()
    assert default_dump_tau(None) == DEFAULT_DUMP_TAU
    assert RunSettings(tau_end=10.0, dump_tau=()).dump_tau == ()     # none asked for: none


def test_preset_names_resolve_to_their_targets_and_each_preset_meets_its_own():
    from driver import trade_table
    from driver.settings import PRESET_TARGETS, accuracy_target
    assert set(PRESET_TARGETS) == set(PRESETS)
    assert accuracy_target("balanced") == 0.01
    assert {name: accuracy_target(name) for name in PRESETS} == PRESET_TARGETS
    # every measured scene: the preset's fixed setting is within its target (|e| + 2 sem)
    for scene in trade_table.load()["scenes"]:
        rows = {(r["kappa"], r["steps_per_contact"], r["calibrate"]): r for r in scene["settings"]}
        for name, p in PRESETS.items():
            r = rows[(p["kappa"], p["steps_per_contact"], p["calibrate"])]
            assert trade_table.worst_error(r) <= PRESET_TARGETS[name], (name, scene["alpha"])


def test_accuracy_setting_is_the_tables_choice_and_records_the_target():
    from driver.settings import accuracy_setting
    chosen, note = accuracy_setting("balanced", 0.85, 0.4)
    assert chosen == {"kappa": 0.01, "steps_per_contact": 5, "calibrate": True, "accuracy": 0.01}
    assert note == ""
    s = RunSettings(**chosen)
    assert s.to_dict()["accuracy"] == 0.01 and s.to_dict()["steps_per_contact"] == 5
    assert RunSettings().accuracy is None          # a run by hand claims no target


@pytest.mark.parametrize("value", [0, 0.0, 1, 1.5, -0.01, "fastest", True, None, float("nan")])
def test_a_bad_accuracy_is_refused_naming_the_key_and_range(value):
    from driver.settings import accuracy_setting
    with pytest.raises(ValueError, match=r"config 'accuracy' must be a number in \(0, 1\)"):
        accuracy_setting(value, 0.85, 0.4, "config 'accuracy'")


@pytest.mark.parametrize("value", ["0", "1", "abc", "-1"])
def test_driver_accuracy_option_refuses_a_bad_value_in_one_line(value, tmp_path, capsys):
    from driver.__main__ import main
    assert main(["run", "--out", str(tmp_path / "run"), "--accuracy", value]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--accuracy must be a number in (0, 1)" in err
    assert not (tmp_path / "run").exists()


def test_run_settings_refuse_an_accuracy_that_is_not_a_target():
    with pytest.raises(ValueError, match=r"accuracy must be a number in \(0, 1\)"):
        RunSettings(accuracy="balanced")


def test_driver_accuracy_option_runs_the_tables_choice_and_says_when_alpha_is_not_measured(
        tmp_path, capsys):
    from driver.__main__ import lmp_command, main
    assert main(["lmp-command", "--data", str(tmp_path / "a.data"), "--alpha", "0.9",
                 "--accuracy", "balanced"]) == 0
    out, err = capsys.readouterr()
    assert "alpha = 0.9 is not in the trade table" in err and err.count("\n") == 1
    chosen = RunSettings(alpha=0.9, kappa=0.01, steps_per_contact=5, calibrate=True, accuracy=0.01)
    assert out.strip() == lmp_command(chosen, str(tmp_path / "a.data"))
