"""Zeroth-order theory of freely cooling smooth inelastic hard spheres (IHS), d = 2 by default.

The one place every formula of docs/physics.md §4 is named: import from here (or, in the driver, from
physics.gas), never retype.

Units: σ = m = T0 = 1 unless passed explicitly, k_B = 1. "Scaled" quantities are per collision
(time τ, with dτ = ω dt) and lengths in σ, so they do not depend on the temperature.

Choices (stated once, used everywhere):
- Transport coefficients are the *elastic* Enskog values (first Sonine approximation), as in
  Wakou, Brito & Ernst (2001); inelasticity enters only through the pressure p* and the cooling
  rate. The density-gradient heat-flux coefficient μ vanishes in that limit, so μ = 0.
  With these, k*_H = 0.190 at φ = 0.4, α = 0.85.
- D⊥ defaults to the Enskog value D_perp_enskog(φ) (0.3396 at φ = 0.4). The paper quotes 0.334
  (D_PERP_PAPER); pass D=D_PERP_PAPER to reproduce its numbers. Which D⊥ each quoted number uses:
    k*⊥ = 0.456, B = 1.34e-5                       : D⊥ = 0.334 (Enskog gives 0.452, 1.27e-5);
    A0 = 2.51, E/T̄ = 4.14 (N = 400)               : D⊥ = 0.334 *and* k0 rounded to 0.224;
                                                     exact k0 = 0.22420 gives 2.50, 4.13
                                                     (Enskog D⊥: 2.48, 4.06).
- Linearised hydrodynamics variables: δñ = δn/n̄, δT̃ = δT/T̄, ũ = u/v̄0 with v̄0 = (2T̄/m)^½,
  Fourier convention f_k = ∫ e^{−ik·r} f(r) dr (so ∇ → ik).

Geometry, the contact value χ, the Enskog collision frequency, γ0 and v̄0 come from physics.gas
(re-exported here). Contact values: d = 2 Henderson (1975), d = 3 Carnahan–Starling (1969).
"""
from collections import namedtuple
from math import gamma as _gamma_function

import numpy as np

# The gas formulas the simulations use live in the physics package (so that the driver does not
# depend on the analysis, and an edit to the theory proper reruns no simulation); they are
# re-exported here so that `theory.X` keeps naming every formula of docs/physics.md §4.
from physics.checks import PHI_MAX, SUPPORTED_DIMENSIONS  # noqa: F401
from physics.checks import check_alpha as _check_alpha  # noqa: F401
from physics.checks import check_d as _check_d  # noqa: F401
from physics.checks import check_nonnegative as _check_nonnegative  # noqa: F401
from physics.checks import check_phi as _check_phi  # noqa: F401
from physics.checks import check_positive as _check_positive  # noqa: F401
from physics.gas import (box_length, collision_frequency, contact_value,  # noqa: F401
                         contact_value_log_derivative, gamma0, k0, number_density,
                         scaled_mean_free_path, thermal_speed, unit_ball_volume,
                         unit_sphere_area)
from physics.units import DIMENSION

# The reference scene of docs/physics.md §1 and the N values of the paper's stability plot.
REFERENCE_SCENE = {"phi": 0.4, "alpha": 0.85, "N": 400}
STABILITY_PLOT_N = (50, 100, 200, 300, 400, 500, 600, 700, 800, 900, 1000)

# Quoted in Wakou, Brito & Ernst (2001); see the module docstring for how they relate to ours.
D_PERP_PAPER = 0.334
B_PAPER = 1.2e-5

# E tail amplitude ∝ N^{6/d} (x = D⊥k0² ∝ N^{-2/d}): the slope of the sweep's B N³ fit
TAIL_SIZE_EXPONENT = 6.0 / DIMENSION


# --------------------------------------------------------------------------------------------
# Homogeneous cooling state
# --------------------------------------------------------------------------------------------
def haff_energy(t, E0, omega0, gamma0):
    """Haff's law E(t) = E0/(1 + γ0 ω0 t)² for the homogeneous cooling state (Haff 1983)."""
    _check_nonnegative("omega0", omega0)
    _check_nonnegative("gamma0", gamma0)
    return E0 / (1.0 + gamma0 * omega0 * np.asarray(t, dtype=float)) ** 2


