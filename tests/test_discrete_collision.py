"""driver.discrete_collision: the plugin's report of its own discrete collision."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

import re

from driver.discrete_collision import (REPORTED_DIGITS, contact_constants, cooling_rate_error,
                                        discrete_collision_report, discrete_restitution)
from driver.lammps_instance import new_lammps
from conftest import verlet_outcome, verlet_restitution


def test_mean_over_phases_matches_an_independent_integration():
    # the plugin averages 64 evenly spread onset phases; the oracle (conftest's
    # verlet_restitution) integrates each phase independently: same arithmetic, so 1e-9 relative
    mean, sd = discrete_restitution(0.85, 20, calibrate=False)
    phases = (np.arange(64) + 0.5) / 64
    e = np.array([verlet_restitution(0.85, 20, p) for p in phases])
    assert_allclose(mean, e.mean(), rtol=1e-8)
    assert_allclose(sd, e.std(), rtol=1e-5)           # reported to 6 significant digits


def test_calibrated_mean_is_alpha():
    mean, _ = discrete_restitution(0.5, 10, calibrate=True)
    assert_allclose(mean, 0.5, rtol=1e-8)


def test_cooling_rate_error_is_the_mean_energy_loss_of_the_phases():
    # independent: the oracle's per-phase restitutions, energy loss 1 - e^2 averaged directly
    phases = (np.arange(64) + 0.5) / 64
    e = np.array([verlet_restitution(0.85, 5, p) for p in phases])
    expected = np.mean(1.0 - e * e) / (1.0 - 0.85**2) - 1.0
    assert_allclose(cooling_rate_error(0.85, 5, calibrate=False), expected, rtol=1e-4)


def test_calibrated_cooling_rate_error_from_the_plugins_own_dashpot():
    # independent of the plugin's arithmetic: integrate the collision with the damping the
    # plugin reports (calibrated at n_c = 5) and average 1 - e^2 over the phases directly
    report = discrete_collision_report(0.85, 5, calibrate=True)
    m_eff = 0.5
    K, C = report["stiffness"] / m_eff, report["damping"] / m_eff
    phases = (np.arange(64) + 0.5) / 64
    e2 = np.array([verlet_outcome(K, C, 1.0 / 5, p) for p in phases]) ** 2
    expected = np.mean(1.0 - e2) / (1.0 - 0.85**2) - 1.0
    # the damping is reported to 10 digits; the cooling error moves by ~1e-9 with that
    assert_allclose(cooling_rate_error(0.85, 5, calibrate=True), expected, rtol=0, atol=1e-6)
    assert expected < 0.0          # calibrated on the mean, so only the scatter is left


@pytest.mark.parametrize("alpha", [0.0, 1.0, 1.2])
def test_cooling_rate_error_needs_a_dissipative_restitution(alpha):
    with pytest.raises(ValueError, match=r"alpha must be in \(0, 1\)"):
        cooling_rate_error(alpha, 10, calibrate=False)


# the style's log line, read here only as the record of what the readers returned before the
# style published the numbers (Pair::extract)
LOG_LINE = re.compile(r"stiffness ([0-9.eE+-]+) damping ([0-9.eE+-]+) \(m_eff.*"
                      r"discrete restitution ([0-9.eE+-]+) \+- ([0-9.eE+-]+)")


@pytest.mark.parametrize("alpha, nc, calibrate, tc", [(0.85, 20, False, 1.0), (0.5, 10, True, 1.0),
                                                      (0.85, 20, True, 0.0123)])
def test_published_constants_are_the_logged_ones(tmp_path, alpha, nc, calibrate, tc):
    log = tmp_path / "log.lammps"
    lmp = new_lammps(log=log)
    for line in ["units lj", "dimension 2", "atom_style atomic", "region box block 0 5 0 5 -0.5 0.5",
                 "create_box 1 box", "mass 1 1.0", "comm_modify vel yes",
                 f"pair_style ihs/disk calibrate {'yes' if calibrate else 'no'}",
                 f"pair_coeff * * restitution {alpha} contact_time {tc!r} diameter 1.0",
                 f"timestep {tc / nc!r}", "run 0"]:
        lmp.command(line)
    published = contact_constants(lmp)
    exact = {name: lmp.extract_pair(name)[1][1] for name in REPORTED_DIGITS}
    lmp.close()
    logged = [float(x) for x in LOG_LINE.findall(log.read_text())[-1]]
    # equal to the digits the log prints (run.json and the plugin fingerprint keep their values)
    assert published == dict(zip(("stiffness", "damping", "discrete_restitution",
                                  "discrete_restitution_sd"), logged))
    for name, digits in REPORTED_DIGITS.items():
        assert_allclose(exact[name], published[name], rtol=10.0 ** (1 - digits))
    # the continuous spring-dashpot of the contact-time form (m_eff = 1/2), uncalibrated
    if not calibrate:
        log_a = np.log(alpha)
        assert_allclose(exact["stiffness"], 0.5 * (np.pi ** 2 + log_a ** 2) / tc ** 2, rtol=1e-14)
        assert_allclose(exact["damping"], 0.5 * -2.0 * log_a / tc, rtol=1e-14)


def test_another_pair_style_publishes_no_constants():
    lmp = new_lammps()
    for line in ["units lj", "atom_style atomic", "region box block 0 5 0 5 0 5", "create_box 1 box",
                 "mass 1 1.0", "pair_style lj/cut 2.5", "pair_coeff * * 1.0 1.0", "run 0"]:
        lmp.command(line)
    with pytest.raises(RuntimeError, match="does not publish 'stiffness'"):
        contact_constants(lmp)
    lmp.close()
