#!/usr/bin/env bash
# Builds everything (GUI included) with GCC's AddressSanitizer + UBSan and
# runs the whole ctest suite; the first sanitizer report fails its test.
#
#   packaging/asan-tests.sh [BUILD_DIR (default build-asan)]
#
# Not part of CI: the sanitized build of everything and its run take the better
# part of an hour on 2 cores. At ASan's speed, tests with wall-clock
# expectations (a flush cadence, a 5 s recording, Ctrl-C timing) can fail for
# time alone; judge a failure by its sanitizer report, not its exit code.
#
# -march=native stays on (METRACK_NATIVE_ARCH=ON, as packaging/build.sh
# builds): the checked code then takes the same vectorized Eigen paths and
# gives the same floating-point results as the normal build, so the suite's
# tolerances hold unchanged.
#
# LeakSanitizer is on; packaging/lsan.supp lists the leaks outside metrack
# that are suppressed (each with its reason; never a metrack frame).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-asan}

# Also for the build: gtest_discover_tests runs every test program to list
# its tests, and a leak report there would fail the build.
# fast_unwind_on_malloc=0: the frame-pointer unwinder stops at the first frame
# of a library without frame pointers, too early for lsan.supp to recognize
# the ALSA plugin leaks; the DWARF unwinder costs ~25% in the GUI tests.
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:check_initialization_order=1:fast_unwind_on_malloc=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# print_suppressions=0: the table LSan prints at exit would be in every
# CLI test's output (tests that count its lines would fail for it).
export LSAN_OPTIONS="suppressions=$PWD/packaging/lsan.supp:print_suppressions=0"
export QT_QPA_PLATFORM=offscreen

# The `asan` preset (CMakePresets.json): GCC, RelWithDebInfo, the sanitizer flags.
cmake --preset asan -B "$build" >/dev/null
start=$SECONDS
cmake --build "$build" -j "$(nproc)"
echo "asan-tests: build $((SECONDS - start)) s"
start=$SECONDS
rc=0
ctest --test-dir "$build" -j "$(nproc)" --timeout 1800 --output-on-failure || rc=$?
echo "asan-tests: ctest $((SECONDS - start)) s, exit $rc"
exit "$rc"
