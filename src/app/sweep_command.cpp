#include "app/sweep_command.h"

#include "app/process_pool.h"
#include "sim/config_io.h"
#include "sim/missions/mission.h"
#include "sim/simulation.h"
#include "sim/run_folder_lock.h"

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <unistd.h>

#include <chrono>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace skyprune::app {

namespace {

namespace fs = std::filesystem;

struct Distribution {
  std::string kind;  ///< uniform | normal
  double a = 0, b = 0;
};

struct Sweep {
  fs::path file, base;
  std::uint64_t seed = 1;
  std::vector<std::pair<std::string, std::vector<std::string>>> grid;
  int mc_runs = 0;
  std::vector<std::pair<std::string, Distribution>> mc_keys;
  std::string id;  ///< identifies the sweep across shards (hash of the file's text)
  std::string base_fingerprint;  ///< hash of the base scenario as expanded (every default, every file's path)
  std::map<std::string, int> key_lines;  ///< grid / monte_carlo key -> its line in the sweep file
};

struct Run {
  std::size_t index;
  std::vector<std::pair<std::string, std::string>> values;  ///< key = value, in column order
};

/// 64-bit FNV-1a of the text in hex: the same on every machine and standard library (a sweep's
/// shards may be merged from several), unlike std::hash.
std::string stableHash(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

[[noreturn]] void bad(const fs::path& file, const YAML::Node& n, const std::string& what) {
  std::string where = file.string();
  if (n && n.Mark().line >= 0) {
    where += ':';
    where += std::to_string(n.Mark().line + 1);
  }
  throw sim::ConfigError(where + ": " + what);
}

void readGrid(const fs::path& path, const YAML::Node& g, Sweep& s) {
  if (!g.IsMap()) bad(path, g, "key 'grid': expected a mapping of scenario key -> list of values");
  for (auto it = g.begin(); it != g.end(); ++it) {
    const std::string key = it->first.Scalar();
    s.key_lines[key] = it->first.Mark().line + 1;
    const YAML::Node list = it->second;
    if (!list.IsSequence() || list.size() == 0) {
      bad(path, list, "key 'grid." + key + "': expected a non-empty list of values");
    }
    std::vector<std::string> values;
    for (const YAML::Node& v : list) {
      if (!v.IsScalar()) bad(path, v, "key 'grid." + key + "': expected scalar values");
      values.push_back(v.Scalar());
    }
    s.grid.emplace_back(key, values);
  }
}

/// monte_carlo.keys.KEY: {uniform: [lo, hi]} or {normal: [mean, sd]}.
Distribution readDistribution(const fs::path& path, const std::string& key, const YAML::Node& d) {
  const std::string where = "key 'monte_carlo.keys." + key + "'";
  if (!d.IsMap() || d.size() != 1) bad(path, d, where + ": expected {uniform: [lo, hi]} or {normal: [mean, sd]}");
  const std::string kind = d.begin()->first.Scalar();
  const YAML::Node args = d.begin()->second;
  if ((kind != "uniform" && kind != "normal") || !args.IsSequence() || args.size() != 2) {
    bad(path, d, where + ": expected {uniform: [lo, hi]} or {normal: [mean, sd]}");
  }
  Distribution dist{kind, 0, 0};
  try {
    dist.a = args[0].as<double>();
    dist.b = args[1].as<double>();
  } catch (const YAML::Exception&) {
    bad(path, args, where + ": expected two numbers");
  }
  if ((kind == "uniform" && !(dist.a < dist.b)) || (kind == "normal" && !(dist.b >= 0))) {
    bad(path, args, where + ": expected lo < hi (uniform) or sd >= 0 (normal)");
  }
  return dist;
}

void readMonteCarlo(const fs::path& path, const YAML::Node& mc, Sweep& s) {
  if (!mc.IsMap()) bad(path, mc, "key 'monte_carlo': expected a mapping with runs and keys");
  for (auto it = mc.begin(); it != mc.end(); ++it) {
    if (it->first.Scalar() != "runs" && it->first.Scalar() != "keys") {
      bad(path, it->first, "unknown key 'monte_carlo." + it->first.Scalar() + "' (expected runs keys)");
    }
  }
  try {
    s.mc_runs = mc["runs"] ? mc["runs"].as<int>() : 0;
  } catch (const YAML::Exception&) {
    bad(path, mc["runs"], "key 'monte_carlo.runs': expected an integer >= 1");
  }
  if (s.mc_runs < 1) bad(path, mc["runs"], "key 'monte_carlo.runs': expected an integer >= 1");
  if (!mc["keys"] || !mc["keys"].IsMap()) bad(path, mc, "key 'monte_carlo.keys': expected a mapping");
  for (auto it = mc["keys"].begin(); it != mc["keys"].end(); ++it) {
    const std::string key = it->first.Scalar();
    s.key_lines[key] = it->first.Mark().line + 1;
    s.mc_keys.emplace_back(key, readDistribution(path, key, it->second));
  }
}

Sweep loadSweep(const fs::path& path) {
  Sweep s;
  s.file = path;
  const YAML::Node root = sim::loadYamlFile(path);
  if (!root.IsMap()) throw sim::ConfigError(path.string() + ": expected a mapping with base, grid, monte_carlo, seed");
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string k = it->first.Scalar();
    if (k != "base" && k != "grid" && k != "monte_carlo" && k != "seed") {
      bad(path, it->first, "unknown key '" + k + "' (expected one of base grid monte_carlo seed)");
    }
  }
  if (!root["base"] || !root["base"].IsScalar()) bad(path, root, "key 'base': required, a scenario file path");
  s.base = path.parent_path() / root["base"].Scalar();
  if (const std::string problem = sim::inputFileProblem(s.base); !problem.empty()) {
    bad(path, root["base"], "key 'base': expected a scenario file (" + sim::clipText(s.base.string()) + ": " + problem + ")");
  }
  if (root["seed"]) {
    try {
      s.seed = root["seed"].as<std::uint64_t>();
    } catch (const YAML::Exception&) {
      bad(path, root["seed"], "key 'seed': expected a non-negative integer");
    }
  }
  if (const YAML::Node g = root["grid"]) readGrid(path, g, s);
  if (const YAML::Node mc = root["monte_carlo"]) readMonteCarlo(path, mc, s);
  if (s.grid.empty() && s.mc_runs == 0) bad(path, root, "empty sweep: give a grid, monte_carlo runs, or both");
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  s.id = stableHash(text.str());
  return s;
}

/// splitmix64: a seeded stream per run, the same whatever -j or shard ran it.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// How many runs the sweep expands to (saturating: a product past 2^53 reads as huge).
double runCount(const Sweep& s) {
  double n = s.mc_runs > 0 ? static_cast<double>(s.mc_runs) : 1.0;
  for (const auto& [k, v] : s.grid) n *= static_cast<double>(v.size());
  return n;
}

/// Bytes one run's folder takes, estimated from the base scenario: its telemetry rows (duration at
/// the telemetry rate) at the bytes a row of the shipped scenarios takes, plus the summary, the
/// expanded scenario, the log and, for cuts and jobs, the generated meshes.
double runBytesEstimate(const sim::Scenario& base) {
  constexpr double kBytesPerRow = 400.0;  // a row of the shipped scenarios: 380-390 bytes
  constexpr double kFixedBytes = 10e3;    // summary.json, scenario.yaml, set.txt, run.log
  constexpr double kMeshBytes = 40e3;     // tree, branch, stump and free piece as OBJ
  const double rate_hz = base.output.telemetry_rate_hz > 0.0 ? std::min(base.output.telemetry_rate_hz, base.controller.rate_hz)
                                                             : base.controller.rate_hz;
  const double rows = std::floor(base.duration_s * rate_hz) + 2.0;  // the header and the first row
  const bool meshes = sim::missionKind(base.mission.type).carries_saw;
  const double mesh_bytes =
      meshes ? kMeshBytes * static_cast<double>(std::max<std::size_t>(1, base.tree.branches.size())) : 0.0;
  return rows * kBytesPerRow + kFixedBytes + mesh_bytes;
}

std::string humanBytes(double bytes) {
  const char* units[] = {"B", "kB", "MB", "GB", "TB", "PB"};
  int u = 0;
  while (bytes >= 1000.0 && u < 5) {
    bytes /= 1000.0;
    ++u;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, bytes < 10.0 ? "%.1f %s" : "%.0f %s", bytes, units[u]);
  return buf;
}

std::vector<Run> expand(const Sweep& s) {
  std::size_t points = 1;
  for (const auto& [k, v] : s.grid) points *= v.size();
  const std::size_t draws = s.mc_runs > 0 ? static_cast<std::size_t>(s.mc_runs) : 1;
  std::vector<Run> runs;
  for (std::size_t g = 0; g < points; ++g) {
    for (std::size_t m = 0; m < draws; ++m) {
      Run r{runs.size(), {}};
      std::size_t rest = g;
      std::vector<std::pair<std::string, std::string>> grid_values(s.grid.size());
      for (std::size_t k = s.grid.size(); k-- > 0;) {  // last key fastest
        const auto& [key, values] = s.grid[k];
        grid_values[k] = {key, values[rest % values.size()]};
        rest /= values.size();
      }
      r.values = grid_values;
      std::uint64_t state = mix(s.seed ^ mix(r.index + 1));
      auto uniform01 = [&]() {
        state = mix(state);
        return (static_cast<double>(state >> 11) + 0.5) * 0x1.0p-53;
      };
      for (const auto& [key, d] : s.mc_keys) {
        double x = 0.0;
        if (d.kind == "uniform") {
          x = d.a + (d.b - d.a) * uniform01();
        } else {
          const double u1 = uniform01(), u2 = uniform01();
          x = d.a + d.b * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
        }
        r.values.emplace_back(key, sim::formatValue(x));
      }
      runs.push_back(r);
    }
  }
  return runs;
}

const char* kColumns[] = {"exit_status", "cut.attempted", "cut.success", "cut.separation", "cut.failure",
                          "cut.contact_time_s", "cut.cut_duration_s", "cut.feed_mode", "cut.asked_approach_speed_mps",
                          "cut.approach_speed_mps", "cut.feed_speed_mps", "cut.feed_speed_sd_mps",
                          "cut.peak_cutting_force_N",
                          "cut.min_blade_speed_radps", "attitude.max_abs_roll_deg", "attitude.max_abs_pitch_deg",
                          "attitude.max_abs_yaw_error_deg", "attitude.rms_roll_error_deg",
                          "attitude.rms_pitch_error_deg", "attitude.rms_yaw_error_deg",
                          "attitude.cutting.max_abs_roll_deg", "attitude.cutting.max_abs_pitch_deg", "passed"};
/// A pruning job's totals, after the columns above when the sweep's base is a job.
const char* kJobColumns[] = {"job.targets_total", "job.targets_cut", "job.job_time_s", "job.energy_Wh",
                             "job.battery_used_fraction", "job.min_line_distance_m", "job.pieces_clear_of_line"};

/// A corridor's totals, after the job's when the sweep's base clears a corridor.
const char* kCorridorColumns[] = {"corridor.branches", "corridor.intruding_before", "corridor.intruding_after",
                                  "corridor.cleared_fraction", "corridor.residual_encroachment_m",
                                  "corridor.batteries_used", "corridor.time_s", "corridor.energy_Wh",
                                  "corridor.pieces_clear_of_line"};

/// The summary fields results.csv has a column for, by the base's mission type.
std::vector<std::string> resultColumns(const std::string& mission_type) {
  std::vector<std::string> columns(std::begin(kColumns), std::end(kColumns));
  const bool corridor = mission_type == "clear_corridor";
  if (mission_type == "pruning_job" || corridor) {
    columns.insert(columns.end() - 1, std::begin(kJobColumns), std::end(kJobColumns));  // before "passed"
  }
  if (corridor) columns.insert(columns.end() - 1, std::begin(kCorridorColumns), std::end(kCorridorColumns));
  return columns;
}

std::string field(const nlohmann::json& s, const std::string& dotted) {
  const nlohmann::json* n = &s;
  std::stringstream ss(dotted);
  for (std::string part; std::getline(ss, part, '.');) {
    if (!n->is_object() || !n->contains(part)) return "";
    n = &(*n)[part];
  }
  if (n->is_null()) return "";
  if (n->is_string()) return n->get<std::string>();
  return n->dump();
}

std::string csvCell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string header(const std::vector<Run>& runs, const std::vector<std::string>& columns) {
  std::string h = "index";
  if (!runs.empty()) {
    for (const auto& [k, v] : runs.front().values) {
      h += ',';
      h += csvCell(k);
    }
  }
  for (const std::string& c : columns) {
    h += ',';
    h += c;
  }
  return h + ",wall_time_s\n";
}

std::string runArgsText(const Run& r) {
  std::string t;
  for (const auto& [k, v] : r.values) {
    t += k;
    t += '=';
    t += v;
    t += '\n';
  }
  return t;
}

/// The sweep and its runs, every run loaded and validated; none, with the reason on stderr, when
/// any input is bad.
std::optional<std::pair<Sweep, std::vector<Run>>> loadRuns(const SweepOptions& o, double& run_bytes) {
  try {
    Sweep s = loadSweep(o.sweep_file);
    // The size first, before any run is expanded or validated: a huge sweep asks for --yes.
    const double count = runCount(s);
    const sim::Scenario base = sim::loadScenario(s.base);
    run_bytes = runBytesEstimate(base);
    s.base_fingerprint = stableHash(sim::emitScenario(base));
    if (count > static_cast<double>(kSweepRunsWithoutYes) && !o.yes) {
      char runs_text[32];
      std::snprintf(runs_text, sizeof runs_text, "%.0f", count);
      throw sim::ConfigError(sim::clipText(s.file.string(), 200) + ": " + runs_text +
                             " runs, more than " + std::to_string(kSweepRunsWithoutYes) + ", expected to take about " +
                             humanBytes(count * run_bytes) + " of disk (" + humanBytes(run_bytes) +
                             " a run): give --yes to run it");
    }
    std::vector<Run> runs = expand(s);
    for (const Run& r : runs) {
      std::vector<std::string> sets;
      for (const auto& [k, v] : r.values) sets.push_back(k + "=" + v);
      try {
        sim::loadScenario(s.base, sets);
      } catch (const sim::ConfigError& e) {
        // A value of the sweep's: named where the sweep gives it, not as a --set nobody typed.
        const std::string msg = e.what();
        for (const auto& [k, v] : r.values) {
          const std::string label = "--set " + sim::clipText(k) + "=" + sim::clipText(v);
          if (msg.compare(0, label.size(), label) != 0 || !s.key_lines.count(k)) continue;
          throw sim::ConfigError(sim::clipText(s.file.string(), 200) + ":" + std::to_string(s.key_lines.at(k)) +
                                 ": value " + sim::clipText(k) + "=" + sim::clipText(v) + " (run " +
                                 std::to_string(r.index) + ")" + msg.substr(label.size()));
        }
        throw;
      }
    }
    return std::make_pair(std::move(s), std::move(runs));
  } catch (const sim::ConfigError& e) {
    std::cerr << "skyprune: " << e.what() << "\n";
    return std::nullopt;
  }
}

/// The runs of this shard: every shard_count-th from index shard_index - 1.
std::vector<Run> shardRuns(const std::vector<Run>& runs, const SweepOptions& o) {
  std::vector<Run> mine;
  for (const Run& r : runs) {
    if (static_cast<int>(r.index % static_cast<std::size_t>(o.shard_count)) == o.shard_index - 1) mine.push_back(r);
  }
  return mine;
}

/// OUT/runs/NNNNN, the folder of run r.
fs::path runDir(const fs::path& out, const Run& r) {
  char name[16];
  std::snprintf(name, sizeof name, "%05zu", r.index);
  return out / "runs" / name;
}

/// The process that runs r into dir, its folder made ready as it starts (set.txt written, an old
/// summary removed); none when resuming and dir holds a finished run with the same keys.
std::optional<ProcessTask> prepareRun(const Sweep& s, const Run& r, const fs::path& dir, bool resume) {
  // The base's fingerprint first: a run made from another base is not this sweep's run, whatever
  // its keys, and --resume runs it again.
  std::string args_text = "base_scenario=" + s.base_fingerprint + "\n" + runArgsText(r);
  if (resume && fs::exists(dir / "summary.json") && fs::exists(dir / "set.txt")) {
    std::ifstream in(dir / "set.txt");
    std::stringstream prev;
    prev << in.rdbuf();
    if (prev.str() == args_text) return std::nullopt;  // done before, with the same keys
  }
  ProcessTask t{{"run", s.base.string(), "--out", dir.string(), "--no-progress"}, dir / "run.log", {}};
  t.prepare = [dir, text = std::move(args_text)] {
    fs::create_directories(dir);
    fs::remove(dir / "summary.json");
    sim::writeFileAtomic(dir / "set.txt", text);
  };
  for (const auto& [k, v] : r.values) {
    t.args.push_back("--set");
    t.args.push_back(k + "=" + v);
  }
  return t;
}

/// Runs what is missing (or everything), -j at a time, with progress and ETA on a terminal.
/// Returns each run's wall time (0 for a run kept from before).
std::vector<double> runMissing(const SweepOptions& o, const Sweep& s, const std::vector<Run>& mine, const fs::path& out,
                               double run_bytes) {
  std::vector<ProcessTask> tasks;
  std::vector<std::size_t> task_run;
  for (std::size_t i = 0; i < mine.size(); ++i) {
    if (std::optional<ProcessTask> t = prepareRun(s, mine[i], runDir(out, mine[i]), o.resume)) {
      tasks.push_back(std::move(*t));
      task_run.push_back(i);
    }
  }
  std::vector<double> wall(mine.size(), 0.0);
  const bool tty = isatty(STDERR_FILENO) != 0;
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t done = 0;
  std::fprintf(stderr, "skyprune: sweep %s: %zu runs (%zu to run), -j %d, about %s of disk\n", s.file.string().c_str(),
               mine.size(), tasks.size(), o.jobs, humanBytes(static_cast<double>(tasks.size()) * run_bytes).c_str());
  const auto on_done = [&](std::size_t ti, int, double wall_s) {
    wall[task_run[ti]] = wall_s;
    ++done;
    if (tty) {
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double eta = elapsed / static_cast<double>(done) * static_cast<double>(tasks.size() - done);
      std::fprintf(stderr, "\r  %zu / %zu runs  elapsed %.0f s  ETA %.0f s   ", done, tasks.size(), elapsed, eta);
    }
  };
  if (o.run_in_child) {
    forkProcesses(o.run_in_child, tasks, {o.jobs, o.timeout_s}, on_done);
  } else {
    runProcesses(o.self_exe, tasks, {o.jobs, o.timeout_s}, on_done);
  }
  if (tty) std::fprintf(stderr, "\n");
  if (!tasks.empty()) {
    const double ran_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr, "skyprune: sweep: %zu runs in %.2f s, %.2f runs per second with -j %d\n", tasks.size(), ran_s,
                 static_cast<double>(tasks.size()) / ran_s, o.jobs);
  }
  return wall;
}

