"""Settings of one freely cooling run: defaults, validation, derived quantities, record spacing.

Every default lives here (the CLI and the workflow read them from `RunSettings`). Validation runs
in __post_init__, before any compute, and names the parameter, its allowed range and why.

Derived (properties): L = box_length(N, phi); ω_ref = Enskog collision frequency at T_ref;
t_c = kappa / ω_ref (so kappa is the contact fraction t_c·ω at T_ref); dt = t_c / n_c. The spring
and the dashpot are the plugin's to derive from (alpha, t_c): run.json reports them from its log.
"""

from __future__ import annotations

import math
from functools import cached_property
from dataclasses import asdict, dataclass, fields

from driver import trade_table
from driver.initial_state import check_packing, max_packing_fraction
from driver.rescaling import RESCALE_RULES
from physics.contracts import DEFAULT_DUMP_FORMAT, DUMP_FORMATS
from physics.gas import box_length, collision_frequency
from physics.units import DIAMETER, T0

MIN_STEPS_PER_CONTACT = 5      # the fewest the trade benchmark measured (the fast preset)
# Measured (README, stiffness convergence at N = 400): the collision rate falls by ~0.7 kappa
# and the cooling rate per collision rises by ~0.6 kappa; at kappa = 0.3 the gas collides 20%
# less often than Enskog. Above 0.1 a soft-disk run is not a hard-disk run at any useful accuracy.
MAX_KAPPA = 0.1
# The lattice start could pack up to pi/4; a run stops at the schema's 0.75. Near close packing
# Enskog's collision rate, from which the rescaling starts, is far off: the realised kappa is
# 1.6x the set value over τ 1–3 at phi = 0.75 and 7.7x at 0.78 (N = 400), settling only later.
MAX_PHI = 0.75
# A head-on collision at relative speed v compresses by at most v t_c / pi; 8 thermal speeds is
# the fastest pair a long run meets. The pair style stops at 0.5 diameters: keep a factor 2.
FAST_PAIR_SPEED = 8.0
MAX_EXPECTED_OVERLAP = 0.25

# The accuracy presets (kappa, n_c, calibrate): the pipeline's `presets` in config.yaml are
# tested equal to these (tests/test_settings.py), and a run by hand gets DEFAULT_PRESET, the
# pipeline's default, so that one run by hand is the pipeline's run.
PRESETS = {
    "fast": {"kappa": 0.02, "steps_per_contact": 5, "calibrate": True},
    "balanced": {"kappa": 0.01, "steps_per_contact": 10, "calibrate": True},
    "precise": {"kappa": 0.005, "steps_per_contact": 10, "calibrate": True},
}
DEFAULT_PRESET = "balanced"
# The presets as accuracy targets (`accuracy: balanced` is `accuracy: 0.01`): each preset's
# setting above meets its target at every scene of the trade table (tests/test_settings.py).
PRESET_TARGETS = {"fast": 0.02, "balanced": 0.01, "precise": 0.005}
# The pipeline's dumps (config.yaml `dump_tau`, tested equal): >= 3 early ones (shear-mode
# growth, τ <= 50) and >= 3 late ones (the T_e fit, τ > 200), what `analysis analyse` needs.
# A run without dump_tau gets those up to its tau_end.
DEFAULT_DUMP_TAU = (1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 300.0, 400.0, 500.0, 600.0)
_DEFAULT = PRESETS[DEFAULT_PRESET]


