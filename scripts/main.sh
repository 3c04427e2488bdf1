#!/usr/bin/env bash
# The main job: bootstraps, then runs the Snakemake pipeline on the embedded default config
# (config.yaml) with the local profile. Extra arguments go to snakemake, e.g.
#   bash scripts/main.sh --configfile config/paper.yaml      (the paper preset)
#   bash scripts/main.sh -n                                  (dry run)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/scripts/bootstrap.sh"
cd "$ROOT"
exec "$IHS_VENV/bin/snakemake" --profile profiles/local "$@"
