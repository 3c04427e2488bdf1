"""Navier–Stokes transport coefficients of smooth inelastic hard spheres at finite density.

The revised-Enskog results of Garzó & Dufty, Phys. Rev. E 59, 5895 (1999) ("GD99"), first
Sonine approximation, in d dimensions (d = 2 here: disks), as functions of the local packing
fraction φ, temperature T and restitution α. The contact value χ(φ), its log-derivative, p* and
the dilute viscosity η0 come from analysis/models/theory.py (one source of truth).

Reduced coefficients (GD99 notation; X = X0·X*):
    η0 = (d+2)Γ(d/2)/(8π^{(d−1)/2}) (mT)^½ σ^{1−d},  ν0 = nT/η0,  κ0 = d(d+2)/(2(d−1)) η0/m
    c   = 32(1−α)(1−2α²)/[9 + 24d − α(41 − 8d) + 30α²(1−α)]    (= 2 a2, van Noije & Ernst 1998)
    ζ*  = (d+2)/(4d) χ(1−α²)(1 + 3c/32)                          cooling rate ζ = ν0 ζ*
    ν_η* = 3/(4d) χ(1 − α + 2d/3)(1+α)(1 − c/64)
    η_k* = [1 − 2^{d−2}/(d+2)(1+α)(1−3α)φχ] / (ν_η* − ζ*/2)
    η_b* = 2^{2d+1}/(π(d+2)) φ²χ(1+α)(1 − c/32)                   bulk viscosity η_b = η0 η_b*
    η*  = η_k*[1 + 2^{d−1}/(d+2) φχ(1+α)] + d/(d+2) η_b*
    ν_κ* = (1+α)/d χ[(d−1)/2 + 3(d+8)(1−α)/16 + (4 + 5d − 3(4−d)α) c/1024]
    κ_k* = (d−1)/d {1 + ½(1+p*)c + 3·2^{d−3}/(d+2) φχ(1+α)²[2α − 1 + ((1+α)/2 − 5/(3(1+α)))c]}
           / (ν_κ* − 2ζ*)
    κ*  = κ_k*[1 + 3·2^{d−2}/(d+2) φχ(1+α)] + 2^{2d+1}(d−1)/((d+2)²π) φ²χ(1+α)(1 + 7c/32)
    μ_k* = 2{(1 + g)ζ*κ_k* + (d−1)/(2d) ∂φ(φp*) c
             − (d−1)/d·3·2^{d−2}/(d+2) φχ(1 + g/2)(1+α)[α(1−α) + ¼(4/3 + α(1−α))c]}
           / (2ν_κ* − 3ζ*)                                       (ν_μ* = ν_κ*, GD99)
    μ*  = μ_k*[1 + 3·2^{d−2}/(d+2) φχ(1+α)]                      μ = (Tκ0/n) μ*
with g = d ln χ/d ln φ and p* = 1 + 2^{d−2}(1+α)φχ. Heat flux q = −κ∇T − μ∇n.

Where each line was checked: the d = 3 case of every line against the GD99 implementation of
MFIX (GT_PDE_GD_99, read, not copied); the d-dependence of ζ*, ν_η*, η_k*, η_b*, η*, κ* from
their elastic limit (Enskog–Gass, tests/test_transport.py) and from the dilute d-dimensional
results of Brey, Dufty, Kim & Santos, PRE 58, 4638 (1998). Two small c-terms whose d-dependence
was not found in a source are written with their d = 3 numbers, stated here: the 5/(3(1+α)) in
κ_k* and the 4/3 in μ_k* (at φ = 0.4, α = 0.85, c = −0.055, replacing 5/3 by 1 or 2 moves κ_k*
by −1.3% or +0.7%, replacing 4/3 by 1 or 2 moves μ* by −1.2% or +2.4%).
Also a choice: in μ_k* the d = 3 prefactor 4/5 of the last term is written 3·2^{d−2}(d−1)/
(d(d+2)) (3/8 for disks); the alternative reading 2^{d−1}/(d+2) (1/2 for disks) changes μ* at
φ = 0.4, α = 0.85 by ~15% (μ enters the heat flux at a few per cent of κ∇T in the shear state).

Not included: the first-order cooling-rate correction ζ_U ∇·u of GD99, so ζ = ζ0; in the
shear state ∇·u is small (the flow is along x, varying along y), and theory.py's linearisation
has none either.

The "elastic Enskog" model (ELASTIC_ENSKOG) is theory.py's zeroth-order choice: Gass's α = 1
coefficients, μ = 0, ζ = 2γ0 ω with the Maxwellian cooling rate. It exists so the hydrodynamic
solver can be checked against theory.py's dispersion relations.
"""
from __future__ import annotations

