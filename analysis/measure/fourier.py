"""Fourier modes of the flow, convention f_k = Σ_j v_j e^{−i k·r_j} (docs/physics.md §3).

Allowed wave vectors are k = 2π (n_x, n_y) / L; every function here takes the integer *mode
numbers* (n_x, n_y), so only allowed k can be asked for. Since v is real, f_{−k} = conj(f_k):
``mode_numbers(n_max)`` returns one of each ± pair.

* ``particle_modes``: exact sums over the particles (vectorised; cost N × M, for the few smallest k).
* ``GridFFT``: the whole spectrum of a gridded field (e.g. the cell momenta of
  ``CoarseGrainedFields``) with pre-planned pyfftw transforms (numpy.fft as fallback).
  ``gridded_flow_modes`` reads modes off it at cell centres r_c, i.e. Σ_c P_c e^{−i k·r_c}.
  Moving each particle to its cell centre changes a coherent mode by the cell window: on average
  u_k^grid = u_k / W(k) with W = sinc(k_x h/2) sinc(k_y h/2), a relative error 1 − W ≤ (|k| h)²/24
  (``window_correction=True`` divides it out), plus an incoherent part of relative size
  ~ |k| h / sqrt(12 N_coherent) (tests/test_fourier.py states the bound used).
* ``longitudinal_transverse``: u_k∥ = k̂·u_k, u_k⊥ = k̂ × u_k = k̂_x u_y − k̂_y u_x (2D).
* ``LineFFT``: irfft(multiplier · rfft(f)) along the last axis of an (n_fields, M) block with two
  planned FFTW objects (numpy.fft as the other backend): the spectral derivatives and the
  2/3-rule filter of the 1D hydrodynamics (analysis/models/hydrodynamics.py), its hot loop.

Plans are made once per shape and backend per process (``grid_fft``, ``line_fft``) and share one
FFTW wisdom (``_planned``).
"""

from __future__ import annotations

import importlib
import importlib.util

import numpy as np

from physics.contracts import positions_in_box, requires_compute

# pyfftw is pinned in requirements.lock; numpy.fft is the fallback if it is missing. It is
# imported at the first planned transform, not with this module: its import loads
# scipy.fftpack (0.3-0.6 s here), which the figure and merge jobs that import this module's
# users but never transform would pay in every process.
HAS_PYFFTW = importlib.util.find_spec("pyfftw") is not None


def _pyfftw():
    """The pyfftw module with its builders (imported once, on first use)."""
    importlib.import_module("pyfftw.builders")
    return importlib.import_module("pyfftw")


BACKENDS = ("pyfftw", "numpy")
# Planned pyfftw is faster than numpy.fft on every (n, n, 2) grid of benchmarks/bench_fft.py and
# for every (4, M) line of benchmarks/bench_hydro_fft.py (docs/performance.md §7); S(k) is the
# exception (structure.S_K_BACKEND).
DEFAULT_BACKEND = "pyfftw" if HAS_PYFFTW else "numpy"
PLANNER_EFFORT = "FFTW_MEASURE"
FFT_THREADS = 1           # the analysis runs many small frames; threads would only add overhead

# The hydrodynamics' 1D transforms (M = 16–80) are dominated by numpy.fft's per-call overhead,
# which two planned FFTW objects avoid: benchmarks/bench_hydro_fft.py, docs/performance.md §7.

_wisdom = None            # FFTW wisdom shared by every plan made in this process
_plans: dict = {}         # (class, shape..., backend) -> GridFFT or LineFFT


def mode_numbers(n_max, half_plane=True) -> np.ndarray:
    """(M, 2) int mode numbers with 0 < max(|n_x|, |n_y|) <= n_max, sorted by |n|.

    half_plane: keep one of each ± pair (n_x > 0, or n_x = 0 and n_y > 0).
    """
    if int(n_max) != n_max or n_max < 1:
        raise ValueError(f"n_max must be an integer >= 1, got {n_max!r}")
    r = np.arange(-int(n_max), int(n_max) + 1)
    nx, ny = (a.ravel() for a in np.meshgrid(r, r, indexing="ij"))
    keep = (nx != 0) | (ny != 0)
    if half_plane:
        keep &= (nx > 0) | ((nx == 0) & (ny > 0))
    n = np.stack([nx[keep], ny[keep]], axis=-1)
    order = np.lexsort((n[:, 1], n[:, 0], (n**2).sum(axis=1)))
    return n[order]


