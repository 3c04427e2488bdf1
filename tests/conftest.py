"""Shared test material: the one module a test module imports besides the project's code.

Convention: no test module imports another. What two tests share (or a test and the MPI
subprocess it starts) lives here as plain functions and constants, imported with
``from conftest import NAME`` and called with the test's own sizes, seeds and scopes (a
module-scoped fixture in the test module when several tests read one object). The pytest
fixtures here are per-test folders only: ``synthetic_run`` (a fresh fake run) and
``snakemake_workdir`` (a private folder, removed afterwards). Imports of project code sit
inside the functions, so a broken module fails the tests that use it, not the collection of
every test.

``synthetic_run``: a fake run folder in the ARCHITECTURE.md formats.
The folder holds run.json, timeseries.csv, dumps/frames.csv and two dumps (τ = 1 and τ = 2) of
a known configuration: N = 400 disks on a jittered 20 × 20 lattice in L = 28.025 (φ = 0.4, no
overlaps), velocities = ê_x A cos(k0 y + θ) + Maxwellian noise at the planted T (zero total
momentum), A = a·sqrt(2T) with scaled amplitude a = 2. The timeseries is a smooth exponential
decay E = E0 exp(−2 g τ) with planted rate g, dτ/dt = w0 (E/E0)^½ integrated exactly: a format
fixture with planted numbers (``SyntheticRun``), not a physics check.

The other sections: synthetic states of known structure (regimes, structure), the run that
follows the theory's laws (``write_theory_run``: analyse, report, report pages, run figures),
the independent integration of one discrete collision (binary and discrete collision), the
LAMMPS gases (pair gas and its MPI subprocess; the shear-wave gas of viscosity and analyse),
and snakemake in a private folder (pipeline, stiff limit).
"""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

from physics.contracts import DUMP_ATOM_COLUMNS, FRAME_COLUMNS, TIMESERIES_COLUMNS, dump_name

# the planted tables and dumps use the driver's contracts (physics/contracts.py), not copies
TIMESERIES_HEADER = ",".join(TIMESERIES_COLUMNS)
FRAMES_HEADER = ",".join(FRAME_COLUMNS)


@dataclass
class SyntheticRun:
    path: Path
    N: int
    L: float
    phi: float
    alpha: float
    k0: float
    theta: float                 # phase of the planted shear
    scaled_amplitude: float      # a = A / v̄0
    decay_rate: float            # planted g in E = E0 exp(-2 g τ)
    omega0: float                # planted dτ/dt at τ = 0
    frames: list = field(default_factory=list)  # dicts: file, step, tau, t, lambda, E, T, A, positions, velocities


def write_dump(path, step, L, positions, velocities):
    """One LAMMPS text dump (the driver's columns) of 2D positions and velocities."""
    lines = ["ITEM: TIMESTEP", str(step), "ITEM: NUMBER OF ATOMS", str(len(positions)),
             "ITEM: BOX BOUNDS pp pp pp", f"0 {L:.17g}", f"0 {L:.17g}", "-0.5 0.5",
             "ITEM: ATOMS " + " ".join(DUMP_ATOM_COLUMNS)]
    for i, (r, v) in enumerate(zip(positions, velocities)):
        lines.append(f"{i + 1} 1 {r[0]:.17g} {r[1]:.17g} 0 {v[0]:.17g} {v[1]:.17g} 0")
    Path(path).write_text("\n".join(lines) + "\n")