from dataclasses import dataclass
from math import gamma as _gamma_function

import numpy as np

from analysis.models import theory

GARZO_DUFTY = "garzo-dufty"
ELASTIC_ENSKOG = "elastic-enskog"
MODELS = (GARZO_DUFTY, ELASTIC_ENSKOG)


def _check_model(model):
    if model not in MODELS:
        raise ValueError(f"model must be one of {MODELS}, got {model!r}")
    return model


# --------------------------------------------------------------------------------------------
# Dimensionless pieces (functions of φ, α, d only)
# --------------------------------------------------------------------------------------------
def sonine_coefficient(alpha, d=2):
    """c = 2a2 of the homogeneous cooling state, first Sonine (van Noije & Ernst 1998; GD99)."""
    theory._check_alpha(alpha)
    theory._check_d(d)
    a = np.asarray(alpha, dtype=float)
    return 32.0 * (1 - a) * (1 - 2 * a ** 2) / (9 + 24 * d - a * (41 - 8 * d)
                                                + 30 * a ** 2 * (1 - a))


def _pieces(phi, alpha, d):
    theory._check_alpha(alpha)
    chi = theory.contact_value(phi, d)
    g = theory.contact_value_log_derivative(phi, d)
    p = np.asarray(phi, dtype=float)
    a = np.asarray(alpha, dtype=float)
    c = sonine_coefficient(alpha, d)
    p_star = theory.compressibility_factor(phi, alpha, d)
    return p, a, chi, g, c, p_star


def reduced_cooling_rate(phi, alpha, d=2):
    """ζ* = ζ0/ν0 = (d+2)/(4d) χ(1−α²)(1 + 3c/32) (GD99)."""
    p, a, chi, g, c, _ = _pieces(phi, alpha, d)
    return (d + 2) / (4.0 * d) * chi * (1 - a ** 2) * (1 + 3.0 * c / 32.0)


def reduced_bulk_viscosity(phi, alpha, d=2):
    """η_b* = 2^{2d+1}/(π(d+2)) φ²χ(1+α)(1 − c/32) (GD99; Enskog 2^{2d+2}φ²χ/(π(d+2)) at α=1)."""
    p, a, chi, g, c, _ = _pieces(phi, alpha, d)
    return 2.0 ** (2 * d + 1) / (np.pi * (d + 2)) * p ** 2 * chi * (1 + a) * (1 - c / 32.0)


def shear_viscosity_pieces(phi, alpha, d=2):
    """The parts of GD99's η* that the kinetic stress's dynamics is made of (the non-Newtonian
    closure, analysis/models/rheology.py, needs them apart): (ν_η*, ζ*/2, 1 + β, c_t) with
    η_k* = (1 + β)/(ν_η* − ζ*/2), 1 + β = 1 − 2^{d−2}/(d+2)(1+α)(1−3α)φχ (the collisional
    transfer that drives the kinetic stress) and c_t = 2^{d−1}/(d+2) φχ(1+α) (the collisional
    stress that follows it: η* = η_k*(1 + c_t) + d/(d+2) η_b*)."""
    p, a, chi, g, c, _ = _pieces(phi, alpha, d)
    zeta = reduced_cooling_rate(phi, alpha, d)
    nu_eta = 3.0 / (4.0 * d) * chi * (1 - a + 2.0 * d / 3.0) * (1 + a) * (1 - c / 64.0)
    drive = 1 - 2.0 ** (d - 2) / (d + 2) * (1 + a) * (1 - 3 * a) * p * chi
    follow = 2.0 ** (d - 1) / (d + 2) * p * chi * (1 + a)
    return nu_eta, 0.5 * zeta, drive, follow


