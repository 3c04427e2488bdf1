"""Granular Navier–Stokes hydrodynamics of the shear state, solved in 1D (docs/physics.md §6).

Fields n(y), u_x(y), u_y(y), T(y) on the periodic interval [0, L), L the box side, with the
local transport coefficients of analysis/models/transport.py (Garzó–Dufty revised Enskog by default):

    ∂t n  = −∂y(n u_y)
    ∂t jx = −∂y(jx u_y − η ∂y u_x)                              jx = n u_x
    ∂t jy = −∂y(jy u_y + p − η_l ∂y u_y)                        jy = n u_y, η_l = 2(1 − 1/d)η + η_b
    ∂t w  = −∂y(w u_y − κ ∂y T − μ ∂y n) + η(∂y u_x)² + η_l(∂y u_y)² − p ∂y u_y − ζ w
                                                                 w = (d/2) n T

The stress closure (Scene.closure): "navier-stokes" as above, or "rheology": the shear stress
−η(a*)∂yu_x with the non-Newtonian η of uniform shear flow at the local a* = |∂yu_x|/ω
(analysis/models/rheology.py), the same η in the viscous heating, and P_yy = p + (P_yy − p)(a*) in place
of p in the y-momentum flux and the −P_yy ∂yu_y work (the normal stress the 1D geometry feels;
P_xx enters no 1D equation). The longitudinal viscosity and the heat flux stay at Navier–Stokes
order (u_y and ∂yT are small); `--ablation` switches the rheology's terms one by one.

Scaling (the ten decades of cooling): the equations of hard spheres have no energy scale, so
velocities are carried in units of the current v̄0 and T in units of T̄ = spatial mean of T(y),
exactly as the MD rescales its velocities; time is s, the Enskog collision count at (n̄, T̄):
ds = ω̄ dt, ω̄ = ω(φ̄, T̄). The scaled system keeps ⟨T⟩ = 1 and carries ln T̄(s), the collisions
per particle the particles would count, τ(s) (dτ/ds = ⟨n ω(n, T)⟩/(n̄ ω̄), local Enskog rates),
and the real time t(s) (dt/ds = 1/ω̄, T0 = 1 at s = 0), so every observable is read against the
same τ and t the MD reports.

Discretisation: pseudo-spectral in y (M points, derivatives by FFT, 2/3-rule filter of the
state after each step; the transforms batched over the fields, by planned pyfftw objects,
analysis/measure/fourier.py LineFFT, or numpy.fft with Scene(fft_backend="numpy")), fluxes in conservative form, so the means of n, jx, jy change only by
round-off; classical RK4 in s with a step from the explicit stability bound of the diffusion
and sound terms (cfl factor, checked each step against the current fields).

The total momentum is held at zero (its start value): in scaled units a uniform flow is the
k = 0 shear mode and grows as e^{γ0τ} from round-off (the MD's total momentum does exactly that:
docs/hydrodynamics.md).

Start: uniform n̄, T0 = 1, the k0 shear mode u_x = A_init v̄0 cos(k0 y) with the thermal level
A_init = (2/N)^½ (the amplitude of one mode's noise, 2|u_k|/N with |u_k|² = N T/m), plus seeded
noise of relative size N^−½ in every field on the modes up to 4k0. Nothing is fitted to the MD.

    python -m analysis hydro --N 400 [--phi 0.4 --alpha 0.85 --tau-end 1000]
"""
from __future__ import annotations

import argparse
import math
from dataclasses import dataclass, field

import numpy as np

from analysis.fitting import fits, shear_fits
from analysis.measure import fourier
from analysis.models import rheology, theory, transport
from analysis.measure.windows import TAU_FIT_MIN
from physics.contracts import DIMENSION   # disks

POINTS_PER_SIGMA = 0.9      # grid points per σ: M = 26 at N = 400 (L = 28.0), converged to 1e-7
CFL = 0.7                   # fraction of the RK4 stability bound used per step
RECORD_DTAU = 1.0           # records of the scalars every Δτ (collisions per particle)
TAU_END = 1000.0            # the command line's default end (benchmarks/bench_hydro_fft.py too)
TAIL_TAU_MIN = TAU_FIT_MIN  # the late window of the MD analysis (τ >= 200)
NOISE_MODES = 4             # seeded noise on k0 … 4k0
RK4_DIFFUSION_BOUND = 2.78  # |λΔs| on the negative real axis inside RK4's stability region
RK4_IMAGINARY_BOUND = 2.8   # |λΔs| on the imaginary axis (advection, sound)

