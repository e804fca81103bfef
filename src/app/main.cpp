// skyprune: the command line (docs/reference.md, "The command line").
//
// Exit codes: 0 ok; 1 a check failed or the run ended badly; 2 bad input (usage, scenario, asset,
// controller plugin, video options).
#include "assets/mesh.h"
#include "common/version.h"
#include "sim/config_io.h"
#include "app/check_command.h"
#include "app/process_pool.h"
#include "app/supervisor.h"
#include "app/sweep_command.h"
#include "replay/replay.h"
#include "sim/controller_plugin.h"
#include "sim/run_folder_lock.h"
#include "sim/simulation.h"
#include "sim/video_recorder.h"

#include <CLI/CLI.hpp>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <iterator>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace {

using namespace skyprune;

/// A command-line value that does not parse (exit 2); the message names the option.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A message about the command line with every word (a run of non-blanks, such as a value echoed)
/// cut to 80 characters as sim::clipText cuts it, so that a 5000-digit value does not come back
/// whole; the rest of the message is kept as it is.
std::string clipWords(const std::string& message) {
  std::string out;
  std::size_t i = 0;
  while (i < message.size()) {
    const std::size_t end = std::min(message.find_first_of(" \t\n", i), message.size());
    const std::string word = message.substr(i, end - i);
    out += word.size() > 80 ? sim::clipText(word, 80) : word;
    if (end < message.size()) out += message[end];
    i = end + 1;
  }
  return out;
}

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

// ---------------------------------------------------------------- the options of each command

/// What `skyprune run` was given.
struct RunArgs {
  std::string scenario_path, out_dir;
  std::vector<std::string> sets;
  bool no_progress = false;
  std::string video, camera, size, quality, frames_dir, preset;
  int fps = 0;
  int crf = -1;  ///< -1: the default
  CLI::Option* video_opt = nullptr;  ///< counts whether --video was given (with or without a file)
  CLI::Option* fps_opt = nullptr;    ///< whether --fps was given (0 is a value to refuse, not "none")
  CLI::Option* crf_opt = nullptr;    ///< whether --crf was given
};

struct SweepArgs {
  app::SweepOptions options;
  std::string shard;
};

struct MergeArgs {
  std::vector<std::string> dirs;
  std::string out;
};

struct ViewArgs {
  std::string run_dir;
  bool gltf = false;
};

/// An output folder given on the command line: "" names none (bad input, exit 2).
const CLI::Validator nonEmptyPath(
    [](const std::string& v) { return v.empty() ? std::string("expected a folder path, got \"\"") : std::string(); },
    "PATH");

/// A file the command will write (JUnit): a path in a folder that exists and can be written.
const CLI::Validator writableFilePath(
    [](const std::string& v) {
      if (v.empty()) return std::string("expected a file path, got \"\"");
      const std::filesystem::path p(v);
      std::error_code ec;
      if (std::filesystem::is_directory(p, ec)) return std::string("expected a file path, got a folder");
      const std::filesystem::path dir = p.has_parent_path() ? p.parent_path() : std::filesystem::path(".");
      if (!std::filesystem::is_directory(dir, ec)) return std::string("its folder does not exist");
      if (access(dir.c_str(), W_OK) != 0) return std::string("its folder cannot be written");
      return std::string();
    },
    "FILE");

