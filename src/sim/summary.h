// summary.json: the run's outcome in the fields of the output contract, and the scenario's checks.
#pragma once

#include "sim/config.h"

#include <nlohmann/json.hpp>

namespace skyprune::sim {

struct RunResult;
struct TargetReport;

/// Builds the summary and evaluates the scenario's `checks:` block on it.
nlohmann::ordered_json buildSummary(const Scenario& scenario, const RunResult& result);

/// What became of a job's target, as summary.job.targets[].result and .failure give it: cut, failed
/// (the cut's failure), skipped (no_route, battery_reserve) or not_attempted.
std::pair<std::string, nlohmann::ordered_json> jobTargetOutcome(const TargetReport& t, const RunResult& r);

/// A number as the summary writes it (rounded to what the model resolves).
double tidyNumber(double x);

}  // namespace skyprune::sim
