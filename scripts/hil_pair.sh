#!/usr/bin/env bash
# Flies the stack against the world in two processes over the HIL link (issue 21), in real time:
# `roost world serve` and `roost run --mavlink`, then replays the stack's log bit for bit.
#
#   scripts/hil_pair.sh OUT SECONDS [ARGS...]
#     OUT       directory: world.txt, stack.txt, replay.txt; the logs in OUT/stack, OUT/world (truth)
#     SECONDS   how long the stack runs (the world stops when the stack's link closes, and in the
#               companion role once its flight controller has landed and disarmed)
#     ARGS      passed to both commands (--seed N, --airframe-seed N, --world-set ..., --role companion)
#
# Environment: ROOST (default build/roost), MAVLINK_URL (default tcp://127.0.0.1:4560; the
# side and camera streams take the next two ports), STACK_ARGS / WORLD_ARGS for one side only.
# Exit status: non-zero if either process failed or the replay was not bit-exact.
set -euo pipefail
out=${1:?usage: hil_pair.sh OUT SECONDS [ARGS...]}
seconds=${2:?usage: hil_pair.sh OUT SECONDS [ARGS...]}
shift 2
roost=${ROOST:-build/roost}
url=${MAVLINK_URL:-tcp://127.0.0.1:4560}
mkdir -p "$out"
rm -rf "$out/stack" "$out/world"

# shellcheck disable=SC2086
"$roost" world serve "$@" ${WORLD_ARGS:-} --mavlink "$url" --log "$out/world" --hil-wait-s 60 > "$out/world.txt" 2>&1 &
world=$!
# shellcheck disable=SC2086
if ! "$roost" run "$@" ${STACK_ARGS:-} --mavlink "$url" --hil-wait-s 60 \
    --seconds "$seconds" --log "$out/stack" > "$out/stack.txt" 2>&1; then
  echo "hil_pair: roost run failed (see $out/stack.txt):" >&2
  tail -5 "$out/stack.txt" >&2
  kill "$world" 2>/dev/null || true
  exit 1
fi
if ! wait "$world"; then
  echo "hil_pair: roost world serve failed (see $out/world.txt):" >&2
  tail -5 "$out/world.txt" >&2
  exit 1
fi
"$roost" replay "$out/stack" > "$out/replay.txt" 2>&1 || {
  echo "hil_pair: the stack's log did not replay bit-exactly (see $out/replay.txt)" >&2
  tail -5 "$out/replay.txt" >&2
  exit 1
}
grep -h "^HIL link\|^  companion role\|^touch-down\|^flight controller\|^sensor-to-actuator\|^sensor-to-setpoint\|^lateness p99" "$out/world.txt" || true
grep -h "bit-exact" "$out/replay.txt"
