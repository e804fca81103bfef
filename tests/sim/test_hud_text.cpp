// What the video's HUD says: the phase with a job's branch counted from 0 as in summary.json, and
// the cut's status line only from the wood on.
#include "sim/hud_text.h"

#include <gtest/gtest.h>

#include <string>

using namespace skyprune::sim;

TEST(HudText, PhaseNamesAJobsBranchAsSummaryJsonDoes) {
  EXPECT_EQ(phaseText("cut", -1, 0), "cut");
  EXPECT_EQ(phaseText("transit", 0, 3), "transit, branch 0 (branches 0-2)");
  EXPECT_EQ(phaseText("cut", 2, 3), "cut, branch 2 (branches 0-2)");
  EXPECT_EQ(phaseText("cut", 0, 1), "cut, branch 0");
}

TEST(HudText, NoCutStatusBeforeTheBladeReachesTheWood) {
  for (const char* phase : {"settle", "spin_up", "advance", "transit"}) {
    CutHudState s;
    s.phase = phase;
    EXPECT_EQ(cutStatusText(s), "") << phase;
  }
}

TEST(HudText, InProgressWhileInTheWoodOrInTheCutPhase) {
  CutHudState s;
  s.phase = "cut";
  EXPECT_EQ(cutStatusText(s), "cut: in progress");
  s.phase = "advance";  // the blade bit before the sensor's lag ended the advance
  s.engaged = true;
  EXPECT_EQ(cutStatusText(s), "cut: in progress");
}

TEST(HudText, TheOutcomeAfterTheCutWithTheSnapsDepth) {
  CutHudState s;
  s.separated = true;
  s.separation = "snapped";
  s.separation_depth_fraction = 0.843;
  for (const char* phase : {"cut", "back_off", "hover"}) {
    s.phase = phase;
    EXPECT_EQ(cutStatusText(s), "cut: snapped at 84 % depth") << phase;
  }
  s.separation = "cut_through";
  s.phase = "back_off";
  EXPECT_EQ(cutStatusText(s), "cut: cut through");
  // A job's next branch, and its way home: the last cut's outcome is not this phase's.
  for (const char* phase : {"transit", "settle", "spin_up", "advance", "return"}) {
    s.phase = phase;
    EXPECT_EQ(cutStatusText(s), "") << phase;
  }
}

TEST(HudText, AFailureOnceTheBladeIsInTheWoodOrAfter) {
  CutHudState s;
  s.failure = "stall";
  s.phase = "cut";
  EXPECT_EQ(cutStatusText(s), "cut: FAIL stall");
  s.phase = "back_off";
  EXPECT_EQ(cutStatusText(s), "cut: FAIL stall");
  s.phase = "transit";
  EXPECT_EQ(cutStatusText(s), "");
}