def reduced_shear_viscosity(phi, alpha, d=2):
    """η* = η_k*[1 + 2^{d−1}/(d+2) φχ(1+α)] + d/(d+2) η_b* (GD99; Gass 1971 at α = 1, d = 2)."""
    nu_eta, half_zeta, drive, follow = shear_viscosity_pieces(phi, alpha, d)
    eta_k = drive / (nu_eta - half_zeta)
    return eta_k * (1 + follow) + d / (d + 2.0) * reduced_bulk_viscosity(phi, alpha, d)


def _nu_conductivity(phi, alpha, d):
    p, a, chi, g, c, _ = _pieces(phi, alpha, d)
    return (1 + a) / d * chi * ((d - 1) / 2.0 + 3.0 * (d + 8) * (1 - a) / 16.0
                                + (4 + 5 * d - 3 * (4 - d) * a) * c / 1024.0)


def _kinetic_conductivity(phi, alpha, d):
    p, a, chi, g, c, p_star = _pieces(phi, alpha, d)
    zeta = reduced_cooling_rate(phi, alpha, d)
    numerator = (1 + 0.5 * (1 + p_star) * c
                 + 3.0 * 2.0 ** (d - 3) / (d + 2) * p * chi * (1 + a) ** 2
                 * (2 * a - 1 + ((1 + a) / 2.0 - 5.0 / (3.0 * (1 + a))) * c))
    return (d - 1.0) / d * numerator / (_nu_conductivity(phi, alpha, d) - 2 * zeta)


def reduced_thermal_conductivity(phi, alpha, d=2):
    """κ* = κ_k*[1 + 3·2^{d−2}/(d+2) φχ(1+α)] + 2^{2d+1}(d−1)/((d+2)²π) φ²χ(1+α)(1 + 7c/32)."""
    p, a, chi, g, c, _ = _pieces(phi, alpha, d)
    return (_kinetic_conductivity(phi, alpha, d)
            * (1 + 3.0 * 2.0 ** (d - 2) / (d + 2) * p * chi * (1 + a))
            + 2.0 ** (2 * d + 1) * (d - 1) / ((d + 2) ** 2 * np.pi) * p ** 2 * chi * (1 + a)
            * (1 + 7.0 * c / 32.0))


def reduced_mu(phi, alpha, d=2):
    """μ* of the heat flux −μ∇n, μ = (Tκ0/n)μ* (GD99, ν_μ* = ν_κ*; 0 at α = 1)."""
    p, a, chi, g, c, p_star = _pieces(phi, alpha, d)
    zeta = reduced_cooling_rate(phi, alpha, d)
    d_phi_p_star = p_star + 2.0 ** (d - 2) * (1 + a) * p * chi * (1 + g)   # ∂φ(φ p*)
    collisional = ((d - 1.0) / d * 3.0 * 2.0 ** (d - 2) / (d + 2) * p * chi * (1 + 0.5 * g)
                   * (1 + a) * (a * (1 - a) + 0.25 * (4.0 / 3.0 + a * (1 - a)) * c))
    mu_k = 2.0 * ((1 + g) * zeta * _kinetic_conductivity(phi, alpha, d)
                  + (d - 1.0) / (2.0 * d) * d_phi_p_star * c - collisional) / (
        2 * _nu_conductivity(phi, alpha, d) - 3 * zeta)
    return mu_k * (1 + 3.0 * 2.0 ** (d - 2) / (d + 2) * p * chi * (1 + a))


