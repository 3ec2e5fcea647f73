#!/usr/bin/env bash
# Module plugins (runtime/plugin.h) end to end, from a directory that is not the checkout:
# the example plugin flies inside the stack, its log names it, the flight replays bit-exactly,
# and a changed plugin file is refused at replay.
#   tests/plugin_test.sh ROOST_BINARY PLUGIN_DIR
set -euo pipefail
roost="$(realpath "$1")"
plugin_dir="$(realpath "$2")"
src="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/plugins"
cp "$plugin_dir/libroost_wind.so" "$work/plugins/"
cd "$work"

export ROOST_PLUGIN_PATH="$work/plugins"
"$roost" sim --schedule "$src/examples/custom_module/wind_stack.yaml" --hours 0.03 --quiet --out run > sim.txt
run=run
"$roost" log info "$run" > info.txt
grep -q "plugin (stack): wind 1.0.0, $work/plugins/libroost_wind.so, xxh64 " info.txt ||
  { echo "log info does not name the plugin:"; cat info.txt; exit 1; }
grep -q "/roost/output/wind.wind .*roost_example.wind.WindEstimate" info.txt ||
  { echo "the plugin's output is not in the log"; exit 1; }

# Replay loads the recorded file by its path, whatever ROOST_PLUGIN_PATH says now.
ROOST_PLUGIN_PATH=/nonexistent "$roost" replay "$run" > replay.txt
grep -q "^bit-exact" replay.txt || { echo "replay not bit-exact:"; cat replay.txt; exit 1; }

# Another build of the plugin at that path: refused, naming both hashes.
printf 'x' >> "$work/plugins/libroost_wind.so"
if "$roost" replay "$run" > mismatch.txt 2>&1; then
  echo "replay accepted a changed plugin"; cat mismatch.txt; exit 1
fi
grep -q "plugin mismatch: $work/plugins/libroost_wind.so: the log was recorded with wind 1.0.0 (xxh64 " mismatch.txt ||
  { echo "unclear mismatch message:"; cat mismatch.txt; exit 1; }

# Without the plugin the schedule is refused with the search path, not a crash.
rm "$work/plugins/libroost_wind.so"
if "$roost" sim --schedule "$src/examples/custom_module/wind_stack.yaml" --hours 0.001 --quiet --out run2 > missing.txt 2>&1; then
  echo "flew without its plugin"; exit 1
fi
grep -q "libroost_wind.so: cannot read plugin file (looked in ROOST_PLUGIN_PATH, $work/plugins" missing.txt ||
  { echo "unclear missing-plugin message:"; cat missing.txt; exit 1; }
echo "plugin_test: ok"