CLI::App* addRunCommand(CLI::App& app, RunArgs& a) {
  CLI::App* run = app.add_subcommand("run", "run one scenario headless and write its output folder");
  run->add_option("scenario", a.scenario_path, "scenario YAML file")->required();
  run->add_option("--out", a.out_dir, "output folder (default: out/<scenario name>)")->check(nonEmptyPath);
  run->add_option("--set", a.sets, "override a scenario key, e.g. --set controller.type=mpc")->take_all();
  run->add_flag("--no-progress", a.no_progress, "no progress bar");
  a.video_opt = run->add_option("--video", a.video, "write an H.264 MP4 (default: OUT/video.mp4)")->expected(0, 1);
  run->add_option("--camera", a.camera, "camera for --video: cut (default: three-quarter view of saw, cut and airframe), chase, side, saw, composite");
  run->add_option("--size", a.size, "video size WxH (default 1280x720)");
  a.fps_opt = run->add_option("--fps", a.fps, "video frame rate, exact in the file (default 30)");
  a.crf_opt = run->add_option("--crf", a.crf, "H.264 constant rate factor for --video, 0 (lossless) to 51 (default 23)");
  run->add_option("--preset", a.preset,
                  "x264 speed preset for --video: superfast, veryfast (default), faster, fast, medium, slow, slower");
  run->add_option("--quality", a.quality,
                  "video quality: full (default: 4x multisampling, sun shadows) or preview (neither; about twice as fast "
                  "on a CPU renderer)");
  run->add_option("--frames", a.frames_dir, "also write every video frame as PNG into this folder");
  return run;
}

CLI::App* addCheckCommand(CLI::App& app, app::CheckOptions& o) {
  CLI::App* check = app.add_subcommand("check", "run scenarios, evaluate their checks, print one table");
  check->add_option("scenarios", o.scenarios, "scenario YAML files")->required();
  check->add_option("-j,--jobs", o.jobs, "scenarios run at once (processes)")->check(CLI::Range(1, 256));
  check->add_option("--junit", o.junit_file, "write JUnit XML here (also when some scenario is bad input)")
      ->check(writableFilePath);
  check->add_option("--out", o.out_dir, "run folders go here (default out/check)")->check(nonEmptyPath);
  check->add_option("--set", o.sets, "override a key in every scenario")->take_all();
  check->add_option("--video-on-fail", o.video_on_fail_dir, "keep a video of each failing scenario here");
  check->add_option("--timeout", o.timeout_s, "wall seconds a scenario's run may take before it is stopped (default: none)")
      ->check(CLI::Range(0.001, 1e7));
  return check;
}

CLI::App* addSweepCommand(CLI::App& app, SweepArgs& a) {
  CLI::App* sweep = app.add_subcommand("sweep", "run a grid / Monte Carlo sweep over scenario keys");
  sweep->add_option("sweep", a.options.sweep_file, "sweep YAML file")->required();
  sweep->add_option("-j,--jobs", a.options.jobs, "runs at once (processes)")->check(CLI::Range(1, 256));
  sweep->add_option("--shard", a.shard, "run only slice I of N (I from 1), e.g. --shard 2/4");
  sweep->add_option("--out", a.options.out_dir, "output folder (default out/sweep/<sweep name>)")->check(nonEmptyPath);
  sweep->add_flag("--resume", a.options.resume, "keep finished runs, run only what is missing");
  sweep->add_flag("--yes", a.options.yes, "run a sweep of more than 10000 runs (its disk estimate is printed)");
  sweep->add_option("--timeout", a.options.timeout_s, "wall seconds one run may take before it is stopped (default: none)")
      ->check(CLI::Range(0.001, 1e7));
  return sweep;
}

CLI::App* addMergeCommand(CLI::App& app, MergeArgs& a) {
  CLI::App* merge = app.add_subcommand("merge", "join the results of a sweep's shards");
  merge->add_option("dirs", a.dirs, "shard output folders")->required();
  merge->add_option("--out", a.out, "merged output folder (default out/sweep/merged)");
  return merge;
}

CLI::App* addViewCommand(CLI::App& app, ViewArgs& a) {
  CLI::App* view = app.add_subcommand("view", "write a run folder's replay: RUN_DIR/replay.html (one self-contained page)");
  view->add_option("run_dir", a.run_dir, "a run folder (skyprune run --out)")->required()->check(nonEmptyPath);
  view->add_flag("--gltf", a.gltf, "also write RUN_DIR/replay.glb (glTF 2.0, animated)");
  return view;
}

