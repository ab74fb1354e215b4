#pragma once

// Figures for humans: stacked panels of line series written as PNG. Used by the simulator's
// --plot, the learning experiments and the monitor. Rendering is plain OpenCV (core, imgproc,
// imgcodecs) with Hershey fonts, so it needs no display, font files or GUI modules.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

namespace exo::plot {

// Every member has a default initialiser, so a partial aggregate initialiser such as
// Panel{"Loss", "epoch", "loss", {series}} compiles warning-free under -Wextra.

/// One line. NaN/inf points are skipped and leave a gap in the line.
struct Series {
  std::string label = {};      // shown in the legend ("series N" when empty)
  std::vector<double> x = {};  // same length as y
  std::vector<double> y = {};
  // Default: the series' index in a 10-colour palette (colours repeat from the 11th series on).
  std::optional<std::array<uint8_t, 3>> rgb = std::nullopt;
  double line_width = 1.5;  // pixels, rounded to a whole pixel (at least 1)
  bool dashed = false;
};

/// A vertical dashed line with a label, e.g. "converged 21.3 s".
struct Marker {
  double x = 0.0;
  std::string label = {};
};

/// One set of axes.
struct Panel {
  std::string title = {};
  std::string x_label = {};
  std::string y_label = {};
  std::vector<Series> series = {};
  std::vector<Marker> vertical_markers = {};
  // Default: autoscale with a 5 % margin (in decades on a log axis).
  std::optional<std::pair<double, double>> y_range = std::nullopt;
  bool log_y = false;  // for loss curves; non-positive values are skipped (gap in the line)
  // Default: tight around data and markers. Added after the original fields so that existing
  // aggregate initialisers keep their meaning.
  std::optional<std::pair<double, double>> x_range = std::nullopt;
};

/// Panels stacked vertically under a common title.
struct Figure {
  std::string title = {};
  int width_px = 1200;
  int panel_height_px = 400;
  std::vector<Panel> panels = {};
  // Additions beyond the original API stay at the end so aggregate initialisers keep working.
  int title_height_px = 48;  // band above the panels; only when title is not empty
};

/// What rendering left out, so a caller can tell a user that data were not drawn.
struct RenderReport {
  std::size_t points_drawn = 0;                 // valid points (may lie outside a fixed range)
  std::size_t points_skipped_non_finite = 0;    // x or y NaN/inf
  std::size_t points_skipped_non_positive = 0;  // y <= 0 on a log axis
  std::size_t markers_outside_x_range = 0;      // not drawn
};

/// Renders into a CV_8UC3 (BGR) image on a white background, width_px wide and
/// (title.empty() ? 0 : title_height_px) + panels.size() * panel_height_px high. Throws
/// std::runtime_error naming the panel and series if the figure is invalid: no panels, x/y size
/// mismatch, a size too small to hold axes (or absurdly large), an empty/inverted/non-finite fixed
/// range, a non-positive fixed range on a log axis, a non-finite marker.
cv::Mat render(const Figure& figure, RenderReport* report = nullptr);

/// Renders and writes a PNG (atomically: a temporary file in the same directory, then a rename,
/// so a viewer never sees half a file). Throws std::runtime_error with the path and the reason if
/// the figure is invalid or the file cannot be written.
void write_png(const Figure& figure, const std::string& path, RenderReport* report = nullptr);

/// Figures side by side, left to right (e.g. a full run beside a zoom of its end), each rendered
/// as by render(); shorter ones are padded with white at the bottom. Throws like render(), and
/// std::runtime_error when `columns` is empty.
cv::Mat render_side_by_side(const std::vector<Figure>& columns);

/// render_side_by_side() written as by write_png().
void write_png_side_by_side(const std::vector<Figure>& columns, const std::string& path);

/// The colour a series gets when it has none: the i-th entry of a 10-colour palette chosen to be
/// distinguishable (also in common colour-vision deficiencies, as far as 10 colours allow).
std::array<uint8_t, 3> default_series_rgb(std::size_t index);

}  // namespace exo::plot
