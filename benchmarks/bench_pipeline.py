"""What the pipeline costs beyond its runs (docs/performance.md §7).

    .venv/bin/python benchmarks/bench_pipeline.py [--configfile FILE] [--cores 2] [--json OUT]
        [--label NAME]
    .venv/bin/python benchmarks/bench_pipeline.py --compare BEFORE.json AFTER.json

Runs the job of the config (the default job without --configfile) from empty, in a fresh
temporary working directory (its own results folder and .snakemake/, this project's Snakefile,
the local profile), and prints:
- the efficiency: snakemake wall / (sum of the runs' own wall times / cores), where a run's own
  wall time is its simulate job's (the whole driver process, from snakemake's job record);
- a per-stage table: job wall seconds summed per stage (runs split into the driver's start-up,
  i.e. process start, imports, LAMMPS instance and initial state, outside its session clock, and
  the session: loop, checkpoints, dumps, run.json's wall_seconds_last_session), the analyses,
  the sweep, the figures, the rest; and the snakemake overhead: its wall beyond the busy cores
  (wall - all jobs' seconds / cores);
- the first analyse, sweep and run_figures job run again in-process with the viscosity rebuild
  and the hydrodynamics solve timed (their share of those jobs).
--json writes the numbers as JSON; `--compare A.json B.json ...` prints several side by side
(the before/after table of docs/performance.md §6b).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# stage of each rule (the per-scene rules of `scenes:` under the same stage)
STAGE_OF_RULE = {
    "simulate": "runs", "simulate_scene": "runs", "simulate_stiff_limit": "runs",
    "analyse": "analysis", "analyse_scene": "analysis", "analyse_stiff_limit": "analysis",
    "hydrodynamics": "hydrodynamics", "hydrodynamics_scene": "hydrodynamics",
    "sweep": "sweep (merge)", "stiff_limit_summary": "sweep (merge)",   # the stiff-limit fit
    "theory_figures": "figures", "run_figures": "figures", "run_figures_scene": "figures",
    "sweep_figures": "figures", "sweep_figures_scene": "figures", "diagram_figures": "figures",
    "stiff_limit_figure": "figures", "figures": "figures",
}
RUN_RULES = {rule for rule, stage in STAGE_OF_RULE.items() if stage == "runs"}


def job_records(workdir: Path) -> list[dict]:
    """One record per job ({rule, start, end, outputs}) from snakemake's metadata (one file per
    output; a job's outputs share its start and end)."""
    jobs = {}
    for path in (workdir / ".snakemake" / "metadata").iterdir():
        try:
            meta = json.loads(path.read_text())
        except (OSError, ValueError):
            continue
        if meta.get("starttime") is None or meta.get("endtime") is None:
            continue
        key = (meta["rule"], meta["starttime"], meta["endtime"], meta.get("job_hash"))
        jobs.setdefault(key, {"rule": meta["rule"], "start": meta["starttime"],
                              "end": meta["endtime"], "outputs": 0,
                              "shellcmd": meta.get("shellcmd")})["outputs"] += 1
    return sorted(jobs.values(), key=lambda job: job["start"])


# the analysis functions timed in-process when one job of each replayed rule is run again
# (module, owner, attribute, stage), and the rules replayed
INNER = (
    ("analysis.stages.viscosity", "ShearViscosity", "compute", "viscosity rebuild"),
    ("analysis.models.hydrodynamics", "ShearHydrodynamics", "run", "hydrodynamics solve"),
)
REPLAYED = ("analyse", "sweep", "run_figures")


def replay_child(module: str, argv: list) -> None:
    """Run `python -m module argv` in this process with the INNER functions timed; prints
    {"total": s, "stages": {stage: s}}."""
    import contextlib
    import importlib
    import io

    sys.path.insert(0, str(ROOT))
    from benchmarks.bench_stages import StageClock

    clock = StageClock()
    for module_name, owner, attribute, stage in INNER:
        target = getattr(importlib.import_module(module_name), owner)
        setattr(target, attribute, clock.wrap(getattr(target, attribute), stage))
    start = time.perf_counter()
    with contextlib.redirect_stdout(io.StringIO()):
        importlib.import_module(module).main(argv)
    print(json.dumps({"total": time.perf_counter() - start, "stages": clock.seconds}))


