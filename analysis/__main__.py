"""`python -m analysis COMMAND …`: one entry point for the analysis commands.

    python -m analysis analyse RUN            -> RUN/analysis.json        (analysis.analyse)
    python -m analysis report RUN             -> measured beside theory    (analysis.report)
    python -m analysis figures RUN --out DIR  -> per-run figures           (analysis.figures.run_figures)
    python -m analysis theory-figures --out DIR                            (analysis.figures.theory_figures)
    python -m analysis sweep --runs RUN… --out summary.json                (analysis.sweep)
"""

import importlib
import sys

COMMANDS = {
    "analyse": "analysis.analyse",
    "report": "analysis.report",
    "figures": "analysis.figures.run_figures",
    "theory-figures": "analysis.figures.theory_figures",
    "sweep": "analysis.sweep",
}


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if not argv or argv[0] not in COMMANDS:
        print(__doc__, file=sys.stderr)
        return 2
    module = importlib.import_module(COMMANDS[argv[0]])
    result = module.main(argv[1:])
    return int(result or 0)


if __name__ == "__main__":
    sys.exit(main())