def haff_energy_tau(tau, E0, gamma0):
    """Haff's law in collisions per particle: E(τ) = E0 exp(−2γ0 τ)."""
    _check_nonnegative("gamma0", gamma0)
    return E0 * np.exp(-2.0 * gamma0 * np.asarray(tau, dtype=float))


def haff_tau(t, omega0, gamma0):
    """Collisions per particle after real time t in the HCS: τ = ln(1 + γ0 ω0 t)/γ0."""
    _check_positive("gamma0", gamma0)
    return np.log1p(gamma0 * omega0 * np.asarray(t, dtype=float)) / gamma0


# --------------------------------------------------------------------------------------------
# Equation of state
# --------------------------------------------------------------------------------------------
def compressibility_factor(phi, alpha, d=2):
    """p* = p/(nT) = 1 + 2^{d−2}(1 + α)φχ (Enskog for IHS; Jenkins & Richman 1985 for d = 2)."""
    _check_alpha(alpha)
    return 1.0 + 2.0 ** (d - 2) * (1.0 + np.asarray(alpha, dtype=float)) * np.asarray(
        phi, dtype=float) * contact_value(phi, d)


def pressure(n, T, phi, alpha, d=2):
    """p = nT[1 + (1 + α)φχ] for disks (general d: see compressibility_factor)."""
    _check_nonnegative("n", n)
    _check_nonnegative("T", T)
    return np.asarray(n, dtype=float) * np.asarray(T, dtype=float) * compressibility_factor(
        phi, alpha, d)


def isothermal_pressure_derivative(phi, alpha, d=2):
    """a = (∂p/∂n)_T / T = ∂(φ p*)/∂φ = 1 + 2^{d−2}(1 + α)φχ(2 + g), with g = d ln χ/d ln φ."""
    _check_alpha(alpha)
    phi_chi = np.asarray(phi, dtype=float) * contact_value(phi, d)
    return 1.0 + 2.0 ** (d - 2) * (1.0 + np.asarray(alpha, dtype=float)) * phi_chi * (
        2.0 + contact_value_log_derivative(phi, d))


def density_temperature_ratio(phi, alpha, d=2):
    """|δT̃/δñ| = n(∂p/∂n)_T / (T(∂p/∂T)_n) = a/p*: uniform pressure at first order.

    Wakou, Brito & Ernst (2001): dense regions are cold; 2.33 at φ = 0.4, α = 0.85.
    """
    return isothermal_pressure_derivative(phi, alpha, d) / compressibility_factor(phi, alpha, d)


# --------------------------------------------------------------------------------------------
# Transport coefficients: elastic Enskog, first Sonine approximation.
# d = 2 they are Gass (1971); d = 3 Chapman & Cowling; the general-d form is the α → 1 limit of
# Garzó & Dufty, PRE 59, 5895 (1999).
# --------------------------------------------------------------------------------------------
def _dilute_viscosity(T, sigma, mass, d):
    # η0 = (d+2)Γ(d/2)/(8π^{(d−1)/2}) (mT)^½/σ^{d−1}; (1/2σ)(mT/π)^½ for disks.
    return ((d + 2) * _gamma_function(d / 2.0) / (8.0 * np.pi ** ((d - 1) / 2.0))
            * np.sqrt(mass * np.asarray(T, dtype=float)) / sigma ** (d - 1))


def bulk_viscosity(phi, T=1.0, sigma=1.0, mass=1.0, d=2):
    """Enskog bulk viscosity ζ_b = η0 · 2^{2d+2} φ²χ/(π(d + 2)) (16φ²χ/π · η0 for disks)."""
    _check_nonnegative("T", T)
    chi = contact_value(phi, d)
    p = np.asarray(phi, dtype=float)
    return _dilute_viscosity(T, sigma, mass, d) * 2.0 ** (2 * d + 2) * p ** 2 * chi / (
        np.pi * (d + 2))


def shear_viscosity(phi, T=1.0, sigma=1.0, mass=1.0, d=2):
    """Enskog shear viscosity η = η0[(1 + 2^d φχ/(d+2))²/χ] + d/(d+2) ζ_b.

    For disks this is Gass (1971): η = η0[1/χ + 2φ + (1 + 8/π)φ²χ], η0 = (1/2σ)(mT/π)^½.
    """
    _check_nonnegative("T", T)
    chi = contact_value(phi, d)
    p = np.asarray(phi, dtype=float)
    kinetic_collisional = (1.0 + 2.0 ** d * p * chi / (d + 2)) ** 2 / chi
    return (_dilute_viscosity(T, sigma, mass, d) * kinetic_collisional
            + d / (d + 2.0) * bulk_viscosity(phi, T, sigma, mass, d))