# --------------------------------------------------------------------------------------------
# Dimensional coefficients at local (n, T): what the hydrodynamic solver uses
# --------------------------------------------------------------------------------------------
def dilute_viscosity(T, sigma=1.0, mass=1.0, d=2):
    """η0 = (d+2)Γ(d/2)/(8π^{(d−1)/2}) (mT)^½/σ^{d−1}: theory.py's value."""
    return theory._dilute_viscosity(T, sigma, mass, d)


@dataclass(frozen=True)
class Coefficients:
    """Transport coefficients at given (φ, T) arrays (σ = m = 1 units)."""

    pressure: np.ndarray            # p
    shear_viscosity: np.ndarray     # η
    bulk_viscosity: np.ndarray      # η_b
    thermal_conductivity: np.ndarray  # κ (called λ in docs/physics.md §6)
    mu: np.ndarray                  # μ of q = −κ∇T − μ∇n
    cooling_rate: np.ndarray        # ζ (per time): ∂t T = … − ζ T


def coefficients(phi, T, alpha, model=GARZO_DUFTY, d=2):
    """Every coefficient at local packing fraction(s) φ and temperature(s) T (σ = m = 1).

    model GARZO_DUFTY: GD99 at α (module docstring). model ELASTIC_ENSKOG: theory.py's
    zeroth-order choice (Gass's α = 1 coefficients, μ = 0, ζ = 2γ0ω, p with α).
    """
    _check_model(model)
    phi = np.asarray(phi, dtype=float)
    T = np.asarray(T, dtype=float)
    theory._check_nonnegative("T", T)
    n = theory.number_density(phi, 1.0, d)
    p = theory.pressure(n, T, phi, alpha, d)
    if model == ELASTIC_ENSKOG:
        eta = theory.shear_viscosity(phi, T, d=d)
        eta_b = theory.bulk_viscosity(phi, T, d=d)
        conductivity = theory.thermal_conductivity(phi, T, d=d)
        mu = np.zeros_like(eta)
        zeta = 2.0 * theory.gamma0(alpha, d) * theory.collision_frequency(phi, T, d=d)
        return Coefficients(p, eta, eta_b, conductivity, mu, zeta)
    eta0 = dilute_viscosity(T, d=d)
    conductivity0 = d * (d + 2) / (2.0 * (d - 1)) * eta0
    nu0 = n * T / eta0
    return Coefficients(
        pressure=p,
        shear_viscosity=eta0 * reduced_shear_viscosity(phi, alpha, d),
        bulk_viscosity=eta0 * reduced_bulk_viscosity(phi, alpha, d),
        thermal_conductivity=conductivity0 * reduced_thermal_conductivity(phi, alpha, d),
        mu=T * conductivity0 / n * reduced_mu(phi, alpha, d),
        cooling_rate=nu0 * reduced_cooling_rate(phi, alpha, d))


def D_perp_of_model(phi, alpha, model=GARZO_DUFTY, d=2):
    """Scaled kinematic shear viscosity η/(mnω) (per collision, σ²): theory.D_perp at α = 1."""
    c = coefficients(phi, 1.0, alpha, model, d)
    return c.shear_viscosity / (theory.number_density(phi, 1.0, d)
                                * theory.collision_frequency(phi, 1.0, d=d))


def cooling_rate_per_collision(phi, alpha, model=GARZO_DUFTY, d=2):
    """ζ/ω in the homogeneous state: −d ln T/dτ (Haff: 2γ0 = (1−α²)/d for a Maxwellian)."""
    c = coefficients(phi, 1.0, alpha, model, d)
    return c.cooling_rate / theory.collision_frequency(phi, 1.0, d=d)


