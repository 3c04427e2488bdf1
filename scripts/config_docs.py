"""Write config/README.md, the reference of every pipeline setting, from the config schema
(workflow/schemas/config.schema.yaml) and the embedded default config (config.yaml).

    .venv/bin/python scripts/config_docs.py            # rewrite config/README.md
    .venv/bin/python scripts/config_docs.py --check    # exit 1 if config/README.md is stale

The schema is the one source of the keys, types, ranges and meanings; tests/test_docs.py checks
that the committed file is what this script writes.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parent.parent
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"
DEFAULT_CONFIG = ROOT / "config.yaml"
PRESET_CONFIGS = ("config/paper.yaml", "config/test.yaml", "config/diagram.yaml",
                  "config/test_scenes.yaml")
OUTPUT = ROOT / "config" / "README.md"


# the type and the allowed range in words: the same text the pipeline's config errors print
sys.path.append(str(ROOT / "workflow"))
from config_check import allowed as _range  # noqa: E402
from config_check import type_words as _type  # noqa: E402


def _value(value) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (dict, list)):
        return yaml.safe_dump(value, default_flow_style=True, sort_keys=False).strip()
    return str(value)


def _description(spec: dict) -> str:
    """The meaning, and why a range stops where it does (the schema's x-reason)."""
    text = " ".join(str(spec.get("description", "")).split())
    reason = spec.get("x-reason") or (spec.get("items") or {}).get("x-reason")
    if reason:
        text += f" Range: {reason}."
    return text.replace("|", "\\|")


def _auto_default(key: str):
    """The default of one auto_N key: analysis/measure/regimes.py auto_sizes' (its one source)."""
    import inspect

    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))
    from analysis.measure import regimes

    return inspect.signature(regimes.auto_sizes).parameters[key].default


def _rows(properties: dict, defaults: dict, prefix: str = ""):
    """(key, type, allowed, value in config.yaml, meaning) for every key, nested keys after
    their parent as parent.child."""
    for key, spec in properties.items():
        name = f"{prefix}{key}"
        default = defaults.get(key, spec.get("default")) if isinstance(defaults, dict) else None
        shown = "(table below)" if key == "presets" else _value(default)
        if default is None and prefix == "auto_N.":
            shown = f"(absent: {_auto_default(key)})"
        yield name, _type(spec), _range(spec), shown, _description(spec)
        if spec.get("type") == "object" and "properties" in spec:
            yield from _rows(spec["properties"], default or {}, prefix=f"{name}.")
        for pattern, sub in spec.get("patternProperties", {}).items():
            names = pattern.strip("^$").strip("()").replace("|", ", ")
            for child, child_spec in sub.get("properties", {}).items():
                yield (f"{name}.<name>.{child}", _type(child_spec), _range(child_spec), "",
                       f"for each preset name ({names})")


# How scenes are laid out and summarised (the pipeline's contract, workflow/rules/common.smk and
# analysis/stages/sweep.py; ARCHITECTURE.md).
SCENES_TEXT = [
    "Without `scenes:` the config is one scene (top-level phi, alpha, N) and its runs are in",
    "`<results>/runs/N<N>/seed<seed>/`. With it, scene `phi<phi>_alpha<alpha>` keeps its runs in",
    "`<results>/scenes/phi<phi>_alpha<alpha>/runs/N<N>/seed<seed>/` (its logs and figures",
    "likewise in that folder). Either way one `<results>/summary.json` covers every scene:",
    "`runs` (one entry per (phi, alpha, N)), `scenes` (each size's measured regime beside the",
    "theory's, with k0, k*_perp, k*_H) and `regime_agreement`; one scene has `sweep` (the N-sweep",
    "fit), several have `sweeps` (one per scene). Figure 6 is drawn per scene (several scenes:",
    "`scenes/<scene>/figures/fig6_sweep.png`); the stability diagram",
    "(`figures/stability_diagram.png`, and `stability_diagram_phi.png` when an alpha has several",
    "phi) for any config. The stiff-limit stage needs one scene.",
    "",
    "`N: auto` (top level or per scene) takes the sizes from the theory: with N_shear, N_heat the",
    "sizes at which k0 = 2π/L equals k*_perp and k*_H at the scene's (phi, alpha), and the margin",
    "m = K_MARGIN in k0 (analysis/measure/regimes.py), `auto_N.n_inside` sizes spaced geometrically over",
    "[N_shear m², N_heat / m²], `n_above` over [N_min, N_shear / m²] and `n_below` over",
    "[N_heat m², N_max]; N_max is the cost bound. The sizes are printed when the pipeline plans;",
    "sizes an interval cannot hold are left out (and said), a scene with none inside the window",
    "is refused. Rule and its tests: `analysis/measure/regimes.py` `auto_sizes`, `tests/test_regimes.py`.",
]


