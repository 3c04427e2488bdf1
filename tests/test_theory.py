"""Tests of analysis/models/theory.py: the numbers docs/physics.md quotes, internal consistency, bad input.

Quoted numbers are reproduced from the formulas to the digits quoted (round(value, digits));
where a quoted number depends on a rounded input, the tolerance is the propagated rounding.
"""
import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

from analysis.models import theory as th

PHI, ALPHA, N_REF = th.REFERENCE_SCENE["phi"], th.REFERENCE_SCENE["alpha"], th.REFERENCE_SCENE["N"]
D_PAPER = th.D_PERP_PAPER


def N_with_k0(k, phi=PHI):
    """The (non-integer) N whose box has smallest wave number k: N = n (2π/k)^2."""
    return th.number_density(phi) * (2.0 * np.pi / k) ** 2


# ---------------------------------------------------------------- quoted numbers (docs/physics.md §1, §4)
def test_gas_formulas_are_the_physics_base():
    # box size, k0, χ, ω, γ0, v̄0 are physics.gas's (tested in test_physics.py), re-exported here
    from physics import gas
    for name in ("box_length", "k0", "number_density", "contact_value", "contact_value_log_derivative",
                 "collision_frequency", "gamma0", "thermal_speed", "scaled_mean_free_path"):
        assert getattr(th, name) is getattr(gas, name), name


def test_D_perp_enskog_and_paper():
    # Enskog (Gass) gives 0.340; the paper quotes 0.334. Both are recorded.
    assert round(float(th.D_perp_enskog(PHI)), 3) == 0.340
    assert D_PAPER == 0.334


def test_k_perp_star_uses_paper_D():
    # 0.456 comes from D = 0.334; the Enskog D gives a different third digit.
    assert round(float(th.k_perp_star(PHI, ALPHA, D=D_PAPER)), 3) == 0.456
    assert round(float(th.k_perp_star(PHI, ALPHA)), 3) != 0.456


def test_k_heat_star_quoted():
    assert round(float(th.k_heat_star(PHI, ALPHA)), 2) == 0.19


def test_vortex_window_in_N():
    # "roughly 100 < N < 550": the N at which k0 equals each threshold, within 10 %.
    N_low = N_with_k0(th.k_perp_star(PHI, ALPHA, D=D_PAPER))
    N_high = N_with_k0(th.k_heat_star(PHI, ALPHA))
    assert abs(N_low / 100.0 - 1.0) < 0.1
    assert abs(N_high / 550.0 - 1.0) < 0.1


@pytest.mark.parametrize("func, quoted, digits", [
    (th.shear_amplitude, 2.51, 2),
    (th.energy_over_temperature, 4.14, 2),
])
def test_shear_state_quoted(func, quoted, digits):
    # The quoted A0 and E/T̄ use D = 0.334 and k0 rounded to 0.224 (the value quoted for N=400).
    value_rounded_k0 = func(N_with_k0(0.224), PHI, ALPHA, D=D_PAPER)
    assert round(float(value_rounded_k0), digits) == quoted
    # With the exact k0 they agree within the propagated k0 rounding (|Δk0| ≤ 5e-4) plus half a
    # unit of the last quoted digit. d ln f/d ln k0 is evaluated numerically.
    value_exact = func(N_REF, PHI, ALPHA, D=D_PAPER)
    h = 1e-4
    slope = (func(N_with_k0(0.2242 + h), PHI, ALPHA, D=D_PAPER)
             - func(N_with_k0(0.2242 - h), PHI, ALPHA, D=D_PAPER)) / (2 * h)
    tolerance = abs(slope) * 5e-4 + 0.5 * 10.0 ** -digits
    assert abs(value_exact - quoted) < tolerance


def test_tail_amplitude_B_quoted():
    B = th.tail_amplitude_B(PHI, ALPHA, D=D_PAPER)
    assert float(f"{B:.2e}") == 1.34e-5
    assert th.B_PAPER == 1.2e-5  # the paper's own number, recorded next to the formula's


def test_density_temperature_ratio_quoted():
    assert round(float(th.density_temperature_ratio(PHI, ALPHA)), 2) == 2.33