def write_synthetic_run(path, seed=7) -> SyntheticRun:
    rng = np.random.default_rng(seed)
    path = Path(path)
    (path / "dumps").mkdir(parents=True, exist_ok=True)
    run = SyntheticRun(path=path, N=400, L=28.025, phi=0.4, alpha=0.85, k0=2 * np.pi / 28.025,
                       theta=0.7, scaled_amplitude=2.0, decay_rate=0.0694, omega0=4.137)
    settings = {"N": run.N, "phi": run.phi, "alpha": run.alpha, "seed": seed, "kappa": 0.01,
                "steps_per_contact": 50, "T_ref": 1.0, "L": run.L, "contact_time": 0.0024,
                "dt": 4.8e-5, "stiffness": 1.0e6, "damping": 100.0, "tau_end": 2.0,
                "dump_tau": [1.0, 2.0], "versions": {"synthetic": "conftest"}, "ranks": 1,
                "status": "complete"}
    (path / "run.json").write_text(json.dumps(settings, indent=1))

    # Timeseries: τ on a log grid then linear, E0 = 1.
    g, w0, E0, dt = run.decay_rate, run.omega0, 1.0, settings["dt"]
    tau = np.unique(np.concatenate([[0.0], np.geomspace(0.01, 1.0, 12), np.linspace(1.0, 2.0, 5)]))
    E = E0 * np.exp(-2 * g * tau)
    t = np.expm1(g * tau) / (g * w0)           # ∫ dτ / (w0 e^{-gτ})
    omega = w0 * np.sqrt(E / E0)
    lam = np.sqrt(E0 / E)                      # sim energy kept at E0
    step = np.rint(t / dt).astype(np.int64)  # a plausible step counter (t_sim ≈ t at λ ≈ 1)
    rows = [TIMESERIES_HEADER]
    for i in range(len(tau)):
        rows.append(",".join(f"{v:.17g}" for v in (step[i], step[i] * dt, t[i], tau[i], omega[i],
                                                    E[i], lam[i], 0.01, tau[i] * run.N / 2,
                                                    E0 - E[i])))
    (path / "timeseries.csv").write_text("\n".join(rows) + "\n")

    # Dumps at τ = 1, 2: same lattice, fresh noise, T set so that E matches the timeseries law.
    side = 20
    grid = (np.arange(side) + 0.5) * (run.L / side)
    lattice = np.stack(np.meshgrid(grid, grid, indexing="ij"), axis=-1).reshape(-1, 2)
    table = [FRAMES_HEADER]
    for tau_k in (1.0, 2.0):
        positions = lattice + rng.uniform(-0.15, 0.15, lattice.shape)
        E_k = E0 * np.exp(-2 * g * tau_k)
        T_k = E_k / (1 + run.scaled_amplitude**2 / 2)   # E = T + A²/4 in 2D with A² = 2T a²
        A_k = run.scaled_amplitude * np.sqrt(2 * T_k)
        noise = rng.normal(0.0, np.sqrt(T_k), positions.shape)
        velocities = noise - noise.mean(axis=0)
        velocities[:, 0] += A_k * np.cos(run.k0 * positions[:, 1] + run.theta)
        velocities -= velocities.mean(axis=0)
        t_k = np.expm1(g * tau_k) / (g * w0)
        step_k = int(np.rint(t_k / dt))
        name = dump_name(tau_k)
        write_dump(path / "dumps" / name, step_k, run.L, positions, velocities)
        E_measured = 0.5 * np.mean(np.sum(velocities**2, axis=1))
        lam_k = np.sqrt(E0 / E_k)
        table.append(f"{name},{step_k},{tau_k:.17g},{t_k:.17g},{lam_k:.17g},{E_measured:.17g}")
        run.frames.append({"file": name, "step": step_k, "tau": tau_k, "t": t_k, "lambda": lam_k,
                           "E": E_measured, "T": T_k, "A": A_k,
                           "positions": positions, "velocities": velocities})
    (path / "dumps" / "frames.csv").write_text("\n".join(table) + "\n")
    return run


@pytest.fixture
def synthetic_run(tmp_path) -> SyntheticRun:
    """A fake run folder (see module docstring); ``.path`` is the folder, ``.frames`` the truth."""
    return write_synthetic_run(tmp_path / "run")


# ---------------------------------------------------------------- synthetic states (regimes)
@dataclass
class SyntheticState:
    """One frame with known structure: positions (N, 2), velocities (N, 2) in a box of side L."""
    positions: np.ndarray
    velocities: np.ndarray
    L: float
    phi: float
    planted: dict = field(default_factory=dict)


