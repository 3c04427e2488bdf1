"""One run's measurements beside the theory, as a table for the console.

    python -m analysis report RUN        (reads RUN/analysis.json, analysing the run first if
                                          it has none; --reanalyse forces a fresh analysis)

Columns: quantity | unit | measured ± s.e. | theory | deviation in s.e., i.e.
(measured − theory)/s.e. | reading | name in analysis.json. The reading says whether a
deviation is the known gap of the late shear state beyond the zeroth-order theory
(docs/physics.md, "Beyond zeroth order") or one that would point at a problem.
"""

from __future__ import annotations

import argparse
import json
import math
import re
from pathlib import Path

from analysis import analyse

# A deviation counts as resolved beyond this many standard errors.
RESOLVED_SEM = 3.0

# Units of the quantities (σ = m = T0 = 1, time unit σ (m/T0)^½, τ = collisions per particle);
# "1" is dimensionless.
UNITS = {
    "shear_flow_axis": "", "shear_amplitude_over_v0": "1", "shear_amplitude": "(T0/m)^½",
    "shear_phase": "rad", "other_shear_amplitude": "(T0/m)^½", "E_over_T": "1",
    "T_bar": "T0", "T_bar_cells": "T0", "E": "T0", "v0": "(T0/m)^½", "dT_dn_ratio": "1",
    "dn_amplitude": "1", "dT_amplitude": "1", "dn_phase_shift": "rad", "dT_phase_shift": "rad",
    "T_e_fit": "T0", "T_decay_rate": "per collision", "T_e_from_omega": "T0",
    "T_decay_rate_from_omega": "per collision", "B": "m σ²",
    "t_e": "σ(m/T0)^½", "gamma0_haff": "1", "E0_haff": "T0",
    "omega0": "per σ(m/T0)^½", "E_over_T_change": "1",
    "shear_amplitude_over_v0_late": "1", "E_over_T_late": "1",
}
# B: E = B N³/(t − t_e)², so B is energy × time² = T0 · σ² m/T0 = m σ²

# The late shear state is stronger than the zeroth-order theory (uniform n and T, Enskog's
# D⊥): A/v̄0, E/T̄ and B above it, T̄ decaying more slowly. The sign is the known direction;
# a resolved deviation the other way would be a problem.
BEYOND_ZEROTH_ORDER = {
    "shear_amplitude_over_v0": +1, "shear_amplitude_over_v0_late": +1,
    "E_over_T": +1, "E_over_T_late": +1, "B": +1,
    "T_decay_rate": -1, "T_decay_rate_from_omega": -1,
    # the measured shear stress is below the Navier-Stokes (Enskog) one: shear thinning at the
    # late state's reduced shear rate a* ~ 0.2 (docs/hydrodynamics.md)
    "viscosity_ratio_garzo_dufty": -1, "viscosity_ratio_elastic_enskog": -1,
}
# The homogeneous cooling state cools ~2.5 % slower per collision than (1 − α²)/2 in the stiff
# limit (the convergence check: 0.975 ± 0.006; velocity correlations beyond molecular chaos).
BEYOND_MOLECULAR_CHAOS = {"gamma0_haff": -1}

GAP_TEXT = "beyond zeroth order (known)"
CHAOS_TEXT = "HCS below (1−α²)/2 (known)"
AGREES_TEXT = "agrees"
PROBLEM_TEXT = "PROBLEM"

# Short names for the console (analysis.json's own labels are longer and carry the window).
NAMES = {
    "shear_flow_axis": "shear flow direction", "shear_amplitude_over_v0": "shear amplitude A/v̄0",
    "shear_amplitude": "shear amplitude A", "shear_phase": "shear phase θ",
    "other_shear_amplitude": "A of the other shear state", "E_over_T": "E/T̄",
    "T_bar": "temperature T̄ (mean of T(r))", "T_bar_cells": "T̄ from cells",
    "E": "energy per particle E", "v0": "thermal speed v̄0",
    "dT_dn_ratio": "δT̃/δñ amplitude ratio", "dn_amplitude": "δñ amplitude",
    "dT_amplitude": "δT̃ amplitude", "dn_phase_shift": "δñ phase shift",
    "dT_phase_shift": "δT̃ phase shift", "T_e_fit": "T_e of T̄ ≃ T_e exp(−rτ)",
    "T_decay_rate": "decay rate r of T̄", "T_e_from_omega": "T_e from ω(t)",
    "T_decay_rate_from_omega": "decay rate r from ω(t)", "B": "tail amplitude B",
    "t_e": "tail origin t_e", "gamma0_haff": "Haff cooling rate γ0", "E0_haff": "Haff E0",
    "omega0": "collision rate ω0 at t = 0", "E_over_T_change": "E/T̄ change, late window",
    "shear_amplitude_over_v0_late": "A/v̄0, late mean", "E_over_T_late": "E/T̄, late mean",
}


def format_number(x) -> str:
    if x is None:
        return "—"
    if isinstance(x, str):
        return x
    if x == 0:
        return "0"
    magnitude = abs(x)
    return f"{x:.4g}" if 1e-3 <= magnitude < 1e5 else f"{x:.3e}"


def format_sem(x) -> str:
    """A standard error to two significant digits."""
    if x is None or x == 0 or not math.isfinite(x):
        return format_number(x)
    return f"{x:.2g}" if 1e-3 <= abs(x) < 1e5 else f"{x:.1e}"


