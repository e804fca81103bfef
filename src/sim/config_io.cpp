#include "sim/config_io.h"

#include "assets/mesh.h"
#include "assets/mesh_check.h"
#include "cutting/branch_section.h"
#include "physics/actuators.h"
#include "sim/controller_plugin.h"
#include "sim/species_table.h"

#include <algorithm>
#include <vector>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <system_error>

#include <fcntl.h>
#include <unistd.h>

namespace skyprune::sim {

namespace {

std::string scalarText(const YAML::Node& n) {
  if (!n || n.IsNull()) return "null";
  if (n.IsScalar()) return "'" + clipText(n.Scalar()) + "'";
  if (n.IsSequence()) return "a list";
  return "a mapping";
}

/// Length of the UTF-8 sequence starting at s[i] (0 when it is not well formed).
std::size_t utf8Length(const std::string& s, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = byte(i);
  if (c < 0x80) return 1;
  std::size_t n = 0;
  unsigned lo = 0x80, hi = 0xBF;  // the range of the second byte
  if (c >= 0xC2 && c <= 0xDF) {
    n = 2;
  } else if (c >= 0xE0 && c <= 0xEF) {
    n = 3;
    if (c == 0xE0) lo = 0xA0;  // no overlong forms
    if (c == 0xED) hi = 0x9F;  // no surrogates
  } else if (c >= 0xF0 && c <= 0xF4) {
    n = 4;
    if (c == 0xF0) lo = 0x90;
    if (c == 0xF4) hi = 0x8F;  // at most U+10FFFF
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  if (byte(i + 1) < lo || byte(i + 1) > hi) return 0;
  for (std::size_t k = 2; k < n; ++k) {
    if (byte(i + k) < 0x80 || byte(i + k) > 0xBF) return 0;
  }
  return n;
}

/// Walks a document once: duplicate keys, UTF-8, depth and size (aliases count every time they are met).
class DocumentCheck {
 public:
  DocumentCheck(std::string label, bool has_lines) : label_(std::move(label)), has_lines_(has_lines) {}

  void walk(const YAML::Node& n, const std::string& key, int depth) {
    if (++nodes_ > kMaxNodes) {
      throw ConfigError(label_ + ": more than " + std::to_string(kMaxNodes) + " YAML nodes (aliases expanded)");
    }
    if (depth > kMaxDepth) fail(n, key, "nested deeper than " + std::to_string(kMaxDepth) + " levels");
    if (n.IsScalar()) {
      if (!isValidUtf8(n.Scalar())) fail(n, key, "expected valid UTF-8 text, got bytes that are not");
      return;
    }
    if (n.IsSequence()) {
      std::size_t i = 0;
      for (const YAML::Node& item : n) walk(item, key + "[" + std::to_string(i++) + "]", depth + 1);
      return;
    }
    if (!n.IsMap()) return;
    std::map<std::string, int> seen;  // key -> line
    for (auto it = n.begin(); it != n.end(); ++it) {
      if (!it->first.IsScalar()) {
        fail(it->first, key, "expected plain names as keys, got " + std::string(it->first.IsMap() ? "a mapping" : "a list"));
      }
      const std::string& name = it->first.Scalar();
      const std::string child = key.empty() ? name : key + "." + name;
      if (!isValidUtf8(name)) fail(it->first, key, "expected keys in valid UTF-8, got bytes that are not");
      const auto [at, inserted] = seen.emplace(name, it->first.Mark().line + 1);
      if (!inserted) {
        fail(it->first, child,
             "given twice" + (has_lines_ ? " (first at line " + std::to_string(at->second) + ")" : std::string()));
      }
      walk(it->second, child, depth + 1);
    }
  }

 private:
  static constexpr int kMaxDepth = 64;
  static constexpr std::size_t kMaxNodes = 1000000;

  [[noreturn]] void fail(const YAML::Node& n, const std::string& key, const std::string& what) const {
    std::string w = label_;
    if (has_lines_ && n.Mark().line >= 0) w += ":" + std::to_string(n.Mark().line + 1);
    throw ConfigError(w + (key.empty() ? std::string() : ": key '" + clipText(key) + "'") + ": " + what);
  }

  std::string label_;
  bool has_lines_;
  std::size_t nodes_ = 0;
};

}  // namespace

bool isValidUtf8(const std::string& text) {
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t n = utf8Length(text, i);
    if (n == 0) return false;
    i += n;
  }
  return true;
}

std::string clipText(const std::string& text, std::size_t max_chars) {
  std::string out;
  std::size_t i = 0;
  while (i < text.size() && out.size() < max_chars) {
    const std::size_t n = utf8Length(text, i);
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (n == 0 || (n == 1 && (c < 0x20 || c == 0x7F))) {
      out += '?';
      ++i;
    } else {
      out.append(text, i, n);
      i += n;
    }
  }
  if (i < text.size()) out += "... (" + std::to_string(text.size()) + " bytes)";
  return out;
}

std::string inputFileProblem(const std::filesystem::path& path) {
  if (path.empty()) return "empty path";
  // The kernel's limits (PATH_MAX 4096, NAME_MAX 255), named before the kernel answers ENAMETOOLONG.
  if (path.native().size() >= 4096) return "path too long (" + std::to_string(path.native().size()) + " bytes)";
  for (const std::filesystem::path& part : path) {
    if (part.native().size() > 255) return "path too long (a name of " + std::to_string(part.native().size()) + " bytes)";
  }
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory && ec != std::errc::not_a_directory) {
    if (ec == std::errc::too_many_symbolic_link_levels) return "a loop of symbolic links";
    if (ec == std::errc::filename_too_long) return "path too long";
    if (ec == std::errc::permission_denied) return "permission denied";
    return "cannot read (" + ec.message() + ")";
  }
  switch (st.type()) {
    case std::filesystem::file_type::not_found:
      return "not found";
    case std::filesystem::file_type::regular:
      break;
    case std::filesystem::file_type::directory:
      return "a directory, not a file";
    case std::filesystem::file_type::fifo:
      return "a FIFO, not a regular file";
    case std::filesystem::file_type::socket:
      return "a socket, not a regular file";
    case std::filesystem::file_type::character:
    case std::filesystem::file_type::block:
      return "a device, not a regular file";
    default:
      return "not a regular file";
  }
  if (::access(path.c_str(), R_OK) != 0) return "not readable (" + std::generic_category().message(errno) + ")";
  return "";
}

