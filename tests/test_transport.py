"""analysis.models.transport: Garzó–Dufty (1999) revised-Enskog coefficients of inelastic hard disks.

Every coefficient is checked against a published value or limit: the elastic Enskog values of
Gass (1971) for disks at α = 1 (written out here in Gass's own form, not through theory.py's
general-d one), the Haff cooling rate, the dilute (φ → 0) first-Sonine results of Brey, Dufty,
Kim & Santos (1998), and, for the d-dependence, the d = 3 forms of GD99.
"""
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from analysis.models import theory
from analysis.models import transport as tr

PHIS = np.array([1e-4, 0.05, 0.2, 0.4, 0.6, 0.7])


def henderson(phi):
    return (1 - 7 * phi / 16) / (1 - phi) ** 2


@pytest.mark.parametrize("phi", PHIS)
def test_elastic_limit_is_gass_for_disks(phi):
    # Gass (1971), T = σ = m = 1: η0 = (1/2)(1/π)^½, κ0 = 2(1/π)^½
    chi = henderson(phi)
    eta0, kappa0 = 0.5 / math.sqrt(math.pi), 2.0 / math.sqrt(math.pi)
    c = tr.coefficients(phi, 1.0, 1.0)
    assert_allclose(c.shear_viscosity,
                    eta0 * (1 / chi + 2 * phi + (1 + 8 / math.pi) * phi ** 2 * chi), rtol=1e-12)
    assert_allclose(c.thermal_conductivity,
                    kappa0 * (1 / chi + 3 * phi + (9 / 4 + 4 / math.pi) * phi ** 2 * chi),
                    rtol=1e-12)
    assert_allclose(c.bulk_viscosity, eta0 * 16 * phi ** 2 * chi / math.pi, rtol=1e-12)
    assert c.mu == 0.0 and c.cooling_rate == 0.0
    # and the elastic model (theory.py's choice) is the same at α = 1
    e = tr.coefficients(phi, 1.0, 1.0, tr.ELASTIC_ENSKOG)
    for name in ("shear_viscosity", "thermal_conductivity", "bulk_viscosity", "pressure"):
        assert_allclose(getattr(c, name), getattr(e, name), rtol=1e-12)


def test_D_perp_at_alpha_one_is_theory_value():
    assert_allclose(tr.D_perp_of_model(0.4, 1.0), theory.D_perp_enskog(0.4), rtol=1e-12)
    assert_allclose(tr.D_perp_of_model(0.4, 0.85, tr.ELASTIC_ENSKOG), 0.3396, atol=1e-4)


