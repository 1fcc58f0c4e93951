#!/usr/bin/env bash
# Blender 3.4 reads what `demea` exports (tests/blender/check_exports.py prints one line per check):
# animated .glb files (shape keys, action, frame count; one target per frame and baked keyframes), PC2 and MDD point caches on their base mesh in
# the Mesh Cache modifier (evaluated vertices at a chosen frame against the decoder's own frame,
# written as OBJ in the same axes), and FBX and Collada meshes of a character with seam duplicates
# (assimp-testmodels' BCN_Epileptic.X through `demea character`, one epoch): every vertex in the
# asset's order, at its place in metres, whatever up axis and unit the file was written in.
# Usage: run_blender_checks.sh DEMEA_CLI BUNDLE [BLENDER]
set -euo pipefail
demea="$1" bundle="$2" blender="${3:-blender}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
frames=12 frame=7
"$demea" decode "$bundle" --latent 0,0,0,0,0,0,0,0 --out "$work/a.obj"
"$demea" decode "$bundle" --latent 1,-1,0.5,0,0,2,0,-1 --out "$work/b.obj"
run() { "$demea" interpolate "$bundle" --from "$work/a.obj" --to "$work/b.obj" --frames $frames "$@"; }
run --out "$work/anim.glb"
"$demea" interpolate "$bundle" --from "$work/a.obj" --to "$work/b.obj" --frames 40 --max-targets 8 \
  --out "$work/baked.glb"  # more frames than targets: baked keyframes
run --out "$work/anim.pc2"
run --out "$work/cache.mdd" --fps 24
run --up z --out "$work/reference"  # the decoder's frames as OBJ, in the caches' default Z-up axes
character=/usr/share/assimp/models/X/BCN_Epileptic.X  # 3014 vertices, 382 of them seam duplicates
"$demea" character "$character" --out "$work/bcn.demea" --poses 40 --epochs 1 --latent 8 >/dev/null
pose=(--latent 1,-1,0.5,0,0,2,0,-1)
"$demea" export "$work/bcn.demea" "${pose[@]}" --up z --out "$work/bcn-blender-frame.obj"  # Z up, metres
for format in fbx dae; do
  "$demea" export "$work/bcn.demea" "${pose[@]}" --out "$work/bcn.$format"
  "$demea" export "$work/bcn.demea" "${pose[@]}" --up z --scale cm --out "$work/bcn-z-cm.$format"
done
reference="$work/reference/interpolation_$(printf %04d $frame).obj"
set +e
"$blender" -b --factory-startup --python "$here/check_exports.py" -- \
  glb "$work/anim.glb" $frames 30 $((frames - 1)) \
  glb "$work/baked.glb" 40 30 8 \
  cache PC2 "$work/anim.obj" "$work/anim.pc2" $frame "$reference" \
  cache MDD "$work/cache.obj" "$work/cache.mdd" $frame "$reference" \
  place fbx "$work/bcn.fbx" "$work/bcn-blender-frame.obj" \
  place fbx "$work/bcn-z-cm.fbx" "$work/bcn-blender-frame.obj" \
  place dae "$work/bcn.dae" "$work/bcn-blender-frame.obj" \
  place dae "$work/bcn-z-cm.dae" "$work/bcn-blender-frame.obj" >"$work/blender.log" 2>&1
status=$?
set -e
grep -E '^(ok|FAIL|blender checks)|Error|Traceback' "$work/blender.log" || cat "$work/blender.log"
exit $status  # check_exports.py exits 1 when a check failed
