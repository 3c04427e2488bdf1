"""Plan-time checks of a results folder, for the pipeline (workflow/rules/common.smk,
product_checks.smk and settings_records.smk call these; plain functions, tested in
tests/test_plan_checks.py).

* Settings records: what a family of outputs was made with, as a file named by its content
  (``settings/<family>.<digest>.json``). A changed setting is a record that does not exist yet,
  so snakemake plans the rule that writes it and reruns whatever reads it; planning itself
  (``-n`` too, a read-only folder too) writes nothing.
* Product checks: every existing product is checked before it is trusted (a JSON file that does
  not parse, a finished run whose dump is missing or cut, a figure file cut short). A damaged
  product is made again by its own rule; a damaged run is moved aside and redone from its seed
  (the driver says "already complete" to a folder whose run.json says so, whatever its dumps;
  the run is deterministic given its seed, so the redone files are byte-identical).
* One sweep per folder: the run folders of a results folder that a config leaves out.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
from pathlib import Path

DIGEST_LENGTH = 12
RECORD_NAME = re.compile(rf"^(?P<family>.+)\.(?P<digest>[0-9a-f]{{{DIGEST_LENGTH}}})\.json$")
MARKER = "run.complete"         # the simulate rule's output in a run folder
DAMAGED = "damaged"             # <results>/damaged/<the run's path>: runs moved aside
PNG_START, PNG_END = b"\x89PNG\r\n\x1a\n", b"IEND\xaeB`\x82"


# ---------------------------------------------------------------- settings records
def record_text(values) -> str:
    return json.dumps(values, sort_keys=True, indent=1) + "\n"


def record_path(settings_dir, family, values) -> tuple[str, str]:
    """(path, text) of the record of `values` for `family`: the path holds the text's digest."""
    text = record_text(values)
    digest = hashlib.sha256(text.encode()).hexdigest()[:DIGEST_LENGTH]
    return f"{settings_dir}/{family}.{digest}.json", text


def write_record(path, text) -> None:
    """Write the record, then remove the family's other records: a record left from an older
    setting would make outputs of a later one look up to date when the setting comes back. The
    records of earlier versions (<family>.json, no digest) go too."""
    path = Path(path)
    family = RECORD_NAME.match(path.name)["family"]
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f"{path.name}.tmp.{os.getpid()}")
    tmp.write_text(text)
    os.replace(tmp, path)
    for other in path.parent.glob("*.json"):
        match = RECORD_NAME.match(other.name)
        if other != path and (match is None or match["family"] == family):
            other.unlink(missing_ok=True)


# ---------------------------------------------------------------- product checks
def json_damage(path) -> str | None:
    """Why the JSON file cannot be trusted; None when it parses to an object or is missing (a
    missing output is made by its rule anyway)."""
    try:
        text = Path(path).read_bytes().decode()
        value = json.loads(text)
    except FileNotFoundError:
        return None
    except OSError as error:
        return f"cannot be read ({error.strerror})"
    except ValueError as error:         # UnicodeDecodeError is one
        return f"does not parse ({error})"
    if not isinstance(value, dict):
        return f"holds a JSON {type(value).__name__}, not an object"
    return None


def json_folder_damage(folder, name) -> str | None:
    """A directory output holding the JSON file `name` (a hydro/<scene>/N<N> folder): the file
    missing from the folder, or its json_damage; None when whole or the folder is missing."""
    folder = Path(folder)
    if not folder.is_dir():
        return None
    if not (folder / name).is_file():
        return f"{name} is missing"
    why = json_damage(folder / name)
    return None if why is None else f"{name} {why}"


def yaml_damage(path) -> str | None:
    """json_damage for a YAML file (the config snapshot)."""
    import yaml
    try:
        value = yaml.safe_load(Path(path).read_bytes().decode())
    except FileNotFoundError:
        return None
    except (OSError, ValueError, yaml.YAMLError) as error:
        return f"does not parse ({str(error).splitlines()[0]})"
    return None if isinstance(value, dict) else "does not hold a mapping"


def figure_damage(path) -> str | None:
    """Why a PNG or PDF figure file cannot be trusted (cut short, empty); None when whole or
    missing."""
    path = Path(path)
    try:
        size = path.stat().st_size
        with open(path, "rb") as f:
            head = f.read(8)
            f.seek(max(size - 1024, 0))
            tail = f.read()
    except FileNotFoundError:
        return None
    except OSError as error:
        return f"cannot be read ({error.strerror})"
    if path.suffix == ".png":
        whole = head == PNG_START and tail.endswith(PNG_END)
    else:
        whole = head.startswith(b"%PDF-") and b"%%EOF" in tail
    return None if whole else f"is not a whole {path.suffix[1:].upper()} file ({size} bytes)"


def figure_folder_damage(folder) -> str | None:
    """A folder of figures (PNG + PDF of each): a damaged file, a PNG without its PDF or the
    other way round, or no figure at all; None when whole or missing."""
    folder = Path(folder)
    if not folder.is_dir():
        return None
    files = sorted(p for p in folder.iterdir() if p.suffix in (".png", ".pdf"))
    if not files:
        return "holds no figure"
    stems = {p.stem for p in files}
    for stem in sorted(stems):
        for ext in (".png", ".pdf"):
            file = folder / f"{stem}{ext}"
            if not file.is_file():
                return f"{file.name} is missing (its {'PDF' if ext == '.png' else 'PNG'} is there)"
            why = figure_damage(file)
            if why:
                return f"{file.name} {why}"
    return None


