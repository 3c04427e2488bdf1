"""Rheology of uniform shear flow (USF) of inelastic hard disks at finite density: the
non-Newtonian shear viscosity η(a*) and the normal stresses, from a BGK-type model of the
Enskog kinetic stress (docs/hydrodynamics.md, "The non-Newtonian closure").

The model, in the project's own words (the papers' ideas: Montanero, Garzó, Santos & Brey,
J. Fluid Mech. 389, 391 (1999); Santos, Garzó & Dufty, PRE 69, 061303 (2004); Garzó,
arXiv cond-mat/0506013; the elastic BGK solution in Garzó & Santos, "Kinetic Theory of Gases in
Shear Flows", Kluwer 2003). In USF u_x = a y the kinetic pressure tensor P^k (p_k = nT) obeys

    ∂t P^k_ij = −a(δ_ix P^k_yj + δ_jx P^k_yi) − β a p_k(δ_ix δ_jy + δ_iy δ_jx)
                − ν_r (P^k_ij − p_k δ_ij) − ζ P^k_ij + S δ_ij

with ν_r = ν0 ν_r* the relaxation rate of the traceless kinetic stress, β a p_k the collisional
transfer that drives it (both from Garzó–Dufty's η_k* = (1 + β)/ν_r*: transport.
shear_viscosity_pieces), the cooling ζ acting on every component alike (the model's
(ζ/2)∂v·(V f) term) and S the heat that reaches the kinetic energy isotropically: the work of the
collisional stress, S = (2/d) a (−P^c_xy) (the collisional transfer work is redistributed by
collisions; conduction is left out: a uniform flow has none). The collisional stress follows
the kinetic one, P^c_ij − p_c δ_ij = c_t (P^k_ij − p_k δ_ij) − (d/(d+2)) η_b a (δ_ixδ_jy + δ_iyδ_jx),
with c_t and η_b of GD99 (their Navier–Stokes form kept at every a*: an approximation).

Unsteady state, the approximation taken: in temperature-reduced variables P* = P^k/p_k the
cooling ζ drops out exactly (it cools all components alike), and the shear state of the box is
stationary in those variables: its flow decays with v̄0 ∝ T̄^½, so a* = a/ω is constant in time
while T̄ falls. So P* is the *steady* solution of the reduced equations at the local a*, whatever
ζ*: a* and ζ* are independent, the viscous heating does not balance the cooling (it does not
need to), and only the heating it causes relative to p_k shapes P*. With ã = a/ν_r,
ε = (2/d)ã(−P*_xy) (kinetic viscous heating) and σ = c_t ε + (2/d) b ã² (collisional work,
b = (d/(d+2))η_b*ν_r*):

    P*_yy = (1 + σ)/(1 + σ + ε),   P*_xy = −ã(P*_yy + β)/(1 + σ + ε),
    P*_xx = (1 + σ − 2ãP*_xy)/(1 + σ + ε)     (trace d, other diagonal components = P*_yy)

solved for ε by Newton. The total stress P_xy = p_k(1 + c_t)P*_xy − (d/(d+2))η_b a, so
η(a*) = η0[(1 + c_t) h/ν_r* + (d/(d+2))η_b*], h = (P*_yy + β)/(1 + σ + ε); the normal stress
difference P_xx − P_yy = p_k(1 + c_t)(P*_xx − P*_yy) and P_yy − p = p_k(1 + c_t)(P*_yy − 1).

Limits (tests/test_rheology.py): a* → 0: η → Navier–Stokes, Garzó–Dufty's exactly with the
Chapman–Enskog relaxation ν_r* = ν_η* − ζ*/2 (CE's reference, a fixed while T cools), and N1 ∝
a*²; α → 1: ζ* = 0, both references agree, η → Enskog–Gass; φ → 0: β, c_t, b → 0 and the model
is the dilute BGK USF solution η*/η_NS = (1 + ε)⁻², ε(1 + ε)² = 2ã²/d (d = 3: the book's
3γ(1 + 2γ)² = a², ε = 2γ). The "shear-state" reference uses ν_r* = ν_η* (a* stationary, as in
the box): its a* → 0 limit lies below Garzó–Dufty's η by the −ζ*/2 of the kinetic part.
"""
from __future__ import annotations