def deviation_in_sem(item) -> float | None:
    """(value − theory)/sem, None where either is missing or sem is 0.

    When the reference is itself measured (entry has "theory_sem") both errors are combined.
    """
    value, sem, theory = item.get("value"), item.get("sem"), item.get("theory")
    if isinstance(value, str) or value is None or theory is None or sem is None:
        return None
    sem = math.hypot(sem, item.get("theory_sem") or 0.0)
    return (value - theory) / sem if sem > 0 else None


def reading(key: str, deviation: float | None) -> str:
    """What the deviation means: a known gap, agreement, or a problem."""
    if deviation is None or not math.isfinite(deviation):
        return ""
    for known, text in ((BEYOND_ZEROTH_ORDER, GAP_TEXT), (BEYOND_MOLECULAR_CHAOS, CHAOS_TEXT)):
        if key in known:
            if abs(deviation) <= RESOLVED_SEM:
                return AGREES_TEXT
            return text if math.copysign(1, deviation) == known[key] else PROBLEM_TEXT
    return AGREES_TEXT if abs(deviation) <= RESOLVED_SEM else PROBLEM_TEXT


def quantity_name(key: str, item: dict) -> str:
    """A short name; else the entry's label without its unit in brackets or the τ of the final
    dump (both have their own place in the table)."""
    if key in NAMES:
        return NAMES[key]
    label = item.get("label") or key
    label = re.sub(r" at τ = [0-9.]+", "", label)
    label = re.sub(r" \((T0|rad|time|σ/time|per collision|per time)\)$", "", label)
    return label


def table_rows(result: dict) -> list[tuple[str, ...]]:
    """(quantity, unit, measured ± sem, theory, deviation, reading, key) for every entry, in
    analysis order."""
    rows = []
    for key, item in result.items():
        if not analyse.is_entry(item):
            continue
        measured = format_number(item["value"])
        if item.get("sem") is not None and not isinstance(item["value"], str):
            measured += f" ± {format_sem(item['sem'])}"
        theory = format_number(item.get("theory"))
        if item.get("theory_sem"):
            theory += f" ± {format_number(item['theory_sem'])}"
        if item.get("theory") is not None and item.get("theory_label"):
            theory += f" ({item['theory_label']})"
        if item.get("theory_paper") is not None:
            theory += f"; paper {format_number(item['theory_paper'])}"
        deviation = deviation_in_sem(item)
        finite = deviation is not None and math.isfinite(deviation)
        rows.append((quantity_name(key, item), UNITS.get(key, ""), measured, theory,
                     f"{deviation:+.1f}" if finite else "—", reading(key, deviation), key))
    return rows


HEADER = ("quantity", "unit", "measured ± s.e.", "theory", "deviation/s.e.", "reading",
          "name in analysis.json")


def format_table(result: dict) -> str:
    rows = [HEADER] + table_rows(result)
    widths = [max(len(row[i]) for row in rows) for i in range(len(HEADER))]
    lines = []
    meta = result.get("meta", {})
    if meta:
        lines.append(f"run {meta.get('run_dir', '')}: N = {meta.get('N')}, φ = {meta.get('phi')},"
                     f" α = {meta.get('alpha')}; values at the final dump, τ = "
                     f"{format_number(meta.get('tau_final'))}, unless a window is named")
    if meta.get("partial"):
        # analysed with --allow-partial: say so before any number is read
        lines.append("PARTIAL DATA (analysed with --allow-partial): "
                     + "; ".join(meta.get("partial_reasons", []) or ["reasons not recorded"])
                     + ". Once the run is complete: --reanalyse")
    for i, row in enumerate(rows):
        lines.append(" | ".join(cell.ljust(width) for cell, width in zip(row, widths)).rstrip())
        if i == 0:
            lines.append("-+-".join("-" * width for width in widths))
    for group, reason in result.get("skipped", {}).items():
        lines.append(f"skipped {group}: {reason}")
    lines.append(f"reading: '{GAP_TEXT}': the late shear state is stronger than the "
                 "zeroth-order theory (A/v̄0, E/T̄, B above it, T̄ decaying slower; "
                 f"docs/physics.md); '{CHAOS_TEXT}': the homogeneous cooling state cools ~2.5 % "
                 "slower per collision (docs/validation.md); "
                 f"'{PROBLEM_TEXT}': more than {RESOLVED_SEM:g} s.e. off with no known cause.")
    return "\n".join(lines)


def load_or_analyse(run_dir, reanalyse=False) -> tuple[dict, str]:
    """RUN/analysis.json (analysing the run first when asked or when it has none) and a line
    saying which it was."""
    path = Path(run_dir) / "analysis.json"
    if reanalyse or not path.is_file():
        analyse.write_analysis(run_dir)
        return json.loads(path.read_text()), f"analysed the run: wrote {path}"
    return json.loads(path.read_text()), f"read {path} (--reanalyse to measure again)"


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m analysis report", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run_dir", metavar="RUN",
                        help="a run folder written by python -m driver run")
    parser.add_argument("--reanalyse", action="store_true",
                        help="analyse the run again even if RUN/analysis.json exists")
    args = parser.parse_args(argv)
    result, source = load_or_analyse(args.run_dir, args.reanalyse)
    print(format_table(result))
    print(source)


if __name__ == "__main__":
    main()
