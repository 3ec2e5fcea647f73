#!/usr/bin/env bash
# The roost CLI as a user meets it: --help on every subcommand, schedule checks, a short
# simulation, a bad schedule refused with exit 2 and a message naming the file.
set -euo pipefail
roost="$1"
fail() { echo "cli_test: FAIL: $*"; exit 1; }
# Runs a command to completion, then greps its output (grep -q on a pipe can close it early and
# kill the writer with SIGPIPE, which pipefail reports as a failure).
has() {
  local pattern="$1"
  shift
  local out
  out=$("$@") || return 1
  grep -q -- "$pattern" <<< "$out"
}
# refused WHAT MESSAGE CMD...: CMD exits 2 and its output contains MESSAGE (fixed string).
refused() {
  local what="$1" want="$2" err rc
  shift 2
  set +e
  err=$("$@" 2>&1)
  rc=$?
  set -e
  [ "$rc" -eq 2 ] && grep -qF -- "$want" <<< "$err" || fail "$what: exit $rc, want 2 and '$want': $err"
}

has "sim" "$roost" --help || fail "top-level help lists no sim"
# --help on every subcommand, found by walking each command's own "Subcommands:" list, so a new
# one is covered without editing this file.
subcommands() {  # the subcommands a command's --help lists
  # shellcheck disable=SC2086
  "$roost" $1 --help | awk '/^Subcommands:/ {on = 1; next} on && /^  [a-z]/ {print $1} on && /^$/ {on = 0}'
}
walk() {
  local cmd=$1 sub
  # shellcheck disable=SC2086
  "$roost" $cmd --help > /dev/null || fail "roost $cmd --help"
  for sub in $(subcommands "$cmd"); do walk "${cmd:+$cmd }$sub"; done
}
walk ""
# The README's CLI table names every subcommand: a row starting "| `roost CMD" whose first cell
# lists the subcommand (alone, or among "a\|b" alternatives or "/ `cmd b`" forms).
readme="$(dirname "$0")/../README.md"
for s in $(subcommands ""); do
  rows=$(grep -E "^\| \`roost $s( |\`)" "$readme" | cut -d'|' -f2- ) || fail "README's CLI table has no row for roost $s"
  for t in $(subcommands "$s"); do
    grep -qE "(roost $s |\\\||\`)$t( |\\\||\`)" <<< "$rows" || fail "README's CLI table does not name roost $s $t"
  done
