// Internal helper for the config structs' validate() in control and cutting (header-only, standard
// library alone): throws std::invalid_argument with a message that names the key, its value and what
// was expected, e.g. "nftsm.g2 = 2.5: expected 1 < g2 < 2".
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace skyprune::detail {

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

}  // namespace skyprune::detail
