#include "plot/figure.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "plot/drawing.hpp"
#include "plot/ticks.hpp"

namespace exo::plot {
namespace {

using detail::draw_polyline;
using detail::draw_text;
using detail::HAlign;
using detail::text_box_size;
using detail::TextStyle;
using detail::VAlign;

// ---- Look -----------------------------------------------------------------------------------

const cv::Scalar kBackground(255, 255, 255);
const cv::Scalar kGrid(228, 228, 228);
const cv::Scalar kMinorGrid(243, 243, 243);
const cv::Scalar kFrame(70, 70, 70);
const cv::Scalar kMarker(90, 90, 90);
const cv::Scalar kLegendBorder(170, 170, 170);

const TextStyle kFigureTitleStyle{cv::FONT_HERSHEY_DUPLEX, 0.85, 1, cv::Scalar(20, 20, 20)};
const TextStyle kPanelTitleStyle{cv::FONT_HERSHEY_DUPLEX, 0.62, 1, cv::Scalar(20, 20, 20)};
const TextStyle kAxisLabelStyle{cv::FONT_HERSHEY_SIMPLEX, 0.55, 1, cv::Scalar(20, 20, 20)};
const TextStyle kTickLabelStyle{cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, cv::Scalar(60, 60, 60)};
const TextStyle kLegendStyle{cv::FONT_HERSHEY_SIMPLEX, 0.5, 1, cv::Scalar(20, 20, 20)};
const TextStyle kMarkerStyle{cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, cv::Scalar(50, 50, 50)};

// Layout in pixels.
constexpr int kMinTitleBand = 24;
constexpr int kPanelTitleBand = 34;
constexpr int kNoPanelTitleBand = 16;
constexpr int kTickLength = 5;
constexpr int kRightMargin = 24;
constexpr int kMinPlotSide = 40;
constexpr int kMaxSide = 20000;
constexpr double kMaxPixels = 40e6;        // 120 MB of BGR: beyond this a figure is a mistake
constexpr double kAutoscaleMargin = 0.05;  // of the data span, above and below

// Tableau's 10-colour palette (RGB), widely used because its hues stay apart on screen and paper.
constexpr std::array<std::array<uint8_t, 3>, 10> kPalette{{{31, 119, 180},
                                                           {255, 127, 14},
                                                           {44, 160, 44},
                                                           {214, 39, 40},
                                                           {148, 103, 189},
                                                           {140, 86, 75},
                                                           {227, 119, 194},
                                                           {127, 127, 127},
                                                           {188, 189, 34},
                                                           {23, 190, 207}}};

/// The style scaled down (never up) so that text fits in max_width pixels: a long title shrinks
/// instead of running off the image.
TextStyle fitted(const TextStyle& style, const std::string& text, int max_width) {
  TextStyle result = style;
  const int width = text_box_size(text, style).width;
  if (width > max_width && max_width > 0) result.scale *= static_cast<double>(max_width) / width;
  return result;
}

// ---- Validation -----------------------------------------------------------------------------

std::string panel_name(std::size_t index, const Panel& panel) {
  std::string name = "panel " + std::to_string(index + 1);
  if (!panel.title.empty()) name += " (\"" + panel.title + "\")";
  return name;
}

std::string series_name(std::size_t index, const Series& series) {
  std::string name = "series " + std::to_string(index + 1);
  if (!series.label.empty()) name += " (\"" + series.label + "\")";
  return name;
}

int title_band_of(const Figure& figure) {
  return figure.title.empty() ? 0 : figure.title_height_px;
}

[[noreturn]] void invalid(const std::string& why) {
  throw std::runtime_error("invalid figure: " + why);
}

void check_range(const std::string& where, const std::pair<double, double>& range, bool log) {
  const auto [lo, hi] = range;
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi)) {
    invalid(where + " needs finite min < max, got [" + std::to_string(lo) + ", " +
            std::to_string(hi) + "]");
  }
  if (log && lo <= 0.0) {
    invalid(where + " is on a log axis and needs min > 0, got " + std::to_string(lo));
  }
}