import numpy as np

from analysis.models import theory, transport
from physics.contracts import DIMENSION, requires_compute

CHAPMAN_ENSKOG = "chapman-enskog"   # ν_r* = ν_η* − ζ*/2: the a* → 0 limit is GD99's η
SHEAR_STATE = "shear-state"         # ν_r* = ν_η*: a* stationary, the flow decays with v̄0
REFERENCES = (CHAPMAN_ENSKOG, SHEAR_STATE)
NEWTON_STEPS = 40
NEWTON_TOLERANCE = 1e-14


def _check_reference(reference):
    if reference not in REFERENCES:
        raise ValueError(f"reference must be one of {REFERENCES}, got {reference!r}")
    return reference


def solve_heating(a_tilde, beta=0.0, follow=0.0, bulk=0.0, d=DIMENSION):
    """ε(ã) of the reduced steady equations (module docstring): the root of
    ε = (2/d)ã²h(ε), h = (P*_yy + β)/(1 + σ + ε), σ = c_t ε + (2/d) b ã²; unique (g' >= 1)."""
    a2 = np.asarray(a_tilde, dtype=float) ** 2
    theory._check_nonnegative("a_tilde", np.abs(np.asarray(a_tilde, dtype=float)))
    beta, follow, bulk = (np.asarray(x, dtype=float) for x in (beta, follow, bulk))
    s0 = 2.0 / d * bulk * a2
    eps = np.zeros(np.broadcast(a2, beta, follow, bulk).shape)
    for _ in range(NEWTON_STEPS):
        one_sigma = 1.0 + s0 + follow * eps
        den = one_sigma + eps
        yy = one_sigma / den
        h = (yy + beta) / den
        dyy = (follow * den - one_sigma * (1.0 + follow)) / den ** 2
        dh = dyy / den - (yy + beta) * (1.0 + follow) / den ** 2
        g = eps - 2.0 / d * a2 * h
        step = g / (1.0 - 2.0 / d * a2 * dh)
        eps = np.maximum(eps - step, 0.0)
        if np.all(np.abs(step) <= NEWTON_TOLERANCE * (1.0 + eps)):
            break
    return eps


def reduced_kinetic_stress(a_tilde, beta=0.0, follow=0.0, bulk=0.0, d=DIMENSION):
    """(P*_xy, P*_xx, P*_yy, ε, σ) of the kinetic stress over p_k at ã = a/ν_r."""
    a = np.asarray(a_tilde, dtype=float)
    eps = solve_heating(a, beta, follow, bulk, d)
    one_sigma = 1.0 + np.asarray(follow) * eps + 2.0 / d * np.asarray(bulk) * a ** 2
    den = one_sigma + eps
    yy = one_sigma / den
    xy = -a * (yy + beta) / den
    xx = (one_sigma - 2.0 * a * xy) / den
    return xy, xx, yy, eps, one_sigma - 1.0