@pytest.mark.parametrize("d", [2, 3])
def test_sonine_coefficient_is_van_noije_ernst(d):
    # van Noije & Ernst (1998): a2 = 16(1−α)(1−2α²)/(9 + 24d + α(8d − 41) + 30α²(1−α)),
    # written out per d (57 − 25α for disks, 81 − 17α for spheres); c = 2 a2
    for alpha in (0.3, 0.6, 0.85, 0.99, 1.0):
        base = {2: 57 - 25 * alpha, 3: 81 - 17 * alpha}[d]
        a2 = 16 * (1 - alpha) * (1 - 2 * alpha ** 2) / (base + 30 * alpha ** 2 * (1 - alpha))
        assert_allclose(tr.sonine_coefficient(alpha, d), 2 * a2, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("alpha", [0.5, 0.85, 0.99])
@pytest.mark.parametrize("phi", [0.01, 0.4])
def test_haff_cooling_rate_per_collision(alpha, phi):
    # Maxwellian: −d ln T/dτ = (1 − α²)/d (elastic model, and docs/physics.md §4); the first-Sonine
    # HCS distribution lowers it by the factor 1 + 3c/32 (GD99): 0.5% at α = 0.85
    assert_allclose(tr.cooling_rate_per_collision(phi, alpha, tr.ELASTIC_ENSKOG),
                    2 * theory.gamma0(alpha), rtol=1e-12)
    c = tr.sonine_coefficient(alpha)
    assert_allclose(tr.cooling_rate_per_collision(phi, alpha),
                    2 * theory.gamma0(alpha) * (1 + 3 * c / 32), rtol=1e-12)


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("alpha", [0.5, 0.85, 0.95])
def test_dilute_limit_is_brey_dufty_kim_santos(alpha, d):
    # BDKS (1998), first Sonine, χ = 1: η* = 1/(ν_η* − ζ*/2),
    # κ* = (d−1)/d (1 + c)/(ν_κ* − 2ζ*), μ* = 2ζ*/(2ν_κ* − 3ζ*) [κ* + (d−1)c/(2dζ*)]
    phi = 1e-9
    c = tr.sonine_coefficient(alpha, d)
    zeta = (d + 2) / (4 * d) * (1 - alpha ** 2) * (1 + 3 * c / 32)
    nu_eta = 3 / (4 * d) * (1 - alpha + 2 * d / 3) * (1 + alpha) * (1 - c / 64)
    nu_kappa = (1 + alpha) / d * ((d - 1) / 2 + 3 * (d + 8) * (1 - alpha) / 16
                                  + (4 + 5 * d - 3 * (4 - d) * alpha) * c / 1024)
    eta = 1 / (nu_eta - zeta / 2)
    kappa = (d - 1) / d * (1 + c) / (nu_kappa - 2 * zeta)
    mu = 2 * zeta / (2 * nu_kappa - 3 * zeta) * (kappa + (d - 1) * c / (2 * d * zeta))
    assert_allclose(tr.reduced_cooling_rate(phi, alpha, d), zeta, rtol=1e-6)
    assert_allclose(tr.reduced_shear_viscosity(phi, alpha, d), eta, rtol=1e-6)
    assert_allclose(tr.reduced_thermal_conductivity(phi, alpha, d), kappa, rtol=1e-6)
    assert_allclose(tr.reduced_mu(phi, alpha, d), mu, rtol=1e-6)


@pytest.mark.parametrize("alpha", [0.6, 0.85])
@pytest.mark.parametrize("phi", [0.1, 0.4])
def test_spheres_are_the_d3_forms_of_gd99(phi, alpha):
    # GD99 written out for d = 3 (χ Carnahan–Starling): checks the d-dependence of every
    # prefactor of η*, η_b*, κ*
    chi = theory.contact_value(phi, 3)
    c = tr.sonine_coefficient(alpha, 3)
    p_star = 1 + 2 * (1 + alpha) * phi * chi
    zeta = 5 / 12 * chi * (1 - alpha ** 2) * (1 + 3 * c / 32)
    nu_eta = chi * (1 - 0.25 * (1 - alpha) ** 2) * (1 - c / 64)
    gamma = 128 / (5 * math.pi) * phi ** 2 * chi * (1 + alpha) * (1 - c / 32)
    eta_k = (1 - 0.4 * (1 + alpha) * (1 - 3 * alpha) * phi * chi) / (nu_eta - zeta / 2)
    eta = eta_k * (1 + 0.8 * phi * chi * (1 + alpha)) + 0.6 * gamma
    nu_kappa = chi / 3 * (1 + alpha) * (1 + 33 / 16 * (1 - alpha) + (19 - 3 * alpha) / 1024 * c)
    kappa_k = 2 / 3 * (1 + 0.5 * (1 + p_star) * c + 0.6 * phi * chi * (1 + alpha) ** 2 * (
        2 * alpha - 1 + (0.5 * (1 + alpha) - 5 / (3 * (1 + alpha))) * c)) / (nu_kappa - 2 * zeta)
    kappa = (kappa_k * (1 + 1.2 * phi * chi * (1 + alpha))
             + 256 / 25 * phi ** 2 / math.pi * chi * (1 + alpha) * (1 + 7 / 32 * c))
    assert_allclose(tr.reduced_cooling_rate(phi, alpha, 3), zeta, rtol=1e-12)
    assert_allclose(tr.reduced_bulk_viscosity(phi, alpha, 3), gamma, rtol=1e-12)
    assert_allclose(tr.reduced_shear_viscosity(phi, alpha, 3), eta, rtol=1e-12)
    assert_allclose(tr.reduced_thermal_conductivity(phi, alpha, 3), kappa, rtol=1e-12)


def test_mu_vanishes_elastically_and_grows_with_inelasticity():
    assert tr.reduced_mu(0.4, 1.0) == pytest.approx(0.0, abs=1e-15)
    values = [float(tr.reduced_mu(0.4, a)) for a in (0.99, 0.95, 0.85, 0.7)]
    assert all(b > a > 0 for a, b in zip(values, values[1:]))


def test_coefficients_scale_with_temperature():
    # hard spheres have no energy scale: p ∝ T, η, η_b, κ, ζ ∝ T^½, μ ∝ T^{3/2}
    a, b = tr.coefficients(0.4, 1.0, 0.85), tr.coefficients(0.4, 4.0, 0.85)
    for name, power in tr.CoefficientTable.POWERS.items():
        assert_allclose(getattr(b, name), getattr(a, name) * 4.0 ** power, rtol=1e-12)


@pytest.mark.parametrize("model", tr.MODELS)
def test_table_matches_direct_evaluation(model):
    table = tr.CoefficientTable(0.85, model)
    phi = np.linspace(0.05, 0.75, 997)
    T = np.linspace(0.3, 3.0, phi.size)
    direct, tabulated = tr.coefficients(phi, T, 0.85, model), table(phi, T)
    for name in tr.CoefficientTable.POWERS:
        reference = getattr(direct, name)
        scale = np.max(np.abs(reference)) if model == tr.ELASTIC_ENSKOG and name == "mu" else 1
        assert_allclose(getattr(tabulated, name), reference, rtol=1e-6, atol=1e-300 * scale)
    assert_allclose(table.collision_frequency(phi, T), theory.collision_frequency(phi, T),
                    rtol=1e-6)


def test_bad_input_is_refused_with_its_name():
    with pytest.raises(ValueError, match="model"):
        tr.coefficients(0.4, 1.0, 0.85, model="chapman")
    with pytest.raises(ValueError, match="alpha"):
        tr.coefficients(0.4, 1.0, 1.2)
    with pytest.raises(ValueError, match="phi"):
        tr.coefficients(0.95, 1.0, 0.85)
    with pytest.raises(ValueError, match="T"):
        tr.coefficients(0.4, -1.0, 0.85)
    with pytest.raises(ValueError, match="packing fraction"):
        tr.CoefficientTable(0.85)(np.array([0.4, 0.89]), 1.0)
