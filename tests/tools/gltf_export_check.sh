#!/usr/bin/env bash
# End-to-end glTF export check: decodes two meshes with the real CLI, exports meshes, interpolations
# and a transfer as .glb and .gltf with every export option (up axis, scale, morph targets, baked
# keyframes with a target limit), and runs the Khronos glTF-Validator on all of them.
# Usage: gltf_export_check.sh DEMEA_CLI BUNDLE NODE VALIDATOR_DIR
set -euo pipefail
demea="$1" bundle="$2" node="$3" validator="$4"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$demea" decode "$bundle" --latent 0,0,0,0,0,0,0,0 --out "$work/a.obj"
"$demea" decode "$bundle" --latent 1,-1,0.5,0,0,2,0,-1 --out "$work/b.obj"
"$demea" decode "$bundle" --latent 1,-1,0.5,0,0,2,0,-1 --out "$work/b.glb"
"$demea" interpolate "$bundle" --from "$work/a.obj" --to "$work/b.obj" --frames 12 --out "$work/interpolation.glb"
"$demea" transfer "$bundle" "$work/a.obj" "$work/b.obj" --target "$work/b.obj" --out "$work/transfer.glb"
"$demea" export "$bundle" --latent 1,-1,0.5,0,0,2,0,-1 --out "$work/export.gltf"
"$demea" export "$bundle" --latent 1,-1,0.5,0,0,2,0,-1 --up z --scale cm --out "$work/export-z-cm.glb"
"$demea" interpolate "$bundle" --from "$work/a.obj" --to "$work/b.obj" --frames 12 --up z --scale 2 \
  --out "$work/interpolation-z.gltf"
"$demea" interpolate "$bundle" --from "$work/a.obj" --to "$work/b.obj" --frames 80 --max-targets 16 \
  --out "$work/interpolation-baked.glb"
"$demea" interpolate "$bundle" --from "$work/a.obj" --to "$work/b.obj" --frames 80 --encoding baked --fps 24 \
  --out "$work/interpolation-baked.gltf"
"$demea" interpolate "$bundle" --from "$work/a.obj" --to "$work/b.obj" --frames 80 --encoding targets \
  --out "$work/interpolation-targets.glb"
"$node" "$here/validate_gltf.js" "$validator" "$work/b.glb" "$work/interpolation.glb" "$work/transfer.glb" \
  "$work/export.gltf" "$work/export-z-cm.glb" "$work/interpolation-z.gltf" "$work/interpolation-baked.glb" \
  "$work/interpolation-baked.gltf" "$work/interpolation-targets.glb"