# The stress closure: Navier–Stokes, or the non-Newtonian USF rheology (analysis/models/rheology.py)
# at the local a* = |∂yu_x|/ω; each closure's summary keys carry its suffix.
NAVIER_STOKES = "navier-stokes"
RHEOLOGY = "rheology"
CLOSURES = (NAVIER_STOKES, RHEOLOGY)
CLOSURE_SUFFIX = {NAVIER_STOKES: "hydro", RHEOLOGY: "rheology"}
# which of the rheology's terms enter (the ablation switches them one by one):
SHEAR_STRESS = "shear-stress"        # η(a*) in the x-momentum flux
VISCOUS_HEATING = "viscous-heating"  # η(a*)(∂yu_x)² in the energy equation
NORMAL_STRESS = "normal-stress"      # P_yy − p in the y-momentum flux and the −P_yy ∂yu_y work
RHEOLOGY_TERMS = (SHEAR_STRESS, VISCOUS_HEATING, NORMAL_STRESS)
RHEOLOGY_TABLE_POINTS = 20001        # φ grid of the rheology's φ-functions (linear reading)


def grid_points(L, points_per_sigma=POINTS_PER_SIGMA):
    """Even number of points for the box side L (at least 16)."""
    return max(16, 2 * int(math.ceil(0.5 * points_per_sigma * L)))


