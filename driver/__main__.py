"""Command line of the driver.

    [mpiexec -n P] python -m driver run --out RUN --N 400 --phi 0.4 --alpha 0.85 --seed 1 \\
        --kappa 0.01 --steps-per-contact 50 --tau-end 600 [--t-end X] [--E-end X] \\
        --dump-tau 100 200 600 [--chunk-tau 0.25] [--rescale omega|energy|none]

Running the same command again resumes from the last checkpoint, or does nothing when the run is
complete. Defaults are those of driver.settings.RunSettings.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import fields

from driver.plugin import PLUGIN_CHANGED
from driver.settings import RunSettings

# command-line flag -> RunSettings field (every field is settable)
_FLAG_NAMES = {f.name: "--" + f.name.replace("_", "-") for f in fields(RunSettings)}


def _parser() -> argparse.ArgumentParser:
    defaults = RunSettings()
    parser = argparse.ArgumentParser(prog="python -m driver",
                                     description="Freely cooling inelastic hard disks in LAMMPS")
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("convergence", help="stiffness-convergence check (python -m driver convergence -h)",
                   add_help=False)
    run = sub.add_parser("run", help="run (or resume) one freely cooling gas into a folder")
    run.add_argument("--out", required=True, help="run folder (created; resumed if it exists)")
    for f in fields(RunSettings):
        flag = _FLAG_NAMES[f.name]
        default = getattr(defaults, f.name)
        if f.name == "dump_tau":
            run.add_argument(flag, type=float, nargs="*", default=list(default),
                             help="τ values at which to dump the particles")
        elif f.name in ("tau_end", "t_end", "E_end"):
            run.add_argument(flag, type=_optional_float, default=default,
                             help=f"stop criterion (default {default}; 'none' to disable)")
        elif isinstance(default, bool):
            run.add_argument(flag, type=_yes_no, default=default, metavar="yes|no",
                             help=f"default {'yes' if default else 'no'}")
        elif f.name == "rescale":
            run.add_argument(flag, choices=("omega", "energy", "none"), default=default,
                             help=f"rescaling rule (default {default})")
        else:
            kind = int if isinstance(default, int) and not isinstance(default, bool) else float
            run.add_argument(flag, type=kind, default=default, help=f"default {default}")
    run.add_argument("--no-rescale", action="store_true", help="same as --rescale none")
    run.add_argument("--progress-seconds", type=float, default=5.0,
                     help="seconds between progress lines on stderr")
    run.add_argument("--stop-after-chunks", type=int, default=None,
                     help="debug: stop (as if killed) after this many chunks of this session")
    run.add_argument("--plugin", default=None, help="path of ihsdiskplugin.so")
    run.add_argument("--plugin-changed", choices=PLUGIN_CHANGED, default="refuse",
                     help="what to do with a run folder made by another build of the plugin "
                          "(default refuse; the pipeline restarts it)")
    return parser


def _yes_no(text: str) -> bool:
    if text.lower() in ("yes", "true", "1"):
        return True
    if text.lower() in ("no", "false", "0"):
        return False
    raise argparse.ArgumentTypeError(f"expected yes or no, got {text!r}")


def _optional_float(text: str):
    return None if text.lower() == "none" else float(text)


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv and argv[0] == "convergence":        # its own options: python -m driver convergence -h
        from driver.convergence import main as convergence_main
        return convergence_main(argv[1:])
    args = _parser().parse_args(argv)
    values = {f.name: getattr(args, f.name) for f in fields(RunSettings)}
    if args.no_rescale:
        values["rescale"] = "none"
    values["dump_tau"] = tuple(values["dump_tau"])
    try:
        settings = RunSettings(**values)
    except ValueError as error:
        print(f"python -m driver run: {error}", file=sys.stderr)
        return 2
    from mpi4py import MPI
    from driver.run import CoolingRun
    try:
        CoolingRun(settings, args.out, MPI.COMM_WORLD, progress_seconds=args.progress_seconds,
                   stop_after_chunks=args.stop_after_chunks, plugin=args.plugin,
                   plugin_changed=args.plugin_changed).compute()
    except ValueError as error:       # e.g. the folder holds a run with other settings
        if MPI.COMM_WORLD.Get_rank() == 0:
            print(f"python -m driver run: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
