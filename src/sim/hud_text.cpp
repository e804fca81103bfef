#include "sim/hud_text.h"

#include <cstdio>

namespace skyprune::sim {

std::string phaseText(const std::string& phase, int target, int target_count) {
  if (target < 0) return phase;
  std::string s = phase + ", branch " + std::to_string(target);
  if (target_count > 1) s += " (branches 0-" + std::to_string(target_count - 1) + ")";
  return s;
}

std::string cutStatusText(const CutHudState& s) {
  const bool after_cut = s.phase == "cut" || s.phase == "back_off" || s.phase == "hover";
  if (!s.failure.empty()) return after_cut || s.engaged ? "cut: FAIL " + s.failure : "";
  if (s.separated) {
    if (!after_cut) return "";
    if (s.separation == "snapped") {
      char buf[64];
      std::snprintf(buf, sizeof buf, "cut: snapped at %.0f %% depth", 100.0 * s.separation_depth_fraction);
      return buf;
    }
    return s.separation == "cut_through" ? "cut: cut through" : "cut: " + s.separation;
  }
  if (s.engaged || s.phase == "cut") return "cut: in progress";
  return "";
}

}  // namespace skyprune::sim
