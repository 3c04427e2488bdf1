"""One run's measurements beside the theory, as a table for the console.

    python -m analysis report RUN        (reads RUN/analysis.json, analysing the run first if
                                          it has none; --reanalyse forces a fresh analysis)

Columns: quantity [unit] and its name in analysis.json | measured ± s.e. | theory |
deviation in s.e., i.e. (measured − theory)/s.e. | reading, wrapped to 100 columns (--wide: one
line per quantity). The reading says whether a deviation agrees, is a known gap of the model it
is compared with (the late shear state beyond zeroth order, shear thinning, the uniform-shear-flow
model's thinning, the cooling state beyond molecular chaos, one gas's seed scatter of γ0), or
would be a fault of the code or the run (PROBLEM); the legend under the table states each rule.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import textwrap
from pathlib import Path

# TODO(issue 22): `report RUN` analyses a run without analysis.json (load_or_analyse); the
# pipeline always has it (tests/test_layers.py PRESENT_READS_A_STAGE)
from analysis.fitting.fits import RESOLVED_SEM
from analysis.present import route_gaps
from analysis.io.entries import is_entry
# the report analyses a run that has no analysis.json yet (load_or_analyse)
from analysis.stages import analyse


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
    "D_perp_measured_viscosity": "σ² per collision", "D_perp_from_decay_rate": "σ² per collision",
    "D_perp_mode_from_stress": "σ² per collision", "mode_inertia": "1",
    "reduced_shear_rate": "1", "viscosity_kinetic_fraction": "1",
    **{f"viscosity_ratio_{model}": "1" for model in ("garzo_dufty", "elastic_enskog",
                                                     "non_newtonian", "non_newtonian_kinetic")},
}
# B: E = B N³/(t − t_e)², so B is energy × time² = T0 · σ² m/T0 = m σ²

# Known gaps of the models the measurements are compared with: key -> (direction, gap). The
# direction is the known sign of (measured − model); a resolved deviation the other way, or in
# a quantity with no known gap, would be a fault of the code or the run: a PROBLEM.
ZEROTH_ORDER = "beyond zeroth order"
SHEAR_THINNING = "shear thinning"
USF_THINS = "USF model thins too much"
MOLECULAR_CHAOS = "beyond molecular chaos"
SEED_SCATTER = "seed scatter"
KNOWN_GAPS = {
    # the late shear state is stronger than the zeroth-order theory (uniform n and T, Enskog's
    # D⊥): A/v̄0, E/T̄ and B above it, T̄ decaying more slowly (docs/physics.md)
    **{key: (+1, ZEROTH_ORDER) for key in ("shear_amplitude_over_v0", "E_over_T", "B",
                                           "shear_amplitude_over_v0_late", "E_over_T_late")},
    **{key: (-1, ZEROTH_ORDER) for key in ("T_decay_rate", "T_decay_rate_from_omega")},
    # the measured shear stress is below the Navier-Stokes (Enskog) one: shear thinning at the
    # late state's reduced shear rate a* ~ 0.2 (docs/hydrodynamics.md)
    "viscosity_ratio_garzo_dufty": (-1, SHEAR_THINNING),
    "viscosity_ratio_elastic_enskog": (-1, SHEAR_THINNING),
    # the Grad/BGK uniform-shear-flow factor thins more than the simulations do, on the whole η
    # most, on its kinetic part less (docs/hydrodynamics.md, "Non-Newtonian USF rheology")
    "viscosity_ratio_non_newtonian": (+1, USF_THINS),
    "viscosity_ratio_non_newtonian_kinetic": (+1, USF_THINS),
    # the homogeneous cooling state cools ~2.5 % slower per collision than (1 − α²)/2 in the
    # stiff limit (velocity correlations beyond molecular chaos, docs/physics.md)
    "gamma0_haff": (-1, MOLECULAR_CHAOS),
}
# γ0's s.e. is that of one gas's fit over τ <= 5, whose records follow one realisation: its
# seed-to-seed scatter is several times larger. Measured (6 seeds each, balanced preset,
# `python -m driver run --out R --N N --seed S --tau-end 6`, fits.fit_exponential_decay over
# τ <= 5): relative scatter 3.4 %, 7.1 %, 2.3 % at N = 100, 200, 400 against fit s.e.s of
# 1.4 %, 0.9 %, 0.7 %; as HAFF_SEED_SCATTER·(400/N)^½ with the mean prefactor 0.03. Within
# RESOLVED_SEM of that scatter a deviation the other way than MOLECULAR_CHAOS reads SEED_SCATTER.
HAFF_SEED_SCATTER = 0.03
HAFF_SCATTER_N = 400

AGREES_TEXT = "agrees"
PROBLEM_TEXT = "PROBLEM"
IMPLAUSIBLE_TEXT = "implausible fit"


def gap_text(gap: str) -> str:
    return f"known gap: {gap}"


GAP_TEXT = gap_text(ZEROTH_ORDER)
CHAOS_TEXT = gap_text(MOLECULAR_CHAOS)
# the legend below the table: each reading and its rule
GAP_REASONS = {
    ZEROTH_ORDER: "the late shear state is stronger than the zeroth-order theory (A/v̄0, E/T̄, "
                  "B above it, T̄ decaying slower; docs/physics.md)",
    SHEAR_THINNING: "η_eff below the Navier–Stokes η (Garzó–Dufty, Enskog) at the late "
                    "state's a* ~ 0.2 (docs/hydrodynamics.md)",
    USF_THINS: "η_eff above the Grad/BGK uniform-shear-flow η: that model thins more than the "
               "gas (docs/hydrodynamics.md)",
    MOLECULAR_CHAOS: "the homogeneous cooling state cools ~2.5 % slower per collision than "
                     "(1 − α²)/2 (docs/physics.md)",
    SEED_SCATTER: f"γ0 faster than (1 − α²)/2 but within {RESOLVED_SEM:g} times one gas's "
                  f"seed scatter, {HAFF_SEED_SCATTER:.0%}·(400/N)^½, which its fit's s.e. "
                  "does not hold",
}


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
    # the measured viscosity (analysis/stages/viscosity.py): η_eff from P_xy over each model's η
    "viscosity_ratio_garzo_dufty": "η_eff/η, Garzó–Dufty",
    "viscosity_ratio_elastic_enskog": "η_eff/η, elastic Enskog",
    "viscosity_ratio_non_newtonian": "η_eff/η, USF (Grad/BGK)",
    "viscosity_ratio_non_newtonian_kinetic": "η_eff/η, USF on the kinetic part",
    "D_perp_measured_viscosity": "D⊥ = η_mode/(m n̄ ω)",
    "D_perp_from_decay_rate": "D⊥ the decay rate reads as, r/(2k0²)",
    "mode_inertia": "inertia F of the k0 mode",
    "D_perp_mode_from_stress": "D⊥,mode = η_mode/(m n̄ F ω)",
    "reduced_shear_rate": "reduced shear rate a*", "viscosity_kinetic_fraction":
        "kinetic share of P_xy",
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


def format_mean_sem(mean, sem) -> str:
    """A mean ± its standard error: the error to two significant digits, the mean to the same
    decimal, a common power of ten below 1e-3 ("2.8329 ± 0.0037", "(3.79 ± 0.12)e-5"); the
    mean alone (3 digits) without an error, "—" without a mean."""
    def finite(x):
        return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)
    if not finite(mean):
        return "—"
    if not finite(sem) or sem == 0:
        return f"{mean:.3g}"
    power = math.floor(math.log10(abs(mean))) if mean and abs(mean) < 1e-3 else 0
    mean, sem = mean / 10**power, sem / 10**power
    decimals = max(0, 1 - math.floor(math.log10(sem)))
    text = f"{mean:.{decimals}f} ± {sem:.{decimals}f}"
    return f"({text})e{power}" if power else text


def deviation_in_sem(item) -> float | None:
    """(value − theory)/sem, None where either is missing or sem is 0.

    When the reference is itself measured (entry has "theory_sem") both errors are combined.
    """
    value, sem, theory = item.get("value"), item.get("sem"), item.get("theory")
    if isinstance(value, str) or value is None or theory is None or sem is None:
        return None
    sem = math.hypot(sem, item.get("theory_sem") or 0.0)
    return (value - theory) / sem if sem > 0 else None


def haff_seed_scatter(item, N) -> float | None:
    """One gas's seed-to-seed scatter of γ0 at N (HAFF_SEED_SCATTER), None without N."""
    theory = item.get("theory") if item else None
    if not N or theory is None:
        return None
    return HAFF_SEED_SCATTER * abs(theory) * math.sqrt(HAFF_SCATTER_N / N)


