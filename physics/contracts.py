"""The contracts that cross a boundary between the driver, the analysis, the workflow and the
tests, each typed once here (formats: ARCHITECTURE.md):

    TIMESERIES_COLUMNS, FRAME_COLUMNS   the columns of timeseries.csv and dumps/frames.csv
    DUMP_ATOM_COLUMNS                   the per-atom columns of a dump
    dump_name(tau, fmt), dump_tau(name) a dump's file name from its target τ, and back
    DUMP_FORMATS, open_dump(path, mode) the dump formats (text, gz) and a reader/writer of either
    finite_or_none, number, json_ready  JSON numbers: NaN and ±inf are null, null reads as NaN
    encode_json, read_json              the text of run.json, state.json, analysis.json,
                                        summary.json, and the reader of a JSON object
    write_atomic, write_json_atomic     tmp + fsync + rename: a reader sees the old file or the
                                        new one, never a partial one
    positions_in_box(positions, L, n_min)  (N, 2) float64 wrapped into [0, L), L > 0 finite
    requires_compute                    the guard of a result read before compute()
    DIAMETER, MASS, T0, DIMENSION       the units, re-exported from physics.units

It sits at the bottom beside physics.units and imports nothing of driver/ or analysis/
(tests/test_physics.py checks it), so both import it without an upward import.
"""

from __future__ import annotations

import functools
import json
import math
import os
import re
from pathlib import Path

import numpy as np

from physics.units import DIAMETER, DIMENSION, MASS, T0  # noqa: F401  (re-exported)

# Column contracts. Readers keep extra columns; a missing one is an error.
TIMESERIES_COLUMNS = ("step", "t_sim", "t", "tau", "omega", "E", "lambda", "kappa",
                      "collisions", "dissipated")
FRAME_COLUMNS = ("file", "step", "tau", "t", "lambda", "E")
DUMP_ATOM_COLUMNS = ("id", "type", "x", "y", "z", "vx", "vy", "vz")   # a dump's ITEM: ATOMS line

# A product folder's file: RESULTS/hydro/<scene>/N<N>/hydro.json (analysis/stages/hydro_product.py
# writes it, the sweep and run figures read it, the plan checks it).
HYDRO_JSON = "hydro.json"

# dumps/tau_<target τ, 8 wide, 2 decimals>.dump[.gz]; the realised τ is in frames.csv. The
# run setting dump_format picks the suffix: the same text, gzip-compressed for large N (a
# %.17g text frame is ~90 bytes per disk; MDAnalysis reads .gz dumps itself).
DUMP_FORMATS = {"text": ".dump", "gz": ".dump.gz"}
DEFAULT_DUMP_FORMAT = "text"
DUMP_GLOB = "tau_*.dump*"            # either format (and a torn .tmp a kill left)
_DUMP_NAME = re.compile(r"tau_(\d+\.\d\d)\.dump(\.gz)?")


def dump_name(tau: float, dump_format: str = DEFAULT_DUMP_FORMAT) -> str:
    if dump_format not in DUMP_FORMATS:
        raise ValueError(f"dump_format must be one of {sorted(DUMP_FORMATS)}, "
                         f"got {dump_format!r}")
    return f"tau_{tau:08.2f}{DUMP_FORMATS[dump_format]}"


def dump_tau(name) -> float:
    """The target τ a dump file name stands for (the inverse of dump_name, to 2 decimals)."""
    match = _DUMP_NAME.fullmatch(Path(name).name)
    if not match:
        raise ValueError(f"dump file {name!r} is not named tau_<tau 8 wide, 2 decimals>.dump "
                         f"or .dump.gz (e.g. {dump_name(4.0)})")
    return float(match.group(1))


def open_dump(path, mode="rb", errors=None):
    """A dump file opened by its suffix: gzip for .gz (written with mtime 0 and level 1, so the
    same frame gives the same bytes, at ~4x the speed of the default level), plain otherwise."""
    path = Path(path)
    if not path.name.removesuffix(".tmp").endswith(".gz"):
        return open(path, mode, errors=errors) if "t" in mode else open(path, mode)
    import gzip
    import io

    raw = gzip.GzipFile(filename=str(path), mode=mode.replace("t", "").replace("b", "") + "b",
                        compresslevel=1, mtime=0)
    return io.TextIOWrapper(raw, errors=errors) if "t" in mode else raw


