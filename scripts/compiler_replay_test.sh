#!/usr/bin/env bash
# Replay across compilers (issue 22): the README's gcc build records a 6-DoF flight with vision
# landings, a clang build of the `roost` target replays it bit-exactly, and the reverse; both
# builds also simulate the same run to the same output digest chain.
#   scripts/compiler_replay_test.sh GCC_BUILD_DIR [CLANG_BUILD_DIR] [SEED]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
gcc_roost="$(realpath "$1")/roost"
clang_dir="${2:-$here/build-clang}"
seed="${3:-$(( $(date +%s) % 100000 + 500000 ))}"   # a seed no test uses, printed for a rerun
if ! command -v clang++ >/dev/null 2>&1; then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends clang > /dev/null
fi
start=$(date +%s)
cmake -S "$here" -B "$clang_dir" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++ > "$clang_dir.configure.log" 2>&1
cmake --build "$clang_dir" -j "$(nproc)" --target roost > "$clang_dir.build.log" 2>&1 || { tail -30 "$clang_dir.build.log"; exit 1; }
echo "compiler_replay: clang build of roost in $(( $(date +%s) - start )) s"
clang_roost="$clang_dir/roost"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$here"
# shellcheck source=scripts/replay_pair.sh
source "$here/scripts/replay_pair.sh"
replay_pair compiler_replay gcc "$gcc_roost" clang "$clang_roost" "$seed" 0.2 "$work"
