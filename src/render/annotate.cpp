#include "render/annotate.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

namespace skyprune::render {

namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;
const cv::Scalar kText(240, 240, 240);
const cv::Scalar kDim(170, 170, 170);
const cv::Scalar kEstimate(0, 165, 255);  // orange (BGR)
const cv::Scalar kTruth(255, 220, 120);   // light blue

// Everything scales with the frame height; 720 rows is the design size. Below 360 rows the Hershey
// strokes blur, so the scale does not drop further than that (the panels then cover more of the frame).
struct Metrics {
  double s;
  double font;
  int thick, line, pad;
};

Metrics metrics(int height) {
  const double s = std::max(height, 360) / 720.0;
  Metrics m{};
  m.s = s;
  m.font = 0.55 * s * (height < 500 ? 1.25 : 1.0);
  m.thick = std::max(1, static_cast<int>(std::lround(1.4 * s)));
  m.line = static_cast<int>(std::lround(26.0 * m.font / 0.55));
  m.pad = std::max(4, static_cast<int>(std::lround(10 * s)));
  return m;
}

// Rows of the info panel: time and controller, phase, attitude, its reference, saw, cut; then the bar.
constexpr int kInfoLines = 7;

std::string fmt(const char* f, double a) {
  char buf[96];
  std::snprintf(buf, sizeof buf, f, a);
  return buf;
}

std::string fmt2(const char* f, double a, double b) {
  char buf[128];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

std::string fmt3(const char* f, double a, double b, double c) {
  char buf[128];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

void darken(cv::Mat& frame, const cv::Rect& r) {
  const cv::Rect clipped = r & cv::Rect(0, 0, frame.cols, frame.rows);
  if (clipped.empty()) return;
  cv::Mat roi = frame(clipped);
  // Translucent: 40 % of the scene shows through a near-black panel.
  cv::addWeighted(roi, 0.4, cv::Mat(roi.size(), roi.type(), cv::Scalar(20, 20, 24)), 0.6, 0.0, roi);
}

int textWidth(const std::string& s, const Metrics& m, double scale = 1.0) {
  int baseline = 0;
  return cv::getTextSize(s, kFont, m.font * scale, m.thick, &baseline).width;
}

void text(cv::Mat& frame, const std::string& s, cv::Point org, const Metrics& m, const cv::Scalar& color,
          double scale = 1.0) {
  cv::putText(frame, s, org, kFont, m.font * scale, color, m.thick, cv::LINE_AA);
}

// Text that fits max_w pixels: drawn smaller when it would not, so that nothing is clipped.
void fittedText(cv::Mat& frame, const std::string& s, cv::Point org, int max_w, const Metrics& m,
                const cv::Scalar& color, double scale = 1.0) {
  const int w = textWidth(s, m, scale);
  if (w > max_w && w > 0) scale *= static_cast<double>(std::max(max_w, 1)) / w;
  text(frame, s, org, m, color, scale);
}

cv::Scalar eventColour(HudEvent::Kind k) {
  switch (k) {
    case HudEvent::Kind::Contact: return {60, 210, 240};     // yellow (BGR)
    case HudEvent::Kind::Separation: return {120, 230, 120};  // green
    case HudEvent::Kind::Snap: return {40, 150, 255};        // orange
    case HudEvent::Kind::Failure: return {90, 90, 255};      // red
    case HudEvent::Kind::Impact: return {230, 120, 230};     // magenta
  }
  return kText;
}

const char* eventLetter(HudEvent::Kind k) {
  switch (k) {
    case HudEvent::Kind::Contact: return "C";
    case HudEvent::Kind::Separation: return "S";
    case HudEvent::Kind::Snap: return "S";
    case HudEvent::Kind::Failure: return "F";
    case HudEvent::Kind::Impact: return "I";
  }
  return "?";
}

std::string bannerText(const HudEvent& e) { return e.text + fmt("  (%.2f s)", e.t_s); }

// The info panel's text rows, top first, with their colours.
std::vector<std::pair<std::string, cv::Scalar>> infoRows(const Overlay& o) {
  const Eigen::Vector3d e = o.euler_rad * kRadToDeg, ref = o.euler_ref_rad * kRadToDeg;
  return {
      {fmt("t = %6.2f s", o.t_s) + "   controller: " + o.controller + "   alloc: " + o.allocation_mode, kText},
      {"phase: " + o.phase, kText},
      {fmt3("roll %+6.1f  pitch %+6.1f  yaw %+6.1f deg", e[0], e[1], e[2]), kText},
      {fmt3(" ref %+6.1f        %+6.1f      %+6.1f", ref[0], ref[1], ref[2]), kDim},
      {"saw: " + o.saw_state + fmt("   blade %5.0f rad/s", std::abs(o.blade_speed_radps) < 0.5 ? 0.0 : o.blade_speed_radps),
       kText},
      {fmt("cut force %6.1f N", o.cutting_force_N) +
           fmt2("   cut %4.1f / %4.1f mm", o.cut_depth_m * 1e3, o.cut_diameter_m * 1e3),
       kText},
  };
}

// Cut-progress bar, depth over diameter, with its percentage; y is the baseline of the row it takes.
void cutProgressBar(cv::Mat& panel, const Overlay& o, int x, int y, const Metrics& m) {
  const double frac = o.cut_diameter_m > 0 ? std::clamp(o.cut_depth_m / o.cut_diameter_m, 0.0, 1.0) : 0.0;
  const int bar_h = std::max(6, m.line / 2);
  const cv::Rect bar(x, y - m.line / 2, panel.cols - 2 * m.pad, bar_h);
  cv::rectangle(panel, bar, kDim, 1, cv::LINE_AA);
  const cv::Rect fill(bar.x + 1, bar.y + 1, static_cast<int>(std::lround((bar.width - 2) * frac)), bar.height - 2);
  if (fill.width > 0) cv::rectangle(panel, fill, cv::Scalar(80, 200, 80), cv::FILLED);
  const std::string pct = fmt("%.0f %%", 100.0 * frac);
  int baseline = 0;
  const cv::Size ts = cv::getTextSize(pct, kFont, m.font * 0.7, m.thick, &baseline);
  text(panel, pct, {bar.x + (bar.width - ts.width) / 2, bar.y + (bar.height + ts.height) / 2}, m, kText, 0.7);
}

// Time and controller, phase, attitude against its reference, saw and cut, then the cut-progress
// bar. A row wider than the panel is drawn smaller, never clipped.
void infoPanel(cv::Mat& frame, const cv::Rect& r, const Overlay& o, const Metrics& m) {
  darken(frame, r);
  cv::Mat panel = frame(r & cv::Rect(0, 0, frame.cols, frame.rows));
  int y = m.pad + m.line - m.line / 4;
  const int x = m.pad;
  for (const auto& [s, c] : infoRows(o)) {
    fittedText(panel, s, {x, y}, panel.cols - 2 * m.pad, m, c);
    y += m.line;
  }
  cutProgressBar(panel, o, x, y, m);
}

// The checks' status line, red when any failed.
void statusPanel(cv::Mat& frame, const cv::Rect& r, const Overlay& o, const Metrics& m) {
  darken(frame, r);
  cv::Mat panel = frame(r & cv::Rect(0, 0, frame.cols, frame.rows));
  int baseline = 0;
  const cv::Size ts = cv::getTextSize(o.checks_status, kFont, m.font, m.thick, &baseline);
  const bool fail = o.checks_status.find("FAIL") != std::string::npos;
  fittedText(panel, o.checks_status, {m.pad, m.pad + ts.height}, panel.cols - 2 * m.pad, m,
             fail ? cv::Scalar(90, 90, 255) : cv::Scalar(120, 230, 120));
}

// The banners that are up, one row each, newest first, in the event's colour.
void bannerPanel(cv::Mat& frame, const cv::Rect& r, const std::vector<HudEvent>& up, const Metrics& m) {
  darken(frame, r);
  cv::Mat panel = frame(r & cv::Rect(0, 0, frame.cols, frame.rows));
  int y = m.pad + m.line - m.line / 4;
  for (const HudEvent& e : up) {
    cv::rectangle(panel, cv::Rect(m.pad / 2, y - m.line + m.line / 4 + 2, std::max(3, m.pad / 2), m.line - 4),
                  eventColour(e.kind), cv::FILLED);
    fittedText(panel, bannerText(e), {m.pad + m.pad / 2, y}, panel.cols - 2 * m.pad, m, eventColour(e.kind));
    y += m.line;
  }
}

// One quantity of a strip chart: its name in the legend, its colour, its samples (index-aligned
// with the chart's times).
struct Series {
  std::string name;
  cv::Scalar colour;
  std::vector<double> values;
};

// What a strip chart shows: its time window (ending at t_end_s), how robust its value scale is
// (robustRange's tail fraction: 0 for the plain extremes) and the events marked on it.
struct ChartSpan {
  double t_end_s = 0.0, window_s = 8.0, tail_fraction = 0.0;
  const std::vector<HudEvent>* events = nullptr;
};

// A strip chart in r: its title (quantity and unit) and legend on the top row, round values of the
// data's range on the left (never the drawing's padding), the time axis (simulated seconds) under
// the plot. Samples are placed by time in the window, so a short history leaves the window's start
// empty; a sample outside the robust range is clipped at the plot's edge. Events in the window are
// vertical lines with their letter (C contact, S separation or snap, F failure, I impact).
void stripChart(cv::Mat& frame, const cv::Rect& r, const std::string& title, const std::vector<double>& t_s,
                const std::vector<Series>& series, const Metrics& m, const ChartSpan& span) {
  darken(frame, r);
  cv::Mat panel = frame(r & cv::Rect(0, 0, frame.cols, frame.rows));
  const double fs = 0.8, small = 0.65;
  const int top = m.pad / 2 + m.line * 2 / 3;
  int legend_w = 0;
  for (const Series& s : series) legend_w += textWidth(s.name, m, fs) + m.pad;
  fittedText(panel, title, {m.pad, top}, panel.cols - 2 * m.pad - legend_w, m, kText, fs);
  int x = m.pad + std::min(textWidth(title, m, fs), panel.cols - 2 * m.pad - legend_w) + m.pad;
  for (const Series& s : series) {
    text(panel, s.name, {x, top}, m, s.colour, fs);
    x += textWidth(s.name, m, fs) + m.pad;
  }
  const double t1 = span.t_end_s, t0 = span.t_end_s - span.window_s;
  std::size_t n = t_s.size();
  for (const Series& s : series) n = std::min(n, s.values.size());
  std::vector<double> in_window;
  for (const Series& s : series) {
    for (std::size_t i = 0; i < n; ++i) {
      if (t_s[i] >= t0 && t_s[i] <= t1) in_window.push_back(s.values[i]);
    }
  }
  const auto [lo_data, hi_data] = robustRange(in_window, span.tail_fraction);
  const double margin = 0.08 * (hi_data - lo_data);
  const double lo = lo_data - margin, hi = hi_data + margin;
  std::vector<double> ticks = niceTicks(lo_data, hi_data, 3);
  if (ticks.size() < 2) ticks = {lo_data, hi_data};
  const auto label = [](double v) { return fmt(std::abs(v) >= 100.0 ? "%.0f" : "%.3g", v); };
  int label_w = 0;
  for (double v : ticks) label_w = std::max(label_w, textWidth(label(v), m, small));
  label_w = std::max(label_w, textWidth("t [s]", m, small)) + m.pad / 2;
  const cv::Rect plot(m.pad + label_w, m.line, panel.cols - 2 * m.pad - label_w,
                      panel.rows - m.line - m.line * 3 / 4 - m.pad / 2);
  if (plot.width < 3 || plot.height < 3) return;
  cv::rectangle(panel, plot, cv::Scalar(90, 90, 90), 1);
  const auto yOf = [&](double v) {
    return plot.br().y - 1 - static_cast<int>(std::lround((v - lo) / (hi - lo) * (plot.height - 1)));
  };
  const auto xOf = [&](double t) {
    return plot.x + static_cast<int>(std::lround((t - t0) / (t1 - t0) * (plot.width - 1)));
  };
  // Value axis: round values inside the data's range, zero's grid line where it is inside.
  for (double v : ticks) {
    const int y = yOf(v);
    if (v == 0.0) cv::line(panel, {plot.x + 1, y}, {plot.br().x - 2, y}, cv::Scalar(70, 70, 70), 1);
    const std::string s = label(v);
    text(panel, s, {plot.x - textWidth(s, m, small) - m.pad / 3, std::clamp(y + m.line / 4, plot.y + m.line / 2, plot.br().y)},
         m, kDim, small);
  }
  // Time axis: round times in the window, and its name under the value labels.
  const int ty = plot.br().y + m.line * 3 / 4;
  text(panel, "t [s]", {m.pad, ty}, m, kDim, small);
  for (double t : niceTicks(t0, t1, 4)) {
    if (t < 0.0) continue;  // before the run: the window's empty start
    const std::string s = fmt(std::abs(t) < 10 ? "%.1f" : "%.0f", t);
    const int w = textWidth(s, m, small);
    const int tx = std::clamp(xOf(t) - w / 2, plot.x, plot.br().x - w);
    cv::line(panel, {xOf(t), plot.br().y - 1}, {xOf(t), plot.br().y - 1 - std::max(2, m.pad / 2)}, cv::Scalar(110, 110, 110), 1);
    text(panel, s, {tx, ty}, m, kDim, small);
  }
  cv::Mat inner = panel(plot);
  // The events in the window, under the traces.
  if (span.events != nullptr) {
    for (const HudEvent& e : *span.events) {
      if (e.t_s < t0 || e.t_s > t1) continue;
      const int ex = xOf(e.t_s) - plot.x;
      const cv::Scalar c = eventColour(e.kind);
      for (int y = 0; y < plot.height; y += 6) cv::line(inner, {ex, y}, {ex, std::min(y + 3, plot.height - 1)}, c, 1);
      text(inner, eventLetter(e.kind), {std::min(ex + 2, plot.width - textWidth("I", m, small) - 1), m.line / 2}, m, c, small);
    }
  }
  const int lw = std::max(1, static_cast<int>(std::lround(1.5 * m.s)));
  for (const Series& s : series) {
    std::vector<cv::Point> pts;
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(s.values[i]) || t_s[i] < t0 || t_s[i] > t1) continue;
      pts.emplace_back(xOf(t_s[i]) - plot.x, yOf(s.values[i]) - plot.y);
    }
    if (pts.size() > 1) cv::polylines(inner, pts, false, s.colour, lw, cv::LINE_AA);
  }
}

// The ESO's tail fraction: a one-frame spike of the estimate does not set its scale.
constexpr double kEsoTailFraction = 0.02;

Series esoEstimate(const Overlay& o) {
  Series est{"ESO est", kEstimate, {}};
  for (const auto& p : o.eso_history) est.values.push_back(p.first);
  return est;
}

Series esoTruth(const Overlay& o) {
  Series truth{"truth", kTruth, {}};
  for (const auto& p : o.eso_history) truth.values.push_back(p.second);
  return truth;
}

}  // namespace

