"""analysis.models.rheology: the non-Newtonian USF rheology of inelastic hard disks (BGK-type model of
the Enskog kinetic stress). Each coefficient of the closure against a limit: Navier–Stokes
(a* → 0, Garzó–Dufty's η and its O(a*²) corrections), elastic (α = 1: Enskog–Gass, both
references alike), dilute (φ → 0: the BGK USF solution, Garzó & Santos 2003)."""
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from analysis.models import rheology as rh
from analysis.models import theory
from analysis.models import transport as tr

PHI, ALPHA = 0.4, 0.85
DILUTE = 1e-9      # φ at which χ − 1 and the collisional parts are ~1e-9


@pytest.mark.parametrize("phi, alpha", [(0.4, 0.85), (0.2, 0.7), (0.5, 0.95), (0.33, 0.85)])
def test_navier_stokes_limit_is_garzo_dufty(phi, alpha):
    # a* → 0: exactly GD99's η (the Chapman–Enskog reference is built on its pieces)
    model = rh.UniformShearRheology(alpha, phi).compute(0.0)
    assert_allclose(model.viscosity_ratio, 1.0, rtol=1e-13)
    assert model.normal_stress_difference == 0.0 and model.yy_stress_shift == 0.0


@pytest.mark.parametrize("phi, alpha", [(0.4, 0.85), (0.2, 0.7)])
def test_small_shear_rate_corrections_are_the_expansion(phi, alpha):
    # Expanding the steady reduced equations to O(ã²) by hand: the part of η that follows the
    # kinetic stress thins by (2/d)ã²[1 + (1+β)(1+c_t) + b], N1/p = 2(1+β)(1+c_t)ã²/p* and
    # P_yy − p = −N1/2 (trace 2p in d = 2). At a* = 1e-4 the next order is ~1e-7 of these
    # and the round-off of 1 − η/η_GD ~ 4e-8 is ~3e-9 of it: rtol 1e-6.
    model = rh.UniformShearRheology(alpha, phi)
    a_star = 1e-4
    model.compute(a_star)
    nu_eta, half_zeta, drive, follow = tr.shear_viscosity_pieces(phi, alpha)
    beta = drive - 1
    eta_b_part = 0.5 * tr.reduced_bulk_viscosity(phi, alpha)
    eta_follow = (1 + follow) * drive / (nu_eta - half_zeta)
    omega_over_nu0 = theory.collision_frequency(phi) * tr.dilute_viscosity(1.0) / \
        theory.number_density(phi)
    a_tilde = a_star * omega_over_nu0 / (nu_eta - half_zeta)
    b = eta_b_part * (nu_eta - half_zeta)
    thinning = a_tilde ** 2 * (1 + (1 + beta) * (1 + follow) + b)
    assert_allclose(1 - model.viscosity_ratio,
                    thinning * eta_follow / (eta_follow + eta_b_part), rtol=1e-6)
    n1 = 2 * (1 + beta) * (1 + follow) * a_tilde ** 2 / theory.compressibility_factor(phi, alpha)
    assert_allclose(model.normal_stress_difference, n1, rtol=1e-6)
    assert_allclose(model.yy_stress_shift, -0.5 * model.normal_stress_difference, rtol=1e-6)


def test_steady_reduced_equations_are_solved():
    # the Newton root satisfies the three moment equations and the trace at large ã too
    for a in (0.1, 0.5, 2.0, 10.0):
        beta, follow, bulk = 0.66, 0.85, 1.9
        xy, xx, yy, eps, sigma = rh.reduced_kinetic_stress(a, beta, follow, bulk)
        assert_allclose(eps, a * (-xy), rtol=1e-12)                       # (2/d)ã(−P*_xy)
        assert_allclose(sigma, follow * eps + bulk * a ** 2, rtol=1e-12)
        assert_allclose(-(1 + sigma) * (yy - 1) - eps * yy, 0, atol=1e-12)
        assert_allclose(-a * yy - beta * a - (1 + sigma + eps) * xy, 0, atol=1e-11)
        assert_allclose(-2 * a * xy - (1 + sigma) * (xx - 1) - eps * xx, 0, atol=1e-11)
        assert_allclose(xx + yy, 2.0, rtol=1e-12)


