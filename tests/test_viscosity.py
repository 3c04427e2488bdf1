"""Tests of analysis/stages/viscosity.py: the strips' kinetic stress and flow (numpy), the per-atom
virial of pair ihs/disk summed per strip (LAMMPS), and Enskog's η recovered from an elastic
shear wave (slow)."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from analysis.stages import viscosity
from conftest import CommandLog, lammps_gas_settings, lattice_gas, shear_wave_gas, write_dump
from physics.contracts import FRAME_COLUMNS, dump_name

L, N_STRIPS = 28.0, 8


def _planted(rng, n, T=1.0, amplitude=0.8, stress=0.3, theta=0.4):
    """Uniform positions; v_x = A cos(k0y + θ) + c_x, v_y = c_y with Gaussian c of variance T
    and correlation ⟨c_x c_y⟩ = −stress·sin(k0y + θ) (a planted kinetic P_xy(y)/n)."""
    k0 = 2 * np.pi / L
    positions = rng.uniform(0, L, size=(n, 2))
    y = positions[:, 1]
    rho = -stress * np.sin(k0 * y + theta) / T
    z1, z2 = rng.standard_normal((2, n))
    c_x = math.sqrt(T) * z1
    c_y = math.sqrt(T) * (rho * z1 + np.sqrt(1 - rho ** 2) * z2)
    velocities = np.column_stack([amplitude * np.cos(k0 * y + theta) + c_x, c_y])
    return positions, velocities


def test_strip_sample_recovers_the_planted_kinetic_stress_temperature_and_shear_rate():
    rng = np.random.default_rng(5)
    n, T, A, stress, theta = 40000, 1.0, 0.8, 0.3, 0.4
    positions, velocities = _planted(rng, n, T, A, stress, theta)
    sample = viscosity.strip_sample(positions, velocities, L, flow_axis=0, n_strips=N_STRIPS)
    k0, h = 2 * np.pi / L, L / N_STRIPS
    lo, hi = np.arange(N_STRIPS) * h, (np.arange(N_STRIPS) + 1) * h
    density = n / L ** 2
    # strip means of the planted fields (exact integrals over each strip)
    planted_stress = (density * stress * (np.cos(k0 * hi + theta) - np.cos(k0 * lo + theta))
                      / (k0 * h))
    planted_rate = A * (np.cos(k0 * hi + theta) - np.cos(k0 * lo + theta)) / h
    counts = sample.counts
    # sampling error of Σ c_x c_y per strip: sqrt(count·(T² + ρ²T²)) / area
    sem_stress = np.sqrt(counts * (T ** 2 + stress ** 2)) / (h * L)
    assert np.all(np.abs(sample.kinetic_stress - planted_stress) < 4 * sem_stress)
    # the fitted flow's error: ~ (T/n)^½ per coefficient, times k0 for the rate
    assert np.allclose(sample.shear_rate, planted_rate, atol=6 * k0 * math.sqrt(2 * T / n))
    # T per strip: Maxwellian sem T·(1/count)^½ (two components)
    assert np.all(np.abs(sample.temperature - T) < 4 * T / np.sqrt(counts))
    # (k0 part of the flow)² per strip: A² times the exact strip mean of cos²(k0y + θ)
    planted_u2 = A ** 2 * (0.5 + (np.sin(2 * (k0 * hi + theta)) - np.sin(2 * (k0 * lo + theta)))
                           / (4 * k0 * h))
    assert np.allclose(sample.flow_k0_squared, planted_u2, rtol=6 * math.sqrt(2 * T / n) / A)
    # the other axis: flow along y varying with x gives the same numbers with x and y swapped
    swapped = viscosity.strip_sample(positions[:, ::-1], velocities[:, ::-1], L, flow_axis=1,
                                     n_strips=N_STRIPS)
    assert np.allclose(swapped.kinetic_stress, sample.kinetic_stress, rtol=1e-12, atol=1e-12)


def test_strip_sample_recovers_a_planted_normal_stress_difference():
    # the thermal velocities made anisotropic, ⟨c_x²⟩ = T(1 + δ), ⟨c_y²⟩ = T(1 − δ): per strip
    # P_xx − P_yy = 2δ nT; its sampling error sqrt(count·2T²(1+δ²))·… /area, 4σ
    rng = np.random.default_rng(8)
    n, T, A, delta, theta = 40000, 1.0, 0.8, 0.1, 0.4
    positions, velocities = _planted(rng, n, T, A, 0.0, theta)
    k0 = 2 * np.pi / L
    flow = A * np.cos(k0 * positions[:, 1] + theta)
    velocities = np.column_stack([flow + (velocities[:, 0] - flow) * math.sqrt(1 + delta),
                                  velocities[:, 1] * math.sqrt(1 - delta)])
    sample = viscosity.strip_sample(positions, velocities, L, flow_axis=0, n_strips=N_STRIPS)
    h = L / N_STRIPS
    planted = 2 * delta * T * sample.counts / (h * L)
    sem = np.sqrt(sample.counts * 2 * T ** 2 * (2 + 2 * delta ** 2)) / (h * L)
    assert np.all(np.abs(sample.kinetic_normal_difference - planted) < 4 * sem)
    # isotropic: no normal stress difference, also with the flow along y (x and y swapped)
    positions, velocities = _planted(rng, n, T, A, 0.0, theta)
    swapped = viscosity.strip_sample(positions[:, ::-1], velocities[:, ::-1], L, flow_axis=1,
                                     n_strips=N_STRIPS)
    assert np.all(np.abs(swapped.kinetic_normal_difference) < 4 * sem)


def test_mode_inertia_is_one_plus_half_the_density_modulation():
    # n = n̄(1 + δ cos 2ψ) with the flow A cos ψ: the mode's momentum is n̄A(1 + δ/2); on 16
    # strips of a k0 wave the strip means lower δ's weight by sinc(2k0h/2)·sinc… (< 0.7% here)
    k0, h = 2 * np.pi / L, L / 16
    lo, hi = np.arange(16) * h, (np.arange(16) + 1) * h
    theta, delta = 0.3, 0.2
    wave = (np.sin(2 * (k0 * hi + theta)) - np.sin(2 * (k0 * lo + theta))) / (2 * k0 * h)
    counts, u2 = 1 + delta * wave, 0.5 + 0.5 * wave     # strip means of n/n̄ and cos²ψ
    assert viscosity.mode_inertia(counts, u2) == pytest.approx(1 + delta / 2, rel=7e-3)
    assert viscosity.mode_inertia(np.ones(16), u2) == pytest.approx(1.0)


def test_rheology_model_is_the_closure_at_the_strips_shear_rate():
    # the strips' η of the hydrodynamics' rheology closure: Garzó–Dufty's at γ̇ → 0, thinned by
    # rheology.UniformShearRheology at a* = |γ̇|/ω; a strip without a temperature stays NaN
    from analysis.models import rheology, theory, transport
    models = viscosity._models(0.85)
    n = np.array([0.51, 0.42, 0.5])
    T = np.array([0.8, 1.4, np.nan])
    phi = n * np.pi / 4
    assert_allclose(models["rheology"](n, T, np.zeros(3))[:2],
                    models["garzo_dufty"](n[:2], T[:2], 0.0), rtol=1e-12)
    a_star = 0.27
    rate = a_star * theory.collision_frequency(phi[:2], T[:2])
    eta = models["rheology"](n, T, np.append(rate, 0.1))
    expected = transport.coefficients(phi[:2], T[:2], 0.85).shear_viscosity * \
        rheology.UniformShearRheology(0.85, phi[:2]).compute(a_star).viscosity_ratio
    assert_allclose(eta[:2], expected, rtol=1e-12)
    assert np.all(eta[:2] < models["garzo_dufty"](n[:2], T[:2], 0.0)) and np.isnan(eta[2])


def test_strip_sample_refuses_bad_parameters():
    positions, velocities = _planted(np.random.default_rng(1), 100)
    with pytest.raises(ValueError, match="flow_axis"):
        viscosity.strip_sample(positions, velocities, L, flow_axis=2)
    with pytest.raises(ValueError, match="n_strips"):
        viscosity.strip_sample(positions, velocities, L, flow_axis=0, n_strips=1)
    for kwargs, name in (({"window_tau": 0}, "window_tau"), ({"sample_tau": -1}, "sample_tau"),
                         ({"n_strips": 2}, "n_strips"), ({"max_dumps": 0}, "max_dumps"),
                         ({"window_tau": 1, "sample_tau": 2}, "sample_tau")):
        with pytest.raises(ValueError, match=name):
            viscosity.ShearViscosity(**kwargs)


def test_rebuild_runs_the_drivers_scene_builder(monkeypatch):
    # the run's scene as the driver builds it (driver.scene, one text): the pair style lines
    # come from its builder, with the run's own settings
    from driver import scene

    monkeypatch.setattr(scene, "pair_commands", lambda *args: [f"pair {args}"])
    settings = lammps_gas_settings(100, 0.4, 0.85)
    positions, velocities = lattice_gas(np.random.default_rng(2), settings)
    lmp = viscosity.rebuild(positions, velocities, settings, lmp=CommandLog())
    assert f"pair {(0.85, settings['contact_time'], 1.0, True)}" in lmp.commands
    assert not [c for c in lmp.commands if c.startswith("pair_")]
    assert lmp.commands[:8] == scene.box_commands(settings["L"])
    assert scene.dynamics_commands(settings["dt"], 0.25) == lmp.commands[9:14]


def test_per_atom_virial_summed_per_strip_is_the_global_virial():
    # pair ihs/disk tallies with ev_tally (a central force): the per-atom virial of compute
    # stress/atom, binned per strip every step by fix ave/chunk, must add up to the pressure
    # compute's virial averaged over the same steps, to round-off
    pytest.importorskip("lammps")
    settings = lammps_gas_settings(100, 0.4, 0.85)
    positions, velocities = lattice_gas(np.random.default_rng(2), settings)
    lmp = viscosity.rebuild(positions, velocities, settings)
    try:
        every = 2000         # ~2 collisions per particle: ~100 collisions
        viscosity.add_strip_virial(lmp, settings["L"], 1, N_STRIPS, every)
        lmp.command("compute virial all pressure NULL virial")
        lmp.command(f"fix global_virial all ave/time 1 {every} {every} c_virial[4] c_virial[1]")
        lmp.command(f"fix global_normal all ave/time 1 {every} {every} c_virial[1] c_virial[2]")
        lmp.command("compute sum_xx all reduce sum c_virial_atom[1]")
        lmp.command(f"fix atom_xx all ave/time 1 {every} {every} c_sum_xx")
        lmp.command(f"run {every}")
        area = settings["L"] ** 2
        strips = viscosity.read_strip_virial(lmp, N_STRIPS)
        normal = viscosity.read_strip_normal_virial(lmp, N_STRIPS, flow_axis=0)
        global_xy = lmp.extract_fix("global_virial", 0, 1, 0) * area
        global_xx = lmp.extract_fix("global_virial", 0, 1, 1) * area
        global_n1 = (lmp.extract_fix("global_normal", 0, 1, 0)
                     - lmp.extract_fix("global_normal", 0, 1, 1)) * area
        atom_xx = -lmp.extract_fix("atom_xx", 0, 0)
        collisions = float(lmp.numpy.extract_compute("cp", 0, 1)[0])
    finally:
        lmp.close()
    assert collisions > 10                       # the window saw collisions
    assert abs(global_xx) > 0 and abs(strips.sum()) > 0
    assert strips.sum() == pytest.approx(global_xy, rel=1e-10, abs=1e-12 * abs(global_xx))
    assert atom_xx == pytest.approx(global_xx, rel=1e-10)
    # the normal stress difference's collisional part alike (W_xx − W_yy, flow along x)
    assert normal.sum() == pytest.approx(global_n1, rel=1e-9, abs=1e-12 * abs(global_xx))


def _decay_D(positions, velocities, settings, tau=40):
    """D⊥ from the wave's own decay: ln A(τ) falls at D⊥k0² per collision (no rescaling)."""
    from analysis.fitting import shear_fits

    L_box, N = settings["L"], settings["N"]
    lmp = viscosity.rebuild(positions, velocities, settings)
    taus, log_A = [], []
    try:
        lmp.command("run 0")       # compute pair reads the tallies of an evaluated step
        start = float(lmp.numpy.extract_compute("cp", 0, 1)[0])
        for _ in range(tau):
            x = np.mod(lmp.numpy.extract_atom("x")[:N, :2], L_box)
            v = lmp.numpy.extract_atom("v")[:N, :2].copy()
            taus.append(2 * (float(lmp.numpy.extract_compute("cp", 0, 1)[0]) - start) / N)
            log_A.append(math.log(shear_fits.fit_shear_state(x, v, L_box).amplitude.value))
            lmp.command("run 1000")
    finally:
        lmp.close()
    return -np.polyfit(taus, log_A, 1)[0] / (2 * np.pi / L_box) ** 2


