#!/usr/bin/env bash
# ctest: MAVLink interoperability with node-mavlink (interop.mjs), installed by scripts/setup.sh.
set -euo pipefail
tool="$(realpath "$1")"
here="$(cd "$(dirname "$0")" && pwd)"
if [ ! -d "$here/node_modules/node-mavlink" ]; then
  echo "mavlink interop: node_modules missing: run scripts/setup.sh (npm ci in modules/mavlink/tests/interop)"
  exit 1
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
out=$(node "$here/interop.mjs" "$tool" "$tmp")
echo "$out"
grep -q '"ok":true' <<< "$out"
