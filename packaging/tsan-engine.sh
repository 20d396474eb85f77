#!/usr/bin/env bash
# Builds the real-time engine's tests with ThreadSanitizer (clang: GCC 12 lacks
# __has_feature, so readerwriterqueue's happens-before annotations would be off
# and every slot hand-off would be reported as a race) and runs them.
# Not part of CI (a TSan build takes ~3 min and runs ~10x slower).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-tsan}
# The `tsan` preset (CMakePresets.json): clang, RelWithDebInfo, no GUI.
cmake --preset tsan -B "$build" >/dev/null
cmake --build "$build" -j "$(nproc)" --target metrack_engine_tests
# The thread-count test sees TSan's own background thread: left out here.
TSAN_OPTIONS="halt_on_error=1" "$build/tests/metrack_engine_tests" \
  --gtest_filter=-Engine.StartAndStopManyTimesWithoutLeakingThreads
