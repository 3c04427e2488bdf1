"""The layers of analysis/ (ARCHITECTURE.md "Layers of analysis/"): every import between its
sub-packages, at module top or inside a function, goes down, never up.

    io, fitting, measure, models   the base: file formats, fits, per-frame kernels, models
    stages                         what runs or aggregates (writes analysis.json, summary.json)
    present                        figures and reports, drawn from stored results

Inside the base, io imports no other layer and fitting only io (both are pure); measure and
models may use each other (regimes classifies with the theory's k*, the hydrodynamics transforms
with fourier's FFT) but no two modules import each other.
"""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ANALYSIS = ROOT / "analysis"

RANK = {"io": 0, "fitting": 0, "measure": 0, "models": 0, "stages": 1, "present": 2}
# what a base layer may import besides itself (None: any base layer)
BASE_ALLOWED = {"io": set(), "fitting": {"io"}, "measure": None, "models": None}
# present modules that import a stage: the run figures read the stored 1D hydrodynamics through
# its product's reader (hydro.json); the report analyses a run that has no analysis.json yet
PRESENT_READS_A_STAGE = {
    "analysis.present.figures.run_figures": {"analysis.stages.hydro_product"},
    "analysis.present.report": {"analysis.stages.analyse"},
}


def module_name(path: Path, root: Path) -> str:
    parts = path.relative_to(root).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imported(tree: ast.AST) -> list[tuple[str, int, bool]]:
    """(module, line, inside a function) of every `import analysis...` / `from analysis...`."""
    out = []

    def visit(node, in_function):
        for child in ast.iter_child_nodes(node):
            inner = in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef))
            if isinstance(child, ast.Import):
                out.extend((a.name, child.lineno, in_function) for a in child.names
                           if a.name.split(".")[0] == "analysis")
            elif isinstance(child, ast.ImportFrom) and (child.module or "").split(".")[0] == "analysis":
                # `from analysis.measure import fourier` imports analysis.measure.fourier
                out.extend((f"{child.module}.{a.name}" if child.module.count(".") == 1
                            else child.module, child.lineno, in_function) for a in child.names)
            visit(child, inner)
    visit(tree, False)
    return out


def layer_of(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in RANK else None


def violations(root: Path) -> list[str]:
    """Each import of the package under root (its parent holds `analysis/`) that breaks a rule."""
    problems = []
    for path in sorted(root.rglob("*.py")):
        source = module_name(path, root.parent)
        here = layer_of(source)
        for target, line, in_function in imported(ast.parse(path.read_text())):
            there = layer_of(target)
            where = f"{path.relative_to(root.parent)}:{line}: {source} imports {target}"
            if in_function:
                problems.append(f"{where} inside a function (imports go at module top)")
            if here is None or there is None or here == there:
                continue
            if RANK[there] > RANK[here]:
                problems.append(f"{where}: upward ({here} is below {there})")
            elif here in BASE_ALLOWED and BASE_ALLOWED[here] is not None \
                    and there not in BASE_ALLOWED[here]:
                problems.append(f"{where}: {here} may import only {sorted(BASE_ALLOWED[here])}")
            elif here == "present" and there == "stages" \
                    and target not in PRESENT_READS_A_STAGE.get(source, ()):
                problems.append(f"{where}: present reads stored results, it runs no stage")
    return problems


def test_every_analysis_module_sits_in_a_layer():
    loose = [module_name(p, ROOT) for p in sorted(ANALYSIS.rglob("*.py"))
             if layer_of(module_name(p, ROOT)) is None
             and p.name not in ("__init__.py", "__main__.py")]
    assert loose == []


def test_the_layers_import_downward_only():
    assert violations(ANALYSIS) == []


@pytest.mark.parametrize("layer, line, message", [
    ("measure", "from analysis.stages import sweep", "upward"),
    ("stages", "from analysis.present import report", "upward"),
    ("io", "from analysis.fitting import fits", "io may import only []"),
    ("present", "from analysis.stages import sweep", "runs no stage"),
    ("models", "def f():\n    from analysis.measure import fourier", "inside a function"),
])
def test_a_planted_import_against_the_rules_is_caught(tmp_path, layer, line, message):
    package = tmp_path / "analysis" / layer
    package.mkdir(parents=True)
    (package / "planted.py").write_text(line + "\n")
    found = violations(tmp_path / "analysis")
    assert len(found) == 1 and message in found[0], found
