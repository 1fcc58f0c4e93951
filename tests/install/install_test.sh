#!/usr/bin/env bash
# The install test: builds the .deb packages of BUILD_DIR with cpack, checks that apt can resolve
# their dependencies (apt-get install -s), unpacks them with dpkg -x into a temporary root, checks
# that no installed file names the build or source folder, validates the desktop file, AppStream
# metainfo, icons, MIME type and man pages, and then, with the source and build folders hidden (an
# empty tmpfs over each, in a private mount namespace), runs the installed programs: demea
# --version, demea bundle inspect on the demo model, demea data hand --count 10 (the hand asset
# from the install prefix), Studio's --selftest under xvfb-run, and a separate CMake project that
# finds the installed libdemea (find_package(demea), demea::engine), and python3 imports the installed
# module demea (python3-demea) and decodes the demo hand.
# Usage: install_test.sh SOURCE_DIR BUILD_DIR [OUT_DIR]   (OUT_DIR keeps the packages; default: a temp folder)
set -euo pipefail
src="$(cd "$1" && pwd)"
build="$(cd "$2" && pwd)"
work="$(mktemp -d /tmp/demea-install-test.XXXXXX)"
out="${3:-$work/packages}"
trap 'rm -rf "$work"' EXIT
mkdir -p "$out"
fail() { echo "install test: FAILED: $*" >&2; exit 1; }

start=$(date +%s)
(cd "$build" && cpack -G DEB -B "$out" >"$work/cpack.log" 2>&1) || { cat "$work/cpack.log"; fail "cpack"; }
echo "install test: cpack built $(cd "$out" && ls *.deb | tr '\n' ' ')in $(( $(date +%s) - start )) s"
deb="$(ls "$out"/demea-studio_*_amd64.deb)"
dev="$(ls "$out"/demea-studio-dev_*_amd64.deb)"
python="$(ls "$out"/python3-demea_*_amd64.deb)"
for package in "$deb" "$dev" "$python"; do
  echo "install test: $(basename "$package") $(du -k "$package" | cut -f1) KiB, depends: $(dpkg-deb -f "$package" Depends)"
done
dpkg-deb -f "$deb" Depends | grep -q "libc6" || fail "shlibdeps computed no dependencies"
# apt resolves both packages' dependencies on this release (a simulation: nothing is installed).
apt-get install -s "$deb" "$dev" "$python" >"$work/apt.log" 2>&1 || { cat "$work/apt.log"; fail "apt-get install -s"; }
echo "install test: apt-get install -s $(grep -c '^Inst ' "$work/apt.log") packages: dependencies resolve"

root="$work/root"
dpkg -x "$deb" "$root"
dpkg -x "$dev" "$root"
dpkg -x "$python" "$root"
[ -f "$root/usr/share/blender/scripts/addons/demea_addon/__init__.py" ] || fail "no Blender add-on in $(basename "$python")"
[ -f "$root/usr/lib/python3/dist-packages/demea.pyi" ] || fail "no type stub in $(basename "$python")"
echo "install test: top level of the installed files:"
(cd "$root/usr" && find . -mindepth 1 -maxdepth 3 -not -path "./share/demea/*" -not -path "./include/demea/*" \
   -not -path "./share/icons/hicolor/*" | sort | sed 's/^/  /')

# No build-tree or source-tree path in any installed file.
for dir in "$build" "$src"; do
  if grep -rlF --binary-files=text "$dir" "$root" >"$work/hits"; then
    cat "$work/hits"; fail "installed files name $dir"
  fi
done

# Desktop integration.
app_id=io.github.demea_studio.Studio
desktop-file-validate "$root/usr/share/applications/$app_id.desktop" || fail "desktop-file-validate"
appstreamcli validate --no-net --explain "$root/usr/share/metainfo/$app_id.metainfo.xml" || fail "appstreamcli validate"
for size in 16 24 32 48 64 128 256 512; do
  png="$root/usr/share/icons/hicolor/${size}x${size}/apps/demea-studio.png"
  [ "$(file -b "$png" | grep -o "$size x $size")" = "$size x $size" ] || fail "$png is not a $size x $size PNG"