def wavevectors(modes, L) -> np.ndarray:
    """(M, 2) k = 2π n / L for integer mode numbers n."""
    return 2.0 * np.pi * _as_mode_numbers(modes) / _box_length(L)


def particle_modes(positions, velocities, L, kvectors) -> np.ndarray:
    """Exact f_k = Σ_j v_j e^{−i k·r_j} for the mode numbers ``kvectors`` ((M, 2) ints).

    velocities: (N, c) (or (N,) for a scalar, e.g. ones for the density) → (M, c) (or (M,)).
    """
    positions, L = positions_in_box(positions, L, n_min=1)   # the modes of one disk are modes
    values = np.asarray(velocities, dtype=np.float64)
    if values.shape[0] != positions.shape[0] or values.ndim not in (1, 2):
        raise ValueError(f"velocities must have shape (N,) or (N, c) with N = {len(positions)}, "
                         f"got {values.shape}")
    k = wavevectors(kvectors, L)
    phase = np.exp(-1j * (positions @ k.T))       # (N, M)
    return phase.T @ values


class GridFFT:
    """Real-to-complex 2D transforms of an (n, n, c) field over its two grid axes, planned once.

    freud style: ``GridFFT(n).compute(grid)`` then ``.spectrum`` ((c, n, n//2 + 1), numpy's rfftn
    layout and sign: Σ_ij g_ij e^{−2πi (n_x i + n_y j)/n}) or ``.modes(mode_numbers, L)``.
    """

    def __init__(self, n, n_components=2, backend=None):
        if int(n) != n or n < 1:
            raise ValueError(f"n (cells per side) must be an integer >= 1, got {n!r}")
        if int(n_components) != n_components or n_components < 1:
            raise ValueError(f"n_components must be an integer >= 1, got {n_components!r}")
        backend = check_backend(backend)
        self.n, self.n_components, self.backend = int(n), int(n_components), backend
        self._spectrum = None
        if backend == "pyfftw":
            self._input, self._plan = _planned(_plan_rfft2, self.n, self.n_components)

    def compute(self, grid):
        """Transform grid (n, n, c) (or (n, n) when c = 1). Returns self."""
        grid = np.asarray(grid, dtype=np.float64)
        if grid.ndim == 2 and self.n_components == 1:
            grid = grid[:, :, None]
        if grid.shape != (self.n, self.n, self.n_components):
            raise ValueError(f"grid must have shape {(self.n, self.n, self.n_components)}, "
                             f"got {grid.shape}")
        components_first = np.moveaxis(grid, -1, 0)
        if self.backend == "pyfftw":
            self._input[...] = components_first  # fill after planning (MEASURE scribbles on it)
            self._spectrum = self._plan().copy()  # the plan reuses its output array
        else:
            self._spectrum = np.fft.rfftn(components_first, axes=(1, 2))
        self._computed = True
        return self

    @property
    @requires_compute
    def spectrum(self) -> np.ndarray:
        return self._spectrum

    def modes(self, modes, L, window_correction=False) -> np.ndarray:
        """(M, c) Σ_c g_c e^{−i k·r_c} at cell centres r_c = (i + ½, j + ½) h, h = L / n.

        window_correction divides by sinc(k_x h/2) sinc(k_y h/2), the mean effect of putting each
        particle at its cell centre (module docstring).
        """
        n_modes = _as_mode_numbers(modes)
        if np.any(2 * np.abs(n_modes) >= self.n):
            raise ValueError(f"mode numbers must satisfy |n_x|, |n_y| < n/2 = {self.n / 2} "
                             f"(larger ones alias on an {self.n}² grid), got max "
                             f"{np.abs(n_modes).max()}")
        spec = self.spectrum
        nx, ny = n_modes[:, 0], n_modes[:, 1]
        flip = ny < 0  # rfftn keeps n_y >= 0; the rest is the conjugate of −k (real field)
        ix = np.where(flip, -nx, nx) % self.n
        iy = np.where(flip, -ny, ny)
        values = spec[:, ix, iy].T
        values = np.where(flip[:, None], np.conj(values), values)
        h = _box_length(L) / self.n
        k = 2.0 * np.pi * n_modes / _box_length(L)
        values = values * np.exp(-0.5j * h * k.sum(axis=1))[:, None]  # index i -> centre (i+½)h
        if window_correction:
            window = np.prod(np.sinc(k * h / (2.0 * np.pi)), axis=1)  # sin(kh/2)/(kh/2) per axis
            values = values / window[:, None]
        return values