def test_dilute_limit_is_the_bgk_shear_flow_solution():
    # Garzó & Santos (2003), BGK steady USF: P*_yy = 1/(1+2γ), η* = 1/(1+2γ)², dγ(1+2γ)² = ã²
    # (ε = 2γ). At ã = 2 in d = 2: γ = 1/2, so η/η_NS = 1/4, P*_yy = 1/2, P*_xx = 3/2; in d = 3
    # 3γ(1+2γ)² = ã² gives γ = 1/2 at ã = √6.
    model = rh.UniformShearRheology(1.0, DILUTE)
    model.compute(2.0 / model.omega_over_nu0 * model.relaxation)     # ã = 2
    assert_allclose(model.relaxation_shear_rate, 2.0, rtol=1e-12)
    assert_allclose(model.shear_viscosity_ratio_ns, 0.25, rtol=1e-8)
    assert_allclose(model.normal_stress_difference, 1.0, rtol=1e-8)
    assert_allclose(model.yy_stress_shift, -0.5, rtol=1e-8)
    assert_allclose(rh.solve_heating(math.sqrt(6.0), d=3), 1.0, rtol=1e-12)


@pytest.mark.parametrize("alpha", [0.7, 0.85, 0.95])
def test_dilute_inelastic_limit_relaxes_at_garzo_dufty_rate(alpha):
    # φ → 0: ω = ν0 and ã = a*/(ν_η* − ζ*/2) with the dilute d = 2 rates of Brey, Dufty, Kim &
    # Santos (1998), written out here: the thinning is the BGK cubic at that ã
    c = tr.sonine_coefficient(alpha)
    nu_eta = 3 / 8 * (1 - alpha + 4 / 3) * (1 + alpha) * (1 - c / 64)
    zeta = 0.5 * (1 - alpha ** 2) * (1 + 3 * c / 32)
    a_star = 0.3
    a_tilde = a_star / (nu_eta - zeta / 2)
    eps = rh.solve_heating(a_tilde)
    assert_allclose(eps * (1 + eps) ** 2, a_tilde ** 2, rtol=1e-12)
    model = rh.UniformShearRheology(alpha, DILUTE).compute(a_star)
    assert_allclose(model.viscosity_ratio, (1 + eps) ** -2, rtol=1e-7)


@pytest.mark.parametrize("phi", [0.1, 0.4, 0.6])
def test_elastic_limit_is_enskog_gass_for_both_references(phi):
    # α = 1: ζ* = 0, so the two references are one model; its a* → 0 limit is Gass's η
    ce = rh.UniformShearRheology(1.0, phi, reference=rh.CHAPMAN_ENSKOG)
    shear = rh.UniformShearRheology(1.0, phi, reference=rh.SHEAR_STATE)
    assert_allclose(ce.eta_ns * tr.dilute_viscosity(1.0), theory.shear_viscosity(phi),
                    rtol=1e-12)
    for a_star in (0.0, 0.27, 1.0):
        assert_allclose(ce.compute(a_star).reduced_viscosity,
                        shear.compute(a_star).reduced_viscosity, rtol=1e-14)


def test_shear_state_reference_drops_the_cooling_correction():
    # ν_r* = ν_η* instead of ν_η* − ζ*/2: the kinetic part of η is lower by that ratio at a* → 0
    nu_eta, half_zeta, drive, follow = tr.shear_viscosity_pieces(PHI, ALPHA)
    eta_b_part = 0.5 * tr.reduced_bulk_viscosity(PHI, ALPHA)
    model = rh.UniformShearRheology(ALPHA, PHI, reference=rh.SHEAR_STATE).compute(0.0)
    expected = ((1 + follow) * drive / nu_eta + eta_b_part) / tr.reduced_shear_viscosity(
        PHI, ALPHA)
    assert_allclose(model.viscosity_ratio, expected, rtol=1e-13)
    assert model.viscosity_ratio < 1


def test_shear_thins_monotonically_and_the_bulk_part_does_not():
    model = rh.UniformShearRheology(ALPHA, PHI).compute(np.linspace(0, 5, 51))
    assert np.all(np.diff(model.viscosity_ratio) < 0)
    # N1 grows well past the shear state's a* (<= 0.3) and peaks near a* ≈ 0.7, where the
    # collisional work (isotropic, σ ∝ ã²) outruns the kinetic anisotropy
    n1 = model.normal_stress_difference
    assert np.all(np.diff(n1[:7]) > 0) and 0.5 < 0.1 * np.argmax(n1) < 0.9
    floor = model.bulk_part / model.eta_gd          # η_b's local-equilibrium part stays
    assert np.all(model.viscosity_ratio > floor)


