#!/usr/bin/env bash
# One command: installs dependencies, builds, and starts DEMEA Studio on the shipped demo model.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/packaging/install-deps.sh"
bash "$root/packaging/build.sh" release
bin="$root/build/release"
if [ -x "$bin/gui/demea-studio" ]; then
  # Without a display (a server, CI) Studio runs on a virtual X server.
  if [ -z "${DISPLAY:-}" ]; then exec xvfb-run -a -s "-screen 0 1920x1080x24" "$bin/gui/demea-studio" "$@"; fi
  exec "$bin/gui/demea-studio" "$@"
fi
# Studio not built (DEMEA_BUILD_GUI=OFF): show the engine's template pipeline on the shipped hand.
exec "$bin/engine/cli/demea" template "$root/resources/hand/generic-hand-left.glb"