class LineFFT:
    """``apply(f, multiplier)`` = irfft(multiplier · rfft(f)) along the last axis, n = M.

    f is (n_fields, M) (or (M,) when n_fields = 1); multiplier broadcasts against the
    (n_fields, M//2 + 1) spectrum (numpy's rfft layout and sign), e.g. ik for ∂y or a 0/1 mask
    for a filter. Returns a new array. The pyfftw backend executes two FFTW objects planned once
    on aligned buffers (r2c forward, c2r backward; FFTW's c2r is unnormalised, hence the 1/M).
    """

    def __init__(self, M, n_fields=1, backend=None):
        if int(M) != M or M < 2:
            raise ValueError(f"M (points per line) must be an integer >= 2, got {M!r}")
        if int(n_fields) != n_fields or n_fields < 1:
            raise ValueError(f"n_fields must be an integer >= 1, got {n_fields!r}")
        self.M, self.n_fields, self.backend = int(M), int(n_fields), check_backend(backend)
        self._shapes = {(self.n_fields, self.M)} | ({(self.M,)} if self.n_fields == 1 else set())
        if self.backend == "pyfftw":
            forward, backward = _planned(_plan_line, self.M, self.n_fields)
            self._real_in, self._spectrum = forward.input_array, forward.output_array
            self._real_out = backward.output_array
            self._execute_forward, self._execute_backward = forward.execute, backward.execute

    def apply(self, f, multiplier) -> np.ndarray:
        f = np.asarray(f)
        if f.shape not in self._shapes:   # a (M,) field must not broadcast into n_fields
            raise ValueError(f"f must have shape {(self.n_fields, self.M)}, got {f.shape}")
        if self.backend == "numpy":
            return np.fft.irfft(multiplier * np.fft.rfft(f, axis=-1), n=self.M, axis=-1)
        # the hot loop of the hydrodynamics: buffers and execute() bound once in __init__
        self._real_in[...] = f        # fill after planning (MEASURE scribbles on it)
        self._execute_forward()
        np.multiply(self._spectrum, multiplier, out=self._spectrum)
        self._execute_backward()
        out = self._real_out * (1.0 / self.M)      # a new array: the buffer is reused
        return out[0] if f.ndim == 1 else out


def grid_fft(n, n_components=2, backend=None) -> GridFFT:
    """A cached GridFFT: the plan is made once per (n, n_components, backend) per process."""
    return _cached(GridFFT, int(n), int(n_components), backend)


def line_fft(M, n_fields=1, backend=None) -> LineFFT:
    """A cached LineFFT: planned once per (M, n_fields, backend) per process."""
    return _cached(LineFFT, int(M), int(n_fields), backend)


def check_backend(backend) -> str:
    """The backend name (None: DEFAULT_BACKEND), refused unless usable here."""
    backend = DEFAULT_BACKEND if backend is None else backend
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    if backend == "pyfftw" and not HAS_PYFFTW:
        raise ValueError("backend 'pyfftw' requested but pyfftw is not importable; use 'numpy'")
    return backend


def gridded_flow_modes(fields, modes, window_correction=False, backend=None) -> np.ndarray:
    """(M, 2) momentum modes Σ_c P_c e^{−i k·r_c} / m of a computed CoarseGrainedFields.

    With m = 1 this approximates ``particle_modes(positions, velocities, L, modes)``.
    """
    fft = grid_fft(fields.cells_per_side, 2, backend).compute(fields.momentum / fields.mass)
    return fft.modes(modes, fields.box_length, window_correction=window_correction)


