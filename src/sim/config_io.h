// Reading and writing the configuration structs of config.h.
//
// One key list per struct (its `fields(V&)`) drives both directions:
//  * FieldReader walks a YAML mapping, sets only the keys present (so files overlay one another:
//    robot file, then the scenario's robot overrides, then --set), validates each value and rejects
//    unknown keys; every error names the file, the line, the dotted key and what was expected.
//  * FieldWriter emits every key with its current value: the expanded scenario.yaml.
#pragma once

#include "sim/config.h"

#include <yaml-cpp/yaml.h>

#include <charconv>

#include <filesystem>
#include <initializer_list>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace skyprune::sim {

/// Bad input: the message names file, line, key and what was expected. The app exits with 2.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Where the YAML being read came from, for error messages and relative paths.
struct Origin {
  std::string label;                  ///< file path as given, or "--set KEY=VALUE"
  std::filesystem::path base_dir;     ///< relative paths in this source resolve against it
  bool has_lines = true;              ///< false for --set (no line numbers)
};

using skyprune::formatValue;  ///< shortest round-trip decimal (common/config_fields.h)

class FieldReader {
 public:
  FieldReader(const YAML::Node& map, std::string prefix, const Origin& origin);

  void field(const char* key, double& value, Range range = Range::any());
  void field(const char* key, std::optional<double>& value, Range range = Range::any());
  void field(const char* key, Eigen::Vector3d& value, Range range = Range::any());
  /// A pair of numbers (a range: [low, high]), a list of 2.
  void field(const char* key, Eigen::Vector2d& value, Range range = Range::any());
  /// A list of points, each a list of 3 numbers.
  void field(const char* key, std::vector<Eigen::Vector3d>& value, Range range = Range::any());
  void field(const char* key, bool& value);
  void field(const char* key, std::optional<bool>& value);
  void field(const char* key, std::string& value);
  void field(const char* key, std::optional<std::string>& value);
  void field(const char* key, std::uint64_t& value);
  void field(const char* key, int& value, int lo, int hi);
  void choice(const char* key, std::string& value, std::initializer_list<const char*> choices);
  void choice(const char* key, std::string& value, const std::vector<std::string>& choices);
  /// A number given in the key's unit and kept in SI: value = (number in the file) * scale; range
  /// in the file's unit (e.g. constant_K_Jpmm3 in J/mm^3, kept in J/m^3 with scale 1e9).
  void scaled(const char* key, double& value, double scale, Range range) {
    known_.insert(key);
    if (const YAML::Node n = lookup(key)) value = number(key, n, range) * scale;
  }
  /// An optional enum by the names of its table (null or absent: none).
  template <class E, std::size_t N>
  void choice(const char* key, std::optional<E>& value, const EnumNames<E, N>& names) {
    const YAML::Node n = lookup(key);
    if (n && n.IsNull()) {
      known_.insert(key);
      value.reset();
      return;
    }
    if (!n) {
      known_.insert(key);
      return;
    }
    E e = value.value_or(names[0].value);
    choice(key, e, names);
    value = e;
  }
  /// An enum by the names of its table.
  template <class E, std::size_t N>
  void choice(const char* key, E& value, const EnumNames<E, N>& names) {
    known_.insert(key);
    const YAML::Node n = lookup(key);
    if (!n) return;
    std::string expected = "one of";
    for (const EnumName<E>& c : names) expected += std::string(" ") + c.name;
    if (!n.IsScalar()) fail(key, n, expected);
    for (const EnumName<E>& c : names) {
      if (n.Scalar() == c.name) {
        value = c.value;
        return;
      }
    }
    fail(key, n, expected);
  }
  /// A file path: resolved against the source's folder and checked to exist ("" or null: none).
  /// where_set, when given, receives where the key was set ("file:line", or the --set).
  void path(const char* key, std::string& value, std::string* where_set = nullptr);
  /// A name to be looked up later in a table the scenario names (a species in cutting.species_file),
  /// read as a string; where_set, when given, receives where it was set ("file:line", or the --set),
  /// so that the lookup's error names the line.
  void tableName(const char* key, std::string& value, std::string* where_set = nullptr);
  /// A mapping of names to numbers, in the order given (any names: no unknown-key rule inside).
  /// Each name is updated in place or appended; null clears the list.
  void field(const char* key, PluginParams& value);

  /// `rotors`: a mapping (layout, arm_length_m, shared coefficients) or a list of rotors, each
  /// with position_m and spin and what else it sets of its own (the rest from the section's).
  void section(const char* key, RotorsConfig& rotors);
  /// The saws: `one_key` (saw:) a mapping overlaid on the only blade (made when there is none), or
  /// `list_key` (saws:) a list of blades, each from the defaults (null: none); not both. A robot of
  /// several blades takes a blade's override as LIST_KEY.INDEX.KEY.
  void saws(const char* one_key, const char* list_key, std::vector<SawConfig>& saws);

