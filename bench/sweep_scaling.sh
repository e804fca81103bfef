#!/usr/bin/env bash
# Sweep throughput from -j 1 to -j 2 (target: at least 1.9x on a 2-core machine): the envelope
# sweep (42 runs of the paper cut) run REPEAT times at each -j, alternating, best of each.
# The throughput is the sweep's own "runs per second" line: the runs only, not the figure drawn after.
# Usage: bench/sweep_scaling.sh [BUILD_DIR] [REPEAT]   (default build, 2). Exits 0 whatever the ratio.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build}"
repeat="${2:-2}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
best() { sort -g | tail -1; }
for j in 1 2; do : > "$tmp/rate$j"; done
for ((k = 0; k < repeat; ++k)); do
  for j in 1 2; do
    rm -rf "$tmp/out"
    "$build/skyprune" sweep "$root/sweeps/envelope.yaml" -j "$j" --out "$tmp/out" 2> "$tmp/log" > /dev/null
    sed -n 's/.* \([0-9.]*\) runs per second with -j .*/\1/p' "$tmp/log" >> "$tmp/rate$j"
  done
done
r1="$(best < "$tmp/rate1")"
r2="$(best < "$tmp/rate2")"
ratio="$(awk -v a="$r1" -v b="$r2" 'BEGIN { printf "%.2f", b / a }')"
echo "sweep_scaling: runs_per_s_j1=$r1 runs_per_s_j2=$r2 ratio=$ratio (target >= 1.9) cores=$(nproc)"