def longitudinal_transverse(modes, values):
    """(u_k∥, u_k⊥) = (k̂·u_k, k̂_x u_y − k̂_y u_x) for mode numbers (M, 2) and values (M, 2)."""
    n_modes = _as_mode_numbers(modes).astype(np.float64)
    values = np.asarray(values)
    if values.shape != n_modes.shape:
        raise ValueError(f"values must have shape {n_modes.shape} (one 2D vector per mode), "
                         f"got {values.shape}")
    norm = np.hypot(n_modes[:, 0], n_modes[:, 1])
    if np.any(norm == 0):
        raise ValueError("k = 0 has no direction: mode numbers must not be (0, 0)")
    kx, ky = n_modes[:, 0] / norm, n_modes[:, 1] / norm
    longitudinal = kx * values[:, 0] + ky * values[:, 1]
    transverse = kx * values[:, 1] - ky * values[:, 0]
    return longitudinal, transverse


# ---------------------------------------------------------------------- helpers

def _cached(cls, *shape_and_backend):
    shape, backend = shape_and_backend[:-1], check_backend(shape_and_backend[-1])
    key = (cls, *shape, backend)
    if key not in _plans:
        _plans[key] = cls(*shape, backend=backend)
    return _plans[key]


def _planned(plan, *args):
    """plan(*args) with the process's FFTW wisdom imported before and exported after."""
    global _wisdom
    pyfftw = _pyfftw()
    if _wisdom is not None:
        pyfftw.import_wisdom(_wisdom)
    result = plan(*args)
    _wisdom = pyfftw.export_wisdom()
    return result


def _plan_rfft2(n, n_components):
    """An aligned rfftn over axes (1, 2): (input buffer, the builder's FFTW object)."""
    pyfftw = _pyfftw()
    buffer = pyfftw.empty_aligned((n_components, n, n), dtype="float64")
    plan = pyfftw.builders.rfftn(buffer, axes=(1, 2), planner_effort=PLANNER_EFFORT,
                                 threads=FFT_THREADS, avoid_copy=True)
    return plan.input_array, plan


def _plan_line(M, n_fields):
    """(forward r2c, backward c2r) FFTW objects over the last axis of aligned (n_fields, M);
    the forward's output is the backward's input (the multiplier is applied in place)."""
    pyfftw = _pyfftw()
    spectrum = pyfftw.empty_aligned((n_fields, M // 2 + 1), dtype="complex128")
    forward = pyfftw.FFTW(pyfftw.empty_aligned((n_fields, M), dtype="float64"), spectrum,
                          axes=(-1,), direction="FFTW_FORWARD", flags=(PLANNER_EFFORT,),
                          threads=FFT_THREADS)
    # c2r may overwrite its input: apply() refills it (forward) before every execute
    backward = pyfftw.FFTW(spectrum, pyfftw.empty_aligned((n_fields, M), dtype="float64"),
                           axes=(-1,), direction="FFTW_BACKWARD",
                           flags=(PLANNER_EFFORT, "FFTW_DESTROY_INPUT"), threads=FFT_THREADS)
    return forward, backward


def _as_mode_numbers(modes) -> np.ndarray:
    arr = np.atleast_2d(np.asarray(modes))
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ValueError(f"kvectors/modes must be integer mode numbers of shape (M, 2), got {arr.shape}")
    rounded = np.rint(arr)
    if not np.all(np.isfinite(arr)) or np.any(rounded != arr):
        raise ValueError("kvectors/modes must be integer mode numbers (n_x, n_y), k = 2π n / L; "
                         f"got non-integers such as {arr.ravel()[np.flatnonzero(rounded != arr)[:1]]}")
    return rounded.astype(np.int64)


def _box_length(L) -> float:
    if not (np.ndim(L) == 0 and np.isfinite(L) and L > 0):
        raise ValueError(f"L (box length) must be a finite number > 0, got {L!r}")
    return float(L)
