"""The freely cooling scene in LAMMPS: lammps_inputs/in.cooling_gas plus the disks from Python.

`CoolingGasScene` owns one LAMMPS instance (on every rank of `comm`) and offers what the run loop
needs: run to the next stop of fix ihs/rescale (which holds the clocks and rescales the
velocities inside the run), read the fix's values and its rows, gather the particles for a dump,
write a restart file. With rescale=False it is the bare soft-disk gas (run n steps, the pair
style's counters, the kinetic and spring energy: scripts/plugin_check.py). Every method is
collective: call it on all ranks.
"""

from __future__ import annotations

from dataclasses import fields
from pathlib import Path

import numpy as np

from driver.initial_state import InitialState
from driver.lammps_paths import command_with_path, lammps_word
from driver.rank0 import on_rank0
from driver.rescaling import FIX_COLUMNS, FIX_VECTOR, fix_variables
from driver.settings import RunSettings

# RunSettings' defaults (one place: the dataclass) for what a run.json may lack
_DEFAULTS = {f.name: f.default for f in fields(RunSettings)}

SCRIPT = Path(__file__).resolve().parent.parent / "lammps_inputs" / "in.cooling_gas"


def find_plugin() -> Path:
    """The ihs/disk plugin ($IHS_PLUGIN or build/plugin/ihsdiskplugin.so; clear error if absent)."""
    from driver.plugin import plugin_path
    return Path(plugin_path())


def _lammps_number(x: float) -> str:
    return repr(float(x))      # shortest text that reads back to the same double


# --- the scene's LAMMPS commands: the one builder (the driver's in.cooling_gas is checked equal
# to it in tests/test_scene.py; the viscosity rebuild and the plan check run it) -------
def box_commands(L: float) -> list[str]:
    """The empty periodic 2D box of side L (one atom type of mass 1), atoms kept in id order."""
    L = _lammps_number(L)
    return ["units lj", "dimension 2", "boundary p p p", "atom_style atomic",
            # no spatial sorting: a resumed run must keep the atom order of the uninterrupted one
            "atom_modify map array sort 0 0",
            f"region box block 0 {L} 0 {L} -0.5 0.5", "create_box 1 box", "mass 1 1.0"]


def pair_commands(alpha: float, contact_time: float = 1.0, diameter: float = 1.0,
                  calibrate: bool | None = None) -> list[str]:
    """The pair style alone: ihs/disk with its one type pair (and the ghost velocities its
    dashpot needs). calibrate None: RunSettings' default."""
    calibrate = _DEFAULTS["calibrate"] if calibrate is None else calibrate
    return ["comm_modify vel yes", f"pair_style ihs/disk calibrate {'yes' if calibrate else 'no'}",
            f"pair_coeff * * restitution {_lammps_number(alpha)} contact_time "
            f"{_lammps_number(contact_time)} diameter {_lammps_number(diameter)}"]


def dynamics_commands(dt: float, skin: float | None = None) -> list[str]:
    """Neighbour lists, time step, the plugin's integrator and the pair's counters (compute cp).
    skin None: RunSettings' default."""
    skin = _DEFAULTS["skin"] if skin is None else skin
    return [f"neighbor {_lammps_number(skin)} bin", "neigh_modify delay 0 every 1 check yes",
            f"timestep {_lammps_number(dt)}", "fix integrate all nve/disk",
            "compute cp all pair ihs/disk"]


def interaction_commands(values) -> list[str]:
    """pair_commands + dynamics_commands of a run's settings: a RunSettings or a run.json
    mapping (alpha, contact_time, diameter, dt; calibrate, skin: RunSettings' defaults)."""
    get = values.get if hasattr(values, "get") else lambda k, d=None: getattr(values, k, d)
    return (pair_commands(float(get("alpha")), float(get("contact_time")),
                          float(get("diameter")), get("calibrate"))
            + dynamics_commands(float(get("dt")), get("skin")))


def script_variables(settings: RunSettings, plugin: Path, restart: Path | None = None,
                     data: Path | None = None, rescale: bool = True, go: str = "no") -> dict:
    """The -var NAME VALUE pairs of lammps_inputs/in.cooling_gas for `settings` (its header
    says what each is): the disks from Python (the driver), a restart file or a data file."""
    start = "restart" if restart is not None else "data" if data is not None else "python"
    return {
        "plugin": lammps_word(plugin, "plugin"), "L": _lammps_number(settings.box_length),
        "alpha": _lammps_number(settings.alpha), "tc": _lammps_number(settings.contact_time),
        "sigma": _lammps_number(settings.diameter), "dt": _lammps_number(settings.dt),
        "skin": _lammps_number(settings.skin), "start": start,
        "restart": lammps_word(restart, "restart file") if restart is not None else "none",
        "data": lammps_word(data, "data file") if data is not None else "none",
        "calibrate": "yes" if settings.calibrate else "no",
        "rescale": "yes" if rescale else "no", "go": go,
        # go bare: the same steps without fix ihs/rescale (the cost floor, docs/performance.md)
        "bare_steps": "0", "bare_every": str(max(1, round(settings.chunk_tau
                                                          * settings.steps_per_contact
                                                          / settings.kappa))),
        **fix_variables(settings),
    }


