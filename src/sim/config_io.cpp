#include "sim/config_io.h"

#include "sim/controller_plugin.h"
#include "sim/species_table.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

namespace skyprune::sim {

namespace {



std::string scalarText(const YAML::Node& n) {
  if (!n || n.IsNull()) return "null";
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  return "a mapping";
}

}  // namespace

YAML::Node loadYamlFile(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path.string() + ": cannot open file");
  try {
    return YAML::Load(in);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(path.string() + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
}

FieldReader::FieldReader(const YAML::Node& map, std::string prefix, const Origin& origin)
    : map_(map), prefix_(std::move(prefix)), origin_(origin) {}

YAML::Node FieldReader::lookup(const char* key) const {
  if (!map_ || !map_.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  for (auto it = map_.begin(); it != map_.end(); ++it) {
    if (it->first.IsScalar() && it->first.Scalar() == key) return it->second;
  }
  return YAML::Node(YAML::NodeType::Undefined);
}

std::string FieldReader::dotted(const char* key) const {
  return prefix_.empty() ? std::string(key) : prefix_ + "." + key;
}

std::string FieldReader::where(const YAML::Node& node) const {
  std::string w = origin_.label;
  if (origin_.has_lines && node && node.Mark().line >= 0) w += ":" + std::to_string(node.Mark().line + 1);
  return w;
}

void FieldReader::fail(const char* key, const YAML::Node& node, const std::string& expected) const {
  throw ConfigError(where(node) + ": key '" + dotted(key) + "': expected " + expected + ", got " +
                    scalarText(node));
}

double FieldReader::number(const char* key, const YAML::Node& node, Range range) const {
  if (!node.IsScalar()) fail(key, node, describeRange(range));
  double x = 0.0;
  try {
    x = node.as<double>();
  } catch (const YAML::Exception&) {
    fail(key, node, describeRange(range));
  }
  if (!range.contains(x)) fail(key, node, describeRange(range));
  return x;
}

void FieldReader::field(const char* key, double& value, Range range) {
  known_.insert(key);
  if (const YAML::Node n = lookup(key)) value = number(key, n, range);
}

void FieldReader::field(const char* key, std::optional<double>& value, Range range) {
  known_.insert(key);
  const YAML::Node n = lookup(key);
  if (!n) return;
  if (n.IsNull()) {
    value.reset();
    return;
  }
  value = number(key, n, range);
}

void FieldReader::field(const char* key, Eigen::Vector3d& value, Range range) {
  known_.insert(key);
  const YAML::Node n = lookup(key);
  if (!n) return;
  const std::string expected = "a list of 3 numbers, each " + describeRange(range).substr(2);
  if (!n.IsSequence() || n.size() != 3) fail(key, n, expected);
  for (std::size_t i = 0; i < 3; ++i) {
    const YAML::Node e = n[i];
    if (!e.IsScalar()) fail(key, n, expected);
    double x = 0.0;
    try {
      x = e.as<double>();
    } catch (const YAML::Exception&) {
      fail(key, e, expected);
    }
    if (!range.contains(x)) fail(key, e, expected);
    value[static_cast<Eigen::Index>(i)] = x;
  }
}

void FieldReader::field(const char* key, bool& value) {
  known_.insert(key);
  const YAML::Node n = lookup(key);
  if (!n) return;
  try {
    if (!n.IsScalar()) throw YAML::Exception(YAML::Mark(), "");
    value = n.as<bool>();
  } catch (const YAML::Exception&) {
    fail(key, n, "true or false");
  }
}

void FieldReader::field(const char* key, std::optional<bool>& value) {
  known_.insert(key);
  const YAML::Node n = lookup(key);
  if (!n) return;
  if (n.IsNull()) {
    value.reset();
    return;
  }
  bool b = false;
  try {
    if (!n.IsScalar()) throw YAML::Exception(YAML::Mark(), "");
    b = n.as<bool>();
  } catch (const YAML::Exception&) {
    fail(key, n, "true, false or null");
  }
  value = b;
}

void FieldReader::field(const char* key, std::string& value) {
  known_.insert(key);
  const YAML::Node n = lookup(key);
  if (!n) return;
  if (!n.IsScalar()) fail(key, n, "a string");
  value = n.Scalar();
}

void FieldReader::field(const char* key, std::optional<std::string>& value) {
  known_.insert(key);
  const YAML::Node n = lookup(key);
  if (!n) return;
  if (n.IsNull()) {
    value.reset();
    return;
  }
  if (!n.IsScalar()) fail(key, n, "a string or null");
  value = n.Scalar();
}

void FieldReader::field(const char* key, std::uint64_t& value) {
  known_.insert(key);
  const YAML::Node n = lookup(key);
  if (!n) return;
  const std::string& s = n.IsScalar() ? n.Scalar() : std::string();
  std::uint64_t v = 0;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size()) fail(key, n, "a non-negative integer");
  value = v;
}

void FieldReader::field(const char* key, int& value, int lo, int hi) {
  known_.insert(key);
  const YAML::Node n = lookup(key);
  if (!n) return;
  const std::string expected = "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  const std::string& s = n.IsScalar() ? n.Scalar() : std::string();
  int v = 0;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size() || v < lo || v > hi) fail(key, n, expected);
  value = v;
}

void FieldReader::choice(const char* key, std::string& value, std::initializer_list<const char*> choices) {
  known_.insert(key);
  const YAML::Node n = lookup(key);
  if (!n) return;
  std::string expected = "one of";
  for (const char* c : choices) expected += std::string(" ") + c;
  if (!n.IsScalar()) fail(key, n, expected);
  for (const char* c : choices) {
    if (n.Scalar() == c) {
      value = c;
      return;
    }
  }
  fail(key, n, expected);
}

void FieldReader::path(const char* key, std::string& value, std::string* where_set) {
  known_.insert(key);
  const YAML::Node n = lookup(key);
  if (!n) {
    // A default path is relative to where the default lives: left as is, resolved by the loader.
    return;
  }
  if (where_set != nullptr) *where_set = where(n);
  if (n.IsNull() || (n.IsScalar() && n.Scalar().empty())) {  // "" or null: none given
    value.clear();
    return;
  }
  if (!n.IsScalar()) fail(key, n, "a file path");
  std::filesystem::path p = n.Scalar();
  if (p.is_relative()) p = origin_.base_dir / p;
  p = p.lexically_normal();
  if (!std::filesystem::exists(p)) fail(key, n, "an existing file (" + p.string() + " not found)");
  value = p.string();
}

void FieldReader::field(const char* key, PluginParams& value) {
  known_.insert(key);
  const YAML::Node n = lookup(key);
  if (!n) return;
  if (n.IsNull()) {
    value.clear();
    return;
  }
  if (!n.IsMap()) fail(key, n, "a mapping of names to numbers (e.g. {kp: 40.0, kd: 12.0})");
  FieldReader sub(n, dotted(key), origin_);
  for (auto it = n.begin(); it != n.end(); ++it) {
    if (!it->first.IsScalar() || it->first.Scalar().empty()) {
      throw ConfigError(where(it->first) + ": key '" + dotted(key) + "': expected names (strings) as keys");
    }
    const std::string& name = it->first.Scalar();
    const double x = sub.number(name.c_str(), it->second, Range::any());
    auto same = std::find_if(value.begin(), value.end(), [&](const auto& p) { return p.first == name; });
    if (same != value.end()) {
      same->second = x;
    } else {
      value.emplace_back(name, x);
    }
  }
}

void FieldReader::finish() const {
  if (!map_ || !map_.IsMap()) return;
  for (auto it = map_.begin(); it != map_.end(); ++it) {
    const std::string k = it->first.IsScalar() ? it->first.Scalar() : std::string("?");
    if (known_.count(k)) continue;
    std::string expected = "one of";
    for (const std::string& kk : known_) expected += " " + kk;
    throw ConfigError(where(it->first) + ": unknown key '" + dotted(k.c_str()) + "' (expected " + expected + ")");
  }
}

// ---------------------------------------------------------------- writer

void FieldWriter::field(const char* key, const double& value, Range) {
  out_ << YAML::Key << key << YAML::Value << formatValue(value);
}
void FieldWriter::field(const char* key, const std::optional<double>& value, Range) {
  out_ << YAML::Key << key << YAML::Value;
  if (value) out_ << formatValue(*value); else out_ << YAML::Null;
}
void FieldWriter::field(const char* key, const Eigen::Vector3d& value, Range) {
  out_ << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < 3; ++i) out_ << formatValue(value[i]);
  out_ << YAML::EndSeq;
}
void FieldWriter::field(const char* key, const bool& value) {
  out_ << YAML::Key << key << YAML::Value << (value ? "true" : "false");
}
void FieldWriter::field(const char* key, const std::optional<bool>& value) {
  out_ << YAML::Key << key << YAML::Value;
  if (value) out_ << (*value ? "true" : "false"); else out_ << YAML::Null;
}
void FieldWriter::field(const char* key, const std::string& value) {
  out_ << YAML::Key << key << YAML::Value << YAML::DoubleQuoted << value;
}
void FieldWriter::field(const char* key, const std::optional<std::string>& value) {
  out_ << YAML::Key << key << YAML::Value;
  if (value) out_ << YAML::DoubleQuoted << *value; else out_ << YAML::Null;
}
void FieldWriter::field(const char* key, const std::uint64_t& value) {
  out_ << YAML::Key << key << YAML::Value << std::to_string(value);
}
void FieldWriter::field(const char* key, const int& value, int, int) {
  out_ << YAML::Key << key << YAML::Value << std::to_string(value);
}
void FieldWriter::field(const char* key, const PluginParams& value) {
  out_ << YAML::Key << key << YAML::Value;
  if (value.empty()) out_ << YAML::Flow;  // "{}" on the key's line
  out_ << YAML::BeginMap;
  for (const auto& [name, x] : value) out_ << YAML::Key << name << YAML::Value << formatValue(x);
  out_ << YAML::EndMap;
}
void FieldWriter::choice(const char* key, const std::string& value, std::initializer_list<const char*>) {
  out_ << YAML::Key << key << YAML::Value << value;
}

