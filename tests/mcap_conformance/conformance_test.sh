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
"$roost" sim --seconds 6 --quiet --log "$tmp/run" > /dev/null
log="$tmp/run/log-000.mcap"
out=$(node "$here/read.mjs" "$log")
echo "$out"
grep -q '"ok":true' <<< "$out"
# The 100th estimate as roost exports it (CSV row 101) and as protobufjs decoded it must agree.
row=$("$roost" log export "$log" --channel estimator.estimate 2>/dev/null | sed -n 101p)
for col in "z_m 4" "vz_mps 5" "sigma_z_m 7"; do
  set -- $col
  ours=$(echo "$row" | cut -d, -f"$2")
  theirs=$(echo "$out" | sed -E "s/.*\"estimate_100\":\{[^}]*\"$1\":([^,}]*).*/\1/")
  echo "$1: roost export $ours, protobufjs $theirs"
  node -e "process.exit(Number('$ours') === Number('$theirs') ? 0 : 1)"
done
# Statistics agree with roost log info.
n_info=$("$roost" log info "$log" | sed -n 's/.* \([0-9]*\) messages in .*/\1/p')
n_js=$(echo "$out" | sed -E 's/.*"messages":([0-9]+).*/\1/')
echo "messages: roost $n_info, @mcap/core $n_js"
[ "$n_info" = "$n_js" ]
echo "conformance: ok"