done
helped=$(for s in $(subcommands ""); do echo "$s"; for t in $(subcommands "$s"); do echo "$s $t"; done; done | wc -l)
[ "$helped" -ge 30 ] || fail "only $helped subcommands found under roost --help"
for f in schedules/*.yaml; do
  has ": ok:" "$roost" schedule check "$f" || fail "schedule check $f"
done
has "^   4  1000Hz\[estimator\]  20Hz\[sequencer\]$" "$roost" schedule slots schedules/hover1d_stack.yaml \
  || fail "slot table: tick 4 should run 1 kHz and 20 Hz only"
has "hover_altitude_m = 2 \[m\]" "$roost" modules hover1d.sequencer || fail "modules"
out=$("$roost" sim --seconds 20 --quiet --no-log)
grep -q "output digest chain:" <<< "$out" || fail "sim prints no digest"
# The main job flies a drawn airframe (1) with its own calibration files, made by its
# calibration flights; --airframe-seed 0 is the nominal airframe, --no-calibrate the CAD files.
grep -qF "airframe: 1 (drawn); flies with out/airframes/airframe-1/calibration.yaml, out/airframes/airframe-1/intrinsics.yaml, out/airframes/airframe-1/camera_mount.yaml, out/airframes/airframe-1/bundle.yaml" <<< "$out" \
  || fail "the main job does not fly airframe 1 calibrated: $out"
for f in calibration intrinsics camera_mount bundle; do
  grep -q "^provenance: {airframe_id: \"airframe-1\", source: " "out/airframes/airframe-1/$f.yaml" \
    || fail "out/airframes/airframe-1/$f.yaml: no provenance naming airframe-1"
done
has "airframe: nominal (the world is the stack's CAD values); the stack's nominal calibration" \
  "$roost" sim --seconds 1 --quiet --no-log --airframe-seed 0 || fail "--airframe-seed 0"
has "airframe: 1 (drawn); the stack's nominal calibration" "$roost" sim --seconds 1 --quiet --no-log --no-calibrate \
  || fail "--no-calibrate"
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
grep -q "missing_delay.yaml:15: consumer 'controller' runs before producer" <<< "$err" \
  || fail "bad schedule message: $err"
# A bad mission or calibration file: exit 2, the message names file, line and key.
for bad in "--mission tests/data/bad_missions/nan_waypoint.yaml|nan_waypoint.yaml:4: waypoints[0].x: not a finite number" \
           "--calibration tests/data/bad_calibration.yaml|bad_calibration.yaml:1: p_IG_m: expected a list of 3 values"; do
  args=${bad%%|*}
  want=${bad#*|}
  set +e
  err=$("$roost" sim $args --no-log --quiet 2>&1)
  rc=$?
  set -e
  [ "$rc" -eq 2 ] || fail "sim $args: exit $rc, want 2"
  grep -qF "$want" <<< "$err" || fail "sim $args: message '$err', want '$want'"
done
# Logs: record, info, replay, a cut file recovered, a divergence exits 1.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# A calibration made for one airframe is refused by another, named; its own takes it.
printf 'p_IG_m: [0.04, -0.03, 0.18]\nprovenance: {airframe_id: "airframe-5", source: "x"}\n' > "$tmp/cal5.yaml"
set +e
err=$("$roost" sim --seconds 1 --calibration "$tmp/cal5.yaml" --no-log --quiet 2>&1)
rc=$?
set -e
[ "$rc" -eq 2 ] || fail "another airframe's calibration: exit $rc, want 2"
grep -qF "cal5.yaml: provenance.airframe_id: made for airframe 'airframe-5', this stack is airframe 'airframe-1'" <<< "$err" \
  || fail "another airframe's calibration: message $err"
"$roost" sim --seconds 1 --airframe-seed 5 --calibration "$tmp/cal5.yaml" --no-log --quiet --out "$tmp/a5" > /dev/null \
  || fail "the airframe's own calibration was refused"
# Camera intrinsics (roost calibrate camera): another airframe's file and an unknown key are
# refused, named; a survey without frames is refused and writes nothing.
printf 'camera: {width: 752, height: 480, fx: 320, fy: 320, cx: 376, cy: 240, k1: -0.25, k2: 0.06, p1: 0, p2: 0}\nprovenance: {airframe_id: "airframe-7"}\n' > "$tmp/k7.yaml"
refused "another airframe's intrinsics" "k7.yaml: provenance.airframe_id: made for airframe 'airframe-7'" \
  "$roost" sim --seconds 1 --camera "$tmp/k7.yaml" --no-log --quiet
printf 'camera: {width: 752, height: 480, fx: 320, fy: 320, cx: 376, cy: 240, k1: -0.25, k2: 0.06, p1: 0, p2: 0}\nfocal: 3\n' > "$tmp/kbad.yaml"
refused "an unknown intrinsics key" "kbad.yaml: focal: unknown key" \
  "$roost" sim --seconds 1 --camera "$tmp/kbad.yaml" --no-log --quiet
refused "an unknown camera profile" "--camera-profile foggy: no such profile (ideal, default, paper, or a file)" \
  "$roost" sim --seconds 1 --camera-profile foggy --no-log --quiet
printf 'camera: {noise_dn: 0, blur_sample: 3}\n' > "$tmp/prof.yaml"
refused "a camera profile with a wrong key" "camera.params.blur_sample: unknown parameter" \
  "$roost" sim --seconds 1 --camera-profile "$tmp/prof.yaml" --no-log --quiet
printf 'bundle:\n  - {id: 5, size_m: 0.15, x_m: -0.25, y_m: 0.49, yaw_rad: 0}\ntags: 3\n' > "$tmp/bbad.yaml"
refused "an unknown bundle key" "bbad.yaml: tags: unknown key (bundle, provenance)" \
  "$roost" sim --seconds 1 --bundle "$tmp/bbad.yaml" --no-log --quiet
mkdir -p "$tmp/survey"
printf 'width: 752\nheight: 480\nfx: 315.5\nfy: 315.5\ncx: 375.5\ncy: 239.5\nk1: -0.25\nk2: 0.06\np1: 0\np2: 0\n' > "$tmp/survey/camera.yaml"
printf 'tags:\n  - {id: 0, size_m: 0.088, x_m: 0, y_m: 0}\n' > "$tmp/survey/target.yaml"
set +e
err=$("$roost" calibrate camera "$tmp/survey" 2>&1)
rc=$?
set -e
[ "$rc" -eq 2 ] && grep -qF "survey/frames: no camera frames" <<< "$err" && [ ! -e "$tmp/survey/intrinsics.yaml" ] \
  || fail "a survey without frames: exit $rc, $err"
# The stack may not be given the simulator's truth: a roost.sim.* input is refused, named.
sed 's/^inputs:.*/&\n  - {name: truth, type: roost.sim.Truth}/' schedules/roost_stack.yaml > "$tmp/peek.yaml"
set +e
err=$("$roost" sim --schedule "$tmp/peek.yaml" --world schedules/world_6dof.yaml --seconds 1 --no-log --quiet 2>&1)
rc=$?
set -e
[ "$rc" -eq 2 ] || fail "a stack reading truth: exit $rc, want 2 ($err)"
grep -qF "peek.yaml:21: input 'truth' has the simulator's type roost.sim.Truth" <<< "$err" \
  || fail "a stack reading truth: message '$err'"
