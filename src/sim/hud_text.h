// What the video's HUD says of a run's phase and its cut: pure functions of plain values, so that
// the phase logic is tested without rendering.
#pragma once

#include <string>

namespace skyprune::sim {

/// The HUD's phase text: the mission's phase, and for a mission with targets (a pruning job) the
/// target's index as summary.json and the job's top view count it, from 0:
/// "transit, branch 0 (branches 0-2)". target < 0: no target (the phase alone).
std::string phaseText(const std::string& phase, int target, int target_count);

/// The live cut as the HUD's status line sees it.
struct CutHudState {
  std::string phase;        ///< the mission's phase name (cut, back_off, transit, ...)
  bool engaged = false;     ///< the blade is in the wood
  bool separated = false;
  std::string separation;   ///< cut_through | snapped, when separated
  double separation_depth_fraction = 0.0;  ///< depth over diameter when it separated
  std::string failure;      ///< "" when none
};

/// The status line of a cut: "cut: in progress" only while the blade is in the wood or the mission
/// is in its cut phase; the outcome ("cut: snapped at 84 % depth", "cut: cut through", "cut: FAIL
/// stall") in the cut phase and the phases that end a cut (back_off, hover); nothing before the
/// blade reaches the wood (settle, spin_up, advance, transit) nor on a job's way home (return): "".
std::string cutStatusText(const CutHudState& s);

}  // namespace skyprune::sim
