"""Write the generated blocks of README.md and docs/*.md, and the figures they embed, from a
results folder of the project.

    bash scripts/main.sh                                                 # results/default
    .venv/bin/python scripts/render_docs.py --results results/default    # rewrite the blocks
    .venv/bin/python scripts/render_docs.py --check                      # exit 1 if one is stale
    .venv/bin/python scripts/render_docs.py --check --results results/default
                                               # ... or if the folder gives other numbers

A block of a page is what this script writes between

    <!-- generated: NAME from SOURCE by `COMMAND`, DATE -->
    <!-- end generated -->

SOURCE is the results folder as its config names it (`results:` of RESULTS/config.yaml), DATE
the day its numbers last changed. The numbers come from RESULTS/summary.json through a small
extract, docs/data/<name>.json (the summary's keys the blocks show and the sha256 of every
figure they embed), committed beside the pages so that the check runs without the runs; the
figures are copied from RESULTS into docs/figures/. Never edit a block by hand: rerun this.

Another results folder (the paper preset's results/paper, the diagram's results/diagram) gets
blocks by a SOURCES entry naming its extract, its blocks (page, name, renderer: headline and
stiff_limit_table read any summary.json) and its figures, and one empty marker pair per block
in its page; then run this with --results on that folder and commit the extract.
"""

from __future__ import annotations

import argparse
import datetime
import hashlib
import json
import math
import re
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import yaml

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))
DATA = ROOT / "docs" / "data"
FIGURES = ROOT / "docs" / "figures"
COMMAND = ".venv/bin/python scripts/render_docs.py --results {source}"
BLOCK = re.compile(r"<!-- generated: (?P<name>[\w-]+) from (?P<source>\S+) by `(?P<command>[^`]+)`"
                   r", (?P<date>\d{4}-\d{2}-\d{2}) -->\n(?P<body>.*?)<!-- end generated -->\n",
                   re.DOTALL)
# the per-N numbers of the headline table: (summary.json key, column title)
HEADLINE = (("shear_amplitude_over_v0", "A/v̄0"), ("E_over_T", "E/T̄"), ("B", "B"),
            ("dT_dn_ratio", "δT̃/δñ"), ("decay_rate", "decay rate of T̄ per collision"))
SWEEP_KEYS = ("exponent", "exponent_theory", "chi2", "dof", "N_fit", "note")


class DocsError(Exception):
    """A user error: one line naming the file or option and what is wrong."""


# ---------------------------------------------------------------- numbers as the pages show them

