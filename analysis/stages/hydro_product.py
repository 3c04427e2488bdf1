"""The 1D hydrodynamics of one (φ, α, N) as a pipeline product (rule hydrodynamics): each
closure (hydrodynamics.CLOSURES) solved once from T0 = 1 to τ_end, and kept for both readers,
so neither solves again:

* ``DIR/hydro.json``: {"N", "phi", "alpha", "tau_end", "closures": {closure: solve()'s entry,
  or {"error": why it did not solve}}}: what the sweep's "<key>_hydro" / "<key>_rheology"
  numbers are made from (analysis/stages/sweep.py --hydro);
* ``DIR/<closure>.npz``: the solution's records and final state (a HydroHistory): what the run
  figures 4, 5, 7 draw (analysis/present/figures/run_figures.py --hydro).

    python -m analysis.stages.hydro_product --N 400 --phi 0.4 --alpha 0.85 --tau-end 600 --out DIR
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from analysis.models import hydrodynamics as hd
from physics.contracts import HYDRO_JSON, write_json_atomic

RECORDS = ("tau", "t", "s", "ln_T", "E_over_T", "A_over_v0")   # HydroHistory's arrays
SOLVE_ERRORS = (ValueError, FloatingPointError)   # a closure that does not solve: noted


def history_file(folder, closure) -> Path:
    return Path(folder) / f"{closure}.npz"


def save_history(history: hd.HydroHistory, path) -> None:
    np.savez(path, final_state=history.final_state, steps=history.steps,
             **{key: getattr(history, key) for key in RECORDS})


def load_history(path, N, phi, alpha, closure) -> hd.HydroHistory:
    """The HydroHistory saved at `path` for the scene (N, phi, alpha, closure)."""
    scene = hd.Scene(N=int(N), phi=float(phi), alpha=float(alpha), closure=closure)
    with np.load(path) as data:
        return hd.HydroHistory(scene=scene, final_state=data["final_state"],
                               steps=int(data["steps"]),
                               **{key: data[key] for key in RECORDS},
                               solver=hd.ShearHydrodynamics(scene))


def write_product(N, phi, alpha, tau_end, folder, tau_fit_min=None) -> Path:
    """Solve each closure once and write the folder (module docstring); returns hydro.json.
    tau_fit_min: the late window's start (None: solve()'s, the MD analysis' default)."""
    tau_fit_min = hd.TAIL_TAU_MIN if tau_fit_min is None else tau_fit_min
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    closures = {}
    for closure in hd.CLOSURES:
        scene = hd.Scene(N=int(N), phi=float(phi), alpha=float(alpha), closure=closure)
        history_file(folder, closure).unlink(missing_ok=True)
        try:
            if tau_end < tau_fit_min + 3 * hd.RECORD_DTAU:   # solve()'s refusal
                raise ValueError(f"tau_end = {tau_end:g} leaves fewer than 3 records with τ >= "
                                 f"{tau_fit_min:g} for the late fits")
            history = hd.ShearHydrodynamics(scene).run(float(tau_end))
            save_history(history, history_file(folder, closure))
            closures[closure] = hd.solution_entry(history, tau_fit_min)
        except SOLVE_ERRORS as error:
            closures[closure] = {"error": str(error)}
    return write_json_atomic(folder / HYDRO_JSON, {
        "N": int(N), "phi": float(phi), "alpha": float(alpha), "tau_end": float(tau_end),
        "closures": closures})


def missing_products(folders) -> list[str]:
    """The folders that hold no hydro.json (for the readers' one-line refusal)."""
    return [str(f) for f in folders if not (Path(f) / HYDRO_JSON).is_file()]


def read_product(folder) -> dict:
    """hydro.json of a product folder."""
    return json.loads((Path(folder) / HYDRO_JSON).read_text())


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m analysis.stages.hydro_product",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("--N", type=int, required=True, help="disks of the box (sets L)")
    parser.add_argument("--phi", type=float, required=True, help="area fraction")
    parser.add_argument("--alpha", type=float, required=True, help="restitution, in (0, 1)")
    parser.add_argument("--tau-end", type=float, required=True,
                        help="solve to this many collisions per particle (the runs' tau_end)")
    parser.add_argument("--out", required=True, metavar="DIR", help="the product folder")
    args = parser.parse_args(argv)
    try:   # every setting checked before any solve, the error naming it
        hd.Scene(N=args.N, phi=args.phi, alpha=args.alpha)
        hd.theory._check_positive("tau_end", args.tau_end)
    except ValueError as error:
        parser.error(str(error))
    print(write_product(args.N, args.phi, args.alpha, args.tau_end, args.out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
