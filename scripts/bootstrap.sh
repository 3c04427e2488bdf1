#!/usr/bin/env bash
# Idempotent set-up: project virtualenv with pinned packages, then the pair-style plugin.
# Sourced by scripts/main.sh and scripts/test.sh; safe to run again (it skips what is done).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="${IHS_VENV:-$ROOT/.venv}"
LOCK="$ROOT/requirements.lock"
STAMP="$VENV/.requirements.sha256"
UV_VERSION="0.13.15"

log() { printf '[bootstrap] %s\n' "$*" >&2; }

# A Debian package that provides a missing tool: installed when we may (root with apt-get),
# otherwise a clear error. Debian's gcc has no C++ front end (g++) and its python3 no venv.
apt_install() {
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    log "installing Debian package(s) $*"
    apt-get update -qq >/dev/null && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "$@" >/dev/null
  else
    return 1
  fi
}

need() {    # need TOOL DEBIAN_PACKAGE
  command -v "$1" >/dev/null 2>&1 && return 0
  apt_install "$2" && command -v "$1" >/dev/null 2>&1 && return 0
  log "error: '$1' not found; install it (Debian: apt-get install $2)"
  exit 2
}
need python3 python3; need g++ g++; need cmake cmake

if [ ! -x "$VENV/bin/python" ]; then
  log "creating virtualenv $VENV"
  if ! python3 -m venv "$VENV" 2>/dev/null; then
    rm -rf "$VENV"
    pyver="$(python3 -c 'import sys; print(f"{sys.version_info[0]}.{sys.version_info[1]}")')"
    if apt_install "python${pyver}-venv" && python3 -m venv "$VENV"; then
      :
    else
      rm -rf "$VENV"
      log "error: 'python3 -m venv' failed; on Debian install python3-venv (apt-get install python${pyver}-venv)"
      exit 2
    fi
  fi
fi

# the stamp also names the install options, so a venv made without them is synced once more
INSTALL_OPTIONS="compile-bytecode"
want="$(sha256sum "$LOCK" | cut -d' ' -f1) $INSTALL_OPTIONS"
have="$(cat "$STAMP" 2>/dev/null || true)"
if [ "$want" != "$have" ]; then
  log "installing pinned packages from requirements.lock"
  if [ ! -x "$VENV/bin/uv" ]; then
    "$VENV/bin/python" -m pip install -q "uv==$UV_VERSION"
  fi
  # bytecode compiled once here: otherwise every process compiles what it imports again when
  # PYTHONDONTWRITEBYTECODE is set (measured: importing scipy, MDAnalysis, matplotlib 4.4 s -> 1.5 s)
  "$VENV/bin/uv" pip sync -q --compile-bytecode --python "$VENV/bin/python" "$LOCK"
  "$VENV/bin/uv" pip install -q --python "$VENV/bin/python" "uv==$UV_VERSION"
  echo "$want" > "$STAMP"
else
  log "packages up to date"
fi

# The plugin: CMake against the LAMMPS wheel's headers (cmake itself is incremental).
BUILD="$ROOT/build/plugin"
SITE="$("$VENV/bin/python" -c 'import lammps, os; print(os.path.dirname(lammps.__file__))' 2>/dev/null \
        || "$VENV/bin/python" -c 'import importlib.util, os; print(os.path.dirname(importlib.util.find_spec("lammps").origin))')"
if [ ! -f "$BUILD/build.ninja" ]; then
  log "configuring plugin build in $BUILD"
  cmake -S "$ROOT/plugins" -B "$BUILD" -G Ninja -DCMAKE_MAKE_PROGRAM="$VENV/bin/ninja" \
        -DCMAKE_BUILD_TYPE=Release -DLAMMPS_PY_DIR="$SITE" -DVENV_DIR="$VENV" >/dev/null
fi
cmake --build "$BUILD" >/dev/null
log "plugin ready: $BUILD/ihsdiskplugin.so"
export IHS_VENV="$VENV" IHS_PLUGIN="$BUILD/ihsdiskplugin.so"