def replayed_command(shellcmd: str) -> tuple[str, list]:
    """(module, argv) of a rule's `{PY} -m MODULE ARGS > LOG 2>&1` command."""
    import shlex

    words = shlex.split(shellcmd.split(" > ")[0])
    at = words.index("-m")
    return words[at + 1], words[at + 2:]


def replay(workdir: Path, jobs: list[dict]) -> dict:
    """{rule: {"total", "stages"}}: the first job of each REPLAYED rule run again in a child
    with the viscosity rebuild and the hydrodynamics timed (their share of that job)."""
    out = {}
    for rule in REPLAYED:
        job = next((j for j in jobs if j["rule"] == rule and j.get("shellcmd")), None)
        if job is None:
            continue
        module, argv = replayed_command(job["shellcmd"])
        done = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--replay", module,
                               *argv], cwd=workdir, capture_output=True, text=True)
        if done.returncode == 0:
            out[rule] = json.loads(done.stdout.splitlines()[-1])
    return out


def run_folders(results: Path) -> list[Path]:
    return sorted(p.parent for p in results.rglob("run.complete"))


def session_seconds(results: Path) -> float:
    """Sum over the runs of the driver's own session clock (run.json wall_seconds_last_session:
    from its lock to complete, i.e. loop, checkpoints, dumps, tables)."""
    return sum(json.loads((d / "run.json").read_text()).get("wall_seconds_last_session", 0.0)
               for d in run_folders(results))


def stage_table(jobs: list[dict], wall: float, cores: int, sessions: float,
                replays: dict) -> dict:
    """{"efficiency", "wall", "run_seconds", "jobs", "stages": {stage: [seconds, jobs]}}."""
    stages = {}
    for job in jobs:
        stage = STAGE_OF_RULE.get(job["rule"], "other (records, config snapshot, ...)")
        entry = stages.setdefault(stage, [0.0, 0])
        entry[0] += job["end"] - job["start"]
        entry[1] += 1
    runs = stages.get("runs", [0.0, 0])[0]
    busy = sum(seconds for seconds, _ in stages.values())
    table = {}
    if "runs" in stages:
        n_runs = stages["runs"][1]
        table["runs: start-up (process, imports, LAMMPS, initial state)"] = [
            max(runs - sessions, 0.0), n_runs]
        table["runs: session (loop, checkpoints, dumps, tables)"] = [sessions, n_runs]
    for stage, value in stages.items():
        if stage != "runs":
            table[stage] = value
    table["snakemake overhead (wall - busy seconds / cores)"] = [wall - busy / cores, 0]
    return {"efficiency": wall / (runs / cores) if runs else float("nan"), "wall": wall,
            "cores": cores, "run_seconds": runs, "busy_seconds": busy, "jobs": len(jobs),
            "stages": table, "replayed": replays}


def render(result: dict) -> str:
    lines = [f"| stage | jobs | seconds (summed over jobs) |", "| --- | --- | --- |"]
    for stage, (seconds, count) in result["stages"].items():
        lines.append(f"| {stage} | {count or ''} | {seconds:.1f} |")
    if result["replayed"]:
        lines += ["", "| one job replayed in-process | seconds | viscosity rebuild | "
                      "hydrodynamics solve |", "| --- | --- | --- | --- |"]
        for rule, timing in result["replayed"].items():
            inner = [timing["stages"].get(stage, 0.0) for *_, stage in INNER]
            lines.append(f"| {rule} | {timing['total']:.1f} | {inner[0]:.1f} | {inner[1]:.1f} |")
    lines += ["", f"snakemake wall {result['wall']:.1f} s for {result['jobs']} jobs; the runs' "
                  f"own wall {result['run_seconds']:.1f} s over {result['cores']} cores = "
                  f"{result['run_seconds'] / result['cores']:.1f} s: efficiency "
                  f"{result['efficiency']:.2f}"]
    return "\n".join(lines)


