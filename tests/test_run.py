"""driver/run.py (+ scene, __main__): outputs, Haff's law, rank count, rescaling, deep cooling.

Small fast runs (N <= 1000, a few collisions per particle, ~1e4 steps each).
"""

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from analysis.models.theory import collision_frequency, gamma0, haff_energy
from driver.run import FRAME_COLUMNS, TIMESERIES_COLUMNS, CoolingRun, dump_name
from driver.settings import RunSettings
from physics.units import MASS

ROOT = Path(__file__).resolve().parent.parent


def read_table(path):
    return np.genfromtxt(path, delimiter=",", names=True, dtype=None, encoding="utf-8")


def run(out, **settings):
    return CoolingRun(RunSettings(**settings), out, progress_seconds=1e9).compute()


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("short")
    run(out, N=100, seed=4, kappa=0.02, steps_per_contact=20, tau_end=4.0,
        dump_tau=(0.0, 1.0, 4.0), checkpoint_every=50, calibrate=False)
    return out


def test_outputs_exist_with_the_contract_columns(short_run):
    header = (short_run / "timeseries.csv").read_text().splitlines()[0]
    assert tuple(header.split(",")) == TIMESERIES_COLUMNS
    frames = (short_run / "dumps" / "frames.csv").read_text().splitlines()
    assert tuple(frames[0].split(",")) == FRAME_COLUMNS
    assert [line.split(",")[0] for line in frames[1:]] == [dump_name(x) for x in (0, 1, 4)]
    for line in frames[1:]:
        assert (short_run / "dumps" / line.split(",")[0]).is_file()
    import json
    info = json.loads((short_run / "run.json").read_text())
    assert info["status"] == "complete"
    for key in ("N", "phi", "alpha", "seed", "kappa", "steps_per_contact", "T_ref", "L",
                "contact_time", "dt", "stiffness", "damping", "tau_end", "versions", "ranks"):
        assert key in info
    assert (short_run / "checkpoint" / "state.json").is_file()


def test_run_json_reports_the_plugins_spring_and_dashpot(short_run, tmp_path):
    # read from the plugin's log line (10 digits): the continuous contact they define lasts t_c
    # and has restitution alpha (contact ends when the overlap returns to zero; m_eff = 1/2)
    import json
    info = json.loads((short_run / "run.json").read_text())
    beta = info["damping"] / (2 * 0.5)
    omega = math.sqrt(info["stiffness"] / 0.5 - beta ** 2)
    assert_allclose(math.pi / omega, info["contact_time"], rtol=1e-8)
    assert_allclose(math.exp(-beta * math.pi / omega), info["alpha"], rtol=1e-8)
    # calibrated: the damping is the one tuned to the time step, not the continuous one
    run(tmp_path, N=100, seed=4, kappa=0.02, steps_per_contact=5, tau_end=0.2, calibrate=True)
    calibrated = json.loads((tmp_path / "run.json").read_text())
    assert abs(calibrated["damping"] / info["damping"] - 1) > 1e-3