CompositeLayout compositeLayout(const cv::Rect& tile) {
  const Metrics m = metrics(tile.height);
  CompositeLayout L;
  // The HUD: the info panel's rows and bar, then the status line.
  const int hud_h = std::min(tile.height / 2, m.pad * 3 + m.line * (kInfoLines + 2));
  L.hud = cv::Rect(tile.x + m.pad, tile.y + m.pad, std::max(tile.width - 2 * m.pad, 0), std::max(hud_h, 0));
  const int charts_y = L.hud.br().y + m.pad;
  L.charts = cv::Rect(L.hud.x, charts_y, L.hud.width, std::max(tile.br().y - m.pad - charts_y, 0));
  // Two by two, a gap of one pad between them.
  const int cw = (L.charts.width - m.pad) / 2, ch = (L.charts.height - m.pad) / 2;
  for (int k = 0; k < 4; ++k) {
    L.chart.emplace_back(L.charts.x + (k % 2) * (cw + m.pad), L.charts.y + (k / 2) * (ch + m.pad), std::max(cw, 0),
                         std::max(ch, 0));
  }
  return L;
}

void annotateComposite(cv::Mat& frame, const cv::Rect& tile, const Overlay& o) {
  CV_Assert(frame.type() == CV_8UC3);
  const cv::Rect inside = tile & cv::Rect(0, 0, frame.cols, frame.rows);
  if (inside.empty()) return;
  const Metrics m = metrics(tile.height);
  const CompositeLayout L = compositeLayout(tile);
  infoPanel(frame, L.hud, o, m);
  cv::Mat hud = frame(L.hud);
  if (!o.checks_status.empty()) {
    const bool fail = o.checks_status.find("FAIL") != std::string::npos;
    fittedText(hud, o.checks_status, {m.pad, m.pad + m.line * (kInfoLines + 1) + m.line - m.line / 4},
               hud.cols / 2 - m.pad, m, fail ? cv::Scalar(90, 90, 255) : cv::Scalar(120, 230, 120));
  }
  // The banners that are up, right-aligned on the status row, the gap above it, then beside the saw
  // and cut rows (the bar's row, kInfoLines - 1, stays clear).
  const int rows[] = {kInfoLines + 1, kInfoLines, kInfoLines - 2, kInfoLines - 3};
  std::size_t k = 0;
  for (const HudEvent& e : activeBanners(o.events, o.t_s)) {
    if (k == std::size(rows)) break;
    const int row = rows[k++];
    const std::string s = bannerText(e);
    const int max_w = hud.cols / 2 - m.pad;
    const double scale = std::min(1.0, static_cast<double>(max_w) / std::max(1, textWidth(s, m)));
    text(hud, s, {hud.cols - m.pad - static_cast<int>(textWidth(s, m) * scale), m.pad + m.line * row + m.line - m.line / 4},
         m, eventColour(e.kind), scale);
  }
  Series roll{"roll", cv::Scalar(90, 90, 255), {}}, pitch{"pitch", cv::Scalar(90, 220, 90), {}},
      yaw{"yaw", cv::Scalar(255, 180, 90), {}};
  for (const Eigen::Vector3d& e : o.attitude_error_history_rad) {
    roll.values.push_back(e[0] * kRadToDeg);
    pitch.values.push_back(e[1] * kRadToDeg);
    yaw.values.push_back(e[2] * kRadToDeg);
  }
  const ChartSpan exact{o.t_s, o.chart_window_s, 0.0, &o.events};
  ChartSpan robust = exact;
  robust.tail_fraction = kEsoTailFraction;
  stripChart(frame, L.chart[0], "attitude error [deg]", o.history_t_s, {roll, pitch, yaw}, m, exact);
  stripChart(frame, L.chart[1], "cutting force [N]", o.history_t_s, {{"Fc", kEstimate, o.cutting_force_history_N}}, m,
             exact);
  stripChart(frame, L.chart[2], "blade speed [rad/s]", o.history_t_s, {{"w", kTruth, o.blade_speed_history_radps}}, m,
             exact);
  stripChart(frame, L.chart[3], "pitch dist. [rad/s^2]", o.history_t_s, {esoEstimate(o), esoTruth(o)}, m, robust);
}

