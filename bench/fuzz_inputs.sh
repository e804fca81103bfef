#!/usr/bin/env bash
# The hostile-input fuzz at a larger count: the loader (in process) and the command line (the
# binary, one run per input). Same seeds and mutations as the test suite's ScenarioFuzzTest and
# CliFuzzTest, COUNT inputs per scenario for the loader and COUNT runs for the command line.
#   bench/fuzz_inputs.sh [COUNT] [BUILD_DIR]      (default 2000, build-rel)
set -euo pipefail
count="${1:-2000}"
build="${2:-build-rel}"
for t in skyprune_sim_tests skyprune_scenario_tests; do
  [[ -x "$build/tests/$t" ]] || { echo "fuzz_inputs: $build/tests/$t not built" >&2; exit 2; }
done
echo "loader: $((count * 4)) inputs"
SKYPRUNE_FUZZ_COUNT="$count" "$build/tests/skyprune_sim_tests" --gtest_filter='ScenarioFuzzTest.Hostile*' --gtest_brief=1
echo "command line: $count runs"
SKYPRUNE_FUZZ_COUNT="$count" "$build/tests/skyprune_scenario_tests" --gtest_filter='CliFuzzTest.HostileRuns*' --gtest_brief=1
