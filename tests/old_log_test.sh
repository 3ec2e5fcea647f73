#!/usr/bin/env bash
# Logs made by earlier Roost builds (tests/data/logs) keep working in this one (issue 22 item 5):
# they load (`roost log info`, schema evolution by field number), their own schedule either
# rebuilds or is refused with an error that names the key and says what to do, and
# `roost replay --current-schedule` replays them through today's schedule, says the build
# differs, and ends bit-exact or with a first divergence, never with a replay failure.
set -euo pipefail
roost="$(realpath "$1")"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
n=0
for log in tests/data/logs/*.mcap; do
  n=$((n + 1))
  "$roost" log info "$log" > "$tmp/info.txt" || { echo "old_log: log info failed on $log"; exit 1; }
  grep -q "complete (summary and footer valid)" "$tmp/info.txt" || { echo "old_log: $log not complete"; head -3 "$tmp/info.txt"; exit 1; }
  rc=0
  "$roost" replay "$log" > "$tmp/own.txt" 2>&1 || rc=$?
  if [ "$rc" -eq 2 ]; then
    grep -q "cannot rebuild the recorded graph: .*--current-schedule" "$tmp/own.txt" ||
      { echo "old_log: $log: the recorded schedule failed without a clear error:"; cat "$tmp/own.txt"; exit 1; }
  fi
  rc=0
  "$roost" replay --current-schedule "$log" > "$tmp/now.txt" 2>&1 || rc=$?
  [ "$rc" -le 1 ] || { echo "old_log: $log: --current-schedule failed (exit $rc):"; cat "$tmp/now.txt"; exit 1; }
  grep -q "^warning: log made by another build" "$tmp/now.txt" || { echo "old_log: no build warning"; cat "$tmp/now.txt"; exit 1; }
  grep -q "^current schedule: " "$tmp/now.txt" || { echo "old_log: no carry-over report"; cat "$tmp/now.txt"; exit 1; }
  grep -qE "^bit-exact|^first divergence at tick" "$tmp/now.txt" || { echo "old_log: no verdict"; cat "$tmp/now.txt"; exit 1; }
  # Every recorded parameter has a place today: a key removed or moved since needs a row in
  # replay/migrations.h (or, if it is truly gone, a note here).
  grep -q " 0 not in today's schedule" "$tmp/now.txt" ||
    { echo "old_log: $log: recorded parameters with no place today:"; grep '^current schedule' "$tmp/now.txt"; exit 1; }
  echo "old_log: $(basename "$log"): own schedule exit $(test -s "$tmp/own.txt" && tail -1 "$tmp/own.txt" | cut -c1-80)"
  echo "old_log: $(basename "$log"): $(grep -E '^current schedule' "$tmp/now.txt" | cut -c1-120)"
  echo "old_log: $(basename "$log"): $(grep -E '^bit-exact|^DIVERGED|^first divergence' "$tmp/now.txt" | head -2 | tr '\n' ' ')"
done
[ "$n" -gt 0 ] || { echo "old_log: no fixtures in tests/data/logs"; exit 1; }