@dataclass
class Scene:
    """The parameters of one 1D solve."""

    N: int
    phi: float
    alpha: float
    model: str = transport.GARZO_DUFTY
    M: int | None = None        # grid points (None: grid_points(L))
    cfl: float = CFL
    seed: int = 0
    initial_amplitude: float | None = None   # A_init/v̄0 (None: (2/N)^½)
    noise: float | None = None               # relative noise (None: N^−½)
    zero_momentum: bool = True               # keep the total momentum at 0 (see step())
    fft_backend: str | None = None           # fourier.BACKENDS (None: fourier.DEFAULT_BACKEND)
    closure: str = NAVIER_STOKES             # CLOSURES
    rheology_reference: str = rheology.CHAPMAN_ENSKOG   # rheology.REFERENCES
    rheology_terms: tuple = RHEOLOGY_TERMS   # the rheology's terms that enter (ablation)

    def __post_init__(self):
        if int(self.N) != self.N or self.N < 2:
            raise ValueError(f"N must be an integer >= 2, got {self.N!r}")
        theory._check_phi(self.phi, DIMENSION)
        theory._check_alpha(self.alpha)
        transport._check_model(self.model)
        self.fft_backend = fourier.check_backend(self.fft_backend)
        if self.closure not in CLOSURES:
            raise ValueError(f"closure must be one of {CLOSURES}, got {self.closure!r}")
        if self.closure == RHEOLOGY and self.model != transport.GARZO_DUFTY:
            raise ValueError(f"closure {RHEOLOGY!r} is built on model {transport.GARZO_DUFTY!r}"
                             f", got model {self.model!r}")
        rheology._check_reference(self.rheology_reference)
        self.rheology_terms = tuple(self.rheology_terms)
        unknown = set(self.rheology_terms) - set(RHEOLOGY_TERMS)
        if unknown:
            raise ValueError(f"rheology_terms must be among {RHEOLOGY_TERMS}, got "
                             f"{sorted(unknown)}")
        if not 0 < self.cfl <= 1:
            raise ValueError(f"cfl must be in (0, 1], got {self.cfl!r}")
        if self.M is not None and (int(self.M) != self.M or self.M < 8 or self.M % 2):
            raise ValueError(f"M (grid points) must be an even integer >= 8, got {self.M!r}")
        self.L = float(theory.box_length(self.N, self.phi))
        self.M = int(self.M or grid_points(self.L))
        self.n_bar = float(theory.number_density(self.phi))
        self.k0 = 2 * np.pi / self.L
        self.omega0 = float(theory.collision_frequency(self.phi, 1.0))   # ω at (n̄, T = 1)
        self.y = np.arange(self.M) * self.L / self.M
        self.ik = 2j * np.pi * np.fft.rfftfreq(self.M, d=self.L / self.M)
        self.keep = np.arange(self.ik.size) <= (self.M // 2) * 2 // 3   # 2/3 rule


class ShearHydrodynamics:
    """The scaled 1D solver for one Scene; `run(tau_end)` returns a HydroHistory."""

    def __init__(self, scene: Scene):
        self.scene = scene
        self.table = transport.CoefficientTable(scene.alpha, scene.model, DIMENSION)
        self.rheology = None
        if scene.closure == RHEOLOGY:   # on the coefficient table's φ range
            self.rheology = rheology.UniformShearRheology(
                scene.alpha, np.linspace(self.table.phi[0], self.table.phi[-1],
                                         RHEOLOGY_TABLE_POINTS), DIMENSION, scene.rheology_reference)

    # ----------------------------------------------------------------- fields and RHS
    def derivative(self, f):
        """∂y of f ((M,) or (fields, M), along the last axis) by FFT."""
        return self._line_fft(f).apply(f, self.scene.ik)

    def _line_fft(self, f):
        s = self.scene
        return fourier.line_fft(s.M, 1 if np.ndim(f) == 1 else len(f), s.fft_backend)

    def coefficients(self, n, T):
        s = self.scene
        return self.table(s.phi * n / s.n_bar, T)

    def initial_state(self):
        """[n, jx, jy, w] (each M) + [ln T̄, τ, t] at s = 0 (T̄ = T0 = 1)."""
        s = self.scene
        rng = np.random.default_rng(s.seed)
        amplitude = math.sqrt(2.0 / s.N) if s.initial_amplitude is None else s.initial_amplitude
        noise = 1.0 / math.sqrt(s.N) if s.noise is None else s.noise
        v0 = math.sqrt(2.0)

        def noisy():
            f = np.zeros(s.M)
            for j in range(1, NOISE_MODES + 1):
                a, b = rng.standard_normal(2)
                f += a * np.cos(j * s.k0 * s.y) + b * np.sin(j * s.k0 * s.y)
            return noise * f / math.sqrt(NOISE_MODES)

        n = s.n_bar * (1 + noisy())
        ux = v0 * (amplitude * np.cos(s.k0 * s.y) + noisy())
        uy = v0 * noisy()
        T = 1 + noisy()
        jx, jy = n * ux, n * uy
        # zero total momentum, as the MD's start
        fields = np.concatenate([n, jx - jx.mean(), jy - jy.mean(), 0.5 * DIMENSION * n * T])
        return self.normalise(np.concatenate([fields, [0.0, 0.0, 0.0]]))

    def split(self, state):
        M = self.scene.M
        n, jx, jy, w = (state[i * M:(i + 1) * M] for i in range(4))
        return n, jx, jy, w, state[4 * M:]

    def primitive(self, state):
        n, jx, jy, w, _ = self.split(state)
        return n, jx / n, jy / n, 2.0 * w / (DIMENSION * n)

    def normalise(self, state):
        """Rescale to ⟨T⟩ = 1 (as the MD rescales its velocities); ln T̄ takes the factor."""
        n, jx, jy, w, extra = self.split(state)
        T_mean = float(np.mean(2.0 * w / (DIMENSION * n)))
        out = state.copy()
        M = self.scene.M
        out[M:2 * M] /= math.sqrt(T_mean)
        out[2 * M:3 * M] /= math.sqrt(T_mean)
        out[3 * M:4 * M] /= T_mean
        out[4 * M] += math.log(T_mean)
        return out

    def filter(self, state):
        """2/3-rule: zero the top third of each field's modes (means untouched)."""
        M = self.scene.M
        out = state.copy()
        fields = state[:4 * M].reshape(4, M)
        out[:4 * M] = self._line_fft(fields).apply(fields, self.scene.keep).ravel()
        return out

    def time_derivatives(self, n, jx, jy, w):
        """∂t of (n, jx, jy, w) at the scale of the given fields (module docstring), and the
        local Enskog collision frequency."""
        ux, uy, T = jx / n, jy / n, 2.0 * w / (DIMENSION * n)
        phi_local = self.scene.phi * n / self.scene.n_bar
        c, omega_local = self.table.with_collision_frequency(phi_local, T)
        eta_l = 2.0 * (1.0 - 1.0 / DIMENSION) * c.shear_viscosity + c.bulk_viscosity
        dux, duy, dT, dn = self.derivative(np.array([ux, uy, T, n]))     # one batched FFT
        eta_flux, eta_heat, p_yy = self.closure_stress(phi_local, dux, omega_local, c)
        fluxes = self.derivative(np.array([
            jy,
            jx * uy - eta_flux * dux,
            jy * uy + p_yy - eta_l * duy,
            w * uy - c.thermal_conductivity * dT - c.mu * dn]))
        dn_t, djx_t, djy_t = -fluxes[0], -fluxes[1], -fluxes[2]
        dw_t = (-fluxes[3] + eta_heat * dux ** 2 + eta_l * duy ** 2
                - p_yy * duy - c.cooling_rate * w)
        return dn_t, djx_t, djy_t, dw_t, omega_local

    def closure_stress(self, phi_local, dux, omega_local, c):
        """(η in the x-momentum flux, η in the viscous heating, P_yy) of the scene's closure:
        Navier–Stokes (η, η, p), or the USF rheology at the local a* = |∂yu_x|/ω, its terms
        as the scene switches them (the longitudinal viscosity and the heat flux stay at
        Navier–Stokes order: u_y and ∂yT are small in the shear state)."""
        if self.rheology is None:
            return c.shear_viscosity, c.shear_viscosity, c.pressure
        local = self.rheology.interpolated(phi_local).compute(np.abs(dux) / omega_local)
        terms = self.scene.rheology_terms
        eta = c.shear_viscosity * local.viscosity_ratio
        return (eta if SHEAR_STRESS in terms else c.shear_viscosity,
                eta if VISCOUS_HEATING in terms else c.shear_viscosity,
                c.pressure * (1.0 + local.yy_stress_shift) if NORMAL_STRESS in terms
                else c.pressure)

    def rhs(self, state, scaled=True):
        """d/ds of the state, plus d(ln T̄, τ, t)/ds.

        scaled=True: the fields kept at ⟨T⟩ = 1 (the −h w, −h j/2 terms, h = d ln T̄/ds): the
        system whose linearisation is theory.hydrodynamic_matrix. scaled=False: the fields at
        their own scale, with ω̄ = ω(φ̄, ⟨T⟩) (the same flow, as hard spheres have no energy
        scale); the integrator uses this and rescales after each step (normalise), so the means
        of n, jx, jy change by round-off only."""
        s = self.scene
        n, jx, jy, w, extra = self.split(state)
        T = 2.0 * w / (DIMENSION * n)
        T_mean = float(np.mean(T))
        omega_bar = s.omega0 * math.sqrt(T_mean)
        dn_t, djx_t, djy_t, dw_t, omega_local = self.time_derivatives(n, jx, jy, w)
        dn_s, djx_s, djy_s, dw_s = (x / omega_bar for x in (dn_t, djx_t, djy_t, dw_t))
        dtau = float(np.mean(n * omega_local)) / (s.n_bar * omega_bar)
        dt = math.exp(-0.5 * extra[0]) / omega_bar      # real T̄ = exp(ln T̄)·⟨T⟩
        if not scaled:
            return np.concatenate([dn_s, djx_s, djy_s, dw_s, [0.0, dtau, dt]])
        dT_s = (2.0 * dw_s / DIMENSION - T * dn_s) / n
        h = float(np.mean(dT_s)) / T_mean            # d ln T̄/ds
        return np.concatenate([dn_s, djx_s - 0.5 * h * jx, djy_s - 0.5 * h * jy, dw_s - h * w,
                               [h, dtau, dt]])

    def stable_step(self, state):
        """cfl × the RK4 bound from the largest diffusivity and signal speed on the grid."""
        s = self.scene
        n, ux, uy, T = self.primitive(state)
        c = self.coefficients(n, T)
        omega_bar = s.omega0 * math.sqrt(float(np.mean(T)))
        eta_l = 2.0 * (1.0 - 1.0 / DIMENSION) * c.shear_viscosity + c.bulk_viscosity
        diffusivity = np.max(np.maximum.reduce([
            c.shear_viscosity / n, eta_l / n, 2.0 * c.thermal_conductivity / (DIMENSION * n)]))
        k_max = abs(s.ik[s.keep][-1])
        sound = np.max(np.abs(uy) + np.sqrt(2.0 * c.pressure / n + 1e-300) * 2.0)
        rate_diffusion = diffusivity * k_max ** 2 / omega_bar
        rate_signal = sound * k_max / omega_bar
        return s.cfl * min(RK4_DIFFUSION_BOUND / rate_diffusion,
                           RK4_IMAGINARY_BOUND / max(rate_signal, 1e-300))

    def step(self, state, ds):
        k1 = self.rhs(state, scaled=False)
        k2 = self.rhs(state + 0.5 * ds * k1, scaled=False)
        k3 = self.rhs(state + 0.5 * ds * k2, scaled=False)
        k4 = self.rhs(state + ds * k3, scaled=False)
        new = self.normalise(self.filter(state + ds / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)))
        if self.scene.zero_momentum:
            # The start has zero momentum, and the equations keep it so; but a uniform flow is
            # the k = 0 shear mode, which grows against v̄0 as e^{γ0τ} (e^{xτ} in the shear
            # state): round-off of 1e-17 would reach v̄0 by τ ≈ 600 at N = 100. Keep it at 0.
            M = self.scene.M
            new[M:2 * M] -= new[M:2 * M].mean()
            new[2 * M:3 * M] -= new[2 * M:3 * M].mean()
        return new

    # ----------------------------------------------------------------- observables
    def observables(self, state):
        """(E/T̄, A/v̄0, θ) of a scaled state; A, θ from the n-weighted fit of u_x to
        c + a cos k0y + b sin k0y, as the MD fits every particle's v_x
        (shear_fits.fit_shear_state)."""
        s = self.scene
        n, ux, uy, T = self.primitive(state)
        E_over_T = float(np.mean(0.5 * DIMENSION * n * T + 0.5 * n * (ux ** 2 + uy ** 2)) / np.mean(n))
        design = np.column_stack([np.ones(s.M), np.cos(s.k0 * s.y), np.sin(s.k0 * s.y)])
        weight = n / n.mean()
        normal = design.T @ (design * weight[:, None])
        a0, a, b = np.linalg.solve(normal, design.T @ (weight * ux))
        A = math.hypot(a, b)
        theta = math.atan2(-b, a)          # a cos + b sin = A cos(k0 y + θ)
        return E_over_T, A / math.sqrt(2.0 * float(np.mean(T))), theta

    def run(self, tau_end, record_dtau=RECORD_DTAU, progress=None):
        """Integrate from s = 0 until the particles' collision count τ reaches tau_end."""
        theory._check_positive("tau_end", tau_end)
        state = self.initial_state()
        M = self.scene.M
        records = {"tau": [], "t": [], "s": [], "ln_T": [], "E_over_T": [], "A_over_v0": []}

        def record(state, s_now):
            E_T, A_v0, _ = self.observables(state)
            ln_T, tau, t = state[4 * M:]
            for key, value in zip(records, (tau, t, s_now, ln_T, E_T, A_v0)):
                records[key].append(float(value))

        s_now, steps, next_record = 0.0, 0, 0.0
        record(state, s_now)
        next_record += record_dtau
        while state[4 * M + 1] < tau_end:
            ds = self.stable_step(state)
            state = self.step(state, ds)
            s_now += ds
            steps += 1
            if not np.all(np.isfinite(state)):
                raise FloatingPointError(f"the 1D solution left the finite numbers at s = "
                                         f"{s_now:.4g} (N = {self.scene.N}, M = {M}); lower cfl")
            if state[4 * M + 1] >= next_record or state[4 * M + 1] >= tau_end:
                record(state, s_now)
                next_record += record_dtau
                if progress is not None:
                    progress(state[4 * M + 1], tau_end)
        return HydroHistory(scene=self.scene, final_state=state, steps=steps,
                            **{k: np.array(v) for k, v in records.items()}, solver=self)


