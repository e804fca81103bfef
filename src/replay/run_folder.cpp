#include "replay/run_folder.h"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

namespace skyprune::replay {

namespace {

std::string readWhole(const std::filesystem::path& file, const std::string& what) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) {
    throw ReplayInputError(file.string() + ": no such file (" + what + ")");
  }
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw ReplayInputError(file.string() + ": not a regular file (" + what + ")");
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ReplayInputError(file.string() + ": cannot be read");
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

template <class T> T field(const nlohmann::json& j, const char* key, const std::filesystem::path& file, const char* what) {
  if (!j.contains(key)) throw ReplayInputError(file.string() + ": header: no key '" + key + "' (expected " + what + ")");
  try {
    return j.at(key).get<T>();
  } catch (const nlohmann::json::exception&) {
    throw ReplayInputError(file.string() + ": header: key '" + key + "': expected " + what + ", got " +
                           j.at(key).dump().substr(0, 80));
  }
}

}  // namespace

Eigen::Vector3d BodyTrack::position_W_m(long i) const {
  const float* s = samples.data() + 7 * i;
  return {s[0], s[1], s[2]};
}

Eigen::Vector4d BodyTrack::quaternion_xyzw(long i) const {
  const float* s = samples.data() + 7 * i;
  return {s[3], s[4], s[5], s[6]};
}

Poses readPoses(const std::filesystem::path& file) {
  const std::string bytes = readWhole(file, "the run's poses, which every run since skyprune 0.2 writes; run it again");
  const std::string magic = "skyprune-poses ";
  if (bytes.compare(0, magic.size(), magic) != 0) {
    throw ReplayInputError(file.string() + ":1: expected the line 'skyprune-poses 1', got '" +
                           bytes.substr(0, std::min<std::size_t>(bytes.find('\n'), 40)) + "'");
  }
  const std::size_t line1 = bytes.find('\n');
  const std::size_t line2 = line1 == std::string::npos ? std::string::npos : bytes.find('\n', line1 + 1);
  if (line2 == std::string::npos) throw ReplayInputError(file.string() + ": no header line (line 2)");
  const std::string version = bytes.substr(magic.size(), line1 - magic.size());
  if (version != "1") {
    throw ReplayInputError(file.string() + ":1: format version '" + version.substr(0, 20) +
                           "', this skyprune reads version 1");
  }
  nlohmann::json h;
  try {
    h = nlohmann::json::parse(bytes.begin() + static_cast<long>(line1) + 1, bytes.begin() + static_cast<long>(line2));
  } catch (const nlohmann::json::exception& e) {
    throw ReplayInputError(file.string() + ":2: the header is not JSON (" + e.what() + ")");
  }
  Poses p;
  p.rate_hz = field<double>(h, "rate_hz", file, "a number");
  p.frame_dt_s = field<double>(h, "frame_dt_s", file, "a number");
  p.frames = field<long>(h, "frames", file, "an integer");
  const std::size_t data_bytes = field<std::size_t>(h, "data_bytes", file, "an integer");
  if (!(p.rate_hz > 0.0) || !(p.frame_dt_s > 0.0) || p.frames < 0) {
    throw ReplayInputError(file.string() + ":2: rate_hz and frame_dt_s must be positive and frames not negative");
  }
  p.data = bytes.substr(line2 + 1);
  if (p.data.size() != data_bytes) {
    throw ReplayInputError(file.string() + ": " + std::to_string(p.data.size()) + " bytes of samples, the header says " +
                           std::to_string(data_bytes) + " (a truncated file?)");
  }
  const auto inData = [&](std::size_t offset, std::size_t n_floats, const std::string& name) {
    if (offset % 4 != 0 || offset + 4 * n_floats > p.data.size()) {
      throw ReplayInputError(file.string() + ": header: '" + name + "': its samples lie outside the file");
    }
  };
  for (const nlohmann::json& b : field<nlohmann::json>(h, "bodies", file, "a list")) {
    BodyTrack t;
    t.name = field<std::string>(b, "name", file, "a string");
    t.kind = field<std::string>(b, "kind", file, "a string");
    t.tree = field<int>(b, "tree", file, "an integer");
    t.meshes = field<std::vector<std::string>>(b, "meshes", file, "a list of strings");
    t.first_frame = field<long>(b, "first_frame", file, "an integer");
    t.frames = field<long>(b, "frames", file, "an integer");
    t.offset = field<std::size_t>(b, "offset", file, "an integer");
    if (t.first_frame < 0 || t.frames < 0 || t.first_frame + t.frames > p.frames) {
      throw ReplayInputError(file.string() + ": header: body '" + t.name + "': frames outside 0.." +
                             std::to_string(p.frames));
    }
    inData(t.offset, 7 * static_cast<std::size_t>(t.frames), t.name);
    t.samples.resize(7 * static_cast<std::size_t>(t.frames));
    std::memcpy(t.samples.data(), p.data.data() + t.offset, t.samples.size() * sizeof(float));
    p.bodies.push_back(std::move(t));
  }
  for (const nlohmann::json& r : field<nlohmann::json>(h, "rotors", file, "a list")) {
    RotorTrack t;
    t.name = field<std::string>(r, "name", file, "a string");
    const auto hub = field<std::vector<double>>(r, "hub_B_m", file, "three numbers");
    if (hub.size() != 3) throw ReplayInputError(file.string() + ": header: rotor '" + t.name + "': hub_B_m needs 3 numbers");
    t.hub_B_m = {hub[0], hub[1], hub[2]};
    t.spin = field<std::string>(r, "spin", file, "ccw or cw");
    if (r.contains("mesh") && r["mesh"].is_string()) t.mesh = r["mesh"].get<std::string>();
    t.frames = field<long>(r, "frames", file, "an integer");
    t.offset = field<std::size_t>(r, "offset", file, "an integer");
    if (t.frames != p.frames) throw ReplayInputError(file.string() + ": header: rotor '" + t.name + "': frames differ");
    inData(t.offset, static_cast<std::size_t>(t.frames), t.name);
    t.angle_rad.resize(static_cast<std::size_t>(t.frames));
    std::memcpy(t.angle_rad.data(), p.data.data() + t.offset, t.angle_rad.size() * sizeof(float));
    p.rotors.push_back(std::move(t));
  }
  return p;
}

