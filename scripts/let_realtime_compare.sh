#!/bin/bash
# Issue 19's real-time goal, side by side in one session: `roost run` with the shipped schedules'
# LET jobs on two workers, then the same schedules with their `execution: let` lines removed
# (every job inline on the tick thread). Each run's digest chain is checked against a lockstep
# `roost sim` of the same schedules and seed. Run it with nothing else on the machine.
#
#   scripts/let_realtime_compare.sh [BUILD_DIR] [SECONDS] [OUT_DIR] [THREADS] [TICK_CPU] [SPIN_US]
#   (default: build 620 /tmp/let_compare 2 -1 0; THREADS: the LET-on run's workers; TICK_CPU: both
#   runs' --tick-cpu, -1 for any CPU; SPIN_US: both runs' --tick-spin-us)
#
# takeoff_soc 0.6 gives five landings in 620 s (the default 0.9 charges for minutes between them).
set -euo pipefail
build=${1:-build}
secs=${2:-620}
out=${3:-/tmp/let_compare}
threads=${4:-2}
tick_cpu=${5:--1}
spin_us=${6:-0}
roost="$build/roost"
common=(--seconds "$secs" --seed 1 --airframe-seed 1 --set health.takeoff_soc=0.6 --no-log)

mkdir -p "$out/nolet/schedules"
for f in schedules/*.yaml; do
  sed -e '/^[[:space:]]*execution: let/d' -e '/^[[:space:]]*deadline_ticks:/d' "$f" > "$out/nolet/$f"
done
if grep -q "execution: let" "$out"/nolet/schedules/*.yaml; then
  echo "let_realtime_compare: a LET declaration survived in $out/nolet" >&2
  exit 1
fi

run() {  # NAME THREADS SCHEDULE WORLD
  local name=$1 threads=$2 schedule=$3 world=$4
  "$roost" run "${common[@]}" --schedule "$schedule" --world "$world" --threads "$threads" \
    --rt-priority 80 --mlock --tick-cpu "$tick_cpu" --tick-spin-us "$spin_us" > "$out/$name.run.txt" 2>&1
  "$roost" sim "${common[@]}" --schedule "$schedule" --world "$world" --quiet > "$out/$name.sim.txt" 2>&1
  local rc sc
  rc=$(grep -o 'output digest chain: [0-9a-f]*' "$out/$name.run.txt" | tail -1)
  sc=$(grep -o 'output digest chain: [0-9a-f]*' "$out/$name.sim.txt" | tail -1)
  echo "== $name (--threads $threads)"
  grep -E '^(scheduling|missed ticks|lateness p99|sorties landed|group|    |LET jobs)' "$out/$name.run.txt" || true
  sed -n '/^lateness (wake-up minus deadline)/,/^tick execution time/p' "$out/$name.run.txt" | sed '$d'
  if [[ -n "$rc" && "$rc" == "$sc" ]]; then
    echo "$rc, equal to the lockstep roost sim's"
  else
    echo "digest chains differ: run '$rc', sim '$sc' (a LET job published late makes them differ; its log replays it)"
  fi
}

run let_on "$threads" schedules/roost_stack.yaml schedules/world_6dof.yaml
run let_off 0 "$out/nolet/schedules/roost_stack.yaml" "$out/nolet/schedules/world_6dof.yaml"