def thermal_conductivity(phi, T=1.0, sigma=1.0, mass=1.0, d=2):
    """Enskog heat conductivity κ = κ0[(1 + 3·2^{d−1}φχ/(d+2))²/χ + 2^{2d+2}(d−1)φ²χ/(π(d+2)²)].

    κ0 = d(d+2)/(2(d−1)) η0/m. For disks (Gass 1971): κ = κ0[1/χ + 3φ + (9/4 + 4/π)φ²χ],
    κ0 = (2/σ)(T/(πm))^½.
    """
    _check_nonnegative("T", T)
    chi = contact_value(phi, d)
    p = np.asarray(phi, dtype=float)
    conductivity0 = d * (d + 2) / (2.0 * (d - 1)) * _dilute_viscosity(T, sigma, mass, d) / mass
    reduced = ((1.0 + 3.0 * 2.0 ** (d - 1) * p * chi / (d + 2)) ** 2 / chi
               + 2.0 ** (2 * d + 2) * (d - 1) * p ** 2 * chi / (np.pi * (d + 2) ** 2))
    return conductivity0 * reduced


def _per_collision(coefficient_at_T1, phi, sigma, d, mass=1.0):
    # Scaled diffusivity = coefficient/(m n ω): both ∝ T^½, so evaluate at T = 1.
    return coefficient_at_T1 / (mass * number_density(phi, sigma, d)
                                * collision_frequency(phi, 1.0, sigma, mass, d))


def D_perp_enskog(phi, sigma=1.0, d=2):
    """Scaled kinematic shear viscosity D⊥ = ν/ω = η/(mnω) (Enskog; 0.3396 at φ = 0.4)."""
    return _per_collision(shear_viscosity(phi, 1.0, sigma, 1.0, d), phi, sigma, d)


def D_longitudinal(phi, sigma=1.0, d=2):
    """Scaled longitudinal viscosity D_l = [2(1 − 1/d)η + ζ_b]/(mnω)."""
    eta = shear_viscosity(phi, 1.0, sigma, 1.0, d)
    zeta = bulk_viscosity(phi, 1.0, sigma, 1.0, d)
    return _per_collision(2.0 * (1.0 - 1.0 / d) * eta + zeta, phi, sigma, d)


def D_heat(phi, sigma=1.0, d=2):
    """Scaled heat diffusivity D_T = 2κ/(d n ω) (from (d/2) n ∂t T = −∇·q + …)."""
    conductivity = thermal_conductivity(phi, 1.0, sigma, 1.0, d)
    return 2.0 / d * _per_collision(conductivity, phi, sigma, d)


def _resolve_D(D, phi, d):
    if D is None:
        return D_perp_enskog(phi, d=d)
    return _check_positive("D", D)


# --------------------------------------------------------------------------------------------
# Linear stability of the homogeneous cooling state (van Noije & Ernst; Brey et al. 1998)
# --------------------------------------------------------------------------------------------
def k_perp_star(phi, alpha, D=None, d=2):
    """Shear-mode threshold k*⊥ = (γ0/D⊥)^½ (0.456 with D⊥ = 0.334; 0.452 with Enskog)."""
    return np.sqrt(gamma0(alpha, d) / _resolve_D(D, phi, d))


def z_perp(k, phi, alpha, D=None, d=2):
    """Shear-mode growth rate per collision z⊥(k) = γ0 − D⊥k²."""
    _check_nonnegative("k", k)
    return gamma0(alpha, d) - _resolve_D(D, phi, d) * np.asarray(k, dtype=float) ** 2


