"""Read a run folder written by ``python -m driver run`` (formats: ARCHITECTURE.md).

* ``read_settings(run_dir)``   -> dict from ``RUN/run.json``
* ``read_timeseries(run_dir)`` -> dict of float64 arrays keyed by the ``timeseries.csv`` columns
* ``read_frame(path, ...)``    -> one ``Frame`` from a LAMMPS ``dump custom`` file
* ``read_frames(run_dir)``     -> every dump listed in ``RUN/dumps/frames.csv``, in τ order,
  with τ, t, λ and E from that table attached.
* ``partial_reasons(run_dir)`` -> why the folder is not a complete run ([] when it is): run.json
  status, τ reached, every dump_tau in frames.csv, every listed dump present and complete,
  timeseries.csv non-empty and monotone. The analysis refuses such a folder unless asked.

Every error reading a file is a ``RunFolderError`` (a ValueError) naming the file and what is
wrong with it: a corrupt run.json, a torn frames.csv row, a truncated dump.

The trajectory is read with MDAnalysis (format ``LAMMPSDUMP``), which stores coordinates and
velocities as float32. Measured on a 400-disk dump written with ``%.17g``: positions differ from
the text by <= 1e-6 σ, velocities by <= 6e-8 relative, T̄ by ~1e-9 relative. Every statistical
error of the analysis is >= 1/sqrt(N) ~ 5e-2, so float32 is enough and is the default.
``precision="float64"`` re-parses the atom block of the same file with numpy at full double
precision (after MDAnalysis has read it, and cross-checked against it to float32 rounding):
costs ~1.5–3 ms more per 400-disk frame (MDAnalysis alone: ~6 ms CPU).
"""

from __future__ import annotations

import csv
import gzip
import warnings
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from physics.contracts import (DEFAULT_DUMP_FORMAT, FRAME_COLUMNS, TIMESERIES_COLUMNS, dump_name,
                               open_dump, positions_in_box, read_json)

# Column contracts (ARCHITECTURE.md, physics/contracts.py). Extra columns are kept; missing ones
# are an error.
PRECISIONS = ("float32", "float64")
DEFAULT_PRECISION = "float32"
DUMP_HEADER_LINES = 9


class RunFolderError(ValueError):
    """A file of a run folder is missing, unreadable or inconsistent; the message names it."""


@dataclass(frozen=True)
class Frame:
    """One dump: particles sorted by id, 2D, real units, box [0, L)^2."""
    positions: np.ndarray   # (N, 2) float64, wrapped into [0, L)
    velocities: np.ndarray  # (N, 2) float64, real velocities
    ids: np.ndarray         # (N,) int64, ascending
    box_length: float       # L
    step: int
    tau: float = np.nan     # collisions per particle (from frames.csv)
    t: float = np.nan       # real time (from frames.csv)
    lam: float = np.nan     # λ = v_sim / v_real (from frames.csv)
    E: float = np.nan       # real kinetic energy per particle (from frames.csv)
    path: str = ""

    @property
    def n_particles(self) -> int:
        return len(self.ids)


class PartialRun(ValueError):
    """The run folder does not hold the complete run its run.json describes."""


def read_settings(run_dir) -> dict:
    """The run's settings and derived values (``RUN/run.json``)."""
    path = Path(run_dir) / "run.json"
    if not path.is_file():
        raise FileNotFoundError(f"no run.json in run folder {run_dir}")
    try:
        return read_json(path)
    except ValueError as error:
        raise RunFolderError(f"{error}; the driver rewrites it when the run is resumed or "
                             f"finished") from None


def read_timeseries(run_dir) -> dict[str, np.ndarray]:
    """``RUN/timeseries.csv`` as {column name: float64 array}, one entry per record."""
    path = Path(run_dir) / "timeseries.csv"
    return _read_numeric_csv(path, TIMESERIES_COLUMNS)


