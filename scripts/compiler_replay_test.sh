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
status=0
for pair in "gcc:$gcc_roost:clang:$clang_roost" "clang:$clang_roost:gcc:$gcc_roost"; do
  IFS=: read -r rec_name rec repl_name repl <<< "$pair"
  "$rec" sim --hours 0.2 --seed "$seed" --quiet --out "$work/$rec_name" > "$work/$rec_name.txt"
  "$repl" replay "$work/$rec_name" > "$work/$rec_name.replay" 2>&1 || true
  if grep -q '^bit-exact' "$work/$rec_name.replay"; then
    echo "compiler_replay: $rec_name record -> $repl_name replay, seed $seed: $(grep '^bit-exact' "$work/$rec_name.replay")"
  else
    echo "compiler_replay: FAIL: $rec_name record -> $repl_name replay, seed $seed:"
    head -12 "$work/$rec_name.replay"
    status=1
  fi
done
a=$(grep 'output digest chain' "$work/gcc.txt")
b=$(grep 'output digest chain' "$work/clang.txt")
if [ "$a" = "$b" ]; then
  echo "compiler_replay: the same simulation from both builds ($a)"
else
  echo "compiler_replay: FAIL: gcc '$a', clang '$b'"
  status=1
fi
exit $status
