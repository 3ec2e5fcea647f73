#!/usr/bin/env bash
# GPS lost for 60 s in the mission in gusts (σ 1.5 m/s), the pad's tags hidden the whole time
# (tests/data/scenarios/gps_outage_pad_hidden.yaml): only the camera's ground velocity (vision's
# flow) bounds the dead reckoning. With it the vehicle stays within 30 m of home (its mission
# reaches 14 m); without it (vision.flow=false) the same seed drifts past 40 m, which shows the
# check can fail.
set -euo pipefail
roost="$(realpath "$1")"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
dist() {
  "$roost" sim --sorties 1 --scenario tests/data/scenarios/gps_outage_pad_hidden.yaml \
    --world-set vehicle.gust_sigma_mps=1.5 --seed 11 --no-log --quiet --set "vision.flow=$1" --out "$tmp/$1" \
    > "$tmp/$1.txt" 2>&1
  python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print('%.1f %d' % (j['max_distance_m'], j['crashed']))" \
    "$tmp/$1/summary.json"
}
read -r with crashed_with <<< "$(dist true)"
read -r without crashed_without <<< "$(dist false)"
echo "flow_sitl: farthest from home with flow $with m, without $without m"
python3 - "$with" "$without" "$crashed_with" <<'PY'
import sys
w, wo, crashed = float(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3])
bad = []
if w > 30: bad.append("with flow %.1f m > 30 m" % w)
if wo < 40: bad.append("without flow only %.1f m: the scenario no longer tests the flow" % wo)
if crashed: bad.append("crashed")
print("ok" if not bad else "FAIL: " + "; ".join(bad))
sys.exit(1 if bad else 0)
PY
