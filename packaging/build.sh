#!/usr/bin/env bash
# Configures and builds metrack (Release, Ninja) into ./build. Idempotent.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release ${METRACK_CMAKE_ARGS:-} >/dev/null
cmake --build build -j "$(nproc)"