/// The video options of `run` (none without --video or --frames). Throws UsageError.
std::optional<sim::VideoOptions> videoOptions(const RunArgs& a) {
  if (a.video_opt->count() == 0 && a.frames_dir.empty()) {
    if (!a.camera.empty() || !a.size.empty() || a.fps_opt->count() > 0 || !a.quality.empty() || a.crf_opt->count() > 0 ||
        !a.preset.empty()) {
      throw UsageError("--camera, --size, --fps, --quality, --crf and --preset go with --video or --frames");
    }
    return std::nullopt;
  }
  sim::VideoOptions vo;
  vo.file = a.video;
  vo.frames_dir = a.frames_dir;
  if (!a.camera.empty()) vo.camera = a.camera;
  if (!a.quality.empty()) {
    if (a.quality != "full" && a.quality != "preview") {
      throw UsageError("--quality " + a.quality + ": expected full or preview");
    }
    vo.quality = a.quality;
  }
  if (a.fps_opt->count() > 0) {
    if (a.fps < 1 || a.fps > 240) throw UsageError("--fps " + std::to_string(a.fps) + ": expected 1 to 240");
    vo.fps = a.fps;
  }
  if (a.crf_opt->count() > 0) {
    if (a.crf < 0 || a.crf > 51) throw UsageError("--crf " + std::to_string(a.crf) + ": expected 0 to 51");
    vo.crf = a.crf;
  }
  if (!a.preset.empty()) {
    static const char* const kPresets[] = {"superfast", "veryfast", "faster", "fast",
                                           "medium",    "slow",     "slower", "veryslow"};
    if (std::find(std::begin(kPresets), std::end(kPresets), a.preset) == std::end(kPresets)) {
      throw UsageError("--preset " + a.preset + ": expected superfast, veryfast, faster, fast, medium, slow, slower or veryslow");
    }
    vo.preset = a.preset;
  }
  if (!a.size.empty()) {
    int w = 0, h = 0;
    char x = 0;
    std::istringstream ss(a.size);
    if (!(ss >> w >> x >> h) || x != 'x' || ss.peek() != std::char_traits<char>::eof() || w < 64 || h < 64 || w > 7680 || h > 4320 || w % 2 || h % 2) {
      throw UsageError("--size " + a.size + ": expected WxH, even, 64..7680 x 64..4320 (e.g. 1280x720)");
    }
    vo.width = w;
    vo.height = h;
  }
  vo.mp4 = a.video_opt->count() > 0;
  return vo;
}

/// --shard I/N into the sweep's options (none: the one and only shard). Throws UsageError.
void parseShard(const std::string& shard, app::SweepOptions& o) {
  if (shard.empty()) {
    o.shard_index = 1;
    return;
  }
  int i = 0, n = 0;
  char slash = 0;
  std::istringstream ss(shard);
  if (!(ss >> i >> slash >> n) || slash != '/' || ss.peek() != std::char_traits<char>::eof() || n < 1 || i < 1 ||
      i > n) {
    throw UsageError("--shard " + shard + ": expected I/N with 1 <= I <= N (e.g. 2/4)");
  }
  o.shard_index = i;
  o.shard_count = n;
}

// ---------------------------------------------------------------- skyprune run

sim::RunOptions runOptions(const std::filesystem::path& out, std::optional<sim::VideoOptions> video) {
  sim::RunOptions options;
  options.out_dir = out;
  if (video) {
    if (video->mp4 && video->file.empty()) video->file = out / "video.mp4";
    if (!video->mp4) video->file.clear();
    options.video = video;
  }
  return options;
}

/// Reports a run that threw and returns its exit code: 2 for bad input that shows only as the run
/// starts (a scenario key, a mesh, a controller plugin, the video options), 1 for anything else (a
/// numerical or internal failure, output I/O).
int reportRunFailure(const std::exception& e) {
  if (dynamic_cast<const sim::VideoError*>(&e) != nullptr) {
    std::cerr << "skyprune: video: " << e.what() << "\n";
    return 2;
  }
  if (dynamic_cast<const sim::FolderInUseError*>(&e) != nullptr) {
    std::cerr << "skyprune: " << e.what() << "\n";
    return 1;
  }
  const bool bad_input = dynamic_cast<const sim::ConfigError*>(&e) != nullptr ||
                         dynamic_cast<const assets::AssetError*>(&e) != nullptr ||
                         dynamic_cast<const sim::PluginError*>(&e) != nullptr;
  std::cerr << "skyprune: " << (bad_input ? "" : "run failed: ") << e.what() << "\n";
  return bad_input ? 2 : 1;
}