/// Run r's row of results.csv from its summary in dir (exit_status "error" and empty cells without
/// one, which counts in errors).
std::string resultsRow(const Run& r, const fs::path& dir, double wall_s, const std::vector<std::string>& columns,
                       int& errors) {
  nlohmann::json summary;
  std::ifstream in(dir / "summary.json");
  bool ok = static_cast<bool>(in);
  if (ok) {
    try {
      in >> summary;
    } catch (const std::exception&) {
      ok = false;
    }
  }
  std::string row = std::to_string(r.index);
  for (const auto& [k, v] : r.values) {
    row += ',';
    row += csvCell(v);
  }
  for (const std::string& c : columns) {
    row += ',';
    row += csvCell(ok ? field(summary, c) : (c == "exit_status" ? "error" : ""));
  }
  // A run whose process died (its supervisor wrote the summary) counts with those that wrote none.
  if (!ok || summary.contains("process_failure")) ++errors;
  row += ',';
  row += ok ? field(summary, "wall_time_s") : std::to_string(wall_s);
  row += '\n';
  return row;
}

/// The project's envelope script: beside the build folder in a source checkout
/// (<tree>/build/skyprune -> <tree>/scripts/), or where `cmake --install` puts it
/// (PREFIX/bin/skyprune -> PREFIX/share/skyprune/scripts/). Empty when neither exists.
fs::path envelopeScript(const fs::path& self_exe) {
  const fs::path above = self_exe.parent_path().parent_path();
  for (const fs::path& p : {above / "scripts/plot_envelope.py", above / "share/skyprune/scripts/plot_envelope.py"}) {
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) return p;
  }
  return {};
}

