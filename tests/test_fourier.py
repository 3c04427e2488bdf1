"""analysis/measure/fourier.py: particle sums, planned grid FFTs, longitudinal/transverse split.

Cell-assignment error (bound used below): with δ_j the offset of particle j from its cell centre,
uniform in the cell, E[e^{−i k·δ}] = W(k) = sinc(k_x h/2) sinc(k_y h/2), 1 − W ≤ (|k| h)²/24.
For velocities independent of δ the window-corrected grid mode g_k/W differs from the exact sum
f_k by a zero-mean complex variable of variance s² = Σ_j v_j² (1/W² − 1) (per component);
|g/W − f| < 3 s fails with probability e^{−9} per mode. Uncorrected, the mean error on a coherent
mode is the factor 1 − W = O((k h)²).
"""

import numpy as np
import numpy.testing as npt
import pytest

from analysis.measure import fourier
from analysis.measure.fields import CoarseGrainedFields
from analysis.measure.fourier import (GridFFT, LineFFT, grid_fft, gridded_flow_modes, line_fft,
                                      longitudinal_transverse, mode_numbers, particle_modes,
                                      wavevectors)

L = 28.025


def window(modes, h):
    k = wavevectors(modes, L)
    return np.prod(np.sinc(k * h / (2 * np.pi)), axis=1)


def test_mode_numbers_half_plane_sorted():
    m = mode_numbers(1)
    npt.assert_array_equal(m, [[0, 1], [1, 0], [1, -1], [1, 1]])
    m2 = mode_numbers(3)
    assert len(m2) == (7 * 7 - 1) // 2
    as_set = {tuple(v) for v in m2}
    assert not any((-a, -b) in as_set for a, b in as_set)
    assert np.all(np.diff((m2**2).sum(axis=1)) >= 0)
    assert len(mode_numbers(2, half_plane=False)) == 24


