"""The HTML pages of the Snakemake report: the sweep summary (summary.json) as a table, and
every run's provenance (settings, plugin fingerprint, package versions from its run.json).

    python -m analysis report-pages --summary results/default/summary.json \
        --runs RUN ... --out results/default/report

writes OUT/summary.html and OUT/provenance.html. Paths are shown relative to the working
directory, so the report reads the same on another machine.
"""

from __future__ import annotations

import argparse
import html
import json
import math
from pathlib import Path

from analysis.present.report import (IMPLAUSIBLE_RULE, format_mean_sem, format_number, format_sem,
                                     implausible_tail_origin)
from analysis.fitting.fits import relative_distance
from driver.plugin import PROJECT_ROOT

SUMMARY_COLUMNS = (
    ("shear_amplitude_over_v0", "A/v̄0"), ("E_over_T", "E/T̄"), ("B", "B"),
    ("dT_dn_ratio", "δT̃/δñ"), ("T_e_fit", "T_e [T0]"), ("t_e", "t_e [σ(m/T0)^½]"),
    ("decay_rate", "decay rate r of T̄ [per collision]"),
    ("collision_rate", "collision rate / Enskog's, τ 1–6"),
    ("cooling_rate", "cooling rate / Haff's, τ 1–6"),
)
NAMES = dict(SUMMARY_COLUMNS)
IMPLAUSIBLE_MARK = " †"      # beside a t_e the fit does not resolve; the note says why


def _mean_sem(entry) -> str:
    if not isinstance(entry, dict) or entry.get("mean") is None:
        return "—"
    mean, sem = entry["mean"], entry.get("sem")
    if isinstance(mean, float) and not math.isfinite(mean):
        return "—"
    shown = f"{mean:.3g}" if isinstance(mean, float) else str(mean)
    return shown + ("" if sem is None else f" ± {format_sem(sem)}")


def _page(title: str, body: str) -> str:
    return ("<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>" + html.escape(title)
            + "</title><style>body{font-family:sans-serif;font-size:14px}"
            "table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:3px 8px;"
            "text-align:right}th{background:#eee}td:first-child{text-align:left}</style>"
            "</head><body>\n<h3>" + html.escape(title) + "</h3>\n" + body + "\n</body></html>\n")


def _table(header, rows) -> str:
    head = "".join(f"<th>{html.escape(str(h))}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in row) + "</tr>\n"
                   for row in rows)
    return f"<table><tr>{head}</tr>\n{body}</table>"


def summary_html(summary: dict, tail_window_starts: dict | None = None) -> str:
    """summary.json as a table: per N the seed means ± s.e. beside the theory, then the fit.
    tail_window_starts: {N: where the runs' tail fit windows start (t)}, for the t_e note."""
    tail_window_starts = tail_window_starts or {}
    header = ["N", "seeds"]
    for _, name in SUMMARY_COLUMNS:
        header.append(name)
        if not name.startswith(("T_e", "t_e")):
            header.append(f"{name} theory")
    rows, implausible = [], []
    for run in summary.get("runs", []):
        row = [run.get("N"), len(run.get("seeds", []))]
        for key, name in SUMMARY_COLUMNS:
            row.append(_mean_sem(run.get(key)))
            if key == "t_e" and implausible_tail_origin(*_mean_and_sem(run.get(key)),
                                                        tail_window_starts.get(run.get("N"))):
                row[-1] += IMPLAUSIBLE_MARK
                implausible.append(f"N = {run.get('N')}: t_e = {row[-1][:-2]}")
            if not name.startswith(("T_e", "t_e")):
                theory = run.get(f"{key}_theory")
                row.append("—" if theory is None else f"{theory:.3g}")
        rows.append(row)
    sweep = summary.get("sweep", {})
    fit = [("exponent of B N³ versus N", _mean_sem(sweep.get("exponent")),
            format_number(sweep.get("exponent_theory"))),
           ("B at the theory's slope 3", _mean_sem(sweep.get("B")),
            f"{format_number(sweep.get('B_theory'))} (paper {format_number(sweep.get('B_paper'))})"),
           ("χ²/dof of the exponent fit",
            f"{format_number(sweep.get('chi2'))}/{sweep.get('dof', '—')}", "—"),
           ("N in the fit", ", ".join(str(n) for n in sweep.get("N_fit", [])), "—")]
    growth = sweep.get("growth") or {}
    for key, name in (("gamma0", "γ0 of z = γ0 − D⊥k², all N"), ("D_perp", "D⊥ of that fit")):
        if key in growth:
            fit.append((name, _mean_sem(growth[key]), format_number(growth.get(f"{key}_theory"))))
    skipped = sweep.get("skipped", {})
    notes = "".join(f"<li>{html.escape(_relative(path))}: {html.escape(str(why))}</li>"
                    for path, why in skipped.items())
    marked = "".join(f"<li>{html.escape(line)}</li>" for line in implausible)
    body = ("<p>Seed means ± one standard error over seeds, at the final τ (the rates over "
            "their early window); theory: the zeroth-order formulas (docs/physics.md).</p>"
            + _table(header, rows)
            + (f"<p>{IMPLAUSIBLE_MARK.strip()} implausible fit: {html.escape(IMPLAUSIBLE_RULE)}."
               f"</p><ul>{marked}</ul>" if marked else "")
            + "<h4>The N-sweep</h4>" + _table(("quantity", "measured", "theory"), fit)
            + stiff_limit_html(summary.get("stiff_limit"))
            + (f"<h4>Left out of fits</h4><ul>{notes}</ul>" if notes else ""))
    return _page("Sweep summary (summary.json)", body)