has "log: 2 file(s)" "$roost" sim --schedule schedules/hover1d_stack.yaml --seconds 25 --quiet --log "$tmp/run" || fail "sim --log"
has "/roost/input/accel" "$roost" log info "$tmp/run" || fail "log info"
has "^bit-exact: 25000 ticks" "$roost" replay "$tmp/run" || fail "replay"
set +e
"$roost" replay "$tmp/run" --set controller.kd=4.5 > "$tmp/div.txt"
rc=$?
set -e
[ "$rc" -eq 1 ] || fail "diverging replay exit $rc, want 1"
grep -q "module  controller" "$tmp/div.txt" || fail "divergence names the module"
# Real time with LET jobs on two workers, each made to take 45 ms (deadline 40): they are published
# late, the log records when, and the lockstep replay publishes them at the same ticks.
out=$("$roost" run --seconds 3 --threads 2 --let-min-job-us 45000 --log "$tmp/rt")
late=$(grep -oE "LET jobs of roost_stack on 2 worker thread\(s\): [0-9]+ releases, [0-9]+ published late" <<< "$out" \
       | grep -oE "[0-9]+ published late" | grep -oE "^[0-9]+")
[ "${late:-0}" -ge 10 ] || fail "roost run --let-min-job-us: want >= 10 late LET jobs, got '${late:-none}': $out"
has "^bit-exact: " "$roost" replay "$tmp/rt" || fail "replay of a real-time run with late LET jobs"
head -c 300000 "$tmp/run/log-000.mcap" > "$tmp/cut.mcap"
has "recovered" "$roost" log recover "$tmp/cut.mcap" -o "$tmp/rec.mcap" || fail "recover"
has "complete (summary and footer valid)" "$roost" log info "$tmp/rec.mcap" || fail "recovered file"
"$roost" log export "$tmp/run/log-000.mcap" --channel estimator.estimate -o "$tmp/est.csv" 2>/dev/null
grep -q "^tick,t_s,t_ns,z_m" <<< "$(head -1 "$tmp/est.csv")" || fail "export header"
# Batched channels (inputs, sinks, the world's truth) export every sample: their records hold many
# samples, and a decoder that took them for one message decoded 160 of 14 822 (issue 20).
for ch in input/accel world/truth; do
  msg=$("$roost" log export "$tmp/run/log-000.mcap" --channel "$ch" -o "$tmp/ch.csv" 2>&1)
  ! grep -q "did not decode" <<< "$msg" || fail "export $ch: $msg"
  want=$("$roost" log info "$tmp/run/log-000.mcap" | awk -v t="/roost/$ch" '$1 == t {print $4}')
  rows=$(($(wc -l < "$tmp/ch.csv") - 1))
  [ -n "$want" ] && [ "$rows" -eq "$want" ] || fail "export $ch: $rows rows, log info says $want"
done
# Export decodes every message of a channel, batched truth included: rows = messages in the log.
tmp_export=$(mktemp -d)
"$roost" sim --seconds 30 --quiet --out "$tmp_export/run" > /dev/null
for ch in /roost/world/truth /roost/input/gps /roost/output/estimator.nav; do
  want=$("$roost" log info "$tmp_export/run" | awk -v c="$ch" '$1 == c {n += $4} END {print n + 0}')
  got=$("$roost" log export "$tmp_export/run" --channel "$ch" 2>"$tmp_export/err" | tail -n +2 | wc -l)
  grep -q "did not decode" "$tmp_export/err" && fail "export $ch: $(cat "$tmp_export/err")"
  [ "$want" -gt 0 ] && [ "$got" = "$want" ] || fail "export $ch: $got rows, the log holds $want messages"
done
rm -rf "$tmp_export"
echo "cli_test: ok"
