"""Velocity rescaling bookkeeping: the cumulative factor λ = v_sim/v_real and the real time.

Hard disks have no energy scale, so multiplying every velocity by s changes nothing but the time
scale. The driver keeps the simulation's collision rate (or energy) near its reference value and
records λ. Real quantities: v = v_sim/λ, E = E_sim/λ², dt = λ·dt_sim; τ is unaffected.

λ grows by ~1e5 over a run and there may be 1e6+ chunks, so everything is carried in a form that
does not lose digits: log λ and the real time are compensated (Neumaier) sums, real energies are
formed as exp(log E_sim − 2 log λ) so they stay finite far below T ~ 1e-20.

Rescaling rules (the factor s applied at a chunk end):
* "omega"  (default): s = ω_ref / ω̂_sim, ω̂_sim = ĉ·sqrt(E_sim) the current collision rate,
  ĉ the measured ratio ω_sim/sqrt(E_sim) smoothed over `smoothing_tau` collisions per particle
  (CollisionRateModel). Keeps the contact fraction κ = t_c·ω_sim, the accuracy parameter,
  constant in every state, including the late shear state where the flow carries most of
  the energy.
* "energy": s = sqrt(T_ref / E_sim) with E_sim the kinetic energy per particle (flow included).
  Exact and noise free, but in the shear state E ≈ 4 T̄, so it halves ω_sim and κ there.
* "none": s = 1 (for tests: the unrescaled soft-disk run).
Any s leaves the hard-disk trajectory unchanged, so the noise of the "omega" rule costs no
accuracy; it only makes κ fluctuate by a few per cent.
"""

from __future__ import annotations

import math

RESCALE_RULES = ("omega", "energy", "none")


class CompensatedSum:
    """Neumaier-compensated running sum (error O(ε) independent of the number of terms)."""

    __slots__ = ("total", "compensation")

    def __init__(self, total: float = 0.0, compensation: float = 0.0):
        self.total = float(total)
        self.compensation = float(compensation)

    def add(self, value: float) -> None:
        t = self.total + value
        if abs(self.total) >= abs(value):
            self.compensation += (self.total - t) + value
        else:
            self.compensation += (value - t) + self.total
        self.total = t

    @property
    def value(self) -> float:
        return self.total + self.compensation

    def state(self) -> list:
        return [self.total, self.compensation]

    @classmethod
    def from_state(cls, state) -> "CompensatedSum":
        return cls(*state)


class RescalingState:
    """Cumulative log λ, real time t and real dissipated energy per particle.

    advance(n_steps, dt_sim, dissipated_sim, N) accounts for one chunk at constant λ;
    rescale(s) records a uniform velocity factor s (v_sim -> s·v_sim, so λ -> s·λ).
    """

    def __init__(self):
        self._log_lambda = CompensatedSum()
        self._time = CompensatedSum()
        self._dissipated = CompensatedSum()

    @property
    def log_lambda(self) -> float:
        return self._log_lambda.value

    @property
    def lambda_(self) -> float:
        """λ = v_sim / v_real (overflows only past 1e308, i.e. T_real ~ 1e-616)."""
        return math.exp(self.log_lambda)

    @property
    def time(self) -> float:
        """Real time t = Σ λ·Δt_sim."""
        return self._time.value

    @property
    def dissipated(self) -> float:
        """Cumulative real energy per particle lost to the dashpots."""
        return self._dissipated.value

    def advance(self, n_steps: int, dt_sim: float, dissipated_sim: float, N: int) -> None:
        log_lam = self.log_lambda
        self._time.add(math.exp(log_lam) * (n_steps * dt_sim))
        # an energy drop can be slightly negative (α = 1: velocity Verlet's bounded spring-energy
        # oscillation, and the rescaling's change of the spring energy in contacts): kept with
        # its sign, in log space for its magnitude (λ grows by ~1e5 over a run)
        if dissipated_sim != 0.0:
            magnitude = math.exp(math.log(abs(dissipated_sim) / N) - 2.0 * log_lam)
            self._dissipated.add(math.copysign(magnitude, dissipated_sim))

    def rescale(self, s: float) -> None:
        if not (s > 0.0 and math.isfinite(s)):
            raise ValueError(f"rescaling factor s must be finite and > 0, got {s!r}")
        self._log_lambda.add(math.log(s))

    def real_energy(self, energy_sim: float) -> float:
        """E_real = E_sim / λ², formed in log space."""
        if energy_sim <= 0.0:
            return 0.0
        return math.exp(math.log(energy_sim) - 2.0 * self.log_lambda)

    def real_velocity_factor(self) -> float:
        """1/λ: multiply a simulation velocity by this to get the real one."""
        return math.exp(-self.log_lambda)

    def real_duration(self, dt_sim: float) -> float:
        return math.exp(self.log_lambda) * dt_sim

    def state(self) -> dict:
        return {"log_lambda": self._log_lambda.state(), "time": self._time.state(),
                "dissipated": self._dissipated.state()}

    @classmethod
    def from_state(cls, state: dict) -> "RescalingState":
        new = cls()
        new._log_lambda = CompensatedSum.from_state(state["log_lambda"])
        new._time = CompensatedSum.from_state(state["time"])
        new._dissipated = CompensatedSum.from_state(state["dissipated"])
        return new