def test_interpolated_copy_reads_the_closed_forms():
    # linear reading on a 20001-point grid: h² f''/8 ~ 1e-9 of the φ-functions
    grid = rh.UniformShearRheology(ALPHA, np.linspace(1e-3, 0.8, 20001))
    phi = np.array([0.3, 0.4, 0.47])
    a_star = np.array([0.05, 0.27, 0.5])
    direct = rh.UniformShearRheology(ALPHA, phi).compute(a_star)
    read = grid.interpolated(phi).compute(a_star)
    assert_allclose(read.viscosity_ratio, direct.viscosity_ratio, rtol=1e-7)
    assert_allclose(read.yy_stress_shift, direct.yy_stress_shift, rtol=1e-6)
    with pytest.raises(ValueError, match="packing fraction"):
        grid.interpolated([0.85])


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="reference"):
        rh.UniformShearRheology(ALPHA, PHI, reference="grad")
    with pytest.raises(ValueError, match="alpha"):
        rh.UniformShearRheology(1.5, PHI)
    with pytest.raises(ValueError, match="phi"):
        rh.UniformShearRheology(ALPHA, 0.95)
    with pytest.raises(RuntimeError, match="compute"):
        rh.UniformShearRheology(ALPHA, PHI).viscosity_ratio
    with pytest.raises(ValueError, match="reduced_shear_rate"):
        rh.UniformShearRheology(ALPHA, PHI).compute(float("nan"))


@pytest.mark.parametrize("phi", [0.1, 0.4, 0.6])
def test_each_coefficient_at_alpha_one_is_the_enskog_gass_term(phi):
    # α = 1 in d = 2, written out from the published forms (Gass 1971: η/η0 = 1/χ + 2φ +
    # (1 + 8/π)φ²χ = (1 + φχ)²/χ + (8/π)φ²χ; Enskog's p = nT(1 + 2φχ) and ω = χν0, ν0 = nT/η0):
    # ν_r* = χ, 1 + β = 1 + φχ (the transfer that drives P^k), c_t = φχ (the collisional
    # stress that follows it), d/(d+2)η_b* = (8/π)φ²χ (the part that does not thin)
    chi = theory.contact_value(phi)
    for reference in rh.REFERENCES:
        model = rh.UniformShearRheology(1.0, phi, reference=reference)
        assert_allclose(model.relaxation, chi, rtol=1e-13)
        assert_allclose(model.beta, phi * chi, rtol=1e-13)
        assert_allclose(model.follow, phi * chi, rtol=1e-13)
        assert_allclose(model.bulk_part, 8 / math.pi * phi ** 2 * chi, rtol=1e-13)
        assert_allclose(model.omega_over_nu0, chi, rtol=1e-13)
        assert_allclose(model.pressure_factor, 1 + 2 * phi * chi, rtol=1e-13)
        assert_allclose(model.eta_ns, 1 / chi + 2 * phi + (1 + 8 / math.pi) * phi ** 2 * chi,
                        rtol=1e-13)


@pytest.mark.parametrize("alpha", [0.7, 0.85, 1.0])
def test_each_coefficient_in_the_dilute_limit(alpha):
    # φ → 0 (DILUTE = 1e-9: the dense parts are O(φ) ~ 1e-9): no collisional transfer, stress
    # or bulk part, ω = ν0 and p = nT; ν_r* the dilute rates of Brey, Dufty, Kim & Santos 1998
    model = rh.UniformShearRheology(alpha, DILUTE)
    c = tr.sonine_coefficient(alpha)
    nu_eta = 3 / 8 * (1 - alpha + 4 / 3) * (1 + alpha) * (1 - c / 64)
    zeta = 0.5 * (1 - alpha ** 2) * (1 + 3 * c / 32)
    assert_allclose(model.relaxation, nu_eta - zeta / 2, rtol=1e-8)
    assert_allclose([model.beta, model.follow, model.bulk_part], 0.0, atol=1e-8)
    assert_allclose([model.omega_over_nu0, model.pressure_factor], 1.0, rtol=1e-8)