def compare(results: list[dict]) -> str:
    """Markdown: the stages (seconds summed over jobs) and the efficiency of several
    measurements (--json files) side by side, in their order."""
    stages = list(dict.fromkeys(stage for r in results for stage in r["stages"]))
    head = " | ".join(f"{r['label'] or r['date']} ({r['date']}, load {r['load_start']:.0f}-"
                      f"{r['load_end']:.0f})" for r in results)
    lines = [f"| stage: seconds summed over jobs (jobs) | {head} |",
             "| --- |" + " --- |" * len(results)]
    for stage in stages:
        cells = []
        for r in results:
            seconds, count = r["stages"].get(stage, (0.0, 0))
            cells.append(f"{seconds:.1f}" + (f" ({count})" if count else ""))
        lines.append(f"| {stage} | " + " | ".join(cells) + " |")
    for name, key, fmt in (("snakemake wall s", "wall", ".1f"), ("jobs", "jobs", "d"),
                           ("the runs' own wall s", "run_seconds", ".1f"),
                           ("**efficiency** (wall / (runs / cores))", "efficiency", ".2f")):
        lines.append(f"| {name} | " + " | ".join(format(r[key], fmt) for r in results) + " |")
    return "\n".join(lines)


def pipeline(configfile: Path | None, cores: int, keep: Path | None = None) -> dict:
    """Run the job from empty in a temporary working directory; its timings (stage_table)."""
    workdir = Path(tempfile.mkdtemp(prefix="bench_pipeline_")) if keep is None else keep
    results = "results"
    command = [str(ROOT / ".venv" / "bin" / "snakemake"), "--snakefile", str(ROOT / "Snakefile"),
               "--profile", str(ROOT / "profiles" / "local"), "--cores", str(cores),
               "--directory", str(workdir)]
    if configfile is not None:
        command += ["--configfile", str(configfile.resolve())]
    command += ["--config", f"results={results}"]
    env = {**os.environ, "PATH": f"{ROOT / 'scripts' / 'local-path'}:{os.environ['PATH']}"}
    try:
        start = time.perf_counter()
        done = subprocess.run(command, cwd=workdir, env=env, capture_output=True, text=True)
        wall = time.perf_counter() - start
        if done.returncode != 0:
            raise SystemExit(f"bench_pipeline: snakemake failed (status {done.returncode}):\n"
                             + done.stderr[-3000:])
        out = workdir / results
        jobs = job_records(workdir)
        result = stage_table(jobs, wall, cores, session_seconds(out), replay(workdir, jobs))
        return result
    finally:
        if keep is None:
            shutil.rmtree(workdir, ignore_errors=True)


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["--replay"]:
        replay_child(argv[1], argv[2:])
        return 0
    if argv[:1] == ["--compare"]:     # --compare A.json B.json ...: the table of several
        print(compare([json.loads(Path(p).read_text()) for p in argv[1:]]))
        return 0
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--configfile", type=Path, default=None,
                        help="the job's config (default: the embedded default job)")
    parser.add_argument("--cores", type=int, default=2)
    parser.add_argument("--json", type=Path, default=None, help="also write the numbers here")
    parser.add_argument("--label", default="", help="a name for this measurement in the JSON")
    args = parser.parse_args(argv)
    if args.cores < 1:
        print(f"bench_pipeline: --cores must be >= 1, got {args.cores}", file=sys.stderr)
        return 2
    if args.configfile is not None and not args.configfile.is_file():
        print(f"bench_pipeline: --configfile {args.configfile}: no such file", file=sys.stderr)
        return 2
    load = os.getloadavg()[0]
    started = time.strftime("%d %b %Y %H:%M UTC", time.gmtime())
    result = pipeline(args.configfile, args.cores)
    result.update({"label": args.label, "config": str(args.configfile or "config.yaml"),
                   "date": started,
                   "load_start": load, "load_end": os.getloadavg()[0]})
    print(f"# bench_pipeline {result['config']}, {result['date']}, load average "
          f"{load:.2f} (start) {result['load_end']:.2f} (end)")
    print(render(result))
    if args.json is not None:
        args.json.write_text(json.dumps(result, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
