// The vocabulary of config structs, shared by every module that owns one (header-only: standard
// library and Eigen). A config struct lists its keys once, in `template <class V> void fields(V& v)`:
//
//   v.field("k1", k1, Range::positive());                  // a number (or Vector3d, each element)
//   v.choice("type", type, kEsoTypeNames);                  // an enum, by its names
//   v.section("eso", eso);                                  // a nested struct
//   v.tableName("species", species, &species_where);        // a name in a table read later
//
// The same list drives the scenario reader (with file, line and key in its errors), the writer of
// the expanded scenario, and validate() through checkFields() below, so a key's range is written in
// one place. Enums are enums past the input edge; their names live in one table next to them.
#pragma once

#include "common/config_check.h"

#include <Eigen/Core>

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace skyprune {

/// A numeric constraint on a key; readers report "expected ..." from it.
struct Range {
  double lo = -1e300;
  double hi = 1e300;
  bool lo_open = false;  ///< lo itself is not allowed
  bool hi_open = false;  ///< hi itself is not allowed
  static Range positive() { return {0.0, 1e300, true}; }
  static Range nonNegative() { return {0.0, 1e300, false}; }
  static Range closed(double a, double b) { return {a, b, false}; }
  static Range any() { return {}; }
  bool contains(double x) const {
    if (std::isnan(x)) return false;
    if (lo_open ? !(x > lo) : !(x >= lo)) return false;
    return hi_open ? x < hi : x <= hi;
  }
};

/// Shortest decimal that reads back as the same double (".inf", ".nan" as YAML spells them).
inline std::string formatValue(double x) {
  if (std::isinf(x)) return x > 0 ? ".inf" : "-.inf";
  if (std::isnan(x)) return ".nan";
  std::array<char, 64> buf{};
  auto [end, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), x);
  std::string s(buf.data(), end);
  // Keep floats recognisable as floats in YAML ("1" would read back the same, but "1.0" says more).
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

/// "a number in (0, 2]", "a number > 0", ...
inline std::string describeRange(Range r) {
  std::ostringstream os;
  const bool has_lo = r.lo > -1e299;
  const bool has_hi = r.hi < 1e299;
  if (has_lo && has_hi) {
    os << "a number in " << (r.lo_open ? "(" : "[") << formatValue(r.lo) << ", " << formatValue(r.hi)
       << (r.hi_open ? ")" : "]");
  } else if (has_lo) {
    os << "a number " << (r.lo_open ? "> " : ">= ") << formatValue(r.lo);
  } else if (has_hi) {
    os << "a number " << (r.hi_open ? "< " : "<= ") << formatValue(r.hi);
  } else {
    os << "a number";
  }
  return os.str();
}

/// One name of an enum value, as it is spelled in YAML, JSON and CSV.
template <class E>
struct EnumName {
  const char* name;
  E value;
};
template <class E, std::size_t N>
using EnumNames = std::array<EnumName<E>, N>;

/// The name of value in its table (the first entry's when it is not there, which a complete
/// table never allows).
template <class E, std::size_t N>
constexpr const char* nameOf(const EnumNames<E, N>& names, E value) {
  for (const EnumName<E>& n : names) {
    if (n.value == value) return n.name;
  }
  return names[0].name;
}

namespace detail {

/// A fields() visitor that checks each number against its range, throwing std::invalid_argument
/// "prefix.key = value: expected ..." (the message of validate()).
class FieldChecker {
 public:
  explicit FieldChecker(std::string prefix) : prefix_(std::move(prefix)) {}
  void field(const char* key, const double& value, Range range = Range::any()) const { check(key, value, range); }
  void field(const char* key, const std::optional<double>& value, Range range = Range::any()) const {
    if (value) check(key, *value, range);
  }
  void field(const char* key, const Eigen::Vector3d& value, Range range = Range::any()) const {
    for (int i = 0; i < 3; ++i) check((std::string(key) + "[" + std::to_string(i) + "]").c_str(), value[i], range);
  }
  void field(const char* key, const Eigen::Vector2d& value, Range range = Range::any()) const {
    for (int i = 0; i < 2; ++i) check((std::string(key) + "[" + std::to_string(i) + "]").c_str(), value[i], range);
  }
  void field(const char* key, const int& value, int lo, int hi) const {
    require(value >= lo && value <= hi, dotted(key), value, "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  void scaled(const char* key, const double& value, double scale, Range range) const { check(key, value / scale, range); }
  template <class T>
  void field(const char*, const T&) const {}  // bool, strings, seeds: no range
  template <class E, std::size_t N>
  void choice(const char*, const E&, const EnumNames<E, N>&) const {}
  template <class C>
  void choice(const char*, const std::string&, const C&) const {}
  template <class E, std::size_t N>
  void choice(const char*, const std::optional<E>&, const EnumNames<E, N>&) const {}
  template <class T>
  void path(const char*, const T&, std::string* = nullptr) const {}
  template <class T>
  void tableName(const char*, const T&, std::string* = nullptr) const {}
  template <class S>
  void section(const char* key, const S& s) const {
    FieldChecker sub(dotted(key));
    const_cast<S&>(s).fields(sub);
  }

 private:
  std::string dotted(const char* key) const { return prefix_.empty() ? key : prefix_ + "." + key; }
  void check(const char* key, double value, Range range) const {
    require(range.contains(value), dotted(key), value, describeRange(range));
  }
  std::string prefix_;
};

}  // namespace detail

/// Checks every number of s against the range its fields() gives; throws std::invalid_argument.
template <class S>
void checkFields(const S& s, const std::string& prefix) {
  detail::FieldChecker checker(prefix);
  const_cast<S&>(s).fields(checker);
}

}  // namespace skyprune