# ----------------------------------------------------------------------------- JSON numbers

def finite_or_none(x):
    """A number as JSON writes it: float, or None (null) for None, NaN and ±inf."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def number(x) -> float:
    """A JSON number or null as a float: null (None) is NaN (the inverse of finite_or_none)."""
    return float("nan") if x is None else float(x)


def json_ready(obj):
    """obj with every float finite_or_none'd and numpy values made Python ones (JSON has no
    NaN/inf: strict readers refuse them, and NaN != NaN breaks comparisons of files)."""
    if isinstance(obj, dict):
        return {k: json_ready(v) for k, v in obj.items()}
    if isinstance(obj, np.ndarray):
        return json_ready(obj.tolist())
    if isinstance(obj, (list, tuple)):
        return [json_ready(v) for v in obj]
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float):
        return finite_or_none(obj)
    return obj


def encode_json(data, indent: int = 1, sort_keys: bool = False) -> str:
    """The text of a JSON file of the project: strict JSON (no NaN), UTF-8, a final newline."""
    return json.dumps(json_ready(data), indent=indent, sort_keys=sort_keys, ensure_ascii=False,
                      allow_nan=False) + "\n"


def read_json(path) -> dict | None:
    """The JSON object in `path`, None if there is no such file; a ValueError naming the file
    when it is not a JSON object (truncated, overwritten, ...)."""
    path = Path(path)
    if not path.is_file():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (ValueError, UnicodeDecodeError) as error:
        raise ValueError(f"{path} is not valid JSON ({error})") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path} holds a JSON {type(data).__name__}, not an object")
    return data


# ----------------------------------------------------------------------------- atomic writes

def fsync_directory(directory) -> None:
    fd = os.open(directory, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def write_atomic(path, text: str) -> Path:
    """Write `text` to `path` so that a reader (or a kill, or a full disk) leaves the old file
    or the new one, never a partial one: tmp beside it, fsync, rename, fsync of the folder."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    try:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
    except BaseException:
        tmp.unlink(missing_ok=True)     # e.g. disk full: the old file stays as it was
        raise
    os.replace(tmp, path)
    fsync_directory(path.parent)
    return path


def write_json_atomic(path, data, indent: int = 1, sort_keys: bool = False) -> Path:
    # encoded before the tmp file is opened: data JSON cannot hold leaves no file behind
    return write_atomic(path, encode_json(data, indent=indent, sort_keys=sort_keys))


# ----------------------------------------------------------------------------- (positions, L)

def positions_in_box(positions, L, n_min: int = 1):
    """(positions as float64 (N, 2) wrapped into [0, L), L as float), in the spirit of freud's
    from_system; a ValueError naming the parameter and its allowed range otherwise. n_min: the
    fewest particles the caller's measurement needs (each call site says why)."""
    positions = np.asarray(positions, dtype=np.float64)
    if positions.ndim != 2 or positions.shape[1] != DIMENSION or len(positions) < n_min:
        raise ValueError(f"positions must have shape (N >= {n_min}, {DIMENSION}), "
                         f"got {positions.shape}")
    try:
        length = float(L) if np.ndim(L) == 0 else math.nan
    except (TypeError, ValueError):
        length = math.nan
    if not (math.isfinite(length) and length > 0):
        raise ValueError(f"L (box length) must be a finite number > 0, got {L!r}")
    if not np.all(np.isfinite(positions)):
        raise ValueError("positions must be finite")
    L = length
    wrapped = np.mod(positions, L)
    wrapped[wrapped >= L] -= L  # np.mod(-1e-17, L) rounds to L
    return wrapped, L


def requires_compute(method):
    """The freud-style guard of a computed result: `method` (under @property, the property)
    raises one RuntimeError naming the class and itself when read before compute(). The class
    sets `self._computed = True` at the end of its compute()."""
    @functools.wraps(method)
    def guarded(self, *args, **kwargs):
        if not getattr(self, "_computed", False):
            raise RuntimeError(f"{type(self).__name__}.{method.__name__} is read before "
                               f"compute(): call {type(self).__name__}.compute(...) first")
        return method(self, *args, **kwargs)
    return guarded
