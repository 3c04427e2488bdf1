"""LAMMPS loop settings of the cooling scene against its own (docs/performance.md §4b).

    .venv/bin/python benchmarks/bench_loop.py [--repeats 5] [--variants base,skin0.15,...] \\
        [--go bare,yes] [driver run options; default the 1 % target's setting at alpha 0.85]

Each variant is lammps_inputs/in.cooling_gas with one setting changed (VARIANTS: a neighbour
skin, the neighbour check interval, spatial sorting, the ghost cutoff), written to a scratch
copy; `go bare` runs the bare loop of tau_end n_c / kappa steps (the scene's at the Enskog
rate), `go yes` the whole scene with fix ihs/rescale (plain lmp). Rounds interleave every variant (the shared machine's load hits all
alike); printed: CPU medians, each variant over `base` taken within a round, and what the
physics gives (contact onsets and the spring/kinetic energy of the bare loop; tau, E_real,
chunks of the scene), which a setting that misses no contact leaves at round-off.
"""

from __future__ import annotations

import argparse
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from benchmarks.bench_edmd import settings_of  # noqa: E402
from benchmarks.process_clock import medians, paired_ratio, timed_process  # noqa: E402

SCRIPT = ROOT / "lammps_inputs" / "in.cooling_gas"
NEIGH = "neigh_modify    delay 0 every 1 check yes"
SORT = "atom_modify     map array sort 0 0"
COMM = "comm_modify     vel yes"
# name: ({-var overrides}, [(line of the script, its replacement)])
VARIANTS = {
    "base": ({}, []),
    "skin0.1": ({"skin": "0.1"}, []),
    "skin0.15": ({"skin": "0.15"}, []),
    "skin0.4": ({"skin": "0.4"}, []),
    "every2": ({}, [(NEIGH, "neigh_modify    delay 0 every 2 check yes")]),
    "every5": ({}, [(NEIGH, "neigh_modify    delay 0 every 5 check yes")]),
    # a rebuild every K steps, unchecked: no missed contact while 2 K v_max dt <= skin
    "rebuild10": ({}, [(NEIGH, "neigh_modify    delay 0 every 10 check no")]),
    "rebuild20": ({}, [(NEIGH, "neigh_modify    delay 0 every 20 check no")]),
    "sort1000": ({}, [(SORT, "atom_modify     map array sort 1000 1.0")]),
    "comm2": ({}, [(COMM, "comm_modify     vel yes cutoff 2.0")]),
}
DEFAULT_OPTIONS = ["--kappa", "0.01", "--steps-per-contact", "5", "--calibrate", "yes"]


def variant_script(name: str, folder: Path) -> Path:
    text = SCRIPT.read_text()
    for old, new in VARIANTS[name][1]:
        if old not in text:
            raise SystemExit(f"bench_loop: variant {name}: line {old!r} not in {SCRIPT.name}")
        text = text.replace(old, new)
    path = folder / f"in.{name}"
    path.write_text(text)
    return path


def command(options: list, data: Path, go: str, steps: int, name: str, folder: Path) -> list:
    extra = ["--go", "bare", "--bare-steps", str(steps)] if go == "bare" else []
    printed = subprocess.run([sys.executable, "-m", "driver", "lmp-command", "--data", str(data),
                              *extra, *options], cwd=ROOT, check=True, capture_output=True,
                             text=True).stdout
    words = shlex.split(printed)
    words[words.index("-in") + 1] = str(variant_script(name, folder))
    for var, value in VARIANTS[name][0].items():
        words[words.index(var, words.index("-var")) + 1] = value
    return words + ["-log", str(folder / f"log.{go}.{name}"), "-screen", "none"]


def physics(go: str, log: Path) -> str:
    """What the run ends with: the bare loop's last thermo row, the scene's final print."""
    text = log.read_text()
    if go == "yes":
        # the last match: the log echoes the print command before its output
        return re.findall(r"cooling gas: finished .*", text)[-1].split("at ", 1)[1]
    rows = [line for line in text.splitlines() if re.match(r"\s*\d+\s+[-\d.e+]+\s", line)]
    return "step ke spring onsets loss contacts: " + " ".join(rows[-1].split())


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--variants", default=",".join(VARIANTS))
    parser.add_argument("--go", default="bare,yes")
    args, options = parser.parse_known_args(argv)
    options = options or DEFAULT_OPTIONS
    names = args.variants.split(",")
    unknown = [n for n in names if n not in VARIANTS]
    if unknown or "base" not in names:
        raise SystemExit(f"bench_loop: --variants must include base and name only "
                         f"{', '.join(VARIANTS)}; got {args.variants}")
    settings = settings_of(options)
    steps = round(settings.tau_end * settings.steps_per_contact / settings.kappa)
    load = os.getloadavg()[0]
    scratch = Path(tempfile.mkdtemp(prefix="bench_loop_"))
    try:
        data = scratch / "init.data"
        subprocess.run([sys.executable, "-m", "driver", "lmp-command", "--data", str(data),
                        *options], cwd=ROOT, check=True, capture_output=True)
        runs = {(go, n): command(options, data, go, steps, n, scratch)
                for go in args.go.split(",") for n in names}
        times = {key: [] for key in runs}
        for round_index in range(args.repeats + 1):       # round 0: warm-up, untimed
            for key, cmd in runs.items():
                timing = timed_process(cmd, cwd=ROOT)
                if round_index:
                    times[key].append(timing)
        print(f"# bench_loop {' '.join(options)}, {args.repeats} rounds, bare steps {steps}, "
              f"{time.strftime('%d %b %Y %H:%M UTC', time.gmtime())}, load average {load:.2f} "
              f"(start) {os.getloadavg()[0]:.2f} (end)")
        print("| go | variant | CPU s | / base (CPU, pair by pair) | wall s | ends with |")
        print("| --- | --- | --- | --- | --- | --- |")
        for go, name in runs:
            wall, cpu = medians(times[go, name])
            r = paired_ratio(times[go, name], times[go, "base"], 1)
            print(f"| {go} | {name} | {cpu:.3f} | {r[0]:.3f}x ({r[1]:.2f}-{r[2]:.2f}) | "
                  f"{wall:.3f} | {physics(go, scratch / f'log.{go}.{name}')} |")
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
