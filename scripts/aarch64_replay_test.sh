#!/usr/bin/env bash
# Replay across CPU architectures (issue 22, item 4): the README's x86-64 build records a 6-DoF
# flight with vision landings and an aarch64 cross build of `roost` replays it under
# qemu-aarch64; the aarch64 build records one and x86-64 replays it; both simulate the same seed
# and their output digest chains are compared.
#   scripts/aarch64_replay_test.sh X86_BUILD_DIR [ARM64_BUILD_DIR] [SEED] [HOURS]
# Installs crossbuild-essential-arm64 and qemu-user when missing and makes the sysroot with
# scripts/aarch64_sysroot.sh (ROOST_ARM64_SYSROOT, default /opt/roost-arm64-sysroot).
# Exit status: 0 when every replay is bit-exact and the digests agree; 1 otherwise, after
# printing where it diverged.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
x86_roost="$(realpath "$1")/roost"
arm_dir="${2:-$here/build-arm64}"
seed="${3:-$(( $(date +%s) % 100000 + 600000 ))}"   # a seed no test uses, printed for a rerun
hours="${4:-0.1}"
sysroot="${ROOST_ARM64_SYSROOT:-/opt/roost-arm64-sysroot}"
SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
missing=()
command -v aarch64-linux-gnu-g++-12 > /dev/null 2>&1 || missing+=(crossbuild-essential-arm64)
command -v qemu-aarch64 > /dev/null 2>&1 || missing+=(qemu-user)
if [ ${#missing[@]} -gt 0 ]; then
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" > /dev/null
fi
start=$(date +%s)
[ -f "$sysroot.apt/src/apriltag.done" ] && [ -d "$sysroot/usr/include/eigen3" ] || $SUDO bash "$here/scripts/aarch64_sysroot.sh" "$sysroot"
echo "aarch64_replay: sysroot ready in $(( $(date +%s) - start )) s"
start=$(date +%s)
cmake -S "$here" -B "$arm_dir" -DCMAKE_BUILD_TYPE=Release -DCMAKE_TOOLCHAIN_FILE="$here/cmake/aarch64-toolchain.cmake" \
  -DROOST_ARM64_SYSROOT="$sysroot" > "$arm_dir.configure.log" 2>&1 || { tail -30 "$arm_dir.configure.log"; exit 1; }
cmake --build "$arm_dir" -j "$(nproc)" --target roost eigen_bits_test > "$arm_dir.build.log" 2>&1 || { tail -30 "$arm_dir.build.log"; exit 1; }
echo "aarch64_replay: cross build of roost in $(( $(date +%s) - start )) s ($(aarch64-linux-gnu-readelf -h "$arm_dir/roost" | sed -n 's/^ *Machine: *//p'))"
# What the determinism rules forbid on this target: a fused multiply-add in Roost's code or in
# the rebuilt libapriltag (cmake/aarch64/, scripts/aarch64_sysroot.sh).
for bin in "$arm_dir/roost" "$sysroot/usr/lib/aarch64-linux-gnu/libapriltag.so.3.3.0"; do
  fused=$(aarch64-linux-gnu-objdump -d --no-show-raw-insn "$bin" | grep -cP '\tf(n?madd|n?msub|mla|mls)\t' || true)
  echo "aarch64_replay: fused multiply-add instructions in $(basename "$bin"): $fused"
  [ "$fused" = 0 ] || status_fused=1
done
[ -z "${status_fused:-}" ] || { echo "aarch64_replay: FAIL: fused multiply-adds in the aarch64 build"; exit 1; }
# The Eigen kernels' pinned bits (modules/math/tests/eigen_bits_test.cc): a failing row names
# the operation before any flight does.
qemu-aarch64 -L "$sysroot" "$arm_dir/modules/math/eigen_bits_test" > "$arm_dir.eigen_bits.log" 2>&1 ||
  { grep -E 'FAILED|Which is|Expected' "$arm_dir.eigen_bits.log"; echo "aarch64_replay: FAIL: eigen_bits_test"; exit 1; }
echo "aarch64_replay: eigen_bits_test passed under qemu-aarch64"
arm_roost=(qemu-aarch64 -L "$sysroot" "$arm_dir/roost")
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$here"
# shellcheck source=scripts/replay_pair.sh
source "$here/scripts/replay_pair.sh"
replay_pair aarch64_replay x86-64 "$x86_roost" aarch64 "${arm_roost[*]}" "$seed" "$hours" "$work"