def hydrodynamic_matrix(k_vec, phi, alpha, d=2):
    """Linearised scaled hydrodynamics ∂τ ψ_k = M ψ_k about the cooling state, ψ = (δñ, δT̃, ũ).

    ``k_vec`` has shape (..., d) (σ⁻¹); returns complex M of shape (..., d+2, d+2).
    From the Navier–Stokes equations with the inelastic cooling rate ζ = 2γ0ω(n, T),
    ω ∝ nχ(n)T^½, scaled by v̄0(τ) and T̄(τ) (van Noije & Ernst 1998; Brey et al. 1998):
      ∂τ δñ = −i l0 k·ũ
      ∂τ δT̃ = −2γ0(1 + g) δñ − (γ0 + D_T k²) δT̃ − (2/d) p* i l0 k·ũ
      ∂τ ũ  = (γ0 − D⊥k²) ũ − (D_l − D⊥) k (k·ũ) − (i l0/2) k (a δñ + p* δT̃)
    with a = ∂(φp*)/∂φ, g = d ln χ/d ln φ, l0 = v̄0/ω. μ = 0 (elastic Enskog).
    """
    k_vec = np.asarray(k_vec, dtype=float)
    if k_vec.shape[-1] != d:
        raise ValueError(f"k_vec must have last dimension d={d}, got shape {k_vec.shape}")
    g0 = gamma0(alpha, d)
    g = contact_value_log_derivative(phi, d)
    p_star = compressibility_factor(phi, alpha, d)
    a = isothermal_pressure_derivative(phi, alpha, d)
    l0 = scaled_mean_free_path(phi, d=d)
    d_perp, d_long, d_heat = D_perp_enskog(phi, d=d), D_longitudinal(phi, d=d), D_heat(phi, d=d)

    k2 = np.sum(k_vec ** 2, axis=-1)
    M = np.zeros(k_vec.shape[:-1] + (d + 2, d + 2), dtype=complex)
    n_, T_, u_ = 0, 1, slice(2, d + 2)
    M[..., n_, u_] = -1j * l0 * k_vec
    M[..., T_, n_] = -2.0 * g0 * (1.0 + g)
    M[..., T_, T_] = -(g0 + d_heat * k2)
    M[..., T_, u_] = -(2.0 / d) * p_star * 1j * l0 * k_vec
    M[..., u_, n_] = -0.5j * l0 * a * k_vec
    M[..., u_, T_] = -0.5j * l0 * p_star * k_vec
    eye = np.eye(d)
    M[..., u_, u_] = ((g0 - d_perp * k2)[..., None, None] * eye
                      - (d_long - d_perp) * k_vec[..., :, None] * k_vec[..., None, :])
    return M


def longitudinal_matrix(k, phi, alpha, d=2):
    """The 3×3 block of hydrodynamic_matrix for (δñ, δT̃, ũ∥), k along the first axis.

    ``k`` scalar or array (σ⁻¹, ≥ 0); returns complex array of shape k.shape + (3, 3).
    """
    _check_nonnegative("k", k)
    k = np.asarray(k, dtype=float)
    k_vec = np.zeros(k.shape + (d,))
    k_vec[..., 0] = k
    return hydrodynamic_matrix(k_vec, phi, alpha, d)[..., :3, :3]


DispersionRelations = namedtuple("DispersionRelations", "z_H z_plus z_minus z_perp")


def _heat_branch_track(k_max, phi, alpha, d):
    # The heat mode is the longitudinal branch that is real at k → 0 where it starts at γ0
    # (the ũ∥ eigenvector) and stays real while the other two merge into the sound pair. Follow
    # it by continuity on a fine grid; labels by sorting would swap where branches cross.
    n_steps = max(400, int(np.ceil(k_max / 2e-3)))
    grid = np.linspace(0.0, k_max, n_steps + 1)
    eigenvalues = np.linalg.eigvals(longitudinal_matrix(grid, phi, alpha, d))
    track = np.empty(grid.size)
    current = gamma0(alpha, d)
    for i, ev in enumerate(eigenvalues):
        current = ev[np.argmin(np.abs(ev - current))].real
        track[i] = current
    return grid, track


