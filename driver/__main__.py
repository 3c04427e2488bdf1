"""Command line of the driver.

    [mpiexec -n P] python -m driver run --out RUN [--N 400 --phi 0.4 --alpha 0.85 --seed 1] \\
        [--kappa 0.01 --steps-per-contact 10 --calibrate yes] [--tau-end 600] [--t-end X] \\
        [--E-end X] [--dump-tau 100 200 600] [--chunk-tau 0.25] [--rescale omega|energy|none]

Running the same command again resumes from the last checkpoint, or does nothing when the run is
complete (with a larger --tau-end it runs on from the last checkpoint before the end). SIGTERM,
SIGINT or SIGHUP: a checkpoint at the next chunk end, run.json "interrupted", exit status 128 +
the signal's number. Defaults are those of driver.settings.RunSettings: the pipeline's default
run (its accuracy preset and dumps), so `python -m driver run --out RUN --N 400` is the
pipeline's run.
"""

from __future__ import annotations

import argparse
import os
import sys
from dataclasses import fields

# One BLAS thread per process, set before numpy is first imported: each MPI rank has its core,
# and the driver's few array operations left numpy's OpenBLAS threads spinning on the other
# core, 8 % of a run's CPU at N = 400 (docs/performance.md §4c). An explicit setting is kept.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from driver.checkpoint import CHECKPOINT_MINUTES  # noqa: E402  (after the BLAS setting)
from driver.lammps_paths import LammpsPathError, check_lammps_path  # noqa: E402
from driver.plugin import PLUGIN_CHANGED  # noqa: E402
from driver.settings import DEFAULT_DUMP_TAU, DEFAULT_PRESET, RunSettings  # noqa: E402
from physics.contracts import DUMP_FORMATS  # noqa: E402

# command-line flag -> RunSettings field (every field is settable)
_FLAG_NAMES = {f.name: "--" + f.name.replace("_", "-") for f in fields(RunSettings)}

# What each setting means, with its unit (σ = m = T0 = 1; τ = collisions per particle). The
# allowed ranges are checked by driver/settings.py, whose message names them.
_HELP = {
    "N": "number of disks",
    "phi": "area (packing) fraction N*pi/(4 L^2); sets the box side L",
    "alpha": "coefficient of normal restitution, in (0, 1]",
    "seed": "seed of the initial state (positions and Maxwellian velocities)",
    "kappa": "contact fraction t_c*omega: contact time over mean free time at T_ref "
             "(accuracy; hard disks are kappa -> 0)",
    "steps_per_contact": "time steps per contact n_c = t_c/dt (integration accuracy)",
    "T_ref": "temperature (units of T0) the velocity rescaling holds the simulation near",
    "tau_end": "stop at this many collisions per particle (a larger value given to a complete "
               "run carries it on from its last checkpoint before the end)",
    "t_end": "stop at this real time, in sigma*(m/T0)^(1/2)",
    "E_end": "stop once the real kinetic energy per particle is below this, in T0",
    "dump_tau": "collisions per particle at which the particles are dumped (dumps/); "
                "--dump-tau with no value: no dumps",
    "dump_format": "format of the dumps: text, or gz (the same text gzip-compressed, ~3x "
                   "smaller, for large N)",
    "chunk_tau": "collisions per particle between velocity rescalings (and the late spacing "
                 "of timeseries.csv records)",
    "record_tau_first": "collisions per particle of the first record of timeseries.csv; "
                        "records are then log-spaced until their spacing reaches chunk_tau",
    "records_per_decade": "log-spaced records per decade of tau at early times",
    "rescale": "rescaling rule: omega holds the collision rate, energy the kinetic energy, "
               "none runs the unrescaled soft-disk gas (for tests)",
    "smoothing_tau": "collisions per particle over which the measured collision rate is "
                     "smoothed before it sets the rescaling factor",
    "checkpoint_every": "chunks between checkpoints (a killed run resumes from the last one; "
                        "see also --checkpoint-minutes)",
    "skin": "neighbour-list skin, in sigma",
    "calibrate": "tune the dashpot so that the discrete collision at this dt has restitution "
                 "alpha (yes: removes the O(dt) restitution error)",
    "accuracy": "relative error bound on the collision and cooling rates, in (0, 1), or a "
                "preset name (fast, balanced, precise): sets kappa, steps-per-contact and "
                "calibrate to the cheapest setting of the trade table meeting it at this alpha "
                "and phi (driver/trade_table.py), over any given",
}


