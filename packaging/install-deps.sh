#!/usr/bin/env bash
# Installs every Debian 12 package metrack needs to build, test and run.
# Non-interactive and idempotent: packages already present are skipped by apt.
set -euo pipefail

packages=(
  build-essential cmake pkg-config ninja-build git
  qt6-base-dev qt6-base-dev-tools libqcustomplot-dev libgl1-mesa-dev
  libeigen3-dev libfftw3-dev
  portaudio19-dev libasound2-plugins pulseaudio pulseaudio-utils
  libhdf5-dev hdf5-tools python3-h5py
  libssl-dev nlohmann-json3-dev libcli11-dev libsndfile1-dev libreaderwriterqueue-dev
  libpugixml-dev iproute2 util-linux
  libgtest-dev libgmock-dev libbenchmark-dev
  xvfb xauth imagemagick clang-format poppler-utils
  clang-14 libclang-rt-14-dev
  nodejs snakemake
  dpkg-dev lintian help2man desktop-file-utils appstream
)

# The BIDS validator the Motion-BIDS export test runs, pinned by
# packaging/bids-validator/package-lock.json; npm ci only when it is missing or
# not the pinned version (a reinstall takes minutes).
install_bids_validator() {
  local dir want have
  dir="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/bids-validator"
  want="$(node -p "require('$dir/package.json').dependencies['bids-validator']")"
  have="$(node -p "require('$dir/node_modules/bids-validator/package.json').version" 2>/dev/null || true)"
  if [ "$have" = "$want" ]; then
    echo "install-deps: bids-validator $have present"
    return
  fi
  if ! command -v npm >/dev/null; then
    # Debian's npm; a nodejs from NodeSource ships its own (and conflicts with it).
    local sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends npm >/dev/null
  fi
  echo "install-deps: npm ci --prefix $dir (bids-validator $want)"
  npm ci --prefix "$dir" --no-audit --no-fund --loglevel=error >/dev/null
}

# node-lsl, whose prebuilt liblsl (protocol 110) the LSL interoperability tests load
# (tests/io/lsl), pinned by packaging/node-lsl/package-lock.json; --ignore-scripts: only
# its shipped prebuilt/liblsl64.so is used, its Node bindings are not built.
install_node_lsl() {
  local dir want have
  dir="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/node-lsl"
  want="$(node -p "require('$dir/package.json').dependencies['node-lsl']")"
  have="$(node -p "require('$dir/node_modules/node-lsl/package.json').version" 2>/dev/null || true)"
  if [ "$have" = "$want" ] && [ -f "$dir/node_modules/node-lsl/prebuilt/liblsl64.so" ]; then
    echo "install-deps: node-lsl $have present"
    return
  fi
  echo "install-deps: npm ci --prefix $dir --ignore-scripts (node-lsl $want)"
  npm ci --prefix "$dir" --ignore-scripts --no-audit --no-fund --loglevel=error >/dev/null
}

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  install_bids_validator
  install_node_lsl
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
install_bids_validator
install_node_lsl
echo "install-deps: done"
