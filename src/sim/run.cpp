// runScenario: a Simulation with the observers of a command-line run, and the output folder.
#include "sim/config_io.h"
#include "sim/observers.h"
#include "sim/poses.h"
#include "sim/simulation.h"
#include "sim/run_folder_lock.h"
#include "sim/run_watch.h"
#include "sim/summary.h"

#include <chrono>
#include <fstream>
#include <iterator>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>

#include <unistd.h>

namespace skyprune::sim {

void writeFileAtomic(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw std::runtime_error(tmp.string() + ": cannot open for writing");
    out << text;
    out.flush();
    if (!out) throw std::runtime_error(tmp.string() + ": write failed");
  }
  std::filesystem::rename(tmp, path);
}

namespace {

/// Physics ticks between two samples of a rate (at least one).
std::int64_t ticksPer(double physics_rate_hz, double rate_hz) {
  return std::max<std::int64_t>(1, std::llround(physics_rate_hz / rate_hz));
}

}  // namespace

/// What a run writes into its output folder: an earlier run's copies are removed before a new run
/// writes, and the new run's own when it fails. Anything else in the folder is the user's and stays.
constexpr const char* kRunOutputs[] = {"telemetry.csv", "summary.json", "scenario.yaml", "video.mp4", "meshes",
                                       "plots",         "frames",       "poses.bin",     "replay.html", "replay.glb"};

void removeRunOutputs(const std::filesystem::path& out) {
  std::error_code ignored;
  for (const char* name : kRunOutputs) {
    std::filesystem::remove_all(out / name, ignored);
    std::filesystem::remove(out / (std::string(name) + ".tmp"), ignored);
  }
  std::filesystem::remove(out / "video.mp4.tmp.mp4", ignored);  // the video writer's own temporary name
}

void removeFolderIfMadeAndEmpty(const std::filesystem::path& out, bool created) {
  std::error_code ignored;
  if (created && std::filesystem::is_empty(out, ignored)) std::filesystem::remove(out, ignored);
}

/// Makes `out` ready for a run: created and writable. Returns whether it was created now. Throws
/// ConfigError (bad input: the run has not started) naming the folder.
bool prepareOutputFolder(const std::filesystem::path& out) {
  const std::string where = "output folder '" + clipText(out.string()) + "'";
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(out, ec);
  if (st.type() != std::filesystem::file_type::not_found && ec) {
    throw ConfigError(where + ": cannot use it (" + ec.message() + ")");
  }
  bool created = false;
  if (st.type() == std::filesystem::file_type::not_found) {
    created = std::filesystem::create_directories(out, ec);
    if (ec) throw ConfigError(where + ": cannot create it (" + ec.message() + ")");
  } else if (st.type() != std::filesystem::file_type::directory) {
    throw ConfigError(where + ": exists and is not a folder");
  }
  // Writable: a probe file made and removed (permission bits alone miss read-only mounts).
  const std::filesystem::path probe = out / (".skyprune-write-probe-" + std::to_string(::getpid()));
  {
    std::ofstream f(probe, std::ios::binary);
    f << "probe";
    f.flush();
    if (!f) {
      std::filesystem::remove(probe, ec);
      if (created) std::filesystem::remove(out, ec);
      throw ConfigError(where + ": not writable");
    }
  }
  std::filesystem::remove(probe, ec);
  return created;
}

namespace {

RunResult runLocked(Simulation& sim, const RunOptions& options, std::chrono::steady_clock::time_point wall_start);

}  // namespace

RunResult runScenario(const Scenario& sc, const RunOptions& options) {
  const auto wall_start = std::chrono::steady_clock::now();
  if (options.out_dir.empty()) {
    Simulation sim(sc, {std::filesystem::path(), nullptr});
    return runSimulation(sim, options, wall_start);
  }
  const bool created = prepareOutputFolder(options.out_dir);
  // The folder is this run's from here: only now may an earlier run's outputs go.
  std::optional<RunFolderLock> lock;
  if (!options.folder_held) lock.emplace(options.out_dir);
  removeRunOutputs(options.out_dir);
  try {
    Simulation sim(sc, {options.out_dir / "meshes", nullptr});
    return runLocked(sim, options, wall_start);
  } catch (...) {
    // Nothing half-written stays: the run's files go, and the folder when this run made it.
    removeRunOutputs(options.out_dir);
    if (lock) lock->release();
    removeFolderIfMadeAndEmpty(options.out_dir, created);
    throw;
  }
}

RunResult runSimulation(Simulation& sim, const RunOptions& options, std::chrono::steady_clock::time_point wall_start) {
  if (options.out_dir.empty()) return runLocked(sim, options, wall_start);
  std::filesystem::create_directories(options.out_dir);
  RunFolderLock lock(options.out_dir);
  return runLocked(sim, options, wall_start);
}

