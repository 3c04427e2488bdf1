# The stiff-limit stage's grid (config stiff_limit) and its plan-time check, included by
# common.smk right after the sweep's own checks: a refused grid leaves the results folder as it
# was (nothing planned, no settings record written). The rules are in stiff_limit.smk.

STIFF = config["stiff_limit"]


def stiff_limit_grid():
    """(kappa, n_c) of every grid point, production first: the kappa ladder at the production
    n_c, and the n_c ladder at nc_kappa (the production kappa when null)."""
    kappa_p, nc_p = float(ACCURACY["kappa"]), int(ACCURACY["steps_per_contact"])
    nc_kappa = float(STIFF.get("nc_kappa") or kappa_p)
    grid = [(kappa_p, nc_p)]
    grid += [(float(k), nc_p) for k in STIFF["kappas"]]
    grid += [(nc_kappa, int(n)) for n in STIFF.get("steps_per_contact", [])]
    return list(dict.fromkeys(grid))


def stiff_limit_seeds():
    return sorted(STIFF.get("seeds") or SEEDS)


def stiff_limit_accuracy(kappa, nc):
    acc = {**ACCURACY, "kappa": float(kappa), "steps_per_contact": int(nc)}
    if (acc["kappa"], acc["steps_per_contact"]) != (ACCURACY["kappa"], ACCURACY["steps_per_contact"]):
        acc.pop("accuracy", None)       # a grid point is not the setting chosen for the target
    return acc


def stiff_limit_folder(N, kappa, nc, seed):
    """The stage's own run folder of a grid point (the stage's rules' wildcards spell it so)."""
    return f"{RESULTS}/stiff_limit/N{N}/kappa{float(kappa):g}_nc{int(nc)}/seed{seed}"


def stiff_limit_run_dir(kappa, nc, seed):
    """The sweep's own run folder where the point is the production setting, else the stage's."""
    N = STIFF["N"]
    if (float(kappa), int(nc)) == stiff_limit_grid()[0] and N in NS and seed in SEEDS:
        return run_dir(N, seed)
    return stiff_limit_folder(N, kappa, nc, seed)


def stiff_limit_runs():
    if not STIFF["enabled"]:
        return []
    return [stiff_limit_run_dir(k, n, s) for k, n in stiff_limit_grid()
            for s in stiff_limit_seeds()]


def stiff_limit_analysis_options():
    """Options of the stage's own analyses: the sweep's, without the measured viscosity. The
    stage fits only the sweep's observables (analysis/stages/stiff_limit.py OBSERVABLES), none
    of which is the viscosity, whose LAMMPS re-simulations after each late dump cost about a
    quarter of each of those jobs (docs/performance.md §6b)."""
    return f"{analysis_options()} --viscosity-window-tau 0".strip()


def stiff_limit_analyses():
    return [f"{d}/analysis.json" for d in stiff_limit_runs()]


STIFF_LIMIT_SUMMARY = f"{RESULTS}/stiff_limit/summary.json"    # rule stiff_limit_summary


def stiff_limit_summaries():
    """The sweep's input from the stage: its summary, none when it is disabled."""
    return [STIFF_LIMIT_SUMMARY] if STIFF["enabled"] else []


def stiff_limit_sweep_options():
    """Options of `python -m analysis.stages.sweep` for the stage (nothing when it is disabled)."""
    return f"--stiff-limit {shlex.quote(STIFF_LIMIT_SUMMARY)}" if STIFF["enabled"] else ""


def stiff_limit_product_options():
    """Options of `python -m analysis.stages.stiff_limit_product` (the production setting is
    the sweep's first run's, as every run of a scene shares it)."""
    if not STIFF["enabled"]:
        return ""
    return (f"--tolerance {STIFF['tolerance']} --production {shlex.quote(all_run_dirs()[0])}"
            " --runs " + " ".join(shlex.quote(run) for run in stiff_limit_runs()))


def check_stiff_limit():
    """Every grid run through the driver's validation and the results folder's one-settings
    rule, before anything is planned (common.smk's checks, with the grid's settings)."""
    if config["convergence"]["enabled"]:
        raise ValueError(
            "config 'convergence': the pipeline's convergence rule is retired; the stiff-limit "
            "stage replaces it (config 'stiff_limit', on by default: every reported number "
            "against kappa at the sweep's settings, docs/stiff-limit.md). Set convergence: "
            "{enabled: false}; the early-rate grid alone is `python -m analysis convergence`")
    if not STIFF["enabled"]:
        return
    N = STIFF["N"]
    for kappa, nc in stiff_limit_grid():
        try:
            run_settings(N, stiff_limit_seeds()[0], stiff_limit_accuracy(kappa, nc))
        except ValueError as exc:
            raise ValueError(f"config 'stiff_limit', the run with N = {N}, kappa = {kappa:g}, "
                             f"steps_per_contact = {nc}: {exc}") from None
    if workflow.is_main_process:     # reads every run.json: once (workflow/plan.py)
        check_existing_runs(None, [(stiff_limit_run_dir(k, n, s), N, s,
                                    stiff_limit_accuracy(k, n))
                                   for k, n in stiff_limit_grid() for s in stiff_limit_seeds()])


check_stiff_limit()


_FINGERPRINT = []


def _fingerprint():
    """plugin_fingerprint_now() (common.smk), read once per planning."""
    if not _FINGERPRINT:
        _FINGERPRINT.append(plugin_fingerprint_now())
    return _FINGERPRINT[0]


def stiff_limit_settings_record(wildcards):
    """What one grid setting's runs depend on, as the simulate rule's record (driver options,
    plugin fingerprint, the numbers taken from physics/), one file per setting: a point added
    to the grid reruns nothing else."""
    acc = stiff_limit_accuracy(wildcards.kappa, wildcards.nc)
    family = f"stiff_limit_N{wildcards.N}_kappa{wildcards.kappa}_nc{wildcards.nc}"
    return settings_record(family, {
        "driver": driver_settings(acc), "plugin_fingerprint": _fingerprint(),
        "physics": run_settings(int(wildcards.N), stiff_limit_seeds()[0], acc).derived()})