std::string readInputFile(const std::filesystem::path& path) {
  const std::string where = clipText(path.string(), 200);
  if (const std::string problem = inputFileProblem(path); !problem.empty()) throw ConfigError(where + ": " + problem);
  // O_NONBLOCK: should the file have become a FIFO since the check, open does not wait for a writer.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) throw ConfigError(where + ": cannot open (" + std::generic_category().message(errno) + ")");
  std::string text;
  std::array<char, 65536> buf{};
  for (;;) {
    const ssize_t n = ::read(fd, buf.data(), buf.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int err = errno;
      ::close(fd);
      throw ConfigError(where + ": cannot read (" + std::generic_category().message(err) + ")");
    }
    if (n == 0) break;
    text.append(buf.data(), static_cast<std::size_t>(n));
    if (text.size() > kMaxInputFileBytes) {
      ::close(fd);
      throw ConfigError(where + ": larger than " + std::to_string(kMaxInputFileBytes >> 20) + " MiB, not an input file");
    }
  }
  ::close(fd);
  return text;
}

void checkYamlDocument(const YAML::Node& root, const std::string& label, bool has_lines) {
  DocumentCheck(label, has_lines).walk(root, "", 0);
}

namespace {

/// YAML text to a node; a syntax error (or a document yaml-cpp refuses) is a ConfigError at its line.
YAML::Node parseYamlText(const std::string& text, const std::string& label) {
  if (text.find('\0') != std::string::npos) {
    throw ConfigError(label + ":" + std::to_string(1 + std::count(text.begin(), text.begin() + text.find('\0'), '\n')) +
                      ": a NUL byte: not a YAML text file");
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    const std::string line = e.mark.line >= 0 ? ":" + std::to_string(e.mark.line + 1) : std::string();
    throw ConfigError(label + line + ": YAML syntax error: " + clipText(e.msg));
  }
  checkYamlDocument(root, label);
  return root;
}

}  // namespace

