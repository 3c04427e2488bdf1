"""The velocity rescaling as the driver sets it up: the rules, the run's stop rules, and the
settings -> fix ihs/rescale variables of lammps_inputs/in.cooling_gas.

The rescaling itself (λ = v_sim/v_real, real time, τ, the dissipated energy with compensated
sums, the collision-rate model and the factor of each rule) runs inside LAMMPS, in the plugin's
fix ihs/rescale; its formulas live in one place, plugins/rescale_kernels.h. Real quantities:
v = v_sim/λ, E = E_sim/λ², dt = λ·dt_sim; τ is unaffected.

Rules (`RunSettings.rescale`): "omega" (default) holds the measured collision rate, so the
contact fraction κ = t_c·ω_sim is constant in every state; "energy" holds the kinetic energy
(in the shear state E ≈ 4 T̄, so it halves κ there); "none" does not rescale (tests).
"""

from __future__ import annotations

import math

RESCALE_RULES = ("omega", "energy", "none")

# The realised-κ summary skips the start (few collisions, noisy).
KAPPA_MEAN_FROM_TAU = 1.0
# A gas whose collisions per unit sqrt(E)·time (smoothed over ~2 collisions per particle) fell
# below 1/100 of the Maxwell gas's has stopped colliding: its energy sits in a flow that
# carries no collisions. Going on would cost steps without bound; the run ends there and says
# why. (The shear state lowers the ratio by ~2.5 only. The N = 100 "stalls" once seen after
# τ ≈ 750 were the total momentum's round-off growing against v̄0, removed at each rescale now;
# the guard stays for gases that do stop colliding.)
STALL_RATIO = 0.01

# fix ihs/rescale's global vector f_rescale[1..] (plugins/fix_ihs_rescale.h, in that order)
FIX_VECTOR = ("tau", "t", "lambda", "log_lambda", "collisions", "dissipated", "E", "kappa",
              "kappa_realised_mean", "chunks", "finished", "rows", "E_sim", "rate_ratio",
              "dump_index", "record_index")
# its rows, one per chunk end (f_rescale[i][j])
FIX_COLUMNS = ("step", "t", "collisions", "omega", "E", "log_lambda", "kappa", "dissipated")
# f_rescale[11]: why the run ended
FINISHED = {0: None, 1: "tau_end", 2: "stalled", 3: "t_end", 4: "E_end"}


def _number(x) -> str:
    return "none" if x is None else repr(float(x))


def fix_variables(settings) -> dict:
    """The -var values of in.cooling_gas that set up fix ihs/rescale for `settings` (a
    driver.settings.RunSettings)."""
    s = settings
    dumps = " ".join([str(len(s.dump_tau))] + [repr(float(x)) for x in s.dump_tau])
    return {"rule": s.rescale, "omega_ref": _number(s.omega_ref), "T_ref": _number(s.T_ref),
            # the gas starts at T0: Enskog's rate there is the first estimate of the measured one
            "rate0": _number(s.omega0 / math.sqrt(s.T0)),
            "smoothing_tau": _number(s.smoothing_tau),
            "record_first": _number(s.record_tau_first),
            "records_per_decade": str(int(s.records_per_decade)),
            "record_spacing": _number(s.chunk_tau),
            "tau_end": _number(s.tau_end), "t_end": _number(s.t_end), "E_end": _number(s.E_end),
            "stall_ratio": _number(STALL_RATIO), "kappa_from_tau": _number(KAPPA_MEAN_FROM_TAU),
            "dump_tau": dumps}