void validate(const Figure& figure) {
  if (figure.panels.empty()) invalid("it has no panels");
  if (figure.width_px <= 0 || figure.panel_height_px <= 0) {
    invalid("width_px and panel_height_px must be > 0, got " + std::to_string(figure.width_px) +
            " x " + std::to_string(figure.panel_height_px));
  }
  if (!figure.title.empty() && figure.title_height_px < kMinTitleBand) {
    invalid("title_height_px must be >= " + std::to_string(kMinTitleBand) +
            " to fit the title, got " + std::to_string(figure.title_height_px));
  }
  const double height =
      title_band_of(figure) + static_cast<double>(figure.panel_height_px) * figure.panels.size();
  if (figure.width_px > kMaxSide || height > kMaxSide || figure.width_px * height > kMaxPixels) {
    invalid("the image would be " + std::to_string(figure.width_px) + " x " +
            std::to_string(static_cast<long long>(height)) + " px; at most " +
            std::to_string(kMaxSide) + " px a side and 40 Mpx in total");
  }
  for (std::size_t p = 0; p < figure.panels.size(); ++p) {
    const Panel& panel = figure.panels[p];
    const std::string where = panel_name(p, panel);
    if (panel.y_range) check_range(where + " y_range", *panel.y_range, panel.log_y);
    if (panel.x_range) check_range(where + " x_range", *panel.x_range, false);
    for (std::size_t s = 0; s < panel.series.size(); ++s) {
      const Series& series = panel.series[s];
      if (series.x.size() != series.y.size()) {
        invalid(where + " " + series_name(s, series) + ": x has " +
                std::to_string(series.x.size()) + " points but y has " +
                std::to_string(series.y.size()));
      }
      if (!std::isfinite(series.line_width) || series.line_width <= 0.0) {
        invalid(where + " " + series_name(s, series) + ": line_width must be finite and > 0");
      }
    }
    for (const Marker& marker : panel.vertical_markers) {
      if (!std::isfinite(marker.x)) {
        invalid(where + " marker \"" + marker.label + "\" has a non-finite x");
      }
    }
  }
}

// ---- Scales ---------------------------------------------------------------------------------

/// Maps data to [0, 1] along one axis, linearly or in log10.
struct AxisScale {
  double lo = 0.0;
  double hi = 1.0;
  bool log = false;

  double transform(double v) const { return log ? std::log10(v) : v; }
  double unit(double v) const {
    return (transform(v) - transform(lo)) / (transform(hi) - transform(lo));
  }
};

bool usable_y(double y, bool log) { return std::isfinite(y) && (!log || y > 0.0); }

/// [lo, hi] widened by `margin` of the span; a flat range (one value, or all points equal) gets
/// +-10 % of the value (+-1 around zero) so it still shows as a line in the middle of the axes.
std::pair<double, double> widen(double lo, double hi, double margin) {
  const double span = hi - lo;
  const double magnitude = std::max(std::fabs(lo), std::fabs(hi));
  if (span <= magnitude * 1e-12 || span == 0.0) {
    const double half = magnitude > 0.0 ? 0.1 * magnitude : 1.0;
    const double mid = 0.5 * (lo + hi);
    return {mid - half, mid + half};
  }
  return {lo - margin * span, hi + margin * span};
}

AxisScale x_scale_of(const Panel& panel) {
  if (panel.x_range) return {panel.x_range->first, panel.x_range->second, false};
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (const Series& series : panel.series) {
    for (std::size_t i = 0; i < series.x.size(); ++i) {
      if (std::isfinite(series.x[i]) && usable_y(series.y[i], panel.log_y)) {
        lo = std::min(lo, series.x[i]);
        hi = std::max(hi, series.x[i]);
      }
    }
  }
  // Markers count so that "converged at 21.3 s" is never silently off the axes.
  for (const Marker& marker : panel.vertical_markers) {
    lo = std::min(lo, marker.x);
    hi = std::max(hi, marker.x);
  }
  if (!(lo <= hi)) return {0.0, 1.0, false};
  // Tight in x: time series should start and end at the frame.
  const auto [wide_lo, wide_hi] = widen(lo, hi, 0.0);
  return {wide_lo, wide_hi, false};
}