def finite(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def plus_minus(entry) -> str:
    """A seed mean ± its standard error as every page and the closing note show it
    (analysis.present.report.format_mean_sem)."""
    from analysis.present.report import format_mean_sem
    return format_mean_sem((entry or {}).get("mean"), (entry or {}).get("sem"))


def number(x) -> str:
    """A theory value to three significant digits (1.27e-5, not 1.27e-05)."""
    return re.sub(r"e([+-])0*(\d)", lambda m: "e" + m.group(1).replace("+", "") + m.group(2),
                  f"{x:.3g}") if finite(x) else "—"


def seeds_text(seeds) -> str:
    seeds = list(seeds)
    if len(seeds) > 2 and seeds == list(range(seeds[0], seeds[-1] + 1)):
        return f"{seeds[0]}–{seeds[-1]}"
    return ", ".join(str(s) for s in seeds)


# ---------------------------------------------------------------- the blocks

def headline(summary: dict) -> str:
    """The default job's numbers: per N the seed means ± s.e. beside the zeroth-order theory,
    the B·N³ fit and the stiff-limit verdicts."""
    lines = ["| N | seeds | " + " | ".join(f"{title} (theory)" for _, title in HEADLINE) + " |",
             "|---" * (len(HEADLINE) + 2) + "|"]
    for run in summary["runs"]:
        cells = [str(run["N"]), seeds_text(run["seeds"])]
        for key, _ in HEADLINE:
            cells.append(f"{plus_minus(run.get(key))} ({number(run.get(key + '_theory'))})")
        lines.append("| " + " | ".join(cells) + " |")
    sweep = summary.get("sweep") or {}
    exponent = sweep.get("exponent") or {}
    lines.append("")
    if finite(exponent.get("mean")):
        lines.append(f"- B·N³ ∝ N^ν over N = {', '.join(str(n) for n in sweep.get('N_fit', []))}: "
                     f"ν = {plus_minus(exponent)} (theory {number(sweep.get('exponent_theory'))}), "
                     f"χ²/dof = {number(sweep.get('chi2'))}/{sweep.get('dof')}.")
    else:
        lines.append(f"- B·N³ ∝ N^ν: not fitted ({sweep.get('note', 'no note')}).")
    stiff = summary.get("stiff_limit")
    if stiff:
        verdicts = [o.get("verdict") for o in stiff["observables"].values()]
        counts = ", ".join(f"{verdicts.count(v)} {v}" for v in dict.fromkeys(verdicts))
        kappas = ", ".join(f"{k:g}" for k in stiff["kappas"])
        lines.append(f"- stiff limit at N = {stiff['N']} (κ = {kappas}; seeds "
                     f"{seeds_text(stiff['seeds'])}; tolerance {stiff['tolerance']:g}, "
                     f"relative): {counts} of {len(verdicts)} numbers.")
    return "\n".join(lines) + "\n"


def stiff_limit_table(summary: dict) -> str:
    """`python -m analysis stiff-limit --table` of the summary, as that command prints it."""
    from analysis.stages.stiff_limit import _nan_for_null, format_table

    return "```\n" + format_table(_nan_for_null(summary["stiff_limit"])) + "\n```\n"


def figure_block(*names_and_captions: tuple[str, str], prefix: str) -> Callable[[dict], str]:
    """Image links to docs/figures/NAME with their captions (the figures the extract hashes)."""
    def render(summary: dict) -> str:
        return "".join(f"![{caption}]({prefix}{name})\n" for name, caption in names_and_captions)
    return render


@dataclass(frozen=True)
class Block:
    page: str                           # relative to the project root
    name: str
    render: Callable[[dict], str]       # the extract's summary -> the block's body


# ---------------------------------------------------------------- the paper preset's blocks

ROUTE = (("shear_amplitude_over_v0", "A/v̄0"), ("E_over_T", "E/T̄"),
         ("decay_rate", "decay rate of T̄"), ("B", "B"))
PAPER_RUN_KEYS = tuple(f"{key}_{model}" for key in (*(k for k, _ in ROUTE), "dT_dn_ratio",
                                                     "E_over_T_thermal")
                       for model in ("hydro", "rheology")) + tuple(
    f"{key}_measured_viscosity" for key, _ in ROUTE) + (
    "D_perp_mode_from_stress", "D_perp_from_decay_rate", "viscosity_ratio_garzo_dufty",
    "rheology")
PAPER_SWEEP_KEYS = ("exponent_hydro", "N_fit_hydro", "exponent_rheology", "N_fit_rheology",
                    "exponent_measured_viscosity")


def _gap(value, measured) -> str:
    """A prediction and its % gap to the measured seed mean: 2.86 (−1.2 %)."""
    mean = (measured or {}).get("mean")
    if not (finite(value) and finite(mean) and mean):
        return number(value)
    return f"{number(value)} ({100 * (value / mean - 1):+.1f} %)"


def route_comparison(summary: dict) -> str:
    """Issue 24's table: per N >= the goal's smallest N and quantity, the measured seed mean
    beside the zeroth order, the 1D Navier–Stokes (`_hydro`) and the shear-flow rheology
    (`_rheology`), each with its % gap; then ν measured against each route."""
    from analysis.present.route_gaps import EXPONENT_GOAL, GOAL, GOAL_N_MIN

    lines = ["| N | quantity | measured | zeroth order (Enskog D⊥) | 1D Navier–Stokes (`_hydro`) "
             "| 1D shear-flow rheology (`_rheology`) |", "|---" * 6 + "|"]
    for run in summary["runs"]:
        if run["N"] < GOAL_N_MIN:
            continue
        for key, title in ROUTE:
            lines.append(f"| {run['N']} | {title} | {plus_minus(run.get(key))} | "
                         + " | ".join(_gap(run.get(f"{key}{suffix}"), run.get(key))
                                      for suffix in ("_theory", "_hydro", "_rheology")) + " |")
    sweep = summary.get("sweep") or {}
    exponent = sweep.get("exponent") or {}
    routes = "; ".join(f"{name} {number(sweep.get(key))}"
                       + (f" ({sweep[key] - exponent['mean']:+.2f})"
                          if finite(sweep.get(key)) and finite(exponent.get("mean")) else "")
                       for name, key in (("zeroth order", "exponent_theory"),
                                         ("Navier–Stokes", "exponent_hydro"),
                                         ("rheology", "exponent_rheology")))
    lines += ["", f"- B·N³ ∝ N^ν over N = {', '.join(str(n) for n in sweep.get('N_fit', []))}: "
              f"measured ν = {plus_minus(exponent)}; {routes}.",
              f"- The goal: each quantity within {GOAL:.0%} at N ≥ {GOAL_N_MIN}, ν within "
              f"{EXPONENT_GOAL:g} (`python -m analysis report RUN --summary "
              "results/paper/summary.json` reads each gap)."]
    return "\n".join(lines) + "\n"


def closure_sizes(summary: dict) -> str:
    """The 1D hydrodynamics per N, Navier–Stokes → shear-flow rheology (theory alone: the
    summary's `_hydro` and `_rheology` numbers), and each closure's ν."""
    lines = ["| N | A/v̄0 NS → rheology | E/T̄ NS → rheology | decay rate NS → rheology | "
             "B NS → rheology | a* max rheology |", "|---" * 6 + "|"]
    for run in summary["runs"]:
        cells = [f"{number(run.get(f'{key}_hydro'))} → {number(run.get(f'{key}_rheology'))}"
                 for key, _ in ROUTE]
        a_max = (run.get("rheology") or {}).get("reduced_shear_rate_max")
        lines.append(f"| {run['N']} | " + " | ".join(cells) + f" | {number(a_max)} |")
    sweep = summary.get("sweep") or {}
    lines += ["", f"- B·N³ ∝ N^ν over N = {', '.join(str(n) for n in sweep.get('N_fit', []))}:"
              f" Navier–Stokes ν = {number(sweep.get('exponent_hydro'))}, rheology ν = "
              f"{number(sweep.get('exponent_rheology'))}."]
    return "\n".join(lines) + "\n"


def measured_viscosity(summary: dict) -> str:
    """Per N the measured viscosity's D⊥ (from the stress and from the decay rate), η/η_GD, and
    the zeroth order evaluated with that D⊥ (`<key>_measured_viscosity`)."""
    lines = ["| N | D⊥ from the stress | D⊥ from the decay rate | η/η_GD | "
             + " | ".join(title for _, title in ROUTE) + " |", "|---" * 8 + "|"]
    for run in summary["runs"]:
        lines.append(f"| {run['N']} | " + " | ".join(
            [plus_minus(run.get(k)) for k in ("D_perp_mode_from_stress", "D_perp_from_decay_rate",
                                              "viscosity_ratio_garzo_dufty")]
            + [number(run.get(f"{key}_measured_viscosity")) for key, _ in ROUTE]) + " |")
    sweep = summary.get("sweep") or {}
    lines += ["", f"- With the measured D⊥, B·N³ ∝ N^"
              f"{number(sweep.get('exponent_measured_viscosity'))}."]
    return "\n".join(lines) + "\n"


ABLATION_N = 400   # the ablation's size: the paper preset's figure run


def ablation_theory(config: dict) -> dict:
    """The ablation table from the theory alone at the preset's φ, α, τ_end and N = 400
    (analysis.models.hydrodynamics.ablation_table: 7 solves, ~1 min)."""
    from analysis.models.hydrodynamics import ablation_table

    inputs = {"N": ABLATION_N, "phi": float(config["phi"]), "alpha": float(config["alpha"]),
              "tau_end": float(config["tau_end"])}
    return {"ablation": ablation_table(**inputs), "ablation_inputs": inputs}


def ablation(summary: dict) -> str:
    return summary["theory"]["ablation"] + "\n"


@dataclass(frozen=True)
class Source:
    """A results folder whose numbers the pages show: its blocks and the figures they embed
    (docs/figures name -> path under the results folder); run_keys, sweep_keys: summary keys
    its extract keeps beyond the headline's; theory: the results' config -> numbers from the
    theory alone that its blocks show (kept in the extract as summary "theory")."""

    results: str
    extract: str
    blocks: tuple[Block, ...]
    figures: dict
    summary_of: Callable[[Path, dict], dict] | None = None   # (RESULTS, summary.json) ->
    #                                     what the blocks show; None: the sweep's (extract())
    run_keys: tuple = ()
    sweep_keys: tuple = ()
    theory: Callable[[dict], dict] | None = None


FIG6 = ("fig6_sweep.png", "Figure 6 of the default job: E(t) tails of every N, B·N³ against N "
        "with the theory's slope 3, and the early shear-mode growth rates")
FIG4 = ("fig4_shear_profile.png", "Figure 4 of the default job (N = 400, seed 1): the flow of "
        "every disk across the shear, the fitted A cos(k0 s + θ), against A0")
def large_summary(results: Path, summary: dict) -> dict:
    """The large scenes' numbers (docs/large-systems.md), one entry per box size: the coarsening
    exponents with their predictions and the regime of every dump; and the analysis cost per
    frame against N (RESULTS/benchmarks/analysis_scaling.json of
    benchmarks/bench_analysis_scaling.py)."""
    from physics.gas import box_length

    scenes = summary.get("scenes") or []
    if not scenes or not all(s.get("coarsening") and s.get("regime_history") for s in scenes):
        raise DocsError(f"--results {results}: summary.json has no coarsening or "
                        f"regime_history (run config/large.yaml to its end)")
    cost = results / LARGE_COST
    if not cost.is_file():
        raise DocsError(f"--results {results}: no {cost} (run .venv/bin/python -m "
                        f"benchmarks.bench_analysis_scaling --crossover --out {cost})")
    keep = ("mean", "sem", "window", "window_of", "prediction", "prediction_label")
    return {"scenes": [
        {**{k: scene.get(k) for k in ("phi", "alpha", "N", "seeds", "k0", "kstar_perp",
                                      "kstar_H", "regime_measured", "regime_theory",
                                      "transient_clusters")},
         "L": float(box_length(scene["N"], scene["phi"])),
         "coarsening": {name: {k: e.get(k) for k in keep}
                        for name, e in scene["coarsening"].items()},
         "regime_history": [[{"tau": d["tau"], "regime": d["regime"]} for d in seed or []]
                            for seed in scene["regime_history"]]}
        for scene in sorted(scenes, key=lambda s: s["N"])],
        "analysis_cost": json.loads(cost.read_text())}


def _box(scene) -> str:
    return f"N = {scene['N']:,} (L = {number(scene['L'])} σ)"


def coarsening_table(data: dict) -> str:
    """Each exponent of the large scenes, one column per box size, beside the literature's
    prediction."""
    scenes = data["scenes"]
    lines = ["| exponent | " + " | ".join(_box(s) for s in scenes)
             + " | predicted | the prediction |",
             "| --- |" + " --- |" * (len(scenes) + 2)]
    names = list(dict.fromkeys(n for s in scenes for n in s["coarsening"]))
    for name in names:
        cells, first = [], None
        for scene in scenes:
            e = scene["coarsening"].get(name)
            if e is None:
                cells.append("—")
                continue
            first = first or e
            window = e.get("window") or []
            clock = {"tau": "τ"}.get(e.get("window_of"), e.get("window_of"))
            where = (f" ({clock} {number(window[0])}–{number(window[1])})"
                     if len(window) == 2 else "")
            cells.append(f"{plus_minus(e)}{where}")
        lines.append(f"| `{name}` | " + " | ".join(cells) + f" | {number(first.get('prediction'))}"
                     f" | {first.get('prediction_label') or ''} |")
    return "\n".join(lines) + "\n"


def regime_table(data: dict) -> str:
    """The regime of every dump of each box and seed, and whether clusters came and went."""
    scenes = data["scenes"]
    columns = [(scene, seed, history) for scene in scenes
               for seed, history in zip(scene["seeds"], scene["regime_history"])]
    lines = ["| τ | " + " | ".join(f"N = {sc['N']:,}, seed {seed}" for sc, seed, _ in columns)
             + " |", "| --- |" + " --- |" * len(columns)]
    for i, dump in enumerate(columns[0][2]):
        lines.append(f"| {number(dump['tau'])} | " + " | ".join(
            h[i]["regime"] if i < len(h) else "—" for _, _, h in columns) + " |")
    lines.append("")
    for sc in scenes:
        tc = sc.get("transient_clusters") or {}
        firsts = ", ".join(number(t) for t in tc.get("first_tau") or [] if t is not None)
        clusters = (f"clusters appeared in {tc.get('seeds_appeared')} of "
                    f"{len(sc['regime_history'])} seeds (first at τ = {firsts}) and dissolved "
                    f"in {tc.get('seeds_dissolved')}" if tc.get("appeared")
                    else "no dump showed clusters")
        lines.append(f"- N = {sc['N']:,}: late regime {sc['regime_measured']} (theory: "
                     f"{sc['regime_theory']}); {clusters}.")
    return "\n".join(lines) + "\n"


def analysis_cost_table(data: dict) -> str:
    """CPU seconds per frame and peak allocations of each analysis group against N."""
    rows = data["analysis_cost"]["scaling"]
    names = list(rows[0]["groups"])
    lines = ["| group | " + " | ".join(f"N = {r['N']:,}: s/frame, peak MB" for r in rows)
             + " |", "| --- |" + " --- |" * len(rows)]
    for name in names:
        cells = []
        for r in rows:
            m = r["groups"].get(name, {})
            note = f" ({m['note']})" if m.get("note") else ""
            cells.append("not run" if m.get("seconds") is None and note else
                         f"{number(m.get('seconds'))}, {number(m.get('peak_MB'))}{note}")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    lines.append("| gz dump size (MB) | " + " | ".join(number(r["dump_MB"]) for r in rows)
                 + " |")
    crossover = data["analysis_cost"].get("crossover")
    if crossover:
        lines += ["", "S(k) by direct sums or the counts grid (CPU s a frame; "
                  f"DIRECT_SUM_MAX_TERMS = {data['analysis_cost']['direct_sum_max_terms']}):",
                  "", "| N | modes | disks × modes | direct | grid |",
                  "| --- | --- | --- | --- | --- |"]
        lines += [f"| {r['N']} | {r['modes']} | {r['terms']} | {number(r['direct'])} | "
                  f"{number(r['grid'])} |" for r in crossover]
    load = data["analysis_cost"].get("load_average")
    lines.append(f"\n(load average {number(load)} on the 2 shared cores when measured)")
    return "\n".join(lines) + "\n"


LARGE_COST = "benchmarks/analysis_scaling.json"
SOURCES = {
    "results/large": Source(
        results="results/large", extract="large",
        blocks=(Block("docs/large-systems.md", "large-coarsening", coarsening_table),
                Block("docs/large-systems.md", "large-regimes", regime_table),
                Block("docs/large-systems.md", "large-analysis-cost", analysis_cost_table)),
        figures={}, summary_of=large_summary),
    "results/default": Source(
        results="results/default", extract="default",
        blocks=(Block("README.md", "default-headline", headline),
                Block("README.md", "default-figures", figure_block(FIG6, FIG4, prefix="docs/figures/")),
                Block("docs/stiff-limit.md", "default-stiff-limit", stiff_limit_table)),
        figures={FIG6[0]: "figures/fig6_sweep.png",
                 FIG4[0]: "figures/runs/N400_seed1/fig4_shear_profile.png"}),
    "results/paper": Source(
        results="results/paper", extract="paper",
        blocks=(Block("docs/results-paper.md", "paper-headline", headline),
                Block("docs/results-paper.md", "paper-route", route_comparison),
                Block("docs/results-paper.md", "paper-viscosity", measured_viscosity),
                Block("docs/results-paper.md", "paper-stiff-limit", stiff_limit_table),
                Block("docs/hydrodynamics.md", "paper-ablation", ablation),
                Block("docs/hydrodynamics.md", "paper-sizes", closure_sizes)),
        figures={}, run_keys=PAPER_RUN_KEYS, sweep_keys=PAPER_SWEEP_KEYS,
        theory=ablation_theory),
}


# ---------------------------------------------------------------- extract, write, check

def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def source_of(results: Path) -> Source:
    """The Source of a results folder, named by its config as used (RESULTS/config.yaml)."""
    config_path = results / "config.yaml"
    if not config_path.is_file():
        raise DocsError(f"--results {results}: no {config_path} (not a finished results folder "
                        "of bash scripts/main.sh)")
    name = str((yaml.safe_load(config_path.read_text()) or {}).get("results"))
    if name not in SOURCES:
        raise DocsError(f"--results {results}: its config's results: {name!r} has no blocks in "
                        f"the docs (choose from {', '.join(SOURCES)})")
    return SOURCES[name]


def extract(results: Path) -> dict:
    """What the blocks of a results folder show (no date): the summary.json keys they read and
    the sha256 of the figures they embed."""
    source = source_of(results)
    summary_path = results / "summary.json"
    if not summary_path.is_file():
        raise DocsError(f"--results {results}: no {summary_path} (run bash scripts/main.sh)")
    summary = json.loads(summary_path.read_text())
    if source.summary_of is not None:
        return {"source": source.results, "command": COMMAND.format(source=source.results),
                "summary": source.summary_of(results, summary), "figures": {}}
    if not summary.get("runs") or not summary.get("stiff_limit"):
        raise DocsError(f"--results {results}: {summary_path} has no "
                        f"{'runs' if not summary.get('runs') else 'stiff_limit'} (the pages show "
                        "the sweep and the stiff-limit stage: run the default config, "
                        "stiff_limit enabled)")
    runs = [{key: run[key] for key in ("N", "seeds", *(k for key, _ in HEADLINE
                                                       for k in (key, f"{key}_theory")),
                                       *source.run_keys)
             if key in run} for run in summary.get("runs", [])]
    figures = {}
    for name, path in source.figures.items():
        if not (results / path).is_file():
            raise DocsError(f"--results {results}: no figure {results / path}")
        figures[name] = {"from": path, "sha256": sha256(results / path)}
    return {"source": source.results, "command": COMMAND.format(source=source.results),
            "summary": {"runs": runs,
                        "sweep": {k: v for k, v in (summary.get("sweep") or {}).items()
                                  if k in SWEEP_KEYS + source.sweep_keys},
                        "stiff_limit": summary.get("stiff_limit"),
                        **({"theory": source.theory(yaml.safe_load(
                            (results / "config.yaml").read_text()))} if source.theory else {})},
            "figures": figures}


def extract_path(source: Source) -> Path:
    return DATA / f"{source.extract}.json"


def committed(source: Source) -> dict | None:
    path = extract_path(source)
    return json.loads(path.read_text()) if path.is_file() else None


def render(data: dict, block: Block) -> str:
    """A whole block, header to end line, from an extract with its date."""
    return (f"<!-- generated: {block.name} from {data['source']} by `{data['command']}`, "
            f"{data['date']} -->\n{block.render(data['summary'])}<!-- end generated -->\n")


def replace_block(text: str, page: str, block_text: str, name: str) -> str:
    matches = [m for m in BLOCK.finditer(text) if m.group("name") == name]
    if len(matches) != 1:
        raise DocsError(f"{page}: {len(matches)} blocks named {name} (put one "
                        f"'<!-- generated: {name} ... -->' ... '<!-- end generated -->' there)")
    return text[:matches[0].start()] + block_text + text[matches[0].end():]


def write(results: Path, today: str | None = None) -> list[Path]:
    """Rewrite the extract, the figures and the blocks of a results folder; returns what changed.
    The date (today's unless given) is set only when the extract changes."""
    data = extract(results)
    source = source_of(results)
    old = committed(source)
    unchanged = old is not None and {k: v for k, v in old.items() if k != "date"} == data
    data["date"] = old["date"] if unchanged else (today or datetime.date.today().isoformat())
    changed = []
    DATA.mkdir(parents=True, exist_ok=True)
    text = json.dumps(data, indent=1, ensure_ascii=False) + "\n"
    if not extract_path(source).is_file() or extract_path(source).read_text() != text:
        extract_path(source).write_text(text)
        changed.append(extract_path(source))
    for name, figure in data["figures"].items():
        target = FIGURES / name
        if not target.is_file() or sha256(target) != figure["sha256"]:
            shutil.copyfile(results / figure["from"], target)
            changed.append(target)
    for page in dict.fromkeys(b.page for b in source.blocks):
        before = (ROOT / page).read_text()
        after = before
        for block in (b for b in source.blocks if b.page == page):
            after = replace_block(after, page, render(data, block), block.name)
        if after != before:
            (ROOT / page).write_text(after)
            changed.append(ROOT / page)
    return changed


def problems(results: Path | None = None) -> list[str]:
    """Every way the pages differ from their sources: a block that is not what its extract
    renders, names another source or command, or is missing; a figure whose bytes are not the
    extract's; with RESULTS, an extract that is not what that folder gives."""
    found = []
    pages = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
    expected = {}
    for source in SOURCES.values():
        data = committed(source)
        if data is None:
            found.append(f"{extract_path(source).relative_to(ROOT)} is missing: run "
                         f"{COMMAND.format(source=source.results)}")
            continue
        for block in source.blocks:
            expected[(block.page, block.name)] = render(data, block)
        for name, figure in data["figures"].items():
            target = FIGURES / name
            if not target.is_file() or sha256(target) != figure["sha256"]:
                found.append(f"docs/figures/{name} is not the {figure['from']} of "
                             f"{source.results} that {extract_path(source).name} hashes")
    for page in pages:
        relative = str(page.relative_to(ROOT))
        text = page.read_text()
        opened = text.count("<!-- generated:")
        blocks = list(BLOCK.finditer(text))
        if opened != len(blocks) or text.count("<!-- end generated -->") != len(blocks):
            found.append(f"{relative}: a '<!-- generated:' line without its source, command "
                         "and date, or without '<!-- end generated -->'")
        for match in blocks:
            key = (relative, match.group("name"))
            if key not in expected:
                found.append(f"{relative}: block {match.group('name')} has no source here")
            elif match.group(0) != expected.pop(key):
                found.append(f"{relative}: block {match.group('name')} is not what "
                             f"{match.group('source')} gives: run {match.group('command')}")
    found += [f"{page}: block {name} is missing" for page, name in expected]
    if results is not None:
        source = source_of(results)
        data = committed(source) or {}
        if {k: v for k, v in data.items() if k != "date"} != extract(results):
            found.append(f"{results} gives other numbers or figures than "
                         f"{extract_path(source).relative_to(ROOT)}: run "
                         f"{COMMAND.format(source=source.results)}")
    return found


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="scripts/render_docs.py", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--results", type=Path, metavar="DIR",
                        help="a finished results folder of bash scripts/main.sh (e.g. "
                             "results/default): rewrite its blocks, extract and figures; with "
                             "--check, compare them with it instead")
    parser.add_argument("--check", action="store_true",
                        help="change nothing; exit 1 and name every stale block or figure")
    args = parser.parse_args(argv)
    if args.results is None and not args.check:
        parser.error("give --results DIR (rewrite from it) or --check")
    try:
        if args.check:
            found = problems(args.results)
            for problem in found:
                print(problem, file=sys.stderr)
            return 1 if found else 0
        for path in write(args.results):
            print(f"wrote {path.relative_to(ROOT)}")
    except DocsError as error:
        print(f"scripts/render_docs.py: error: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