def _help(name: str, default) -> str:
    """The option's meaning and its default, as --help shows it."""
    shown = {True: "yes", False: "no", None: "none"}.get(default, default) \
        if isinstance(default, (bool, type(None))) else default
    return f"{_HELP.get(name, name.replace('_', ' '))} (default: {shown})"


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m driver",
                                     description="Freely cooling inelastic hard disks in LAMMPS: "
                                                 "run one gas into a run folder, or print the "
                                                 "plain lmp command of the same scene.")
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run (or resume) one freely cooling gas into a folder",
                         description="Run (or resume) one freely cooling gas into the folder "
                                     "--out. Every default is the pipeline's default run "
                                     f"(config.yaml: preset {DEFAULT_PRESET}, its dumps).")
    run.add_argument("--out", required=True, type=_lammps_path("--out"),
                     help="run folder (created; resumed if it exists)")
    plain = sub.add_parser("lmp-command", help="write the initial state to a data file and print "
                                                "the plain lmp command that runs the scene",
                           description="Write the initial state to --data and print the plain "
                                       "lmp command that runs the same scene as python -m "
                                       "driver run with these settings.")
    plain.add_argument("--data", required=True, type=_lammps_path("--data"),
                       help="LAMMPS data file to write the initial state to")
    plain.add_argument("--go", choices=("yes", "bare"), default="yes",
                       help="yes: the scene with fix ihs/rescale; bare: the same gas without it, "
                            "--bare-steps steps in one run (the cost floor) (default: %(default)s)")
    plain.add_argument("--bare-steps", type=int, default=0,
                       help="time steps of --go bare (default: %(default)s)")
    _add_settings(run)
    _add_settings(plain)
    _add_run_options(run)
    return parser


def _add_settings(run) -> None:
    defaults = RunSettings()
    for f in fields(RunSettings):
        flag = _FLAG_NAMES[f.name]
        default = getattr(defaults, f.name)
        if f.name == "dump_tau":
            run.add_argument(flag, type=float, nargs="*", default=None, metavar="TAU",
                             help=_help(f.name, "the pipeline's, config.yaml's dump_tau, up to "
                                        "--tau-end: " + " ".join(f"{x:g}" for x in
                                                                 DEFAULT_DUMP_TAU)))
        elif f.name in ("tau_end", "t_end", "E_end"):
            run.add_argument(flag, type=_optional_float, default=default,
                             help=_help(f.name, default) + "; 'none' disables it")
        elif isinstance(default, bool):
            run.add_argument(flag, type=_yes_no, default=default, metavar="yes|no",
                             help=_help(f.name, default))
        elif f.name == "accuracy":      # a number or a preset name, resolved in main()
            run.add_argument(flag, default=None, metavar="TARGET", help=_help(f.name, None))
        elif f.name == "dump_format":
            run.add_argument(flag, choices=tuple(DUMP_FORMATS), default=default,
                             help=_help(f.name, default))
        elif f.name == "rescale":
            run.add_argument(flag, choices=("omega", "energy", "none"), default=default,
                             help=_help(f.name, default))
        else:
            kind = int if isinstance(default, int) and not isinstance(default, bool) else float
            run.add_argument(flag, type=kind, default=default, help=_help(f.name, default))


def _add_run_options(run) -> None:
    run.add_argument("--no-rescale", action="store_true", help="same as --rescale none")
    run.add_argument("--progress-seconds", type=float, default=5.0,
                     help="wall-clock seconds between progress lines on stderr (default: 5)")
    run.add_argument("--stop-after-chunks", type=int, default=None,
                     help="for tests of resuming: stop, as if killed, after this many chunks of "
                          "this session")
    run.add_argument("--plugin", default=None, type=_lammps_path("--plugin"),
                     help="path of the built plugin ihsdiskplugin.so (default: "
                          "build/plugin/ihsdiskplugin.so of the project)")
    run.add_argument("--plugin-changed", choices=PLUGIN_CHANGED, default="refuse",
                     help="what to do with a run folder made by another build of the plugin "
                          "(default refuse; the pipeline restarts it)")
    run.add_argument("--wait-lock", type=float, default=0.0, metavar="SECONDS",
                     help="wait up to this long for another driver to release the run folder "
                          "(default 0: refuse at once)")
    run.add_argument("--checkpoint-minutes", type=float, default=CHECKPOINT_MINUTES,
                     metavar="MINUTES",
                     help=f"also checkpoint every this many minutes of wall time (default: "
                          f"{CHECKPOINT_MINUTES:g} min); SIGTERM, SIGINT and SIGHUP checkpoint "
                          f"at the next chunk end, then stop with exit status 128 + the "
                          f"signal's number")
    run.add_argument("--ranks", type=int, default=None,
                     help="MPI ranks this run must have: refused if the MPI world size differs "
                          "(the pipeline passes its rank count)")


def _lammps_path(flag: str):
    """An argparse type: a path LAMMPS commands will be given, refused at parsing when they
    cannot take it (driver/lammps_paths.py: no double quote, no line break)."""
    def parse(text: str) -> str:
        try:
            return check_lammps_path(text, flag)
        except LammpsPathError as error:
            raise argparse.ArgumentTypeError(str(error)) from None
    return parse


def _yes_no(text: str) -> bool:
    if text.lower() in ("yes", "true", "1"):
        return True
    if text.lower() in ("no", "false", "0"):
        return False
    raise argparse.ArgumentTypeError(f"expected yes or no, got {text!r}")


def _optional_float(text: str):
    return None if text.lower() == "none" else float(text)


