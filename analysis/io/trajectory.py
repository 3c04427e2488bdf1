"""A run's whole dump series read by one MDAnalysis Universe, streamed frame by frame.

* ``dump_rows(run_dir)``      -> frames.csv rows in τ order, each with its dump's ``path``
* ``iter_frames(run_dir)``    -> one ``analysis.io.reading.Frame`` at a time (bounded memory: one
  timestep in memory; a 10⁶-disk frame is ~50 MB as float64 positions+velocities)
* ``FramePass(run_dir, measures).run()`` -> ``.results.table``: one row per frame of the
  frames.csv values and of each measure (a function of a Frame), in MDAnalysis' AnalysisBase
  idiom (_prepare / _single_frame / _conclude, an MDAnalysis ``Results``)

One Universe (the topology from the first dump) whose trajectory is each dump in turn
(``Universe.load_new``): every dump is parsed once. MDAnalysis' ChainReader over the same files
(one trajectory of all dumps, which AnalysisBase iterates) parses each ~4 times (26 parses for
6 dumps: each sub-reader reads its first frame when opened, and again at each of the chain's
two rewinds), measured 3× the CPU of the one-parse read at 10⁴–10⁵ disks
(benchmarks/bench_frame_pass.py; docs/performance.md §6c).

Precision: float32, MDAnalysis' own. Measured (tests/test_trajectory.py, a 400-disk dump at
%.17g): positions within 1e-6·L of the text, E from the velocities within 1e-7 relative. At
N = 10⁶ (L ≈ 1400 σ at φ = 0.4) float32 positions resolve 1e-4 σ, a phase error <= 6e-4 at
the largest k of S(k) (2π/σ); every statistical error of the analysis is >= 1/sqrt(N) >= 1e-3.
float64 would need a second parse of every file (reading.read_frame precision="float64",
~1.5x the reading time), so the streamed reader keeps float32.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
from MDAnalysis.analysis.base import Results

from analysis.io.reading import (Frame, _read_dump_header, _resolve_dump_path, check_dump_complete,
                              read_frame_table, wrap_into_box)

# frames.csv values every table row carries (physics.contracts.FRAME_COLUMNS, numbers only)
TABLE_COLUMNS = ("step", "tau", "t", "lambda", "E")


class NoReadableDump(ValueError):
    """frames.csv lists no dump that can be read."""


def dump_rows(run_dir, skip_damaged=False) -> list[dict]:
    """frames.csv rows sorted by τ, each with ``path`` (its dump, checked complete); with
    skip_damaged, torn rows and missing or incomplete dumps are left out (as reading does)."""
    rows = []
    for row in read_frame_table(run_dir, skip_torn=skip_damaged):
        try:
            path = _resolve_dump_path(Path(run_dir), row["file"])
            header = _read_dump_header(path)
            check_dump_complete(path, header)
        except (OSError, ValueError):
            if skip_damaged:
                continue
            raise
        # L from the %.17g header (MDAnalysis keeps the box as float32)
        rows.append({**row, "path": path, "box_length": header["box_length"]})
    if not rows:
        raise NoReadableDump(f"{run_dir}/dumps/frames.csv lists no readable dump")
    return sorted(rows, key=lambda r: r["tau"])


def _open(path):
    """A Universe over one dump (MDAnalysis' LAMMPSDUMP reader)."""
    import MDAnalysis as mda

    with warnings.catch_warnings():
        # MDAnalysis guesses masses (all 1, as here) and warns; dt=1 keeps time = step.
        warnings.simplefilter("ignore", UserWarning)
        return mda.Universe(str(path), format="LAMMPSDUMP", topology_format="LAMMPSDUMP",
                            dt=1.0)


def universes(rows):
    """One Universe, positioned at each dump of `rows` in turn (the first dump's topology, its
    trajectory replaced by the next dump's: one parse a dump)."""
    u = None
    for row in rows:
        if u is None:
            u = _open(row["path"])
        else:
            u.load_new(str(row["path"]), format="LAMMPSDUMP", dt=1.0)
        if u.trajectory.n_frames != 1:
            raise ValueError(f"{row['path']}: expected one snapshot per dump file, found "
                             f"{u.trajectory.n_frames}")
        yield u


def frame_of(u, row) -> Frame:
    """The Universe's current timestep as a Frame, with the frames.csv values of `row`."""
    ts = u.trajectory.ts
    if not ts.has_velocities:
        raise ValueError(f"{row['path']}: dump has no velocities (need columns vx vy vz)")
    L = row["box_length"]
    step = int(ts.data.get("step", row["step"]))
    if step != row["step"]:
        raise ValueError(f"{row['path']}: dump step {step} != frames.csv step {row['step']}")
    return Frame(positions=wrap_into_box(u.atoms.positions[:, :2].astype(np.float64), L),
                 velocities=u.atoms.velocities[:, :2].astype(np.float64),
                 ids=u.atoms.ids.astype(np.int64), box_length=L, step=step, tau=row["tau"],
                 t=row["t"], lam=row["lambda"], E=row["E"], path=str(row["path"]))


def iter_frames(run_dir, skip_damaged=False, rows=None):
    """Each dump of the run as a Frame, in τ order, one in memory at a time."""
    rows = dump_rows(run_dir, skip_damaged=skip_damaged) if rows is None else rows
    for u, row in zip(universes(rows), rows):
        yield frame_of(u, row)


class FramePass:
    """One pass over the run's trajectory: per frame the frames.csv values and each of
    `measures` ({name: function(Frame) -> any}); ``results.table`` holds {column: list over
    frames}, ``results.frames`` the frame count, ``results.kept`` {index: Frame} of the frames
    for which keep(index, row) is true (none by default: one frame in memory at a time).
    rows: dump_rows(run_dir) when the caller has them already."""

    def __init__(self, run_dir, measures=None, skip_damaged=False, rows=None, keep=None):
        self._run_dir = run_dir
        self._rows = dump_rows(run_dir, skip_damaged=skip_damaged) if rows is None else rows
        self._measures = dict(measures or {})
        self._keep = keep

    def run(self) -> "FramePass":
        self._prepare()
        for index, frame in enumerate(iter_frames(self._run_dir, rows=self._rows)):
            self._single_frame(index, frame)
        self._conclude()
        return self

    def _prepare(self):
        self.results = Results(table={name: [] for name in (*TABLE_COLUMNS, *self._measures)},
                               kept={})

    def _single_frame(self, index, frame):
        row = self._rows[index]
        table = self.results.table
        for name in TABLE_COLUMNS:
            table[name].append(row[name])
        for name, measure in self._measures.items():
            table[name].append(measure(frame))
        if self._keep is not None and self._keep(index, row):
            self.results.kept[index] = frame

    def _conclude(self):
        self.results.frames = len(self.results.table["tau"])
        for name in TABLE_COLUMNS:
            self.results.table[name] = np.asarray(self.results.table[name], dtype=np.float64)
