#!/usr/bin/env bash
# Installs every Debian package Roost needs, then (optionally) configures and builds.
# Idempotent: when every package is present it does no apt work at all.
#
#   scripts/setup.sh            install packages only
#   scripts/setup.sh --build    install packages, configure and build (Release) into build/
set -euo pipefail

PACKAGES=(
  # toolchain (present on a dev machine, missing on bare Debian 12)
  build-essential cmake git pkg-config ca-certificates
  # math and vision
  libeigen3-dev libceres-dev
  libopencv-core-dev libopencv-imgproc-dev libopencv-calib3d-dev libopencv-imgcodecs-dev
  libapriltag-dev libgeographiclib-dev
  # serialisation, logs, storage, CLI
  libprotobuf-dev protobuf-compiler libzstd-dev zlib1g-dev libxxhash-dev
  libsqlite3-dev libyaml-cpp-dev libcli11-dev libsodium-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # the deterministic math layer's accuracy test (modules/math): MPFR references
  libmpfr-dev
  # `roost report`: figures (Debian's python3 with matplotlib) and the state diagram (dot)
  python3-matplotlib python3-numpy graphviz
)
# Node.js runs the independent MCAP conformance reader (tests/mcap_conformance); use the
# machine's own if it has one, else Debian's.
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  PACKAGES+=(nodejs npm)
fi

missing=()
for p in "${PACKAGES[@]}"; do
  # dpkg-query is fast and needs no network; "install ok installed" is the only good status.
  if [ "$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null)" != "install ok installed" ]; then
    missing+=("$p")
  fi
done

if [ "${#missing[@]}" -gt 0 ]; then
  echo "setup: installing ${#missing[@]} package(s): ${missing[*]}"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: all ${#PACKAGES[@]} packages present"
fi

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# The independent implementations the conformance tests check against, pinned by their locks:
# @mcap/core, protobufjs and @foxglove/schemas (logs); node-mavlink and mavlink-mappings (MAVLink).
for conf in "$here/tests/mcap_conformance" "$here/modules/mavlink/tests/interop"; do
  if [ ! -d "$conf/node_modules" ] || [ "$conf/package-lock.json" -nt "$conf/node_modules" ]; then
    echo "setup: installing the conformance checker in ${conf#"$here"/} (npm ci)"
    npm ci --prefix "$conf" --no-audit --no-fund --loglevel=error
  fi
done

if [ "${1:-}" = "--build" ]; then
  jobs="$(nproc 2>/dev/null || echo 2)"
  cmake -S "$here" -B "$here/build" -DCMAKE_BUILD_TYPE=Release
  cmake --build "$here/build" -j "$jobs"
fi