@pytest.mark.slow
def test_stress_viscosity_reproduces_the_decay_of_an_elastic_shear_wave():
    # Elastic disks (α = 1), N = 400, φ = 0.4, a shear wave 1.5 v̄0 cos(k0y) (a* ≈ 0.08,
    # Newtonian): the D⊥ = η_mode/(m n̄ ω) of the measured stress must be the D⊥ at which the
    # wave decays in the same gas (momentum balance, no theory in between); 3 combined
    # standard errors over independent gases. Measured (seeds 21–30): stress 0.328 ± 0.009,
    # decay 0.310 ± 0.016, Enskog (Gass) 0.340: this MD's η is 3–9% below Enskog's.
    pytest.importorskip("lammps")
    from analysis.io.reading import Frame

    settings = lammps_gas_settings(400, 0.4, 1.0)
    L_box, n_bar = settings["L"], 400 / settings["L"] ** 2
    stress, decay = [], []
    seeds = range(21, 31)          # independent gases: the scatter between them is the error
    for seed in seeds:
        x, v = shear_wave_gas(seed, settings)
        frame = Frame(positions=x, velocities=v, ids=np.arange(1, 401), box_length=L_box,
                      step=0, tau=200.0, lam=1.0)
        window = viscosity.run_window(frame, settings, window_tau=40.0)
        stress.append(window.mode_sums["P_gamma"] / window.mode_sums["gamma2"]
                      / (n_bar * window.collision_rate))
        decay.append(_decay_D(x, v, settings))
    stress, decay = np.array(stress), np.array(decay)
    sem = math.hypot(stress.std(ddof=1), decay.std(ddof=1)) / math.sqrt(len(seeds))
    print("elastic shear wave D_perp: stress", stress, "decay", decay)
    assert abs(stress.mean() - decay.mean()) < 3 * sem, (stress, decay)
    assert sem < 0.025      # the test can fail: a bias above ~0.075 (25%) is resolved


