#!/usr/bin/env bash
# The test command: bootstraps (venv, pinned packages, plugin build) and runs pytest.
# Extra arguments go to pytest, e.g. `bash scripts/test.sh -m slow` for the long validations.
# pytest runs in the project root (its config and test paths); paths given as arguments are
# taken from the directory the script is called from, e.g. from tests/:
#   bash ../scripts/test.sh test_run.py::test_x --junitxml out.xml
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
CALLER="$PWD"
source "$ROOT/scripts/bootstrap.sh"

absolute() {   # a caller-relative path as an absolute one (absolute paths unchanged)
  case "$1" in /*) printf '%s' "$1" ;; *) printf '%s' "$CALLER/$1" ;; esac
}
# options whose value is a path, and options whose value is not (an expression, a name)
PATH_OPTIONS=" --rootdir -c --config-file --confcutdir --basetemp --ignore --ignore-glob --deselect --junitxml --junit-xml --log-file --cov-report --html "
VALUE_OPTIONS=" -k -m -p -o --override-ini -W --pythonwarnings -r --tb --maxfail --durations --log-level --log-cli-level --log-format --import-mode --capture --color --cov -n --numprocesses --dist --maxprocesses "
args=()
previous=""
for arg in "$@"; do
  if [[ "$PATH_OPTIONS" == *" $previous "* ]]; then
    arg="$(absolute "$arg")"
  elif [[ "$arg" == --*=* && "$PATH_OPTIONS" == *" ${arg%%=*} "* ]]; then
    arg="${arg%%=*}=$(absolute "${arg#*=}")"
  elif [[ "$arg" != -* && "$VALUE_OPTIONS" != *" $previous "* && -e "$CALLER/${arg%%::*}" ]]; then
    arg="$(absolute "$arg")"      # a test path or node id (path::name)
  fi
  args+=("$arg")
  previous="$arg"
done
cd "$ROOT"
exec "$IHS_VENV/bin/python" -m pytest ${args[@]+"${args[@]}"}
