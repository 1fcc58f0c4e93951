#!/usr/bin/env bash
# Installs every Debian 12 package DEMEA Studio needs to build, test and run.
# Idempotent: packages already present are skipped by apt. Runs as root or via sudo.
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential cmake ninja-build ccache pkg-config git
  # geometry
  libeigen3-dev libsuitesparse-dev libopenmesh-dev libassimp-dev assimp-testmodels
  # learning
  libtorch-dev libopenblas0-openmp python3-torch
  # distributed training: the Gloo headers that LibTorch's ProcessGroupGloo.hpp includes
  libgloo-dev
  # data
  nlohmann-json3-dev libhdf5-dev libbullet-dev
  # rendered depth and RGB images (engine/src/render)
  libpng-dev
  # GUI: Qt 6 and VTK 9.1 (VTK's own Qt modules are Qt5-only in Debian and are never used)
  qt6-base-dev qt6-base-dev-tools libqt6opengl6-dev qt6-charts-dev qt6-svg-dev
  libvtk9-dev libgl-dev
  # tests (nodejs/npm run the Khronos glTF-Validator on exported files)
  libgtest-dev libgmock-dev libbenchmark-dev xvfb xauth mesa-utils libgl1-mesa-dri nodejs
  # tests: Blender 3.4 opens the exported glTF, PC2, MDD, FBX and Collada files (tests/blender)
  blender
  # the Python module (python/, pybind11) and its tests (tests/python, python3 -m pytest)
  pybind11-dev python3-dev python3-numpy python3-pytest
  # fuzzing (tests/fuzz, preset fuzz): clang with libFuzzer and the sanitizer runtimes, its OpenMP
  clang libclang-rt-14-dev libomp-14-dev
  # packaging and the install test: .deb dependencies, desktop/AppStream/MIME validators, man pages
  dpkg-dev file desktop-file-utils appstream shared-mime-info man-db util-linux
)

# npm packages, pinned, into the checkout's .cache (no root needed; CI clones get their own).
NPM_TOOLS=(gltf-validator@2.0.0-dev.3.10)
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
install_npm_tools() {
  local dir="$root/.cache/npm-tools"
  if [ -f "$dir/node_modules/gltf-validator/package.json" ]; then
    echo "install-deps: npm tools present in $dir"
    return
  fi
  # Debian's nodejs needs its npm package; NodeSource's nodejs ships npm and conflicts with it.
  if ! command -v npm >/dev/null; then $SUDO apt-get install -y -q --no-install-recommends npm; fi
  mkdir -p "$dir"
  echo "install-deps: installing ${NPM_TOOLS[*]} into $dir"
  npm install --no-audit --no-fund --prefix "$dir" "${NPM_TOOLS[@]}"
}

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ "${#missing[@]}" -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages already installed"
else
  echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
install_npm_tools