class CoefficientTable:
    """coefficients(φ, T) at fixed α and model, fast: every coefficient is a function of φ times
    a power of T (p ∝ T; η, η_b, κ, ζ ∝ T^½; μ ∝ T^{3/2}), so the φ-functions are tabulated once
    (at T = 1) and read by cubic Hermite interpolation (slopes from central differences of the
    table). Cubic, not linear, because the solver's linearisation needs ∂p/∂n and ∂ζ/∂n, which a
    piecewise-linear table gets only to O(h). With the default 20001 points over φ ∈
    [phi_min, phi_max] values within 1e-9 and slopes within 1e-7 relative (tests/test_transport.py).
    The hydrodynamic solver evaluates the coefficients ~10⁵ times per solve.
    """

    POWERS = {"pressure": 1.0, "shear_viscosity": 0.5, "bulk_viscosity": 0.5,
              "thermal_conductivity": 0.5, "mu": 1.5, "cooling_rate": 0.5}

    def __init__(self, alpha, model=GARZO_DUFTY, d=2, phi_min=1e-3, phi_max=None,
                 points=20001):
        _check_model(model)
        theory._check_alpha(alpha)
        phi_max = 0.95 * theory.PHI_MAX[d] if phi_max is None else phi_max
        theory._check_phi(phi_min, d)
        theory._check_phi(phi_max, d)
        if not phi_min < phi_max:
            raise ValueError(f"phi_min ({phi_min}) must be below phi_max ({phi_max})")
        if int(points) < 4:
            raise ValueError(f"points must be >= 4, got {points!r}")
        self.alpha, self.model, self.d = alpha, model, d
        self.phi = np.linspace(phi_min, phi_max, int(points))
        self._h = self.phi[1] - self.phi[0]
        at_one = coefficients(self.phi, 1.0, alpha, model, d)
        rows = [getattr(at_one, name) for name in self.POWERS]
        rows.append(theory.collision_frequency(self.phi, 1.0, d=d))
        values = np.array(rows)                                  # (7, points)
        slopes = np.gradient(values, self._h, axis=1, edge_order=2) * self._h
        # per interval the cubic a + b t + c t² + e t³ (t ∈ [0, 1]), stacked for one gather
        v0, v1, m0, m1 = values[:, :-1], values[:, 1:], slopes[:, :-1], slopes[:, 1:]
        self._cubic = np.stack([v0, m0, 3 * (v1 - v0) - 2 * m0 - m1, 2 * (v0 - v1) + m0 + m1],
                               axis=-1).transpose(1, 0, 2).copy()   # (points − 1, 7, 4)

    def _check_range(self, phi):
        lo, hi = float(np.min(phi)), float(np.max(phi))
        if lo < self.phi[0] or hi > self.phi[-1]:
            raise ValueError(f"local packing fraction {lo:.4g}..{hi:.4g} outside the table "
                             f"[{self.phi[0]:.4g}, {self.phi[-1]:.4g}] (clustering towards "
                             f"close packing is outside Navier–Stokes hydrodynamics)")

    def _interpolate(self, phi):
        """All 7 tabulated φ-functions at phi (cubic Hermite), shape (7,) + phi.shape."""
        phi = np.asarray(phi, dtype=float)
        self._check_range(phi)
        x = (phi - self.phi[0]) / self._h
        i = np.clip(x.astype(int), 0, self.phi.size - 2)
        t = x - i
        a = self._cubic[i]                                       # (..., 7, 4)
        out = a[..., 0] + t[..., None] * (a[..., 1] + t[..., None] * (
            a[..., 2] + t[..., None] * a[..., 3]))
        return np.moveaxis(out, -1, 0)

    def __call__(self, phi, T) -> Coefficients:
        return self.with_collision_frequency(phi, T)[0]

    def with_collision_frequency(self, phi, T):
        """(Coefficients, Enskog ω) at (φ, T) from one interpolation."""
        T = np.asarray(T, dtype=float)
        values = self._interpolate(phi)
        sqrt_T = np.sqrt(T)
        factor = {1.0: T, 0.5: sqrt_T, 1.5: T * sqrt_T}
        return Coefficients(**{name: values[j] * factor[power]
                               for j, (name, power) in enumerate(self.POWERS.items())}), \
            values[-1] * sqrt_T

    def collision_frequency(self, phi, T):
        """Enskog ω(φ, T) = 2nσχ(πT/m)^½ (theory.collision_frequency), tabulated alike."""
        return self._interpolate(phi)[-1] * np.sqrt(T)
