// How the video's charts scale and which event banners are up: pure functions of plain values (no
// OpenCV), tested without drawing. What the HUD's phase and status lines say is sim/hud_text.h.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace skyprune::render {

/// The value range a chart shows for `values` (non-finite ones ignored): the `tail_fraction`
/// quantiles at each end (linear interpolation between order statistics), so that a few samples
/// out of line (a one-tick spike of the observer) cannot set the scale; they are drawn clipped at the
/// chart's edge. tail_fraction in [0, 0.5); 0 gives the plain minimum and maximum. No finite value
/// gives {-1, 1}; a constant one a unit-wide range around it. The range is exactly what the data
/// reach: a caller that pads it for the drawing labels the data's range, not the padding.
std::pair<double, double> robustRange(const std::vector<double>& values, double tail_fraction);

/// Up to about `count` round tick values (1, 2 or 5 times a power of ten apart) inside [lo, hi],
/// ascending; zero is one of them when it lies inside. Empty for an empty or non-finite range.
std::vector<double> niceTicks(double lo, double hi, int count);

/// Something that happened at one instant, shown as a banner for a moment and marked on the charts.
struct HudEvent {
  enum class Kind { Contact, Separation, Snap, Failure, Impact };
  Kind kind = Kind::Contact;
  double t_s = 0.0;
  std::string text;  ///< the banner's words, e.g. "snap at 84 % depth"
};

/// How long a banner stays up, in simulated seconds.
inline constexpr double kBannerSeconds = 1.5;

/// The events whose banner is up at t_s (t_s - kBannerSeconds < event time <= t_s), newest first.
std::vector<HudEvent> activeBanners(const std::vector<HudEvent>& events, double t_s);

}  // namespace skyprune::render
