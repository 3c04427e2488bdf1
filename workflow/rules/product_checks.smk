# Product checks, one sweep per results folder, and a read-only folder (functions, included by
# common.smk; the checks themselves are plain functions in workflow/plan_checks.py).
#
# Product checks: at plan time (main process) every existing product of this config is checked
# before it is trusted. A damaged one is forced: snakemake reruns the rule that makes it and
# everything after it (a dry run shows it), and one line per repair is said. What a repair must
# do before its rule reruns (a damaged run folder moved aside, stale figures removed) is done at
# onstart, i.e. only in a real run: planning writes nothing.


REPAIRS = []       # what to do before the jobs start (plan_checks.apply_repair), in a real run
_FORCED = set()    # the damaged products, made again by their rules
_IN_DAG = set()    # those among this run's jobs (a run is moved aside only if it is redone now)
_CHECKED = []


def plan_repair(product, reason, move=None, remove=()):
    """Plan the repair of `product` (said now, in one line): made again by its rule, after the
    damaged run folder `move` is moved aside or the stale files `remove` are removed."""
    if move is not None:
        line, target = plan_checks.run_repair(RESULTS, move, reason)
        if target is None:
            print(line, file=sys.stderr)
            return
    elif remove:
        line = f"{reason}: removed (when the jobs start)"
    else:
        line = f"{product}: {reason}: made again"
    REPAIRS.append({"product": product, "line": line, "move": move,
                    "to": None if move is None else str(target), "remove": list(remove)})
    if not remove:
        _FORCED.add(product)
    print(line, file=sys.stderr)


def apply_repairs():
    """onstart (a real run, before the first job): move the damaged runs aside, remove stale
    figures."""
    for repair in REPAIRS:
        if repair["remove"] or repair["product"] in _IN_DAG:
            plan_checks.apply_repair(repair)


def check_products():
    """Every existing product of this config checked once (plan_checks); repairs planned."""
    if _CHECKED or not workflow.is_main_process:
        return
    _CHECKED.append(True)
    runs = all_run_dirs() + [d for d in stiff_limit_runs() if d not in all_run_dirs()]
    for folder in runs:
        damage = plan_checks.run_damage(folder)
        if damage is not None:
            reason, redo = damage
            plan_repair(f"{folder}/{plan_checks.MARKER}", reason, move=folder if redo else None)
            continue      # its analysis is made again after it
        why = plan_checks.json_damage(f"{folder}/analysis.json")
        if why:
            plan_repair(f"{folder}/analysis.json", why)
    checks = [(f"{RESULTS}/summary.json", plan_checks.json_damage),
              (f"{RESULTS}/config.yaml", plan_checks.yaml_damage)]
    checks += [(f, plan_checks.json_damage) for f in stiff_limit_summaries()]
    checks += [(d, lambda d: plan_checks.json_folder_damage(d, HYDRO_JSON))
               for d in all_hydro_dirs()]
    checks += [(f, plan_checks.figure_damage) for f in final_targets()
               if f.endswith((".png", ".pdf"))]
    checks += [(d, plan_checks.figure_folder_damage) for d in figure_folders()]
    checks += [(f, plan_checks.html_damage) for f in REPORT_PAGES]
    for product, check in checks:
        why = check(product)
        if why:
            plan_repair(product, why)
    stale = stale_products()
    if stale:
        plan_repair(None, f"{', '.join(stale)}: not made by this config", remove=stale)


def figure_folders():
    """The figure folders this config makes (directory outputs: theory, per run)."""
    theory = [f"{RESULTS}/figures/theory"] if config.get("theory_figures", True) else []
    return theory + run_figure_dirs()


def stale_products():
    """Figures in the results folder that this config does not make (another figure_runs, the
    stiff-limit stage or theory figures turned off, an alpha no longer with several phi)."""
    wanted = {os.path.normpath(t) for t in final_targets()}
    candidates = [p for pattern in ("figures/runs/*", "scenes/*/figures/runs/*")
                  for p in Path(RESULTS).glob(pattern) if p.is_dir()]
    candidates += [Path(RESULTS) / "figures" / name for name in (
        "theory", "stiff_limit.png", "stiff_limit.pdf", "stability_diagram_phi.png",
        "stability_diagram_phi.pdf")]
    return [str(p) for p in sorted(candidates)
            if p.exists() and os.path.normpath(p) not in wanted]