def read_frame_table(run_dir, skip_torn=False) -> list[dict]:
    """Rows of ``RUN/dumps/frames.csv``: file (str), step (int), tau, t, lambda, E (float).
    A torn row (too few or too many values, or one that is not a number) is a RunFolderError
    naming its line, or is left out with skip_torn."""
    path = Path(run_dir) / "dumps" / "frames.csv"
    if not path.is_file():
        raise FileNotFoundError(f"no dumps/frames.csv in run folder {run_dir}")
    with open(path, newline="", errors="replace") as f:
        reader = csv.DictReader(f, restkey="_extra")
        _check_columns(reader.fieldnames or [], FRAME_COLUMNS, path)
        rows = []
        for row in reader:
            try:
                values = [v for k, v in row.items() if k != "_extra" and v is not None]
                values += row.get("_extra", [])
                if len(values) != len(reader.fieldnames):
                    raise ValueError(f"{len(values)} of {len(reader.fieldnames)} values")
                rows.append({"file": row["file"].strip(), "step": int(float(row["step"])),
                             **{k: float(row[k]) for k in ("tau", "t", "lambda", "E")}})
            except ValueError as error:
                if not skip_torn:
                    raise RunFolderError(f"{path}, line {reader.line_num}: torn row "
                                         f"({error})") from None
    return rows


def read_frame(path, tau=np.nan, t=np.nan, lam=np.nan, E=np.nan,
               precision=DEFAULT_PRECISION) -> Frame:
    """One LAMMPS ``dump custom`` file (physics.contracts.DUMP_ATOM_COLUMNS) through MDAnalysis.

    tau, t, lam, E are attached as given (``read_frames`` takes them from frames.csv).
    precision: "float32" (MDAnalysis values) or "float64" (numpy re-parse, see module doc).
    """
    if precision not in PRECISIONS:
        raise ValueError(f"precision must be one of {PRECISIONS}, got {precision!r}")
    path = Path(path)
    header = _read_dump_header(path)
    check_dump_complete(path, header)
    import MDAnalysis as mda

    with warnings.catch_warnings():
        # MDAnalysis guesses masses (all 1, as here) and warns; dt=1 keeps time = step.
        warnings.simplefilter("ignore", UserWarning)
        universe = mda.Universe(str(path), format="LAMMPSDUMP", topology_format="LAMMPSDUMP",
                                dt=1.0)
    ts = universe.trajectory.ts  # already read on load; indexing [0] would parse it again
    if universe.trajectory.n_frames != 1:
        raise ValueError(f"{path}: expected one snapshot per dump file, "
                         f"found {universe.trajectory.n_frames}")
    if not ts.has_velocities:
        raise ValueError(f"{path}: dump has no velocities (need columns vx vy vz)")
    L = header["box_length"]
    ids = universe.atoms.ids.astype(np.int64)
    positions = universe.atoms.positions[:, :2].astype(np.float64)
    velocities = universe.atoms.velocities[:, :2].astype(np.float64)
    if precision == "float64":
        ids64, positions64, velocities64 = _parse_atoms_float64(path, header)
        # Same file, same order (by id): MDAnalysis must agree to float32 rounding.
        if not np.array_equal(ids64, ids):
            raise ValueError(f"{path}: atom ids differ between MDAnalysis and text parse")
        np.testing.assert_allclose(velocities, velocities64, rtol=1e-6,
                                   atol=1e-6 * np.abs(velocities64).max(initial=0.0))
        positions, velocities = positions64, velocities64
    return Frame(positions=wrap_into_box(positions, L), velocities=velocities, ids=ids,
                 box_length=L, step=int(ts.data.get("step", header["step"])),
                 tau=float(tau), t=float(t), lam=float(lam), E=float(E), path=str(path))


def read_frames(run_dir, precision=DEFAULT_PRECISION, skip_damaged=False) -> list[Frame]:
    """Every dump listed in ``RUN/dumps/frames.csv``, sorted by τ, with τ, t, λ, E attached.
    skip_damaged: leave out torn rows and missing or incomplete dumps (partial_reasons lists
    them) instead of raising."""
    run_dir = Path(run_dir)
    frames = [_frame_of_row(run_dir, row, precision)
              for row in _readable_rows(run_dir, skip_damaged)]
    return sorted(frames, key=lambda fr: fr.tau)