std::filesystem::path meshPath(const RunFolder& run, const std::string& name) {
  const std::filesystem::path p(name);
  return p.is_absolute() ? p : run.dir / p;
}

namespace {

void readTelemetry(RunFolder& run) {
  const std::filesystem::path file = run.dir / "telemetry.csv";
  const std::string text = readWhole(file, "the run's telemetry");
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line) || line.rfind("t_s,", 0) != 0) {
    throw ReplayInputError(file.string() + ":1: expected a header row starting with t_s");
  }
  std::stringstream header(line);
  for (std::string name; std::getline(header, name, ',');) run.telemetry_columns.push_back(name);
  const std::size_t n = run.telemetry_columns.size();
  std::vector<std::vector<double>> cols(n);
  std::vector<bool> numeric(n, true);
  long row = 1;
  while (std::getline(in, line)) {
    ++row;
    std::size_t start = 0;
    for (std::size_t c = 0; c < n; ++c) {
      std::size_t end = line.find(',', start);
      if (end == std::string::npos) end = line.size();
      if (numeric[c]) {
        double v = 0.0;
        const auto [ptr, ec] = std::from_chars(line.data() + start, line.data() + end, v);
        if (ec != std::errc() || ptr != line.data() + end) {
          numeric[c] = false;  // a text column (phase, allocation_mode, saw_state)
        } else {
          cols[c].push_back(v);
        }
      }
      if (end == line.size() && c + 1 < n) {
        throw ReplayInputError(file.string() + ":" + std::to_string(row) + ": " + std::to_string(c + 1) +
                               " values, the header has " + std::to_string(n));
      }
      start = end + 1;
    }
  }
  for (std::size_t c = 0; c < n; ++c) {
    if (numeric[c]) run.telemetry[run.telemetry_columns[c]] = std::move(cols[c]);
  }
  if (run.telemetry["t_s"].empty()) throw ReplayInputError(file.string() + ": no rows");
}

void readPowerLine(RunFolder& run) {
  const std::filesystem::path file = run.dir / "scenario.yaml";
  const std::string text = readWhole(file, "the run's expanded scenario");
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ReplayInputError(file.string() + ":" + std::to_string(e.mark.line + 1) + ": not YAML (" + e.msg + ")");
  }
  const YAML::Node line = root["power_line"];
  if (!line || !line.IsMap()) return;
  try {
    if (line["points_m"]) {
      for (const YAML::Node& p : line["points_m"]) {
        run.power_line_W_m.emplace_back(p[0].as<double>(), p[1].as<double>(), p[2].as<double>());
      }
    }
    if (line["clearance_m"]) run.power_line_clearance_m = line["clearance_m"].as<double>();
  } catch (const YAML::Exception& e) {
    throw ReplayInputError(file.string() + ":" + std::to_string(e.mark.line + 1) +
                           ": key 'power_line': expected points_m as [x, y, z] lists and clearance_m a number");
  }
}

}  // namespace

RunFolder readRunFolder(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    throw ReplayInputError(dir.string() + ": not a folder (expected a run folder, as skyprune run --out writes)");
  }
  RunFolder run;
  run.dir = dir;
  if (!std::filesystem::exists(dir / "summary.json", ec) && !std::filesystem::exists(dir / "poses.bin", ec)) {
    throw ReplayInputError(dir.string() + ": not a run folder (no summary.json, no poses.bin)");
  }
  const std::filesystem::path summary_file = dir / "summary.json";
  try {
    run.summary = nlohmann::ordered_json::parse(readWhole(summary_file, "the run's summary"));
  } catch (const nlohmann::json::exception& e) {
    throw ReplayInputError(summary_file.string() + ": not JSON (" + e.what() + ")");
  }
  run.poses = readPoses(dir / "poses.bin");
  readTelemetry(run);
  readPowerLine(run);
  for (const BodyTrack& b : run.poses.bodies) {
    for (const std::string& m : b.meshes) run.meshes.emplace(m, ReplayMesh{});
  }
  for (const RotorTrack& r : run.poses.rotors) {
    if (!r.mesh.empty()) run.meshes.emplace(r.mesh, ReplayMesh{});
  }
  for (auto& [name, mesh] : run.meshes) {
    try {
      mesh.parts = assets::loadMeshFile(meshPath(run, name).string());
      mesh.found = true;
    } catch (const assets::AssetError& e) {
      mesh.problem = e.what();
    }
  }
  return run;
}

}  // namespace skyprune::replay