cv::Rect insetRect(int width, int height) {
  const Metrics m = metrics(height);
  const int chart_w = std::min(width / 2, static_cast<int>(std::lround(400 * m.s)));
  const int w = 2 * static_cast<int>(std::lround(0.15 * width)), h = 2 * static_cast<int>(std::lround(0.15 * height));
  return {std::min(2 * m.pad + chart_w, std::max(width - w - m.pad, 0)), height - h - m.pad, w, h};
}

OverlayLayout overlayLayout(int width, int height, const Overlay& overlay) {
  const Metrics m = metrics(height);
  OverlayLayout L;
  // As wide as its widest row (at least the design width), never wider than the frame.
  int rows_w = static_cast<int>(std::lround(430 * m.font / 0.55)) - 2 * m.pad;
  for (const auto& [s, c] : infoRows(overlay)) rows_w = std::max(rows_w, textWidth(s, m));
  const int info_w = std::min(width - 2 * m.pad, rows_w + 2 * m.pad);
  const int info_h = std::min(height - 2 * m.pad, m.pad * 3 + m.line * kInfoLines);  // the rows, then the bar
  L.info_panel = cv::Rect(m.pad, m.pad, std::max(info_w, 0), std::max(info_h, 0));
  // The ESO chart at the bottom left: the default camera has the robot left of the centre, above it,
  // and the tree, its limb and the falling piece on the right.
  const int chart_w = std::min(width / 2, static_cast<int>(std::lround(400 * m.s)));
  const int chart_h = std::min(height / 3, static_cast<int>(std::lround(170 * m.s)));
  L.chart_panel = cv::Rect(m.pad, height - chart_h - m.pad, chart_w, chart_h);
  if (!overlay.checks_status.empty()) {
    int baseline = 0;
    const cv::Size ts = cv::getTextSize(overlay.checks_status, kFont, m.font, m.thick, &baseline);
    const int w = std::min(ts.width + 2 * m.pad, std::max(width - 2 * m.pad, 0));
    const int h = ts.height + baseline + 2 * m.pad;
    L.status_panel = cv::Rect(m.pad, L.info_panel.br().y + m.pad / 2, w, h);
  }
  if (!overlay.inset_label.empty()) L.inset_panel = insetRect(width, height);
  const std::vector<HudEvent> up = activeBanners(overlay.events, overlay.t_s);
  if (!up.empty()) {
    int w = 0;
    for (const HudEvent& e : up) w = std::max(w, textWidth(bannerText(e), m));
    // Beside the info panel, over the sky of the default view: the tree stands at the right edge.
    w = std::min(w + 3 * m.pad, std::max(width - L.info_panel.br().x - 2 * m.pad, 0));
    const int h = std::min(m.pad * 2 + m.line * static_cast<int>(up.size()), height / 3);
    L.banner_panel = cv::Rect(L.info_panel.br().x + m.pad, m.pad, w, h);
  }
  return L;
}

