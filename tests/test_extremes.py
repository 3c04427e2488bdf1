"""Stability at the extremes (benchmarks/extremes.py): each setting gives a result within its known
limit, or is refused with a clear message before any time step. The cheap rows of the matrix.

Tolerances (defined once in benchmarks/extremes.py, restated here):
* Haff's law −d ln E/dτ = (1 − α²)/2 from the Maxwellian start: 3 standard errors, the standard
  error being 1/sqrt(M) of the rate for M collisions (the loss per collision ∝ g_n², exponential
  for colliding pairs) plus the spring-energy fluctuation at the window ends.
* Enskog ω/√E = ω0(φ) over τ 2–4: 3 Poisson standard errors 1/sqrt(M).
* Energy balance E + dissipated = E0 − (spring energy in contacts, between 0 and κ/4 of E),
  widened by 3 sd of the stored-energy fluctuation and by 2% of the dissipated energy (the
  change of the spring energy at the rescalings; dissipated itself is the exact energy drop).
* Momentum: |Σv|/(N v_rms) < 1e-10 (round-off).
* Energy conservation at α = 1: a random walk of the per-collision restitution spread plus
  Verlet's O((π/n_c)²) energy oscillation inside contacts (3 sd each).
"""

from __future__ import annotations

import pytest

from benchmarks import extremes as ex


def assert_correct(row):
    failed = [c.text() for c in row.checks if not c.passed]
    assert row.verdict == "correct", f"{row.setting}: {row.detail}; failed: {failed}"


def assert_refused(row, match):
    assert row.verdict == "refused", f"{row.setting}: {row.verdict}: {row.detail}"
    assert match in row.numbers["message"]
    # before any time step: the LAMMPS step counter (or the timeseries) is still at 0
    assert row.numbers["step"] in (None, 0)


# ---------------------------------------------------------------- LAMMPS-only refusals
def test_time_step_above_spring_stability_refused_at_step_0():
    assert_refused(ex.row_spring_unstable_dt(), "above the stability limit of the spring")


def test_deep_initial_overlap_from_data_file_refused_at_step_0(tmp_path):
    assert_refused(ex.row_data_file_overlap(tmp_path, 0.3), "overlap by 0.7 diameters")


def test_shallow_initial_overlap_from_data_file_refused_at_step_0(tmp_path):
    # 0.2σ at rest: deeper than any collision in progress at these speeds (zero)
    assert_refused(ex.row_data_file_overlap(tmp_path, 0.8), "start overlapping by 0.2 diameters")


@pytest.mark.xfail(strict=True, reason="the set-up overlap allowance is 4 v_max / sqrt(k/m_eff) "
                   "with v_max the fastest atom anywhere: one fast bystander lets a 0.2σ overlap "
                   "of two disks at rest through (they gain ~900 T0)")
def test_shallow_overlap_refused_despite_fast_bystander():
    assert_refused(ex.row_overlap_with_fast_bystander(), "start overlapping")


def test_create_atoms_random_without_overlap_check_refused(tmp_path):
    # 400 random disks at φ = 0.4 always hold overlapping pairs
    assert_refused(ex.row_create_atoms_random(tmp_path), "overlap")


@pytest.mark.parametrize("nc", [5, 200])
def test_elastic_energy_conserved_at_few_and_many_steps_per_contact(tmp_path, nc):
    row = ex.row_elastic_energy_conservation(tmp_path, nc=nc)
    assert row.numbers["collisions"] > 200      # the window really holds collisions
    assert row.verdict == "correct", row.detail


# ------------------------------------------------------------------- initial states
def test_initial_states_never_overlap():
    # both builders (random addition up to φ = 0.45, melted lattice above), tiny and dense
    row = ex.row_initial_states_overlap_free(
        cases=[(2, 0.3), (3, 0.3), (400, 0.45), (400, 0.46), (400, 0.75)], seeds=(1, 2))
    assert_correct(row)
    assert row.numbers["min_distance"] >= 1.0
    assert row.numbers["max_momentum"] < 1e-12