void printRunReport(const sim::Scenario& scenario, const std::filesystem::path& out, const sim::RunOptions& options,
                    const sim::RunResult& result) {
  const sim::AttitudeStats& a = result.attitude;
  std::printf("%s: %s after %.3f s; rms attitude error roll %.3f deg, pitch %.3f deg, yaw %.3f deg\n",
              scenario.name.c_str(), sim::toString(result.exit_status), result.sim_time_s, a.rms_roll_error_deg,
              a.rms_pitch_error_deg, a.rms_yaw_error_deg);
  for (const auto& c : result.summary["checks"]) {
    std::printf("  check %-26s %s  value %s  limit %s\n", c["name"].get<std::string>().c_str(),
                c["passed"].get<bool>() ? "pass" : "FAIL", c["value"].dump().c_str(), c["limit"].dump().c_str());
  }
  std::printf("outputs: %s/{telemetry.csv, summary.json, scenario.yaml, poses.bin%s}\n", out.string().c_str(),
              scenario.mission.type == "cut" ? ", meshes/" : "");
  if (options.video) {
    std::printf("video: %s (%d frames, %dx%d, rendered on %s)\n", options.video->file.string().c_str(),
                result.video_frames, options.video->width, options.video->height, result.render_device.c_str());
  }
  std::printf("real-time factor: %.1fx (%.3f s simulated in %.3f s wall)\n", result.real_time_factor,
              result.sim_time_s, result.wall_time_s);
}

int runCommand(const RunArgs& a, std::optional<sim::VideoOptions> video) {
  sim::Scenario scenario;
  try {
    scenario = sim::loadScenario(a.scenario_path, a.sets);
  } catch (const sim::ConfigError& e) {
    std::cerr << "skyprune: " << e.what() << "\n";
    return 2;
  }
  if (a.out_dir.empty() && (scenario.name.empty() || scenario.name == "." || scenario.name == ".." ||
                            scenario.name.find_first_of("/\\") != std::string::npos || scenario.name.size() > 200)) {
    std::cerr << "skyprune: " << sim::clipText(a.scenario_path) << ": key 'name': '" << sim::clipText(scenario.name)
              << "' cannot name the default output folder out/<name>; give --out DIR\n";
    return 2;
  }
  const std::filesystem::path out =
      a.out_dir.empty() ? std::filesystem::path("out") / scenario.name : std::filesystem::path(a.out_dir);
  sim::RunOptions options = runOptions(out, std::move(video));
  ProgressBar bar(scenario.duration_s);
  if (!a.no_progress && isatty(STDERR_FILENO)) options.progress = [&bar](double f) { bar(f); };
  std::cerr << "skyprune: running " << scenario.name << " (" << nameOf(sim::kControllerTypeNames, scenario.controller.type) << ", "
            << scenario.duration_s << " s at " << scenario.physics.rate_hz << " Hz)\n";
  // The simulation runs in a child process this one supervises (app/supervisor.h).
  const auto run = [&]() -> int {
    sim::RunOptions held = options;
    held.folder_held = true;
    sim::RunResult result;
    try {
      result = sim::runScenario(scenario, held);
    } catch (const std::exception& e) {
      return reportRunFailure(e);
    }
    printRunReport(scenario, out, options, result);
    return result.checks_passed ? 0 : 1;
  };
  try {
    return app::superviseRun(scenario, out, run);
  } catch (const std::exception& e) {
    return reportRunFailure(e);
  }
}

// ---------------------------------------------------------------- skyprune view