YAML::Node loadYamlFile(const std::filesystem::path& path) {
  return parseYamlText(readInputFile(path), clipText(path.string(), 200));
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
  throw ConfigError(where(node) + ": key '" + clipText(dotted(key)) + "': expected " + expected + ", got " +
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
  vector3(key, n, range, value);
}

void FieldReader::field(const char* key, Eigen::Vector2d& value, Range range) {
  known_.insert(key);
  const YAML::Node n = lookup(key);
  if (!n) return;
  vectorN(key, n, range, value.data(), 2);
}

void FieldReader::vector3(const char* key, const YAML::Node& n, Range range, Eigen::Vector3d& value) const {
  vectorN(key, n, range, value.data(), 3);
}

void FieldReader::vectorN(const char* key, const YAML::Node& n, Range range, double* value, std::size_t count) const {
  const std::string expected = "a list of " + std::to_string(count) + " numbers, each " + describeRange(range).substr(2);
  if (!n.IsSequence() || n.size() != count) fail(key, n, expected);
  for (std::size_t i = 0; i < count; ++i) {
    const YAML::Node e = n[i];
    if (!e.IsScalar()) fail(key, n, expected);
    double x = 0.0;
    try {
      x = e.as<double>();
    } catch (const YAML::Exception&) {
      fail(key, e, expected);
    }
    if (!range.contains(x)) fail(key, e, expected);
    value[i] = x;
  }
}

void FieldReader::field(const char* key, std::vector<Eigen::Vector3d>& value, Range range) {
  known_.insert(key);
  const YAML::Node n = lookup(key);
  if (!n) return;
  if (n.IsNull()) {
    value.clear();
    return;
  }
  if (!n.IsSequence()) fail(key, n, "a list of points, each a list of 3 numbers");
  std::vector<Eigen::Vector3d> points;
  // By iterator: yaml-cpp counts a sequence's size and finds its i-th item by walking it, so an
  // indexed loop reads n points in n^2 time.
  std::size_t i = 0;
  for (auto it = n.begin(); it != n.end(); ++it, ++i) {
    const YAML::Node item = *it;
    // Each point read as a 3-vector field of a one-key mapping, so its errors name the index.
    // Errors name the index. (Read in place: copying the item into a mapping of its own would
    // merge the whole document's node memory into it, once per point.)
    const std::string item_key = std::string(key) + "[" + std::to_string(i) + "]";
    if (!item.IsSequence()) fail(item_key.c_str(), item, "a list of 3 numbers");
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    vector3(item_key.c_str(), item, range, p);
    points.push_back(p);
  }
  value = points;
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

void FieldReader::choice(const char* key, std::string& value, const std::vector<std::string>& choices) {
  known_.insert(key);
  const YAML::Node n = lookup(key);
  if (!n) return;
  std::string expected = "one of";
  for (const std::string& c : choices) expected += " " + c;
  if (!n.IsScalar()) fail(key, n, expected);
  for (const std::string& c : choices) {
    if (n.Scalar() == c) {
      value = c;
      return;
    }
  }
  fail(key, n, expected);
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
  if (const std::string problem = inputFileProblem(p); !problem.empty()) {
    fail(key, n, "a readable file (" + clipText(p.string()) + ": " + problem + ")");
  }
  value = p.string();
}

void FieldReader::tableName(const char* key, std::string& value, std::string* where_set) {
  field(key, value);
  if (const YAML::Node n = lookup(key); n && where_set != nullptr) *where_set = where(n);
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
      throw ConfigError(where(it->first) + ": key '" + clipText(dotted(key)) + "': expected names (strings) as keys");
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

void FieldReader::section(const char* key, RotorsConfig& rotors) {
  known_.insert(key);
  const YAML::Node child = lookup(key);
  if (!child) return;
  const std::string n_max = std::to_string(kMaxRotors);
  if (child.IsSequence()) {
    std::vector<RotorSpec> items;
    std::size_t i = 0;
    for (auto it = child.begin(); it != child.end(); ++it, ++i) {
      const YAML::Node item = *it;
      const std::string item_key = std::string(key) + "[" + std::to_string(i) + "]";
      if (!item.IsMap()) fail(item_key.c_str(), item, "a rotor: a mapping with position_m and spin");
      for (const char* required : {"position_m", "spin"}) {
        if (!item[required]) {
          fail(item_key.c_str(), item,
               std::string("a rotor with ") + required + " (position_m: hub [x, y, z] in B, m; spin: ccw | cw)");
        }
      }
      RotorSpec r = rotors.shared;  // what the item leaves out: the section's coefficients
      FieldReader sub(item, dotted(item_key.c_str()), origin_);
      r.fields(sub);
      sub.finish();
      items.push_back(r);
    }
    if (items.size() < 2 || items.size() > static_cast<std::size_t>(kMaxRotors)) {
      fail(key, child, "a list of 2 to " + n_max + " rotors (it has " + std::to_string(items.size()) + ")");
    }
    rotors.layout = RotorLayout::List;
    rotors.list = std::move(items);
    return;
  }
  if (child.IsMap() && !origin_.has_lines && rotors.layout == RotorLayout::List && !child["layout"]) {
    // --set robot.rotors.INDEX.KEY=VALUE on a robot that lists its rotors.
    list(key, rotors.list);
    if (rotors.list.size() > static_cast<std::size_t>(kMaxRotors)) fail(key, child, "at most " + n_max + " rotors");
    return;
  }
  if (!child.IsMap()) fail(key, child, "a mapping (layout, arm_length_m, k_f, ...) or a list of rotors");
  if (rotors.layout == RotorLayout::List && !child["layout"]) {
    fail(key, child,
         "a list of rotors (the robot lists its rotors one by one; a mapping here needs a layout: x4 x6 x8 +4 +6 +8)");
  }
  FieldReader sub(child, dotted(key), origin_);
  rotors.fields(sub);
  sub.finish();
  if (rotors.layout != RotorLayout::List) rotors.list.clear();
}

namespace {

/// Levenshtein distance of two key names (short: a row of costs is enough).
std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

}  // namespace

void FieldReader::finish() const {
  if (!map_ || !map_.IsMap()) return;
  // A section of many keys lists the nearest few by spelling, so that the message stays short.
  constexpr std::size_t kListAll = 12, kNearest = 5;
  for (auto it = map_.begin(); it != map_.end(); ++it) {
    const std::string k = it->first.IsScalar() ? it->first.Scalar() : std::string("?");
    if (known_.count(k)) continue;
    std::string expected;
    if (known_.size() <= kListAll) {
      expected = "one of";
      for (const std::string& kk : known_) expected += " " + kk;
    } else {
      std::vector<std::pair<std::size_t, std::string>> by_distance;
      for (const std::string& kk : known_) by_distance.emplace_back(editDistance(k.substr(0, 64), kk), kk);
      std::sort(by_distance.begin(), by_distance.end());
      expected = "one of the " + std::to_string(known_.size()) + " keys here (docs/reference.md), the nearest:";
      for (std::size_t i = 0; i < kNearest; ++i) expected += " " + by_distance[i].second;
    }
    if (!unknown_note_.empty()) expected += "; " + unknown_note_;
    throw ConfigError(where(it->first) + ": unknown key '" + clipText(dotted(k.c_str())) + "' (expected " + expected + ")");
  }
}

void FieldReader::saws(const char* one_key, const char* list_key, std::vector<SawConfig>& saws) {
  known_.insert(one_key);
  const YAML::Node one = lookup(one_key);
  const YAML::Node list = lookup(list_key);
  if (one && list) {
    fail(list_key, list, std::string("either ") + one_key + ": (one saw) or " + list_key + ": (a list), not both");
  }
  if (one) {
    if (!one.IsMap()) fail(one_key, one, "a mapping of the saw's keys");
    if (saws.size() > 1) {
      fail(one_key, one, std::string("a blade's keys as ") + dotted(list_key) + ".INDEX.KEY (the robot has " +
                             std::to_string(saws.size()) + " saws)");
    }
    if (saws.empty()) saws.emplace_back();
    FieldReader sub(one, dotted(one_key), origin_);
    saws.front().fields(sub);
    sub.finish();
    return;
  }
  this->list(list_key, saws);
  if (list && saws.size() > kMaxSaws) {
    fail(list_key, list, "at most " + std::to_string(kMaxSaws) + " saws (it has " + std::to_string(saws.size()) + ")");
  }
}

// ---------------------------------------------------------------- writer

void FieldWriter::section(const char* key, RotorsConfig& rotors) {
  out_ << YAML::Key << key << YAML::Value;
  if (rotors.layout != RotorLayout::List) {
    out_ << YAML::BeginMap;
    rotors.fields(*this);
    out_ << YAML::EndMap;
    return;
  }
  out_ << YAML::BeginSeq;
  for (RotorSpec& r : rotors.list) {
    out_ << YAML::BeginMap;
    r.fields(*this);
    out_ << YAML::EndMap;
  }
  out_ << YAML::EndSeq;
}

void FieldWriter::saws(const char* one_key, const char* list_key, std::vector<SawConfig>& saws) {
  if (saws.size() == 1) {
    section(one_key, saws.front());
  } else {
    list(list_key, saws);
  }
}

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
void FieldWriter::field(const char* key, const Eigen::Vector2d& value, Range) {
  out_ << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < 2; ++i) out_ << formatValue(value[i]);
  out_ << YAML::EndSeq;
}
void FieldWriter::field(const char* key, const std::vector<Eigen::Vector3d>& value, Range) {
  out_ << YAML::Key << key << YAML::Value;
  if (value.empty()) out_ << YAML::Flow;  // "[]" on the key's line
  out_ << YAML::BeginSeq;
  for (const Eigen::Vector3d& p : value) {
    out_ << YAML::Flow << YAML::BeginSeq;
    for (int i = 0; i < 3; ++i) out_ << formatValue(p[i]);
    out_ << YAML::EndSeq;
  }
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
void FieldWriter::path(const char* key, const std::string& value, const std::string*) {
  if (value.empty()) {
    field(key, value);
    return;
  }
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::absolute(value, ec);
  field(key, ec ? value : p.lexically_normal().string());
}
void FieldWriter::choice(const char* key, const std::string& value, std::initializer_list<const char*>) {
  out_ << YAML::Key << key << YAML::Value << value;
}
void FieldWriter::choice(const char* key, const std::string& value, const std::vector<std::string>&) {
  out_ << YAML::Key << key << YAML::Value << value;
}

// ---------------------------------------------------------------- scenario

namespace {

/// "--set KEY=VALUE" for messages, the value cut short.
std::string setLabel(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos) return "--set " + clipText(assignment);
  return "--set " + clipText(assignment.substr(0, eq)) + "=" + clipText(assignment.substr(eq + 1));
}

/// The YAML value of an override's text. Numbers, booleans, flow lists and mappings ([...], {...})
/// and quoted strings are YAML; other text holding what YAML would read as a comment (" #") or a
/// mapping ("a: b") is kept whole as a string, as a user typing `--set name=tuned run #3` means it.
YAML::Node overrideValue(const std::string& text) {
  const std::size_t first = text.find_first_not_of(" \t");
  const bool yaml_syntax = first != std::string::npos && std::strchr("[{\"'", text[first]) != nullptr;
  const bool would_lose_text = text.find('#') != std::string::npos || text.find(": ") != std::string::npos ||
                               (!text.empty() && text.back() == ':');
  if (!yaml_syntax && would_lose_text) return YAML::Node(text);
  return YAML::Load(text);
}

/// Builds {a: {b: VALUE}} from "a.b=VALUE"; VALUE is parsed as YAML (numbers, lists, strings).
YAML::Node setOverride(const std::string& assignment) {
  const std::string label = setLabel(assignment);
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError(label + ": expected KEY=VALUE (e.g. branch.diameter_m=0.03)");
  }
  const std::string key = assignment.substr(0, eq);
  if (!isValidUtf8(assignment)) throw ConfigError(label + ": expected valid UTF-8 text, got bytes that are not");
  YAML::Node value;
  try {
    value = overrideValue(assignment.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw ConfigError(label + ": value is not valid YAML: " + clipText(e.msg));
  }
  checkYamlDocument(value, label + ": key '" + clipText(key) + "'", false);
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string p; std::getline(ss, p, '.');) {
    if (p.empty()) throw ConfigError(label + ": empty component in key '" + clipText(key) + "'");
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
    Origin set_origin{setLabel(a), std::filesystem::current_path(), false};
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

namespace {

/// Bad input in a scenario: throws ConfigError naming the scenario and the key.
struct Reject {
  const std::string& label;
  [[noreturn]] void operator()(const std::string& key, const std::string& msg) const {
    throw ConfigError(label + ": key '" + key + "': " + clipText(msg, 300));  // values echoed inside cut short
  }
  [[noreturn]] void raw(const std::string& msg) const { throw ConfigError(label + ": " + msg); }
};

/// The rates divide one another.
void validateRates(const Scenario& s, const Reject& bad) {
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
}

/// The robot can fly.
void validateRobot(const Scenario& s, const Reject& bad) {
  const std::vector<RotorSpec> rotors = s.robot.rotors.rotors();
  const bool listed = s.robot.rotors.layout == RotorLayout::List;
  for (std::size_t i = 0; i < rotors.size(); ++i) {
    if (rotors[i].omega_min_radps >= rotors[i].omega_max_radps) {
      bad(listed ? "robot.rotors[" + std::to_string(i) + "].omega_min_radps" : std::string("robot.rotors.omega_min_radps"),
          "expected less than omega_max_radps");
    }
  }
  try {
    const control::RotorMixer geometry(rotors);  // makes all four of thrust, roll, pitch, yaw
  } catch (const std::invalid_argument& e) {
    bad("robot.rotors", std::string("expected rotors that can fly: ") + e.what());
  }
  // Identical rotors compare with one's F_max; a mixed set with their mean.
  const auto n = static_cast<double>(rotors.size());
  double f_max_N = rotors.front().thrustMax_N();
  bool identical = true;
  double f_max_sum_N = 0.0;
  for (const RotorSpec& r : rotors) {
    identical = identical && r.thrustMax_N() == f_max_N;
    f_max_sum_N += r.thrustMax_N();
  }
  if (!identical) f_max_N = f_max_sum_N / n;
  const double hover_per_rotor_N = s.robot.mass_kg * s.plant.mass_scale * s.physics.gravity_mps2 / n;
  for (std::size_t i = 0; i < s.disturbance.rotor_faults.size(); ++i) {
    const int r = s.disturbance.rotor_faults[i].rotor;
    if (r > static_cast<int>(rotors.size())) {
      bad("disturbance.rotor_faults[" + std::to_string(i) + "].rotor",
          "expected a rotor of the robot, an integer in [1, " + std::to_string(rotors.size()) + "] (it has " +
              std::to_string(rotors.size()) + " rotors), got " + std::to_string(r));
    }
  }
  if (hover_per_rotor_N >= 0.95 * f_max_N) {
    bad("robot.mass_kg", "the rotors cannot lift it: hover needs " + formatValue(hover_per_rotor_N) +
                             " N per rotor, F_max is " + formatValue(f_max_N) + " N");
  }
  if (s.robot.mesh.empty()) bad("robot.mesh", "expected a mesh file path in the robot file");
}

/// The controller's configs and their rules beyond the ranges (g1 > g2 per axis, ...).
void validateController(const Scenario& s, const Reject& bad) {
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
    bad.raw("controller." + std::string(e.what()));
  }
}

/// Where a key was set, for a check after reading: the file and line (or the --set, after the
/// scenario it applies to) that where_set recorded, the scenario alone for a default.
std::string whereSet(const std::string& label, const std::string& where_set) {
  if (where_set.empty()) return label;
  if (where_set.compare(0, label.size(), label) != 0) return label + ": " + where_set;
  return where_set;
}

/// A species name not in the table: bad input at the line that gave it, with every name it could be.
template <class Table>
void checkSpecies(const Table& table, const std::string& name, const std::string& where_set, const std::string& key,
                  const Scenario& s, const Reject& bad) {
  if (table.count(name)) return;
  std::string names;
  for (const auto& [known, sp] : table) names += " " + known;
  throw ConfigError(whereSet(bad.label, where_set) + ": key '" + key + "': expected one of" + names + " (from " +
                    clipText(s.cutting.species_file, 200) + "), got '" + clipText(name) + "'");
}

/// The species table the scenario names; a file that is not one is named by its key too.
auto speciesTableFor(const Scenario& s, const Reject& bad) {
  try {
    return loadSpeciesTable(s.cutting.species_file);
  } catch (const ConfigError& e) {
    bad("cutting.species_file", std::string("a species table (") + e.what() + ")");
  }
  return decltype(loadSpeciesTable(s.cutting.species_file)){};  // not reached: bad() throws
}

/// The robot's saws as a mission that cuts needs them: at least one and at most max_saws, each with
/// its blade mesh and a valid blade (keys robot.saw.* for one, robot.saws[i].* for several).
void validateSaws(const Scenario& s, const Reject& bad, const char* mission, std::size_t max_saws) {
  const std::vector<SawConfig>& saws = s.robot.saws;
  if (saws.empty()) bad("robot.saws", std::string("a saw, required for ") + mission + " (the robot has none)");
  if (saws.size() > max_saws) {
    bad("robot.saws", "at most " + std::to_string(max_saws) + " saw(s) for " + mission + " (the robot has " +
                          std::to_string(saws.size()) + ")");
  }
  for (std::size_t i = 0; i < saws.size(); ++i) {
    const std::string prefix = saws.size() == 1 ? "robot.saw" : "robot.saws[" + std::to_string(i) + "]";
    if (saws[i].blade_mesh.empty()) bad(prefix + ".blade_mesh", std::string("required for ") + mission);
    // The cut's geometry (the rim ahead of the centre, "seen from above" for the spin) needs a blade
    // nearer level than upright.
    const Eigen::Vector3d& axis = saws[i].spin_axis_B;
    const double axis_norm = axis.norm();
    if (!(axis_norm > 1e-9) || !std::isfinite(axis_norm) || axis.z() / axis_norm < 0.5) {
      char got[96];
      std::snprintf(got, sizeof got, "[%.6g, %.6g, %.6g]", axis.x(), axis.y(), axis.z());
      bad(prefix + ".spin_axis_B", std::string("expected a direction in B within 60 deg of +z_B (got ") + got + ")");
    }
    try {
      saws[i].blade.validate();
    } catch (const std::invalid_argument& e) {
      std::string what = e.what();  // "saw.KEY = ...: expected ..."
      if (what.rfind("saw.", 0) == 0) what.erase(0, 4);
      bad.raw(prefix + "." + what);
    }
  }
}

/// What a cut mission needs.
void validateCut(const Scenario& s, const Reject& bad) {
  if (s.mission.type == "cut") {
    if (s.cutting.species_file.empty()) {
      bad("cutting.species_file", "required for a cut mission (e.g. ../assets/wood_species.yaml)");
    }
    checkSpecies(speciesTableFor(s, bad), s.branch.species, s.branch.species_where, "branch.species", s, bad);
    validateSaws(s, bad, "a cut mission", kMaxSaws);
    if (s.branch.cut_height_m >= s.branch.length_m.value_or(1e9)) {
      bad("branch.cut_height_m", "expected less than branch.length_m");
    }
  }
}

/// What a pruning job needs: a tree with branches, the cutting model for each, a line of two or more
/// points; and a tree or a line given with any other mission is an error, not a silent no-op.
void validateJob(const Scenario& s, const Reject& bad) {
  const bool corridor = s.mission.type == "clear_corridor";
  if (s.tree.generator.branches > 0 && !corridor && s.mission.type != "pruning_job") {
    bad("tree.generator.branches", "only read with mission.type pruning_job or clear_corridor");
  }
  if (s.mission.type != "pruning_job" && !corridor) {
    if (!s.tree.branches.empty()) bad("tree.branches", "only read with mission.type pruning_job or clear_corridor");
    if (!s.power_line.points_m.empty()) {
      bad("power_line.points_m", "only read with mission.type pruning_job or clear_corridor");
    }
    return;
  }
  if (corridor) {
    if (s.tree.branches.empty() && s.tree.generator.branches == 0) {
      bad("tree.generator.branches", "required for clearing a corridor: generated branches, tree.branches or both");
    }
    if (s.power_line.points_m.size() < 2) bad("power_line.points_m", "required for clearing a corridor: two or more points");
    try {
      validateGenerator(s.tree.generator);
    } catch (const std::invalid_argument& e) {
      bad.raw(e.what());
    }
    if (s.corridor.clearance_m < s.power_line.clearance_m) {
      bad("corridor.clearance_m", "expected at least power_line.clearance_m (" + formatValue(s.power_line.clearance_m) +
                                      " m), got " + formatValue(s.corridor.clearance_m));
    }
  } else {
    if (s.tree.branches.empty() && s.tree.generator.branches == 0) {
      bad("tree.branches", "required for a pruning job: a list of at least one branch, or tree.generator.branches");
    }
    try {
      validateGenerator(s.tree.generator);
    } catch (const std::invalid_argument& e) {
      bad.raw(e.what());
    }
  }
  if (s.cutting.species_file.empty()) {
    bad("cutting.species_file", "required for a pruning job (e.g. ../assets/wood_species.yaml)");
  }
  validateSaws(s, bad, "a pruning job", kMaxSaws);
  const auto table = speciesTableFor(s, bad);
  if (s.tree.generator.branches > 0) {
    checkSpecies(table, s.tree.generator.species, s.tree.generator.species_where, "tree.generator.species", s, bad);
  }
  for (std::size_t i = 0; i < s.tree.branches.size(); ++i) {
    const TreeBranchConfig& b = s.tree.branches[i];
    const std::string key = "tree.branches." + std::to_string(i);
    checkSpecies(table, b.species, b.species_where, key + ".species", s, bad);
    const double length_m = b.length_m.value_or(cutting::allometricLength_m(b.diameter_m));
    if (!corridor && b.cut_height_m >= length_m) {  // a corridor's mission picks its own cuts
      bad(key + ".cut_height_m", "expected less than the branch's length (" + formatValue(length_m) + " m), got " +
                                     formatValue(b.cut_height_m));
    }
    if (!b.mesh.empty()) {
      try {
        (void)assets::loadMeshFile(b.mesh);
      } catch (const assets::AssetError& e) {
        bad(key + ".mesh", "expected a readable triangle mesh: " + clipText(e.what(), 240));
      }
    }
  }
  const std::size_t n = s.power_line.points_m.size();
  if (n == 1) bad("power_line.points_m", "expected two or more points (or none: no line), got one");
  for (std::size_t i = 1; i < n; ++i) {
    if ((s.power_line.points_m[i] - s.power_line.points_m[i - 1]).norm() < 1e-6) {
      bad("power_line.points_m[" + std::to_string(i) + "]", "expected a point apart from the one before it");
    }
  }
}

/// Disturbances and references.
void validateTimeline(const Scenario& s, const Reject& bad) {
  for (std::size_t i = 0; i < s.disturbance.torque_steps.size(); ++i) {
    if (s.disturbance.torque_steps[i].end_s < s.disturbance.torque_steps[i].start_s) {
      bad("disturbance.torque_steps[" + std::to_string(i) + "].end_s", "expected end_s >= start_s");
    }
  }
  // The eased sine's acceleration grows as 1 / fade_in_s^2: below a millisecond it overflows.
  const std::pair<const char*, const AxisReference*> axes[] = {
      {"roll", &s.reference.roll}, {"pitch", &s.reference.pitch}, {"yaw", &s.reference.yaw}};
  for (const auto& [axis, r] : axes) {
    if (r->fade_in_s > 0.0 && r->fade_in_s < 1e-3) {
      bad(std::string("reference.") + axis + ".fade_in_s",
          "expected 0 (none) or at least 0.001 s, got " + formatValue(r->fade_in_s));
    }
  }
}

/// Says a mesh finding that is not fatal on stderr, once per key and file in a process (a sweep
/// validates the same scenario many times).
void warnMesh(const std::string& label, const std::string& key, const std::string& path, const std::string& msg) {
  static std::mutex mutex;
  static std::set<std::string> said;
  const std::lock_guard<std::mutex> lock(mutex);
  if (!said.insert(key + '\n' + path + '\n' + msg).second) return;
  std::cerr << "skyprune: warning: " << label << ": key '" << key << "': " << clipText(msg, 300) << "\n";
}

/// A mesh's findings: the first error is bad input naming its key, the warnings are said.
void report(const assets::MeshFindings& f, const std::string& key, const std::string& path, const Reject& bad) {
  if (!f.ok()) bad(key, f.errors.front());
  for (const std::string& w : f.warnings) warnMesh(bad.label, key, path, w);
}

/// Every mesh read now, so that a file assimp cannot read is bad input naming its key, and checked
/// against what it stands for (assets/mesh_check.h): finite, not degenerate, closed (or a
/// warning), of a plausible size, a branch as thick at the cut as branch.diameter_m, an airframe
/// with its rotors where the robot file has them and holding the saw.
void validateMeshes(const Scenario& s, const Reject& bad) {
  auto load = [&](const std::string& key, const std::string& path, double scale) {
    try {
      return assets::scaledMesh(assets::loadMeshFile(path), scale);
    } catch (const assets::AssetError& e) {
      bad(key, "expected a readable triangle mesh: " + clipText(e.what(), 240));
    }
  };
  const RobotConfig& r = s.robot;
  if (!r.mesh.empty()) {
    assets::AirframeMeshSpec spec;
    spec.rotor_hubs_m = rotorPositions_B(r.rotors.rotors());
    spec.arm_length_m = r.rotors.arm_length_m;  // L; a list's: the farthest hub from the centre
    if (r.rotors.layout == RotorLayout::List) {
      spec.arm_length_m = 0.0;
      for (const Eigen::Vector3d& hub : spec.rotor_hubs_m) spec.arm_length_m = std::max(spec.arm_length_m, hub.head<2>().norm());
    }
    spec.contact_point_m = r.contact_point_m;
    if (!r.saws.empty()) {  // blade 0 held by the arm; a robot without a saw holds none
      spec.blade_centre_m = r.saw().blade_centre_m;
      spec.blade_radius_m = r.saw().blade.blade_radius_m;
    } else {
      spec.blade_centre_m = r.contact_point_m;
      spec.blade_radius_m = std::numeric_limits<double>::infinity();
    }
    const std::string hint = "set robot.mesh_scale: " + formatValue(0.001 * r.mesh_scale);
    report(assets::checkAirframeMesh(load("robot.mesh", r.mesh, r.mesh_scale), spec, hint), "robot.mesh", r.mesh, bad);
  }
  if (!r.propeller_mesh.empty()) {
    const auto parts = load("robot.propeller_mesh", r.propeller_mesh, r.propeller_mesh_scale);
    assets::MeshFindings f = assets::checkMeshGeometry(parts, false);  // video only: a flat disc is fine
    if (f.ok()) {
      double arm_m = r.rotors.arm_length_m;
      if (r.rotors.layout == RotorLayout::List) {
        arm_m = 0.0;
        for (const RotorSpec& rotor : r.rotors.rotors()) arm_m = std::max(arm_m, rotor.position_m.head<2>().norm());
      }
      f.append(assets::checkMeshSize(parts, "a propeller on " + formatValue(arm_m) + " m arms", 0.1 * arm_m, 2.0 * arm_m,
                                     "set robot.propeller_mesh_scale: " + formatValue(0.001 * r.propeller_mesh_scale)));
    }
    report(f, "robot.propeller_mesh", r.propeller_mesh, bad);
  }
  for (std::size_t i = 0; i < r.saws.size(); ++i) {
    const SawConfig& saw = r.saws[i];
    const std::string prefix = r.saws.size() == 1 ? "robot.saw." : "robot.saws[" + std::to_string(i) + "].";
    const double R = saw.blade.blade_radius_m;
    const std::pair<std::string, const std::string*> blades[] = {{prefix + "blade_mesh", &saw.blade_mesh},
                                                                 {prefix + "blade_marks_mesh", &saw.blade_marks_mesh}};
    for (const auto& [key, path] : blades) {
      if (path->empty()) continue;
      const bool collides = path == &saw.blade_mesh;  // the marks are drawn only
      const auto parts = load(key, *path, saw.blade_mesh_scale);
      assets::MeshFindings f = assets::checkMeshGeometry(parts, collides);
      if (f.ok()) {
        f.append(assets::checkMeshSize(parts, "a blade of radius " + formatValue(R) + " m", collides ? R : 0.1 * R,
                                       4.0 * R, "set " + prefix + "blade_mesh_scale: " + formatValue(0.001 * saw.blade_mesh_scale)));
      }
      report(f, key, *path, bad);
    }
  }
  if (!s.branch.mesh.empty()) {
    assets::BranchMeshSpec spec;
    spec.diameter_m = s.branch.diameter_m;
    spec.tip_diameter_m = s.branch.tip_diameter_m.value_or(s.branch.diameter_m / 3.0);
    spec.cut_height_m = s.branch.cut_height_m;
    spec.length_m = s.branch.length_m.value_or(cutting::allometricLength_m(s.branch.diameter_m));
    const std::string hint = "set branch.mesh_scale: " + formatValue(0.001 * s.branch.mesh_scale);
    report(assets::checkBranchMesh(load("branch.mesh", s.branch.mesh, s.branch.mesh_scale), spec, hint),
           "branch.mesh", s.branch.mesh, bad);
  }
  for (std::size_t i = 0; i < s.tree.branches.size(); ++i) {
    const TreeBranchConfig& b = s.tree.branches[i];
    if (b.mesh.empty()) continue;
    const std::string key = "tree.branches." + std::to_string(i) + ".mesh";
    assets::BranchMeshSpec spec;
    spec.diameter_m = b.diameter_m;
    spec.tip_diameter_m = b.tip_diameter_m.value_or(b.diameter_m / 3.0);
    spec.cut_height_m = b.cut_height_m;
    spec.length_m = b.length_m.value_or(cutting::allometricLength_m(b.diameter_m));
    spec.diameter_key = "tree.branches." + std::to_string(i) + ".diameter_m";
    const std::string hint = "set " + key + "_scale: " + formatValue(0.001 * b.mesh_scale);
    report(assets::checkBranchMesh(load(key, b.mesh, b.mesh_scale), spec, hint), key, b.mesh, bad);
  }
}

/// The checks name outcomes a run can end with (the names themselves are checked as they are read).
void validateChecks(const Scenario& s, const Reject& bad) {
  if (s.checks.exit_status == ExitStatus::Running) {
    std::string ends;  // every name of the table but running's: how a run can end
    for (const EnumName<ExitStatus>& e : kExitStatusNames) {
      if (e.value != ExitStatus::Running) ends += std::string(ends.empty() ? "" : " ") + e.name;
    }
    bad("checks.exit_status", "expected how a run ends (" + ends + "), got 'running'");
  }
}

}  // namespace

void validateScenario(const Scenario& s, const std::string& label) {
  const Reject bad{label};
  validateRates(s, bad);
  validateRobot(s, bad);
  validateController(s, bad);
  validateCut(s, bad);
  validateJob(s, bad);
  validateTimeline(s, bad);
  validateMeshes(s, bad);
  validateChecks(s, bad);
  validatePluginController(s, label);
}

Scenario parseScenario(const std::string& yaml_text, const std::string& label, const std::filesystem::path& base_dir,
                       const std::vector<std::string>& sets) {
  // The label as messages show it: a NUL or a control character in it would cut or garble them.
  const std::string shown = clipText(label, 200);
  const YAML::Node root = parseYamlText(yaml_text, shown);
  Origin origin{shown, base_dir, true};
  Scenario s = readScenario(root, origin, sets);
  validateScenario(s, shown);
  return s;
}

Scenario loadScenario(const std::filesystem::path& path, const std::vector<std::string>& sets) {
  if (const std::string problem = inputFileProblem(path); !problem.empty()) {
    throw ConfigError("scenario file '" + clipText(path.string(), 200) + "': " + problem);
  }
  const YAML::Node root = loadYamlFile(path);
  const std::string label = clipText(path.string(), 200);
  Origin origin{label, path.parent_path(), true};
  Scenario s = readScenario(root, origin, sets);
  validateScenario(s, label);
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
