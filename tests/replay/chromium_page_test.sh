#!/usr/bin/env bash
# The replay page in Debian's headless Chromium (label browser): runs the paper cut and a job, writes their
# replay.html with `skyprune view`, and drives Chromium with puppeteer-core (viewer/package-lock.json)
# through viewer/test/replay_page_test.mjs: no console error, no network request, the blade and the
# branch inside the viewport at the first contact, screenshots in WORK_DIR/<scenario>_*.png (at the
# contact, mid-cut, a close-up of the kerf, the whole scene at the end).
#   chromium_page_test.sh SKYPRUNE_BINARY WORK_DIR
set -euo pipefail
skyprune="$1"
work="$2"
root="$(cd "$(dirname "$0")/../.." && pwd)"
command -v node >/dev/null || { echo "FAIL: node is missing (scripts/setup installs Debian's nodejs)"; exit 1; }
[ -x /usr/bin/chromium ] || { echo "FAIL: /usr/bin/chromium is missing (scripts/setup installs Debian's chromium)"; exit 1; }
if [ ! -d "$root/viewer/node_modules/puppeteer-core" ]; then
  (cd "$root/viewer" && npm ci --no-audit --no-fund)
fi
rm -rf "$work"
mkdir -p "$work"
# Chromium keeps its profile and crash reports under HOME: a folder of the test's own.
export HOME="$work/home"
mkdir -p "$HOME"
# The paper cut and a pruning job (its power line, three cuts, the flight between them).
for scenario in paper_cut_45mm job_three_branches; do
  "$skyprune" run "$root/scenarios/$scenario.yaml" --out "$work/$scenario" --no-progress >/dev/null
  "$skyprune" view "$work/$scenario"
  node "$root/viewer/test/replay_page_test.mjs" "$work/$scenario/replay.html" "$work/${scenario}_contact.png" /usr/bin/chromium
done