class CollisionRateModel:
    """The simulation collision rate as ω_sim = c·sqrt(E_sim), with c measured and smoothed.

    c = ω/sqrt(E) is invariant under rescaling and does not change as the gas cools; it drifts
    only as the state changes (e.g. when the shear flow takes up energy, ω/sqrt(E) halves).
    Smoothing c rather than ω therefore has no lag bias from the cooling: a smoothed ω lags by
    γ0·smoothing_tau (13% at α = 0.85, smoothing over 2 collisions), a smoothed c does not.

    c is a ratio of exponentially forgotten sums, c = Σ Δτ / Σ sqrt(E)·Δt_sim, forgetting over
    `smoothing_tau` of *expected* collisions per particle. (Weighting each chunk's rate by its
    observed Δτ would bias c upwards when chunks hold only a few collisions.) The prior is
    `ratio` with the weight of smoothing_tau collisions per particle.
    """

    def __init__(self, ratio: float, smoothing_tau: float, sums=None):
        if not ratio > 0.0:
            raise ValueError(f"ratio must be > 0 (omega / sqrt(E)), got {ratio!r}")
        if not smoothing_tau > 0.0:
            raise ValueError(f"smoothing_tau must be > 0 (collisions per particle), "
                             f"got {smoothing_tau!r}")
        self.smoothing_tau = float(smoothing_tau)
        if sums is None:
            sums = (self.smoothing_tau, self.smoothing_tau / ratio)
        self.collision_sum, self.exposure_sum = (float(x) for x in sums)

    @property
    def ratio(self) -> float:
        return self.collision_sum / self.exposure_sum

    def update(self, dtau: float, dt_sim: float, energy_start: float, energy_end: float) -> None:
        """Add one chunk (no rescaling inside it): Δτ collisions per particle in Δt_sim."""
        if dt_sim <= 0.0:
            return
        # mean of sqrt(E) over the chunk, for E decaying exponentially across it
        exposure = 0.5 * (math.sqrt(energy_start) + math.sqrt(energy_end)) * dt_sim
        forget = math.exp(-self.ratio * exposure / self.smoothing_tau)
        self.collision_sum = self.collision_sum * forget + dtau
        self.exposure_sum = self.exposure_sum * forget + exposure

    def omega(self, energy_sim: float) -> float:
        """Predicted current collision rate (per unit sim time)."""
        return self.ratio * math.sqrt(energy_sim)

    def state(self) -> list:
        return [self.collision_sum, self.exposure_sum]


# The omega rule keeps the collision rate, so when nearly all the energy sits in a collective
# flow that hardly collides (a late, strongly sheared small system), it would inflate the sim
# velocities without bound until atoms jump across the box ("Lost atoms", seen at N = 100,
# tau ~ 800). The sim energy is capped here instead: the realised kappa then falls below the
# set one, which the time series shows.
MAX_ENERGY_OVER_T_REF = 50.0


def rescaling_factor(rule: str, *, omega_ref: float, T_ref: float, omega_sim: float,
                     energy_sim: float) -> float:
    """The factor s for the chosen rule (see the module docstring); omega_sim is the predicted
    current collision rate of the simulation."""
    if rule == "omega":
        return min(omega_ref / omega_sim, math.sqrt(MAX_ENERGY_OVER_T_REF * T_ref / energy_sim))
    if rule == "energy":
        return math.sqrt(T_ref / energy_sim)
    if rule == "none":
        return 1.0
    raise ValueError(f"rescale rule must be one of {RESCALE_RULES}, got {rule!r}")