def dispersion_relations(k, phi, alpha, D=None, d=2):
    """Eigenvalues (per collision) of the linearised hydrodynamics at wave number(s) k.

    Returns DispersionRelations(z_H, z_plus, z_minus, z_perp), complex arrays shaped like k.
    z_H: heat mode (z_H(0) = γ0; unstable below k_heat_star). z_±: sound modes, z_+(0) = 0
    (density, with δT̃ = −2(1 + g)δñ), z_−(0) = −γ0 (temperature); complex conjugates where sound
    propagates, z_+ the one with Im ≥ 0 (or the larger real part while both are real).
    z_perp = γ0 − D⊥k² (D⊥ as given, Enskog by default).
    """
    _check_nonnegative("k", k)
    k_arr = np.asarray(k, dtype=float).ravel()
    eigenvalues = np.linalg.eigvals(longitudinal_matrix(k_arr, phi, alpha, d))
    grid, track = _heat_branch_track(max(float(k_arr.max()), 1e-12), phi, alpha, d)
    expected_heat = np.interp(k_arr, grid, track)
    heat_index = np.argmin(np.abs(eigenvalues - expected_heat[:, None]), axis=1)
    rows = np.arange(k_arr.size)
    z_H = eigenvalues[rows, heat_index]
    others = np.array([np.delete(ev, i) for ev, i in zip(eigenvalues, heat_index)])
    first_is_plus = (others[:, 0].imag > others[:, 1].imag) | (
        np.isclose(others[:, 0].imag, others[:, 1].imag, atol=1e-12)
        & (others[:, 0].real >= others[:, 1].real))
    z_plus = np.where(first_is_plus, others[:, 0], others[:, 1])
    z_minus = np.where(first_is_plus, others[:, 1], others[:, 0])
    z_shear = z_perp(k_arr, phi, alpha, D, d).astype(complex)
    shape = np.shape(k)
    return DispersionRelations(*(z.reshape(shape) for z in (z_H, z_plus, z_minus, z_shear)))


def heat_mode_small_k_coefficient(phi, alpha, d=2):
    """c in z_H(k) = γ0 − c k² + O(k⁴): second-order perturbation theory of the 3×3 block.

    c = D_l + (l0²/(2γ0))[a − (1 + g)p* + p*²/d]. Used to check the numerical eigenvalues.
    """
    g0 = gamma0(alpha, d)
    _check_positive("gamma0(alpha)", g0)
    g = contact_value_log_derivative(phi, d)
    p_star = compressibility_factor(phi, alpha, d)
    a = isothermal_pressure_derivative(phi, alpha, d)
    l0 = scaled_mean_free_path(phi, d=d)
    return D_longitudinal(phi, d=d) + l0 ** 2 / (2.0 * g0) * (
        a - (1.0 + g) * p_star + p_star ** 2 / d)


def k_heat_star(phi, alpha, d=2):
    """Clustering threshold: z_H(k*_H) = 0, from det M(k) = 0 of the longitudinal block.

    det M = −(k² l0²/2)[γ0(a − 2(1 + g)p*) + k² D_T a] (μ = 0), so
    k*_H² = γ0 (2(1 + g)p* − a) / (D_T a). 0.190 at φ = 0.4, α = 0.85 (elastic Enskog κ).
    """
    g0 = gamma0(alpha, d)
    g = contact_value_log_derivative(phi, d)
    p_star = compressibility_factor(phi, alpha, d)
    a = isothermal_pressure_derivative(phi, alpha, d)
    return np.sqrt(g0 * (2.0 * (1.0 + g) * p_star - a) / (D_heat(phi, d=d) * a))


# --------------------------------------------------------------------------------------------
# The window in box size: k0 = 2π/L against the two thresholds, at fixed φ
# --------------------------------------------------------------------------------------------
SizeWindow = namedtuple("SizeWindow", "N_shear N_heat")


def size_at_wavenumber(k, phi, sigma=1.0, d=2):
    """The (non-integer) N whose box has k0 = k: N = n (2π/k)^d, the inverse of k0(N, φ)."""
    _check_positive("k", k)
    return number_density(phi, sigma, d) * (2.0 * np.pi / np.asarray(k, dtype=float)) ** d


def size_window(phi, alpha, D=None, d=2):
    """(N_shear, N_heat): k0 = k*⊥ at N_shear and k0 = k*_H at N_heat.

    N < N_shear: k0 > k*⊥, every mode stable, the gas stays homogeneous; N_shear < N < N_heat:
    the shear mode at k0 is unstable and the heat mode stable (the vortex window of the paper,
    ~100 < N < 550 at φ = 0.4, α = 0.85); N > N_heat: the heat mode at k0 is unstable, the gas
    clusters. α = 1 has no window (both thresholds are 0): N_shear = N_heat = inf.
    """
    _check_alpha(alpha)
    if np.any(np.asarray(alpha) == 1.0):
        raise ValueError("alpha = 1 (elastic) has no instability window: alpha must be < 1")
    return SizeWindow(size_at_wavenumber(k_perp_star(phi, alpha, D, d), phi, d=d),
                      size_at_wavenumber(k_heat_star(phi, alpha, d), phi, d=d))