@pytest.mark.parametrize("n", [14, 15, 32])
def test_pyfftw_equals_numpy_fft(n):
    grid = np.random.default_rng(n).normal(size=(n, n, 2))
    a = GridFFT(n, backend="pyfftw").compute(grid).spectrum
    b = GridFFT(n, backend="numpy").compute(grid).spectrum
    npt.assert_allclose(a, b, rtol=0, atol=1e-10 * np.abs(b).max())
    npt.assert_allclose(b, np.moveaxis(np.fft.fft2(grid, axes=(0, 1)), -1, 0)[:, :, : n // 2 + 1],
                        atol=1e-12 * np.abs(b).max())


def test_plans_are_cached_and_wisdom_kept():
    first = grid_fft(16)
    assert grid_fft(16) is first and fourier._wisdom is not None
    grid = np.random.default_rng(0).normal(size=(16, 16, 2))
    spec1 = first.compute(grid).spectrum
    first.compute(np.zeros_like(grid))      # the plan reuses its buffers ...
    assert np.all(first.spectrum == 0)
    npt.assert_allclose(spec1, GridFFT(16, backend="numpy").compute(grid).spectrum,
                        atol=1e-10 * np.abs(spec1).max())   # ... but a returned spectrum is a copy


@pytest.mark.parametrize("M", [16, 26, 81])
def test_line_fft_derivative_and_filter_match_numpy(M):
    # ∂y of resolved sines is exact up to round-off (~1e-15 of the largest value, 1e-12 allowed);
    # the two backends run different FFT algorithms, so they agree to round-off, not bit for bit
    y = np.arange(M) * L / M
    k = 2 * np.pi / L * np.arange(1, 5)[:, None]
    fields = np.sin(k * y) + 0.3                               # (4, M), with a mean
    ik = 2j * np.pi * np.fft.rfftfreq(M, d=L / M)
    keep = np.arange(ik.size) <= 2
    for backend in ("pyfftw", "numpy"):
        fft = LineFFT(M, 4, backend=backend)
        npt.assert_allclose(fft.apply(fields, ik), k * np.cos(k * y), rtol=0, atol=1e-12)
        filtered = fft.apply(fields, keep)                      # k0, 2k0 and the mean stay
        npt.assert_allclose(filtered[:2], fields[:2], rtol=0, atol=1e-12)
        npt.assert_allclose(filtered[2:], 0.3, rtol=0, atol=1e-12)
        one = LineFFT(M, 1, backend=backend).apply(fields[0], ik)
        assert one.shape == (M,)
        npt.assert_allclose(one, k[0] * np.cos(k[0] * y), rtol=0, atol=1e-12)


def test_line_fft_is_planned_once_per_shape(monkeypatch):
    plans = []
    planner = fourier._plan_line
    monkeypatch.setattr(fourier, "_plans", {})
    monkeypatch.setattr(fourier, "_plan_line", lambda *a: plans.append(a) or planner(*a))
    first = line_fft(26, 4, "pyfftw")
    assert line_fft(26, 4, "pyfftw") is first and line_fft(26, 4) is first   # default: pyfftw
    line_fft(26, 1, "pyfftw")
    line_fft(26, 4, "numpy")                                   # numpy plans nothing
    assert plans == [(26, 4), (26, 1)] and fourier._wisdom is not None   # wisdom kept
    rng = np.random.default_rng(6)
    a, b = rng.normal(size=(2, 4, 26))
    ik = 2j * np.pi * np.fft.rfftfreq(26)
    da = first.apply(a, ik)
    saved = da.copy()
    first.apply(b, ik)                                         # the plan reuses its buffers ...
    npt.assert_array_equal(da, saved)                          # ... a returned array is new


def test_negative_modes_are_conjugates():
    grid = np.random.default_rng(1).normal(size=(14, 14, 2))
    fft = GridFFT(14).compute(grid)
    m = mode_numbers(3)
    npt.assert_allclose(fft.modes(-m, L), np.conj(fft.modes(m, L)), rtol=1e-12)


def test_grid_modes_match_particle_sums_within_the_cell_window_bound():
    rng = np.random.default_rng(2)
    N, T = 4000, 1.0
    positions = rng.uniform(0, L, (N, 2))
    velocities = rng.normal(0, np.sqrt(T), (N, 2))
    fields = CoarseGrainedFields().compute(positions, velocities, L)
    h = fields.cell_side
    m = mode_numbers(2)
    exact = particle_modes(positions, velocities, L, m)
    W = window(m, h)
    assert np.all(1 - W <= (np.hypot(*wavevectors(m, L).T) * h) ** 2 / 24)
    for backend in ("pyfftw", "numpy"):
        corrected = gridded_flow_modes(fields, m, window_correction=True, backend=backend)
        s = np.sqrt((velocities**2).sum(axis=0)[None, :] * (1 / W**2 - 1)[:, None])
        assert np.all(np.abs(corrected - exact) < 3 * s)


def test_coherent_wave_grid_error_is_the_window_factor():
    rng = np.random.default_rng(3)
    N, A = 20000, 1.5
    positions = rng.uniform(0, L, (N, 2))
    k = wavevectors([[0, 1]], L)[0]
    velocities = np.zeros((N, 2))
    velocities[:, 0] = A * np.cos(positions @ k)
    fields = CoarseGrainedFields().compute(positions, velocities, L)
    exact = particle_modes(positions, velocities, L, [[0, 1]])[0, 0]
    raw = gridded_flow_modes(fields, [[0, 1]])[0, 0]
    W = window([[0, 1]], fields.cell_side)[0]
    s = np.sqrt(np.sum(velocities[:, 0] ** 2) * (1 / W**2 - 1))
    assert abs(raw / W - exact) < 3 * s
    assert abs(raw - exact) > 3 * s          # the O((k h)²) attenuation is resolved
    npt.assert_allclose(abs(exact), N * A / 2, rtol=3 * np.sqrt(2 / N))


def test_transverse_wave_has_no_longitudinal_part():
    rng = np.random.default_rng(4)
    N, A, B = 5000, 2.0, 0.7
    positions = rng.uniform(0, L, (N, 2))
    n_wave = np.array([[1, 1]])
    k = wavevectors(n_wave, L)[0]
    khat = k / np.linalg.norm(k)
    perp = np.array([-khat[1], khat[0]])
    velocities = A * np.cos(positions @ k)[:, None] * perp
    par, tra = longitudinal_transverse(n_wave, particle_modes(positions, velocities, L, n_wave))
    assert abs(par[0]) < 1e-12 * abs(tra[0])
    npt.assert_allclose(abs(tra[0]), N * A / 2, rtol=3 * np.sqrt(2 / N))
    fields = CoarseGrainedFields().compute(positions, velocities, L)
    gpar, gtra = longitudinal_transverse(n_wave, gridded_flow_modes(fields, n_wave))
    assert abs(gpar[0]) < 1e-12 * abs(gtra[0])
    # A longitudinal wave added on another k shows up only in its own longitudinal part.
    n_long = np.array([[0, 2]])
    velocities[:, 1] += B * np.sin(positions @ wavevectors(n_long, L)[0])
    both = np.vstack([n_wave, n_long])
    par, tra = longitudinal_transverse(both, particle_modes(positions, velocities, L, both))
    assert abs(par[0]) < 3 * B * np.sqrt(N / 2)     # cross-talk: random sum of the other wave
    npt.assert_allclose(abs(par[1]), N * B / 2, rtol=3 * np.sqrt(2 / N))
    assert abs(tra[1]) < 3 * A * np.sqrt(N / 2)


def test_scalar_particle_modes():
    positions = np.random.default_rng(5).uniform(0, L, (100, 2))
    rho = particle_modes(positions, np.ones(100), L, mode_numbers(1))
    assert rho.shape == (4,)
    npt.assert_allclose(rho[0], np.exp(-2j * np.pi * positions[:, 1] / L).sum())


def test_bad_inputs_are_refused():
    positions = np.zeros((3, 2))
    with pytest.raises(ValueError, match="integer mode numbers"):
        particle_modes(positions, np.zeros((3, 2)), L, [[0.2242, 0.0]])
    with pytest.raises(ValueError, match="velocities"):
        particle_modes(positions, np.zeros((4, 2)), L, [[1, 0]])
    with pytest.raises(ValueError, match="L"):
        wavevectors([[1, 0]], 0.0)
    with pytest.raises(ValueError, match="backend"):
        GridFFT(8, backend="cuda")
    with pytest.raises(ValueError, match="n "):
        GridFFT(0)
    fft = GridFFT(8)
    with pytest.raises(RuntimeError, match="compute"):
        fft.spectrum
    with pytest.raises(ValueError, match="shape"):
        fft.compute(np.zeros((8, 9, 2)))
    fft.compute(np.zeros((8, 8, 2)))
    with pytest.raises(ValueError, match="alias"):
        fft.modes([[4, 0]], L)
    with pytest.raises(ValueError, match=r"\(0, 0\)"):
        longitudinal_transverse([[0, 0]], np.zeros((1, 2)))
    with pytest.raises(ValueError, match="n_max"):
        mode_numbers(0)
    with pytest.raises(ValueError, match="M "):
        LineFFT(1)
    with pytest.raises(ValueError, match="n_fields"):
        LineFFT(16, 0)
    with pytest.raises(ValueError, match="backend"):
        line_fft(16, 1, "cuda")
    with pytest.raises(ValueError, match=r"shape \(4, 16\)"):   # no silent broadcasting
        LineFFT(16, 4).apply(np.zeros(16), np.ones(9))


def test_pyfftw_is_imported_by_the_first_planned_transform_only():
    # a process that imports the figures or the sweep merge but never transforms does not pay
    # pyfftw's import (it loads scipy.fftpack); the first planned transform imports it
    import subprocess
    import sys
    from pathlib import Path

    probe = ("import sys\n"
             "import analysis.present.figures.sweep_figures, analysis.stages.sweep\n"
             "from analysis.measure import fourier\n"
             "print('pyfftw' in sys.modules)\n"
             "fourier.line_fft(16, 2, 'pyfftw')\n"
             "print('pyfftw' in sys.modules)\n")
    root = Path(__file__).resolve().parent.parent
    out = subprocess.run([sys.executable, "-c", probe], cwd=root, capture_output=True,
                         text=True, timeout=120, check=True).stdout.split()
    assert out == ["False", "True"], out
    assert fourier.DEFAULT_BACKEND == "pyfftw"      # pinned in requirements.lock