def test_chunks_continue_as_one_run(tmp_path):
    # scene.run is "run N pre no": a run carries on from the last step's forces, so a run
    # split into 20 is bitwise the unsplit one (a set-up per split would recompute the dashpot
    # forces with the full-step velocity: ~1e-3 apart after 20 splits). fix ihs/rescale
    # rescales inside, at the same steps either way (tests/test_fix_rescale.py: stops)
    from mpi4py import MPI
    from driver.scene import CoolingGasScene
    s = RunSettings(N=100, seed=2, kappa=0.02, steps_per_contact=10)
    states = []
    for splits in (1, 20):
        scene = CoolingGasScene(s, tmp_path / f"log_{splits}.lammps", MPI.COMM_WORLD)
        scene.setup()
        for _ in range(splits):
            scene.run(400 // splits)
        states.append(scene.gather())
        scene.close()
    assert_array_equal(states[1][0], states[0][0])
    assert_array_equal(states[1][1], states[0][1])


def test_a_record_costs_one_chunk(short_run):
    # Records are rows, not dumps: a chunk that ends within half a spacing of its record has made
    # it. Past tau = 1 the records are chunk_tau apart: 12 up to tau = 4, each chunk ~12 pair
    # collisions at N = 100, so undershooting by half a spacing is a ~2-sigma event. An exact
    # target (the dump at 4 and the end) ends one chunk: fix ihs/rescale checks τ at every
    # step of that chunk (the Python driver needed up to 3 chunks to close in on each).
    # Counting a record only when reached within 1/N cost 106 chunks here.
    ts = read_table(short_run / "timeseries.csv")
    s = RunSettings(N=100, tau_end=4.0)
    records = [s.record_tau(i) for i in range(1, 1000) if 1.0 < s.record_tau(i) <= 4.0]
    rows = int(np.sum(ts["tau"] > 1.0 + 1e-9))
    assert rows <= len(records) + 1, (rows, len(records))
    assert rows >= len(records) - 1          # and records are not skipped (one may share its
                                             # chunk with the next, within half a spacing)


def test_time_and_collisions_are_monotone_and_energy_decays(short_run):
    ts = read_table(short_run / "timeseries.csv")
    assert np.all(np.diff(ts["tau"]) >= 0) and np.all(np.diff(ts["collisions"]) >= 0)
    assert np.all(np.diff(ts["t"]) > 0) and np.all(np.diff(ts["step"]) > 0)
    assert_allclose(ts["tau"], 2 * ts["collisions"] / 100)
    assert ts["tau"][-1] >= 4.0 - 1 / 100
    # Between single rows E may rise by the spring energy a contact gives back (~kappa);
    # one collision per particle apart it must fall by ~2 gamma0 = 14%, far beyond that.
    tau, E = ts["tau"], ts["E"]
    later = np.interp(tau[tau <= 3] + 1.0, tau, E)
    assert np.all(later < E[tau <= 3])


def test_energy_balance_through_the_rescalings(short_run):
    # dissipated is the drop of kinetic + spring energy, chunk by chunk, so E + dissipated = E0
    # up to the spring energy held at the record: at N = 100 one or two pairs in contact, each
    # holding up to a few % of E (3.2% seen), plus the change of that energy at the rescalings
    # (velocities are scaled, overlaps are not; < 0.5% of E). What this catches is a wrong power
    # of lambda in the real dissipation, which would miss by lambda^2 - 1 (> 30% here); the
    # exactness of the accounting is tested at N = 1000 (test_extremes: few steps per contact).
    ts = read_table(short_run / "timeseries.csv")
    assert ts["lambda"].max() > 1.15
    assert_allclose(ts["E"] + ts["dissipated"], 1.0, atol=2 * 0.02 + 0.005)


def test_dump_holds_real_velocities_readable_by_mdanalysis(short_run):
    import MDAnalysis as mda
    frames = read_table(short_run / "dumps" / "frames.csv")
    path = short_run / "dumps" / dump_name(4.0)
    # the dump has no mass column: MDAnalysis guesses 1, which is this project's mass unit
    with pytest.warns(UserWarning, match="Guessed all Masses to 1.0"):
        u = mda.Universe(str(path), format="LAMMPSDUMP", dt=1.0)
    assert len(u.atoms) == 100 and np.all(u.atoms.masses == MASS)
    v = u.atoms.velocities[:, :2].astype(float)
    # float32 in MDAnalysis: 1e-6 relative
    assert_allclose(0.5 * np.sum(v * v) / 100, frames["E"][-1], rtol=1e-5)
    text = np.loadtxt(path, skiprows=9)
    assert_allclose(0.5 * np.sum(text[:, 5:7] ** 2) / 100, frames["E"][-1], rtol=1e-13)
    L = RunSettings(N=100).box_length
    assert np.all((text[:, 2:4] >= 0) & (text[:, 2:4] < L))


def test_early_cooling_follows_haffs_law(tmp_path):
    # N = 1000: the energy lost up to τ is a sum of N τ/2 collision losses of relative spread 1
    # (the normal relative speed squared is exponential for a Maxwellian), so
    # SE(ln E) = (1 - α²) sqrt(τ / 2N); at fixed t the count τ(t) also fluctuates, SE(τ) =
    # sqrt(2τ/N), which moves ln E by 2 γ0 SE(τ). Finite κ: the soft-disk collision rate differs
    # from Enskog's by O(κ) (and Henderson's χ by ~1%), which shifts ln E by
    # 2 γ0 ω0 t/(1 + γ0 ω0 t) (κ + 0.01).
    N, alpha, kappa = 1000, 0.85, 0.01
    run(tmp_path, N=N, alpha=alpha, seed=7, kappa=kappa, steps_per_contact=20, tau_end=3.0)
    ts = read_table(tmp_path / "timeseries.csv")
    g0, w0 = gamma0(alpha), collision_frequency(0.4)
    for tau_check in (0.5, 1.0, 2.0, 3.0):
        i = np.argmin(abs(ts["tau"] - tau_check))
        tau, t = ts["tau"][i], ts["t"][i]
        x = g0 * w0 * t
        se = math.hypot((1 - alpha ** 2) * math.sqrt(tau / (2 * N)),
                        2 * g0 * math.sqrt(2 * tau / N))
        systematic = 2 * x / (1 + x) * (kappa + 0.01)
        deviation = math.log(ts["E"][i] / haff_energy(t, 1.0, w0, g0))
        assert abs(deviation) < 3 * se + systematic, (tau, deviation, se, systematic)


def test_two_ranks_give_the_same_series_as_one(tmp_path):
    # Force sums are ordered differently on 2 ranks, so the runs differ by round-off that the
    # dynamics amplifies (measured: 1e-9 relative in E by τ = 8 at N = 100). Over τ = 1 the
    # collision sequence is the same: integers equal, reals to 1e-9.
    args = dict(N=100, seed=9, kappa=0.02, steps_per_contact=20, tau_end=1.0, dump_tau=(1.0,))
    run(tmp_path / "one", **args)
    cmd = [str(ROOT / ".venv" / "bin" / "mpiexec"), "-n", "2", sys.executable, "-m", "driver",
           "run", "--out", str(tmp_path / "two"), "--N", "100", "--seed", "9", "--kappa", "0.02",
           "--steps-per-contact", "20", "--tau-end", "1", "--dump-tau", "1"]
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    one = read_table(tmp_path / "one" / "timeseries.csv")
    two = read_table(tmp_path / "two" / "timeseries.csv")
    for name in ("step", "collisions"):
        assert_array_equal(one[name], two[name])
    for name in ("t", "E", "lambda", "dissipated"):
        assert_allclose(one[name], two[name], rtol=1e-9)
    import json
    assert json.loads((tmp_path / "two" / "run.json").read_text())["ranks"] == 2


def test_rescaling_does_not_change_the_hard_disk_dynamics(tmp_path):
    # Same initial state, rescaled (omega rule) or not: E(t) and τ(t) agree within the
    # statistical error of one run (SE as in the Haff test, times sqrt 2 for two runs) plus
    # the O(κ) difference of soft-disk accuracy between the two (κ drifts without rescaling).
    N, alpha, kappa = 400, 0.85, 0.02
    common = dict(N=N, alpha=alpha, seed=12, kappa=kappa, steps_per_contact=20, tau_end=2.0)
    run(tmp_path / "rescaled", **common)
    run(tmp_path / "plain", rescale="none", **common)
    a = read_table(tmp_path / "rescaled" / "timeseries.csv")
    b = read_table(tmp_path / "plain" / "timeseries.csv")
    assert a["lambda"][-1] > 1.1 and np.all(b["lambda"] == 1.0)
    t = np.linspace(0.1, 0.9, 5) * min(a["t"][-1], b["t"][-1])
    tau = np.interp(t, a["t"], a["tau"])
    se_tau = np.sqrt(2) * np.sqrt(2 * tau / N)
    assert np.all(abs(tau - np.interp(t, b["t"], b["tau"])) < 3 * se_tau + kappa * tau)
    g0 = gamma0(alpha)
    se_lnE = np.sqrt(2) * np.hypot((1 - alpha ** 2) * np.sqrt(tau / (2 * N)), 2 * g0 * se_tau)
    dlnE = np.log(np.interp(t, a["t"], a["E"]) / np.interp(t, b["t"], b["E"]))
    assert np.all(abs(dlnE) < 3 * se_lnE + 2 * g0 * kappa * tau)


def test_deep_cooling_keeps_every_real_quantity_finite(tmp_path):
    # α = 0.3: clusters and flow slow the cooling, E_real = 1e-15 comes at τ ~ 700. Soft and
    # coarse (κ = 0.1, 10 steps per contact, calibrated dashpot) to keep it to ~1e5 steps:
    # this checks the bookkeeping, not the physics.
    run(tmp_path, N=100, alpha=0.3, seed=2, kappa=0.1, steps_per_contact=10, tau_end=None,
        E_end=1e-15, dump_tau=(), calibrate=True, chunk_tau=1.0)
    ts = read_table(tmp_path / "timeseries.csv")
    for name in TIMESERIES_COLUMNS:
        assert np.all(np.isfinite(ts[name][1:])), name
    assert ts["E"][-1] <= 1e-15 < ts["E"][-2]
    assert np.all(ts["E"] > 0)
    assert ts["lambda"][-1] > 1e7
    # the simulation itself stayed at a finite temperature: E λ² = E_sim is O(1-10) (above
    # T_ref when flow carries energy without collisions)
    assert 0.1 < ts["E"][-1] * ts["lambda"][-1] ** 2 < 100


def test_total_momentum_stays_at_round_off_through_deep_cooling(tmp_path):
    # Hard disks conserve the total momentum (zero) exactly. The integration's round-off residue
    # is constant in real units while the thermal speed falls ~1e4-fold by τ = 600 here (E 1e-16),
    # so unless the rescaling removes it, it grows relative to v̄ as E^-1/2: measured without the
    # removal 1.8e-12 (τ 300) and 9.7e-9 (τ 600); with it 3e-18 and 9e-18. The bound 1e-12 is
    # 1e4 x round-off (1e-16 per step over ~1e2 steps of a chunk) and 1e4 below the old growth.
    run(tmp_path, N=100, alpha=0.5, seed=2, kappa=0.05, steps_per_contact=10, calibrate=True,
        tau_end=600.0, dump_tau=(300.0, 600.0))
    for tau in (300.0, 600.0):
        d = np.loadtxt(tmp_path / "dumps" / dump_name(tau), skiprows=9)
        v = d[:, 5:7]
        drift = np.abs(v.mean(axis=0)).max() / np.sqrt(np.mean(np.sum(v * v, axis=1)))
        assert drift < 1e-12, (tau, drift)


def test_real_time_stop(tmp_path):
    run(tmp_path, N=100, seed=3, kappa=0.02, steps_per_contact=20, tau_end=None, t_end=0.3)
    ts = read_table(tmp_path / "timeseries.csv")
    assert ts["t"][-1] >= 0.3 > ts["t"][-2]


def test_command_line_refuses_bad_settings_before_any_work(tmp_path):
    from driver.__main__ import main
    assert main(["run", "--out", str(tmp_path / "x"), "--kappa", "0.9"]) == 2
    assert not (tmp_path / "x").exists()


def test_settings_refused_by_the_pair_style_leave_nothing_behind(tmp_path):
    # alpha 0.3 at 20 steps per contact misses the restitution by 3.8% (> 1%): LAMMPS refuses
    # it at the first set-up; the folder then holds no run.json, so the corrected command runs
    from driver.run import CoolingRun, RunRefused
    from driver.settings import RunSettings
    bad = RunSettings(N=30, phi=0.3, alpha=0.3, tau_end=0.5, kappa=0.02, steps_per_contact=20,
                      calibrate=False)
    with pytest.raises(RunRefused, match="restitution_tolerance"):
        CoolingRun(bad, tmp_path / "run", progress_seconds=1e9).compute()
    assert not (tmp_path / "run" / "run.json").exists()
    good = RunSettings(N=30, phi=0.3, alpha=0.3, tau_end=0.5, kappa=0.02, steps_per_contact=20,
                       calibrate=True)
    assert CoolingRun(good, tmp_path / "run", progress_seconds=1e9).compute().status == "complete"


def test_a_plugin_that_fails_to_load_is_reported_as_such(tmp_path):
    from driver.run import CoolingRun, RunRefused
    from driver.settings import RunSettings
    bad = tmp_path / "brokenplugin.so"
    bad.write_bytes(b"not an ELF file")
    with pytest.raises(RunRefused, match="failed to load"):
        CoolingRun(RunSettings(N=30, phi=0.3, tau_end=0.5), tmp_path / "run", plugin=bad,
                   progress_seconds=1e9).compute()


def test_dense_gas_warns_that_the_realised_kappa_is_off(tmp_path):
    # the rescaling starts from Enskog's rate, which underestimates the collision rate at
    # φ = 0.75: a short run (τ ≤ 3) realises 1.4x the set κ and says so; at φ = 0.4 within 2%
    import io
    from driver.run import KAPPA_REALISED_WARN
    said = {}
    for phi in (0.4, 0.75):
        stream = io.StringIO()
        CoolingRun(RunSettings(N=400, phi=phi, kappa=0.01, steps_per_contact=10, calibrate=True,
                               tau_end=3.0), tmp_path / f"phi{phi}", progress_seconds=1e9,
                   progress_stream=stream).compute()
        said[phi] = stream.getvalue()
    assert "warning: the realised kappa" not in said[0.4]
    assert "warning: the realised kappa" in said[0.75], said[0.75]
    import json
    for phi, off in ((0.4, False), (0.75, True)):
        realised = json.loads((tmp_path / f"phi{phi}" / "run.json").read_text())
        ratio = realised["kappa_realised_mean"] / 0.01
        assert (abs(ratio - 1.0) > KAPPA_REALISED_WARN) == off, (phi, ratio)


def test_a_run_made_by_another_plugin_build_is_refused_or_started_over(tmp_path):
    # plugin B: the same library with one byte appended (loads the same, another sha256)
    import hashlib
    import json
    import shutil
    from driver.plugin import DEFAULT_PLUGIN
    other = tmp_path / "other" / "ihsdiskplugin.so"
    other.parent.mkdir()
    shutil.copy(DEFAULT_PLUGIN, other)
    with open(other, "ab") as f:
        f.write(b"\0")
    out = tmp_path / "run"
    base = [sys.executable, "-m", "driver", "run", "--out", str(out), "--N", "30", "--phi", "0.3",
            "--tau-end", "0.5"]

    def driver(*extra):
        return subprocess.run(base + list(extra), cwd=ROOT, capture_output=True, text=True,
                              timeout=120)
    assert driver().returncode == 0
    first = (out / "timeseries.csv").read_text()
    refused = driver("--plugin", str(other))
    assert refused.returncode == 2
    assert "another build of the plugin" in refused.stderr, refused.stderr
    assert "already complete" in driver().stderr          # the same build: nothing to do
    restarted = driver("--plugin", str(other), "--plugin-changed", "restart")
    assert restarted.returncode == 0, restarted.stderr
    assert "starting it over" in restarted.stderr
    made = json.loads((out / "run.json").read_text())
    assert made["status"] == "complete"
    assert made["plugin_sha256"] == hashlib.sha256(other.read_bytes()).hexdigest()
    # the same code (only the file differs): the run made again is the same run
    assert (out / "timeseries.csv").read_text() == first


def driver_cli(out, *extra, launcher=(), env=None):
    import os
    cmd = [*launcher, sys.executable, "-m", "driver", "run", "--out", str(out), "--N", "30",
           "--phi", "0.3", "--tau-end", "0.5", *extra]
    return subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300,
                          env={**os.environ, **(env or {})})


