#!/usr/bin/env bash
# The Debian packages end to end: build them from a configured build tree (cpack), install them
# with apt (which pulls their Depends from the archive), fly and replay the installed `roost`
# from a directory that is not the checkout, build the plugin example against the installed SDK
# (find_package(Roost)) and fly it, then purge. A Roost already installed is purged first, and
# the purge runs on every exit, so no install outlives the test to hide a path bug in the next.
#   scripts/package_test.sh BUILD_DIR
set -euo pipefail
build="$(realpath "${1:-build}")"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive

purge() { $SUDO apt-get purge -y -qq roost roost-dev >/dev/null 2>&1 || true; }
purge
work="$(mktemp -d)"
trap 'purge; rm -rf "$work"' EXIT

(cd "$build" && cpack -G DEB >/dev/null)
debs=("$build"/roost_*_amd64.deb "$build"/roost-dev_*_amd64.deb)
for d in "${debs[@]}"; do
  echo "package: $(basename "$d"): $(dpkg-deb -f "$d" Depends | tr ',' '\n' | wc -l) Depends, $(du -h "$d" | cut -f1)"
done
$SUDO apt-get install -y -qq --no-install-recommends "${debs[@]}" >/dev/null

cd "$work"
[ "$(command -v roost)" = /usr/bin/roost ] || { echo "roost is not /usr/bin/roost: $(command -v roost)"; exit 1; }
roost --help >/dev/null
# The main job's schedules come from /usr/share/roost; nothing of the checkout is reachable.
roost sim --hours 0.1 --quiet --out main > main.txt
tail -3 main.txt
roost replay main > main_replay.txt
grep -q '^bit-exact' main_replay.txt || { echo "installed replay not bit-exact"; cat main_replay.txt; exit 1; }
# report.py comes from /usr/share/roost/apps/report.
roost report main >/dev/null
[ -s main/report/index.html ] || { echo "roost report wrote no index.html"; exit 1; }

# A module from outside the tree, against the installed SDK.
cp -r /usr/share/roost/examples/custom_module plugin
cmake -S plugin -B plugin/build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build plugin/build -j2 >/dev/null
export ROOST_PLUGIN_PATH="$work/plugin/build"
roost sim --schedule plugin/wind_stack.yaml --hours 0.05 --quiet --out wind > wind.txt
roost log info wind > wind_info.txt
grep -q 'plugin (stack): wind 1.0.0' wind_info.txt || { echo "log does not name the plugin"; exit 1; }
roost replay wind > wind_replay.txt
grep -q '^bit-exact' wind_replay.txt || { echo "plugin flight not bit-exact on replay"; cat wind_replay.txt; exit 1; }
echo "package_test: ok (installed, flew the main job and the plugin example from $work, purged)"