int viewCommand(const ViewArgs& a) {
  const std::filesystem::path dir(a.run_dir);
  replay::RunFolder run;
  try {
    run = replay::readRunFolder(dir);
  } catch (const replay::ReplayInputError& e) {
    std::cerr << "skyprune: view: " << e.what() << "\n";
    return 2;
  }
  for (const auto& [name, mesh] : run.meshes) {
    if (!mesh.found) {
      std::cerr << "skyprune: view: warning: mesh " << sim::clipText(name) << " cannot be read (" << mesh.problem
                << "); the page draws a stand-in box there\n";
    }
  }
  try {
    replay::writeReplayPage(run, dir / "replay.html");
    std::printf("replay: %s (open it in a browser; no network needed)\n", (dir / "replay.html").string().c_str());
    if (a.gltf) {
      replay::writeReplayGlb(run, dir / "replay.glb");
      std::printf("glTF: %s\n", (dir / "replay.glb").string().c_str());
    }
  } catch (const std::exception& e) {
    std::cerr << "skyprune: view: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

// ---------------------------------------------------------------- skyprune check, sweep

// Bad input is reported (exit 2) by the commands themselves, before anything runs; what escapes
// them is a failure of their own (a process that cannot start, a file that cannot be written): 1.

int runCheck(app::CheckOptions o) {
  o.self_exe = std::filesystem::read_symlink("/proc/self/exe").string();
  try {
    return app::checkCommand(o);
  } catch (const app::StoppedError& e) {
    std::cerr << "skyprune: check: stopped; its runs were stopped too\n";
    return 128 + e.signal;
  } catch (const std::exception& e) {
    std::cerr << "skyprune: check: " << e.what() << "\n";
    return 1;
  }
}

int dispatch(int argc, char** argv);

int runSweep(SweepArgs a) {
  parseShard(a.shard, a.options);
  a.options.self_exe = std::filesystem::read_symlink("/proc/self/exe").string();
  // Each run a fork of this process, as `skyprune ARGS...` would run it: the meshes the sweep
  // loaded to validate its runs are loaded already.
  a.options.run_in_child = [](const std::vector<std::string>& args) {
    std::vector<std::string> words = {"skyprune"};
    words.insert(words.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& w : words) argv.push_back(w.data());
    argv.push_back(nullptr);
    return dispatch(static_cast<int>(words.size()), argv.data());
  };
  try {
    return app::sweepCommand(a.options);
  } catch (const app::StoppedError& e) {
    std::cerr << "skyprune: sweep: stopped; its runs were stopped too (--resume goes on from here)\n";
    return 128 + e.signal;
  } catch (const std::exception& e) {
    std::cerr << "skyprune: sweep: " << e.what() << "\n";
    return 1;
  }
}

/// The command line's command: what main runs, and what a sweep's forked run runs.
int dispatch(int argc, char** argv) {
  CLI::App app{"skyprune: simulator and flight-control stack of an aerial tree-pruning robot"};
  app.require_subcommand(1);
  // (CLI11 handles --version before the subcommand requirement, as it does --help: exit 0.)
  app.set_version_flag("--version", versionLine(), "print the version and the git commit of this build, then exit");
  RunArgs run_args;
  app::CheckOptions check_options;
  SweepArgs sweep_args;
  MergeArgs merge_args;
  CLI::App* run = addRunCommand(app, run_args);
  CLI::App* check = addCheckCommand(app, check_options);
  CLI::App* sweep = addSweepCommand(app, sweep_args);
  CLI::App* merge = addMergeCommand(app, merge_args);
  ViewArgs view_args;
  CLI::App* view = addViewCommand(app, view_args);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::ostringstream err;
    app.exit(e, std::cout, err);
    std::cerr << clipWords(err.str());
    return 2;
  }
  try {
    if (run->parsed()) return runCommand(run_args, videoOptions(run_args));
    if (sweep->parsed()) return runSweep(sweep_args);
    if (merge->parsed()) return app::mergeCommand(merge_args.dirs, merge_args.out);
    if (check->parsed()) return runCheck(check_options);
    if (view->parsed()) return viewCommand(view_args);
  } catch (const UsageError& e) {
    std::cerr << "skyprune: " << clipWords(e.what()) << "\n";
    return 2;
  }
  return 2;
}

}  // namespace

int main(int argc, char** argv) { return dispatch(argc, argv); }
