#!/usr/bin/env bash
# ctest: a short flight with a vision landing, its Foxglove views exported
# (`roost log export --format foxglove`), checked against @foxglove/schemas and decoded by
# protobufjs (foxglove_views.mjs), and the shipped layout checked against the views.
set -euo pipefail
roost="$1"
here="$(cd "$(dirname "$0")" && pwd)"
if [ ! -d "$here/node_modules/@foxglove/schemas" ]; then
  echo "foxglove: node_modules missing: run scripts/setup.sh (npm ci in tests/mcap_conformance)"
  exit 1
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$roost" sim --seconds 150 --quiet --out "$tmp/run" > /dev/null   # take-off, mission, vision landing
"$roost" log export "$tmp/run" --format foxglove --out "$tmp/views.mcap" 2>/dev/null
out=$(node "$here/foxglove_views.mjs" "$tmp/views.mcap" "$here/../../docs/foxglove/roost_layout.json")
echo "$out"
grep -q '"ok":true' <<< "$out"
for topic in /camera/image /tf /pose/estimate /pose/truth /gps /scene; do
  grep -q "\"$topic\":[1-9]" <<< "$out" || { echo "no $topic messages"; exit 1; }
done
echo "foxglove: ok"