AxisScale y_scale_of(const Panel& panel, const AxisScale& x) {
  if (panel.y_range) return {panel.y_range->first, panel.y_range->second, panel.log_y};
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (const Series& series : panel.series) {
    for (std::size_t i = 0; i < series.x.size(); ++i) {
      const double xi = series.x[i];
      const double yi = series.y[i];
      // Only points in the visible x range shape the y axis (matters with a fixed x_range).
      if (!std::isfinite(xi) || xi < x.lo || xi > x.hi || !usable_y(yi, panel.log_y)) continue;
      const double t = panel.log_y ? std::log10(yi) : yi;
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
  }
  if (!(lo <= hi)) return panel.log_y ? AxisScale{1.0, 10.0, true} : AxisScale{0.0, 1.0, false};
  if (!panel.log_y) {
    const auto [wide_lo, wide_hi] = widen(lo, hi, kAutoscaleMargin);
    return {wide_lo, wide_hi, false};
  }
  // Log axis: the margin is taken in decades; a flat loss gets half a decade either side.
  auto [log_lo, log_hi] = std::pair<double, double>{lo, hi};
  if (log_hi - log_lo < 1e-9) {
    log_lo -= 0.5;
    log_hi += 0.5;
  } else {
    const double pad = kAutoscaleMargin * (log_hi - log_lo);
    log_lo -= pad;
    log_hi += pad;
  }
  return {std::pow(10.0, log_lo), std::pow(10.0, log_hi), true};
}

AxisTicks ticks_for(const AxisScale& scale, int target_count) {
  return scale.log ? log_axis_ticks(scale.lo, scale.hi, target_count)
                   : linear_axis_ticks(scale.lo, scale.hi, target_count);
}

int widest_label(const AxisTicks& ticks) {
  int widest = 0;
  for (const auto& label : ticks.labels) {
    widest = std::max(widest, text_box_size(label, kTickLabelStyle).width);
  }
  return widest;
}

/// As many x ticks as fit without their labels touching.
AxisTicks x_ticks_fitting(const AxisScale& scale, int plot_width) {
  for (int target = std::max(3, plot_width / 90); target > 3; --target) {
    AxisTicks ticks = ticks_for(scale, target);
    if (ticks.values.size() < 2) return ticks;
    double closest_px = std::numeric_limits<double>::infinity();
    for (std::size_t i = 1; i < ticks.values.size(); ++i) {
      closest_px = std::min(
          closest_px, (scale.unit(ticks.values[i]) - scale.unit(ticks.values[i - 1])) * plot_width);
    }
    if (widest_label(ticks) + 14 <= closest_px) return ticks;
  }
  return ticks_for(scale, 3);
}

// ---- Series to pixels -----------------------------------------------------------------------

struct PixelSeries {
  std::vector<std::vector<cv::Point2d>> runs;  // polylines between gaps, plot-area pixels
  cv::Scalar color;
  int thickness = 1;
  bool dashed = false;
  std::string label;
};

/// Collapses consecutive points that fall into the same pixel column to (first, min, max, last)
/// in their original order: the drawn line is identical at this resolution, spikes stay, and a
/// million-point series costs a few thousand line segments.
class ColumnDecimator {
 public:
  explicit ColumnDecimator(std::vector<cv::Point2d>& out) : out_(out) {}

  void add(const cv::Point2d& p) {
    const double column = std::floor(p.x);
    if (count_ == 0 || column != column_) {
      flush();
      column_ = column;
      first_ = last_ = min_ = max_ = p;
      min_index_ = max_index_ = 0;
      count_ = 0;
    }
    // Pixel y grows downward, so "max" here is the lowest data value; either way both extremes
    // stay.
    if (p.y < min_.y) {
      min_ = p;
      min_index_ = count_;
    }
    if (p.y > max_.y) {
      max_ = p;
      max_index_ = count_;
    }
    last_ = p;
    ++count_;
  }

  void flush() {
    if (count_ == 0) return;
    out_.push_back(first_);
    const std::size_t last_index = count_ - 1;
    const bool min_first = min_index_ <= max_index_;
    const std::size_t a_index = min_first ? min_index_ : max_index_;
    const std::size_t b_index = min_first ? max_index_ : min_index_;
    if (a_index != 0 && a_index != last_index) out_.push_back(min_first ? min_ : max_);
    if (b_index != 0 && b_index != last_index && b_index != a_index) {
      out_.push_back(min_first ? max_ : min_);
    }
    if (last_index != 0) out_.push_back(last_);
    count_ = 0;
  }

 private:
  std::vector<cv::Point2d>& out_;
  double column_ = 0.0;
  cv::Point2d first_, last_, min_, max_;
  std::size_t min_index_ = 0, max_index_ = 0, count_ = 0;
};

cv::Scalar bgr(const std::array<uint8_t, 3>& rgb) { return cv::Scalar(rgb[2], rgb[1], rgb[0]); }

PixelSeries to_pixels(const Series& series, std::size_t index, const AxisScale& x,
                      const AxisScale& y, cv::Size plot, RenderReport& report) {
  PixelSeries pixels;
  pixels.color = bgr(series.rgb.value_or(default_series_rgb(index)));
  pixels.thickness = std::max(1, static_cast<int>(std::lround(series.line_width)));
  pixels.dashed = series.dashed;
  pixels.label = series.label.empty() ? "series " + std::to_string(index + 1) : series.label;

  // Data range endpoints land on the first and last pixel inside the frame.
  const double width = plot.width - 1;
  const double height = plot.height - 1;
  std::vector<cv::Point2d> run;
  ColumnDecimator decimator(run);
  const auto end_run = [&] {
    decimator.flush();
    if (!run.empty()) pixels.runs.push_back(std::move(run));
    run.clear();
  };
  for (std::size_t i = 0; i < series.x.size(); ++i) {
    const double xi = series.x[i];
    const double yi = series.y[i];
    if (!std::isfinite(xi) || !std::isfinite(yi)) {
      ++report.points_skipped_non_finite;
      end_run();
      continue;
    }
    if (y.log && yi <= 0.0) {
      ++report.points_skipped_non_positive;
      end_run();
      continue;
    }
    ++report.points_drawn;
    // Far-off points are kept finite and well inside double range; clipping handles the rest.
    const double px = std::clamp(x.unit(xi) * width, -1e9, 1e9);
    const double py = std::clamp((1.0 - y.unit(yi)) * height, -1e9, 1e9);
    decimator.add({px, py});
  }
  end_run();
  return pixels;
}

// ---- Panel layout and drawing
// --------------------------------------------------------------------------

int top_band_of(const Panel& panel) {
  return panel.title.empty() ? kNoPanelTitleBand : kPanelTitleBand;
}

/// Below the plot area: ticks, tick labels and, if any, the x-axis label.
int bottom_band_of(const Panel& panel) {
  const int ticks = kTickLength + 5 + text_box_size("0", kTickLabelStyle).height + 10;
  return panel.x_label.empty() ? ticks
                               : ticks + text_box_size(panel.x_label, kAxisLabelStyle).height + 12;
}

struct PanelAxes {
  AxisScale x, y;
  AxisTicks y_ticks;
};

/// Decades between consecutive ticks if every step is the same power of ten (1, 5, ...), else 0.
int decades_per_tick(const AxisTicks& ticks) {
  if (ticks.values.size() < 2) return 0;
  const double first = std::log10(ticks.values[1] / ticks.values[0]);
  const long rounded = std::lround(first);
  if (rounded < 1) return 0;
  for (std::size_t i = 1; i < ticks.values.size(); ++i) {
    if (std::fabs(std::log10(ticks.values[i] / ticks.values[i - 1]) - rounded) > 1e-6) return 0;
  }
  return static_cast<int>(rounded);
}

void draw_grid(cv::Mat& image, const cv::Rect& plot, const PanelAxes& axes,
               const AxisTicks& x_ticks) {
  const auto y_pixel = [&](double v) {
    return plot.y + static_cast<int>(std::lround((1.0 - axes.y.unit(v)) * (plot.height - 1)));
  };
  const int decades = axes.y.log ? decades_per_tick(axes.y_ticks) : 0;
  if (decades > 0) {
    // Light lines show the log scale between labelled ticks: at 2..9 x 10^k when every decade
    // is labelled, at every decade when only every n-th one is.
    const int first_decade = static_cast<int>(std::floor(std::log10(axes.y.lo)));
    const int last_decade = static_cast<int>(std::ceil(std::log10(axes.y.hi)));
    for (int k = first_decade; k <= last_decade; ++k) {
      for (int m = decades == 1 ? 2 : 1; m <= (decades == 1 ? 9 : 1); ++m) {
        const double v = m * std::pow(10.0, k);
        if (v <= axes.y.lo || v >= axes.y.hi) continue;
        const int row = y_pixel(v);
        cv::line(image, {plot.x, row}, {plot.x + plot.width - 1, row}, kMinorGrid, 1);
      }
    }
  }
  for (double v : axes.y_ticks.values) {
    const int row = y_pixel(v);
    cv::line(image, {plot.x, row}, {plot.x + plot.width - 1, row}, kGrid, 1);
  }
  for (double v : x_ticks.values) {
    const int column = plot.x + static_cast<int>(std::lround(axes.x.unit(v) * (plot.width - 1)));
    cv::line(image, {column, plot.y}, {column, plot.y + plot.height - 1}, kGrid, 1);
  }
}

void draw_ticks_and_labels(cv::Mat& image, const cv::Rect& plot, const PanelAxes& axes,
                           const AxisTicks& x_ticks) {
  for (std::size_t i = 0; i < axes.y_ticks.values.size(); ++i) {
    const int row = plot.y + static_cast<int>(std::lround(
                                 (1.0 - axes.y.unit(axes.y_ticks.values[i])) * (plot.height - 1)));
    cv::line(image, {plot.x - 1 - kTickLength, row}, {plot.x - 1, row}, kFrame, 1);
    draw_text(image, axes.y_ticks.labels[i], {plot.x - kTickLength - 6, row}, kTickLabelStyle,
              HAlign::kRight, VAlign::kMiddle);
  }
  const int bottom = plot.y + plot.height;
  for (std::size_t i = 0; i < x_ticks.values.size(); ++i) {
    const int column =
        plot.x + static_cast<int>(std::lround(axes.x.unit(x_ticks.values[i]) * (plot.width - 1)));
    cv::line(image, {column, bottom}, {column, bottom + kTickLength}, kFrame, 1);
    // Centred under the tick, but pushed inward at the image edges rather than cut off.
    const int half_width = text_box_size(x_ticks.labels[i], kTickLabelStyle).width / 2;
    const int centre = std::clamp(column, half_width + 2, image.cols - half_width - 2);
    draw_text(image, x_ticks.labels[i], {centre, bottom + kTickLength + 5}, kTickLabelStyle,
              HAlign::kCenter, VAlign::kTop);
  }
}

struct MarkerLabel {
  cv::Rect box;
  std::string text;
};

/// Draws the marker lines and lays out their labels (drawn later, above the legend): right of the
/// line (left of it near the right edge), stacked downward where two labels would overlap.
std::vector<MarkerLabel> draw_marker_lines(cv::Mat& plot_image, const Panel& panel,
                                           const AxisScale& x, RenderReport& report) {
  const cv::Rect2d clip(-2, -2, plot_image.cols + 4, plot_image.rows + 4);
  std::vector<MarkerLabel> labels;
  for (const Marker& marker : panel.vertical_markers) {
    const double u = x.unit(marker.x);
    if (u < 0.0 || u > 1.0) {
      ++report.markers_outside_x_range;
      continue;
    }
    const double column = u * (plot_image.cols - 1);
    draw_polyline(plot_image, {{column, 0.0}, {column, plot_image.rows - 1.0}}, kMarker, 1, true,
                  clip);
    if (marker.label.empty()) continue;
    const cv::Size size = text_box_size(marker.label, kMarkerStyle);
    const bool right_side = column + 6 + size.width + 4 < plot_image.cols;
    const int left =
        right_side ? static_cast<int>(column) + 6 : static_cast<int>(column) - 6 - size.width;
    cv::Rect box(left - 3, 4, size.width + 6, size.height + 6);
    const auto overlaps = [&](const cv::Rect& r) {
      return std::any_of(labels.begin(), labels.end(),
                         [&](const MarkerLabel& t) { return (t.box & r).area() > 0; });
    };
    while (overlaps(box) && box.y + box.height < plot_image.rows) box.y += box.height + 2;
    labels.push_back({box, marker.label});
  }
  return labels;
}

void draw_marker_labels(cv::Mat& plot_image, const std::vector<MarkerLabel>& labels) {
  for (const MarkerLabel& label : labels) {
    // On a white box so grid lines and data do not run through the text.
    cv::rectangle(plot_image, label.box, kBackground, cv::FILLED);
    draw_text(plot_image, label.text, {label.box.x + 3, label.box.y + 3}, kMarkerStyle,
              HAlign::kLeft, VAlign::kTop);
  }
}

void draw_legend_sample(cv::Mat& image, const PixelSeries& series, cv::Point left, int length) {
  draw_polyline(image, {cv::Point2d(left.x, left.y), cv::Point2d(left.x + length, left.y)},
                series.color, series.thickness, series.dashed,
                cv::Rect2d(0, 0, image.cols, image.rows));
}

/// A legend in the corner of the plot area that hides the least data (upper right on a tie).
void draw_legend(cv::Mat& plot_image, const std::vector<PixelSeries>& all_series,
                 const cv::Mat& occupancy) {
  if (all_series.empty()) return;
  constexpr int kSampleLength = 30;
  constexpr int kPad = 8;
  const int row_height = text_box_size("Ag", kLegendStyle).height + 8;
  int widest = 0;
  for (const auto& s : all_series)
    widest = std::max(widest, text_box_size(s.label, kLegendStyle).width);
  const int column_width = kSampleLength + 8 + widest + 16;
  const int rows_fit = std::max(1, (plot_image.rows - 2 * kPad - 8) / row_height);
  const int count = static_cast<int>(all_series.size());
  const int columns = (count + rows_fit - 1) / rows_fit;
  const int rows = (count + columns - 1) / columns;
  const cv::Size box_size(columns * column_width - 16 + 2 * kPad, rows * row_height + 2 * kPad - 8);

  constexpr int kInset = 8;
  const int right = plot_image.cols - kInset - box_size.width;
  const int bottom = plot_image.rows - kInset - box_size.height;
  const cv::Point corners[] = {
      {right, kInset}, {kInset, kInset}, {right, bottom}, {kInset, bottom}};
  cv::Rect best;
  int best_covered = std::numeric_limits<int>::max();
  const cv::Rect bounds(0, 0, plot_image.cols, plot_image.rows);
  for (const cv::Point& corner : corners) {
    const cv::Rect box = cv::Rect(corner, box_size) & bounds;
    const int covered = box.empty() ? 0 : cv::countNonZero(occupancy(box));
    if (covered < best_covered) {
      best_covered = covered;
      best = cv::Rect(corner, box_size);
    }
  }
  // Mostly opaque, so the data it covers still shows faintly instead of vanishing.
  const cv::Rect visible = best & bounds;
  if (!visible.empty()) {
    cv::Mat under = plot_image(visible);
    cv::addWeighted(under, 0.15, cv::Mat(under.size(), under.type(), kBackground), 0.85, 0.0,
                    under);
  }
  cv::rectangle(plot_image, best, kLegendBorder, 1);
  for (int i = 0; i < count; ++i) {
    const int column = i / rows;
    const int row = i % rows;
    const int left = best.x + kPad + column * column_width;
    const int middle = best.y + kPad + row * row_height + (row_height - 8) / 2;
    draw_legend_sample(plot_image, all_series[i], {left, middle}, kSampleLength);
    draw_text(plot_image, all_series[i].label, {left + kSampleLength + 8, middle}, kLegendStyle,
              HAlign::kLeft, VAlign::kMiddle);
  }
}

void draw_panel(cv::Mat& image, const Panel& panel, const PanelAxes& axes, const cv::Rect& area,
                const cv::Rect& plot, RenderReport& report) {
  const AxisTicks x_ticks = x_ticks_fitting(axes.x, plot.width);
  draw_grid(image, plot, axes, x_ticks);

  std::vector<PixelSeries> all_series;
  for (std::size_t s = 0; s < panel.series.size(); ++s) {
    all_series.push_back(to_pixels(panel.series[s], s, axes.x, axes.y, plot.size(), report));
  }
  // Draw inside the plot area's own view so nothing spills over the frame; clip a little beyond
  // it so line ends at the border are not cut short by the thickness.
  cv::Mat plot_image = image(plot);
  cv::Mat occupancy(plot.size(), CV_8U, cv::Scalar(0));
  const cv::Rect2d clip(-3, -3, plot.width + 6, plot.height + 6);
  for (const PixelSeries& series : all_series) {
    for (const auto& run : series.runs) {
      draw_polyline(plot_image, run, series.color, series.thickness, series.dashed, clip);
      draw_polyline(occupancy, run, cv::Scalar(255), series.thickness + 2, false, clip);
    }
  }
  const std::vector<MarkerLabel> marker_labels =
      draw_marker_lines(plot_image, panel, axes.x, report);
  for (const MarkerLabel& label : marker_labels) {
    cv::rectangle(occupancy, label.box, cv::Scalar(255), cv::FILLED);
  }
  draw_legend(plot_image, all_series, occupancy);
  draw_marker_labels(plot_image, marker_labels);

  cv::rectangle(image, {plot.x - 1, plot.y - 1}, {plot.x + plot.width, plot.y + plot.height},
                kFrame, 1);
  draw_ticks_and_labels(image, plot, axes, x_ticks);

  if (!panel.title.empty()) {
    draw_text(image, panel.title, {plot.x + plot.width / 2, area.y + 8},
              fitted(kPanelTitleStyle, panel.title, plot.width), HAlign::kCenter, VAlign::kTop);
  }
  if (!panel.x_label.empty()) {
    draw_text(image, panel.x_label, {plot.x + plot.width / 2, area.y + area.height - 6},
              kAxisLabelStyle, HAlign::kCenter, VAlign::kBottom);
  }
  if (!panel.y_label.empty()) {
    const int label_height = text_box_size(panel.y_label, kAxisLabelStyle).height;
    detail::draw_text_rotated_ccw(image, panel.y_label,
                                  {area.x + 10 + label_height / 2, plot.y + plot.height / 2},
                                  kAxisLabelStyle);
  }
}

}  // namespace