# --------------------------------------------------------------------------------------------
# Landau–Ginzburg theory of the vortex state (Wakou, Brito & Ernst 2001)
# --------------------------------------------------------------------------------------------
def x_parameter(N, phi, alpha, D=None, d=2):
    """x ≡ D⊥k0²: the decay rate per collision of ln T̄^½ in the shear state."""
    _check_alpha(alpha)
    return _resolve_D(D, phi, d) * k0(N, phi, d=d) ** 2


def landau_energy(S_x, S_y, N, phi, alpha, D=None, d=2):
    """Landau energy H restricted to the k0 shell, on the plane (S_x, S_y) (σ⁻², per collision).

    H = ½(−γ0 + D⊥k0²) Q + (D⊥/2d) Q², Q = Σ_k |S_k|²/V² = S_x² + S_y² = ⟨|∇ũ|²⟩, where
    S_x, S_y (σ⁻¹) are the root-mean-square gradients of the two k0 shear modes (flow along y
    varying with x, and along x varying with y). A Mexican hat when k0 < k*⊥.
    """
    Q = np.asarray(S_x, dtype=float) ** 2 + np.asarray(S_y, dtype=float) ** 2
    g0 = gamma0(alpha, d)
    D_ = _resolve_D(D, phi, d)
    x = x_parameter(N, phi, alpha, D_, d)
    return 0.5 * (x - g0) * Q + D_ / (2.0 * d) * Q ** 2


def landau_minimum(N, phi, alpha, D=None, d=2):
    """(Q*, H*) at the bottom of the Landau energy: Q* = d(γ0 − x)/(2D⊥), H* = −(γ0 − x)Q*/4.

    Q* = 0, H* = 0 when k0 ≥ k*⊥ (the homogeneous state is stable).
    """
    g0 = gamma0(alpha, d)
    D_ = _resolve_D(D, phi, d)
    drive = np.maximum(g0 - x_parameter(N, phi, alpha, D_, d), 0.0)
    Q_star = d * drive / (2.0 * D_)
    return Q_star, -0.25 * drive * Q_star


def shear_amplitude(N, phi, alpha, D=None, d=2):
    """A0 of the stationary shear flow ũ0 = ê A0 cos(k0·r + θ): A0² = d(γ0 − x)/x.

    0 when k0 ≥ k*⊥ (no shear state). 2.51 at N = 400 with D⊥ = 0.334 and k0 = 0.224.
    """
    g0 = gamma0(alpha, d)
    x = x_parameter(N, phi, alpha, D, d)
    return np.sqrt(d * np.maximum(g0 - x, 0.0) / x)


def energy_over_temperature(N, phi, alpha, D=None, d=2):
    """E/T̄ in the shear state, dγ0/(2x) (= (d + A0²)/2); d/2 if k0 ≥ k*⊥ (no flow)."""
    g0 = gamma0(alpha, d)
    x = x_parameter(N, phi, alpha, D, d)
    return d / 2.0 * np.maximum(g0, x) / x


def temperature_decay_rate(N, phi, alpha, D=None, d=2):
    """−d ln T̄/dτ: 2x per collision in the shear state, Haff's 2γ0 if k0 ≥ k*⊥."""
    return 2.0 * np.minimum(gamma0(alpha, d), x_parameter(N, phi, alpha, D, d))


def late_time_temperature(t, t_e, N, phi, alpha, D=None, d=2, T0=1.0):
    """T̄(t) = T0/(ω0 x)² (t − t_e)^−2, from T̄ = T_e e^{−2xτ} and dτ/dt = ω0 (T̄/T0)^½."""
    _check_positive("T0", T0)
    omega_0 = collision_frequency(phi, T0, d=d)
    x = x_parameter(N, phi, alpha, D, d)
    return T0 / (omega_0 * x) ** 2 / (np.asarray(t, dtype=float) - t_e) ** 2