def _mean_and_sem(entry) -> tuple:
    if not isinstance(entry, dict):
        return None, None
    return entry.get("mean"), entry.get("sem")


def stiff_limit_html(stiff) -> str:
    """summary.json "stiff_limit" as a table: per observable its κ → 0 limit X0, the production
    value, their distance absolute and relative to |X0|, and the verdict ('' without)."""
    if not isinstance(stiff, dict) or not stiff.get("observables"):
        return ""
    rows = []
    for key, obs in stiff["observables"].items():
        relative = relative_distance(obs.get("distance") or {}, obs.get("limit") or {}) \
            if isinstance(obs.get("distance"), dict) else {}
        shown = "—"
        if isinstance(relative.get("mean"), float) and math.isfinite(relative["mean"]):
            shown = f"{100 * relative['mean']:+.2f} ± {100 * relative['sem']:.2f} %"
        rows.append((NAMES.get(key, key), _mean_sem(obs.get("limit")),
                     _mean_sem(obs.get("production")), _mean_sem(obs.get("distance")), shown,
                     obs.get("verdict", "—")))
    production = stiff.get("production") or {}
    grid = ", ".join(f"({format_number(k)}, {n})" for k, n in
                     zip(stiff.get("kappas", []), stiff.get("steps_per_contact", [])))
    return (f"<h4>The stiff limit (N = {stiff.get('N')})</h4><p>Each number at the production "
            f"setting (κ = {format_number(production.get('kappa'))}, n_c = "
            f"{production.get('steps_per_contact')}) against its hard-disk limit κ → 0, from "
            f"the grid (κ, n_c) = {html.escape(grid)} with seeds {stiff.get('seeds')}; "
            f"verdict at tolerance {format_number(stiff.get('tolerance'))} relative "
            "(docs/stiff-limit.md).</p>"
            + _table(("quantity", "limit X0", "production", "distance X_prod − X0",
                      "distance / |X0|", "verdict"), rows))


