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
