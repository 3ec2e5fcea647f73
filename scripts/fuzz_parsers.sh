#!/usr/bin/env bash
# Builds the libFuzzer targets of the configuration parsers with clang (ASan + UBSan, libraries
# instrumented for coverage) into build-fuzz/ and runs each for SECONDS (default 30), seeded with
# the repository's own mission, scenario, campaign and schedule files, good and bad. A crash,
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
status=0
for p in mission scenario campaign schedule; do
  log="build-fuzz/${p}_fuzz.log"
  if ./build-fuzz/tests/${p}_fuzz -max_total_time="$seconds" -max_len=4096 -timeout=10 -rss_limit_mb=4096 \
      -artifact_prefix="build-fuzz/${p}-" "build-fuzz/corpus/$p" > "$log" 2>&1; then
    echo "fuzz_parsers: $p: $(grep -o 'Done [0-9]* runs in [0-9]* second(s)' "$log" | tail -1), no crash"
  else
    echo "fuzz_parsers: FAIL: $p (artifact in build-fuzz/, log $log)"
    grep -E "ERROR|SUMMARY|runtime error|deadly signal" "$log" | head -10
    status=1
  fi
done
exit $status
