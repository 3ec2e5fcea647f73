#!/usr/bin/env bash
# Builds the libFuzzer targets of the configuration parsers with clang (ASan + UBSan, libraries
# instrumented for coverage) into build-fuzz/ and runs each for SECONDS (default 30), seeded with
# the repository's own mission, scenario, campaign and schedule files, good and bad, and the
# MAVLink parser (modules/mavlink) seeded with frames of every message it knows. A crash,
# a sanitizer report or an exception other than ConfigError fails it. CI runs it from .ci/run.
#
#   bash scripts/fuzz_parsers.sh [SECONDS]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
seconds="${1:-30}"
# clang and its sanitizer and libFuzzer runtimes, from Debian, when missing (CI machines).
missing=()
for p in clang libclang-rt-14-dev; do
  [ "$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null)" = "install ok installed" ] || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" > /dev/null
fi
flags="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -DEIGEN_MALLOC_ALREADY_ALIGNED=1"
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ -DROOST_FUZZ=ON \
  -DCMAKE_CXX_FLAGS="$flags" > build-fuzz.configure.log
cmake --build build-fuzz -j "$(nproc)" --target fuzz_parsers > build-fuzz.build.log 2>&1 \
  || { tail -30 build-fuzz.build.log; exit 1; }
seed() {  # seed corpus dir from files
  local dir="build-fuzz/corpus/$1"
  shift
  rm -rf "$dir"
  mkdir -p "$dir"
  for f in "$@"; do [ -f "$f" ] && cp "$f" "$dir/$(echo "$f" | tr / _)"; done
}
seed mission config/missions/*.yaml tests/data/bad_missions/*.yaml
seed scenario config/scenarios/*.yaml tests/data/scenarios/*.yaml modules/sim/tests/data/*.yaml
seed campaign config/campaigns/*.yaml
seed schedule schedules/*.yaml tests/data/bad_schedules/*.yaml
# MAVLink: two bytes of parser options (key on, chunk size), then frames of every message,
# unsigned and signed with the fuzz target's key (bytes 0..31).
mkdir -p build-fuzz/corpus/mavlink
./build-fuzz/modules/mavlink/mavlink_tool encode build-fuzz/frames.bin \
  000102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f > /dev/null
{ printf '\001\020'; cat build-fuzz/frames.bin; } > build-fuzz/corpus/mavlink/frames_keyed
{ printf '\000\377'; cat build-fuzz/frames.bin; } > build-fuzz/corpus/mavlink/frames_plain
status=0
for p in mission scenario campaign schedule mavlink; do
  log="build-fuzz/${p}_fuzz.log"
  bin="./build-fuzz/tests/${p}_fuzz"
  [ "$p" = mavlink ] && bin="./build-fuzz/modules/mavlink/mavlink_fuzz"
  if "$bin" -max_total_time="$seconds" -max_len=4096 -timeout=10 -rss_limit_mb=4096 \
      -artifact_prefix="build-fuzz/${p}-" "build-fuzz/corpus/$p" > "$log" 2>&1; then
    echo "fuzz_parsers: $p: $(grep -o 'Done [0-9]* runs in [0-9]* second(s)' "$log" | tail -1), no crash"
  else
    echo "fuzz_parsers: FAIL: $p (artifact in build-fuzz/, log $log)"
    grep -E "ERROR|SUMMARY|runtime error|deadly signal" "$log" | head -10
    status=1
  fi
done
exit $status