@dataclass
class HydroHistory:
    """Scalars at every record (τ, t, s, ln T̄, E/T̄, A/v̄0) and the final state."""

    scene: Scene
    final_state: np.ndarray
    steps: int
    tau: np.ndarray
    t: np.ndarray
    s: np.ndarray
    ln_T: np.ndarray
    E_over_T: np.ndarray
    A_over_v0: np.ndarray
    solver: ShearHydrodynamics = field(repr=False)

    @property
    def T_bar(self):
        return np.exp(self.ln_T)

    @property
    def E(self):
        """Real kinetic energy per particle, flow included (T0 = 1)."""
        return self.E_over_T * self.T_bar

    def profiles(self):
        """y, δñ(y) = n/n̄ − 1, δT̃(y) = T/T̄ − 1 and u_x/v̄0 of the final state."""
        n, ux, uy, T = self.solver.primitive(self.final_state)
        return self.scene.y, n / n.mean() - 1.0, T / T.mean() - 1.0, ux / math.sqrt(2.0)


def phase_profiles(history: HydroHistory):
    """The final state against the shear phase ψ = k0y + θ ∈ (−π, π] (θ of the fitted
    A cos(k0y + θ)), sorted by ψ: (ψ, δñ, δT̃, u_x/v̄0). Plotted against the MD's k0y + θ it
    overlays the measured profiles whatever the run's phase (figs 4 and 7)."""
    _, _, theta = history.solver.observables(history.final_state)
    y, dn, dT, u = history.profiles()
    psi = np.angle(np.exp(1j * (history.scene.k0 * y + theta)))
    order = np.argsort(psi)
    return psi[order], dn[order], dT[order], u[order]