def read_last_frame(run_dir, precision=DEFAULT_PRECISION) -> Frame:
    """The dump of largest τ that frames.csv lists (the final state), alone."""
    rows = _readable_rows(Path(run_dir), skip_damaged=False)
    if not rows:
        raise RunFolderError(f"run folder {run_dir} has no readable dumps")
    return _frame_of_row(Path(run_dir), max(rows, key=lambda row: row["tau"]), precision)


def _readable_rows(run_dir, skip_damaged) -> list[dict]:
    """frames.csv rows whose dump is there and complete (with ``path``); with skip_damaged the
    others are left out, else the first raises."""
    rows = []
    for row in read_frame_table(run_dir, skip_torn=skip_damaged):
        try:
            path = _resolve_dump_path(run_dir, row["file"])
            check_dump_complete(path, _read_dump_header(path))
        except (OSError, RunFolderError):
            if skip_damaged:
                continue
            raise
        rows.append({**row, "path": path})
    return rows


def _frame_of_row(run_dir, row, precision) -> Frame:
    frame = read_frame(row["path"], tau=row["tau"], t=row["t"], lam=row["lambda"], E=row["E"],
                       precision=precision)
    if frame.step != row["step"]:
        raise ValueError(f"{row['path']}: dump step {frame.step} != frames.csv step "
                         f"{row['step']}")
    return frame


def partial_reasons(run_dir, settings: dict | None = None) -> list[str]:
    """Why `run_dir` does not hold the complete run its run.json describes ([] if it does).

    Checked: status "complete"; timeseries.csv has rows, τ and the step never decrease, t
    increases; it ends at run.json's tau_reached (or at tau_end when the run stops only on
    τ); every dump_tau up to the end has its row in frames.csv; every row there is whole and
    its dump present and complete. Files that cannot be read at all raise RunFolderError."""
    run_dir = Path(run_dir)
    settings = read_settings(run_dir) if settings is None else settings
    reasons = []
    status = settings.get("status")
    if status != "complete":
        reasons.append(f"run.json status is {status!r}, not 'complete' (the driver has not "
                       f"finished it: run the same driver command to resume)")
    try:
        series = read_timeseries(run_dir)
    except (OSError, RunFolderError) as error:
        reasons.append(str(error))
        series = None
    tau_end = None
    if series is not None:
        reasons += _timeseries_problems(run_dir / "timeseries.csv", series)
        tau_end = _tau_reached_problem(settings, series, reasons)
    reasons += _dump_problems(run_dir, settings, tau_end)
    return reasons


def _timeseries_problems(path, series) -> list[str]:
    tau, step, t = series["tau"], series["step"], series["t"]
    if tau.size == 0:
        return [f"{path}: a header and no rows"]
    problems = []
    for name, values, strict in (("tau", tau, False), ("step", step, False), ("t", t, True)):
        steps = np.diff(values)
        bad = np.flatnonzero(steps <= 0 if strict else steps < 0)
        if bad.size:
            i = int(bad[0]) + 1
            problems.append(f"{path}: {name} is not monotone at row {i + 1} ({values[i - 1]:.17g} "
                            f"then {values[i]:.17g}; {bad.size} such rows)")
    return problems


def _tau_reached_problem(settings, series, reasons) -> float | None:
    """The τ the run's data reaches (None if unknown); a reason when run.json says more."""
    if series["tau"].size == 0:
        return None
    last = float(series["tau"][-1])
    N = settings.get("N")
    tolerance = 1.0 / N if N else 0.0          # the driver's: half a collision's worth of τ
    reached = settings.get("tau_reached")
    only_tau = all(settings.get(k) is None for k in ("t_end", "E_end"))
    if reached is not None:
        if abs(last - float(reached)) > 1e-12 * max(1.0, abs(float(reached))):
            reasons.append(f"timeseries.csv ends at tau = {last:.6g}, run.json says the run "
                           f"reached tau = {float(reached):.6g}")
    elif settings.get("tau_end") is not None and only_tau and "stop_reason" not in settings \
            and last < float(settings["tau_end"]) - tolerance - 1e-12:
        reasons.append(f"timeseries.csv ends at tau = {last:.6g}, before tau_end = "
                       f"{settings['tau_end']:g} of run.json")
    return last + tolerance