// ---------------------------------------------------------------- scenario

namespace {

/// Builds {a: {b: VALUE}} from "a.b=VALUE"; VALUE is parsed as YAML (numbers, lists, strings).
YAML::Node setOverride(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError("--set " + assignment + ": expected KEY=VALUE (e.g. branch.diameter_m=0.03)");
  }
  const std::string key = assignment.substr(0, eq);
  YAML::Node value;
  try {
    value = YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw ConfigError("--set " + assignment + ": value is not valid YAML: " + e.msg);
  }
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string p; std::getline(ss, p, '.');) {
    if (p.empty()) throw ConfigError("--set " + assignment + ": empty component in key '" + key + "'");
    parts.push_back(p);
  }
  YAML::Node node = value;
  for (auto it = parts.rbegin(); it != parts.rend(); ++it) {
    YAML::Node parent(YAML::NodeType::Map);
    parent[*it] = node;
    node = parent;
  }
  return node;
}

Scenario readScenario(const YAML::Node& root, const Origin& origin, const std::vector<std::string>& sets) {
  if (!root.IsMap()) throw ConfigError(origin.label + ": expected a mapping of scenario keys");
  bool has_robot = false;
  for (auto it = root.begin(); it != root.end(); ++it) has_robot |= it->first.Scalar() == "robot";
  if (!has_robot) {
    throw ConfigError(origin.label + ": key 'robot': required, expected a robot file path "
                      "(e.g. ../assets/robots/pruner.yaml) or a mapping with 'file:' and overrides");
  }
  Scenario s;
  {
    FieldReader r(root, "", origin);
    s.fields(r);
    r.finish();
  }
  for (const std::string& a : sets) {
    Origin set_origin{"--set " + a, std::filesystem::current_path(), false};
    const YAML::Node n = setOverride(a);
    FieldReader r(n, "", set_origin);
    s.fields(r);
    r.finish();
  }
  return s;
}