def _relative(path) -> str:
    """A path relative to the working directory when it lies below it (the report is read on
    other machines)."""
    try:
        return str(Path(path).resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


PROVENANCE_SETTINGS = ("N", "seed", "phi", "alpha", "kappa", "steps_per_contact", "calibrate",
                       "tau_end", "chunk_tau", "skin", "ranks")
PROVENANCE_RESULTS = ("status", "stop_reason", "tau_reached", "steps", "kappa_realised_mean",
                      "wall_seconds_last_session")


def provenance_html(run_dirs) -> str:
    """Every run's provenance from its run.json: settings, plugin fingerprint, versions."""
    runs = []
    for run_dir in run_dirs:
        settings = json.loads((Path(run_dir) / "run.json").read_text())
        runs.append((_relative(run_dir), settings))
    version_names = sorted({name for _, s in runs for name in s.get("versions", {})})
    header = (["run"] + list(PROVENANCE_SETTINGS) + ["plugin sha256 (first 12)"]
              + version_names + list(PROVENANCE_RESULTS))
    rows = []
    for path, s in runs:
        rows.append([path] + [format_number(s.get(k)) if not isinstance(s.get(k), bool)
                              else ("yes" if s[k] else "no") for k in PROVENANCE_SETTINGS]
                    + [(s.get("plugin_sha256") or "—")[:12]]
                    + [s.get("versions", {}).get(name, "—") for name in version_names]
                    + [format_number(s.get(k)) for k in PROVENANCE_RESULTS])
    fingerprints = sorted({s.get("plugin_sha256") or "—" for _, s in runs})
    body = ("<p>From each run's run.json (written by python -m driver run). Every run of one "
            "results folder is made by one plugin build: "
            + html.escape(", ".join(fingerprints)) + ".</p>" + _table(header, rows))
    return _page("Provenance of the runs (run.json)", body)


def tail_window_starts(run_dirs) -> dict:
    """{N: the earliest start (t) of the runs' tail fit windows} from their analysis.json."""
    starts = {}
    for run_dir in run_dirs:
        path = Path(run_dir) / "analysis.json"
        if not path.is_file():
            continue
        window = (json.loads(path.read_text()).get("t_e") or {}).get("window") or [None]
        N = json.loads((Path(run_dir) / "run.json").read_text()).get("N")
        if window[0] is not None:
            starts[N] = min(window[0], starts.get(N, math.inf))
    return starts


def write_pages(summary_path, run_dirs, out_dir) -> tuple[Path, Path]:
    """OUT/summary.html and OUT/provenance.html; returns their paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    summary = json.loads(Path(summary_path).read_text())
    summary_page, provenance_page = out / "summary.html", out / "provenance.html"
    summary_page.write_text(summary_html(summary, tail_window_starts(run_dirs)))
    provenance_page.write_text(provenance_html(run_dirs))
    return summary_page, provenance_page


def closing_note(results) -> str:
    """What the pipeline prints when it succeeds: the headline numbers of summary.json and
    where the figures, the summary and the report are."""
    summary_path = Path(results) / "summary.json"
    lines = ["", f"Done: results in {results}/"]
    if summary_path.is_file():
        summary = json.loads(summary_path.read_text())
        sweep = summary.get("sweep", {})
        exponent = sweep.get("exponent") or {}
        if exponent.get("mean") is not None and math.isfinite(exponent["mean"]):
            lines.append(f"  B N^3 ~ N^({exponent['mean']:.2f} ± {exponent.get('sem') or 0:.2f}) "
                         f"over N = {sweep.get('N_fit')} (theory 3; chi2/dof = "
                         f"{sweep.get('chi2', float('nan')):.3g}/{sweep.get('dof')}"
                         + outside_shear_state(sweep.get("N_fit") or [], summary) + ")")
        runs = summary.get("runs", [])
        several = len({(run.get("phi"), run.get("alpha")) for run in runs}) > 1
        for run in runs:
            line = run_line(run, scene_regimes(summary, run), several)
            if line:
                lines.append(line)
        stiff = stiff_limit_line(summary.get("stiff_limit"), results)
        if stiff:
            lines.append(stiff)
    lines += [
        f"  figures:  {results}/figures/ (fig6_sweep.png; runs/N<N>_seed<seed>/; theory/)",
        f"  summary:  {results}/summary.json (table: {results}/report/summary.html)",
        f"  logs:     {results}/logs/ (each run's progress: logs/simulate/N<N>_seed<seed>.log)",
        f"  report:   bash {main_sh_as_typed()} --report {results}/report.html"
        "  (add the run's --configfile), then open it in a browser",
    ]
    return "\n".join(lines)


def scene_regimes(summary, run) -> dict:
    """The summary's "scenes" entry of this run's (phi, alpha, N): its regime by the theory and
    as measured (analysis/measure/regimes.py via analysis/stages/sweep.py); {} where there is none."""
    for entry in summary.get("scenes") or []:
        if entry.get("N") == run.get("N") and all(
                run.get(k) is None or entry.get(k) == run.get(k) for k in ("phi", "alpha")):
            return entry
    return {}


def outside_shear_state(sizes, summary) -> str:
    """The sizes of the B N^3 fit that the theory puts outside the shear state, whose slope 3
    it is: '' when there are none."""
    by_regime = {}
    for N in sizes:
        expected = scene_regimes(summary, {"N": N}).get("regime_theory")
        if expected not in (None, "shear"):
            by_regime.setdefault(expected, []).append(N)
    if not by_regime:
        return ""
    return ("; slope 3 is the shear state's, and by the theory "
            + ", ".join(f"N = {Ns} are {regime}" for regime, Ns in by_regime.items()))


def run_line(run, regime, several_scenes=False) -> str:
    """One size in the closing note, against the theory of its regime: in the shear state and
    the homogeneous gas A/v0 and E/T beside their theory (A0 = 0, E/T = 1 without flow); where
    the theory expects clusters it has no such values, so none are compared ('' when there is
    nothing to say)."""
    label = f"  N = {run['N']}"
    if several_scenes:
        label = f"  phi = {run.get('phi')}, alpha = {run.get('alpha')}, N = {run['N']}"
    expected, measured = regime.get("regime_theory"), regime.get("regime_measured")
    seen = f"measured: {measured}" if measured else "not classified"
    if expected == "clusters":
        return (f"{label}: clusters expected (theory: k0 <= k*_H), {seen}; "
                "no shear-state comparison")
    parts = []
    for key, name in (("shear_amplitude_over_v0", "A/v0"), ("E_over_T", "E/T")):
        entry, theory = run.get(key) or {}, run.get(f"{key}_theory")
        mean = entry.get("mean")
        if mean is not None and math.isfinite(mean) and theory is not None:
            parts.append(f"{name} = {format_mean_sem(mean, entry.get('sem'))}"
                         f" (theory {theory:.2f})")
    if not parts:
        return ""
    return (f"{label}: " + ", ".join(parts)
            + (f" [{expected} expected (theory), {seen}]" if expected else ""))


def stiff_limit_line(stiff, results) -> str:
    """The stiff-limit stage in one line: how many observables lie within the tolerance of
    their kappa -> 0 limit at the production setting, and where its figure is ('' without)."""
    if not isinstance(stiff, dict) or not stiff.get("observables"):
        return ""
    verdicts = [o.get("verdict") for o in stiff["observables"].values() if isinstance(o, dict)]
    counts = ", ".join(f"{verdicts.count(v)} {v}" for v in dict.fromkeys(verdicts))
    production = stiff.get("production") or {}
    return (f"  stiff limit (N = {stiff.get('N')}, kappa = {production.get('kappa')} against "
            f"kappa -> 0, tolerance {stiff.get('tolerance')}): {counts} "
            f"({results}/figures/stiff_limit.png)")


def main_sh_as_typed() -> str:
    """scripts/main.sh as the user types it here: relative in the project root, else the full
    path (the pipeline runs in the caller's directory, which need not hold scripts/)."""
    if Path.cwd().resolve() == PROJECT_ROOT:
        return "scripts/main.sh"
    return str(PROJECT_ROOT / "scripts" / "main.sh")


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m analysis report-pages",
                                     description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--summary", required=True, metavar="FILE",
                        help="the sweep's summary.json (python -m analysis sweep)")
    parser.add_argument("--runs", nargs="+", required=True, metavar="RUN",
                        help="the run folders of the sweep (each with run.json)")
    parser.add_argument("--out", required=True, metavar="DIR",
                        help="folder for summary.html and provenance.html (created if missing)")
    args = parser.parse_args(argv)
    for path in write_pages(args.summary, args.runs, args.out):
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