def _dump_problems(run_dir, settings, tau_reached) -> list[str]:
    frames_csv = run_dir / "dumps" / "frames.csv"
    targets = [float(x) for x in settings.get("dump_tau") or []]
    if tau_reached is not None:
        targets = [x for x in targets if x <= tau_reached]
    if not frames_csv.is_file():
        return [f"{frames_csv} is missing"] if targets else []
    problems = []
    try:
        rows = read_frame_table(run_dir)
    except RunFolderError as error:
        problems.append(str(error))
        rows = read_frame_table(run_dir, skip_torn=True)
    listed = {row["file"] for row in rows}
    dump_format = settings.get("dump_format", DEFAULT_DUMP_FORMAT)   # older runs: text
    missing = [x for x in targets if dump_name(x, dump_format) not in listed]
    if missing:
        problems.append(f"{frames_csv}: no row for the dumps at tau = "
                        f"{', '.join(f'{x:g}' for x in missing)} (run.json dump_tau)")
    for row in rows:
        try:
            path = _resolve_dump_path(run_dir, row["file"])
            check_dump_complete(path, _read_dump_header(path))
        except (OSError, RunFolderError) as error:
            problems.append(str(error))
    return problems


def check_dump_complete(path, header) -> None:
    """A RunFolderError unless the dump holds its header's atom count in whole lines (a dump
    cut by a full disk or a kill, or a file another process wrote into)."""
    n_lines, tail = 0, b""
    try:
        with open_dump(path, "rb") as f:
            while block := f.read(1 << 20):
                n_lines += block.count(b"\n")
                tail = (tail + block)[-4096:]
    except (EOFError, gzip.BadGzipFile, zlib.error) as error:   # a .gz cut or overwritten
        raise RunFolderError(f"{path}: incomplete dump: its compressed stream is broken "
                             f"({error}; truncated by a kill or a full disk?)") from None
    whole = tail.endswith(b"\n")
    last_line = tail.rstrip(b"\n").rsplit(b"\n", 1)[-1]
    atoms = max(n_lines - DUMP_HEADER_LINES, 0)
    if n_lines != DUMP_HEADER_LINES + header["n_atoms"] or not whole \
            or len(last_line.split()) != len(header["columns"]):
        cut = "" if whole else " and a cut last line"
        raise RunFolderError(f"{path}: incomplete dump: {atoms} atom lines{cut}, the header "
                             f"says {header['n_atoms']} (truncated by a kill or a full disk?)")


def wrap_into_box(positions, L) -> np.ndarray:
    """Positions mapped into [0, L) (dumps may hold atoms slightly outside between re-neighbourings)."""
    return positions_in_box(positions, L, n_min=1)[0]   # a dump of one disk is a dump


# ----------------------------------------------------------------------------- helpers

def _check_columns(found, required, path):
    missing = [c for c in required if c not in found]
    if missing:
        raise ValueError(f"{path}: missing columns {missing}; found {list(found)}, "
                         f"ARCHITECTURE.md requires {list(required)}")


def _read_numeric_csv(path, required) -> dict[str, np.ndarray]:
    if not Path(path).is_file():
        raise FileNotFoundError(f"no {Path(path).name} at {path}")
    with open(path, errors="replace") as f:
        names = [n.strip() for n in f.readline().strip().split(",")]
        empty = not f.read(1)
    _check_columns(names, required, path)
    if empty:           # a header and no rows (partial_reasons says so)
        return {name: np.empty(0) for name in names}
    try:
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2, dtype=np.float64)
    except ValueError as error:   # NUL bytes, a torn or extra-long row, text in a number
        raise RunFolderError(f"{path}: unreadable rows ({error})") from None
    if data.shape[0] and data.shape[1] != len(names):
        raise RunFolderError(f"{path}: {data.shape[1]} values per row but {len(names)} "
                             f"column names")
    data = data.reshape(-1, len(names))
    return {name: data[:, i].copy() for i, name in enumerate(names)}