std::array<uint8_t, 3> default_series_rgb(std::size_t index) {
  return kPalette[index % kPalette.size()];
}

cv::Mat render(const Figure& figure, RenderReport* report) {
  validate(figure);
  RenderReport local_report;
  RenderReport& counts = report != nullptr ? *report : local_report;
  counts = RenderReport{};

  const int title_band = title_band_of(figure);
  const int height = title_band + figure.panel_height_px * static_cast<int>(figure.panels.size());

  // First pass: scales and y ticks of every panel, so one left margin fits all y tick labels and
  // the stacked panels share their left edge (time axes line up).
  std::vector<PanelAxes> axes(figure.panels.size());
  int left_margin = 0;
  for (std::size_t p = 0; p < figure.panels.size(); ++p) {
    const Panel& panel = figure.panels[p];
    const int top_band = top_band_of(panel);
    const int bottom_band = bottom_band_of(panel);
    const int plot_height = figure.panel_height_px - top_band - bottom_band;
    if (plot_height < kMinPlotSide) {
      invalid(panel_name(p, panel) + ": panel_height_px " + std::to_string(figure.panel_height_px) +
              " leaves no room for the axes; use at least " +
              std::to_string(kMinPlotSide + top_band + bottom_band));
    }
    axes[p].x = x_scale_of(panel);
    axes[p].y = y_scale_of(panel, axes[p].x);
    axes[p].y_ticks = ticks_for(axes[p].y, std::max(5, plot_height / 45));
    const int y_label_band =
        panel.y_label.empty() ? 0 : text_box_size(panel.y_label, kAxisLabelStyle).height + 14;
    left_margin =
        std::max(left_margin, 12 + y_label_band + widest_label(axes[p].y_ticks) + kTickLength + 8);
  }
  const int plot_width = figure.width_px - left_margin - kRightMargin;
  if (plot_width < kMinPlotSide) {
    invalid("width_px " + std::to_string(figure.width_px) +
            " leaves no room for the axes; use at least " +
            std::to_string(kMinPlotSide + left_margin + kRightMargin));
  }

  cv::Mat image(height, figure.width_px, CV_8UC3, kBackground);
  if (!figure.title.empty()) {
    draw_text(image, figure.title, {figure.width_px / 2, title_band / 2 + 4},
              fitted(kFigureTitleStyle, figure.title, figure.width_px - 16), HAlign::kCenter,
              VAlign::kMiddle);
  }
  for (std::size_t p = 0; p < figure.panels.size(); ++p) {
    const Panel& panel = figure.panels[p];
    const cv::Rect area(0, title_band + static_cast<int>(p) * figure.panel_height_px,
                        figure.width_px, figure.panel_height_px);
    const int top_band = top_band_of(panel);
    const cv::Rect plot(left_margin, area.y + top_band, plot_width,
                        figure.panel_height_px - top_band - bottom_band_of(panel));
    draw_panel(image, panel, axes[p], area, plot, counts);
  }
  return image;
}