# What --config can and cannot set (snakemake/cli.py parse_config; workflow/config_check.py).
CLI_TEXT = [
    "`--config key=value` takes a value as YAML does in a file: `--config figure_runs=[400]`,",
    "`--config theory_figures=false`, `--config 'stiff_limit={enabled: false}'`. Snakemake",
    "refuses keys of one character there, so `N` is set in a file: `--configfile my.yaml` with",
    "the line `N: [100, 200]` (scripts/main.sh says so). A mistake is refused before anything",
    "is planned, one line each: the key, the value and the allowed range below; an unknown key",
    "with the nearest valid names; a YAML syntax error with its file and line.",
]


def render() -> str:
    schema = yaml.safe_load(SCHEMA.read_text())
    defaults = yaml.safe_load(DEFAULT_CONFIG.read_text())
    required = set(schema.get("required", []))
    lines = [
        "# Pipeline settings",
        "",
        "<!-- Generated by scripts/config_docs.py from workflow/schemas/config.schema.yaml and",
        "     config.yaml; do not edit by hand (tests/test_docs.py checks it is up to date). -->",
        "",
        _description(schema),
        "",
        "The main job reads the embedded default `config.yaml`; a file given with",
        "`--configfile FILE` (or values with `--config key=value`) is merged over it. Presets of",
        "the whole config: " + ", ".join(f"`{p}`" for p in PRESET_CONFIGS) + ". Keys marked *",
        "are required (the default config sets them all). Units: σ = m = T0 = 1; τ counts",
        "collisions per particle.",
        "",
        *CLI_TEXT,
        "",
        "| key | type | allowed | in config.yaml | meaning |",
        "| --- | --- | --- | --- | --- |",
    ]
    for name, kind, allowed, shown, meaning in _rows(schema["properties"], defaults):
        mark = " *" if name in required else ""
        shown = shown.replace("|", "\\|")
        lines.append(f"| `{name}`{mark} | {kind} | {allowed} | {shown} | {meaning} |")
    scene = schema.get("$defs", {}).get("scene")
    if scene:
        lines += ["", "## Scenes (`scenes:`)", "",
                  "Each entry of `scenes:` is one N-sweep at fixed (phi, alpha); the keys of an "
                  "entry (phi and alpha required):", "",
                  "| scene key | type | allowed | meaning |", "| --- | --- | --- | --- |"]
        for key, spec in scene["properties"].items():
            lines.append(f"| {key} | {_type(spec)} | {_range(spec)} | {_description(spec)} |")
        lines += ["", *SCENES_TEXT]
    presets = defaults.get("presets", {})
    if presets:
        lines += ["", "## Accuracy presets (`preset:`)", "",
                  "| preset | kappa | steps_per_contact | calibrate |", "| --- | --- | --- | --- |"]
        for name, values in presets.items():
            lines.append(f"| `{name}` | {values.get('kappa')} | {values.get('steps_per_contact')} "
                         f"| {_value(values.get('calibrate'))} |")
        lines += ["", "What each preset costs and how far it is from the hard-disk limit:",
                  "[docs/performance.md](../docs/performance.md)."]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python scripts/config_docs.py",
                                     description="Write config/README.md from the config schema.")
    parser.add_argument("--check", action="store_true",
                        help="do not write; exit 1 if config/README.md differs from the schema")
    args = parser.parse_args(argv)
    text = render()
    if args.check:
        if not OUTPUT.is_file() or OUTPUT.read_text() != text:
            print(f"{OUTPUT.relative_to(ROOT)} is stale: run python scripts/config_docs.py",
                  file=sys.stderr)
            return 1
        print(f"{OUTPUT.relative_to(ROOT)} is up to date")
        return 0
    OUTPUT.write_text(text)
    print(f"wrote {OUTPUT.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
