"""usage: python -m analysis COMMAND [options]   (python -m analysis COMMAND --help for each)

commands:
    analyse RUN [--allow-partial]       measure one run: writes RUN/analysis.json
    report RUN                          print RUN/analysis.json beside theory (analyses if needed)
    figures RUN --out DIR               the per-run figures 3, 4, 5, 7, Haff, shear growth
    theory-figures --out DIR            figures 1 and 2 from the theory alone
    sweep --runs RUN... --out FILE      per-N means over seeds and the B N^3 fit: summary.json
    sweep-figures --summary FILE --runs RUN... --out STEM    figure 6
    hydro --N 400 [--tau-end 1000]      1D granular Navier–Stokes of the shear state: the table
    report-pages --summary FILE --runs RUN... --out DIR      summary and provenance as HTML
    stiff-limit --table SUMMARY | --plan   the stiff-limit block of a summary.json; κ-ladder costs
    regimes RUN...                      each run's measured regime beside the theory's
    convergence --out DIR ...           the kappa x n_c grid of early rates (runs the driver)
    viscosity RUN... [--phase-table]    the shear stress of the late shear state: eta_eff, D_perp
    constitutive RUN... --out STEM      per strip eta/eta_GD and N1/p against a*, beside the rheology
    constitutive-figure --json STEM.json --out STEM    its figure, from that table
"""

import importlib
import os
import sys
from analysis.io.reading import RunFolderError
from analysis.stages.analyse import PartialRun

COMMANDS = {
    "analyse": "analysis.stages.analyse",
    "report": "analysis.present.report",
    "figures": "analysis.present.figures.run_figures",
    "theory-figures": "analysis.present.figures.theory_figures",
    "sweep": "analysis.stages.sweep",
    "sweep-figures": "analysis.present.figures.sweep_figures",
    "hydro": "analysis.models.hydrodynamics",
    "report-pages": "analysis.present.report_pages",
    "stiff-limit": "analysis.stages.stiff_limit",
    "regimes": "analysis.measure.regimes",
    "convergence": "analysis.stages.convergence",
    "viscosity": "analysis.stages.viscosity",
    "constitutive": "analysis.stages.constitutive",
    "constitutive-figure": "analysis.present.figures.constitutive_figure",
}


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv and argv[0] in ("-h", "--help"):
        print(__doc__)
        return 0
    if not argv or argv[0] not in COMMANDS:
        print(__doc__, file=sys.stderr)
        problem = "no command given" if not argv else f"unknown command {argv[0]!r}"
        print(f"python -m analysis: error: {problem} (choose from {', '.join(COMMANDS)})",
              file=sys.stderr)
        return 2
    module = importlib.import_module(COMMANDS[argv[0]])
    try:
        result = module.main(argv[1:])
    # each names the file and what is wrong (a missing run.json, timeseries.csv, summary, ...)
    except (RunFolderError, PartialRun, FileNotFoundError) as error:
        print(f"python -m analysis {argv[0]}: {error}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        # the reader left (`... | head`): stop quietly; point stdout at /dev/null so that
        # Python's own flush at exit does not raise again
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    return int(result or 0)


if __name__ == "__main__":
    sys.exit(main())