void annotate(cv::Mat& frame, const Overlay& o) {
  CV_Assert(frame.type() == CV_8UC3);
  const Metrics m = metrics(frame.rows);
  const OverlayLayout L = overlayLayout(frame.cols, frame.rows, o);
  infoPanel(frame, L.info_panel, o, m);
  stripChart(frame, L.chart_panel, "pitch dist. [rad/s^2]", o.history_t_s, {esoEstimate(o), esoTruth(o)}, m,
             ChartSpan{o.t_s, o.chart_window_s, kEsoTailFraction, &o.events});
  if (!L.status_panel.empty()) statusPanel(frame, L.status_panel, o, m);
  if (!L.banner_panel.empty()) bannerPanel(frame, L.banner_panel, activeBanners(o.events, o.t_s), m);
  if (!L.inset_panel.empty()) {
    // The inset's frame and its name on a dark strip along its top.
    const cv::Rect r = L.inset_panel & cv::Rect(0, 0, frame.cols, frame.rows);
    const double small = 0.7;
    const cv::Rect strip(r.x, r.y, std::min(r.width, textWidth(o.inset_label, m, small) + 2 * m.pad), m.line * 3 / 4 + m.pad / 2);
    darken(frame, strip & r);
    text(frame, o.inset_label, {r.x + m.pad, r.y + m.line * 3 / 4 - m.pad / 4}, m, kText, small);
    cv::rectangle(frame, r, cv::Scalar(200, 200, 200), 1);
  }
}

}  // namespace skyprune::render
