// The charts' scales and the event banners (render/hud.h): pure functions.
#include "render/hud.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

using namespace skyprune::render;

TEST(RobustRange, OneSpikeDoesNotSetTheScale) {
  // 240 frames of an estimate within +-0.5 and one -205 sample (the ESO's one-tick spike at the
  // separation): with a 2 % tail the range stays that of the 239 others, for a spike anywhere.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int at : {0, 17, 120, 239}) {
    std::vector<double> v(240);
    for (double& x : v) x = u(rng);
    v[static_cast<std::size_t>(at)] = -205.0;
    const auto [lo, hi] = robustRange(v, 0.02);
    EXPECT_GE(lo, -0.5) << "spike at " << at;
    EXPECT_LE(hi, 0.5) << "spike at " << at;
    EXPECT_GT(hi - lo, 0.8) << "the rest of the data keeps its range; spike at " << at;
  }
}

TEST(RobustRange, WithoutATailItIsTheDatasExtremes) {
  // No padding, nothing extrapolated: a blade speed from 0 to 925 rad/s has exactly that range.
  const std::vector<double> v{0.0, 100.0, 925.0, 640.0, std::numeric_limits<double>::quiet_NaN()};
  const auto [lo, hi] = robustRange(v, 0.0);
  EXPECT_DOUBLE_EQ(lo, 0.0);
  EXPECT_DOUBLE_EQ(hi, 925.0);
}

TEST(RobustRange, DegenerateInputs) {
  EXPECT_EQ(robustRange({}, 0.02), std::make_pair(-1.0, 1.0));
  const auto [lo, hi] = robustRange({3.0, 3.0, 3.0}, 0.02);
  EXPECT_DOUBLE_EQ(lo, 2.5);
  EXPECT_DOUBLE_EQ(hi, 3.5);
}

TEST(NiceTicks, RoundValuesInsideTheRangeWithZero) {
  const std::vector<double> t = niceTicks(-12.3, 0.4, 3);
  ASSERT_FALSE(t.empty());
  for (double v : t) {
    EXPECT_GE(v, -12.3);
    EXPECT_LE(v, 0.4);
    EXPECT_NEAR(std::remainder(v, 5.0), 0.0, 1e-9) << v;  // a step of 5 for a 12.7-wide range in 3
  }
  EXPECT_NE(std::find(t.begin(), t.end(), 0.0), t.end());
  // A blade speed's range labels nothing below zero.
  for (double v : niceTicks(0.0, 925.0, 3)) EXPECT_GE(v, 0.0);
  EXPECT_TRUE(niceTicks(1.0, 1.0, 3).empty());
}

TEST(Banners, UpForTheirTimeNewestFirst) {
  const std::vector<HudEvent> e{{HudEvent::Kind::Contact, 3.5, "contact"},
                                {HudEvent::Kind::Snap, 4.7, "snap at 84 % depth"},
                                {HudEvent::Kind::Impact, 4.9, "impact"}};
  EXPECT_TRUE(activeBanners(e, 3.4).empty());
  ASSERT_EQ(activeBanners(e, 3.5).size(), 1u);
  const auto up = activeBanners(e, 4.95);
  ASSERT_EQ(up.size(), 3u);
  EXPECT_EQ(up[0].text, "impact");
  EXPECT_EQ(up[2].text, "contact");
  EXPECT_EQ(activeBanners(e, 3.5 + kBannerSeconds + 0.01).size(), 2u);
  EXPECT_TRUE(activeBanners(e, 4.9 + kBannerSeconds + 0.01).empty());
}
