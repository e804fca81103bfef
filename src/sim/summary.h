// summary.json: the run's outcome in the fields of the output contract, and the scenario's checks.
#pragma once

#include "sim/config.h"

#include <nlohmann/json.hpp>

namespace skyprune::sim {

struct RunResult;

/// Builds the summary and evaluates the scenario's `checks:` block on it.
nlohmann::ordered_json buildSummary(const Scenario& scenario, const RunResult& result);

}  // namespace skyprune::sim
