// The name of a config or status value at the Python edge, whether the library holds it as a string,
// as an enum with a toString() (found by argument-dependent lookup), or as an enum with a name table.
#pragma once

#include "cutting/cut_engine.h"
#include "sim/config.h"

#include <string>
#include <type_traits>

namespace skyprune::python {

template <class T>
std::string valueText(const T& value) {
  if constexpr (std::is_convertible_v<const T&, std::string>) {
    return std::string(value);
  } else {
    return std::string(toString(value));
  }
}

inline std::string valueText(sim::ControllerType t) { return nameOf(sim::kControllerTypeNames, t); }
inline std::string valueText(cutting::SawState s) { return nameOf(cutting::kSawStateNames, s); }
inline std::string valueText(cutting::Separation s) { return nameOf(cutting::kSeparationNames, s); }

}  // namespace skyprune::python