def homogeneous_gas(N=1296, phi=0.4, T=1.0, seed=11) -> SyntheticState:
    """Uniform random positions (an ideal gas: S(k) = 1) and Maxwell velocities at T, no flow."""
    rng = np.random.default_rng(seed)
    L = float(np.sqrt(N * np.pi / (4.0 * phi)))
    velocities = rng.normal(0.0, np.sqrt(T), (N, 2))
    return SyntheticState(rng.uniform(0.0, L, (N, 2)), velocities - velocities.mean(axis=0), L,
                          phi)


FOUR_BLOCKS = tuple((i + a, j + b) for i in (0, 5) for j in (0, 5) for a in (0, 1) for b in (0, 1))


def planted_clusters(N=1296, phi=0.4, cells=10, cluster_cells=FOUR_BLOCKS, per_cluster_cell=28,
                     seed=12) -> SyntheticState:
    """Dense square clusters: each listed cell of a cells × cells grid holds exactly
    per_cluster_cell disks (28 in a 5.045σ cell: φ_cell = 0.86), the rest is an ideal gas over
    the other cells. The default: 4 clusters of 2 × 2 cells on a lattice of spacing L/2 (448 of
    the 1296 disks)."""
    rng = np.random.default_rng(seed)
    L = float(np.sqrt(N * np.pi / (4.0 * phi)))
    h = L / cells
    cluster = [np.array(c) * h + rng.uniform(0.0, h, (per_cluster_cell, 2)) for c in cluster_cells]
    gas = []
    taken = {tuple(c) for c in cluster_cells}
    while sum(len(g) for g in gas) < N - per_cluster_cell * len(cluster_cells):
        r = rng.uniform(0.0, L, 2)
        if (int(r[0] // h), int(r[1] // h)) not in taken:
            gas.append(r[None, :])
    positions = np.concatenate(cluster + gas)
    velocities = rng.normal(0.0, 1.0, positions.shape)
    return SyntheticState(positions, velocities - velocities.mean(axis=0), L, phi,
                          planted={"cluster_fraction": per_cluster_cell * len(cluster_cells) / N,
                                   "spacing": L / 2.0, "cell_side": h})


# ---------------------------------------------------------------- the theory's run
@dataclass(frozen=True)
class TheoryRunPlan:
    """What ``write_theory_run`` plants: N = 400, φ = 0.4, α = 0.85 to τ = 600.

    * timeseries.csv to τ = 600: d ln T̄/dτ switches smoothly from −2γ0 (Haff) to −2x (shear
      state) around τ = 80, E/T̄ from 1 to the theory's dγ0/(2x), dτ/dt = ω0 (T̄/T0)^½ integrated
      through a random collision clock (exponential waits, records at whole collisions),
      0.3 % multiplicative noise on E;
    * early dumps (τ = 1 … 20) with transverse modes at k0, √2 k0, 2k0 growing at the theory's
      z⊥(k) = γ0 − D⊥k² as noise-driven modes do (coherent power ∝ (e^{2zτ} − 1)/(2z),
      growth_fits.growth_from_noise) over Maxwellian noise;
    * late dumps (τ = 200, 250, … 600) in the shear state ê_x A0 v̄0 cos(k0 y + θ), with a
      planted half-period density modulation δñ = ε cos 2(k0y + θ) and
      δT̃ = −ratio·ε cos 2(k0y + θ).
    """
    N: int = 400
    phi: float = 0.4
    alpha: float = 0.85
    theta: float = 0.7              # phase of the late shear
    epsilon: float = 0.15           # the late half-period density modulation
    # every collision: 8 blocks of 2–3 dumps
    early_tau: tuple = tuple(float(t) for t in range(1, 21))
    late_tau: tuple = tuple(float(t) for t in range(200, 601, 50))  # 9 dumps: 8 blocks
    initial_mode_amplitude: float = 0.3  # ũ of each planted early mode at τ = 1 (it grows from 0)
    planted_file: str = "planted_late_state.json"  # per late dump: the planted T̄, A/v̄0, E/T̄


THEORY_RUN = TheoryRunPlan()


def _smooth_step(tau, centre=80.0, width=12.0):
    return 0.5 * (1.0 + np.tanh((tau - centre) / width))


def _theory_history(tau_fine):
    """ln T̄, E/T̄ and t on a fine τ grid, from the theory's rates."""
    from analysis.models import theory

    N, PHI, ALPHA = THEORY_RUN.N, THEORY_RUN.phi, THEORY_RUN.alpha
    g0 = theory.gamma0(ALPHA)
    rate_late = theory.temperature_decay_rate(N, PHI, ALPHA)
    E_over_T_late = theory.energy_over_temperature(N, PHI, ALPHA)
    s = _smooth_step(tau_fine)
    dlnT = -(2 * g0 * (1 - s) + rate_late * s)
    lnT = np.concatenate([[0.0], np.cumsum(0.5 * (dlnT[1:] + dlnT[:-1]) * np.diff(tau_fine))])
    omega0 = theory.collision_frequency(PHI, T=1.0)
    inv_omega = 1.0 / (omega0 * np.exp(0.5 * lnT))
    t = np.concatenate([[0.0], np.cumsum(0.5 * (inv_omega[1:] + inv_omega[:-1])
                                         * np.diff(tau_fine))])
    return lnT, 1.0 + (E_over_T_late - 1.0) * s, t


def _stratified_y(rng, L, k0, theta, epsilon, n):
    """y from the density 1 + ε cos 2(k0y+θ), stratified so strip counts carry ~no noise."""
    grid = np.linspace(0.0, L, 20001)
    density = 1.0 + epsilon * np.cos(2 * (k0 * grid + theta))
    cdf = np.concatenate([[0.0], np.cumsum(0.5 * (density[1:] + density[:-1]) * np.diff(grid))])
    cdf /= cdf[-1]
    quantiles = (np.arange(n) + rng.uniform(size=n)) / n
    return np.interp(quantiles, cdf, grid)


def write_theory_run(path, seed=3):
    """A run folder in the ARCHITECTURE.md formats that follows the theory's laws
    (``TheoryRunPlan``); the planted late-state truth in ``path / THEORY_RUN.planted_file``."""
    from analysis.fitting import growth_fits
    from analysis.models import theory

    plan = THEORY_RUN
    N, PHI, ALPHA, THETA, EPSILON = plan.N, plan.phi, plan.alpha, plan.theta, plan.epsilon
    rng = np.random.default_rng(seed)
    path = Path(path)
    (path / "dumps").mkdir(parents=True, exist_ok=True)
    L = theory.box_length(N, PHI)
    k0 = theory.k0(N, PHI)
    settings = {"N": N, "phi": PHI, "alpha": ALPHA, "seed": seed, "L": L, "tau_end": 600.0,
                "status": "complete"}

    tau_fine = np.linspace(0.0, 600.0, 300001)
    lnT_fine, ratio_fine, t_fine = _theory_history(tau_fine)
    tau_rec = np.unique(np.concatenate([[0.0], np.geomspace(0.01, 5.0, 40),
                                        np.arange(5.0, 600.0 + 1e-9, 2.0)]))
    counts = np.unique(np.round(tau_rec * N / 2).astype(int))  # records at whole collisions
    tau_rec = 2.0 * counts / N
    # as the driver records it: the τ the run ended at (its last record, 599 here)
    (path / "run.json").write_text(json.dumps({**settings, "tau_reached": float(tau_rec[-1])}))
    lnT = np.interp(tau_rec, tau_fine, lnT_fine)
    # the collision clock: the wait before collision c is exponential with mean 2/(N ω(τ_c)),
    # ω = ω0 (T̄/T0)^½ (energy is lost per collision, so the rate depends on the count)
    tau_c = 2.0 * np.arange(counts[-1]) / N
    omega_c = theory.collision_frequency(PHI) * np.exp(0.5 * np.interp(tau_c, tau_fine, lnT_fine))
    event_t = np.concatenate([[0.0], np.cumsum(rng.exponential(size=tau_c.size) * 2.0
                                               / (N * omega_c))])
    t = event_t[counts]
    E = np.exp(lnT) * np.interp(tau_rec, tau_fine, ratio_fine)
    E[1:] *= np.exp(rng.normal(scale=0.003, size=E.size - 1))
    omega = np.concatenate([[theory.collision_frequency(PHI)],
                            np.diff(tau_rec) / np.diff(t)])
    rows = [TIMESERIES_HEADER] + [
        f"{i},{t[i]:.17g},{t[i]:.17g},{tau_rec[i]:.17g},{omega[i]:.17g},{E[i]:.17g},1,0.01,"
        f"{tau_rec[i] * N / 2:.17g},{1 - E[i]:.17g}" for i in range(tau_rec.size)]
    (path / "timeseries.csv").write_text("\n".join(rows) + "\n")

    table = [FRAMES_HEADER]
    truth = []
    planted = {"k": [], "z": []}
    early_modes = [  # (mode numbers k/k0, unit flow direction ⟂ k)
        (np.array([0.0, 1.0]), np.array([1.0, 0.0])),
        (np.array([1.0, 1.0]), np.array([1.0, -1.0]) / np.sqrt(2)),
        (np.array([0.0, 2.0]), np.array([1.0, 0.0])),
    ]
    for n_vec, _ in early_modes:
        k = k0 * np.linalg.norm(n_vec)
        planted["k"].append(k)
        planted["z"].append(theory.z_perp(k, PHI, ALPHA))
    for step, tau_k in enumerate(plan.early_tau + plan.late_tau, start=1):
        T = float(np.exp(np.interp(tau_k, tau_fine, lnT_fine)))
        v0 = np.sqrt(2 * T)
        if tau_k in plan.early_tau:
            positions = rng.uniform(0.0, L, size=(N, 2))
            velocities = rng.normal(scale=np.sqrt(T), size=(N, 2))
            for (n_vec, direction), z in zip(early_modes, planted["z"]):
                a = plan.initial_mode_amplitude * np.sqrt(growth_fits.growth_from_noise(tau_k, z))
                velocities += np.outer(a * v0 * np.cos(k0 * positions @ n_vec), direction)
        else:
            positions = np.column_stack([rng.uniform(0.0, L, N),
                                         _stratified_y(rng, L, k0, THETA, EPSILON, N)])
            arg = 2 * (k0 * positions[:, 1] + THETA)
            local_T = T * (1 - theory.density_temperature_ratio(PHI, ALPHA) * EPSILON
                           * np.cos(arg))
            velocities = rng.normal(size=(N, 2)) * np.sqrt(local_T)[:, None]
            A = theory.shear_amplitude(N, PHI, ALPHA) * v0
            flow = A * np.cos(k0 * positions[:, 1] + THETA)
            velocities[:, 0] += flow
            # planted truth of this dump: T̄ is the spatial mean of T(r), which is T (cos(arg)
            # averages to 0 over the box; the particle mean is T(1 − 2.33 ε²/2), 2.6% lower)
            energy = 0.5 * np.mean(flow**2) + local_T.mean()     # flow + (d/2) T per particle
            truth.append({"tau": tau_k, "T": T, "A_over_v0": float(A / np.sqrt(2 * T)),
                          "E_over_T": float(energy / T)})
        velocities -= velocities.mean(axis=0)
        name = dump_name(tau_k)
        write_dump(path / "dumps" / name, step, L, positions, velocities)
        E_k = 0.5 * np.mean(np.sum(velocities**2, axis=1))
        t_k = float(np.interp(tau_k, tau_rec, t))
        table.append(f"{name},{step},{tau_k:.17g},{t_k:.17g},1,{E_k:.17g}")
    (path / "dumps" / "frames.csv").write_text("\n".join(table) + "\n")
    (path / plan.planted_file).write_text(json.dumps(truth))
    return path


# ---------------------------------------------------------------- one discrete collision
def verlet_restitution(alpha, nc, phase, contact_time=0.01):
    """Restitution of one head-on collision integrated by velocity Verlet with nc steps per
    contact, the onset `phase` (0-1) of a step: m_eff gap'' = F, F = k·overlap − c·u_half while
    overlapping, k and c of the ideal spring-dashpot at α. Independent of the plugin (the
    oracle of its discrete restitution); contact_time only scales time, not the result."""
    log_a = math.log(alpha)
    K = (math.pi**2 + log_a**2) / contact_time**2     # k / m_eff
    C = -2.0 * log_a / contact_time                    # c / m_eff
    return verlet_outcome(K, C, contact_time / nc, phase)


def verlet_outcome(K, C, dt, phase):
    """Outgoing normal speed of a unit incoming one: spring K and dashpot C per unit m_eff, the
    dashpot fed the half-step velocity, contact over when the gap reopens."""
    gap, u, a, touched = phase * dt, -1.0, 0.0, False
    while True:
        uh = u + 0.5 * dt * a
        gap += dt * uh
        a = -K * gap - C * uh if gap < 0.0 else 0.0
        touched = touched or gap < 0.0
        u = uh + 0.5 * dt * a
        if touched and gap >= 0.0:
            return u


# ---------------------------------------------------------------- LAMMPS gases
PROJECT_ROOT = Path(__file__).resolve().parent.parent
PAIR_COMPARISON_INPUT = PROJECT_ROOT / "lammps_inputs" / "in.pair_comparison"
PAIR_COMPARISON_OMEGA = 4.137  # collisions per time per particle at φ 0.4, T 1 (docs/physics.md)
PAIR_COMPARISON_KAPPA = 0.01   # contact time over mean free time


def pair_comparison_gas(style="ihs", alpha=0.85, nc=50, newton="on", comm=None, n=20,
                        atomstyle="sphere", integrator="nve"):
    """An n × n disk gas at φ 0.4 of lammps_inputs/in.pair_comparison with pair style `style`
    (ihs: ihs/disk with ``compute cp all pair ihs/disk``; granular, granhooke: LAMMPS' own)."""
    from driver.lammps_instance import new_lammps

    lmp = new_lammps(comm=comm, plugin=style == "ihs")
    settings = dict(pairstyle=style, n=n, phi=0.4, seed=7, alpha=alpha,
                    tc=PAIR_COMPARISON_KAPPA / PAIR_COMPARISON_OMEGA, nc=nc, newton=newton,
                    skin=0.3, atomstyle=atomstyle, integrator=integrator)
    for name, value in settings.items():
        lmp.command(f"variable {name} index {value}")
    lmp.file(str(PAIR_COMPARISON_INPUT))
    if style == "ihs":
        lmp.command("compute cp all pair ihs/disk")
    lmp.command("thermo_style custom step ke pe")
    return lmp


def gathered_state(lmp):
    """(x, y) positions and velocities of every atom, gathered in id order, as (N, 2) arrays."""
    x = lmp.gather_atoms("x", 1, 3)
    v = lmp.gather_atoms("v", 1, 3)
    n = lmp.get_natoms()
    return (np.ctypeslib.as_array(x).reshape(n, 3)[:, :2].copy(),
            np.ctypeslib.as_array(v).reshape(n, 3)[:, :2].copy())


class CommandLog:
    """A stand-in LAMMPS instance that records its commands and runs nothing (who builds which
    lines: tests of driver.scene's users)."""

    def __init__(self):
        self.commands = []

    def command(self, line):
        self.commands.append(line)

    def create_atoms(self, *args):
        pass

    def close(self):
        pass


def lammps_gas_settings(N, phi, alpha, kappa=0.01, steps_per_contact=10):
    """The settings analysis.stages.viscosity.rebuild takes for an N-disk gas at φ, α, κ."""
    from analysis.models import theory

    L_box = float(theory.box_length(N, phi))
    omega = float(theory.collision_frequency(phi, 1.0))
    contact_time = kappa / omega
    return {"N": N, "phi": phi, "alpha": alpha, "L": L_box, "contact_time": contact_time,
            "dt": contact_time / steps_per_contact, "diameter": 1.0, "calibrate": True,
            "skin": 0.25, "T_ref": 1.0, "omega_ref": omega}


def lattice_gas(rng, settings, T=1.0):
    """N disks on a jittered square lattice (no overlaps at φ = 0.4), Maxwellian velocities."""
    N, L_box = settings["N"], settings["L"]
    side = int(round(math.sqrt(N)))
    a = L_box / side
    grid = (np.stack(np.meshgrid(np.arange(side), np.arange(side)), -1).reshape(-1, 2) + 0.5) * a
    positions = grid + rng.uniform(-0.5, 0.5, grid.shape) * (a - 1.0) * 0.9
    velocities = rng.normal(scale=math.sqrt(T), size=(N, 2))
    return positions, velocities - velocities.mean(0)


def shear_wave_gas(seed, settings, amplitude=1.5):
    """A gas with the wave A v̄0 cos(k0 y) after ~10 collisions per particle (the lattice's
    structure relaxed), run in LAMMPS: (positions, velocities). Elastic when settings' α is 1."""
    from analysis.stages import viscosity

    positions, velocities = lattice_gas(np.random.default_rng(seed), settings)
    k0 = 2 * np.pi / settings["L"]
    velocities[:, 0] += amplitude * math.sqrt(2.0) * np.cos(k0 * positions[:, 1])
    lmp = viscosity.rebuild(positions, velocities, settings)
    try:
        lmp.command("run 10000")
        return (np.mod(lmp.numpy.extract_atom("x")[:settings["N"], :2], settings["L"]),
                lmp.numpy.extract_atom("v")[:settings["N"], :2].copy())
    finally:
        lmp.close()


# ---------------------------------------------------------------- snakemake (pipeline, stiff limit)
SNAKEMAKE = str(Path(sys.executable).parent / "snakemake")
PIPELINE_CONFIGS = {"default": [],
                    "test": ["--configfile", str(PROJECT_ROOT / "config" / "test.yaml")],
                    "paper": ["--configfile", str(PROJECT_ROOT / "config" / "paper.yaml")]}


@pytest.fixture
def snakemake_workdir():
    """A private temporary folder. Not pytest's tmp_path: the machine's other pytest sessions
    prune /tmp/pytest-of-<user>, which could delete it under a minutes-long snakemake run."""
    path = Path(tempfile.mkdtemp(prefix="ihs_snakemake_test_"))
    yield path
    shutil.rmtree(path, ignore_errors=True)


def snakemake(workdir, *args, timeout=300):
    """Run snakemake from the project root with its working directory in `workdir`."""
    command = [SNAKEMAKE, "--snakefile", str(PROJECT_ROOT / "Snakefile"), "--directory",
               str(workdir), *args]
    return subprocess.run(command, cwd=PROJECT_ROOT, capture_output=True, text=True,
                          timeout=timeout)


def dry_run_over_test_config(workdir, text, *args):
    """A dry run of the pipeline with config/test.yaml and a file holding `text` over it:
    (return code, stdout + stderr)."""
    override = Path(workdir) / "override.yaml"
    override.write_text(text)
    result = snakemake(workdir, "-n", *args, *PIPELINE_CONFIGS["test"], str(override))
    return result.returncode, result.stdout + result.stderr


def job_counts(output: str) -> dict:
    """The 'Job stats' table of a dry run as {rule: count}."""
    table = output.split("Job stats:", 1)[1].splitlines()
    counts = {}
    for line in table[3:]:  # header, rule of dashes, then rows until "total"
        parts = line.split()
        if len(parts) != 2 or not parts[1].isdigit():
            break
        counts[parts[0]] = int(parts[1])
    return counts


# ---------------------------------------------------------------- estimates and their errors
# (tests/test_fits.py, test_clock_fits.py, test_shear_fits.py, test_growth_fits.py)
# Single fits must land within 3 standard errors of the planted value (0.3 % two-sided misses
# per check for Gaussian estimates). Calibration: over 200 seeded repetitions the scatter of an
# estimate against the rms of its reported sem; the scatter is known to ~5 %, so 20 % is allowed.
N_REPETITIONS = 200
CALIBRATION_TOLERANCE = 0.20


def assert_calibrated(estimates, sems, label):
    import numpy as np
    scatter = np.std(estimates, ddof=1)
    reported = np.sqrt(np.mean(np.square(sems)))
    assert abs(reported / scatter - 1.0) < CALIBRATION_TOLERANCE, \
        f"{label}: scatter {scatter:.3g} vs reported sem {reported:.3g}"


def assert_within_sigmas(estimate, planted, n_sigma=3.0):
    assert abs(estimate.value - planted) < n_sigma * estimate.sem, \
        f"{estimate.value} ± {estimate.sem} vs planted {planted}"


# The small run of the resume tests (tests/test_checkpoint.py, tests/test_signals.py): its
# command-line settings and the files a resumed run must leave bitwise an uninterrupted run's
RESUME_CLI = ["--N", "100", "--seed", "6", "--kappa", "0.02", "--steps-per-contact", "20",
              "--tau-end", "10", "--dump-tau", "1", "3", "6"]
RESUME_OUTPUTS = ("timeseries.csv", "dumps/frames.csv", "dumps/tau_00001.00.dump",
                  "dumps/tau_00003.00.dump", "dumps/tau_00006.00.dump")


def assert_same_outputs(a, b):
    for name in RESUME_OUTPUTS:
        assert (a / name).read_bytes() == (b / name).read_bytes(), name


# ---------------------------------------------------------------- text in figures
# Every visible, non-empty Text artist of a figure (titles, axis labels, the tick labels drawn,
# legend entries, notes, keys) measured by its window extent after fig.canvas.draw(); two
# overlap when their boxes come closer than TEXT_GAP_PX (at 100 dpi: figure 1's top-axis
# "1000600" was 2.9 px apart, read as one number).
TEXT_GAP_PX = 3.0


def drawn_tick_labels(fig) -> tuple[set, set]:
    """(every tick label, the tick labels drawn): ticks outside an axis' view are laid out but
    not drawn, and would count as phantom overlaps."""
    every, drawn = set(), set()
    for ax in fig.axes:
        for axis in ax._axis_map.values():
            for tick in axis.get_major_ticks() + axis.get_minor_ticks():
                every.update((tick.label1, tick.label2))
            if not (ax.axison and axis.get_visible()):   # axes off, or a twin's shared axis
                continue
            for tick in axis._update_ticks():     # the ticks within the view, as drawn
                drawn.update(label for label in (tick.label1, tick.label2)
                             if label.get_visible())
    return every, drawn


def visible_texts(fig):
    """(text, box) of every text the figure shows."""
    import matplotlib.text
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    every_tick, drawn_tick = drawn_tick_labels(fig)
    out = []
    for text in fig.findobj(matplotlib.text.Text):
        if not text.get_visible() or not text.get_text().strip():
            continue
        if text in every_tick and text not in drawn_tick:
            continue
        if text.axes is not None and not text.axes.get_visible():
            continue
        box = text.get_window_extent(renderer)
        if box.width > 0 and box.height > 0:
            out.append((text.get_text(), box))
    return out


def text_overlaps(fig) -> list[tuple[str, str]]:
    """The pairs of texts (by their strings) closer than TEXT_GAP_PX."""
    import itertools
    pairs = []
    for (a, box_a), (b, box_b) in itertools.combinations(visible_texts(fig), 2):
        dx = min(box_a.x1, box_b.x1) - max(box_a.x0, box_b.x0)
        dy = min(box_a.y1, box_b.y1) - max(box_a.y0, box_b.y0)
        if dx > -TEXT_GAP_PX and dy > -TEXT_GAP_PX:
            pairs.append((a, b))
    return pairs


def restart_header():
    """(magic, version) of fix ihs/rescale's restart blob, as plugins/fix_ihs_rescale.h declares
    them (tests/test_fix_rescale.py, tests/test_checkpoint.py plant other values)."""
    import re
    text = (Path(__file__).resolve().parents[1] / "plugins" / "fix_ihs_rescale.h").read_text()
    return tuple(float(re.search(rf"double {name} = ([0-9.]+);", text).group(1))
                 for name in ("RESTART_MAGIC", "RESTART_VERSION"))
