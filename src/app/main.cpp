// skyprune: the command line (design/architecture.md, "The command line").
//
// Exit codes: 0 ok; 1 a check failed or the run ended badly; 2 bad input (usage, scenario, asset).
#include "physics/mesh_loader.h"
#include "sim/config_io.h"
#include "sim/simulation.h"

#include <CLI/CLI.hpp>

#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

namespace {

using namespace skyprune;

/// A one-line progress bar on stderr, redrawn in place; only on a terminal.
class ProgressBar {
 public:
  explicit ProgressBar(double duration_s) : duration_s_(duration_s) {}
  void operator()(double fraction) {
    const int percent = static_cast<int>(fraction * 100.0);
    if (percent == last_) return;
    last_ = percent;
    constexpr int kWidth = 40;
    const int filled = percent * kWidth / 100;
    std::fprintf(stderr, "\r  [%.*s%*s] %3d %%  t = %.1f / %.1f s", filled, "########################################",
                 kWidth - filled, "", percent, fraction * duration_s_, duration_s_);
    if (percent >= 100) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

 private:
  double duration_s_;
  int last_ = -1;
};

int runCommand(const std::string& scenario_path, const std::string& out_dir, const std::vector<std::string>& sets,
               bool no_progress) {
  sim::Scenario scenario;
  try {
    scenario = sim::loadScenario(scenario_path, sets);
  } catch (const sim::ConfigError& e) {
    std::cerr << "skyprune: " << e.what() << "\n";
    return 2;
  }
  const std::filesystem::path out =
      out_dir.empty() ? std::filesystem::path("out") / scenario.name : std::filesystem::path(out_dir);
  sim::RunOptions options;
  options.out_dir = out;
  ProgressBar bar(scenario.duration_s);
  if (!no_progress && isatty(STDERR_FILENO)) options.progress = [&bar](double f) { bar(f); };
  std::cerr << "skyprune: running " << scenario.name << " (" << scenario.controller.type << ", "
            << scenario.duration_s << " s at " << scenario.physics.rate_hz << " Hz)\n";
  sim::RunResult result;
  try {
    result = sim::runScenario(scenario, options);
  } catch (const physics::AssetError& e) {
    std::cerr << "skyprune: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "skyprune: run failed: " << e.what() << "\n";
    return 1;
  }
  const sim::AttitudeStats& a = result.attitude;
  std::printf("%s: %s after %.3f s; rms attitude error roll %.3f deg, pitch %.3f deg, yaw %.3f deg\n",
              scenario.name.c_str(), result.exit_status.c_str(), result.sim_time_s, a.rms_roll_error_deg,
              a.rms_pitch_error_deg, a.rms_yaw_error_deg);
  for (const auto& c : result.summary["checks"]) {
    std::printf("  check %-26s %s  value %s  limit %s\n", c["name"].get<std::string>().c_str(),
                c["passed"].get<bool>() ? "pass" : "FAIL", c["value"].dump().c_str(), c["limit"].dump().c_str());
  }
  std::printf("outputs: %s/{telemetry.csv, summary.json, scenario.yaml}\n", out.string().c_str());
  std::printf("real-time factor: %.1fx (%.3f s simulated in %.3f s wall)\n", result.real_time_factor,
              result.sim_time_s, result.wall_time_s);
  return result.checks_passed ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"skyprune: simulator and flight-control stack of an aerial tree-pruning robot"};
  app.require_subcommand(1);

  std::string scenario_path, out_dir;
  std::vector<std::string> sets;
  bool no_progress = false;
  std::string video, camera, size;
  int fps = 0;
  CLI::App* run = app.add_subcommand("run", "run one scenario headless and write its output folder");
  run->add_option("scenario", scenario_path, "scenario YAML file")->required();
  run->add_option("--out", out_dir, "output folder (default: out/<scenario name>)");
  run->add_option("--set", sets, "override a scenario key, e.g. --set controller.type=mpc")->take_all();
  run->add_flag("--no-progress", no_progress, "no progress bar");
  auto* video_opt = run->add_option("--video", video, "write an MP4 video (not available in this version)")
                        ->expected(0, 1);
  run->add_option("--camera", camera, "camera for --video");
  run->add_option("--size", size, "video size WxH");
  run->add_option("--fps", fps, "video frame rate");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return e.get_exit_code() == 0 ? app.exit(e) : (app.exit(e), 2);
  }
  if (run->parsed()) {
    if (video_opt->count() > 0 || !camera.empty() || !size.empty() || fps != 0) {
      std::cerr << "skyprune: --video, --camera, --size and --fps need the off-screen renderer, which this "
                   "version does not have yet (see README, \"Not finished\")\n";
      return 2;
    }
    return runCommand(scenario_path, out_dir, sets, no_progress);
  }
  return 2;
}