def predictions(history: HydroHistory, tau_fit_min=TAIL_TAU_MIN) -> dict:
    """The MD's observables from a solution, read the way analysis/stages/analyse.py reads a run:
    A/v̄0, E/T̄, δñ and δT̃ amplitudes and their ratio at the final τ; the decay rate of T̄(τ) and
    B of E ≃ B N³/(t − t_e)² over τ >= tau_fit_min (fits.fit_temperature_decay, fits.fit_tail).
    Keys "<name>_<suffix>", the suffix of the scene's closure (CLOSURE_SUFFIX)."""
    s = history.scene
    suffix = CLOSURE_SUFFIX[s.closure]
    late = history.tau >= tau_fit_min
    if late.sum() < 3:
        raise ValueError(f"the solution reaches τ = {history.tau[-1]:g}: fewer than 3 records "
                         f"with τ >= {tau_fit_min} for the late fits")
    E_T, A_v0, theta = history.solver.observables(history.final_state)
    decay = fits.fit_temperature_decay(history.tau, history.T_bar, tau_min=tau_fit_min)
    tail = fits.fit_tail(history.t, history.E, s.N, t_min=float(history.t[late].min()))
    y, dn, dT, _ = history.profiles()
    profile = shear_fits.fit_density_temperature_profiles(y, dn, dT, s.k0, theta)
    change = history.E_over_T[late][-1] / history.E_over_T[late][0]
    # reduced shear rate a* = |∂y u_x|/ω(n, T): Navier–Stokes order assumes a* ≪ 1
    n, ux, _, T = history.solver.primitive(history.final_state)
    a_star = np.abs(history.solver.derivative(ux)) / theory.collision_frequency(
        s.phi * n / s.n_bar, T)
    values = {"shear_amplitude_over_v0": A_v0, "E_over_T": E_T,
              "E_over_T_thermal": E_T / float(np.mean(n * T) / np.mean(n)),
              "decay_rate": float(decay.rate.value), "B": float(tail.B.value),
              "t_e": float(tail.t_e.value),
              "dn_amplitude": float(profile.density.amplitude.value),
              "dT_amplitude": float(profile.temperature.amplitude.value),
              "dT_dn_ratio": float(profile.ratio.value),
              "E_over_T_change": float(change), "tau_end": float(history.tau[-1]),
              "reduced_shear_rate_max": float(a_star.max()),
              "reduced_shear_rate_mean": float(a_star.mean())}
    return {f"{key}_{suffix}": value for key, value in values.items()}