@dataclass(frozen=True)
class RunSettings:
    N: int = 400
    phi: float = 0.4
    alpha: float = 0.85
    seed: int = 1
    kappa: float = _DEFAULT["kappa"]  # contact fraction t_c·ω at T_ref (IHS limit: kappa -> 0)
    steps_per_contact: int = _DEFAULT["steps_per_contact"]   # n_c = t_c / dt
    T_ref: float = 1.0                # the temperature the rescaling holds the simulation near
    tau_end: float | None = 600.0     # stop at this many collisions per particle ...
    t_end: float | None = None        # ... or at this real time ...
    E_end: float | None = None        # ... or once the real energy per particle is below this
    dump_tau: tuple | None = None     # dump the particles at these τ (None: DEFAULT_DUMP_TAU
                                      # up to tau_end)
    dump_format: str = DEFAULT_DUMP_FORMAT   # "text" or "gz" (physics.contracts.DUMP_FORMATS)
    chunk_tau: float = 0.25           # Δτ between rescalings (and the late record spacing)
    record_tau_first: float = 0.01    # first record after τ = 0; then log spaced ...
    records_per_decade: int = 10      # ... until the spacing reaches chunk_tau
    rescale: str = "omega"            # rule for the rescaling factor (driver/rescaling.py)
    smoothing_tau: float = 2.0        # Δτ over which the measured collision rate is smoothed
    checkpoint_every: int = 200       # chunks between checkpoints
    skin: float = 0.25                # neighbour-list skin (σ)
    calibrate: bool = _DEFAULT["calibrate"]  # the dashpot calibrated to the discrete step
    accuracy: float | None = None     # the target kappa, n_c, calibrate were chosen for
                                      # (accuracy_setting); None: set by hand

    def __post_init__(self):
        if self.dump_tau is None:
            object.__setattr__(self, "dump_tau", default_dump_tau(self.tau_end))
        _validate(self)
        object.__setattr__(self, "dump_tau", tuple(sorted(float(x) for x in self.dump_tau)))

    # --- derived quantities -------------------------------------------------------------------
    @property
    def diameter(self) -> float:
        return DIAMETER

    @property
    def T0(self) -> float:
        return T0

    @cached_property    # hot: read every chunk
    def box_length(self) -> float:
        return float(box_length(self.N, self.phi, DIAMETER))

    @cached_property    # hot: read every chunk
    def omega_ref(self) -> float:
        """Enskog collision frequency at T_ref (per unit sim time)."""
        return float(collision_frequency(self.phi, self.T_ref, DIAMETER))

    @cached_property    # hot: read every chunk
    def omega0(self) -> float:
        """Enskog collision frequency at the initial temperature T0."""
        return float(collision_frequency(self.phi, T0, DIAMETER))

    @cached_property    # hot: read every chunk
    def contact_time(self) -> float:
        return self.kappa / self.omega_ref

    @cached_property    # hot: read every chunk
    def dt(self) -> float:
        return self.contact_time / self.steps_per_contact

    def record_tau(self, index: int) -> float:
        """τ of record `index` (>= 1; record 0 is τ = 0): log spaced from record_tau_first
        until consecutive records are chunk_tau apart, then evenly chunk_tau apart."""
        ratio = 10.0 ** (1.0 / self.records_per_decade)
        # last log-spaced index whose next spacing is still below chunk_tau
        switch = max(0, math.ceil(math.log(self.chunk_tau / (self.record_tau_first * (ratio - 1.0)))
                                  / math.log(ratio)))
        if index - 1 <= switch:
            return self.record_tau_first * ratio ** (index - 1)
        return self.record_tau_first * ratio ** switch + (index - 1 - switch) * self.chunk_tau

    def derived(self) -> dict:
        return {"L": self.box_length, "omega_ref": self.omega_ref, "omega0": self.omega0,
                "contact_time": self.contact_time, "dt": self.dt, "T0": T0, "diameter": DIAMETER,
                "phi_max": max_packing_fraction(self.N)}

    def to_dict(self) -> dict:
        d = asdict(self)
        d["dump_tau"] = list(self.dump_tau)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "RunSettings":
        names = {f.name for f in fields(cls)}
        return cls(**{k: (tuple(v) if k == "dump_tau" else v) for k, v in d.items() if k in names})


def default_dump_tau(tau_end) -> tuple:
    """The pipeline's dumps that a run to tau_end reaches (all of them without a tau_end)."""
    return tuple(x for x in DEFAULT_DUMP_TAU if tau_end is None or x <= tau_end)


def accuracy_target(value, where: str = "accuracy") -> float:
    """A target as given (a number in (0, 1) or a preset name) as a number; else ValueError."""
    if isinstance(value, str):
        if value in PRESET_TARGETS:
            return PRESET_TARGETS[value]
        try:
            value = float(value)
        except ValueError:
            pass
    if not (_is_real(value) and 0.0 < value < 1.0):
        raise ValueError(f"{where} must be a number in (0, 1) (a relative error bound on the "
                         f"collision and cooling rates) or a preset name "
                         f"({', '.join(PRESET_TARGETS)}), got {value!r}")
    return float(value)


def accuracy_setting(value, alpha, phi, where: str = "accuracy") -> tuple[dict, str]:
    """The cheapest {kappa, steps_per_contact, calibrate, accuracy} meeting the target at
    (alpha, phi), from the trade table (driver/trade_table.py), and its note ('' at a measured
    scene)."""
    target = accuracy_target(value, where)
    choice = trade_table.choose(target, alpha, phi, where=where)
    return {**choice.settings(), "accuracy": target}, choice.note


def _is_int(x) -> bool:
    return isinstance(x, int) and not isinstance(x, bool)


