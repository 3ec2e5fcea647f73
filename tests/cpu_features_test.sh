#!/usr/bin/env bash
# The same binary on a CPU without FMA, AVX2 or AVX (issue 22, "another CPU, same binary"): glibc
# is told to ignore those features (GLIBC_TUNABLES hwcaps masks, which also steer libm's ifunc
# choice of FMA variants) and OpenCV to skip its AVX/FMA code paths. A recorded flight with
# vision landings replays bit-exactly, and the simulation itself gives the same digest chain.
# On a CPU that lacks the features anyway, both runs are the same run and the test is trivially
# green; CI's machines have them.
set -euo pipefail
roost="$(realpath "$1")"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
off_glibc="glibc.cpu.hwcaps=-AVX2,-FMA,-AVX,-AVX512F"
off_opencv="AVX2,AVX,FMA3,FP16,POPCNT,SSE3,SSSE3"
grep -qw fma /proc/cpuinfo || echo "cpu_features: this CPU has no FMA: the masked run is the same as the plain one"
"$roost" sim --hours 0.1 --seed 424242 --quiet --out "$tmp/run" > "$tmp/on.txt"
GLIBC_TUNABLES=$off_glibc OPENCV_CPU_DISABLE=$off_opencv "$roost" replay "$tmp/run" > "$tmp/replay.txt" 2>&1 || true
grep -q '^bit-exact' "$tmp/replay.txt" || { echo "cpu_features: replay with FMA/AVX off diverged:"; head -12 "$tmp/replay.txt"; exit 1; }
GLIBC_TUNABLES=$off_glibc OPENCV_CPU_DISABLE=$off_opencv "$roost" sim --hours 0.1 --seed 424242 --quiet --no-log \
  > "$tmp/off.txt" 2>/dev/null
a=$(grep 'output digest chain' "$tmp/on.txt")
b=$(grep 'output digest chain' "$tmp/off.txt")
echo "cpu_features: replay $(grep '^bit-exact' "$tmp/replay.txt")"
echo "cpu_features: features on: $a; off: $b"
[ "$a" = "$b" ]