namespace {

RunResult runLocked(Simulation& sim, const RunOptions& options, std::chrono::steady_clock::time_point wall_start) {
  const Scenario& sc = sim.scenario();
  RunResult result;

  MetricsObserver metrics;
  sim.addObserver(metrics, sim.controlDivisor());
  std::optional<SampleCallbackObserver> sample_callback;
  if (options.on_sample) sim.addObserver(sample_callback.emplace(options.on_sample), sim.controlDivisor());

  std::unique_ptr<TelemetryWriter> telemetry;
  std::optional<TelemetryObserver> telemetry_observer;
  std::optional<PosesRecorder> poses;  // poses.bin, written with the telemetry
  if (!options.out_dir.empty()) {
    std::filesystem::create_directories(options.out_dir);
    writeFileAtomic(options.out_dir / "scenario.yaml", emitScenario(sc));
    telemetry = std::make_unique<TelemetryWriter>(options.out_dir / "telemetry.csv", sim.mission().telemetryColumns(),
                                                  sc.robot.rotors.count());
    const std::int64_t every_control_ticks =
        sc.output.telemetry_rate_hz <= 0.0 ? 1 : ticksPer(sc.controller.rate_hz, sc.output.telemetry_rate_hz);
    sim.addObserver(telemetry_observer.emplace(*telemetry), sim.controlDivisor() * every_control_ticks);
    poses.emplace(sim, options.out_dir);
    sim.addObserver(*poses, poses->everyTicks());
  }

  // Video: sim time as video time at exactly the asked rate; the observer looks at every tick for
  // the frame due at the tick nearest k / fps.
  std::optional<VideoObserver> video;
  if (options.video) {
    video.emplace(sim, openVideo(*options.video, options.video->fps), options.video->fps, options.on_frame);
    result.render_device = video->device();
    sim.addObserver(*video, 1);
  }

  const std::int64_t progress_every = std::max<std::int64_t>(1, sim.totalTicks() / 100);
  while (!sim.done()) {
    sim.step();
    if (options.progress && sim.state().tick % progress_every == 0) {
      options.progress(static_cast<double>(sim.state().tick) / static_cast<double>(sim.totalTicks()));
    }
  }
  if (options.progress) options.progress(1.0);

  const SimulationState& st = sim.state();
  result.controller_law = sim.flightStack().law().name();
  result.exit_status = st.exit_status;
  result.exit_reason = st.exit_reason;
  result.sim_time_s = static_cast<double>(st.tick) * sim.dt_s();
  metrics.finish(sim, result);
  if (telemetry) telemetry->close();
  if (poses) {
    poses->onSample(sim);  // the final state, when the run's end falls on a frame
    poses->write(options.out_dir / "poses.bin");
  }
  if (video) result.video_frames = video->close();

  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  result.real_time_factor = result.wall_time_s > 0.0 ? result.sim_time_s / result.wall_time_s : 0.0;
  result.summary = buildSummary(sc, result);
  sim.mission().addSummary(result.summary, result);
  result.checks_passed = result.summary["passed"].get<bool>();
  if (!options.out_dir.empty()) {
    writeFileAtomic(options.out_dir / "summary.json", result.summary.dump(2) + "\n");
    if (RunWatch* watch = runWatch()) watch->summary_written.store(1, std::memory_order_release);
  }
  return result;
}

/// A file cut back to its last newline (a row the writer had not finished goes).
void truncateToLastRow(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t end = text.rfind('\n');
  std::filesystem::resize_file(path, end == std::string::npos ? 0 : end + 1);
}

}  // namespace

nlohmann::ordered_json finishAbandonedRun(const Scenario& sc, const std::filesystem::path& out, ExitStatus status,
                                          const std::string& reason, double sim_time_s) {
  std::error_code ec;
  const std::filesystem::path telemetry_tmp = out / "telemetry.csv.tmp";
  if (std::filesystem::exists(telemetry_tmp, ec)) {
    truncateToLastRow(telemetry_tmp);
    std::filesystem::rename(telemetry_tmp, out / "telemetry.csv");
  }
  for (const char* partial : {"video.mp4.tmp.mp4", "summary.json.tmp", "scenario.yaml.tmp", "poses.bin.tmp"}) {
    std::filesystem::remove(out / partial, ec);
  }
  if (!std::filesystem::exists(out / "scenario.yaml", ec)) writeFileAtomic(out / "scenario.yaml", emitScenario(sc));
  RunResult r;
  r.controller_law = nameOf(kControllerTypeNames, sc.controller.type);
  r.exit_status = status;
  r.exit_reason = reason;
  r.sim_time_s = sim_time_s;
  nlohmann::ordered_json summary = buildSummary(sc, r);
  // Nothing was measured by this process: the statistics are unknown, not zero.
  for (const char* section : {"attitude", "eso", "position"}) {
    if (!summary.contains(section)) continue;
    for (auto& [key, value] : summary[section].items()) {
      if (value.is_number()) value = nullptr;
    }
  }
  summary["wall_time_s"] = nullptr;
  summary["real_time_factor"] = nullptr;
  summary["process_failure"] = reason;  // only in such a summary: the run's process itself failed
  writeFileAtomic(out / "summary.json", summary.dump(2) + "\n");
  return summary;
}

}  // namespace skyprune::sim
