// Clearing a corridor on the shipped scenarios (label: scenario): corridor_small_tree cleared in
// sorties on a small battery, judged on the bodies as the run left them; corridor_thick_limb's plan
// reports the limb the saw cannot take and flies the rest.
#include "sim/config_io.h"
#include "sim/missions/clear_corridor.h"
#include "sim/simulation.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>

using namespace skyprune::sim;

namespace {
const std::filesystem::path kRoot = SKYPRUNE_SOURCE_DIR;
}  // namespace

TEST(CorridorScenarioTest, SmallTreeClearedInSortiesOnASmallBattery) {
  const Scenario s = loadScenario(kRoot / "scenarios" / "corridor_small_tree.yaml");
  const RunResult r = runScenario(s);
  ASSERT_EQ(r.exit_status, ExitStatus::Completed) << r.exit_reason;
  const auto& c = r.summary.at("corridor");
  EXPECT_GE(c.at("intruding_before").get<int>(), 5);
  EXPECT_EQ(c.at("intruding_after").get<int>(), 0);
  EXPECT_EQ(c.at("residual_encroachment_m").get<double>(), 0.0);
  EXPECT_TRUE(c.at("pieces_clear_of_line").get<bool>());
  // 40 Wh does not hold the whole job (~133 Wh with the swaps' hover): several sorties, each target
  // cut on one of them, and no battery emptied (the run completed).
  const int sorties = c.at("sorties").get<int>();
  EXPECT_GE(sorties, 2);
  EXPECT_EQ(c.at("batteries_used").get<int>(), sorties);
  std::set<int> used;
  for (const auto& t : c.at("targets")) {
    EXPECT_EQ(t.at("result").get<std::string>(), "cut") << t.dump();
    EXPECT_TRUE(t.at("reason").is_null());
    const int sortie = t.at("sortie").get<int>();
    EXPECT_GE(sortie, 1);
    EXPECT_LE(sortie, sorties);
    used.insert(sortie);
  }
  EXPECT_EQ(static_cast<int>(used.size()), sorties);  // no sortie flown for nothing
  // The cuts are outside the clearance by the margin, each at least a stub from its parent.
  for (const auto& t : c.at("targets")) EXPECT_GE(t.at("cut_along_m").get<double>(), s.corridor.stub_m);
  bool checked = false;
  for (const auto& chk : r.summary.at("checks")) {
    if (chk.at("name") == "corridor_clear") {
      EXPECT_TRUE(chk.at("passed").get<bool>());
      checked = true;
    }
  }
  EXPECT_TRUE(checked);
}

TEST(CorridorScenarioTest, ThickLimbReportedNotFlown) {
  Scenario job = corridorJobScenario(loadScenario(kRoot / "scenarios" / "corridor_thick_limb.yaml"));
  const CorridorPlan plan = planCorridor(job);
  ASSERT_FALSE(plan.intruding.empty());
  const CorridorTarget& limb = plan.intruding.front();
  ASSERT_EQ(limb.branch, 0);  // the listed limb comes before the generated branches
  EXPECT_EQ(limb.reason, "beyond_saw_depth");
  EXPECT_GT(limb.cut.diameter_m, 0.047);
  for (int b : plan.order) EXPECT_NE(b, 0);
  EXPECT_EQ(plan.order.size(), plan.intruding.size() - 1);  // every other intruding branch flown
}