namespace {

void write_image_png(const cv::Mat& image, const std::string& path);

}  // namespace

void write_png(const Figure& figure, const std::string& path, RenderReport* report) {
  cv::Mat image;
  try {
    image = render(figure, report);
  } catch (const std::runtime_error& error) {
    throw std::runtime_error("cannot write plot '" + path + "': " + error.what());
  }
  write_image_png(image, path);
}

cv::Mat render_side_by_side(const std::vector<Figure>& columns) {
  if (columns.empty()) throw std::runtime_error("side-by-side figure: no columns");
  std::vector<cv::Mat> images;
  int height = 0;
  for (const auto& figure : columns) {
    images.push_back(render(figure));
    height = std::max(height, images.back().rows);
  }
  for (auto& image : images) {
    if (image.rows < height) {
      cv::copyMakeBorder(image, image, 0, height - image.rows, 0, 0, cv::BORDER_CONSTANT,
                         kBackground);
    }
  }
  cv::Mat row;
  cv::hconcat(images, row);
  return row;
}

void write_png_side_by_side(const std::vector<Figure>& columns, const std::string& path) {
  cv::Mat image;
  try {
    image = render_side_by_side(columns);
  } catch (const std::runtime_error& error) {
    throw std::runtime_error("cannot write plot '" + path + "': " + error.what());
  }
  write_image_png(image, path);
}