# --------------------------------------------------------------------- settings refusals
@pytest.mark.parametrize("settings, match", [
    (dict(alpha=1.01), "alpha must be in (0, 1]"),
    (dict(kappa=0.3), "kappa must be in (0, "),
    # φ = 0.01 at κ = 0.02: t_c = 0.44, fast pairs would overlap by ~1σ
    (dict(phi=0.01), "would overlap by"),
    (dict(steps_per_contact=4), "steps_per_contact must be an integer >= 5"),
    (dict(phi=0.8), "phi must be in (0, 0.785398) for N = 400"),
    (dict(N=1), "N must be an integer >= 2"),
    (dict(N=2), "phi must be in (0, 0.392699) for N = 2"),
])
def test_settings_out_of_range_refused(settings, match):
    assert_refused(ex.row_settings_refused("settings", **settings), match)


# --------------------------------------------------------------------------- driver runs
@pytest.mark.parametrize("alpha", [0.05, 0.3])
def test_coarse_time_step_for_strong_damping_refused_at_step_0(tmp_path, alpha):
    # 20 steps per contact: Verlet's restitution is 43% (α 0.05) / 3.8% (α 0.3) off; the message
    # says how many steps are needed
    row = ex.row_driver_cooling(tmp_path, "alpha", alpha=alpha)
    assert_refused(row, "or more steps per contact")


@pytest.mark.parametrize("alpha, extra", [
    (0.3, dict(steps_per_contact=200, tau_end=1.0, haff_tau_max=1.0)),
    (0.85, dict()),
    (0.999, dict()),     # rate from the dashpot tally: (1 − α²)/2 = 1e-3 is below the E noise
    (1.0, dict()),
])
def test_haff_enskog_energy_momentum(tmp_path, alpha, extra):
    assert_correct(ex.row_driver_cooling(tmp_path, "alpha", alpha=alpha, **extra))


def test_few_steps_per_contact(tmp_path):
    # n_c = 5, the fast preset's: Haff, Enskog and the energy balance. The balance failed at
    # 6 se while `dissipated` was the plugin's midpoint tally (7% high here); it is now the drop
    # of kinetic + spring energy.
    assert_correct(ex.row_driver_cooling(tmp_path, "n_c", steps_per_contact=5))


def test_two_disks(tmp_path):
    row = ex._driver_row("N", tmp_path, "N2", "N = 2", [ex.pair_energy_balance_check,
                         ex.momentum_check, ex.finite_check], N=2, phi=0.3, tau_end=20.0,
                         dump_tau=(20.0,))
    assert_correct(row)


def test_dilute_gas_at_small_kappa(tmp_path):
    # φ = 0.01 needs κ <= 0.0045 (contact overlaps); at κ = 0.002 it is a hard-disk gas
    assert_correct(ex.row_driver_cooling(tmp_path, "phi", phi=0.01, kappa=0.002, N=400,
                                         tau_end=4.0))


@pytest.mark.slow
def test_strongly_inelastic_alpha_005(tmp_path):
    # 1800 steps per contact (the pair style's demand); Haff window τ 0.1–0.25, before the
    # recollisions of slowly separating pairs set in (benchmarks/extremes.py docstring)
    assert_correct(ex.row_driver_cooling(tmp_path, "alpha", alpha=0.05, steps_per_contact=1800,
                                         tau_end=0.25, N=4000))


@pytest.mark.slow
def test_tiny_contact_fraction(tmp_path):
    row = ex.row_driver_cooling(tmp_path, "kappa", kappa=1e-4, steps_per_contact=10, N=400,
                                tau_end=1.0)
    haff = row.checks[0]
    assert haff.passed, haff.text()


@pytest.mark.slow
def test_cooling_to_real_energy_1e_minus_20(tmp_path):
    assert_correct(ex.row_cold(tmp_path))


@pytest.mark.slow
def test_hundred_thousand_disks(tmp_path):
    assert_correct(ex.row_large_N(tmp_path))