# ---------------------------------------------------------------- formulas against independent checks
def test_transport_general_d_reduces_to_gass_and_chapman_cowling():
    phi = np.array([0.1, 0.4, 0.7])
    chi = th.contact_value(phi)
    eta0 = 0.5 / np.sqrt(np.pi)
    kappa0 = 2.0 / np.sqrt(np.pi)
    # Gass (1971), disks
    assert_allclose(th.shear_viscosity(phi), eta0 * (1 / chi + 2 * phi + (1 + 8 / np.pi) * phi ** 2 * chi), rtol=1e-13)
    assert_allclose(th.thermal_conductivity(phi),
                    kappa0 * (1 / chi + 3 * phi + (9 / 4 + 4 / np.pi) * phi ** 2 * chi), rtol=1e-13)
    # Chapman & Cowling (Enskog, first Sonine), spheres, bρ = 4φ
    phi3 = np.array([0.1, 0.3, 0.5])
    chi3, b_rho = th.contact_value(phi3, d=3), 4 * phi3
    eta0_3 = 5 / (16 * np.sqrt(np.pi))
    assert_allclose(th.shear_viscosity(phi3, d=3),
                    eta0_3 * (1 / chi3 + 0.8 * b_rho + 4 / 25 * (1 + 12 / np.pi) * b_rho ** 2 * chi3), rtol=1e-13)
    assert_allclose(th.thermal_conductivity(phi3, d=3),
                    15 / 4 * eta0_3 * (1 / chi3 + 1.2 * b_rho + 9 / 25 * (1 + 32 / (9 * np.pi)) * b_rho ** 2 * chi3),
                    rtol=1e-13)


def test_scaled_coefficients_do_not_depend_on_temperature():
    # η, κ and ω all scale as T^½, so the per-collision diffusivities are T independent.
    for T in (1e-6, 0.3, 7.0):
        ratio = th.shear_viscosity(PHI, T) / (th.number_density(PHI) * th.collision_frequency(PHI, T))
        assert_allclose(ratio, th.D_perp_enskog(PHI), rtol=1e-13)


def test_pressure_dilute_limit_and_derivatives():
    assert_allclose(th.pressure(1e-10, 2.0, 1e-10, ALPHA), 2e-10, rtol=1e-9)
    # a and the ratio from finite differences of pressure() itself (central differences, O(h²)).
    h = 1e-6

    def p_of(phi, T):
        return th.pressure(th.number_density(phi), T, phi, ALPHA)

    n = th.number_density(PHI)
    dp_dn = (p_of(PHI + h, 1.0) - p_of(PHI - h, 1.0)) / (th.number_density(PHI + h) - th.number_density(PHI - h))
    dp_dT = (p_of(PHI, 1.0 + h) - p_of(PHI, 1.0 - h)) / (2 * h)
    assert_allclose(th.isothermal_pressure_derivative(PHI, ALPHA), dp_dn, rtol=1e-7)
    assert_allclose(th.density_temperature_ratio(PHI, ALPHA), n * dp_dn / dp_dT, rtol=1e-7)


# ---------------------------------------------------------------- Haff's law
def test_haff_closed_form_matches_integration():
    # dT/dt = −2γ0 ω0 (T/T0)^½ T (ω ∝ T^½), dτ/dt = ω0 (T/T0)^½; E = (d/2)T for a uniform gas.
    g0, w0 = th.gamma0(ALPHA), th.collision_frequency(PHI)

    def rhs(t, y):
        T, tau = y
        w = w0 * np.sqrt(T)
        return [-2 * g0 * w * T, w]

    t = np.linspace(0, 200, 41)
    sol = solve_ivp(rhs, (0, t[-1]), [1.0, 0.0], t_eval=t, rtol=1e-11, atol=1e-14)
    assert_allclose(th.haff_energy(t, 1.0, w0, g0), sol.y[0], rtol=1e-8)
    assert_allclose(th.haff_tau(t, w0, g0), sol.y[1], rtol=1e-8, atol=1e-10)
    assert_allclose(th.haff_energy_tau(sol.y[1], 1.0, g0), sol.y[0], rtol=1e-8)


