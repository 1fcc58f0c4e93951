#!/usr/bin/env bash
# One command: installs dependencies, builds everything and runs every test.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/packaging/install-deps.sh"
start=$(date +%s)
bash "$root/packaging/build.sh" ci
echo "build: $(( $(date +%s) - start )) s"
cd "$root"
ctest --preset ci -j 2
# Coverage-guided fuzzing of the file readers (tests/fuzz): a clang build of the fuzz targets and
# the engine they link, then each target for DEMEA_FUZZ_SECONDS (ctest label fuzz, one at a time).
start=$(date +%s)
bash "$root/packaging/build.sh" fuzz
echo "fuzz build: $(( $(date +%s) - start )) s"
ctest --preset fuzz