def lmp_command(settings: RunSettings, data: str, go: str = "yes", bare_steps: int = 0) -> str:
    """The plain LAMMPS command of the scene (shell-quoted), after writing its initial state to
    `data`: `lmp -in lammps_inputs/in.cooling_gas -var ...`, rescaling included (go bare: the
    same scene without fix ihs/rescale for bare_steps steps)."""
    import shlex
    from pathlib import Path
    from driver.plugin import plugin_path
    from driver.scene import SCRIPT, script_variables, write_data_file
    write_data_file(settings, Path(data))
    variables = script_variables(settings, Path(plugin_path()), data=Path(data),
                                 rescale=go != "bare", go=go)
    if go == "bare":
        variables["bare_steps"] = str(int(bare_steps))
    lmp = Path(sys.executable).with_name("lmp")
    words = [str(lmp), "-in", str(SCRIPT), "-nocite"]
    for name, value in variables.items():
        words += ["-var", name, value]
    return shlex.join(words)


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv and argv[0] == "convergence":
        print("python -m driver: the stiffness-convergence grid is `python -m analysis convergence` "
              "(it measures with the analysis)", file=sys.stderr)
        return 2
    args = _parser().parse_args(argv)
    values = {f.name: getattr(args, f.name) for f in fields(RunSettings)}
    if getattr(args, "no_rescale", False):
        values["rescale"] = "none"
    if values["dump_tau"] is not None:        # None: the default dumps (RunSettings)
        values["dump_tau"] = tuple(values["dump_tau"])
    try:
        if values["accuracy"] is not None:
            from driver.settings import accuracy_setting
            chosen, note = accuracy_setting(values["accuracy"], values["alpha"], values["phi"],
                                            "--accuracy")
            values.update(chosen)
            if note:
                print(f"python -m driver {args.command}: {note}", file=sys.stderr)
        settings = RunSettings(**values)
    except ValueError as error:
        print(f"python -m driver {args.command}: {error}", file=sys.stderr)
        return 2
    if args.command == "lmp-command":
        print(lmp_command(settings, args.data, args.go, args.bare_steps))
        return 0
    from driver.checkpoint import CheckpointError
    from driver.run import CoolingRun, RunWriteError, check_out
    from driver.run_lock import RunLocked
    try:
        check_out(args.out)
        if args.ranks is not None and args.ranks < 1:
            raise ValueError(f"--ranks must be an integer >= 1, got {args.ranks}")
        if not args.wait_lock >= 0:
            raise ValueError(f"--wait-lock must be >= 0 seconds, got {args.wait_lock}")
        if not args.checkpoint_minutes > 0:
            raise ValueError(f"--checkpoint-minutes must be > 0 minutes, "
                             f"got {args.checkpoint_minutes}")
    except ValueError as error:
        print(f"python -m driver run: {error}", file=sys.stderr)
        return 2
    from driver.lammps_instance import forget_lost_pmi
    forget_lost_pmi()      # PMI variables without their socket: a singleton, then the check below
    from mpi4py import MPI
    world = MPI.COMM_WORLD.Get_size()
    if args.ranks is not None and args.ranks != world:
        # before the folder is touched: singletons would each take the run as their own
        print(f"python -m driver run: {args.ranks} MPI ranks asked for (--ranks), but the MPI "
              f"world has {world}: the launcher started {world}-rank processes instead (likely "
              f"srun without PMI support starting singletons - use srun --mpi=pmi2 or "
              f"MpiDefault=pmi2 - or an mpiexec of another MPI than the venv's). Nothing was "
              f"written to {args.out}", file=sys.stderr)
        return 2
    from driver.signals import RunInterrupted, exit_code
    try:
        CoolingRun(settings, args.out, MPI.COMM_WORLD, progress_seconds=args.progress_seconds,
                   stop_after_chunks=args.stop_after_chunks, plugin=args.plugin,
                   plugin_changed=args.plugin_changed, lock_wait=args.wait_lock,
                   checkpoint_minutes=args.checkpoint_minutes).compute()
    except RunInterrupted as stop:      # checkpointed: one line, the shell's status
        if MPI.COMM_WORLD.Get_rank() == 0:
            print(f"python -m driver run: {stop}", file=sys.stderr)
        return exit_code(stop.signum)
    except (ValueError, RunLocked) as error:   # other settings there, another driver, ...
        if MPI.COMM_WORLD.Get_rank() == 0:
            print(f"python -m driver run: {error}", file=sys.stderr)
        return 2
    except (CheckpointError, RunWriteError, OSError) as error:  # disk full, bad checkpoint
        if MPI.COMM_WORLD.Get_rank() == 0:
            print(f"python -m driver run: {error}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except KeyboardInterrupt:      # Ctrl-C before the run catches it (imports, set-up)
        import signal
        from driver.signals import exit_code
        print("python -m driver: interrupted (SIGINT) before the run started; nothing to "
              "resume from this session", file=sys.stderr)
        sys.exit(exit_code(signal.SIGINT))
