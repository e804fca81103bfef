// skyprune: the command line (design/architecture.md, "The command line").
//
// Exit codes: 0 ok; 1 a check failed or the run ended badly; 2 bad input (usage, scenario, asset).
#include "assets/mesh.h"
#include "sim/config_io.h"
#include "app/check_command.h"
#include "app/sweep_command.h"
#include "sim/simulation.h"

#include <CLI/CLI.hpp>

#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <optional>
#include <sstream>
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
               bool no_progress, std::optional<sim::VideoOptions> video) {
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
  if (video) {
    if (video->mp4 && video->file.empty()) video->file = out / "video.mp4";
    if (!video->mp4) video->file.clear();
    options.video = video;
  }
  ProgressBar bar(scenario.duration_s);
  if (!no_progress && isatty(STDERR_FILENO)) options.progress = [&bar](double f) { bar(f); };
  std::cerr << "skyprune: running " << scenario.name << " (" << scenario.controller.type << ", "
            << scenario.duration_s << " s at " << scenario.physics.rate_hz << " Hz)\n";
  sim::RunResult result;
  try {
    result = sim::runScenario(scenario, options);
  } catch (const assets::AssetError& e) {
    std::cerr << "skyprune: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "skyprune: " << e.what() << "\n";
    return 2;
  } catch (const sim::VideoError& e) {
    std::cerr << "skyprune: video: " << e.what() << "\n";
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
  std::printf("outputs: %s/{telemetry.csv, summary.json, scenario.yaml%s}\n", out.string().c_str(),
              scenario.mission.type == "cut" ? ", meshes/" : "");
  if (options.video) {
    std::printf("video: %s (%d frames, %dx%d, rendered on %s)\n", options.video->file.string().c_str(),
                result.video_frames, options.video->width, options.video->height, result.render_device.c_str());
  }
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
  std::string video, camera, size, quality;
  int fps = 0;
  CLI::App* run = app.add_subcommand("run", "run one scenario headless and write its output folder");
  run->add_option("scenario", scenario_path, "scenario YAML file")->required();
  run->add_option("--out", out_dir, "output folder (default: out/<scenario name>)");
  run->add_option("--set", sets, "override a scenario key, e.g. --set controller.type=mpc")->take_all();
  run->add_flag("--no-progress", no_progress, "no progress bar");
  auto* video_opt = run->add_option("--video", video, "write an H.264 MP4 (default: OUT/video.mp4)")->expected(0, 1);
  run->add_option("--camera", camera, "camera for --video: chase (default), side, saw, composite");
  run->add_option("--size", size, "video size WxH (default 1280x720)");
  run->add_option("--fps", fps, "video frame rate (default 30)");
  run->add_option("--quality", quality,
                  "video quality: full (default: 4x multisampling, sun shadows) or preview (neither; about twice as fast "
                  "on a CPU renderer)");
  std::string frames_dir;
  run->add_option("--frames", frames_dir, "also write every video frame as PNG into this folder");

  app::CheckOptions check_options;
  CLI::App* check = app.add_subcommand("check", "run scenarios, evaluate their checks, print one table");
  check->add_option("scenarios", check_options.scenarios, "scenario YAML files")->required();
  check->add_option("-j,--jobs", check_options.jobs, "scenarios run at once (processes)")->check(CLI::Range(1, 256));
  check->add_option("--junit", check_options.junit_file, "write JUnit XML here");
  check->add_option("--out", check_options.out_dir, "run folders go here (default out/check)");
  check->add_option("--set", check_options.sets, "override a key in every scenario")->take_all();
  check->add_option("--video-on-fail", check_options.video_on_fail_dir, "keep a video of each failing scenario here");

  app::SweepOptions sweep_options;
  std::string shard;
  CLI::App* sweep = app.add_subcommand("sweep", "run a grid / Monte Carlo sweep over scenario keys");
  sweep->add_option("sweep", sweep_options.sweep_file, "sweep YAML file")->required();
  sweep->add_option("-j,--jobs", sweep_options.jobs, "runs at once (processes)")->check(CLI::Range(1, 256));
  sweep->add_option("--shard", shard, "run only slice I of N (I from 1), e.g. --shard 2/4");
  sweep->add_option("--out", sweep_options.out_dir, "output folder (default out/sweep/<sweep name>)");
  sweep->add_flag("--resume", sweep_options.resume, "keep finished runs, run only what is missing");
  std::vector<std::string> merge_dirs;
  std::string merge_out;
  CLI::App* merge = app.add_subcommand("merge", "join the results of a sweep's shards");
  merge->add_option("dirs", merge_dirs, "shard output folders")->required();
  merge->add_option("--out", merge_out, "merged output folder (default out/sweep/merged)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return e.get_exit_code() == 0 ? app.exit(e) : (app.exit(e), 2);
  }
  if (run->parsed()) {
    std::optional<sim::VideoOptions> vo;
    if (video_opt->count() > 0 || !frames_dir.empty()) {
      vo.emplace();
      vo->file = video;
      vo->frames_dir = frames_dir;
      if (!camera.empty()) vo->camera = camera;
      if (!quality.empty()) {
        if (quality != "full" && quality != "preview") {
          std::cerr << "skyprune: --quality " << quality << ": expected full or preview\n";
          return 2;
        }
        vo->quality = quality;
      }
      if (fps != 0) {
        if (fps < 1 || fps > 240) {
          std::cerr << "skyprune: --fps " << fps << ": expected 1 to 240\n";
          return 2;
        }
        vo->fps = fps;
      }
      if (!size.empty()) {
        int w = 0, h = 0;
        char x = 0;
        std::istringstream ss(size);
        if (!(ss >> w >> x >> h) || x != 'x' || w < 64 || h < 64 || w > 7680 || h > 4320 || w % 2 || h % 2) {
          std::cerr << "skyprune: --size " << size << ": expected WxH, even, 64..7680 x 64..4320 (e.g. 1280x720)\n";
          return 2;
        }
        vo->width = w;
        vo->height = h;
      }
      vo->mp4 = video_opt->count() > 0;
    } else if (!camera.empty() || !size.empty() || fps != 0 || !quality.empty()) {
      std::cerr << "skyprune: --camera, --size, --fps and --quality go with --video or --frames\n";
      return 2;
    }
    return runCommand(scenario_path, out_dir, sets, no_progress, vo);
  }
  if (sweep->parsed()) {
    if (!shard.empty()) {
      int i = 0, n = 0;
      char slash = 0;
      std::istringstream ss(shard);
      if (!(ss >> i >> slash >> n) || slash != '/' || n < 1 || i < 1 || i > n) {
        std::cerr << "skyprune: --shard " << shard << ": expected I/N with 1 <= I <= N (e.g. 2/4)\n";
        return 2;
      }
      sweep_options.shard_index = i;
      sweep_options.shard_count = n;
    } else {
      sweep_options.shard_index = 1;
    }
    sweep_options.self_exe = std::filesystem::read_symlink("/proc/self/exe").string();
    try {
      return app::sweepCommand(sweep_options);
    } catch (const std::exception& e) {
      std::cerr << "skyprune: sweep: " << e.what() << "\n";
      return 2;
    }
  }
  if (merge->parsed()) return app::mergeCommand(merge_dirs, merge_out);
  if (check->parsed()) {
    check_options.self_exe = std::filesystem::read_symlink("/proc/self/exe").string();
    try {
      return app::checkCommand(check_options);
    } catch (const std::exception& e) {
      std::cerr << "skyprune: check: " << e.what() << "\n";
      return 2;
    }
  }
  return 2;
}
