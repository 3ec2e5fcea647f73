#!/usr/bin/env bash
# The unit suites of the module cores, the runtime, the logs and the drivers under AddressSanitizer
# and UndefinedBehaviorSanitizer (gcc; a report fails the run). CI runs it from .ci/run.
#
# What it leaves out, and why: the SITL, replay and calibration suites link the whole stack with
# Ceres and OpenCV; an ASan build of all of it took about 45 min on 2 cores (build-notes.md), more
# than CI's budget. Those paths are covered under ASan by the fuzz targets (fuzz_parsers.sh) only.
#
# EIGEN_MALLOC_ALREADY_ALIGNED=1: without it Eigen under ASan frees memory that Debian's (non-ASan)
# libceres allocated through its own aligned allocator, a false heap-buffer-overflow
# (build-notes.md, "Sanitizer builds").
#
# Usage: scripts/sanitize_suite.sh [build-dir]   (default build-sanitize)
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:-build-sanitize}
targets=(runtime_test logs_test autonomy_core_test estimator_core_test trajectory_core_test
         control_core_test hover1d_core_test link_frame_test link_store_test link_driver_test mission_file_test
         home_store_test sim_core_test mavlink_codec_test dmath_test eigen_bits_test ippe_test flow_test)
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
flags+=" -DEIGEN_MALLOC_ALREADY_ALIGNED=1"
start=$(date +%s)
cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Sanitize -DCMAKE_CXX_FLAGS_SANITIZE="-O1 -g1 $flags" \
      -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" > "$dir.configure.log"
cmake --build "$dir" -j2 --target "${targets[@]}" > "$dir.build.log" 2>&1 || {
  tail -40 "$dir.build.log"; exit 1; }
built=$(date +%s)
export ASAN_OPTIONS=detect_leaks=1:halt_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# From the repository root, where the tests find schedules/ and config/.
fail=0
# run_tests LABEL DIR TARGET...: each test binary of DIR, its log beside DIR; a report fails.
run_tests() {
  local label="$1" d="$2"
  shift 2
  for t in "$@"; do
    bin=$(find "$d" -name "$t" -type f -perm -u+x | head -1)
    if [[ -z "$bin" ]]; then echo "$label: $t not built" >&2; fail=1; continue; fi
    # A bound on each binary (they take 1-20 s): a hang fails here by name, not at CI's limit.
    local rc=0
    timeout 900 "$bin" > "$d.$t.log" 2>&1 || rc=$?
    if (( rc != 0 )); then
      echo "$label: $t FAILED (exit $rc; 124 is the 900 s bound)" >&2
      tail -60 "$d.$t.log" >&2
      fail=1
    else
      echo "$label: $t passed ($(grep -c '^\[       OK \]' "$d.$t.log" || true) tests)"
    fi
  done
}
run_tests sanitize "$dir" "${targets[@]}"
echo "sanitize: build $((built - start)) s, tests $(( $(date +%s) - built )) s"

# ThreadSanitizer on what has threads besides the log writer: the runtime's I/O facility and the
# link driver that posts to it (real-time and lockstep modes).
tstart=$(date +%s)
tdir="$dir-tsan"
tsan_targets=(runtime_test link_driver_test)
cmake -S . -B "$tdir" -DCMAKE_BUILD_TYPE=Tsan -DCMAKE_CXX_FLAGS_TSAN="-O1 -g1 -fsanitize=thread" \
      -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=thread" > "$tdir.configure.log"
cmake --build "$tdir" -j2 --target "${tsan_targets[@]}" > "$tdir.build.log" 2>&1 || {
  tail -40 "$tdir.build.log"; exit 1; }
export TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1
run_tests tsan "$tdir" "${tsan_targets[@]}"
echo "tsan: build and tests $(( $(date +%s) - tstart )) s"
exit $fail