def implausible_tail_origin(value, sem=None, window_start=None) -> bool:
    """An unresolved tail origin t_e: its s.e. at least its size, or t_e farther from 0 than the
    tail fit's window starts (t − t_e is then not t over the window: t_e and B trade off)."""
    if not isinstance(value, (int, float)) or not math.isfinite(value):
        return False
    unresolved = isinstance(sem, (int, float)) and not sem < abs(value)
    return unresolved or (window_start is not None and abs(value) > window_start)


IMPLAUSIBLE_RULE = ("t_e not resolved: its s.e. at least |t_e|, or |t_e| beyond the start of the "
                    "tail fit's window (t_e and B trade off; B is then the t^-2 tail's)")


def reading(key: str, deviation: float | None, item: dict | None = None,
            N: int | None = None) -> str:
    """What the deviation means: agreement, a known gap of the model, or a PROBLEM (a fault
    of the code or the run). item (the analysis.json entry) and N refine it: γ0's seed
    scatter, an implausible t_e."""
    if key == "t_e" and item is not None and implausible_tail_origin(
            item.get("value"), item.get("sem"), (item.get("window") or [None])[0]):
        return IMPLAUSIBLE_TEXT
    if deviation is None or not math.isfinite(deviation):
        return ""
    if abs(deviation) <= RESOLVED_SEM:
        return AGREES_TEXT
    if key in KNOWN_GAPS:
        direction, gap = KNOWN_GAPS[key]
        if math.copysign(1, deviation) == direction:
            return gap_text(gap)
    if key == "gamma0_haff":
        scatter = haff_seed_scatter(item, N)
        if scatter and abs(item["value"] - item["theory"]) <= RESOLVED_SEM * scatter:
            return gap_text(SEED_SCATTER)
    return PROBLEM_TEXT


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
    N = (result.get("meta") or {}).get("N")
    for key, item in result.items():
        if not is_entry(item):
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
                     f"{deviation:+.1f}" if finite else "—", reading(key, deviation, item, N),
                     key))
    return rows


