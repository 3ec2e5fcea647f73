#!/usr/bin/env bash
# `roost report` as a reader sees it: a short main job, its report, opened in headless Chromium
# (Debian's chromium, installed here when missing: about 290 MB, so CI-only rather than in
# setup.sh), every image loaded, no console error, a screenshot kept beside the report.
#   scripts/report_browser_test.sh ROOST_BINARY [OUT_DIR]
set -euo pipefail
roost="$(realpath "$1")"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${2:-$(mktemp -d)}"
mkdir -p "$out"
if ! command -v chromium >/dev/null 2>&1; then
  SUDO=""; if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  echo "report_browser_test: installing Debian's chromium"
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends chromium >/dev/null
fi
dir="$here/tests/report_browser"
if [ ! -d "$dir/node_modules/puppeteer-core" ] || [ "$dir/package-lock.json" -nt "$dir/node_modules" ]; then
  npm ci --prefix "$dir" --no-audit --no-fund --loglevel=error
fi
cd "$out"
"$roost" sim --hours 0.25 --quiet --out run > sim.txt
"$roost" report run > report.txt
ls run/report
if ls run/report/*.csv >/dev/null 2>&1; then echo "CSV left without --csv"; exit 1; fi
node "$dir/check_report.mjs" run/report/index.html run/report/screenshot.png
echo "report_browser_test: ok ($out/run/report)"
