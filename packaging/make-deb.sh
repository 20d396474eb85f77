#!/usr/bin/env bash
# Builds metrack's Debian package and checks it with lintian.
#   bash packaging/make-deb.sh [BUILD_DIR]      (default: build-deb)
# A Release build for any x86-64 CPU (METRACK_NATIVE_ARCH=OFF: no -march=native;
# README "Install the package" says what that costs), without the tests, with
# Debian's hardening flags (dpkg-buildflags); then cpack's DEB generator
# (cmake/metrack_cpack.cmake; Depends from dpkg-shlibdeps) and lintian, which
# must report no errors (warnings are shown). The last line printed is the
# .deb's path. Needs dpkg-dev, help2man, lintian (packaging/install-deps.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build-deb}"

missing=()
for tool in dpkg-shlibdeps dpkg-buildflags help2man lintian cpack cmake ninja; do
  command -v "$tool" >/dev/null || missing+=("$tool")
done
if [ ${#missing[@]} -ne 0 ]; then
  echo "make-deb: missing ${missing[*]}: run packaging/install-deps.sh" >&2
  exit 1
fi

# Debian's hardening (fortify, stack protector, format security, relro, now);
# -g and -O2 dropped: the package is stripped and Release builds with -O3.
export DEB_BUILD_MAINT_OPTIONS=hardening=+all
strip_opt() { sed -e 's/\(^\| \)-g\( \|$\)/ /g' -e 's/\(^\| \)-O2\( \|$\)/ /g' <<<"$1"; }
cppflags="$(dpkg-buildflags --get CPPFLAGS)"
cflags="$(strip_opt "$(dpkg-buildflags --get CFLAGS)") $cppflags"
cxxflags="$(strip_opt "$(dpkg-buildflags --get CXXFLAGS)") $cppflags"
ldflags="$(dpkg-buildflags --get LDFLAGS)"

# The `package` preset (CMakePresets.json): Release, METRACK_NATIVE_ARCH=OFF,
# no tests, GUI on.
cmake --preset package -B "$build" \
  "-DCMAKE_C_FLAGS=$cflags" \
  "-DCMAKE_CXX_FLAGS=$cxxflags" \
  "-DCMAKE_EXE_LINKER_FLAGS=$ldflags" \
  "-DCMAKE_MODULE_LINKER_FLAGS=$ldflags"
cmake --build "$build" -j "$(nproc)"

# Exactly one package in the build folder: the one made now.
rm -f "$build"/metrack_*.deb
(cd "$build" && cpack -G DEB)
debs=("$build"/metrack_*.deb)
if [ ${#debs[@]} -ne 1 ] || [ ! -f "${debs[0]}" ]; then
  echo "make-deb: cpack made no single metrack_*.deb in $build" >&2
  exit 1
fi
deb="$(realpath "${debs[0]}")"

echo "make-deb: lintian $deb"
# Exit status 2 on any error tag; warnings are printed and do not fail.
if ! lintian --fail-on error "$deb"; then
  echo "make-deb: lintian reported errors" >&2
  exit 1
fi
echo "$deb"