namespace {

void write_image_png(const cv::Mat& image, const std::string& path) {
  const auto fail = [&](const std::string& why) {
    throw std::runtime_error("cannot write plot '" + path + "': " + why);
  };
  std::vector<uchar> png;
  if (!cv::imencode(".png", image, png)) fail("PNG encoding failed");

  namespace fs = std::filesystem;
  const fs::path target(path);
  if (target.empty()) fail("the path is empty");
  const fs::path directory = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code error;
  if (!fs::is_directory(directory, error)) {
    fail("directory '" + directory.string() + "' does not exist");
  }
  if (fs::is_directory(target, error)) fail("it is a directory");

  // Write beside the target and rename: the monitor rewrites plots while people look at them.
  const fs::path temporary = target.string() + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out)
      fail(std::string("cannot create '") + temporary.string() + "': " + std::strerror(errno));
    out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
    out.close();
    if (!out) {
      const std::string reason = std::strerror(errno);
      fs::remove(temporary, error);
      fail("writing '" + temporary.string() + "' failed: " + reason);
    }
  }
  fs::rename(temporary, target, error);
  if (error) {
    const std::string reason = error.message();
    fs::remove(temporary, error);
    fail("renaming the temporary file into place failed: " + reason);
  }
}

}  // namespace

}  // namespace exo::plot