done
[ -f "$root/usr/share/icons/hicolor/scalable/apps/demea-studio.svg" ] || fail "no scalable icon"
mkdir -p "$work/mime/packages"
cp "$root/usr/share/mime/packages/demea-studio-mime.xml" "$work/mime/packages/"
update-mime-database "$work/mime" >"$work/mime.log" 2>&1 || { cat "$work/mime.log"; fail "update-mime-database"; }
grep -q "application/x-demea-bundle" "$work/mime/globs2" || fail "MIME glob not registered"
# The magic (offset 8) must match every shipped bundle, so a renamed bundle is still recognised.
magic='{"__metadata__":{"demea":'
for bundle in "$root"/usr/share/demea/models/*.demea; do
  [ "$(dd if="$bundle" bs=1 skip=8 count=${#magic} status=none)" = "$magic" ] || fail "$bundle does not start with the MIME magic"
done
for page in demea demea-studio; do
  man_out="$(MANWIDTH=100 man --warnings -l "$root/usr/share/man/man1/$page.1" 2>&1 >/dev/null)"
  [ -z "$man_out" ] || { echo "$man_out"; fail "man page $page.1 has roff warnings"; }
done
echo "install test: desktop file, metainfo, icons, MIME type and man pages are valid"

# Run the installed copy with the source and build folders hidden.
cat >"$work/run-installed.sh" <<INNER
set -euo pipefail
mount -t tmpfs tmpfs "$src"
if [ -d "$build" ] && [ -n "\$(ls -A "$build")" ]; then mount -t tmpfs tmpfs "$build"; fi
[ -z "\$(ls -A "$src")" ] || { echo "source folder still visible"; exit 1; }
export PATH="$root/usr/bin:\$PATH"
unset DEMEA_RESOURCE_DIR
cd "$work"
demea --version
demea bundle inspect "$root/usr/share/demea/models/hand-demea-8.demea" | head -1
demea data hand --count 10 --seed 1 --out "$work/hand10" 2>/dev/null
demea data check "$work/hand10" | tail -1
demea --help | grep "data hand" >/dev/null  # not -q: an early exit would kill demea with SIGPIPE under pipefail
man -l "$root/usr/share/man/man1/demea.1" >/dev/null
LIBGL_ALWAYS_SOFTWARE=1 QT_QPA_PLATFORM=xcb xvfb-run -a -s "-screen 0 1920x1080x24" demea-studio --selftest "$work/shots" > "$work/selftest.log" 2>&1 \
  || { tail -20 "$work/selftest.log"; exit 1; }
echo "selftest: \$(ls "$work/shots" | wc -l) screenshots"
cmake -S "$work/consumer" -B "$work/consumer-build" -G Ninja -DCMAKE_PREFIX_PATH="$root/usr" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/consumer-build" >/dev/null
"$work/consumer-build/demea_consumer" "$root/usr/share/demea/models/hand-demea-8.demea"
# The installed module (dist-packages is on Debian's python3 path once installed; here the root is
# not /, so PYTHONPATH names it), from a folder with nothing else to import.
PYTHONPATH="$root/usr/lib/python3/dist-packages" /usr/bin/python3 -c "
import demea
model = demea.load('$root/usr/share/demea/models/hand-demea-8.demea')
V = model.decode(model.latent_stats['mean'])
assert V.shape == model.template.vertices.shape, V.shape
assert demea.__file__.startswith('$root/usr/lib/python3/dist-packages/'), demea.__file__
print('python3: import demea from', demea.__file__.replace('$root', ''), 'decodes', V.shape)
"
INNER
cp -r "$src/tests/install/consumer" "$work/consumer"
if [ "$(id -u)" -eq 0 ]; then unshare --mount bash "$work/run-installed.sh"
else unshare --mount --map-root-user bash "$work/run-installed.sh"; fi || fail "the installed programs"
echo "install test: passed in $(( $(date +%s) - start )) s"