def html_damage(path) -> str | None:
    """A report page cut short (no closing tag); None when whole or missing."""
    try:
        tail = Path(path).read_bytes()[-64:]
    except FileNotFoundError:
        return None
    except OSError as error:
        return f"cannot be read ({error.strerror})"
    return None if b"</html>" in tail else "is cut short (no closing </html>)"


def run_finished(folder) -> bool:
    """The run folder holds a finished run: the simulate marker, or run.json "complete"."""
    folder = Path(folder)
    if (folder / MARKER).is_file():
        return True
    try:
        return json.loads((folder / "run.json").read_text()).get("status") == "complete"
    except (OSError, ValueError, AttributeError):
        return False


def run_damage(folder) -> tuple[str, bool] | None:
    """Why a finished run cannot be trusted, and whether its folder must be redone from the
    seed (True: run.json missing or corrupt, or "complete" with a dump missing or cut, a cut
    table...; the driver would call it complete) or only the marker dropped so that the driver
    resumes it (False: a marker beside a run.json that is not "complete"). None: not finished
    (the driver resumes it), or whole. The completeness test is the analysis' own
    (analysis/io/reading.py partial_reasons)."""
    from analysis.io import reading

    folder = Path(folder)
    if not run_finished(folder):
        return None
    why = json_damage(folder / "run.json")
    if not (folder / "run.json").is_file():
        why = "run.json is missing"
    if why:
        return (why if why.startswith("run.json") else f"run.json {why}"), True
    settings = reading.read_settings(folder)
    if settings.get("status") != "complete":
        return (f"{MARKER} is there but run.json status is {settings.get('status')!r}"), False
    try:
        reasons = reading.partial_reasons(folder, settings)
    except (OSError, ValueError) as error:
        reasons = [str(error)]
    if not reasons:
        return None
    prefix = f"{folder}/"
    shown = [r.replace(prefix, "") for r in reasons]
    more = f" (and {len(shown) - 1} more)" if len(shown) > 1 else ""
    return shown[0] + more, True


def moved_aside_path(results, folder) -> Path:
    """Where a damaged run folder goes: <results>/damaged/<its path in results>."""
    return Path(results) / DAMAGED / Path(folder).relative_to(results)


def run_repair(results, folder, reason) -> tuple[str, Path | None]:
    """(the line said, where the damaged run folder goes) for a run to redo; the place is None
    when the run was redone once already (its first copy is still there): a second redo would
    not help, and the line says where to look."""
    target = moved_aside_path(results, folder)
    if target.exists():
        return (f"{folder}: {reason}; it was redone once already (the first copy is in "
                f"{target}): not redone again; see its log (delete {target} to redo it)"), None
    return (f"{folder}: {reason}: moved aside to {target} (when the jobs start); the run is "
            f"redone from its seed"), target


def apply_repair(repair: dict) -> None:
    """What a planned repair does before its rule reruns: the damaged run folder `move` moved
    to `to`; the stale files and folders `remove` removed."""
    if repair.get("move"):
        source, target = Path(repair["move"]), Path(repair["to"])
        target.parent.mkdir(parents=True, exist_ok=True)
        if source.exists():
            shutil.move(str(source), str(target))
    for stale in repair.get("remove", []):
        stale = Path(stale)
        if stale.is_dir():
            shutil.rmtree(stale)
        else:
            stale.unlink(missing_ok=True)


# ---------------------------------------------------------------- one sweep per folder
RUN_GLOBS = ("runs/N*/seed*", "scenes/*/runs/N*/seed*")


def folder_runs(results) -> list[str]:
    """The sweep's run folders present in `results` (those holding a run.json), as paths
    spelled like the pipeline's (<results>/runs/N<N>/seed<s>, or under scenes/<id>/)."""
    results = Path(results)
    found = {str(results / p.parent.relative_to(results)) for pattern in RUN_GLOBS
             for p in results.glob(f"{pattern}/run.json")}
    return sorted(found)


def runs_left_out(results, wanted) -> list[str]:
    """The run folders of `results` that the config's run folders `wanted` do not include."""
    wanted = {os.path.normpath(w) for w in wanted}
    return [f for f in folder_runs(results) if os.path.normpath(f) not in wanted]


def sizes_and_seeds(folders) -> tuple[list[int], list[int]]:
    """The N and seeds that run folders (…/N<N>/seed<s>) spell."""
    pairs = [re.search(r"N(\d+)/seed(\d+)$", str(f)) for f in folders]
    pairs = [m for m in pairs if m]
    return sorted({int(m[1]) for m in pairs}), sorted({int(m[2]) for m in pairs})


def read_only_line(results, access=os.access) -> str | None:
    """The plan-time line for a results folder that cannot be written (None: it can, or it is
    not there yet)."""
    if not Path(results).is_dir() or access(results, os.W_OK):
        return None
    return (f"{results} cannot be written (read-only): planned and reported as it is; a run "
            f"that must write there stops before its first job (make it writable, or give "
            f"another `results:` folder)")


def unwritable(paths, access=os.access) -> list[str]:
    """The nearest existing folder of each path that cannot be written (each once)."""
    bad = []
    for path in paths:
        folder = Path(path).parent
        while not folder.exists() and folder != folder.parent:
            folder = folder.parent
        if not access(folder, os.W_OK) and str(folder) not in bad:
            bad.append(str(folder))
    return bad


def main(argv=None) -> int:
    """`python -m workflow.plan_checks record PATH TEXT` writes a settings record (rule
    write_settings_record, settings_records.smk)."""
    import argparse

    parser = argparse.ArgumentParser(prog="python -m workflow.plan_checks")
    parser.add_argument("action", choices=("record",))
    parser.add_argument("path")
    parser.add_argument("text")
    args = parser.parse_args(argv)
    write_record(args.path, args.text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