def _read_dump_header(path) -> dict:
    """Timestep, atom count, square box from origin 0 and the ATOMS column names.

    MDAnalysis' LAMMPSDUMP reader needs the plain 9-line header (no ``dump_modify time/units``
    sections), so that layout is required here with a clear message.
    """
    try:
        with open_dump(path, "rt", errors="replace") as f:
            lines = [f.readline() for _ in range(DUMP_HEADER_LINES)]
    except (EOFError, gzip.BadGzipFile, zlib.error) as error:
        raise RunFolderError(f"{path}: incomplete dump: its compressed stream ends inside "
                             f"the header ({error})") from None
    layout = ("ITEM: TIMESTEP", None, "ITEM: NUMBER OF ATOMS", None, "ITEM: BOX BOUNDS", None,
              None, None, "ITEM: ATOMS")
    if not lines[-1].endswith("\n"):
        raise RunFolderError(f"{path}: incomplete dump: the file ends inside its "
                             f"{DUMP_HEADER_LINES}-line header (truncated by a kill or a full "
                             f"disk?)")
    if any(want and not line.startswith(want) for want, line in zip(layout, lines)):
        raise ValueError(f"{path}: not a plain LAMMPS dump custom header (ITEM: TIMESTEP, NUMBER OF "
                         "ATOMS, BOX BOUNDS pp pp pp, ATOMS; no dump_modify time/units sections)")
    if "xy" in lines[4]:
        raise ValueError(f"{path}: triclinic boxes are not supported (need a square periodic box)")
    try:
        bounds = np.array([[float(v) for v in lines[i].split()[:2]] for i in (5, 6)])
        step, n_atoms = int(lines[1]), int(lines[3])
        if bounds.shape != (2, 2):
            raise ValueError("a box bound line without two numbers")
    except ValueError as error:
        raise RunFolderError(f"{path}: unreadable dump header ({error})") from None
    if np.any(bounds[:, 0] != 0.0):
        raise ValueError(f"{path}: box origin must be 0 (ARCHITECTURE.md), got xlo, ylo = "
                         f"{bounds[:, 0].tolist()}")
    if bounds[0, 1] != bounds[1, 1]:
        raise ValueError(f"{path}: box must be square, got Lx = {bounds[0, 1]}, Ly = {bounds[1, 1]}")
    columns = lines[8].split()[2:]
    for c in ("id", "x", "y", "vx", "vy"):
        if c not in columns:
            raise ValueError(f"{path}: dump needs column {c!r}; has {columns}")
    return {"step": step, "n_atoms": n_atoms, "box_length": float(bounds[0, 1]),
            "columns": columns}


def _parse_atoms_float64(path, header):
    cols = header["columns"]
    data = np.loadtxt(path, skiprows=9, ndmin=2, dtype=np.float64)
    if data.shape[0] != header["n_atoms"]:
        raise ValueError(f"{path}: {data.shape[0]} atom lines, header says {header['n_atoms']}")
    ids = data[:, cols.index("id")].astype(np.int64)
    order = np.argsort(ids)
    xy = data[order][:, [cols.index("x"), cols.index("y")]]
    v = data[order][:, [cols.index("vx"), cols.index("vy")]]
    return ids[order], xy, v


def _resolve_dump_path(run_dir, name) -> Path:
    """frames.csv names files relative to dumps/ (or to the run folder, or absolute)."""
    for candidate in (run_dir / "dumps" / name, run_dir / name, Path(name)):
        if candidate.is_file():
            return candidate
    raise FileNotFoundError(f"dump {name!r} listed in {run_dir}/dumps/frames.csv not found")
