"""Read a run folder written by ``python -m driver run`` (formats: ARCHITECTURE.md).

* ``read_settings(run_dir)``   -> dict from ``RUN/run.json``
* ``read_timeseries(run_dir)`` -> dict of float64 arrays keyed by the ``timeseries.csv`` columns
* ``read_frame(path, ...)``    -> one ``Frame`` from a LAMMPS ``dump custom`` file
* ``read_frames(run_dir)``     -> every dump listed in ``RUN/dumps/frames.csv``, in τ order,
  with τ, t, λ and E from that table attached.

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
import json
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

# Column contracts (ARCHITECTURE.md). Extra columns are kept; missing ones are an error.
TIMESERIES_COLUMNS = ("step", "t_sim", "t", "tau", "omega", "E", "lambda", "kappa",
                      "collisions", "dissipated")
FRAMES_COLUMNS = ("file", "step", "tau", "t", "lambda", "E")
DUMP_ATOM_COLUMNS = ("id", "type", "x", "y", "z", "vx", "vy", "vz")
PRECISIONS = ("float32", "float64")
DEFAULT_PRECISION = "float32"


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


def read_settings(run_dir) -> dict:
    """The run's settings and derived values (``RUN/run.json``)."""
    path = Path(run_dir) / "run.json"
    if not path.is_file():
        raise FileNotFoundError(f"no run.json in run folder {run_dir}")
    with open(path) as f:
        return json.load(f)


def read_timeseries(run_dir) -> dict[str, np.ndarray]:
    """``RUN/timeseries.csv`` as {column name: float64 array}, one entry per record."""
    path = Path(run_dir) / "timeseries.csv"
    return _read_numeric_csv(path, TIMESERIES_COLUMNS)


def read_frame_table(run_dir) -> list[dict]:
    """Rows of ``RUN/dumps/frames.csv``: file (str), step (int), tau, t, lambda, E (float)."""
    path = Path(run_dir) / "dumps" / "frames.csv"
    if not path.is_file():
        raise FileNotFoundError(f"no dumps/frames.csv in run folder {run_dir}")
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        _check_columns(reader.fieldnames or [], FRAMES_COLUMNS, path)
        rows = []
        for row in reader:
            rows.append({"file": row["file"].strip(), "step": int(float(row["step"])),
                         **{k: float(row[k]) for k in ("tau", "t", "lambda", "E")}})
    return rows


def read_frame(path, tau=np.nan, t=np.nan, lam=np.nan, E=np.nan,
               precision=DEFAULT_PRECISION) -> Frame:
    """One LAMMPS ``dump custom`` file (columns id type x y z vx vy vz) through MDAnalysis.

    tau, t, lam, E are attached as given (``read_frames`` takes them from frames.csv).
    precision: "float32" (MDAnalysis values) or "float64" (numpy re-parse, see module doc).
    """
    if precision not in PRECISIONS:
        raise ValueError(f"precision must be one of {PRECISIONS}, got {precision!r}")
    path = Path(path)
    header = _read_dump_header(path)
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


def read_frames(run_dir, precision=DEFAULT_PRECISION) -> list[Frame]:
    """Every dump listed in ``RUN/dumps/frames.csv``, sorted by τ, with τ, t, λ, E attached."""
    run_dir = Path(run_dir)
    frames = []
    for row in read_frame_table(run_dir):
        path = _resolve_dump_path(run_dir, row["file"])
        frame = read_frame(path, tau=row["tau"], t=row["t"], lam=row["lambda"], E=row["E"],
                           precision=precision)
        if frame.step != row["step"]:
            raise ValueError(f"{path}: dump step {frame.step} != frames.csv step {row['step']}")
        frames.append(frame)
    return sorted(frames, key=lambda fr: fr.tau)


def wrap_into_box(positions, L) -> np.ndarray:
    """Positions mapped into [0, L) (dumps may hold atoms slightly outside between re-neighbourings)."""
    wrapped = np.mod(positions, L)
    wrapped[wrapped >= L] -= L  # np.mod(-1e-17, L) rounds to L
    return wrapped


# ----------------------------------------------------------------------------- helpers

def _check_columns(found, required, path):
    missing = [c for c in required if c not in found]
    if missing:
        raise ValueError(f"{path}: missing columns {missing}; found {list(found)}, "
                         f"ARCHITECTURE.md requires {list(required)}")


def _read_numeric_csv(path, required) -> dict[str, np.ndarray]:
    if not Path(path).is_file():
        raise FileNotFoundError(f"no {Path(path).name} at {path}")
    with open(path) as f:
        names = [n.strip() for n in f.readline().strip().split(",")]
    _check_columns(names, required, path)
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2, dtype=np.float64)
    if data.shape[0] and data.shape[1] != len(names):
        raise ValueError(f"{path}: {data.shape[1]} values per row but {len(names)} column names")
    data = data.reshape(-1, len(names))
    return {name: data[:, i].copy() for i, name in enumerate(names)}


def _read_dump_header(path) -> dict:
    """Timestep, atom count, square box from origin 0 and the ATOMS column names.

    MDAnalysis' LAMMPSDUMP reader needs the plain 9-line header (no ``dump_modify time/units``
    sections), so that layout is required here with a clear message.
    """
    with open(path) as f:
        lines = [f.readline() for _ in range(9)]
    layout = ("ITEM: TIMESTEP", None, "ITEM: NUMBER OF ATOMS", None, "ITEM: BOX BOUNDS", None,
              None, None, "ITEM: ATOMS")
    if any(want and not line.startswith(want) for want, line in zip(layout, lines)):
        raise ValueError(f"{path}: not a plain LAMMPS dump custom header (ITEM: TIMESTEP, NUMBER OF "
                         "ATOMS, BOX BOUNDS pp pp pp, ATOMS; no dump_modify time/units sections)")
    if "xy" in lines[4]:
        raise ValueError(f"{path}: triclinic boxes are not supported (need a square periodic box)")
    bounds = np.array([[float(v) for v in lines[i].split()[:2]] for i in (5, 6)])
    if np.any(bounds[:, 0] != 0.0):
        raise ValueError(f"{path}: box origin must be 0 (ARCHITECTURE.md), got xlo, ylo = "
                         f"{bounds[:, 0].tolist()}")
    if bounds[0, 1] != bounds[1, 1]:
        raise ValueError(f"{path}: box must be square, got Lx = {bounds[0, 1]}, Ly = {bounds[1, 1]}")
    columns = lines[8].split()[2:]
    for c in ("id", "x", "y", "vx", "vy"):
        if c not in columns:
            raise ValueError(f"{path}: dump needs column {c!r}; has {columns}")
    return {"step": int(lines[1]), "n_atoms": int(lines[3]), "box_length": float(bounds[0, 1]),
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