def bgk_viscosity_factor(a_tilde, d=DIMENSION):
    """η(ã)/η_NS of a thermostatted steady uniform shear flow in the BGK model, ã = γ̇η/p.

    An estimate of non-Newtonian shear thinning, derived here from the BGK model's second
    moments (relaxation rate ν = p/η; the thermostat ζ keeps T fixed): steady P_yy = νp/(ν+2ζ),
    P_xy = −γ̇P_yy/(ν+2ζ), energy balance ζ = −γ̇P_xy/(dp), so with X = 2ζ/ν:
    X(1 + X)² = 2ã²/d and η(ã)/η_NS = (1 + X)^−2 (= 1 − 4ã²/d + …). Kinetic theory of a dilute
    gas: at φ = 0.4 most of η is collisional transfer, which this does not describe.
    """
    a_tilde = np.asarray(a_tilde, dtype=float)
    theory._check_nonnegative("a_tilde", a_tilde)
    return 1.0 / (1.0 + rheology.solve_heating(a_tilde, d=d)) ** 2   # the dilute limit's cubic


def shear_thinning_estimate(history: HydroHistory) -> tuple[float, float]:
    """(largest ã = |∂yu_x|η/p, the viscous-heating-weighted mean of bgk_viscosity_factor) in
    the final state: how far a non-Newtonian viscosity could move it (an estimate, not used)."""
    solver = history.solver
    n, ux, _, T = solver.primitive(history.final_state)
    c = solver.coefficients(n, T)
    rate = np.abs(solver.derivative(ux))
    a_tilde = rate * c.shear_viscosity / c.pressure
    weight = c.shear_viscosity * rate ** 2
    return float(a_tilde.max()), float(np.sum(bgk_viscosity_factor(a_tilde) * weight)
                                       / np.sum(weight))


def solve(N, phi, alpha, tau_end, model=transport.GARZO_DUFTY, M=None, cfl=CFL,
          tau_fit_min=TAIL_TAU_MIN, closure=NAVIER_STOKES, **scene_options) -> dict:
    """predictions() of one scene, plus the solver's D⊥ and grid (the entry for summary.json);
    scene_options: the other Scene fields (rheology_reference, rheology_terms, ...)."""
    scene = Scene(N=N, phi=phi, alpha=alpha, model=model, M=M, cfl=cfl, closure=closure,
                  **scene_options)
    if tau_end < tau_fit_min + 3 * RECORD_DTAU:   # refused before any step is spent
        raise ValueError(f"tau_end = {tau_end:g} leaves fewer than 3 records with τ >= "
                         f"{tau_fit_min:g} for the late fits")
    return solution_entry(ShearHydrodynamics(scene).run(tau_end), tau_fit_min)


def solution_entry(history: HydroHistory, tau_fit_min=TAIL_TAU_MIN) -> dict:
    """solve()'s entry of a solution already run (analysis/stages/hydro_product.py stores both)."""
    s = history.scene
    result = predictions(history, tau_fit_min)
    a_max, factor = shear_thinning_estimate(history)
    suffix = CLOSURE_SUFFIX[s.closure]
    result.update({f"shear_thinning_a_max_{suffix}": a_max,
                   f"bgk_viscosity_factor_{suffix}": factor,
                   "hydro_model": s.model, "hydro_closure": s.closure, "hydro_grid_points": s.M,
                   "hydro_steps": history.steps,
                   "D_perp_hydro": float(transport.D_perp_of_model(s.phi, s.alpha, s.model))})
    return result


