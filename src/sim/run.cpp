// runScenario: a Simulation with the observers of a command-line run, and the output folder.
#include "sim/config_io.h"
#include "sim/observers.h"
#include "sim/simulation.h"
#include "sim/summary.h"

#include <chrono>
#include <fstream>
#include <stdexcept>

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

RunResult runScenario(const Scenario& sc, const RunOptions& options) {
  const auto wall_start = std::chrono::steady_clock::now();
  Simulation sim(sc, {options.out_dir.empty() ? std::filesystem::path() : options.out_dir / "meshes", nullptr});
  return runSimulation(sim, options, wall_start);
}

RunResult runSimulation(Simulation& sim, const RunOptions& options, std::chrono::steady_clock::time_point wall_start) {
  const Scenario& sc = sim.scenario();
  RunResult result;

  MetricsObserver metrics;
  sim.addObserver(metrics, sim.controlDivisor());
  std::optional<SampleCallbackObserver> sample_callback;
  if (options.on_sample) sim.addObserver(sample_callback.emplace(options.on_sample), sim.controlDivisor());

  std::unique_ptr<TelemetryWriter> telemetry;
  std::optional<TelemetryObserver> telemetry_observer;
  if (!options.out_dir.empty()) {
    std::filesystem::create_directories(options.out_dir);
    writeFileAtomic(options.out_dir / "scenario.yaml", emitScenario(sc));
    telemetry = std::make_unique<TelemetryWriter>(options.out_dir / "telemetry.csv");
    const std::int64_t every_control_ticks =
        sc.output.telemetry_rate_hz <= 0.0 ? 1 : ticksPer(sc.controller.rate_hz, sc.output.telemetry_rate_hz);
    sim.addObserver(telemetry_observer.emplace(*telemetry), sim.controlDivisor() * every_control_ticks);
  }

  // Video: frames at whole multiples of the physics tick, sim time as video time.
  std::optional<VideoObserver> video;
  if (options.video) {
    const std::int64_t frame_div = ticksPer(sc.physics.rate_hz, options.video->fps);
    video.emplace(sim, openVideo(*options.video, sc.physics.rate_hz / static_cast<double>(frame_div)), options.on_frame);
    result.render_device = video->device();
    sim.addObserver(*video, frame_div);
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
  result.exit_status = st.exit_status;
  result.exit_reason = st.exit_reason;
  result.sim_time_s = static_cast<double>(st.tick) * sim.dt_s();
  metrics.finish(sim, result);
  if (telemetry) telemetry->close();
  if (video) result.video_frames = video->close();

  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  result.real_time_factor = result.wall_time_s > 0.0 ? result.sim_time_s / result.wall_time_s : 0.0;
  result.summary = buildSummary(sc, result);
  result.checks_passed = result.summary["passed"].get<bool>();
  if (!options.out_dir.empty()) writeFileAtomic(options.out_dir / "summary.json", result.summary.dump(2) + "\n");
  return result;
}

}  // namespace skyprune::sim