HEADER = ("quantity", "unit", "measured ± s.e.", "theory", "deviation/s.e.", "reading",
          "name in analysis.json")
# The console layout: at most WIDTH columns, each cell wrapped to its column (the quantity
# column holds the name, its unit in brackets and its analysis.json key); --wide: one line
# per quantity with every column at full width.
WIDTH = 100
NARROW_HEADER = ("quantity [unit], key", "measured ± s.e.", "theory", "dev/se",
                 "reading")
NARROW_WIDTHS = (30, 19, 17, 6, 16)
SEPARATOR = " | "


def _wrapped(text: str, width: int) -> list[str]:
    return textwrap.wrap(text, width, break_long_words=True, break_on_hyphens=False) or [""]


def _narrow_lines(rows) -> list[str]:
    lines = []
    for i, (name, unit, measured, theory, deviation, read, key) in enumerate(rows):
        quantity = _wrapped(f"{name} [{unit}]" if unit else name, NARROW_WIDTHS[0])
        cells = [quantity + _wrapped(key, NARROW_WIDTHS[0])] + [
            _wrapped(text, width) for text, width in
            zip((measured, theory, deviation, read), NARROW_WIDTHS[1:])]
        for j in range(max(len(cell) for cell in cells)):
            lines.append(SEPARATOR.join((cell[j] if j < len(cell) else "").ljust(width)
                                        for cell, width in zip(cells, NARROW_WIDTHS)).rstrip())
    return lines


