#!/usr/bin/env bash
# The roost CLI as a user meets it: --help on every subcommand, schedule checks, a short
# simulation, a bad schedule refused with exit 2 and a message naming the file.
set -euo pipefail
roost="$1"
fail() { echo "cli_test: FAIL: $*"; exit 1; }

"$roost" --help | grep -q "sim" || fail "top-level help lists no sim"
for sub in sim run schedule modules bench replay log "schedule check" "schedule slots" "bench scheduler" \
    "bench log" "log info" "log export" "log recover" "log schema"; do
  # shellcheck disable=SC2086
  "$roost" $sub --help > /dev/null || fail "roost $sub --help"
done
for f in schedules/*.yaml; do
  "$roost" schedule check "$f" | grep -q ": ok:" || fail "schedule check $f"
done
"$roost" schedule slots schedules/hover1d_stack.yaml | grep -q "^   4  1000Hz\[estimator\]  20Hz\[sequencer\]$" \
  || fail "slot table: tick 4 should run 1 kHz and 20 Hz only"
"$roost" modules hover1d.sequencer | grep -q "hover_altitude_m = 2 \[m\]" || fail "modules"
out=$("$roost" sim --seconds 20 --quiet --no-log)
echo "$out" | grep -q "output digest chain:" || fail "sim prints no digest"
out2=$("$roost" sim --seconds 20 --quiet --no-log)
[ "$(echo "$out" | grep chain)" = "$(echo "$out2" | grep chain)" ] || fail "two sims differ"
# Paced by the wall clock or not, the same graph computes the same bits.
rt=$("$roost" run --seconds 2 --no-log | grep "output digest chain")
ls=$("$roost" sim --seconds 2 --quiet --no-log | grep "output digest chain")
[ "$rt" = "$ls" ] || fail "run and sim differ: '$rt' vs '$ls'"
set +e
err=$("$roost" schedule check tests/data/bad_schedules/missing_delay.yaml 2>&1)
rc=$?
set -e
[ "$rc" -eq 2 ] || fail "bad schedule exit code $rc, want 2"
echo "$err" | grep -q "missing_delay.yaml:15: consumer 'controller' runs before producer" \
  || fail "bad schedule message: $err"
# Logs: record, info, replay, a cut file recovered, a divergence exits 1.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$roost" sim --seconds 25 --quiet --log "$tmp/run" | grep -q "log: 2 file(s)" || fail "sim --log"
"$roost" log info "$tmp/run" | grep -q "/roost/input/accel" || fail "log info"
"$roost" replay "$tmp/run" | grep -q "^bit-exact: 25000 ticks" || fail "replay"
set +e
"$roost" replay "$tmp/run" --set controller.kd=4.5 > "$tmp/div.txt"
rc=$?
set -e
[ "$rc" -eq 1 ] || fail "diverging replay exit $rc, want 1"
grep -q "module  controller" "$tmp/div.txt" || fail "divergence names the module"
head -c 300000 "$tmp/run/log-000.mcap" > "$tmp/cut.mcap"
"$roost" log recover "$tmp/cut.mcap" -o "$tmp/rec.mcap" | grep -q "recovered" || fail "recover"
"$roost" log info "$tmp/rec.mcap" | grep -q "complete (summary and footer valid)" || fail "recovered file"
"$roost" log export "$tmp/run/log-000.mcap" --channel estimator.estimate -o "$tmp/est.csv" 2>/dev/null
head -1 "$tmp/est.csv" | grep -q "^tick,t_s,t_ns,z_m" || fail "export header"
echo "cli_test: ok"
