// Child processes of this binary, at most N at a time: what check and sweep run their scenarios in
// (Bullet's profiler is process-global, so runs do not share a process).
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace skyprune::app {

struct ProcessTask {
  std::vector<std::string> args;   ///< arguments after the executable
  std::filesystem::path log;       ///< stdout and stderr go here
};

/// Runs every task, `jobs` at once; on_done(index, exit code, wall seconds) as each ends (exit code
/// 128 + signal when killed). Throws std::runtime_error when a process cannot be started.
void runProcesses(const std::string& exe, const std::vector<ProcessTask>& tasks, int jobs,
                  const std::function<void(std::size_t, int, double)>& on_done);

}  // namespace skyprune::app