# ---------------------------------------------------------------- linearised hydrodynamics
def test_shear_mode_of_full_matrix_is_z_perp():
    # For k in an arbitrary direction, the full (δñ, δT̃, ũx, ũy) matrix has the transverse
    # eigenvalue γ0 − D⊥k² and the three longitudinal ones.
    for k in (0.05, 0.2, 0.45, 0.9):
        theta = 0.7
        k_vec = k * np.array([np.cos(theta), np.sin(theta)])
        ev = np.linalg.eigvals(th.hydrodynamic_matrix(k_vec, PHI, ALPHA))
        modes = th.dispersion_relations(k, PHI, ALPHA)
        expected = np.array([modes.z_H, modes.z_plus, modes.z_minus, th.z_perp(k, PHI, ALPHA)],
                            dtype=complex)
        # same multiset: every expected eigenvalue has a distinct match (round-off level)
        distance = np.abs(ev[:, None] - expected[None, :])
        assert np.all(distance.min(axis=0) < 1e-12)
        assert len(set(distance.argmin(axis=0))) == 4
        assert_allclose(modes.z_perp, th.gamma0(ALPHA) - th.D_perp_enskog(PHI) * k ** 2, rtol=1e-14)


def test_k_zero_limits():
    # At k = 0 the block is lower triangular: eigenvalues γ0 (ũ∥), 0 (density), −γ0 (temperature).
    g0 = th.gamma0(ALPHA)
    modes = th.dispersion_relations(0.0, PHI, ALPHA)
    assert_allclose([modes.z_H, modes.z_plus, modes.z_minus], [g0, 0.0, -g0], atol=1e-15)
    # The density eigenvector carries δT̃ = −2(1 + g) δñ (denser ⇒ faster cooling).
    M = th.longitudinal_matrix(0.0, PHI, ALPHA)
    g = th.contact_value_log_derivative(PHI)
    v = np.array([1.0, -2 * (1 + g), 0.0])
    assert_allclose(M @ v, 0.0, atol=1e-15)


def test_heat_mode_small_k_expansion():
    # z_H = γ0 − c k² + O(k⁴): at k = 1e-3 the relative O(k²) remainder is ≲ 1e-4 (c·k²/γ0 scale).
    g0, c = th.gamma0(ALPHA), th.heat_mode_small_k_coefficient(PHI, ALPHA)
    k = 1e-3
    z_H = th.dispersion_relations(k, PHI, ALPHA).z_H
    assert_allclose((g0 - z_H.real) / k ** 2, c, rtol=1e-3)


def test_heat_mode_threshold():
    kH = th.k_heat_star(PHI, ALPHA)
    z = th.dispersion_relations(np.array([0.5 * kH, kH, 1.5 * kH]), PHI, ALPHA).z_H
    assert abs(z[1]) < 1e-12
    assert z[0].real > 0 > z[2].real
    assert np.all(np.abs(z.imag) < 1e-12)  # the heat mode stays real


def test_sound_modes_are_conjugate_where_propagating():
    k = np.linspace(0.1, 1.0, 10)
    m = th.dispersion_relations(k, PHI, ALPHA)
    assert np.all(m.z_plus.imag > 0)
    assert_allclose(m.z_plus, np.conj(m.z_minus), atol=1e-12)


def test_elastic_sound_speed_from_thermodynamics():
    # α = 1: no cooling; z± → ± i c k/ω with c² = (∂p/∂ρ)_s = (T/m)[a + p*²/c_v], c_v = d/2,
    # the adiabatic sound speed built from pressure() alone (finite differences, O(h²)).
    phi, h, k = 0.3, 1e-6, 1e-3
    p_star = th.pressure(1.0, 1.0, phi, 1.0) / 1.0
    dp_dn = (th.pressure(th.number_density(phi + h), 1.0, phi + h, 1.0)
             - th.pressure(th.number_density(phi - h), 1.0, phi - h, 1.0)) / (
                th.number_density(phi + h) - th.number_density(phi - h))
    c = np.sqrt(dp_dn + p_star ** 2 / 1.0)
    m = th.dispersion_relations(k, phi, 1.0)
    # O(k²) damping makes |Im z|/k differ from c k/ω by a relative O(k²) ~ 1e-6
    assert_allclose(m.z_plus.imag / k, c / th.collision_frequency(phi), rtol=1e-5)
    assert_allclose(m.z_minus.imag / k, -c / th.collision_frequency(phi), rtol=1e-5)