/// The envelope figure, when the sweep maps diameter x speed: drawn by the project's matplotlib
/// script (envelopeScript), left out with a note otherwise.
void drawEnvelope(const SweepOptions& o, const Sweep& s, const fs::path& out) {
  bool maps_envelope = false, has_speed = false;
  for (const auto& [k, v] : s.grid) {
    maps_envelope |= k == "branch.diameter_m";
    has_speed |= k == "mission.approach_speed_mps";
  }
  if (!maps_envelope || !has_speed) return;
  const fs::path script = envelopeScript(o.self_exe);
  const fs::path figure = out / "envelope.png";
  if (script.empty() || !fs::exists("/usr/bin/python3")) {
    std::printf("envelope figure: not drawn (plot_envelope.py found neither in ../scripts nor in "
                "../share/skyprune/scripts beside this binary)\n");
    return;
  }
  // An argument vector, never a shell: the paths go to the script as they are, whatever they hold.
  const int code = runProgram("/usr/bin/python3", {script.string(), (out / "results.csv").string(), figure.string()});
  if (code == 0) {
    std::printf("envelope figure: %s\n", figure.c_str());
  } else if (code == 3) {
    std::printf("envelope figure: not drawn (needs python3-matplotlib)\n");
  } else {
    std::printf("envelope figure: not drawn (%s exited with %d; its message is above)\n", script.c_str(), code);
  }
}

}  // namespace