  template <class S>
  void section(const char* key, S& s) {
    known_.insert(key);
    const YAML::Node child = lookup(key);
    if (!child) return;
    if constexpr (requires { s.mesh; s.rotors; }) {
      if (child.IsScalar()) {  // robot: path/to/robot.yaml
        readRobotFile(key, child, s);
        return;
      }
    }
    if (!child.IsMap()) fail(key, child, "a mapping");
    if constexpr (requires { s.mesh; s.rotors; }) {
      if (child["file"]) readRobotFile(key, child["file"], s);
    }
    FieldReader sub(child, dotted(key), origin_);
    if constexpr (requires { s.mesh; s.rotors; }) sub.known_.insert("file");
    s.fields(sub);
    sub.finish();
  }

  template <class S>
  void list(const char* key, std::vector<S>& items) {
    known_.insert(key);
    const YAML::Node child = lookup(key);
    if (!child) return;
    if (child.IsNull()) {
      items.clear();
      return;
    }
    if (child.IsMap() && !origin_.has_lines) {
      // --set LIST.INDEX.KEY=VALUE: the item at INDEX changed in place (INDEX = size: one appended).
      for (auto it = child.begin(); it != child.end(); ++it) {
        const std::string& index_text = it->first.Scalar();
        std::size_t index = 0;
        const auto [end, ec] = std::from_chars(index_text.data(), index_text.data() + index_text.size(), index);
        const std::string item_key = std::string(key) + "." + index_text;
        if (index_text.empty() || ec != std::errc() || end != index_text.data() + index_text.size() ||
            index > items.size()) {
          fail(item_key.c_str(), it->second,
               "an item index in [0, " + std::to_string(items.size()) + "] (the list has " +
                   std::to_string(items.size()) + " items; " + std::to_string(items.size()) + " appends one)");
        }
        if (!it->second.IsMap()) fail(item_key.c_str(), it->second, "a mapping");
        if (index == items.size()) items.emplace_back();
        FieldReader sub(it->second, dotted(item_key.c_str()), origin_);
        items[index].fields(sub);
        sub.finish();
      }
      return;
    }
    if (!child.IsSequence()) fail(key, child, "a list of mappings");
    items.clear();
    std::size_t i = 0;
    for (auto it = child.begin(); it != child.end(); ++it, ++i) {  // by iterator: linear in the list
      const YAML::Node item = *it;
      const std::string item_key = std::string(key) + "[" + std::to_string(i) + "]";
      if (!item.IsMap()) fail(item_key.c_str(), item, "a mapping");
      S s;
      FieldReader sub(item, dotted(item_key.c_str()), origin_);
      s.fields(sub);
      sub.finish();
      items.push_back(s);
    }
  }

  /// Throws for any key of the mapping that no field() asked for.
  void finish() const;
  /// What the keys asked for are, added to an unknown key's message ("the keys of mission type 'cut'").
  void noteForUnknownKeys(std::string note) { unknown_note_ = std::move(note); }

  [[noreturn]] void fail(const char* key, const YAML::Node& node, const std::string& expected) const;

 private:
  /// n as 3 numbers in range (key names it in errors).
  void vector3(const char* key, const YAML::Node& n, Range range, Eigen::Vector3d& value) const;
  void vectorN(const char* key, const YAML::Node& n, Range range, double* value, std::size_t count) const;
  YAML::Node lookup(const char* key) const;
  std::string dotted(const char* key) const;
  std::string where(const YAML::Node& node) const;
  double number(const char* key, const YAML::Node& node, Range range) const;
  template <class S>
  void readRobotFile(const char* key, const YAML::Node& file_node, S& s);

  YAML::Node map_;
  std::string prefix_;
  const Origin& origin_;
  std::set<std::string> known_;
  std::string unknown_note_;
};

/// Loads a YAML file, turning syntax errors into ConfigError with the file and line. The file must
/// be a readable regular file of at most kMaxInputFileBytes; every mapping is checked for a key
/// given twice, every string for valid UTF-8 (ConfigError naming the file, line and key).
YAML::Node loadYamlFile(const std::filesystem::path& path);

/// The largest input file (scenario, robot, species, sweep) read: bigger is bad input.
inline constexpr std::size_t kMaxInputFileBytes = 8u << 20;
/// Why `path` cannot be read as an input file, in a few words ("" when it can): not found, a
/// directory, a device or FIFO, too long a path, a symbolic-link loop, not readable. Never throws.
std::string inputFileProblem(const std::filesystem::path& path);
/// The whole content of an input file; throws ConfigError "PATH: problem" (inputFileProblem, a read
/// error, larger than kMaxInputFileBytes). Never blocks on a FIFO or a device.
std::string readInputFile(const std::filesystem::path& path);
/// Text for a message: at most max_chars bytes (cut at a character boundary, "... (N bytes)" added),
/// control characters and invalid UTF-8 shown as '?'.
std::string clipText(const std::string& text, std::size_t max_chars = 80);
/// True when text is well-formed UTF-8 (no overlong forms, no surrogates).
bool isValidUtf8(const std::string& text);
/// Checks a parsed document: no mapping gives a key twice (yaml-cpp keeps the first silently), every
/// scalar is valid UTF-8, nesting and size stay reasonable. Throws ConfigError "LABEL:LINE: key ...".
void checkYamlDocument(const YAML::Node& root, const std::string& label, bool has_lines = true);