/// controller.plugin and plugin_params go with type plugin only; the library is loaded and one
/// controller built now, so that a missing or incompatible plugin, or one that refuses its
/// parameters, is bad input before anything runs.
void validatePluginController(const Scenario& s, const std::string& label) {
  const ControllerConfig& c = s.controller;
  // Where controller.plugin was set; a --set is named after the scenario it applies to.
  std::string where = c.plugin_where.empty() ? label : c.plugin_where;
  if (where.compare(0, label.size(), label) != 0) where = label + ": " + where;
  if (c.type != ControllerType::Plugin) {
    if (!c.plugin.empty()) {
      throw ConfigError(where + ": key 'controller.plugin': only read with controller.type plugin, got type " +
                        nameOf(kControllerTypeNames, c.type) + " (set controller.type: plugin, or drop the key)");
    }
    if (!c.plugin_params.empty()) {
      throw ConfigError(label + ": key 'controller.plugin_params': only read with controller.type plugin, got type " +
                        nameOf(kControllerTypeNames, c.type) + " (set controller.type: plugin, or drop the key)");
    }
    return;
  }
  if (c.plugin.empty()) {
    throw ConfigError(label + ": key 'controller.plugin': required with controller.type plugin (a shared library "
                      "exporting " SKYPRUNE_CONTROLLER_FACTORY_SYMBOL ")");
  }
  try {
    probePluginController(s);
  } catch (const PluginError& e) {
    throw ConfigError(where + ": key 'controller.plugin': " + e.what());
  }
}

}  // namespace

