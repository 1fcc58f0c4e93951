#!/usr/bin/env bash
# End-to-end glTF export check: decodes two meshes with the real CLI, exports a mesh, an
# interpolation and a transfer as GLB, and runs the Khronos glTF-Validator on all three.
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
"$node" "$here/validate_gltf.js" "$validator" "$work/b.glb" "$work/interpolation.glb" "$work/transfer.glb"
