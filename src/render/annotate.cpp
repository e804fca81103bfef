#include "render/annotate.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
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

constexpr int kInfoLines = 6;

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

void text(cv::Mat& frame, const std::string& s, cv::Point org, const Metrics& m, const cv::Scalar& color,
          double scale = 1.0) {
  cv::putText(frame, s, org, kFont, m.font * scale, color, m.thick, cv::LINE_AA);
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

// Time, phase, controller, attitude against its reference, saw and cut, then the cut-progress bar.
// Text is clipped to the panel so nothing spills outside the layout.
void infoPanel(cv::Mat& frame, const cv::Rect& r, const Overlay& o, const Metrics& m) {
  darken(frame, r);
  cv::Mat panel = frame(r & cv::Rect(0, 0, frame.cols, frame.rows));
  int y = m.pad + m.line - m.line / 4;
  const int x = m.pad;
  auto row = [&](const std::string& s, const cv::Scalar& c) {
    text(panel, s, {x, y}, m, c);
    y += m.line;
  };
  row(fmt("t = %7.2f s", o.t_s) + "   phase: " + o.phase, kText);
  row("controller: " + o.controller + "   alloc: " + o.allocation_mode, kText);
  const Eigen::Vector3d e = o.euler_rad * kRadToDeg, ref = o.euler_ref_rad * kRadToDeg;
  row(fmt3("roll %+6.1f  pitch %+6.1f  yaw %+6.1f deg", e[0], e[1], e[2]), kText);
  row(fmt3(" ref %+6.1f        %+6.1f      %+6.1f", ref[0], ref[1], ref[2]), kDim);
  row("saw: " + o.saw_state + fmt("   blade %5.0f rad/s", o.blade_speed_radps), kText);
  row(fmt("cut force %6.1f N", o.cutting_force_N) +
          fmt2("   cut %4.1f / %4.1f mm", o.cut_depth_m * 1e3, o.cut_diameter_m * 1e3),
      kText);
  cutProgressBar(panel, o, x, y, m);
}

// The chart's value range over samples [first, end): finite values only, never empty, 8 % margins.
std::pair<double, double> chartRange(const std::vector<std::pair<double, double>>& h, size_t first) {
  double lo = 1e300, hi = -1e300;
  for (size_t i = first; i < h.size(); ++i) {
    for (double v : {h[i].first, h[i].second}) {
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    }
  }
  if (lo > hi) lo = -1, hi = 1;
  if (hi - lo < 1e-9) lo -= 0.5, hi += 0.5;
  const double margin = 0.08 * (hi - lo);
  lo -= margin;
  hi += margin;
  return {lo, hi};
}

// The newest samples that fit the plot, as its two traces (truth under the estimate), with the
// range's ends labelled.
void chartTraces(cv::Mat& panel, const cv::Rect& plot, const std::vector<std::pair<double, double>>& h,
                 const Metrics& m) {
  const size_t n_max = static_cast<size_t>(plot.width);
  const size_t first = h.size() > n_max ? h.size() - n_max : 0;
  const auto [lo, hi] = chartRange(h, first);
  text(panel, fmt("%+.3g", hi), {plot.x + 3, plot.y + m.line * 2 / 3}, m, kDim, 0.65);
  text(panel, fmt("%+.3g", lo), {plot.x + 3, plot.br().y - 4}, m, kDim, 0.65);
  const size_t count = h.size() - first;
  auto toPoint = [&](size_t k, double v) {
    const double fx = count > 1 ? static_cast<double>(k) / static_cast<double>(count - 1) : 1.0;
    const double fy = (v - lo) / (hi - lo);
    return cv::Point(plot.x + static_cast<int>(std::lround(fx * (plot.width - 1))),
                     plot.br().y - 1 - static_cast<int>(std::lround(fy * (plot.height - 1))));
  };
  std::vector<cv::Point> est, tru;
  for (size_t k = 0; k < count; ++k) {
    const auto& [e, t] = h[first + k];
    if (std::isfinite(t)) tru.push_back(toPoint(k, t));
    if (std::isfinite(e)) est.push_back(toPoint(k, e));
  }
  cv::Mat inner = panel(plot);
  for (auto* pts : {&tru, &est}) {
    for (cv::Point& p : *pts) p -= plot.tl();
  }
  const int lw = std::max(1, static_cast<int>(std::lround(1.5 * m.s)));
  if (tru.size() > 1) cv::polylines(inner, tru, false, kTruth, lw, cv::LINE_AA);
  if (est.size() > 1) cv::polylines(inner, est, false, kEstimate, lw, cv::LINE_AA);
}

// Strip chart of the ESO estimate against the truth: legend, frame, traces.
void chartPanel(cv::Mat& frame, const cv::Rect& r, const Overlay& o, const Metrics& m) {
  darken(frame, r);
  cv::Mat panel = frame(r & cv::Rect(0, 0, frame.cols, frame.rows));
  const double fs = 0.8;
  text(panel, "ESO est", {m.pad, m.pad + m.line / 2}, m, kEstimate, fs);
  text(panel, "truth", {m.pad + static_cast<int>(std::lround(100 * m.font / 0.55)), m.pad + m.line / 2}, m, kTruth,
       fs);
  // What is plotted and its unit: the pitch-axis disturbance (angular acceleration), over the last frames.
  text(panel, "pitch dist. rad/s^2", {m.pad + static_cast<int>(std::lround(175 * m.font / 0.55)), m.pad + m.line / 2}, m,
       kDim, 0.7);
  const cv::Rect plot(m.pad, m.pad + m.line, panel.cols - 2 * m.pad, panel.rows - 2 * m.pad - m.line);
  if (plot.width > 2 && plot.height > 2) {
    cv::rectangle(panel, plot, cv::Scalar(90, 90, 90), 1);
    chartTraces(panel, plot, o.eso_history, m);
  }
}

// The checks' status line, red when any failed.
void statusPanel(cv::Mat& frame, const cv::Rect& r, const Overlay& o, const Metrics& m) {
  darken(frame, r);
  cv::Mat panel = frame(r & cv::Rect(0, 0, frame.cols, frame.rows));
  int baseline = 0;
  const cv::Size ts = cv::getTextSize(o.checks_status, kFont, m.font, m.thick, &baseline);
  const bool fail = o.checks_status.find("FAIL") != std::string::npos;
  text(panel, o.checks_status, {m.pad, m.pad + ts.height}, m, fail ? cv::Scalar(90, 90, 255) : cv::Scalar(120, 230, 120));
}

// One quantity of a strip chart: its name in the legend, its colour, its samples (index-aligned
// with the chart's times).
struct Series {
  std::string name;
  cv::Scalar colour;
  std::vector<double> values;
};

// A strip chart in r: its title (quantity and unit) and legend on the top row, the value axis's ends
// and zero on the left, the time axis (simulated seconds) under the plot; the newest samples that fit.
void stripChart(cv::Mat& frame, const cv::Rect& r, const std::string& title, const std::vector<double>& t_s,
                const std::vector<Series>& series, const Metrics& m) {
  darken(frame, r);
  cv::Mat panel = frame(r & cv::Rect(0, 0, frame.cols, frame.rows));
  const double fs = 0.8, small = 0.65;
  int baseline = 0;
  const int top = m.pad / 2 + m.line * 2 / 3;
  text(panel, title, {m.pad, top}, m, kText, fs);
  int x = m.pad + cv::getTextSize(title, kFont, m.font * fs, m.thick, &baseline).width + m.pad;
  for (const Series& s : series) {
    text(panel, s.name, {x, top}, m, s.colour, fs);
    x += cv::getTextSize(s.name, kFont, m.font * fs, m.thick, &baseline).width + m.pad;
  }
  const int label_w = cv::getTextSize("-0000", kFont, m.font * small, m.thick, &baseline).width + m.pad / 2;
  const cv::Rect plot(m.pad + label_w, m.line, panel.cols - 2 * m.pad - label_w, panel.rows - m.line - m.line * 3 / 4 - m.pad / 2);
  if (plot.width < 3 || plot.height < 3) return;
  cv::rectangle(panel, plot, cv::Scalar(90, 90, 90), 1);
  std::size_t n = t_s.size();
  for (const Series& s : series) n = std::min(n, s.values.size());
  const std::size_t first = n > static_cast<std::size_t>(plot.width) ? n - static_cast<std::size_t>(plot.width) : 0;
  double lo = 1e300, hi = -1e300;
  for (const Series& s : series) {
    for (std::size_t i = first; i < n; ++i) {
      if (std::isfinite(s.values[i])) lo = std::min(lo, s.values[i]), hi = std::max(hi, s.values[i]);
    }
  }
  if (lo > hi) lo = -1, hi = 1;
  if (hi - lo < 1e-9) lo -= 0.5, hi += 0.5;
  const double margin = 0.08 * (hi - lo);
  lo -= margin;
  hi += margin;
  const auto yOf = [&](double v) {
    return plot.br().y - 1 - static_cast<int>(std::lround((v - lo) / (hi - lo) * (plot.height - 1)));
  };
  // Value axis: its ends, and zero where it is inside.
  const auto valueLabel = [&](double v, int y) {
    const std::string s = fmt(std::abs(v) >= 100.0 ? "%.0f" : "%.3g", v);
    const int w = cv::getTextSize(s, kFont, m.font * small, m.thick, &baseline).width;
    text(panel, s, {plot.x - w - m.pad / 3, y}, m, kDim, small);
  };
  valueLabel(hi, plot.y + m.line / 2);
  valueLabel(lo, plot.br().y);
  if (lo < 0 && hi > 0) {
    cv::line(panel, {plot.x + 1, yOf(0)}, {plot.br().x - 2, yOf(0)}, cv::Scalar(70, 70, 70), 1);
    if (yOf(0) > plot.y + m.line && yOf(0) < plot.br().y - m.line) valueLabel(0.0, yOf(0) + m.line / 4);
  }
  // Time axis: the first and last sample's times and the axis's name and unit.
  const int ty = plot.br().y + m.line * 3 / 4;
  if (n > 0) {
    text(panel, fmt("%.1f", t_s[first]), {plot.x, ty}, m, kDim, small);
    const std::string last = fmt("%.1f", t_s[n - 1]);
    text(panel, last, {plot.br().x - cv::getTextSize(last, kFont, m.font * small, m.thick, &baseline).width, ty}, m,
         kDim, small);
  }
  const std::string axis = "time [s]";
  text(panel, axis, {plot.x + (plot.width - cv::getTextSize(axis, kFont, m.font * small, m.thick, &baseline).width) / 2, ty},
       m, kDim, small);
  if (n - first < 2) return;
  cv::Mat inner = panel(plot);
  const int lw = std::max(1, static_cast<int>(std::lround(1.5 * m.s)));
  for (const Series& s : series) {
    std::vector<cv::Point> pts;
    for (std::size_t i = first; i < n; ++i) {
      if (!std::isfinite(s.values[i])) continue;
      const double fx = static_cast<double>(i - first) / static_cast<double>(n - 1 - first);
      pts.emplace_back(static_cast<int>(std::lround(fx * (plot.width - 1))), yOf(s.values[i]) - plot.y);
    }
    if (pts.size() > 1) cv::polylines(inner, pts, false, s.colour, lw, cv::LINE_AA);
  }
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
  if (!o.checks_status.empty()) {
    cv::Mat hud = frame(L.hud);
    const bool fail = o.checks_status.find("FAIL") != std::string::npos;
    text(hud, o.checks_status, {m.pad, m.pad + m.line * (kInfoLines + 1) + m.line - m.line / 4}, m,
         fail ? cv::Scalar(90, 90, 255) : cv::Scalar(120, 230, 120));
  }
  Series roll{"roll", cv::Scalar(90, 90, 255), {}}, pitch{"pitch", cv::Scalar(90, 220, 90), {}},
      yaw{"yaw", cv::Scalar(255, 180, 90), {}};
  for (const Eigen::Vector3d& e : o.attitude_error_history_rad) {
    roll.values.push_back(e[0] * kRadToDeg);
    pitch.values.push_back(e[1] * kRadToDeg);
    yaw.values.push_back(e[2] * kRadToDeg);
  }
  Series est{"ESO est", kEstimate, {}}, truth{"truth", kTruth, {}};
  for (const auto& [e, t] : o.eso_history) {
    est.values.push_back(e);
    truth.values.push_back(t);
  }
  stripChart(frame, L.chart[0], "attitude error [deg]", o.history_t_s, {roll, pitch, yaw}, m);
  stripChart(frame, L.chart[1], "cutting force [N]", o.history_t_s, {{"Fc", kEstimate, o.cutting_force_history_N}}, m);
  stripChart(frame, L.chart[2], "blade speed [rad/s]", o.history_t_s, {{"w", kTruth, o.blade_speed_history_radps}}, m);
  stripChart(frame, L.chart[3], "pitch dist. [rad/s^2]", o.history_t_s, {est, truth}, m);
}

OverlayLayout overlayLayout(int width, int height, const Overlay& overlay) {
  const Metrics m = metrics(height);
  OverlayLayout L;
  const int info_w = std::min(width - 2 * m.pad, static_cast<int>(std::lround(430 * m.font / 0.55)));
  const int info_h = std::min(height - 2 * m.pad, m.pad * 3 + m.line * kInfoLines + m.line);  // + bar
  L.info_panel = cv::Rect(m.pad, m.pad, std::max(info_w, 0), std::max(info_h, 0));
  const int chart_w = std::min(width / 2, static_cast<int>(std::lround(380 * m.s)));
  const int chart_h = std::min(height / 3, static_cast<int>(std::lround(170 * m.s)));
  L.chart_panel = cv::Rect(width - chart_w - m.pad, height - chart_h - m.pad, chart_w, chart_h);
  if (!overlay.checks_status.empty()) {
    int baseline = 0;
    const cv::Size ts = cv::getTextSize(overlay.checks_status, kFont, m.font, m.thick, &baseline);
    const int w = std::min(ts.width + 2 * m.pad, std::max(width - chart_w - 3 * m.pad, 0));
    const int h = ts.height + baseline + 2 * m.pad;
    L.status_panel = cv::Rect(m.pad, height - h - m.pad, w, h);
  }
  return L;
}

void annotate(cv::Mat& frame, const Overlay& o) {
  CV_Assert(frame.type() == CV_8UC3);
  const Metrics m = metrics(frame.rows);
  const OverlayLayout L = overlayLayout(frame.cols, frame.rows, o);
  infoPanel(frame, L.info_panel, o, m);
  chartPanel(frame, L.chart_panel, o, m);
  if (!L.status_panel.empty()) statusPanel(frame, L.status_panel, o, m);
}

}  // namespace skyprune::render