class UniformShearRheology:
    """η(a*) and normal stresses of USF at (φ, α) (module docstring).

    Parameters: alpha, phi (scalars or arrays, broadcast with a*), d, reference
    (CHAPMAN_ENSKOG or SHEAR_STATE). compute(reduced_shear_rate) takes a* = |a|/ω, ω the
    Enskog collision frequency at the local n, T (the a* of hydrodynamics.predictions and of
    analysis/stages/viscosity.py). Results as properties: viscosity_ratio η/η_GD, shear_viscosity_ratio_ns
    η/η_NS of this model, reduced_viscosity η/η0, normal_stress_difference (P_xx − P_yy)/p,
    yy_stress_shift (P_yy − p)/p, relaxation_shear_rate ã, heating ε.
    """

    def __init__(self, alpha, phi, d=DIMENSION, reference=CHAPMAN_ENSKOG):
        theory._check_alpha(alpha)
        theory._check_phi(np.asarray(phi, dtype=float), d)
        self.alpha, self.phi, self.d = alpha, np.asarray(phi, dtype=float), d
        self.reference = _check_reference(reference)
        nu_eta, half_zeta, drive, follow = transport.shear_viscosity_pieces(self.phi, alpha, d)
        self.relaxation = nu_eta - (half_zeta if reference == CHAPMAN_ENSKOG else 0.0)  # ν_r*
        self.beta = drive - 1.0
        self.follow = follow
        self.bulk_part = d / (d + 2.0) * transport.reduced_bulk_viscosity(self.phi, alpha, d)
        self.bulk = self.bulk_part * self.relaxation          # b of the collisional work
        self.eta_ns = (1 + follow) * drive / self.relaxation + self.bulk_part   # η_NS/η0
        self.eta_gd = transport.reduced_shear_viscosity(self.phi, alpha, d)
        # ω/ν0 at T = 1 (both ∝ T^½ at fixed φ): converts a* = a/ω to ã = a/ν_r
        n = theory.number_density(self.phi, 1.0, d)
        nu0 = n / transport.dilute_viscosity(1.0, d=d)
        self.omega_over_nu0 = theory.collision_frequency(self.phi, 1.0, d=d) / nu0
        self.pressure_factor = theory.compressibility_factor(self.phi, alpha, d)   # p/p_k
        self._result = None

    _TABULATED = ("relaxation", "beta", "follow", "bulk_part", "bulk", "eta_ns", "eta_gd",
                  "omega_over_nu0", "pressure_factor")

    def interpolated(self, phi):
        """A copy at packing fractions phi read off this one's φ grid (linear: the solver calls
        it ~10⁵ times, the closed forms cost 0.7 ms a call; with the grid of
        hydrodynamics.RHEOLOGY_TABLE_POINTS the φ-functions are within 1e-7)."""
        phi = np.asarray(phi, dtype=float)
        if self.phi.ndim != 1 or np.min(phi) < self.phi[0] or np.max(phi) > self.phi[-1]:
            raise ValueError(f"local packing fraction {np.min(phi):.4g}..{np.max(phi):.4g} "
                             f"outside the rheology's φ grid")
        out = object.__new__(type(self))
        out.alpha, out.d, out.reference, out.phi, out._result = (
            self.alpha, self.d, self.reference, phi, None)
        for name in self._TABULATED:
            setattr(out, name, np.interp(phi, self.phi, getattr(self, name)))
        return out

    def compute(self, reduced_shear_rate):
        a_star = np.abs(np.asarray(reduced_shear_rate, dtype=float))
        if not np.all(np.isfinite(a_star)):
            raise ValueError("reduced_shear_rate must be finite")
        a_tilde = a_star * self.omega_over_nu0 / self.relaxation
        xy, xx, yy, eps, sigma = reduced_kinetic_stress(a_tilde, self.beta, self.follow,
                                                        self.bulk, self.d)
        den = 1.0 + sigma + eps
        eta = (1 + self.follow) * (yy + self.beta) / den / self.relaxation + self.bulk_part
        self._result = dict(a_tilde=a_tilde, eta=eta, eps=eps,
                            n1=(1 + self.follow) * (xx - yy) / self.pressure_factor,
                            yy=(1 + self.follow) * (yy - 1.0) / self.pressure_factor)
        self._computed = True
        return self

    @property
    @requires_compute
    def relaxation_shear_rate(self):
        return self._result["a_tilde"]

    @property
    @requires_compute
    def heating(self):
        return self._result["eps"]

    @property
    @requires_compute
    def reduced_viscosity(self):
        return self._result["eta"]

    @property
    @requires_compute
    def viscosity_ratio(self):
        """η(a*)/η_GD (Garzó–Dufty's Navier–Stokes η at the same φ, α)."""
        return self._result["eta"] / self.eta_gd

    @property
    @requires_compute
    def shear_viscosity_ratio_ns(self):
        """η(a*)/η(0) of this model (the thinning alone)."""
        return self._result["eta"] / self.eta_ns

    @property
    @requires_compute
    def normal_stress_difference(self):
        return self._result["n1"]

    @property
    @requires_compute
    def yy_stress_shift(self):
        return self._result["yy"]
