#!/usr/bin/env bash
# Configures and builds DEMEA with a CMake preset (default: release). Used by demo.sh and test.sh.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
preset="${1:-release}"
cd "$root"
# ccache keys on absolute paths; a base dir makes fresh clones (CI) hit the same cache.
export CCACHE_BASEDIR="$root"
# With -g (RelWithDebInfo, the CI preset) ccache also hashes the build folder, so a clone in a new
# folder missed every object (measured: a full rebuild); the debug info's folder is all it costs.
export CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-1}"
export CCACHE_MAXSIZE="${CCACHE_MAXSIZE:-5G}"
cmake --preset "$preset" >/dev/null
cmake --build --preset "$preset" -j "$(nproc)"
