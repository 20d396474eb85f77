#!/usr/bin/env bash
# Fresh machine -> metrack-studio on the simulated rig.
set -euo pipefail
cd "$(dirname "$0")/.."
bash packaging/install-deps.sh
bash packaging/build.sh
exec ./build/app/metrack-studio "$@"