void validateScenario(const Scenario& s, const std::string& label) {
  auto bad = [&](const std::string& key, const std::string& msg) {
    throw ConfigError(label + ": key '" + key + "': " + msg);
  };
  const double ratio = s.physics.rate_hz / s.controller.rate_hz;
  if (std::abs(ratio - std::round(ratio)) > 1e-9 || ratio < 1.0) {
    bad("controller.rate_hz", "expected an integer divisor of physics.rate_hz (" + formatValue(s.physics.rate_hz) +
                                  "), got " + formatValue(s.controller.rate_hz));
  }
  const double outer = s.controller.rate_hz / s.controller.position.rate_hz;
  if (std::abs(outer - std::round(outer)) > 1e-9 || outer < 1.0) {
    bad("controller.position.rate_hz", "expected an integer divisor of controller.rate_hz (" +
                                           formatValue(s.controller.rate_hz) + "), got " +
                                           formatValue(s.controller.position.rate_hz));
  }
  if (std::abs(s.physics.rate_hz - std::round(s.physics.rate_hz)) > 1e-9) {
    bad("physics.rate_hz", "expected a whole number of hertz, got " + formatValue(s.physics.rate_hz));
  }
  if (s.robot.rotors.omega_min_radps >= s.robot.rotors.omega_max_radps) {
    bad("robot.rotors.omega_min_radps", "expected less than omega_max_radps");
  }
  const double hover_per_rotor_N = s.robot.mass_kg * s.plant.mass_scale * s.physics.gravity_mps2 / 4.0;
  const double f_max_N = s.robot.rotors.k_f * s.robot.rotors.omega_max_radps * s.robot.rotors.omega_max_radps;
  if (hover_per_rotor_N >= 0.95 * f_max_N) {
    bad("robot.mass_kg", "the rotors cannot lift it: hover needs " + formatValue(hover_per_rotor_N) +
                             " N per rotor, F_max is " + formatValue(f_max_N) + " N");
  }
  if (s.controller.eso.bandwidth_radps.maxCoeff() / s.controller.rate_hz > 0.6) {
    bad("controller.eso.bandwidth_radps",
        "expected bandwidth_radps / controller.rate_hz <= 0.6 for a stable discrete observer, got " +
            formatValue(s.controller.eso.bandwidth_radps.maxCoeff() / s.controller.rate_hz));
  }
  if (s.controller.type == ControllerType::Mpc && s.controller.mpc.horizon_s * s.controller.rate_hz > 1000.0) {
    bad("controller.mpc.horizon_s", "expected at most 1000 control periods (horizon_s * controller.rate_hz), got " +
                                        formatValue(s.controller.mpc.horizon_s * s.controller.rate_hz));
  }
  // The rules each controller config owns beyond its ranges (g1 > g2 per axis, ...).
  try {
    s.controller.eso.validate();
    s.controller.nftsm.validate();
    s.controller.mpc.validate();
    s.controller.pid.validate();
  } catch (const std::invalid_argument& e) {
    throw ConfigError(label + ": controller." + e.what());
  }
  if (s.mission.type == MissionType::Cut) {
    if (s.cutting.species_file.empty()) {
      bad("cutting.species_file", "required for a cut mission (e.g. ../assets/wood_species.yaml)");
    }
    const auto table = loadSpeciesTable(s.cutting.species_file);
    if (!table.count(s.branch.species)) {
      std::string names;
      for (const auto& [name, sp] : table) names += " " + name;
      bad("branch.species", "expected one of" + names + " (from " + s.cutting.species_file + "), got '" +
                                s.branch.species + "'");
    }
    if (s.robot.saw.blade_mesh.empty()) bad("robot.saw.blade_mesh", "required for a cut mission");
    try {
      s.robot.saw.blade.validate();
    } catch (const std::invalid_argument& e) {
      throw ConfigError(label + ": robot." + e.what());
    }
    if (s.branch.cut_height_m >= s.branch.length_m.value_or(1e9)) {
      bad("branch.cut_height_m", "expected less than branch.length_m");
    }
  }
  for (std::size_t i = 0; i < s.disturbance.torque_steps.size(); ++i) {
    if (s.disturbance.torque_steps[i].end_s < s.disturbance.torque_steps[i].start_s) {
      bad("disturbance.torque_steps[" + std::to_string(i) + "].end_s", "expected end_s >= start_s");
    }
  }
  if (s.robot.mesh.empty()) bad("robot.mesh", "expected a mesh file path in the robot file");
  if (s.checks.cut_failure) {
    const std::string& f = *s.checks.cut_failure;
    if (f != "none" && f != "stall" && f != "bind" && f != "pinch" && f != "gullet_overload" && f != "missed") {
      bad("checks.cut_failure", "expected one of none stall bind pinch gullet_overload missed, got '" + f + "'");
    }
  }
  if (s.checks.exit_status) {
    const std::string& e = *s.checks.exit_status;
    if (e != "completed" && e != "crashed" && e != "diverged") {
      bad("checks.exit_status", "expected one of completed crashed diverged, got '" + e + "'");
    }
  }
  validatePluginController(s, label);
}

Scenario parseScenario(const std::string& yaml_text, const std::string& label, const std::filesystem::path& base_dir,
                       const std::vector<std::string>& sets) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(label + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  Origin origin{label, base_dir, true};
  Scenario s = readScenario(root, origin, sets);
  validateScenario(s, label);
  return s;
}

Scenario loadScenario(const std::filesystem::path& path, const std::vector<std::string>& sets) {
  if (!std::filesystem::exists(path)) throw ConfigError(path.string() + ": scenario file not found");
  const YAML::Node root = loadYamlFile(path);
  Origin origin{path.string(), path.parent_path(), true};
  Scenario s = readScenario(root, origin, sets);
  validateScenario(s, path.string());
  return s;
}

std::string emitScenario(Scenario s) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  FieldWriter w(out);
  s.fields(w);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace skyprune::sim