template <class S>
void FieldReader::readRobotFile(const char* key, const YAML::Node& file_node, S& s) {
  if (!file_node.IsScalar()) fail(key, file_node, "a robot file path");
  std::filesystem::path p = file_node.Scalar();
  if (p.is_relative()) p = origin_.base_dir / p;
  if (const std::string problem = inputFileProblem(p); !problem.empty()) {
    fail(key, file_node, "a robot file (" + clipText(p.string()) + ": " + problem + ")");
  }
  const YAML::Node root = loadYamlFile(p);
  if (!root.IsMap()) {
    fail(key, file_node, "a robot file holding a mapping of robot parameters (" + clipText(p.string()) + " holds " +
                             (root.IsSequence() ? "a list" : root.IsScalar() ? "text" : "nothing") + ")");
  }
  Origin robot_origin{p.string(), p.parent_path(), true};
  FieldReader sub(root, "", robot_origin);
  s.fields(sub);
  sub.finish();
}

class FieldWriter {
 public:
  explicit FieldWriter(YAML::Emitter& out) : out_(out) {}
  void field(const char* key, const double& value, Range = Range::any());
  void field(const char* key, const std::optional<double>& value, Range = Range::any());
  void field(const char* key, const Eigen::Vector3d& value, Range = Range::any());
  void field(const char* key, const Eigen::Vector2d& value, Range = Range::any());
  void field(const char* key, const std::vector<Eigen::Vector3d>& value, Range = Range::any());
  void field(const char* key, const bool& value);
  void field(const char* key, const std::optional<bool>& value);
  void field(const char* key, const std::string& value);
  void field(const char* key, const std::optional<std::string>& value);
  void field(const char* key, const std::uint64_t& value);
  void field(const char* key, const int& value, int, int);
  void choice(const char* key, const std::string& value, std::initializer_list<const char*>);
  void choice(const char* key, const std::string& value, const std::vector<std::string>&);
  template <class E, std::size_t N>
  void choice(const char* key, const E& value, const EnumNames<E, N>& names) {
    out_ << YAML::Key << key << YAML::Value << nameOf(names, value);
  }
  template <class E, std::size_t N>
  void choice(const char* key, const std::optional<E>& value, const EnumNames<E, N>& names) {
    out_ << YAML::Key << key << YAML::Value;
    if (value) {
      out_ << nameOf(names, *value);
    } else {
      out_ << YAML::Null;
    }
  }
  void scaled(const char* key, const double& value, double scale, Range range) { field(key, value / scale, range); }
  /// Written absolute (against the working folder the scenario was loaded from), so that the
  /// expanded scenario runs again from any folder, its own included.
  void path(const char* key, const std::string& value, const std::string* = nullptr);
  void tableName(const char* key, const std::string& value, const std::string* = nullptr) { field(key, value); }
  void field(const char* key, const PluginParams& value);
  /// A named layout as its mapping; a list of rotors as the list, every key of every rotor.
  void section(const char* key, RotorsConfig& rotors);
  /// One blade as `one_key`'s mapping (as a robot file of one saw spells it), else `list_key`'s list.
  void saws(const char* one_key, const char* list_key, std::vector<SawConfig>& saws);
  template <class S>
  void section(const char* key, S& s) {
    out_ << YAML::Key << key << YAML::Value << YAML::BeginMap;
    s.fields(*this);
    out_ << YAML::EndMap;
  }
  template <class S>
  void list(const char* key, std::vector<S>& items) {
    out_ << YAML::Key << key << YAML::Value << YAML::BeginSeq;
    for (S& s : items) {
      out_ << YAML::BeginMap;
      s.fields(*this);
      out_ << YAML::EndMap;
    }
    out_ << YAML::EndSeq;
  }

 private:
  YAML::Emitter& out_;
};

/// Loads a scenario file and applies `--set KEY=VALUE` overrides (same validation as the file).
Scenario loadScenario(const std::filesystem::path& path, const std::vector<std::string>& sets = {});
/// Parses a scenario from text (tests, inline scenarios); relative paths resolve against base_dir.
Scenario parseScenario(const std::string& yaml_text, const std::string& label,
                       const std::filesystem::path& base_dir, const std::vector<std::string>& sets = {});
/// Cross-field checks (rates divide, mission supported, ...); throws ConfigError.
void validateScenario(const Scenario& s, const std::string& label);
/// The fully expanded scenario: every key, every default.
std::string emitScenario(Scenario s);

}  // namespace skyprune::sim
