#!/usr/bin/env bash
# roost campaign as its users drive it: a small campaign run locally with --jobs 2, the same
# campaign as 3 shards (--shard K/N) and as a Kubernetes Indexed Job's contract (N processes with
# JOB_COMPLETION_INDEX set, --shards N) merged: all three outcomes.jsonl byte-identical; a run
# reproduced by its recorded command gives its recorded digest; compare on paired seeds; bad
# campaign files refused with file:line: key and exit 2.
set -euo pipefail
roost="$1"
fail() { echo "campaign_test: FAIL: $*"; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat > "$tmp/c.yaml" <<'YAML'
campaign: ci
runs: 5
seed_base: 9100
sorties: 1
hours: 1
wind: {mean_mps: [0, 4], gust_mps: [0, 1]}
faults:
  - {type: gps_outage, probability: 0.5, phase: [mission, return, descent], start_s: [0, 5], duration_s: [5, 20]}
  - {type: tag_occlusion, probability: 0.5, phase: descent, start_s: [0, 2], duration_s: [1, 4], fraction: [0.5, 1]}
  - {type: motor_failure, probability: 0.2, phase: mission, start_s: [0, 10], motor: [0, 3]}
YAML
"$roost" campaign "$tmp/c.yaml" --jobs 2 --out "$tmp/local" > "$tmp/local.txt" 2>/dev/null \
  || [ $? -eq 1 ] || fail "local campaign"
[ "$(wc -l < "$tmp/local/outcomes.jsonl")" -eq 5 ] || fail "expected 5 outcome lines"
grep -q '"class": "' "$tmp/local/outcomes.jsonl" || fail "no classes"
for k in 0 1 2; do
  "$roost" campaign "$tmp/c.yaml" --jobs 1 --shard "$k/3" --out "$tmp/shard$k" > /dev/null 2>&1 || [ $? -eq 1 ] \
    || fail "shard $k"
done
"$roost" campaign merge --runs 5 --out "$tmp/merged" "$tmp/shard0" "$tmp/shard1" "$tmp/shard2" > /dev/null \
  || fail "merge"
cmp "$tmp/local/outcomes.jsonl" "$tmp/merged/outcomes.jsonl" || fail "merged shards differ from the local run"
# The Kubernetes Indexed Job contract: every pod runs the same command, its index in the environment.
pids=()
for k in 0 1; do
  JOB_COMPLETION_INDEX=$k "$roost" campaign "$tmp/c.yaml" --jobs 1 --shards 2 --out "$tmp/k8s$k" > /dev/null 2>&1 &
  pids+=($!)
done
for p in "${pids[@]}"; do wait "$p" || [ $? -eq 1 ] || fail "indexed pod"; done
"$roost" campaign merge --runs 5 --out "$tmp/k8s" "$tmp/k8s0" "$tmp/k8s1" > /dev/null || fail "merge k8s"
cmp "$tmp/local/outcomes.jsonl" "$tmp/k8s/outcomes.jsonl" || fail "indexed-job shards differ from the local run"
# A merge with a shard missing is refused.
if "$roost" campaign merge --runs 5 --out "$tmp/bad" "$tmp/shard0" > /dev/null 2>&1; then fail "incomplete merge accepted"; fi
# Reproduce run 3 by its command line: same digest.
line=$(sed -n 4p "$tmp/local/outcomes.jsonl")
cmd=$(sed -E 's/.*"command": "([^"]*)".*/\1/' <<< "$line")
want=$(sed -E 's/.*"digest": "([0-9a-f]+)".*/\1/' <<< "$line")
# shellcheck disable=SC2086
out=$("$roost" ${cmd#roost } --out "$tmp/again" --quiet 2>&1) || [ $? -eq 4 ] || fail "re-run: $cmd"
grep -q "output digest chain: $want" <<< "$out" || fail "re-run of '$cmd' did not reproduce digest $want"
# Compare on paired seeds: a campaign against itself changes nothing.
out=$("$roost" campaign compare "$tmp/local" "$tmp/merged")
grep -q "paired runs 5 (unpaired 0); identical digests 5" <<< "$out" || fail "compare: $out"
# Bad files: exit 2, file:line: key.
printf 'runs: 3\nfaults:\n  - {type: motor_efficiency, motor: [0, 9], factor: 0.8}\n' > "$tmp/bad.yaml"
set +e
out=$("$roost" campaign "$tmp/bad.yaml" --out "$tmp/badrun" 2>&1)
rc=$?
set -e
[ $rc -eq 2 ] || fail "bad campaign: exit $rc"
grep -q "bad.yaml:3: faults\[0\].motor: value 9 outside \[0, 3\]" <<< "$out" || fail "bad campaign message: $out"
echo "campaign_test: ok"
