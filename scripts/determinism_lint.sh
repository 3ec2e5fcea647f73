#!/usr/bin/env bash
# Determinism lint (DESIGN.md §3 rules 1 and 8): outside runtime/ (and apps/, the tools around the
# graph, the log writer's I/O thread and tests), C++ sources must not read a clock,
# draw unseeded randomness, start threads or take locks. A module's Step may run on a LET worker
# thread (runtime/let_executor.h): it shares nothing with other modules but its ports, so a lock
# in a module is either useless or a hidden channel that the schedule does not show.
#
#   scripts/determinism_lint.sh [ROOT]     lint the tree; exit 1 with file:line on a violation
#   scripts/determinism_lint.sh --self-test  check that the patterns catch what they should
set -euo pipefail

PATTERN='std::chrono::[a-z_]+_clock::now|[^a-z_]clock_gettime[[:space:]]*\(|[^a-z_.>]time[[:space:]]*\([[:space:]]*(NULL|nullptr|0|&)|gettimeofday|std::random_device|[^a-z_.>:]s?rand[[:space:]]*\(|std::thread|std::jthread|std::async|pthread_create|std::(recursive_|shared_|timed_)?mutex|std::(lock_guard|unique_lock|scoped_lock)|std::condition_variable|std::counting_semaphore|pthread_mutex_lock'

# Paths allowed to use clocks and threads: the runtime (executors, wall clock), the CLI apps
# (they time whole runs), the log writer's I/O thread, and test code (never inside a graph).
ALLOWED='^(runtime/|apps/|logs/writer_thread\.|tests/|[a-z_/]+/tests/)'

# Issue 22: module code (what runs in a graph) computes elementary functions through
# modules/math (dmath): libm's bits depend on the CPU (FMA variants chosen at run time) and
# compilers fold constant calls differently. Eigen's AngleAxis, Rotation2D, slerp and eulerAngles call libm;
# GeographicLib is built against it. Not checked: tests, benchmarks, modules/math itself and the
# offline calibration tool (Ceres, never in a graph).
MATH_PATTERN='(std::|[^a-zA-Z_0-9.>:]|^)(exp|exp2|expm1|log|log2|log10|log1p|pow|sin|cos|tan|asin|acos|atan|atan2|sinh|cosh|tanh|cbrt|hypot|erf|erfc)[[:space:]]*\(|AngleAxis|Rotation2D|\.slerp[[:space:]]*\(|eulerAngles[[:space:]]*\(|GeographicLib::'
MATH_SCOPE='^(modules/|examples/)'
MATH_EXEMPT='(/tests/|/bench/|^modules/math/|^modules/calibration/)'

lint() {
  local root="$1"
  cd "$root"
  local files
  files=$(git ls-files '*.cc' '*.h' '*.cpp' '*.hpp' 2>/dev/null || find . -name '*.cc' -o -name '*.h')
  local bad=0
  while IFS= read -r f; do
    [ -z "$f" ] && continue
    f="${f#./}"
    if [[ "$f" =~ $ALLOWED ]]; then continue; fi
    # Comments are not code: drop // comments before matching.
    if hits=$(sed 's://.*$::' "$f" | grep -n -E "$PATTERN"); then
      while IFS= read -r h; do
        echo "determinism lint: $f:${h%%:*}: ${h#*:}"
      done <<< "$hits"
      bad=1
    fi
    if [[ "$f" =~ $MATH_SCOPE ]] && ! [[ "$f" =~ $MATH_EXEMPT ]] &&
        hits=$(sed 's://.*$::' "$f" | grep -n -E "$MATH_PATTERN"); then
      while IFS= read -r h; do
        echo "determinism lint: $f:${h%%:*}: libm/Eigen/GeographicLib transcendental (use modules/math): ${h#*:}"
      done <<< "$hits"
      bad=1
    fi
  done <<< "$files"
  if [ "$bad" -ne 0 ]; then
    echo "determinism lint: FAILED: modules receive time from the tick context and randomness from seeded generators"
    return 1
  fi
  echo "determinism lint: ok ($(echo "$files" | grep -c . ) files)"
}

self_test() {
  local d
  d=$(mktemp -d)
  trap 'rm -rf "$d"' RETURN
  mkdir -p "$d/modules/x" "$d/runtime"
  local cases=(
    'auto t = std::chrono::steady_clock::now();'
    'clock_gettime(CLOCK_MONOTONIC, &ts);'
    'time_t now = time(nullptr);'
    'gettimeofday(&tv, nullptr);'
    'std::random_device rd;'
    'int r = rand();'
    'std::thread worker(f);'
    'auto f = std::async(g);'
    'static std::mutex mu;'
    'std::lock_guard<std::mutex> l(mu);'
    'std::condition_variable cv;'
    'double y = std::exp(-x);'
    'double a = atan2(y, x);'
    'auto q = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());'
    'const Eigen::Vector2d p = Eigen::Rotation2Dd(yaw) * v;'
    'GeographicLib::LocalCartesian enu(0, 0, 0);'
  )
  local fails=0
  for c in "${cases[@]}"; do
    printf 'void f() { %s }\n' "$c" > "$d/modules/x/bad.cc"
    if (lint "$d" >/dev/null 2>&1); then
      echo "self-test: not caught: $c"
      fails=1
    fi
  done
  printf 'void f() { double operand(1); int runtime_s = 0; double e = dmath::Exp(x); v.cost(1); // std::sin(x)\n}\n' \
    > "$d/modules/x/bad.cc"
  if ! (lint "$d" >/dev/null 2>&1); then
    echo "self-test: false positive on clean code"
    fails=1
  fi
  printf 'void f() { clock_gettime(CLOCK_MONOTONIC, &ts); }\n' > "$d/runtime/ok.cc"
  rm -f "$d/modules/x/bad.cc"
  if ! (lint "$d" >/dev/null 2>&1); then
    echo "self-test: runtime/ must be allowed to read the clock"
    fails=1
  fi
  [ "$fails" -eq 0 ] && echo "determinism lint self-test: ok (${#cases[@]} violations caught)"
  return "$fails"
}

if [ "${1:-}" = "--self-test" ]; then
  self_test
else
  lint "${1:-$(cd "$(dirname "$0")/.." && pwd)}"
fi
