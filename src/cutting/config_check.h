// The cutting configs' validate() share the control module's helper (a header of the standard
// library alone): messages name the key, its value and what was expected, e.g.
// "saw.kerf_m = 0.001: expected kerf_m > plate_m (0.0014)".
#pragma once

#include "control/config_check.h"

namespace skyprune::cutting::detail {

using skyprune::control::detail::require;
using skyprune::control::detail::throwInvalid;

}  // namespace skyprune::cutting::detail
