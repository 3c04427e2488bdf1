"""The documentation cannot drift from the code: README.md and docs/*.md link only to files in
the repository, every command they show names options the command has, and config/README.md is
what scripts/config_docs.py writes from the schema, key for key."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from functools import lru_cache
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
GUIDES = [README, ROOT / "ARCHITECTURE.md", ROOT / "CHANGELOG.md", ROOT / "config" / "README.md",
          *sorted((ROOT / "docs").glob("*.md"))]

sys.path.insert(0, str(ROOT / "scripts"))
import config_docs  # noqa: E402

LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")


def links(path: Path) -> list[str]:
    return LINK.findall(path.read_text())


def test_config_readme_is_generated_from_the_schema():
    assert (ROOT / "config" / "README.md").read_text() == config_docs.render(), \
        "config/README.md is stale: run .venv/bin/python scripts/config_docs.py"


def test_config_readme_lists_every_schema_key_and_no_other():
    schema = yaml.safe_load((ROOT / "workflow" / "schemas" / "config.schema.yaml").read_text())
    documented = set(re.findall(r"^\| `([^`]+)`", (ROOT / "config" / "README.md").read_text(),
                                re.MULTILINE))
    expected = set()
    for key, spec in schema["properties"].items():
        expected.add(key)
        expected.update(f"{key}.{child}" for child in spec.get("properties", {}))
        for sub in spec.get("patternProperties", {}).values():
            expected.update(f"{key}.<name>.{child}" for child in sub.get("properties", {}))
    documented.discard("fast")  # the preset table's rows
    documented -= {"balanced", "precise"}
    assert documented == expected
    # every top-level key of the default config is documented (and so in the schema)
    defaults = yaml.safe_load((ROOT / "config.yaml").read_text())
    assert set(defaults) <= documented


@pytest.mark.parametrize("guide", GUIDES, ids=lambda p: str(p.relative_to(ROOT)))
def test_links_stay_inside_the_repository(guide):
    for target in links(guide):
        assert not re.match(r"[a-z]+:", target), f"{guide.name}: external link {target}"
        path = target.split("#")[0]
        if not path:
            continue  # an anchor in the same file
        resolved = (guide.parent / path).resolve()
        assert resolved.is_relative_to(ROOT), f"{guide.name}: {target} leaves the repository"
        assert resolved.exists(), f"{guide.name}: {target} does not exist"


def anchor(heading: str) -> str:
    """The anchor a Markdown renderer gives a heading: lower case, punctuation dropped."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


@pytest.mark.parametrize("guide", GUIDES, ids=lambda p: str(p.relative_to(ROOT)))
def test_links_to_a_section_name_a_heading_of_the_page(guide):
    for target in links(guide):
        if "#" not in target or re.match(r"[a-z]+:", target):
            continue
        path, section = target.split("#", 1)
        page = (guide.parent / path).resolve() if path else guide
        if page.suffix == ".md":
            headings = re.findall(r"^#+ (.*)$", page.read_text(), re.MULTILINE)
            assert section in {anchor(h) for h in headings}, f"{guide.name}: {target}"


def test_readme_embeds_committed_figures():
    images = [t for t in re.findall(r"!\[[^\]]*\]\(([^)]+)\)", README.read_text())]
    assert images and all(t.startswith("docs/figures/") and t.endswith(".png") for t in images)
    for image in images:
        assert (ROOT / image).stat().st_size < 300_000, image  # small enough for a repository


# ---------------------------------------------------------------- the commands the docs show

def commands(path: Path) -> list[str]:
    """Every shell line in the fenced code blocks and inline code of a guide, with backslash
    continuations joined."""
    text = path.read_text()
    lines = []
    for block in re.findall(r"```(?:bash)?\n(.*?)```", text, re.DOTALL):
        lines.extend(block.replace("\\\n", " ").splitlines())
    lines.extend(re.findall(r"`([^`\n]*(?:python -m|scripts/)[^`\n]*)`", text))
    return [line.split("#")[0].strip() for line in lines if line.strip()]


