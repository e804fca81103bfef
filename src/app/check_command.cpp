#include "app/check_command.h"

#include "sim/config_io.h"

#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

extern char** environ;

namespace skyprune::app {

namespace {

struct Job {
  std::string scenario;   ///< path as given
  std::string name;       ///< scenario name
  std::filesystem::path out;
  pid_t pid = -1;
  int status = -1;
  double wall_s = 0.0;
};

std::string xmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

pid_t spawnRun(const CheckOptions& o, const Job& job) {
  std::vector<std::string> args = {o.self_exe, "run", job.scenario, "--out", job.out.string(), "--no-progress"};
  for (const std::string& s : o.sets) {
    args.push_back("--set");
    args.push_back(s);
  }
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  const std::string log = (job.out / "run.log").string();
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, o.self_exe.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error("cannot start " + o.self_exe + ": " + std::strerror(rc));
  return pid;
}

}  // namespace

int checkCommand(const CheckOptions& o) {
  // Everything is validated before anything runs: bad input is exit 2 with nothing written.
  std::vector<Job> jobs;
  std::map<std::string, int> names;
  for (const std::string& path : o.scenarios) {
    try {
      const sim::Scenario s = sim::loadScenario(path, o.sets);
      Job j;
      j.scenario = path;
      j.name = s.name;
      const int n = names[s.name]++;
      j.out = std::filesystem::path(o.out_dir) / (n == 0 ? s.name : s.name + "_" + std::to_string(n));
      jobs.push_back(j);
    } catch (const sim::ConfigError& e) {
      std::cerr << "skyprune: " << e.what() << "\n";
      return 2;
    }
  }
  if (jobs.empty()) {
    std::cerr << "skyprune: check: no scenario given\n";
    return 2;
  }

  // ---- run, at most `jobs` at a time
  const bool tty = isatty(STDERR_FILENO) != 0;
  std::size_t next = 0, done = 0, running = 0;
  std::map<pid_t, std::size_t> by_pid;
  std::vector<std::chrono::steady_clock::time_point> started(jobs.size());
  while (done < jobs.size()) {
    while (running < static_cast<std::size_t>(std::max(1, o.jobs)) && next < jobs.size()) {
      std::filesystem::create_directories(jobs[next].out);
      jobs[next].pid = spawnRun(o, jobs[next]);
      started[next] = std::chrono::steady_clock::now();
      by_pid[jobs[next].pid] = next;
      ++next;
      ++running;
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) break;
    const auto it = by_pid.find(pid);
    if (it == by_pid.end()) continue;
    Job& j = jobs[it->second];
    j.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    j.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started[it->second]).count();
    --running;
    ++done;
    if (tty) std::fprintf(stderr, "\r  check: %zu / %zu scenarios run", done, jobs.size());
  }
  if (tty) std::fprintf(stderr, "\n");

  // ---- one table, in the order given
  int passed = 0, failed = 0;
  std::ostringstream junit;
  std::ostringstream cases;
  std::printf("%-28s %-26s %-8s %-16s %s\n", "scenario", "check", "result", "value", "limit");
  for (const Job& j : jobs) {
    nlohmann::json summary;
    std::ifstream in(j.out / "summary.json");
    bool ok = j.status == 0 || j.status == 1;
    if (ok && in) {
      try {
        in >> summary;
      } catch (const std::exception&) {
        ok = false;
      }
    } else {
      ok = false;
    }
    std::string failures;
    int n_checks = 0;
    if (!ok) {
      std::printf("%-28s %-26s %-8s %-16s %s\n", j.name.c_str(), "(run)", "ERROR", std::to_string(j.status).c_str(),
                  (j.out / "run.log").c_str());
      failures += "run ended with status " + std::to_string(j.status) + " (see " + (j.out / "run.log").string() + ")\n";
    } else {
      for (const auto& c : summary["checks"]) {
        ++n_checks;
        const bool pass = c["passed"].get<bool>();
        std::printf("%-28s %-26s %-8s %-16s %s\n", j.name.c_str(), c["name"].get<std::string>().c_str(),
                    pass ? "pass" : "FAIL", c["value"].dump().c_str(), c["limit"].dump().c_str());
        if (!pass) failures += c["name"].get<std::string>() + ": value " + c["value"].dump() + ", limit " + c["limit"].dump() + "\n";
      }
      if (summary["exit_status"] != "completed" && n_checks == 0) {
        failures += "exit_status " + summary["exit_status"].get<std::string>() + "\n";
      }
      if (!summary["passed"].get<bool>() && failures.empty()) failures = "summary.passed is false\n";
    }
    if (failures.empty()) {
      ++passed;
    } else {
      ++failed;
    }
    char time_attr[32];
    std::snprintf(time_attr, sizeof time_attr, "%.3f", j.wall_s);
    cases << "  <testcase classname=\"skyprune.scenarios\" name=\"" << xmlEscape(j.name) << "\" time=\"" << time_attr
          << "\">\n";
    if (!failures.empty()) {
      cases << "    <failure message=\"" << xmlEscape(failures.substr(0, failures.find('\n'))) << "\">"
            << xmlEscape(failures) << "</failure>\n";
    }
    cases << "  </testcase>\n";
  }
  if (!o.junit_file.empty()) {
    junit << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuite name=\"skyprune check\" tests=\"" << jobs.size()
          << "\" failures=\"" << failed << "\" errors=\"0\">\n"
          << cases.str() << "</testsuite>\n";
    const std::string tmp = o.junit_file + ".tmp";
    std::ofstream out(tmp);
    out << junit.str();
    out.close();
    std::filesystem::rename(tmp, o.junit_file);
  }
  std::printf("%d passed, %d failed\n", passed, failed);
  return failed == 0 ? 0 : 1;
}

}  // namespace skyprune::app
