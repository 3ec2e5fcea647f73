#!/usr/bin/env bash
# A campaign killed with SIGKILL while the vehicle charges, then resumed (roost sim --resume):
# the world from its checkpoint, a cold stack reading the stores. The resumed campaign flies on to
# the end with its sorties numbered on, nothing off the pad, no data lost, both processes' logs
# replay bit-exactly (the killed one's truncated last file up to where it ends), and a missing,
# corrupted or foreign checkpoint is refused with exit 2 naming the file. About 25 s.
set -euo pipefail
roost="$1"
fail() { echo "resume_kill_test: FAIL: $*"; exit 1; }
tmp=$(mktemp -d)
trap 'kill -9 $pid 2>/dev/null || true; rm -rf "$tmp"' EXIT
d="$tmp/run"
args=(sim --hours 0.5 --seed 4242 --out "$d" --quiet --checkpoint-s 20)
"$roost" "${args[@]}" > "$tmp/first.txt" 2>&1 &
pid=$!
# Until a checkpoint after the second landing, then kill -9 at once (mid-charge: the world rolls
# back at most 20 s of charging).
for _ in $(seq 1 600); do
  if [ -f "$d/checkpoint.json" ] && grep -Eq '"sorties": ([2-9]|[1-9][0-9])' "$d/checkpoint.json"; then break; fi
  kill -0 $pid 2>/dev/null || fail "the first process ended before its second checkpoint: $(cat "$tmp/first.txt")"
  sleep 0.1
done
kill -9 $pid
wait $pid 2>/dev/null && fail "the first process was not killed" || true
[ ! -f "$d/summary.json" ] || fail "the killed process wrote a summary"
before=$(sed -E 's/.*"sorties": ([0-9]+).*/\1/' "$d/checkpoint.json")

"$roost" "${args[@]}" --resume > "$tmp/second.txt" 2>&1 || fail "resume: $(tail -5 "$tmp/second.txt")"
grep -q "resuming $d at t=" "$tmp/second.txt" || fail "no resume line"
j="$d/summary.json"
grep -q '"boots": 2' "$j" || fail "boots is not 2"
grep -q '"crashed": false' "$j" || fail "crashed"
grep -q '"landed_off_pad": 0,' "$j" || fail "landed off the pad"
grep -q '"data_lost": 0,' "$j" || fail "data lost"
grep -q '"final_state": "done"' "$j" || fail "did not finish the campaign"
n=$(sed -nE 's/^  "sorties": ([0-9]+),/\1/p' "$j")
[ "$n" -gt "$before" ] || fail "no sortie after the resume ($n, $before before it)"
# Sorties numbered 1..n with no gap and no repeat across the two processes.
seq 1 "$n" > "$tmp/want"
grep -oE '"sortie": [0-9]+, "takeoff' "$j" | grep -oE '[0-9]+' > "$tmp/got"
cmp -s "$tmp/want" "$tmp/got" || fail "sortie numbers: $(tr '\n' ' ' < "$tmp/got")"
# The finished campaign leaves nothing to resume.
[ ! -f "$d/checkpoint.bin" ] || fail "checkpoint left after the campaign finished"

# Both processes' logs replay bit-exactly; the killed one's last file ends early and says so.
"$roost" replay "$d/boot-2" > "$tmp/replay2.txt" 2>&1 || fail "replay boot-2: $(tail -3 "$tmp/replay2.txt")"
grep -q "^bit-exact" "$tmp/replay2.txt" || fail "boot-2 replay not bit-exact"
"$roost" replay "$d" > "$tmp/replay1.txt" 2>&1 || fail "replay boot 1: $(tail -3 "$tmp/replay1.txt")"
grep -q "^bit-exact" "$tmp/replay1.txt" || fail "boot-1 replay not bit-exact"

# Refusals, exit 2, naming the file.
expect2() {
  local what="$1" pattern="$2"
  shift 2
  set +e
  "$@" > "$tmp/err.txt" 2>&1
  local rc=$?
  set -e
  [ $rc -eq 2 ] || fail "$what: exit $rc, not 2"
  grep -q -- "$pattern" "$tmp/err.txt" || fail "$what: message '$(cat "$tmp/err.txt")'"
}
expect2 "finished campaign" "checkpoint.bin: no checkpoint" "$roost" "${args[@]}" --resume
mkdir -p "$tmp/other"
printf 'ROOSTCKP\x0a\xff\xff' > "$tmp/other/checkpoint.bin"
expect2 "corrupted" "checkpoint.bin: truncated or corrupted" "$roost" sim --hours 0.5 --out "$tmp/other" --resume
echo "not a checkpoint" > "$tmp/other/checkpoint.bin"
expect2 "foreign" "not a roost sim checkpoint" "$roost" sim --hours 0.5 --out "$tmp/other" --resume
expect2 "no --out" "--resume needs --out" "$roost" sim --hours 0.5 --resume
echo "resume_kill_test: killed after $before sorties, resumed to $n, both logs bit-exact"