def _is_real(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _validate(s: RunSettings) -> None:
    check_packing(s.N, s.phi)
    if s.phi > MAX_PHI:
        raise ValueError(f"phi must be in (0, {MAX_PHI}] for a run (near close packing "
                         f"Enskog's collision rate, from which the rescaling starts, is far off: "
                         f"the realised kappa is 7.7x the set value early on at phi = 0.78), "
                         f"got {s.phi!r}")
    if not (_is_real(s.alpha) and 0.0 < s.alpha <= 1.0):
        raise ValueError(f"alpha must be in (0, 1] (coefficient of normal restitution), "
                         f"got {s.alpha!r}")
    if not (_is_int(s.seed) and s.seed >= 0):
        raise ValueError(f"seed must be an integer >= 0, got {s.seed!r}")
    if not (_is_real(s.kappa) and 0.0 < s.kappa <= MAX_KAPPA):
        raise ValueError(f"kappa must be in (0, {MAX_KAPPA}] (contact time over mean free time; "
                         f"hard disks are kappa -> 0; above {MAX_KAPPA} the collision rate is "
                         f"more than 7% below the hard-disk value), got {s.kappa!r}")
    if not (_is_int(s.steps_per_contact) and s.steps_per_contact >= MIN_STEPS_PER_CONTACT):
        raise ValueError(f"steps_per_contact must be an integer >= {MIN_STEPS_PER_CONTACT} "
                         f"(the fewest whose time-step error is measured: README, speed "
                         f"against accuracy), got {s.steps_per_contact!r}")
    if not (_is_real(s.T_ref) and s.T_ref > 0.0):
        raise ValueError(f"T_ref must be a finite temperature > 0, got {s.T_ref!r}")
    overlap = FAST_PAIR_SPEED * math.sqrt(s.T_ref) * s.contact_time / math.pi / DIAMETER
    if overlap > MAX_EXPECTED_OVERLAP:
        kappa_max = s.kappa * MAX_EXPECTED_OVERLAP / overlap
        raise ValueError(f"kappa = {s.kappa} at phi = {s.phi} gives a contact time "
                         f"{s.contact_time:.3g}: a pair meeting at {FAST_PAIR_SPEED:g} thermal speeds "
                         f"would overlap by {overlap:.2f} diameters (allowed {MAX_EXPECTED_OVERLAP}); "
                         f"at this density the mean free time is long, so kappa must be "
                         f"<= {kappa_max:.3g}")
    for name in ("tau_end", "t_end", "E_end"):
        value = getattr(s, name)
        if value is not None and not (_is_real(value) and value > 0.0):
            raise ValueError(f"{name} must be a finite number > 0 or None, got {value!r}")
    if s.tau_end is None and s.t_end is None and s.E_end is None:
        raise ValueError("give at least one stop criterion: tau_end, t_end or E_end")
    if s.E_end is not None and s.E_end >= T0:
        raise ValueError(f"E_end must be in (0, {T0}) (the initial energy per particle is T0), "
                         f"got {s.E_end!r}")
    if len(set(s.dump_tau)) != len(s.dump_tau):
        raise ValueError(f"dump_tau entries must be distinct (one dump per τ), "
                         f"got {list(s.dump_tau)!r}")
    for x in s.dump_tau:
        if not (_is_real(x) and x >= 0.0):
            raise ValueError(f"dump_tau entries must be finite and >= 0, got {x!r}")
        if s.tau_end is not None and x > s.tau_end:
            raise ValueError(f"dump_tau entries must be in [0, tau_end = {s.tau_end}] "
                             f"(a dump after the end is never written), got {x!r}")
    if not (_is_real(s.chunk_tau) and 0.0 < s.chunk_tau <= 10.0):
        raise ValueError(f"chunk_tau must be in (0, 10] (collisions per particle between "
                         f"rescalings; the gas cools by exp(-2 gamma0 chunk_tau) in between), "
                         f"got {s.chunk_tau!r}")
    if not (_is_real(s.record_tau_first) and 0.0 < s.record_tau_first <= s.chunk_tau):
        raise ValueError(f"record_tau_first must be in (0, chunk_tau = {s.chunk_tau}], "
                         f"got {s.record_tau_first!r}")
    if not (_is_int(s.records_per_decade) and 1 <= s.records_per_decade <= 1000):
        raise ValueError(f"records_per_decade must be an integer in [1, 1000], "
                         f"got {s.records_per_decade!r}")
    if s.dump_format not in DUMP_FORMATS:
        raise ValueError(f"dump_format must be one of {sorted(DUMP_FORMATS)} (gz: the same "
                         f"text, compressed, for large N), got {s.dump_format!r}")
    if s.rescale not in RESCALE_RULES:
        raise ValueError(f"rescale must be one of {RESCALE_RULES}, got {s.rescale!r}")
    if not (_is_real(s.smoothing_tau) and s.smoothing_tau > 0.0):
        raise ValueError(f"smoothing_tau must be > 0 (collisions per particle), "
                         f"got {s.smoothing_tau!r}")
    if not (_is_int(s.checkpoint_every) and s.checkpoint_every >= 1):
        raise ValueError(f"checkpoint_every must be an integer >= 1 (chunks), "
                         f"got {s.checkpoint_every!r}")
    if s.accuracy is not None and not (_is_real(s.accuracy) and 0.0 < s.accuracy < 1.0):
        raise ValueError(f"accuracy must be a number in (0, 1) or None (the target the setting "
                         f"was chosen for; accuracy_target resolves preset names), "
                         f"got {s.accuracy!r}")
    if not isinstance(s.calibrate, bool):
        raise ValueError(f"calibrate must be True or False, got {s.calibrate!r}")
    if not (_is_real(s.skin) and 0.05 <= s.skin <= 2.0):
        raise ValueError(f"skin must be in [0.05, 2] (neighbour skin in sigma), got {s.skin!r}")
