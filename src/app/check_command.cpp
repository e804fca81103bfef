#include "app/check_command.h"

#include "app/process_pool.h"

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


namespace skyprune::app {

namespace {

struct Job {
  std::string scenario;   ///< path as given
  std::string name;       ///< scenario name
  std::filesystem::path out;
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
  std::vector<ProcessTask> tasks;
  for (const Job& j : jobs) {
    std::filesystem::create_directories(j.out);
    ProcessTask t{{"run", j.scenario, "--out", j.out.string(), "--no-progress"}, j.out / "run.log"};
    for (const std::string& s : o.sets) {
      t.args.push_back("--set");
      t.args.push_back(s);
    }
    tasks.push_back(t);
  }
  std::size_t done = 0;
  runProcesses(o.self_exe, tasks, o.jobs, [&](std::size_t i, int code, double wall_s) {
    jobs[i].status = code;
    jobs[i].wall_s = wall_s;
    ++done;
    if (tty) std::fprintf(stderr, "\r  check: %zu / %zu scenarios run", done, jobs.size());
  });
  if (tty) std::fprintf(stderr, "\n");

  // ---- one table, in the order given
  int passed = 0, failed = 0;
  std::vector<std::size_t> failed_jobs;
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
      failed_jobs.push_back(static_cast<std::size_t>(&j - jobs.data()));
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
  // A video of each failing scenario, for a CI artifact: the same run again, rendered.
  if (!o.video_on_fail_dir.empty() && !failed_jobs.empty()) {
    std::filesystem::create_directories(o.video_on_fail_dir);
    std::vector<ProcessTask> videos;
    for (const std::size_t i : failed_jobs) {
      const Job& j = jobs[i];
      const std::filesystem::path video = std::filesystem::path(o.video_on_fail_dir) / (j.name + ".mp4");
      ProcessTask t{{"run", j.scenario, "--out", (j.out / "video_run").string(), "--no-progress", "--video",
                     video.string(), "--size", "640x360"},
                    j.out / "video_run.log"};
      for (const std::string& s : o.sets) {
        t.args.push_back("--set");
        t.args.push_back(s);
      }
      videos.push_back(t);
    }
    runProcesses(o.self_exe, videos, o.jobs, [&](std::size_t k, int code, double) {
      std::fprintf(stderr, "  video of failing %s: %s\n", jobs[failed_jobs[k]].name.c_str(),
                   code <= 1 ? (std::filesystem::path(o.video_on_fail_dir) / (jobs[failed_jobs[k]].name + ".mp4")).c_str()
                             : "could not be made (see video_run.log)");
    });
  }
  std::printf("%d passed, %d failed\n", passed, failed);
  return failed == 0 ? 0 : 1;
}

}  // namespace skyprune::app
