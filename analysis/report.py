"""Print the measured-versus-theory table of one run (issue 4's "one command").

    python -m analysis.report RUN        (reads RUN/analysis.json, analysing the run first if
                                          it has none; --reanalyse forces a fresh analysis)

Columns: quantity | measured ± sem | theory | deviation in sem, i.e. (measured − theory)/sem.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from analysis import analyse


def _format_number(x) -> str:
    if x is None:
        return "—"
    if isinstance(x, str):
        return x
    if x == 0:
        return "0"
    magnitude = abs(x)
    return f"{x:.4g}" if 1e-3 <= magnitude < 1e5 else f"{x:.3e}"


def deviation_in_sem(item) -> float | None:
    """(value − theory)/sem, None where either is missing or sem is 0.

    When the reference is itself measured (entry has "theory_sem") both errors are combined.
    """
    value, sem, theory = item.get("value"), item.get("sem"), item.get("theory")
    if isinstance(value, str) or value is None or theory is None or sem is None:
        return None
    sem = math.hypot(sem, item.get("theory_sem") or 0.0)
    return (value - theory) / sem if sem > 0 else None


def table_rows(result: dict) -> list[tuple[str, str, str, str]]:
    """(quantity, measured ± sem, theory, deviation) for every entry, in analysis order."""
    rows = []
    for key, item in result.items():
        if not analyse.is_entry(item):
            continue
        measured = _format_number(item["value"])
        if item.get("sem") is not None and not isinstance(item["value"], str):
            measured += f" ± {_format_number(item['sem'])}"
        theory = _format_number(item.get("theory"))
        if item.get("theory_sem"):
            theory += f" ± {_format_number(item['theory_sem'])}"
        if item.get("theory") is not None and item.get("theory_label"):
            theory += f" ({item['theory_label']})"
        if item.get("theory_paper") is not None:
            theory += f"; paper {_format_number(item['theory_paper'])}"
        deviation = deviation_in_sem(item)
        rows.append((key, measured, theory,
                     "—" if deviation is None or not math.isfinite(deviation)
                     else f"{deviation:+.1f}"))
    return rows


def format_table(result: dict) -> str:
    header = ("quantity", "measured ± sem", "theory", "deviation/sem")
    rows = [header] + table_rows(result)
    widths = [max(len(row[i]) for row in rows) for i in range(len(header))]
    lines = []
    meta = result.get("meta", {})
    if meta:
        lines.append(f"run {meta.get('run_dir', '')}: N = {meta.get('N')}, φ = {meta.get('phi')},"
                     f" α = {meta.get('alpha')}, final τ = {meta.get('tau_final')}")
    for i, row in enumerate(rows):
        lines.append(" | ".join(cell.ljust(width) for cell, width in zip(row, widths)).rstrip())
        if i == 0:
            lines.append("-+-".join("-" * width for width in widths))
    for group, reason in result.get("skipped", {}).items():
        lines.append(f"skipped {group}: {reason}")
    return "\n".join(lines)


def load_or_analyse(run_dir, reanalyse=False) -> dict:
    path = Path(run_dir) / "analysis.json"
    if reanalyse or not path.is_file():
        analyse.write_analysis(run_dir)
    return json.loads(path.read_text())


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m analysis.report", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run_dir")
    parser.add_argument("--reanalyse", action="store_true",
                        help="analyse the run again even if RUN/analysis.json exists")
    args = parser.parse_args(argv)
    print(format_table(load_or_analyse(args.run_dir, args.reanalyse)))


if __name__ == "__main__":
    main()