def write_data_file(settings: RunSettings, path: Path) -> None:
    """The initial state of `settings` (driver.initial_state, as the driver's runs start) as a
    LAMMPS data file (atom style atomic, velocities, %.17g: it reads back to the same doubles)."""
    state = InitialState(settings.N, settings.phi, settings.seed).compute()
    L = _lammps_number(settings.box_length)
    lines = [f"freely cooling gas N = {settings.N}, phi = {settings.phi}, seed = {settings.seed} "
             f"(driver.initial_state)", "", f"{settings.N} atoms", "1 atom types", "",
             f"0 {L} xlo xhi", f"0 {L} ylo yhi", "-0.5 0.5 zlo zhi", "", "Masses", "", "1 1.0",
             "", "Atoms # atomic", ""]
    lines += [f"{i} 1 {x!r} {y!r} 0" for i, (x, y) in enumerate(state.positions.tolist(), 1)]
    lines += ["", "Velocities", ""]
    lines += [f"{i} {vx!r} {vy!r} 0" for i, (vx, vy) in enumerate(state.velocities.tolist(), 1)]
    Path(path).write_text("\n".join(lines) + "\n")


class CoolingGasScene:
    """One LAMMPS instance holding the cooling gas of `settings`.

    restart=None builds a new state (InitialState from the seed, made on rank 0 and broadcast);
    otherwise the state is read from the restart file. The LAMMPS log goes to `log_path`
    (appended to when resuming). rescale=False leaves out fix ihs/rescale.
    """

    # a run's span: more steps than any stop is apart (the fix ends the run at its stops)
    SPAN_STEPS = 1_000_000_000

    def __init__(self, settings: RunSettings, log_path: Path, comm, restart: Path | None = None,
                 plugin: Path | None = None, rescale: bool = True):
        from driver.lammps_instance import lammps_module
        lammps = lammps_module().lammps

        self.settings = settings
        self.comm = comm
        plugin = Path(plugin) if plugin is not None else find_plugin()
        variables = script_variables(settings, plugin, restart=restart, rescale=rescale)
        self.rescale = rescale
        cmdargs = ["-screen", "none", "-nocite"]
        cmdargs += ["-log", "none"] if restart is not None else ["-log", str(log_path)]
        for name, value in variables.items():
            cmdargs += ["-var", name, value]
        self.lmp = lammps(comm=comm, cmdargs=cmdargs)
        # the script's `plugin load` only prints a line on failure: check the file first
        from driver.plugin import check_loadable
        check_loadable(plugin)
        if restart is not None:
            command_with_path(self.lmp, "log {path} append", log_path, "log file")
        self.lmp.file(str(SCRIPT))
        if restart is None:
            self._create_atoms()
        natoms = int(self.lmp.get_natoms())
        if natoms != settings.N:
            raise RuntimeError(f"LAMMPS holds {natoms} atoms, expected N = {settings.N}")

    def _create_atoms(self) -> None:
        s = self.settings
        def build():
            state = InitialState(s.N, s.phi, s.seed).compute()
            return state.positions, state.velocities
        positions, velocities = on_rank0(self.comm, build)
        x = np.zeros((s.N, 3))
        x[:, :2] = positions
        v = np.zeros((s.N, 3))
        v[:, :2] = velocities
        ids = np.arange(1, s.N + 1)
        # every rank passes the full list; each keeps the atoms inside its sub-domain
        self.lmp.create_atoms(s.N, ids.tolist(), [1] * s.N, x.ravel().tolist(),
                              v.ravel().tolist())

    # --- running ------------------------------------------------------------------------------
    def run(self, n_steps: int) -> None:
        # "pre no": the run continues from the forces of the last step, as one long run would
        # (split runs are then bitwise one run). A set-up ("pre yes") would recompute them with
        # the full-step velocity where velocity Verlet uses the half-step one: a 15% error in the
        # dashpot force at n_c = 10 for one step of each collision in progress (measured: 20
        # splits moved the velocities by 2e-3 in 200 steps). "post no": no timing summary.
        self.lmp.command(f"run {int(n_steps)} pre no post no")

    def run_to_stop(self, halt_chunk: int = 0, halt_seconds: float = -1.0) -> None:
        """Run until fix ihs/rescale stops the run: at a dump tau, at the end, at the chunk end
        that makes the chunk count halt_chunk (0: no such stop) or at the first chunk end
        halt_seconds of wall time from now (< 0: none; rank 0's clock). A stop changes nothing
        in the trajectory: the next run goes on with "pre no"."""
        self.lmp.command(f"fix_modify rescale halt_chunk {int(halt_chunk)} "
                         f"halt_wall {_lammps_number(halt_seconds)}")
        self.run(self.SPAN_STEPS)

    def fix_values(self) -> dict:
        """The fix's global vector by name (driver.rescaling.FIX_VECTOR), the same on every rank."""
        from lammps import LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR
        return {name: float(self.lmp.extract_fix("rescale", LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR, i))
                for i, name in enumerate(FIX_VECTOR)}

    def take_rows(self) -> np.ndarray:
        """The rows the fix recorded (one per chunk end, columns driver.rescaling.FIX_COLUMNS)
        since the last call, which forgets them. (Read whole as the fix's local array: every
        rank holds the same rows.)"""
        from lammps import LMP_SIZE_ROWS, LMP_STYLE_LOCAL, LMP_TYPE_ARRAY
        n = int(self.lmp.extract_fix("rescale", LMP_STYLE_LOCAL, LMP_SIZE_ROWS))
        rows = np.empty((0, len(FIX_COLUMNS)))
        if n:
            rows = np.array(self.lmp.numpy.extract_fix("rescale", LMP_STYLE_LOCAL,
                                                       LMP_TYPE_ARRAY), copy=True)
        self.lmp.command("fix_modify rescale clear_rows yes")
        return rows

    def setup(self) -> None:
        """Force evaluation at the current step without moving (after creating or reading, and
        at every checkpoint: both paths of a run do it at the same steps). Fix ihs/rescale takes
        the pair's counters here as its bases, so a set-up adds no collision."""
        self.lmp.command("run 0 pre yes post no")

    @property
    def step(self) -> int:
        return int(self.lmp.extract_global("ntimestep"))

    def counters(self) -> tuple[float, float, float]:
        """(contact onsets, dashpot loss in sim units, pairs in contact): cumulative since the
        pair style was created (the first two), summed over ranks."""
        from lammps import LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR
        values = self.lmp.numpy.extract_compute("cp", LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR)
        return float(values[0]), float(values[1]), float(values[2])

    def contact(self) -> dict:
        """{"stiffness", "damping", "discrete_restitution", "discrete_restitution_sd"} the pair
        style publishes for its one type pair (valid after setup(); the same on every rank)."""
        from driver.discrete_collision import contact_constants
        return contact_constants(self.lmp)

    def spring_energy(self) -> float:
        """Energy held in the springs of the contacts now (sim units, summed over ranks), as
        LAMMPS tallied it at the last step of the run (thermo asks for it there; rescale=False)."""
        from lammps import LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR
        return float(self.lmp.extract_compute("spring", LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR))

    def _local_velocities(self) -> np.ndarray:
        nlocal = int(self.lmp.extract_global("nlocal"))
        return self.lmp.numpy.extract_atom("v")[:nlocal]

    def kinetic_energy(self) -> float:
        """Kinetic energy per particle of the sim velocities, (1/N) sum 1/2 v^2 (flow included)."""
        v = self._local_velocities()[:, :2]
        local = 0.5 * float(np.sum(v * v))
        total = self.comm.allreduce(local)
        # one value for every rank (the same decisions everywhere)
        return self.comm.bcast(total / self.settings.N, root=0)

    def gather(self) -> tuple[np.ndarray, np.ndarray]:
        """(positions wrapped into [0, L), sim velocities), (N, 3) each, ordered by atom id."""
        N, L = self.settings.N, self.settings.box_length
        x = np.array(self.lmp.gather_atoms("x", 1, 3), dtype=float).reshape(N, 3)
        v = np.array(self.lmp.gather_atoms("v", 1, 3), dtype=float).reshape(N, 3)
        xy = np.mod(x[:, :2], L)
        xy[xy >= L] = 0.0      # np.mod rounds -1e-17 up to L
        x[:, :2] = xy
        return x, v

    def write_restart(self, path: Path, noinit: bool = False) -> None:
        """noinit: leave LAMMPS as it is (no init, no re-wrap of the atoms into the box, no
        new ghosts), so that the run goes on with "pre no" as if no file had been written;
        without it the next run needs a set-up."""
        command_with_path(self.lmp, "write_restart {path}" + (" noinit" if noinit else ""), path,
                          "restart file")

    def log(self, text: str) -> None:
        """A line in log.lammps (print with LAMMPS quoting rules: no double quotes in text)."""
        self.lmp.command(f'print "{text}" screen no')

    def version(self) -> int:
        return int(self.lmp.version())

    def close(self) -> None:
        self.lmp.close()