ABLATION_ROWS = (   # (label, Scene options): the rheology's terms one by one, then all
    ("Navier–Stokes (Garzó–Dufty)", {"closure": NAVIER_STOKES}),
    ("η(a*) in the x-momentum flux only", {"closure": RHEOLOGY, "rheology_terms": (SHEAR_STRESS,)}),
    ("η(a*) in the viscous heating only", {"closure": RHEOLOGY,
                                           "rheology_terms": (VISCOUS_HEATING,)}),
    ("η(a*) in both", {"closure": RHEOLOGY, "rheology_terms": (SHEAR_STRESS, VISCOUS_HEATING)}),
    ("P_yy − p only", {"closure": RHEOLOGY, "rheology_terms": (NORMAL_STRESS,)}),
    ("rheology, all terms", {"closure": RHEOLOGY}),
    ("rheology, all terms, shear-state reference",
     {"closure": RHEOLOGY, "rheology_reference": rheology.SHEAR_STATE}),
)
ABLATION_COLUMNS = (("A/v̄0", "shear_amplitude_over_v0", ".3f"), ("E/T̄", "E_over_T", ".3f"),
                    ("E/T̄ thermal", "E_over_T_thermal", ".3f"),
                    ("decay rate", "decay_rate", ".4f"), ("B", "B", ".3e"),
                    ("δT̃/δñ", "dT_dn_ratio", "+.2f"), ("a* max", "reduced_shear_rate_max", ".3f"))


def ablation_table(N, phi, alpha, tau_end, **solve_options) -> str:
    """Markdown: one solve per ABLATION_ROWS row, the MD's observables in columns (from α, φ, N
    and the theory alone; `python -m analysis hydro --ablation`)."""
    lines = [f"| N = {N}, φ = {phi:g}, α = {alpha:g}, τ to {tau_end:g} | "
             + " | ".join(name for name, _, _ in ABLATION_COLUMNS) + " |",
             "|---" * (len(ABLATION_COLUMNS) + 1) + "|"]
    for label, options in ABLATION_ROWS:
        result = solve(N, phi, alpha, tau_end, **solve_options, **options)
        suffix = CLOSURE_SUFFIX[options["closure"]]
        lines.append(f"| {label} | " + " | ".join(
            format(result[f"{key}_{suffix}"], fmt) for _, key, fmt in ABLATION_COLUMNS) + " |")
    return "\n".join(lines)


