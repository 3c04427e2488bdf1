"""A run's whole dump series as ONE MDAnalysis trajectory, streamed frame by frame.

* ``dump_rows(run_dir)``      -> frames.csv rows in τ order, each with its dump's ``path``
* ``universe(run_dir)``       -> an MDAnalysis Universe over every dump (text or .gz) of the run
* ``iter_frames(run_dir)``    -> one ``analysis.io.reading.Frame`` at a time (bounded memory: the
  chain reader holds one timestep; a 10⁶-disk frame is ~50 MB as float64 positions+velocities)
* ``FramePass(run_dir, measures).run()`` -> ``.results.table``: one row per frame of the
  frames.csv values and of each measure (a function of a Frame), in the MDAnalysis AnalysisBase
  idiom (_prepare / _single_frame / _conclude)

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
from MDAnalysis.analysis.base import AnalysisBase, Results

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


def universe(run_dir, rows=None):
    """One Universe over every dump of the run (MDAnalysis ChainReader of LAMMPSDUMP files)."""
    import MDAnalysis as mda

    rows = dump_rows(run_dir) if rows is None else rows
    paths = [str(r["path"]) for r in rows]
    with warnings.catch_warnings():
        # MDAnalysis guesses masses (all 1, as here) and warns; dt=1 keeps time = step.
        warnings.simplefilter("ignore", UserWarning)
        u = mda.Universe(paths[0], paths, format="LAMMPSDUMP", topology_format="LAMMPSDUMP",
                         dt=1.0)
    if u.trajectory.n_frames != len(paths):
        raise ValueError(f"{run_dir}: {u.trajectory.n_frames} snapshots in {len(paths)} dumps "
                         f"(expected one per file)")
    return u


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


def iter_frames(run_dir, skip_damaged=False):
    """Each dump of the run as a Frame, in τ order, one in memory at a time."""
    rows = dump_rows(run_dir, skip_damaged=skip_damaged)
    u = universe(run_dir, rows)
    for ts, row in zip(u.trajectory, rows):
        yield frame_of(u, row)


class FramePass(AnalysisBase):
    """One pass over the run's trajectory: per frame the frames.csv values and each of
    `measures` ({name: function(Frame) -> any}); ``results.table`` holds {column: list over
    frames}, ``results.frames`` the frame count, ``results.kept`` {index: Frame} of the frames
    for which keep(index, row) is true (none by default: one frame in memory at a time).
    rows: dump_rows(run_dir) when the caller has them already."""

    def __init__(self, run_dir, measures=None, skip_damaged=False, rows=None, keep=None,
                 **kwargs):
        self._rows = dump_rows(run_dir, skip_damaged=skip_damaged) if rows is None else rows
        self._universe = universe(run_dir, self._rows)
        super().__init__(self._universe.trajectory, **kwargs)
        self._measures = dict(measures or {})
        self._keep = keep

    def _prepare(self):
        self.results = Results(table={name: [] for name in (*TABLE_COLUMNS, *self._measures)},
                               kept={})

    def _single_frame(self):
        index = self._ts.frame
        row = self._rows[index]      # the chain's frame i is the i-th dump by τ
        frame = frame_of(self._universe, row)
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