def test_a_strip_without_disks_is_left_out_of_the_window():
    # small N: a strip that empties has no temperature; the window's sums leave it out
    # instead of failing on NaN (here a 10 × 10 lattice in 16 strips: ~6 strips start empty)
    pytest.importorskip("lammps")
    from analysis.io.reading import Frame

    settings = lammps_gas_settings(100, 0.4, 0.85)
    positions, velocities = lattice_gas(np.random.default_rng(4), settings)
    L_box = settings["L"]
    frame = Frame(positions=positions, velocities=velocities, ids=np.arange(1, 101),
                  box_length=L_box, step=0, tau=200.0, lam=1.0)
    window = viscosity.run_window(frame, settings, n_strips=16, window_tau=0.5)
    assert np.isnan(window.temperature).any() or (window.counts < 2).any()
    assert np.isfinite(window.mode_sums["P_gamma"]) and window.mode_sums["gamma2"] > 0
    assert all(np.isfinite(v) for v in window.mode_sums.values())


def _write_gas_run(path, settings, seeds=(21, 22), taus=(200.0, 300.0)):
    """A run folder (run.json, dumps/) holding elastic shear-wave gases as its 'late dumps'."""
    import json

    (path / "dumps").mkdir(parents=True)
    (path / "run.json").write_text(json.dumps(settings))
    table = [",".join(FRAME_COLUMNS)]
    for step, (seed, tau) in enumerate(zip(seeds, taus), start=1):
        x, v = shear_wave_gas(seed, settings)
        name = dump_name(tau)
        write_dump(path / "dumps" / name, step, settings["L"], x, v)
        table.append(f"{name},{step},{tau},{tau},1,{0.5 * np.mean(np.sum(v ** 2, 1))}")
    (path / "dumps" / "frames.csv").write_text("\n".join(table) + "\n")
    return path


def test_cli_measures_a_run_folder_and_summarises_over_runs(tmp_path, capsys):
    pytest.importorskip("lammps")
    settings = lammps_gas_settings(400, 0.4, 1.0)
    runs = [_write_gas_run(tmp_path / f"run{i}", settings, seeds=(21 + 2 * i, 22 + 2 * i))
            for i in range(2)]
    viscosity.main([str(r) for r in runs] + ["--window-tau", "1", "--phase-table"])
    out = capsys.readouterr().out
    assert out.count("2 dumps") == 2 and "mean ± s.e. over the 2 runs" in out
    assert "| ψ (rad) | n/n̄ |" in out and out.count("\n| +") + out.count("\n| -") == 16
    assert "| η_eff/η_rheology | N1/p | N1/p rheology | steep |" in out
    # a folder with one late dump is skipped with the reason, the others still measured
    short = _write_gas_run(tmp_path / "short", settings, seeds=(30,), taus=(250.0,))
    viscosity.main([str(short), str(runs[0]), "--window-tau", "1", "--json"])
    captured = capsys.readouterr()
    assert "skipped (1 dumps with τ >= 200" in captured.err
    assert captured.out.count('"dumps": 2') == 1
