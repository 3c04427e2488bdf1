"""Post-build check of the ihs/disk plugin, and its physics fingerprint.

    python scripts/plugin_check.py build/plugin/staging/ihsdiskplugin.so \\
        --record build/plugin/fingerprint.json

Runs a freshly built plugin before it replaces the installed one: the discrete restitution the
pair style reports at a few (alpha, n_c) and a short trajectory of a small gas (pair ihs/disk
with fix nve/disk, the scene the driver runs). It fails (rc 1, saying what) when a number is
out of its bound; on success it adds the build to the record: the sha256 of the .so file ->
the sha256 of those numbers printed with 17 significant digits. A rebuild that changes only a
comment changes the file's bytes (line numbers) but not those numbers, so runs made by the
previous build are kept (driver/plugin.py reads the record); any change in the physics changes
them. Run in a process of its own: LAMMPS cannot unload a plugin.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

# (alpha, n_c, calibrate): the plugin's own discrete collision. Plain dashpot: its O(dt)
# restitution error, README table (-5.6e-4 at 0.85/10, +1.3e-5 at 0.99/20); calibrated: the
# mean restitution is alpha to < 1e-9 for alpha >= 0.5 (README).
RESTITUTION_POINTS = ((0.85, 10, False), (0.99, 20, False), (0.5, 5, True), (0.85, 10, True))
PLAIN_BOUND = 2e-3         # |mean - alpha|, plain dashpot: 3.6x the largest README entry used
CALIBRATED_BOUND = 1e-6    # |mean - alpha|, calibrated: 1000x the README's < 1e-9
# The small gas: N = 40 at phi = 0.4, kappa = 0.05, n_c = 10, calibrated, 400 steps (about
# two collisions per particle): every code path of a run (onsets, dashpot, integrator).
GAS = {"N": 40, "phi": 0.4, "alpha": 0.85, "seed": 1, "kappa": 0.05, "steps_per_contact": 10,
       "calibrate": True, "tau_end": 1.0}
GAS_STEPS = 400
# total momentum stays zero to round-off: |sum v| / (N rms v), 1e3 times double epsilon * N
MOMENTUM_BOUND = 1e-10


class CheckFailed(RuntimeError):
    """The built plugin gave a number outside its bound."""


def _g(x) -> str:
    return format(float(x), ".17g")


def restitution_table(plugin: Path) -> list[dict]:
    os.environ["IHS_PLUGIN"] = str(plugin)      # driver.lammps_instance loads this file
    from driver.discrete_collision import discrete_collision_report
    rows = []
    for alpha, nc, calibrate in RESTITUTION_POINTS:
        report = discrete_collision_report(alpha, nc, calibrate)
        bound = CALIBRATED_BOUND if calibrate else PLAIN_BOUND
        if not abs(report["mean"] - alpha) <= bound:
            raise CheckFailed(f"discrete restitution at alpha = {alpha}, n_c = {nc}, calibrate "
                              f"{calibrate}: {report['mean']!r}, more than {bound:g} from alpha")
        rows.append({"alpha": alpha, "steps_per_contact": nc, "calibrate": calibrate, **report})
    return rows


def gas_trajectory(plugin: Path) -> dict:
    from mpi4py import MPI
    import numpy as np
    from driver.scene import CoolingGasScene
    from driver.settings import RunSettings
    settings = RunSettings(**GAS)
    with tempfile.TemporaryDirectory() as tmp:
        # the bare gas (no fix ihs/rescale): pair style and integrator alone
        scene = CoolingGasScene(settings, Path(tmp) / "log.lammps", MPI.COMM_SELF, plugin=plugin,
                                rescale=False)
        try:
            scene.setup()
            e0 = scene.kinetic_energy()
            scene.run(GAS_STEPS)
            onsets, dissipated, contacts = scene.counters()
            e1, spring = scene.kinetic_energy(), scene.spring_energy()
            x, v = scene.gather()
        finally:
            scene.close()
    numbers = np.concatenate([[onsets, dissipated, contacts, e0, e1, spring], x.ravel(), v.ravel()])
    if not np.all(np.isfinite(numbers)):
        raise CheckFailed("the gas trajectory has non-finite positions, velocities or energies")
    if onsets < 1:
        raise CheckFailed(f"no collision in {GAS_STEPS} steps of a {GAS['N']}-disk gas")
    if not e1 < e0:
        raise CheckFailed(f"the gas did not cool at alpha = {GAS['alpha']}: E {e0!r} -> {e1!r}")
    momentum = float(np.linalg.norm(v.sum(axis=0)) / (len(v) * math.sqrt(2.0 * e1)))
    if not momentum < MOMENTUM_BOUND:
        raise CheckFailed(f"total momentum not conserved: |sum v| / (N v_rms) = {momentum:.3g}")
    return {"collisions": onsets, "dissipated_sim": dissipated, "contacts": contacts,
            "E_start": e0, "E_end": e1, "spring": spring,
            "state_sha256": hashlib.sha256(" ".join(_g(z) for z in numbers).encode()).hexdigest()}


def check(plugin: Path) -> dict:
    """Run the check; the numbers, their fingerprint and the file's sha256."""
    from driver.plugin import plugin_file_sha256
    table = restitution_table(plugin)
    gas = gas_trajectory(plugin)
    text = "\n".join(" ".join(f"{k}={_g(v) if isinstance(v, float) else v}"
                              for k, v in sorted(row.items())) for row in [*table, gas])
    return {"fingerprint": hashlib.sha256(text.encode()).hexdigest(),
            "plugin_sha256": plugin_file_sha256(plugin),    # the key the driver looks up
            "restitution": table, "gas": gas}


def add_to_record(record_path: Path, result: dict, keep: int = 50) -> None:
    """Add the build to the record (atomic replace): builds maps each checked file's sha256 to
    its fingerprint, so the installed .so is found in it whichever file was renamed last."""
    try:
        record = json.loads(record_path.read_text())
        builds = dict(record.get("builds", {}))
    except (OSError, ValueError):
        builds = {}
    builds.pop(result["plugin_sha256"], None)
    builds[result["plugin_sha256"]] = result["fingerprint"]
    builds = dict(list(builds.items())[-keep:])
    record = {"fingerprint": result["fingerprint"], "plugin_sha256": result["plugin_sha256"],
              "check": {"restitution": result["restitution"], "gas": result["gas"]},
              "builds": builds}
    tmp = record_path.with_name(f"{record_path.name}.tmp.{os.getpid()}")
    with open(tmp, "w") as f:
        json.dump(record, f, indent=1)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, record_path)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("plugin", type=Path, help="the built ihsdiskplugin.so")
    parser.add_argument("--record", type=Path, default=None,
                        help="fingerprint record to add the build to (when it passes)")
    args = parser.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    try:
        result = check(args.plugin.resolve())
    except Exception as error:       # a check that cannot run is a failed check
        print(f"plugin check FAILED for {args.plugin}: {type(error).__name__}: {error}",
              file=sys.stderr)
        return 1
    if args.record is not None:
        add_to_record(args.record, result)
    print(f"plugin check passed: fingerprint {result['fingerprint'][:16]} "
          f"(file sha256 {result['plugin_sha256'][:16]})", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
