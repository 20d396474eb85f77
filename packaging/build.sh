#!/usr/bin/env bash
# Configures and builds metrack into ./build: the `dev` preset of
# CMakePresets.json (Release, Ninja, -march=native). Idempotent.
# METRACK_CMAKE_ARGS: more configure arguments (e.g. a compiler launcher).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset dev ${METRACK_CMAKE_ARGS:-} >/dev/null
cmake --build build -j "$(nproc)"