def test_elastic_limit_is_ordinary_hydrodynamics():
    # α = 1 (Landau & Lifshitz): heat mode −κk²/(n c_p ω) and sound damping
    # Re z± = −½[D_l + D_T(1 − c_v/c_p)]k², with c_p/c_v = c²/c_T² = (a + 2p*²/d)/a.
    phi, k, d = 0.3, 1e-3, 2
    a = th.isothermal_pressure_derivative(phi, 1.0)
    p_star = th.compressibility_factor(phi, 1.0)
    cv_over_cp = a / (a + 2 * p_star ** 2 / d)
    D_T, D_l = th.D_heat(phi), th.D_longitudinal(phi)
    m = th.dispersion_relations(k, phi, 1.0)
    # leading order in k; the O(k⁴) remainder is ~k² ≈ 1e-6 relative
    assert_allclose(m.z_H.real / k ** 2, -D_T * cv_over_cp, rtol=1e-4)
    assert_allclose(m.z_plus.real / k ** 2, -0.5 * (D_l + D_T * (1 - cv_over_cp)), rtol=1e-4)


def test_dispersion_shapes():
    k = np.linspace(0, 0.6, 7).reshape(7, 1)
    m = th.dispersion_relations(k, PHI, ALPHA)
    assert all(z.shape == (7, 1) for z in m)
    assert np.shape(th.dispersion_relations(0.3, PHI, ALPHA).z_H) == ()


# ---------------------------------------------------------------- Landau theory and the shear state
def test_energy_over_temperature_from_amplitude():
    # E = (d/2)T̄ + ½⟨u²⟩ with ⟨u²⟩ = A0² v̄0²/2 = A0² T̄: E/T̄ = (d + A0²)/2.
    for N in (150, 400, 530):
        A0 = th.shear_amplitude(N, PHI, ALPHA)
        assert_allclose(th.energy_over_temperature(N, PHI, ALPHA), (2 + A0 ** 2) / 2, rtol=1e-13)


def test_landau_minimum_is_the_shear_state():
    # The ring of minima: Q* = ⟨|∇ũ|²⟩ of ũ = A0 cos(k0 x) ê_y, i.e. k0²A0²/2 (Parseval).
    Q_star, H_star = th.landau_minimum(N_REF, PHI, ALPHA)
    assert_allclose(Q_star, th.k0(N_REF, PHI) ** 2 * th.shear_amplitude(N_REF, PHI, ALPHA) ** 2 / 2,
                    rtol=1e-13)
    r = np.linspace(0, 2 * np.sqrt(Q_star), 200001)
    H = th.landau_energy(r * np.cos(1.1), r * np.sin(1.1), N_REF, PHI, ALPHA)
    i = np.argmin(H)
    assert abs(r[i] - np.sqrt(Q_star)) <= r[1] - r[0]  # grid resolution
    assert_allclose(H[i], H_star, rtol=1e-9)
    assert th.landau_energy(0.0, 0.0, N_REF, PHI, ALPHA) == 0.0


def test_stable_box_has_no_shear_state():
    N_small = 50  # k0 = 0.63 > k*⊥
    assert th.shear_amplitude(N_small, PHI, ALPHA) == 0.0
    assert th.energy_over_temperature(N_small, PHI, ALPHA) == 1.0  # d/2
    assert_allclose(th.temperature_decay_rate(N_small, PHI, ALPHA), 2 * th.gamma0(ALPHA))
    assert th.landau_minimum(N_small, PHI, ALPHA) == (0.0, 0.0)


def test_late_time_temperature_matches_integration():
    # T̄ = T_e exp(−2xτ) with dτ/dt = ω0(T̄/T0)^½ integrated numerically; τ(0) = 0 gives
    # t_e = −(T0/T_e)^½/(ω0 x) and the closed form holds at all t, not only asymptotically.
    x, w0, T_e = th.x_parameter(N_REF, PHI, ALPHA), th.collision_frequency(PHI), 0.05
    sol = solve_ivp(lambda t, tau: [w0 * np.sqrt(T_e * np.exp(-2 * x * tau[0]))],
                    (0, 1e5), [0.0], t_eval=np.logspace(0, 5, 21), rtol=1e-11, atol=1e-12)
    T_numeric = T_e * np.exp(-2 * x * sol.y[0])
    t_e = -1.0 / (np.sqrt(T_e) * w0 * x)
    assert_allclose(th.late_time_temperature(sol.t, t_e, N_REF, PHI, ALPHA), T_numeric, rtol=1e-8)


