#!/usr/bin/env bash
# ctest: record a short flight, read it with @mcap/core + protobufjs (read.mjs), and check the
# independent decode against roost's own export of the same message.
set -euo pipefail
roost="$1"
here="$(cd "$(dirname "$0")" && pwd)"
if [ ! -d "$here/node_modules/@mcap/core" ]; then
  echo "conformance: node_modules missing: run scripts/setup.sh (npm ci in tests/mcap_conformance)"
  exit 1
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$roost" sim --seconds 16 --quiet --log "$tmp/run" > /dev/null   # the 6-DoF stack, airborne at 12 s
log="$tmp/run/log-000.mcap"
out=$(node "$here/read.mjs" "$log")
echo "$out"
grep -q '"ok":true' <<< "$out"
# The 300th controller status (15 s, climbing) as roost exports it (CSV row 301) and as
# protobufjs decoded it must agree; columns found by their header names.
csv=$("$roost" log export "$log" --channel attitude.status 2>/dev/null)
header=$(sed -n 1p <<< "$csv")
row=$(sed -n 301p <<< "$csv")
for field in thrust_n hover_thrust_n t_ns; do
  col=$(tr ',' '\n' <<< "$header" | grep -nx "$field" | cut -d: -f1)
  ours=$(cut -d, -f"$col" <<< "$row")
  theirs=$(sed -E "s/.*\"status_300\":\{[^}]*\"$field\":\"?([^,}\"]*).*/\1/" <<< "$out")
  echo "$field: roost export $ours, protobufjs $theirs"
  node -e "process.exit(Number('$ours') === Number('$theirs') && Number('$ours') !== 0 ? 0 : 1)"
done
# Statistics agree with roost log info.
n_info=$("$roost" log info "$log" | sed -n 's/.* \([0-9]*\) messages in .*/\1/p')
n_js=$(echo "$out" | sed -E 's/.*"messages":([0-9]+).*/\1/')
echo "messages: roost $n_info, @mcap/core $n_js"
[ "$n_info" = "$n_js" ]
echo "conformance: ok"
