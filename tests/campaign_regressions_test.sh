#!/usr/bin/env bash
# Campaign runs that once failed and were fixed (issue 17), flown again as `roost campaign`
# recorded them (config/campaigns/default.yaml, run, seed base): each must end safe. They follow
# the campaign file: if it changes, these commands fly other draws and the rows need re-picking
# from a new campaign's failures (docs/CAMPAIGNS.md).
#   747 @ 300000: GPS lost over the pad, back in the touch-down as a 10 m step (tipped over)
#   404 @ 1400000: GPS back as a 0.8 m resume step in a vision touch-down (tipped over)
#   782 @ 1400000: GPS back in an emergency descent with 2.7 m of error at full gain (crashed)
#   51, 97 @ 1400000: GPS lost in the return / approach in gusts (crashed before run 747's fixes)
#   316 @ 1400000: a 56 s GPS outage flown on in the mission (fly-away 125 m before it came home)
#   939 @ 1400000: turned 32° on the pad at the motor cut; the pad-heading yaw hint then taught
#     the wind 2.6 m/s of error, and a 59 s outage flew 150 m on it
#   753 @ 3100000: no charge current, a re-landing inside a GPS outage; the touch-down flag
#     outlived the descent, the estimator fused zero velocity through the lift-off, and the
#     vehicle climbed to 90 m and crashed
#   17 @ 3700000: a GPS jump accepted by a sustained-rejection reset at 0.9 m in the vision
#     descent stepped the height 3.3 m down with it (the baro undid it 50 ms later, the
#     references had moved): a 1.4 m/s plunge and a crash
#   32 @ 4100000: a 51 s GPS outage ran the estimate 3 m off; each reset onto a pad fix shifted
#     the held pad and the plan with it, three resets walked them 16 m off, and the landing came
#     down 6.9 m from the pad (found with the precision landing, which changed the draw's path)
#   176 @ 4100000: a 31 s GPS outage in the approach; the landing flew level from a height over
#     the pad the baro had 0.17 m low, gusts σ 1.85 m/s blew it 4.9 m off, and it tipped over
#     (the level touch-down's first version; it now needs GPS aiding)
set -euo pipefail
roost="$(realpath "$1")"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
status=0
while read -r run base want_pad; do
  out="$tmp/r$run"
  "$roost" sim --campaign config/campaigns/default.yaml --run "$run" --seed-base "$base" --no-log --quiet \
    --out "$out" > "$out.txt" 2>&1 || true
  verdict=$(python3 - "$out/summary.json" "$want_pad" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
bad = []
if j["crashed"]: bad.append("crashed")
if j["max_distance_m"] > j["fence_radius_m"] + 10: bad.append("fly-away %.1f m" % j["max_distance_m"])
if sys.argv[2] == "pad" and j["landed_off_pad"]: bad.append("%d landing(s) off the pad" % j["landed_off_pad"])
print("ok" if not bad else "FAIL: " + ", ".join(bad))
PY
)
  echo "campaign_regressions: run $run @ $base: $verdict"
  [ "$verdict" = ok ] || status=1
done <<'RUNS'
747 300000 pad
404 1400000 pad
782 1400000 any
51 1400000 pad
97 1400000 any
316 1400000 pad
939 1400000 pad
753 3100000 pad
17 3700000 pad
32 4100000 pad
176 4100000 pad
RUNS
exit $status
