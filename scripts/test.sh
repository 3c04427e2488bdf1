#!/usr/bin/env bash
# The test command: bootstraps (venv, pinned packages, plugin build) and runs pytest.
# Extra arguments go to pytest, e.g. `bash scripts/test.sh -m slow` for the long validations.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/scripts/bootstrap.sh"
cd "$ROOT"
exec "$IHS_VENV/bin/python" -m pytest "$@"