def test_tail_amplitude_consistent_with_late_time_energy():
    # E(t)(t − t_e)² = B N^{6/d} for every N in the shear range (x ∝ N^{−2/d}).
    B = th.tail_amplitude_B(PHI, ALPHA)
    for N in (150, 400, 530):
        E = th.late_time_energy(1e4 + 3.0, 3.0, N, PHI, ALPHA)
        assert_allclose(E * 1e8, B * N ** 3, rtol=1e-12)


def test_class_matches_functions():
    t = th.HardDiskTheory(PHI, ALPHA, D=D_PAPER)
    assert_allclose(t.k_perp_star, th.k_perp_star(PHI, ALPHA, D=D_PAPER))
    assert_allclose(t.shear_amplitude(400), th.shear_amplitude(400, PHI, ALPHA, D=D_PAPER))
    assert_allclose(t.omega0, th.collision_frequency(PHI))
    assert_allclose(th.HardDiskTheory(PHI, ALPHA).D_perp, th.D_perp_enskog(PHI))


# ---------------------------------------------------------------- bad input
@pytest.mark.parametrize("alpha", [0.0, -0.3, 1.01, np.nan])
def test_bad_alpha(alpha):
    with pytest.raises(ValueError, match="alpha"):
        th.gamma0(alpha)
    with pytest.raises(ValueError, match="alpha"):
        th.k_perp_star(PHI, alpha)


@pytest.mark.parametrize("phi", [0.0, -0.1, 0.9069, 1.2])
def test_bad_phi(phi):
    with pytest.raises(ValueError, match=r"phi .*\(0, 0\.9069\)"):
        th.contact_value(phi)
    with pytest.raises(ValueError, match="phi"):
        th.dispersion_relations(0.1, phi, ALPHA)


def test_other_bad_input():
    with pytest.raises(ValueError, match="d must be"):
        th.gamma0(ALPHA, d=4)
    with pytest.raises(ValueError, match="N"):
        th.k0(0, PHI)
    with pytest.raises(ValueError, match="k"):
        th.z_perp(-0.1, PHI, ALPHA)
    with pytest.raises(ValueError, match="D"):
        th.k_perp_star(PHI, ALPHA, D=-1.0)
    with pytest.raises(ValueError, match="sigma"):
        th.HardDiskTheory(PHI, ALPHA, sigma=2.0)


# ---------------------------------------------------------------- the window in box size
@pytest.mark.parametrize("phi", [0.1, 0.4, 0.7])
def test_size_at_wavenumber_inverts_k0(phi):
    N = np.array([20.0, 400.0, 5000.0])
    assert_allclose(th.size_at_wavenumber(th.k0(N, phi), phi), N, rtol=1e-12)


def test_size_window_reference_scene():
    # "roughly 100 < N < 550" at φ = 0.4, α = 0.85 (docs/physics.md): Enskog D⊥ gives 98.4, 556
    window = th.size_window(PHI, ALPHA)
    assert abs(window.N_shear / 100.0 - 1.0) < 0.1
    assert abs(window.N_heat / 550.0 - 1.0) < 0.1
    # k0 at the window's ends is the threshold itself
    assert_allclose(th.k0(window.N_shear, PHI), th.k_perp_star(PHI, ALPHA), rtol=1e-12)
    assert_allclose(th.k0(window.N_heat, PHI), th.k_heat_star(PHI, ALPHA), rtol=1e-12)
    assert th.HardDiskTheory(PHI, ALPHA).size_window == window


@pytest.mark.parametrize("alpha", [0.5, 0.7, 0.85, 0.95])
def test_size_window_ordered_and_widening_towards_elastic(alpha):
    # k*⊥ > k*_H at every α, so the window is never empty; both thresholds ∝ γ0^½ → 0 as α → 1
    window = th.size_window(PHI, alpha)
    assert window.N_shear < window.N_heat
    wider = th.size_window(PHI, (alpha + 1.0) / 2.0)
    assert wider.N_shear > window.N_shear and wider.N_heat > window.N_heat


def test_size_window_refuses_elastic():
    with pytest.raises(ValueError, match="alpha"):
        th.size_window(PHI, 1.0)