def _header_lines(widths, header) -> list[str]:
    return [SEPARATOR.join(cell.ljust(width) for cell, width in zip(header, widths)).rstrip(),
            "-+-".join("-" * width for width in widths)]


def legend(width: int | None = WIDTH) -> list[str]:
    """The reading rules, one per line (wrapped to width; None: unwrapped)."""
    rules = [f"'{AGREES_TEXT}': within {RESOLVED_SEM:g} s.e. of the theory",
             *(f"'{gap_text(gap)}': {why}" for gap, why in GAP_REASONS.items()),
             f"'{IMPLAUSIBLE_TEXT}': {IMPLAUSIBLE_RULE}",
             f"'{PROBLEM_TEXT}': more than {RESOLVED_SEM:g} s.e. off with no known gap in that "
             "direction: a fault of the code or the run"]
    lines = ["reading (a known gap is the model's, not the run's fault):"]
    for rule in rules:
        lines += textwrap.wrap("- " + rule, width, subsequent_indent="  ") if width else \
            ["- " + rule]
    return lines


def format_table(result: dict, wide: bool = False) -> str:
    rows = table_rows(result)
    width = None if wide else WIDTH
    lines = []
    meta = result.get("meta", {})
    if meta:
        lines += _fill(f"run {meta.get('run_dir', '')}: N = {meta.get('N')}, φ = "
                       f"{meta.get('phi')}, α = {meta.get('alpha')}; values at the final dump, "
                       f"τ = {format_number(meta.get('tau_final'))}, unless a window is named",
                       width)
    if meta.get("partial"):
        # analysed with --allow-partial: say so before any number is read
        lines += _fill("PARTIAL DATA (analysed with --allow-partial): "
                       + "; ".join(meta.get("partial_reasons", []) or ["reasons not recorded"])
                       + ". Once the run is complete: --reanalyse", width)
    if wide:
        widths = [max(len(row[i]) for row in [HEADER] + rows) for i in range(len(HEADER))]
        lines += _header_lines(widths, HEADER)
        lines += [SEPARATOR.join(cell.ljust(w) for cell, w in zip(row, widths)).rstrip()
                  for row in rows]
    else:
        lines += _header_lines(NARROW_WIDTHS, NARROW_HEADER)
        lines += _narrow_lines(rows)
    for group, reason in result.get("skipped", {}).items():
        lines += _fill(f"skipped {group}: {reason}", width)
    lines += legend(width)
    return "\n".join(lines)


def _fill(text: str, width: int | None) -> list[str]:
    return textwrap.wrap(text, width, subsequent_indent="  ") if width else [text]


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
    parser.add_argument("--wide", action="store_true",
                        help=f"one line per quantity at full width (default: wrapped to "
                             f"{WIDTH} columns)")
    parser.add_argument("--summary", type=Path, metavar="SUMMARY",
                        help="a summary.json of python -m analysis sweep holding this run's N: "
                             "also read the predictive route (its <key>_rheology) against the "
                             "seed mean, goal and known gaps (analysis/present/route_gaps.py)")
    args = parser.parse_args(argv)
    summary = None
    if args.summary is not None:
        try:
            summary = json.loads(args.summary.read_text())
        except (OSError, ValueError) as error:
            parser.error(f"--summary {args.summary}: not a readable summary.json ({error})")
    result, source = load_or_analyse(args.run_dir, args.reanalyse)
    print(format_table(result, wide=args.wide))
    if summary is not None:
        meta = result.get("meta") or {}
        try:
            route = route_gaps.lines(summary, meta.get("N"), meta.get("phi"), meta.get("alpha"),
                                     source=str(args.summary))
        except ValueError as error:
            parser.error(f"--summary {error}")
        for line in route:
            print(*(_fill(line, None if args.wide else WIDTH)), sep="\n")
    print(source)


if __name__ == "__main__":
    main()
