#!/usr/bin/env bash
# The replay page in Debian's headless Chromium (label browser): runs the paper cut, writes its
# replay.html with `skyprune view`, and drives Chromium with puppeteer-core (viewer/package-lock.json)
# through viewer/test/replay_page_test.mjs: no console error, no network request, the blade and the
# branch inside the viewport at the contact, a screenshot in WORK_DIR/replay_contact.png.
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
"$skyprune" run "$root/scenarios/paper_cut_45mm.yaml" --out "$work/paper_cut_45mm" --no-progress >/dev/null
"$skyprune" view "$work/paper_cut_45mm"
# Chromium keeps its profile and crash reports under HOME: a folder of the test's own.
export HOME="$work/home"
mkdir -p "$HOME"
node "$root/viewer/test/replay_page_test.mjs" "$work/paper_cut_45mm/replay.html" "$work/replay_contact.png" /usr/bin/chromium
