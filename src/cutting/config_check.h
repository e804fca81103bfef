// Internal helper for the cutting configs' validate(): throws std::invalid_argument with a message
// naming the key, its value and what was expected, e.g.
// "saw.kerf_m = 0.001: expected kerf_m > plate_m (0.0014)". The cutting module keeps its own copy
// so that it depends on nothing but the standard library and Eigen.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace skyprune::cutting::detail {

[[noreturn]] inline void throwInvalid(const std::string& key, double value,
                                      const std::string& expected) {
  std::ostringstream msg;
  msg.precision(10);
  msg << key << " = " << value << ": expected " << expected;
  throw std::invalid_argument(msg.str());
}

inline void require(bool ok, const std::string& key, double value, const std::string& expected) {
  if (!ok) throwInvalid(key, value, expected);
}

}  // namespace skyprune::cutting::detail