@lru_cache(maxsize=None)
def help_text(*module_and_command: str) -> str:
    result = subprocess.run([sys.executable, "-m", *module_and_command, "--help"], cwd=ROOT,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, (module_and_command, result.stderr)
    return result.stdout


def cli_of(line: str):
    """(module, command) of a `python -m driver|analysis COMMAND` line, else None."""
    match = re.search(r"python -m (driver|analysis)\s+([a-z-]+)", line)
    return (match.group(1), match.group(2)) if match else None


SHOWN = [(guide, line) for guide in (README, *sorted((ROOT / "docs").glob("*.md")))
         for line in commands(guide)]


def test_the_docs_show_commands():
    assert sum(1 for _, line in SHOWN if cli_of(line)) >= 5
    assert any(line.startswith("bash scripts/main.sh") for _, line in SHOWN)
    assert any(line.startswith("bash scripts/test.sh") for _, line in SHOWN)


@pytest.mark.parametrize("guide, line", [s for s in SHOWN if cli_of(s[1])],
                         ids=lambda x: x if isinstance(x, str) else x.name)
def test_cli_commands_and_options_exist(guide, line):
    module, command = cli_of(line)
    if command in ("--help", "-h"):
        return
    text = help_text(module, command)
    for option in re.findall(r"(?<![\w-])(--[a-zA-Z][\w-]*)", line):
        assert re.search(rf"(?<![\w-]){re.escape(option)}(?![\w-])", text), \
            f"{guide.name}: `python -m {module} {command}` has no option {option}"


@pytest.mark.parametrize("guide, line", [s for s in SHOWN if "scripts/" in s[1] or
                                         "benchmarks/" in s[1] or "config/" in s[1]],
                         ids=lambda x: x if isinstance(x, str) else x.name)
def test_scripts_and_files_in_commands_exist(guide, line):
    for token in line.split():
        if re.match(r"^(scripts|benchmarks|config|profiles)/[\w./-]+$", token):
            assert (ROOT / token).exists(), f"{guide.name}: {token} does not exist"


@pytest.mark.parametrize("line", sorted({line for _, line in SHOWN
                                         if line.startswith("bash scripts/main.sh")}))
def test_main_job_options_are_snakemake_options(line):
    text = snakemake_help()
    for option in re.findall(r"(?<![\w-])(--[a-zA-Z][\w-]*|-n)(?![\w-])", line):
        assert re.search(rf"(?<![\w-]){re.escape(option)}(?![\w-])", text), option


@lru_cache(maxsize=None)
def snakemake_help() -> str:
    """`snakemake --help`, asked once (2 s a call) for every main.sh line of the docs."""
    result = subprocess.run([str(ROOT / ".venv" / "bin" / "snakemake"), "--help"], cwd=ROOT,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    return result.stdout


# ---------------------------------------------------------------- generated blocks (render_docs)

import render_docs  # noqa: E402


def test_readme_has_at_most_150_lines():
    assert len(README.read_text().splitlines()) <= 150


def test_readme_commands_are_typed_as_they_run_from_a_fresh_clone():
    """python is the venv's (a bare python lacks the packages); snakemake through main.sh."""
    text = README.read_text()
    assert re.findall(r"(?<!\.venv/bin/)python -m", text) == []
    assert re.findall(r"(?<![\w/.-])snakemake (?=-|--)", text) == []
    assert "g++" in text and "gcc" not in text    # the plugin build needs the C++ compiler


def test_readme_first_code_block_is_the_two_setup_commands():
    first = re.search(r"```bash\n(.*?)```", README.read_text(), re.DOTALL).group(1)
    assert [line.split("#")[0].strip() for line in first.splitlines()] == \
        ["bash scripts/main.sh", "bash scripts/test.sh"]


def test_the_readme_quotes_no_measurement_outside_its_generated_blocks():
    """A measured number (a value ± its error, a percentage) in the README is generated."""
    outside = render_docs.BLOCK.sub("", README.read_text())
    assert re.findall(r"\d\s*±\s*\d|\d\s*%", outside) == []


def test_generated_blocks_are_what_their_sources_give():
    """Every block renders from its committed extract, and every embedded figure has the bytes
    the extract hashes (the figure of the results folder)."""
    assert render_docs.problems() == []


def test_every_block_names_its_command_and_source():
    blocks = [(page, match) for page in (README, *sorted((ROOT / "docs").glob("*.md")))
              for match in render_docs.BLOCK.finditer(page.read_text())]
    assert {m.group("name") for _, m in blocks} >= {"default-headline", "default-figures",
                                                    "default-stiff-limit"}
    for page, match in blocks:
        assert match.group("source") in render_docs.SOURCES, (page.name, match.group("name"))
        assert match.group("command") == render_docs.COMMAND.format(source=match.group("source"))
        assert (ROOT / match.group("command").split()[1]).is_file()


@pytest.fixture
def docs_copy(tmp_path, monkeypatch):
    """The pages, extracts and figures copied to tmp_path, with render_docs pointed there."""
    import shutil
    shutil.copy(README, tmp_path / "README.md")
    shutil.copytree(ROOT / "docs", tmp_path / "docs")
    monkeypatch.setattr(render_docs, "ROOT", tmp_path)
    monkeypatch.setattr(render_docs, "DATA", tmp_path / "docs" / "data")
    monkeypatch.setattr(render_docs, "FIGURES", tmp_path / "docs" / "figures")
    return tmp_path


def test_a_hand_edit_of_a_block_is_caught(docs_copy):
    page = docs_copy / "README.md"
    text = page.read_text()
    table_row = re.search(r"^\| 400 \| .*$", text, re.MULTILINE).group(0)
    page.write_text(text.replace(table_row, table_row.replace("|", "| 9.99 |", 2)))
    assert render_docs.problems() == [
        "README.md: block default-headline is not what results/default gives: run "
        + render_docs.COMMAND.format(source="results/default")]


def test_a_stale_figure_and_a_missing_block_are_caught(docs_copy):
    figure = docs_copy / "docs" / "figures" / "fig6_sweep.png"
    figure.write_bytes(figure.read_bytes() + b"\0")
    page = docs_copy / "docs" / "stiff-limit.md"
    page.write_text(render_docs.BLOCK.sub("", page.read_text()))
    found = render_docs.problems()
    assert any(p.startswith("docs/figures/fig6_sweep.png is not the figures/fig6_sweep.png")
               for p in found), found
    assert "docs/stiff-limit.md: block default-stiff-limit is missing" in found


def test_a_block_without_its_source_is_caught(docs_copy):
    page = docs_copy / "docs" / "physics.md"
    page.write_text(page.read_text() + "<!-- generated: x by hand -->\n<!-- end generated -->\n")
    assert render_docs.problems() == [
        "docs/physics.md: a '<!-- generated:' line without its source, command and date, or "
        "without '<!-- end generated -->'"]


def test_rewriting_from_the_extract_changes_nothing(docs_copy, tmp_path):
    """The generator is idempotent: blocks rendered from the committed extract are the pages."""
    data = render_docs.committed(render_docs.SOURCES["results/default"])
    for block in render_docs.SOURCES["results/default"].blocks:
        text = (docs_copy / block.page).read_text()
        assert render_docs.replace_block(text, block.page, render_docs.render(data, block),
                                         block.name) == text


def results_folder(where: Path, data: dict) -> Path:
    """A results folder that gives `data` (an extract): its config, summary and figures."""
    results = where / "results" / "default"
    (results / "figures").mkdir(parents=True)
    (results / "config.yaml").write_text(f"results: {data['source']}\n")
    (results / "summary.json").write_text(json.dumps(data["summary"]))
    for name, figure in data["figures"].items():
        (results / figure["from"]).parent.mkdir(parents=True, exist_ok=True)
        (results / figure["from"]).write_bytes((ROOT / "docs" / "figures" / name).read_bytes())
    return results


def test_rewriting_from_the_same_results_keeps_every_byte_and_the_date(docs_copy):
    data = render_docs.committed(render_docs.SOURCES["results/default"])
    assert render_docs.write(results_folder(docs_copy / "job", data), "2030-01-02") == []


def test_rewriting_from_new_results_dates_and_rewrites_the_blocks(docs_copy):
    data = render_docs.committed(render_docs.SOURCES["results/default"])
    data["summary"]["sweep"]["exponent"]["mean"] = 2.999
    results = results_folder(docs_copy / "job", data)
    (results / "figures" / "fig6_sweep.png").write_bytes(b"a new figure")
    changed = {str(p.relative_to(docs_copy)) for p in render_docs.write(results, "2030-01-02")}
    # every page of the source: the new date is in every block's header
    assert changed == {"docs/data/default.json", "docs/figures/fig6_sweep.png", "README.md",
                       "docs/stiff-limit.md"}
    assert render_docs.committed(render_docs.SOURCES["results/default"])["date"] == "2030-01-02"
    text = (docs_copy / "README.md").read_text()
    assert "ν = 3.00 ± 0.24" in text and "--results results/default`, 2030-01-02 -->" in text
    assert (docs_copy / "docs" / "figures" / "fig6_sweep.png").read_bytes() == b"a new figure"
    assert render_docs.problems() == []


def large_results(where: Path) -> Path:
    """A results folder of config/large.yaml's shape: summary.json with two box sizes, each
    with its coarsening and the regime history of one seed, and the analysis benchmark's
    JSON."""
    results = where / "results" / "large"
    (results / "benchmarks").mkdir(parents=True)
    (results / "config.yaml").write_text("results: results/large\n")

    def scene(N, xi, regimes, first_tau):
        law = {"mean": xi, "sem": 0.05, "window": [50.0, 400.0], "window_of": "tau", "seeds": 1,
               "prediction": 0.5, "prediction_label": "ξ ∝ τ^½ (van Noije et al. 1997)"}
        history = [{"tau": tau, "regime": r} for tau, r in zip((10.0, 400.0), regimes)]
        return {"phi": 0.4, "alpha": 0.85, "N": N, "seeds": [1], "regime_measured": regimes[-1],
                "regime_theory": "clusters", "regime_history": [history],
                "coarsening": {"xi_growth_exponent": law},
                "transient_clusters": {"appeared": first_tau is not None,
                                       "seeds_appeared": int(first_tau is not None),
                                       "seeds_dissolved": 0, "first_tau": [first_tau],
                                       "dissolved": [False if first_tau else None]}}
    # the sweep lists its scenes by N; the page by N too, whatever the order
    (results / "summary.json").write_text(json.dumps(
        {"runs": [{"N": 100000}, {"N": 10000}],
         "scenes": [scene(100000, 0.48, ("shear", "clusters"), 400.0),
                    scene(10000, 0.21, ("shear", "shear"), None)]}))
    cost = {"load_average": 3.0, "scaling": [
        {"N": 10000, "L": 140.0, "dump_MB": 0.4,
         "groups": {"read": {"seconds": 0.4, "peak_MB": 2.0},
                    "growth": {"seconds": None, "peak_MB": None, "note": "not run: 1e9"}}}]}
    (results / render_docs.LARGE_COST).write_text(json.dumps(cost))
    return results


def test_the_large_scene_renders_its_exponents_regimes_and_cost(docs_copy):
    changed = render_docs.write(large_results(docs_copy / "job"), "2030-01-02")
    assert {str(p.relative_to(docs_copy)) for p in changed} == {"docs/data/large.json",
                                                                 "docs/large-systems.md"}
    text = (docs_copy / "docs" / "large-systems.md").read_text()
    assert "| exponent | N = 10,000 (L = 140 σ) | N = 100,000 (L = 443 σ) | predicted |" in text
    assert ("| `xi_growth_exponent` | 0.210 ± 0.050 (τ 50–400) | 0.480 ± 0.050 (τ 50–400) | "
            "0.5 | ξ ∝ τ^½") in text
    assert "| τ | N = 10,000, seed 1 | N = 100,000, seed 1 |" in text
    assert "| 400 | shear | clusters |" in text
    assert ("- N = 100,000: late regime clusters (theory: clusters); clusters appeared in 1 of "
            "1 seeds (first at τ = 400) and dissolved in 0.") in text
    assert "- N = 10,000: late regime shear (theory: clusters); no dump showed clusters." in text
    assert "| read | 0.4, 2 |" in text and "| growth | not run |" in text
    assert render_docs.problems() == []


def test_the_large_scene_without_the_benchmark_is_refused_naming_it(docs_copy):
    results = large_results(docs_copy / "job")
    (results / render_docs.LARGE_COST).unlink()
    with pytest.raises(render_docs.DocsError, match="no .*analysis_scaling.json .*bench_analysis"):
        render_docs.extract(results)


@pytest.mark.parametrize("entry, shown", [
    ({"mean": 2.83291, "sem": 0.00371}, "2.8329 ± 0.0037"),   # the error to 2 digits
    ({"mean": -4.61, "sem": 1.6}, "-4.6 ± 1.6"),
    ({"mean": 3.79e-5, "sem": 1.2e-6}, "(3.79 ± 0.12)e-5"),   # a common power below 1e-3
    ({"mean": -2881.6, "sem": 1200.0}, "-2882 ± 1200"),
    ({"mean": 2.5, "sem": None}, "2.5"),
    ({"mean": None, "sem": None}, "—"),
])
def test_plus_minus_quotes_the_seed_error_as_measured(entry, shown):
    assert render_docs.plus_minus(entry) == shown


@pytest.mark.parametrize("make, message", [
    (lambda d: None, "no {d}/config.yaml"),
    (lambda d: (d / "config.yaml").write_text("results: results/elsewhere\n"),
     "its config's results: 'results/elsewhere' has no blocks"),
    (lambda d: (d / "config.yaml").write_text("results: results/default\n"),
     "no {d}/summary.json"),
    (lambda d: [(d / "config.yaml").write_text("results: results/default\n"),
                (d / "summary.json").write_text('{"runs": [{"N": 100}]}')],
     "{d}/summary.json has no stiff_limit"),
])
def test_a_bad_results_folder_is_one_line_naming_it(tmp_path, make, message):
    make(tmp_path)
    result = subprocess.run([sys.executable, str(ROOT / "scripts" / "render_docs.py"),
                             "--results", str(tmp_path)], capture_output=True, text=True)
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and "Traceback" not in result.stderr
    assert f"--results {tmp_path}: " + message.format(d=tmp_path) in result.stderr


@pytest.fixture(scope="module")
def fresh_default_job(tmp_path_factory):
    """`bash scripts/main.sh` from an empty folder: the default job as a newcomer runs it."""
    where = tmp_path_factory.mktemp("default_job")
    result = subprocess.run(["bash", str(ROOT / "scripts" / "main.sh")], cwd=where,
                            capture_output=True, text=True, timeout=1800)
    assert result.returncode == 0, result.stderr[-3000:]
    return where / "results" / "default"


@pytest.mark.slow
def test_a_fresh_default_job_gives_the_readme_byte_for_byte(fresh_default_job):
    """The default job is deterministic given its seeds: a fresh one gives the committed
    extract (every number of the blocks) and the committed figures' bytes."""
    assert render_docs.problems(fresh_default_job) == []
    for name, figure in render_docs.SOURCES["results/default"].figures.items():
        assert (fresh_default_job / figure).read_bytes() == (ROOT / "docs" / "figures" /
                                                              name).read_bytes(), name


@pytest.mark.slow
def test_the_readme_lists_everything_the_default_job_writes(fresh_default_job):
    text = README.read_text()
    tree = re.search(r"```\nresults/default/\n(.*?)```", text, re.DOTALL).group(1)
    for entry in fresh_default_job.iterdir():
        assert f" {entry.name}" in tree, entry.name
    table = text[text.index("| figure | file |"):]
    for png in (fresh_default_job / "figures").rglob("*.png"):
        stem = png.relative_to(fresh_default_job / "figures").with_suffix("")
        # a per-run figure's row names the folder once, its siblings by name
        assert f"`{stem}`" in table or f"`{png.stem}`" in table, stem


def _paper_summary():
    """A paper-preset summary with the keys the paper blocks read (planted numbers)."""
    runs = []
    for N in (200, 400):
        run = {"N": N, "seeds": [1, 2, 3], "phi": 0.4, "alpha": 0.85,
               "rheology": {"reduced_shear_rate_max": 0.27}}
        for key in ("shear_amplitude_over_v0", "E_over_T", "decay_rate", "B"):
            run[key] = {"mean": 2.0, "sem": 0.01}
            run.update({f"{key}_theory": 1.6, f"{key}_hydro": 1.8, f"{key}_rheology": 2.1})
        runs.append(run)
    stiff = render_docs.committed(render_docs.SOURCES["results/default"])["summary"]["stiff_limit"]
    return {"runs": runs, "stiff_limit": stiff,
            "sweep": {"exponent": {"mean": 3.38, "sem": 0.06}, "exponent_theory": 3.0,
                      "exponent_hydro": 3.26, "exponent_rheology": 3.44, "N_fit": [200, 400]}}


def test_the_paper_route_table_shows_each_route_with_its_gap():
    text = render_docs.route_comparison(_paper_summary())
    rows = [line for line in text.splitlines() if line.startswith("| 400 |")]
    assert len(rows) == 4 and not any(line.startswith("| 200 |") for line in text.splitlines())
    assert rows[0] == ("| 400 | A/v̄0 | 2.000 ± 0.010 | 1.6 (-20.0 %) | 1.8 (-10.0 %) | "
                       "2.1 (+5.0 %) |")
    assert "measured ν = 3.380 ± 0.060; zeroth order 3 (-0.38); Navier–Stokes 3.26 (-0.12); " \
           "rheology 3.44 (+0.06)." in text
    sizes = render_docs.closure_sizes(_paper_summary())
    assert "| 400 | 1.8 → 2.1 | 1.8 → 2.1 | 1.8 → 2.1 | 1.8 → 2.1 | 0.27 |" in sizes


def test_the_paper_extract_keeps_the_route_keys_and_checks_the_theory(docs_copy, tmp_path,
                                                                      monkeypatch):
    # the ablation block is the theory's alone: the extract holds it, and --check --results
    # solves it again, so a changed theory is caught like a changed number (here the solve
    # is replaced by a planted one: the real one takes a minute, the slow test below)
    import dataclasses
    results = tmp_path / "results" / "paper"
    results.mkdir(parents=True)
    (results / "config.yaml").write_text("results: results/paper\nphi: 0.4\nalpha: 0.85\n"
                                         "tau_end: 1000\n")
    (results / "summary.json").write_text(json.dumps(_paper_summary()))
    theory = {"text": "| planted ablation |"}
    source = dataclasses.replace(render_docs.SOURCES["results/paper"],
                                 theory=lambda config: {"ablation": theory["text"],
                                                        "inputs": config["tau_end"]})
    monkeypatch.setitem(render_docs.SOURCES, "results/paper", source)
    data = render_docs.extract(results)
    run = data["summary"]["runs"][1]
    assert run["B_rheology"] == 2.1 and run["shear_amplitude_over_v0_hydro"] == 1.8
    assert data["summary"]["sweep"]["exponent_rheology"] == 3.44
    assert data["summary"]["theory"] == {"ablation": "| planted ablation |", "inputs": 1000}
    assert render_docs.ablation(data["summary"]) == "| planted ablation |\n"
    (docs_copy / "docs" / "data" / "paper.json").write_text(
        json.dumps({**data, "date": "2030-01-02"}))
    assert not [p for p in render_docs.problems(results) if "gives other numbers" in p]
    theory["text"] = "| another theory |"
    assert any(p.startswith(f"{results} gives other numbers or figures than")
               for p in render_docs.problems(results))


@pytest.mark.slow
def test_the_committed_ablation_is_what_the_theory_gives():
    data = render_docs.committed(render_docs.SOURCES["results/paper"])
    theory = data["summary"]["theory"]
    from analysis.models.hydrodynamics import ablation_table
    assert ablation_table(**theory["ablation_inputs"]) == theory["ablation"]