int sweepCommand(const SweepOptions& o) {
  // Every run loads and validates before any starts.
  double run_bytes = 0.0;
  std::optional<std::pair<Sweep, std::vector<Run>>> loaded = loadRuns(o, run_bytes);
  if (!loaded) return 2;
  const auto& [s, runs] = *loaded;
  const std::vector<Run> mine = shardRuns(runs, o);
  const fs::path out = o.out_dir.empty() ? fs::path("out/sweep") / fs::path(o.sweep_file).stem() : fs::path(o.out_dir);
  fs::create_directories(out);
  // The sweep's folder is this sweep's alone while it runs: a second sweep into it is refused
  // before it touches anything (each run also locks its own folder).
  const sim::RunFolderLock lock(out);
  fs::create_directories(out / "runs");
  nlohmann::ordered_json meta = {{"sweep", s.file.string()}, {"sweep_id", s.id}, {"runs_total", runs.size()},
                                 {"shard", std::to_string(o.shard_index) + "/" + std::to_string(o.shard_count)}};
  sim::writeFileAtomic(out / "sweep.json", meta.dump(2) + "\n");

  const std::vector<double> wall = runMissing(o, s, mine, out, run_bytes);

  // results.csv in index order, whatever order the runs finished in
  const std::vector<std::string> columns =
      resultColumns(sim::loadScenario(s.base).mission.type);
  std::string csv = header(runs, columns);
  int errors = 0;
  for (std::size_t i = 0; i < mine.size(); ++i) csv += resultsRow(mine[i], runDir(out, mine[i]), wall[i], columns, errors);
  sim::writeFileAtomic(out / "results.csv", csv);
  std::printf("results: %s (%zu runs, %d without a summary of their own)\n", (out / "results.csv").c_str(), mine.size(),
              errors);
  drawEnvelope(o, s, out);
  if (errors > 0) {
    std::fprintf(stderr, "skyprune: sweep: %d of %zu runs failed: their process died or wrote no summary (their run.log "
                 "says why)\n", errors, mine.size());
    return 1;
  }
  return 0;
}