def main(argv=None):
    import time

    parser = argparse.ArgumentParser(
        prog="python -m analysis hydro",
        description=__doc__.split("\n")[0].rstrip(".") + ": per N, the box's shear state "
                    "solved from T0 = 1 to --tau-end (A/v0, E/T, decay rate, B, dn, dT), printed "
                    "as a table beside the zeroth-order theory.")
    parser.add_argument("--N", type=int, nargs="+", default=[400],
                        help="disks of the simulated box; sets its side L at --phi "
                             "(default: %(default)s)")
    parser.add_argument("--phi", type=float, default=theory.REFERENCE_SCENE["phi"],
                        help="area fraction (default: %(default)g)")
    parser.add_argument("--alpha", type=float, default=theory.REFERENCE_SCENE["alpha"],
                        help="coefficient of normal restitution, in (0, 1] "
                             "(default: %(default)g)")
    parser.add_argument("--tau-end", type=float, default=TAU_END,
                        help="solve to this many collisions per particle "
                             "(default: %(default)g)")
    parser.add_argument("--model", choices=transport.MODELS, default=transport.GARZO_DUFTY,
                        help="transport coefficients: Garzó–Dufty's inelastic revised Enskog, "
                             "or elastic Enskog (default: %(default)s)")
    parser.add_argument("--M", type=int, default=None,
                        help="grid points, even, >= 8 (default: ~0.9 per σ of L)")
    parser.add_argument("--cfl", type=float, default=CFL,
                        help="time step as a fraction of the RK4 stability bound "
                             "(default: %(default)g)")
    parser.add_argument("--closure", choices=CLOSURES, default=NAVIER_STOKES,
                        help="the stress: Navier–Stokes, or the non-Newtonian USF rheology at "
                             "the local a* (analysis/models/rheology.py) (default: %(default)s)")
    parser.add_argument("--rheology-reference", choices=rheology.REFERENCES,
                        default=rheology.CHAPMAN_ENSKOG,
                        help="the rheology's relaxation rate: Chapman–Enskog's (a* → 0 is "
                             "Garzó–Dufty's η) or the shear state's (a* stationary) "
                             "(default: %(default)s)")
    parser.add_argument("--ablation", action="store_true",
                        help="instead of the table: for each N, a markdown table of the "
                             "closure's terms switched on one by one")
    args = parser.parse_args(argv)
    try:   # every setting checked before any solve, the error naming it
        for N in args.N:
            Scene(N=N, phi=args.phi, alpha=args.alpha, model=args.model, M=args.M, cfl=args.cfl,
                  closure=args.closure, rheology_reference=args.rheology_reference)
            if args.ablation:
                Scene(N=N, phi=args.phi, alpha=args.alpha, model=args.model, closure=RHEOLOGY)
        theory._check_positive("tau_end", args.tau_end)
    except ValueError as error:
        parser.error(str(error))
    if args.tau_end < TAIL_TAU_MIN + 3 * RECORD_DTAU:
        parser.error(f"--tau-end must exceed the late window's start {TAIL_TAU_MIN:g} "
                     f"(by >= 3 records), got {args.tau_end:g}")
    if args.ablation:
        for N in args.N:
            print(ablation_table(N, args.phi, args.alpha, args.tau_end, M=args.M, cfl=args.cfl))
        return
    suffix = CLOSURE_SUFFIX[args.closure]
    rows = []
    for N in args.N:
        start = time.perf_counter()
        result = solve(N, args.phi, args.alpha, args.tau_end, args.model, args.M, args.cfl,
                       closure=args.closure, rheology_reference=args.rheology_reference)
        result = {k[:-len(suffix)] + "hydro" if k.endswith("_" + suffix) else k: v
                  for k, v in result.items()}      # the table below reads one set of names
        rows.append((N, result, time.perf_counter() - start))
    closure = ("Navier–Stokes" if args.closure == NAVIER_STOKES
               else f"USF rheology ({args.rheology_reference})")
    print(f"1D granular hydrodynamics, {closure} stress ({args.model}), φ = {args.phi}, "
          f"α = {args.alpha}, to τ = {args.tau_end:g}; zeroth-order theory (Enskog D⊥) in "
          f"brackets")
    print(f"{'N':>5} {'A/v0':>14} {'E/T':>14} {'decay rate':>16} {'B':>20} "
          f"{'dn':>7} {'dT':>7} {'dT/dn':>14} {'M':>4} {'steps':>6} {'s':>5}")
    for N, r, seconds in rows:
        A0 = theory.shear_amplitude(N, args.phi, args.alpha)
        ET = theory.energy_over_temperature(N, args.phi, args.alpha)
        rate = theory.temperature_decay_rate(N, args.phi, args.alpha)
        B = theory.tail_amplitude_B(args.phi, args.alpha)
        ratio = -theory.density_temperature_ratio(args.phi, args.alpha)
        print(f"{N:>5} {r['shear_amplitude_over_v0_hydro']:>6.3f} ({A0:5.2f}) "
              f"{r['E_over_T_hydro']:>6.3f} ({ET:5.2f}) "
              f"{r['decay_rate_hydro']:>7.4f} ({rate:6.4f}) "
              f"{r['B_hydro']:>9.3e} ({B:8.2e}) {r['dn_amplitude_hydro']:>+7.3f} "
              f"{r['dT_amplitude_hydro']:>+7.3f} {r['dT_dn_ratio_hydro']:>+6.2f} ({ratio:+5.2f}) "
              f"{r['hydro_grid_points']:>4} {r['hydro_steps']:>6} {seconds:>5.1f}")
    print("E/T̄ with T̄ the thermal energy per particle (density-weighted T) instead of the "
          "spatial mean of T(y): " + ", ".join(
              f"N = {N} {r['E_over_T_thermal_hydro']:.3f}" for N, r, _ in rows))
    print("reduced shear rate a* = |∂y u_x|/ω(n, T), max (mean): " + ", ".join(
        f"N = {N} {r['reduced_shear_rate_max_hydro']:.3f} "
        f"({r['reduced_shear_rate_mean_hydro']:.3f})" for N, r, _ in rows))
    print("BGK estimate of shear thinning, ã = γ̇η/p max, η(ã)/η_NS weighted by the viscous "
          "heating (not used in the solve): " + ", ".join(
              f"N = {N} {r['shear_thinning_a_max_hydro']:.3f}, "
              f"{r['bgk_viscosity_factor_hydro']:.3f}" for N, r, _ in rows))
    if len(rows) >= 2:
        N_all = np.array([N for N, _, _ in rows], dtype=float)
        BN3 = np.array([r["B_hydro"] for _, r, _ in rows]) * N_all ** 3
        print(f"slope of ln(B N³) on ln N over N = {[N for N, _, _ in rows]}: "
              f"{np.polyfit(np.log(N_all), np.log(BN3), 1)[0]:.3f} (zeroth order: 3)")
    # the part of the change that is the model's D⊥ alone: zeroth order at that D⊥
    D_model = float(transport.D_perp_of_model(args.phi, args.alpha, args.model))
    print(f"zeroth order at this model's D⊥ = {D_model:.4f} (uniform n, T; γ0 Maxwellian):")
    for N, _, _ in rows:
        print(f"{N:>5} A0 {theory.shear_amplitude(N, args.phi, args.alpha, D_model):6.3f}  "
              f"E/T {theory.energy_over_temperature(N, args.phi, args.alpha, D_model):6.3f}  "
              f"2x {theory.temperature_decay_rate(N, args.phi, args.alpha, D_model):7.4f}  "
              f"B {theory.tail_amplitude_B(args.phi, args.alpha, D_model):9.3e}")


if __name__ == "__main__":
    main()
