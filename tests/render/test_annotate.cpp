#include "render/annotate.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>

using namespace skyprune::render;

namespace {

Overlay sampleOverlay() {
  Overlay o;
  o.t_s = 12.5;
  o.phase = "cutting";
  o.controller = "nftsm";
  o.saw_state = "running";
  o.allocation_mode = "contact";
  o.euler_rad = {0.01, -0.04, 0.3};
  o.cut_depth_m = 0.01;
  o.cut_diameter_m = 0.03;
  o.cutting_force_N = 12;
  o.blade_speed_radps = 300;
  for (int i = 0; i < 200; ++i) o.eso_history.emplace_back(std::sin(0.1 * i) + 0.05, std::sin(0.1 * i));
  o.checks_status = "checks: 2/2 PASS";
  return o;
}

}  // namespace

class AnnotateAtSize : public ::testing::TestWithParam<cv::Size> {};

TEST_P(AnnotateAtSize, DrawsInItsPanelsAndNowhereElse) {
  const cv::Size size = GetParam();
  const Overlay o = sampleOverlay();
  const cv::Mat before(size, CV_8UC3, cv::Scalar(120, 160, 90));
  cv::Mat after = before.clone();
  annotate(after, o);
  const OverlayLayout L = overlayLayout(size.width, size.height, o);
  cv::Mat inside(size, CV_8UC1, cv::Scalar(0));
  for (const cv::Rect& r : {L.info_panel, L.chart_panel, L.status_panel}) {
    ASSERT_FALSE(r.empty()) << "at " << size;
    ASSERT_EQ(r & cv::Rect({0, 0}, size), r) << "panel " << r << " leaves the frame " << size;
    inside(r).setTo(255);
  }
  cv::Mat diff;
  cv::absdiff(before, after, diff);
  cv::Mat changed;
  cv::cvtColor(diff, changed, cv::COLOR_BGR2GRAY);
  changed = changed > 0;
  cv::Mat outside_changed = changed & ~inside;
  EXPECT_EQ(cv::countNonZero(outside_changed), 0) << "pixels changed outside the panels at " << size;
  // Every panel is darkened (translucent) and carries text: most of its pixels change.
  for (const cv::Rect& r : {L.info_panel, L.chart_panel, L.status_panel}) {
    EXPECT_GT(cv::countNonZero(changed(r)), 0.9 * r.area()) << r;
  }
  // Panels stay a minority of the frame so the scene remains visible.
  EXPECT_LT(cv::countNonZero(inside), 0.4 * size.area());
}

INSTANTIATE_TEST_SUITE_P(Sizes, AnnotateAtSize, ::testing::Values(cv::Size(1280, 720), cv::Size(640, 360)));

TEST(Annotate, TextScalesWithHeight) {
  const Overlay o = sampleOverlay();
  const OverlayLayout big = overlayLayout(1920, 1080, o), mid = overlayLayout(1280, 720, o);
  EXPECT_GT(big.info_panel.height, mid.info_panel.height);
}

TEST(Annotate, CutProgressBarFillsWithDepth) {
  Overlay o = sampleOverlay();
  auto greenPixels = [&](double depth_m) {
    o.cut_depth_m = depth_m;
    cv::Mat f(360, 640, CV_8UC3, cv::Scalar(0, 0, 0));
    annotate(f, o);
    cv::Mat green;
    cv::inRange(f, cv::Scalar(60, 180, 60), cv::Scalar(100, 220, 100), green);
    return cv::countNonZero(green);
  };
  const int none = greenPixels(0.0), half = greenPixels(0.015), full = greenPixels(0.03);
  EXPECT_LT(none, half);
  EXPECT_LT(half, full);
}