int mergeCommand(const std::vector<std::string>& dirs, const std::string& out_dir) {
  std::string id, head;
  std::size_t total = 0;
  std::map<std::size_t, std::string> rows;
  for (const std::string& d : dirs) {
    std::ifstream meta_in(fs::path(d) / "sweep.json");
    std::ifstream csv_in(fs::path(d) / "results.csv");
    if (!meta_in || !csv_in) {
      std::cerr << "skyprune: merge: " << d << ": expected sweep.json and results.csv (a sweep's output folder)\n";
      return 2;
    }
    nlohmann::json meta;
    meta_in >> meta;
    if (id.empty()) {
      id = meta["sweep_id"].get<std::string>();
      total = meta["runs_total"].get<std::size_t>();
    } else if (id != meta["sweep_id"].get<std::string>()) {
      std::cerr << "skyprune: merge: " << d << " is from another sweep (sweep_id differs)\n";
      return 2;
    }
    std::string line;
    std::getline(csv_in, line);
    if (head.empty()) head = line;
    while (std::getline(csv_in, line)) {
      if (line.empty()) continue;
      const std::size_t index = std::stoul(line.substr(0, line.find(',')));
      if (rows.count(index) && rows[index] != line) {
        // Two shards ran the same run: the same bytes but the wall time expected.
        const auto strip = [](const std::string& l) { return l.substr(0, l.rfind(',')); };
        if (strip(rows[index]) != strip(line)) {
          std::cerr << "skyprune: merge: run " << index << " differs between shards\n";
          return 2;
        }
      }
      rows[index] = line;
    }
  }
  std::string missing;
  for (std::size_t i = 0; i < total; ++i) {
    if (!rows.count(i)) {
      missing += ' ';
      missing += std::to_string(i);
    }
  }
  if (!missing.empty()) std::cerr << "skyprune: merge: runs missing:" << missing << "\n";
  std::string csv = head + "\n";
  for (const auto& [i, line] : rows) csv += line + "\n";
  const fs::path out = out_dir.empty() ? fs::path("out/sweep/merged") : fs::path(out_dir);
  fs::create_directories(out);
  sim::writeFileAtomic(out / "results.csv", csv);
  nlohmann::ordered_json meta = {{"sweep_id", id}, {"runs_total", total}, {"merged_from", dirs}};
  sim::writeFileAtomic(out / "sweep.json", meta.dump(2) + "\n");
  std::printf("merged %zu of %zu runs into %s\n", rows.size(), total, (out / "results.csv").c_str());
  return missing.empty() ? 0 : 1;
}

}  // namespace skyprune::app
