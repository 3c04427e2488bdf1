"""driver.discrete_collision: the plugin's report of its own discrete collision."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from driver.discrete_collision import (contact_from_log, cooling_rate_error, discrete_collision_report,
                                        discrete_restitution, restitution_from_log)
from test_binary_collision import discrete_outcome
from test_binary_collision import discrete_restitution as oracle


def test_mean_over_phases_matches_an_independent_integration():
    # the plugin averages 64 evenly spread onset phases; the oracle (tests/test_binary_collision)
    # integrates each phase independently: same arithmetic, so 1e-9 relative
    mean, sd = discrete_restitution(0.85, 20, calibrate=False)
    phases = (np.arange(64) + 0.5) / 64
    e = np.array([oracle(0.85, 20, p) for p in phases])
    assert_allclose(mean, e.mean(), rtol=1e-8)
    assert_allclose(sd, e.std(), rtol=1e-5)           # the log prints 6 significant digits


def test_calibrated_mean_is_alpha():
    mean, _ = discrete_restitution(0.5, 10, calibrate=True)
    assert_allclose(mean, 0.5, rtol=1e-8)


def test_log_without_the_line_is_an_error(tmp_path):
    log = tmp_path / "log.lammps"
    log.write_text("LAMMPS (22 Jul 2025)\n")
    with pytest.raises(ValueError, match="no 'discrete restitution' line"):
        restitution_from_log(log)


def test_cooling_rate_error_is_the_mean_energy_loss_of_the_phases():
    # independent: the oracle's per-phase restitutions, energy loss 1 - e^2 averaged directly
    phases = (np.arange(64) + 0.5) / 64
    e = np.array([oracle(0.85, 5, p) for p in phases])
    expected = np.mean(1.0 - e * e) / (1.0 - 0.85**2) - 1.0
    assert_allclose(cooling_rate_error(0.85, 5, calibrate=False), expected, rtol=1e-4)


def test_calibrated_cooling_rate_error_from_the_plugins_own_dashpot():
    # independent of the plugin's arithmetic: integrate the collision with the damping the
    # plugin reports (calibrated at n_c = 5) and average 1 - e^2 over the phases directly
    report = discrete_collision_report(0.85, 5, calibrate=True)
    m_eff = 0.5
    K, C = report["stiffness"] / m_eff, report["damping"] / m_eff
    phases = (np.arange(64) + 0.5) / 64
    e2 = np.array([discrete_outcome(K, C, 1.0 / 5, p) for p in phases]) ** 2
    expected = np.mean(1.0 - e2) / (1.0 - 0.85**2) - 1.0
    # the damping is logged to 10 digits; the cooling error moves by ~1e-9 with that
    assert_allclose(cooling_rate_error(0.85, 5, calibrate=True), expected, rtol=0, atol=1e-6)
    assert expected < 0.0          # calibrated on the mean, so only the scatter is left


@pytest.mark.parametrize("alpha", [0.0, 1.0, 1.2])
def test_cooling_rate_error_needs_a_dissipative_restitution(alpha):
    with pytest.raises(ValueError, match=r"alpha must be in \(0, 1\)"):
        cooling_rate_error(alpha, 10, calibrate=False)


def test_contact_line_is_read_and_its_absence_is_an_error(tmp_path):
    log = tmp_path / "log.lammps"
    log.write_text("ihs/disk types 1 1: restitution 0.85 contact_time 0.01 stiffness 51000.5 "
                   "damping 16.25 (m_eff 0.5) diameter 1\n")
    assert contact_from_log(log) == {"stiffness": 51000.5, "damping": 16.25}
    log.write_text("LAMMPS (22 Jul 2025)\n")
    with pytest.raises(ValueError, match="no 'stiffness ... damping ...' line"):
        contact_from_log(log)