def late_time_energy(t, t_e, N, phi, alpha, D=None, d=2, T0=1.0):
    """E(t) = (E/T̄) T̄(t) = dγ0T0/(2ω0²x³) (t − t_e)^−2 ≡ B N^{6/d}/(t − t_e)²."""
    return energy_over_temperature(N, phi, alpha, D, d) * late_time_temperature(
        t, t_e, N, phi, alpha, D, d, T0)


def tail_amplitude_B(phi, alpha, D=None, d=2, T0=1.0):
    """B in E(t) ≃ B N^{6/d}/(t − t_e)²: B = dγ0T0/(2ω0² x1³), x1 = D⊥k0(N=1)² (x ∝ N^{−2/d}).

    1.34e-5 with D⊥ = 0.334 at φ = 0.4, α = 0.85 (paper's text: B_PAPER = 1.2e-5).
    """
    _check_positive("T0", T0)
    omega_0 = collision_frequency(phi, T0, d=d)
    x1 = x_parameter(1.0, phi, alpha, D, d)
    return d * gamma0(alpha, d) * T0 / (2.0 * omega_0 ** 2 * x1 ** 3)


# --------------------------------------------------------------------------------------------
# One object for a parameter set (freud-like: parameters in the constructor, results as
# properties). Everything delegates to the functions above.
# --------------------------------------------------------------------------------------------
class HardDiskTheory:
    """Theory values for one (φ, α) in d dimensions; D=None means the Enskog D⊥."""

    def __init__(self, phi, alpha, d=2, sigma=1.0, mass=1.0, T0=1.0, D=None):
        _check_phi(phi, d)
        _check_alpha(alpha)
        _check_positive("sigma", sigma)
        _check_positive("mass", mass)
        _check_positive("T0", T0)
        if sigma != 1.0 or mass != 1.0:
            # The scaled (per-collision) formulas below are written in σ = m = 1 units.
            raise ValueError("HardDiskTheory works in units sigma = mass = 1; "
                             f"got sigma={sigma!r}, mass={mass!r}")
        self.phi, self.alpha, self.d = phi, alpha, d
        self.sigma, self.mass, self.T0 = sigma, mass, T0
        self._D = None if D is None else _check_positive("D", D)

    @property
    def gamma0(self):
        return gamma0(self.alpha, self.d)

    @property
    def contact_value(self):
        return contact_value(self.phi, self.d)

    @property
    def number_density(self):
        return number_density(self.phi, self.sigma, self.d)

    @property
    def omega0(self):
        return collision_frequency(self.phi, self.T0, self.sigma, self.mass, self.d)

    @property
    def D_perp(self):
        return _resolve_D(self._D, self.phi, self.d)

    @property
    def k_perp_star(self):
        return k_perp_star(self.phi, self.alpha, self.D_perp, self.d)

    @property
    def k_heat_star(self):
        return k_heat_star(self.phi, self.alpha, self.d)

    @property
    def size_window(self):
        return size_window(self.phi, self.alpha, self.D_perp, self.d)

    @property
    def density_temperature_ratio(self):
        return density_temperature_ratio(self.phi, self.alpha, self.d)

    @property
    def tail_amplitude_B(self):
        return tail_amplitude_B(self.phi, self.alpha, self.D_perp, self.d, self.T0)

    def k0(self, N):
        return k0(N, self.phi, self.sigma, self.d)

    def x(self, N):
        return x_parameter(N, self.phi, self.alpha, self.D_perp, self.d)

    def shear_amplitude(self, N):
        return shear_amplitude(N, self.phi, self.alpha, self.D_perp, self.d)

    def energy_over_temperature(self, N):
        return energy_over_temperature(N, self.phi, self.alpha, self.D_perp, self.d)

    def temperature_decay_rate(self, N):
        return temperature_decay_rate(N, self.phi, self.alpha, self.D_perp, self.d)

    def dispersion_relations(self, k):
        return dispersion_relations(k, self.phi, self.alpha, self.D_perp, self.d)

    def landau_energy(self, S_x, S_y, N):
        return landau_energy(S_x, S_y, N, self.phi, self.alpha, self.D_perp, self.d)

    def haff_energy(self, t, E0):
        return haff_energy(t, E0, self.omega0, self.gamma0)