_TO_FORCE = set()  # files whose jobs are forced (given to the DAG once it exists)


def force_files(paths):
    """Force the jobs that make `paths` (and so everything after them): added to the DAG's
    forced files when it is being built (input functions), kept until then (planning)."""
    _TO_FORCE.update(paths)
    if workflow.dag is not None:
        workflow.dag.forcefiles.update(_TO_FORCE)


def repair_of(*patterns):
    """Input function (no files): forces the rule's job when the product checks found one of
    its outputs `patterns` (wildcards in braces) damaged; an extra input would change the job's
    input set, which snakemake takes as a reason to run it once more."""
    def none(wildcards):
        check_products()
        values = dict(wildcards.items())
        damaged = {pattern.format(**values) for pattern in patterns} & _FORCED
        force_files(damaged)
        _IN_DAG.update(damaged)
        return []
    return none


# --- one sweep per results folder -------------------------------------------------------------
def check_one_sweep():
    """A results folder holds one sweep: run folders there that this config leaves out (other
    N, seeds or scenes) are refused, naming the difference; adding N or seeds is fine (only the
    new runs are made). Analysis and figure settings may change: the folder follows the
    config (the analyses are redone, stale figures removed, said at plan time)."""
    left_out = plan_checks.runs_left_out(RESULTS, all_run_dirs())
    if left_out:
        shown = os.path.relpath(left_out[0], RESULTS)
        more = f" and {len(left_out) - 1} more" if len(left_out) > 1 else ""
        there_N, there_seeds = plan_checks.sizes_and_seeds(plan_checks.folder_runs(RESULTS))
        here_N = sorted({N for scene in SCENES for N in scene["N"]})
        raise ValueError(
            f"config: {RESULTS} holds runs of another sweep that this config leaves out: "
            f"{shown}{more} (the folder: N = {there_N}, seeds {there_seeds}; this config: N = "
            f"{here_N}, seeds {SEEDS}). A results folder holds one sweep: add those N and seeds "
            f"to the config (adding N or seeds is fine), set a new `results:` folder, or delete "
            f"those run folders")


def say_config_changes():
    """One line naming the sweep settings that differ from the folder's config snapshot (the
    folder then follows this config)."""
    import yaml

    try:
        before = yaml.safe_load(Path(f"{RESULTS}/config.yaml").read_text())
    except (OSError, ValueError, yaml.YAMLError):
        return
    if not isinstance(before, dict):
        return
    now = resolved_config()
    keys = ("tau_fit_min", "figure_runs", "theory_figures", "stiff_limit")
    changed = [f"{k} {before.get(k)!r} -> {now.get(k)!r}" for k in keys
               if before.get(k) != now.get(k)]
    old, new = before.get("resolved", {}), now["resolved"]
    changed += [f"{k} {old.get(k)!r} -> {new.get(k)!r}" for k in ("N", "seeds")
                if old.get(k) != new.get(k)]
    if changed:
        print(f"{RESULTS}: made with another config ({'; '.join(changed)}): the analyses, "
              f"figures and summary that depend on it are made again for this one",
              file=sys.stderr)


# --- a read-only results folder ---------------------------------------------------------------
def say_read_only():
    """One line at plan time when the results folder cannot be written: it still plans (-n)
    and reports; a run that must write there stops before its first job (snakemake names the
    files it would overwrite, or check_results_writable the folder)."""
    line = plan_checks.read_only_line(RESULTS)
    if line:
        print(line, file=sys.stderr)


def check_results_writable(jobs):
    """Before the first job (onstart, a real run): the folders the jobs write into can be
    written, else one line naming the folder (a dry run and a run with nothing to do pass)."""
    from snakemake_interface_common.exceptions import WorkflowError

    outputs = [str(f) for job in jobs for f in job.output]
    bad = plan_checks.unwritable(outputs)
    if bad:
        raise WorkflowError(
            f"{bad[0]} cannot be written (read-only?) and this run must write there "
            f"({len(outputs)} outputs, e.g. {outputs[0]}): make it writable, or give another "
            f"`results:` folder")