# ".": a folder holding other files and no run (the run would be mixed into it)
@pytest.mark.parametrize("out", ["", "   ", "a_file", "a_file/run", "."])
def test_bad_out_is_refused_before_anything_is_written(tmp_path, out):
    # issue 10 case 9: --out "" wrote the run into the current directory
    (tmp_path / "a_file").write_text("not a folder\n")
    before = sorted(p.name for p in tmp_path.iterdir())
    done = subprocess.run([sys.executable, "-m", "driver", "run", "--out", out, "--N", "30",
                           "--phi", "0.3", "--tau-end", "0.5"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=120,
                          env={**__import__("os").environ, "PYTHONPATH": str(ROOT)})
    assert done.returncode == 2, done.stderr
    assert "--out" in done.stderr and "Traceback" not in done.stderr, done.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == before
    assert (tmp_path / "a_file").read_text() == "not a folder\n"


def test_a_folder_that_gains_the_lock_while_it_is_checked_is_a_run_folder(tmp_path, monkeypatch):
    # srun -n 2: rank 1 checked --out while rank 0 was creating its .lock; looking for the run's
    # files first and listing the folder after saw the lock in the listing only, refused the
    # run on rank 1 alone, and rank 0 waited in its next collective for ever (CI hung). The
    # lock appears here right after the folder's first look, whatever that look is.
    from pathlib import Path

    from driver.run import check_out
    out = tmp_path / "run"
    out.mkdir()
    real_iterdir, real_exists = Path.iterdir, Path.exists
    state = {"looked": False}

    def appear():
        if not state["looked"]:
            state["looked"] = True
            (out / ".lock").write_text("")

    def exists(self, *a, **k):
        result = real_exists(self, *a, **k)
        if self.parent == out:
            appear()
        return result

    def iterdir(self):
        entries = list(real_iterdir(self))
        if self == out:
            appear()
        return iter(entries)

    monkeypatch.setattr(Path, "exists", exists)
    monkeypatch.setattr(Path, "iterdir", iterdir)
    assert check_out(out) == out


def test_a_world_size_other_than_ranks_is_refused_before_the_folder_is_touched(tmp_path):
    # issue 11: srun -n 2 without PMI starts two 1-rank drivers; each believed it was the run
    refused = driver_cli(tmp_path / "run", "--ranks", "2")
    assert refused.returncode == 2, refused.stderr
    assert "2 MPI ranks asked for" in refused.stderr and "world has 1" in refused.stderr
    assert "srun" in refused.stderr and "PMI" in refused.stderr
    assert not (tmp_path / "run").exists()


def test_run_json_records_the_measured_world_size_and_the_job(tmp_path):
    import json
    mpiexec = (str(ROOT / ".venv" / "bin" / "mpiexec"), "-n", "2")
    done = driver_cli(tmp_path / "two", "--ranks", "2", launcher=mpiexec,
                      env={"SLURM_JOB_ID": "4242", "SLURM_JOB_NAME": "simulate_N30"})
    assert done.returncode == 0, done.stderr
    info = json.loads((tmp_path / "two" / "run.json").read_text())
    assert (info["ranks"], info["scheduler"], info["job_id"], info["job_name"]) == \
        (2, "slurm", "4242", "simulate_N30")
    env = {k: "" for k in ("SLURM_JOB_ID", "SLURM_JOB_NAME")}
    assert driver_cli(tmp_path / "one", "--ranks", "1", env=env).returncode == 0
    info = json.loads((tmp_path / "one" / "run.json").read_text())
    assert (info["ranks"], info["scheduler"], info["job_id"], info["job_name"]) == \
        (1, "none", "none", "none")


def test_plain_lmp_runs_the_scene_as_the_driver_does(tmp_path):
    # python -m driver lmp-command writes the initial state (a data file) and prints the plain
    # `lmp -in lammps_inputs/in.cooling_gas -var ...` command: fix ihs/rescale runs the whole
    # scene there. With no checkpoint but the first (a set-up at step 0, as the plain run's
    # `run 0`), the driver's run is the same trajectory: its end is the plain run's to the bit.
    import json
    import shlex
    flags = ["--N", "100", "--seed", "5", "--kappa", "0.02", "--steps-per-contact", "10",
             "--tau-end", "4", "--dump-tau", "1", "--checkpoint-every", "1000000"]
    made = subprocess.run([sys.executable, "-m", "driver", "lmp-command", "--data",
                           str(tmp_path / "init.data"), *flags], cwd=ROOT, capture_output=True,
                          text=True, timeout=120)
    assert made.returncode == 0, made.stderr
    command = shlex.split(made.stdout) + ["-log", "none"]
    assert command[:3] == [str(ROOT / ".venv" / "bin" / "lmp"), "-in",
                           str(ROOT / "lammps_inputs" / "in.cooling_gas")]
    plain = subprocess.run(command, cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert plain.returncode == 0, plain.stdout[-2000:]
    line = next(x for x in plain.stdout.splitlines() if x.startswith("cooling gas: finished"))
    words = line.split()
    value = {name: float(words[words.index(name) + 1]) for name in ("tau", "t", "E_real",
                                                                     "lambda")}
    done = subprocess.run([sys.executable, "-m", "driver", "run", "--out", str(tmp_path / "run"),
                           *flags], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    info = json.loads((tmp_path / "run" / "run.json").read_text())
    assert value["tau"] == info["tau_reached"] and value["t"] == info["t_reached"]
    assert value["E_real"] == info["E_reached"] and value["lambda"] == info["lambda_reached"]


def test_progress_lines_come_while_lammps_runs(tmp_path):
    # the run is in LAMMPS from stop to stop; fix ihs/rescale also stops it at the first chunk
    # end past the progress interval (rank 0's clock), so a line comes every interval
    import io
    stream = io.StringIO()
    CoolingRun(RunSettings(N=100, seed=2, kappa=0.02, steps_per_contact=10, tau_end=40.0),
               tmp_path, progress_seconds=1e-3, progress_stream=stream).compute()
    taus = [float(line.split()[2].rstrip(",")) for line in stream.getvalue().splitlines()
            if line.startswith("[driver] tau")]
    assert len(taus) >= 5 and np.all(np.diff(taus) > 0), stream.getvalue()


# what a driver run's start-up must not import (seconds of start-up each; the analysis' modules)
HEAVY_MODULES = ("scipy", "matplotlib", "MDAnalysis", "pyfftw", "importlib.metadata", "analysis")


def test_the_driver_run_path_imports_no_heavy_module():
    code = ("import sys, driver.__main__, driver.run, driver.scene, driver.run_record\n"
            "from driver.run_record import versions\nversions()\n"
            f"print([m for m in {HEAVY_MODULES!r} if m in sys.modules])")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True, cwd=Path(__file__).resolve().parent.parent)
    assert done.stdout.strip() == "[]"


def test_the_driver_runs_numpy_on_one_blas_thread_unless_told_otherwise():
    # the setting must come before numpy's first import, which is where OpenBLAS reads it
    code = ("import os, sys, driver.__main__\n"
            "print(os.environ['OPENBLAS_NUM_THREADS'], 'numpy' in sys.modules)")
    root = Path(__file__).resolve().parent.parent
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True, cwd=root, env=env)
    assert done.stdout.split() == ["1", "True"]
    kept = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True, cwd=root, env={**env, "OPENBLAS_NUM_THREADS": "2"})
    assert kept.stdout.split() == ["2", "True"]


def test_recorded_versions_are_the_installed_distributions():
    from importlib import metadata

    from driver.run_record import installed_version, versions
    recorded = versions()
    for package in ("lammps", "numpy", "mpi4py"):
        assert recorded[package] == metadata.version(package)
    assert installed_version("no_such_distribution_here") is None


def test_a_run_recorded_before_dump_format_resumes_as_text_and_is_refused_as_gz():
    # run.json of a run made before the setting existed has no dump_format: it wrote text
    from driver.run_record import refused_differences

    old = RunSettings(N=100, tau_end=4.0).to_dict()
    del old["dump_format"]
    assert refused_differences(old, RunSettings(N=100, tau_end=4.0).to_dict()) == ""
    gz = RunSettings(N=100, tau_end=4.0, dump_format="gz").to_dict()
    assert refused_differences(old, gz) == "dump_format: 'text' there, 'gz' here"
