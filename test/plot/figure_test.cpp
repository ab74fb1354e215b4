#include "plot/figure.hpp"

#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace exo::plot {
namespace {

namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

fs::path output_dir() {
  const fs::path dir = fs::path(EXO_BINARY_DIR) / "test-output" / "plot";
  fs::create_directories(dir);
  return dir;
}

Series sampled(const std::string& label, int count, double x_max, double (*f)(double)) {
  Series s;
  s.label = label;
  for (int i = 0; i < count; ++i) {
    const double x = x_max * i / (count - 1);
    s.x.push_back(x);
    s.y.push_back(f(x));
  }
  return s;
}

Series constant(const std::string& label, double value, std::array<uint8_t, 3> rgb) {
  Series s;
  s.label = label;
  s.x = {0.0, 1.0};
  s.y = {value, value};
  s.rgb = rgb;
  return s;
}

/// Pixels within `tolerance` (per channel) of an RGB colour.
cv::Mat colour_mask(const cv::Mat& image, std::array<uint8_t, 3> rgb, int tolerance = 2) {
  const cv::Scalar bgr(rgb[2], rgb[1], rgb[0]);
  cv::Mat mask;
  cv::inRange(image, bgr - cv::Scalar::all(tolerance), bgr + cv::Scalar::all(tolerance), mask);
  return mask;
}

/// The image row holding the most pixels of a colour (the row of a horizontal line).
int densest_row(const cv::Mat& mask, int* count = nullptr) {
  cv::Mat per_row;
  cv::reduce(mask / 255, per_row, 1, cv::REDUCE_SUM, CV_32S);
  cv::Point where;
  double max_count = 0.0;
  cv::minMaxLoc(per_row, nullptr, &max_count, nullptr, &where);
  if (count != nullptr) *count = static_cast<int>(max_count);
  return where.y;
}

/// Two panels as the simulator draws them: tracking with a marker, and a log-scale loss.
Figure tracking_and_loss_figure() {
  Figure figure;
  figure.title = "1-DOF multi-controller, sine pilot, 10 % model error";
  figure.width_px = 1100;
  figure.panel_height_px = 360;

  Panel tracking;
  tracking.title = "Joint angle";
  tracking.x_label = "time [s]";
  tracking.y_label = "angle [rad]";
  tracking.series.push_back(
      sampled("pilot theta_h", 3000, 3.0, [](double t) { return 0.5 * std::sin(2 * kPi * t); }));
  tracking.series.push_back(sampled("exo theta_e", 3000, 3.0,
                                    [](double t) { return 0.47 * std::sin(2 * kPi * t - 0.15); }));
  tracking.series.push_back(sampled("predicted theta_d", 3000, 3.0,
                                    [](double t) { return 0.5 * std::sin(2 * kPi * t + 0.05); }));
  tracking.series.back().dashed = true;
  tracking.vertical_markers.push_back({1.2, "converged 1.2 s"});
  figure.panels.push_back(tracking);

  Panel loss;
  loss.title = "Critic loss";
  loss.x_label = "time [s]";
  loss.y_label = "loss";
  loss.log_y = true;
  loss.series.push_back(sampled("critic", 600, 3.0, [](double t) {
    return 2.0 * std::exp(-3.0 * t) + 1e-3 * (1.0 + 0.3 * std::sin(40 * t));
  }));
  loss.series.push_back(
      sampled("actor", 600, 3.0, [](double t) { return 0.5 * std::exp(-1.5 * t) + 5e-3; }));
  loss.vertical_markers.push_back({2.1, "actor converged 2.1 s"});
  figure.panels.push_back(loss);
  return figure;
}

TEST(WritePng, WritesARealPngOfTheExpectedSizeWithContent) {
  const Figure figure = tracking_and_loss_figure();
  const fs::path path = output_dir() / "tracking_and_loss.png";
  fs::remove(path);
  write_png(figure, path.string());

  const cv::Mat image = cv::imread(path.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty()) << "not a readable image: " << path;
  EXPECT_EQ(image.cols, 1100);
  EXPECT_EQ(image.rows, figure.title_height_px + 2 * 360);
  EXPECT_FALSE(fs::exists(path.string() + ".tmp")) << "temporary file left behind";

  // Far more than background: lines, text, grid, frames.
  cv::Mat gray;
  cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  const int non_background = cv::countNonZero(gray < 250);
  const int dark = cv::countNonZero(gray < 100);  // text, frames, ticks
  EXPECT_GT(non_background, image.total() / 50);
  EXPECT_GT(dark, 5000);
}

TEST(WritePng, SideBySideFiguresKeepTheirWidthsAndPadTheShorterWithWhite) {
  Figure full = tracking_and_loss_figure();  // 1100 wide, two panels
  Figure zoom = tracking_and_loss_figure();
  zoom.width_px = 600;
  zoom.panels.resize(1);
  const fs::path path = output_dir() / "side_by_side.png";
  fs::remove(path);
  write_png_side_by_side({full, zoom}, path.string());

  const cv::Mat image = cv::imread(path.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty()) << "not a readable image: " << path;
  EXPECT_EQ(image.cols, 1100 + 600);
  EXPECT_EQ(image.rows, full.title_height_px + 2 * 360);
  // The left column is the full figure as render() draws it.
  const cv::Mat alone = render(full);
  cv::Mat difference;
  cv::absdiff(image(cv::Rect(0, 0, 1100, alone.rows)), alone, difference);
  EXPECT_EQ(cv::countNonZero(difference.reshape(1)), 0);
  // Below the shorter right column: white only.
  const int zoom_rows = zoom.title_height_px + 360;
  cv::Mat gray;
  cv::cvtColor(image(cv::Rect(1100, zoom_rows, 600, image.rows - zoom_rows)), gray,
               cv::COLOR_BGR2GRAY);
  EXPECT_EQ(cv::countNonZero(gray < 255), 0);
  // And the zoom column is drawn (not blank).
  cv::cvtColor(image(cv::Rect(1100, 0, 600, zoom_rows)), gray, cv::COLOR_BGR2GRAY);
  EXPECT_GT(cv::countNonZero(gray < 100), 2000);

  EXPECT_THROW(render_side_by_side({}), std::runtime_error);
  Figure broken = zoom;
  broken.panels.clear();
  EXPECT_THROW(write_png_side_by_side({full, broken}, path.string()), std::runtime_error);
}

TEST(Render, EverySeriesColourAppearsAndUnusedColoursDoNot) {
  Figure figure = tracking_and_loss_figure();
  const std::array<uint8_t, 3> custom{200, 0, 120};
  figure.panels[1].series.push_back(constant("custom", 0.1, custom));
  const cv::Mat image = render(figure);
  ASSERT_EQ(image.type(), CV_8UC3);

  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_GT(cv::countNonZero(colour_mask(image, default_series_rgb(i))), 100)
        << "default colour " << i << " missing";
  }
  EXPECT_GT(cv::countNonZero(colour_mask(image, custom)), 100);
  // The check can fail: a palette colour that no series uses is absent.
  EXPECT_EQ(cv::countNonZero(colour_mask(image, default_series_rgb(5))), 0);
  // Default colours are distinct.
  for (std::size_t i = 0; i < 10; ++i) {
    for (std::size_t j = i + 1; j < 10; ++j)
      EXPECT_NE(default_series_rgb(i), default_series_rgb(j));
  }
}

TEST(Render, LogAxisSpacesDecadesEvenlyAndSkipsNonPositiveValues) {
  const std::array<uint8_t, 3> red{230, 0, 0}, green{0, 170, 0}, blue{0, 0, 230};
  Panel panel;
  panel.log_y = true;
  panel.y_range = std::pair{1e-3, 10.0};
  panel.series = {constant("0.01", 0.01, red), constant("0.1", 0.1, green),
                  constant("1", 1.0, blue)};
  Series with_invalid = constant("gappy", 1.0, blue);
  with_invalid.x = {0.0, 0.25, 0.5, 0.75, 1.0};
  with_invalid.y = {1.0, 0.0, -2.0, kNaN, 1.0};
  panel.series.push_back(with_invalid);
  Figure figure;
  figure.panels = {panel};

  RenderReport report;
  const cv::Mat image = render(figure, &report);
  EXPECT_EQ(report.points_skipped_non_positive, 2u);
  EXPECT_EQ(report.points_skipped_non_finite, 1u);

  const int row_001 = densest_row(colour_mask(image, red));
  const int row_01 = densest_row(colour_mask(image, green));
  const int row_1 = densest_row(colour_mask(image, blue));
  ASSERT_LT(row_1, row_01);
  ASSERT_LT(row_01, row_001);
  // On a log axis 0.1 sits half way between 0.01 and 1 (on a linear one it would be near 0.01).
  EXPECT_NEAR(row_01, 0.5 * (row_001 + row_1), 2.0);
  // Four decades over the plot height: a decade is a quarter of it.
  const double decade_px = 0.5 * (row_001 - row_1);
  EXPECT_NEAR(decade_px * 4.0, figure.panel_height_px * 0.8, figure.panel_height_px * 0.2);
}

TEST(Render, MillionPointSeriesKeepsASingleSpike) {
  Series noise;
  noise.label = "1e6 samples";
  noise.rgb = std::array<uint8_t, 3>{0, 0, 200};
  const int count = 1'000'000;
  noise.x.resize(count);
  noise.y.assign(count, 0.0);
  for (int i = 0; i < count; ++i) noise.x[i] = i * 1e-3;
  noise.y[count / 2] = 1.0;  // one sample: naive stride decimation would drop it
  Panel panel;
  panel.series = {noise};
  Figure figure;
  figure.panels = {panel};

  RenderReport report;
  const cv::Mat image = render(figure, &report);
  write_png(figure, (output_dir() / "million_points.png").string());  // for people to look at
  EXPECT_EQ(report.points_drawn, static_cast<std::size_t>(count));
  const cv::Mat mask = colour_mask(image, *noise.rgb, 40);
  // The baseline is a long horizontal line; the spike is a tall thin column in the middle.
  int baseline_count = 0;
  const int baseline_row = densest_row(mask, &baseline_count);
  EXPECT_GT(baseline_count, image.cols / 2);
  // Per column, the pixels above the baseline: the spike's column is tall; the legend's sample
  // line (same colour, horizontal) adds only a few per column.
  cv::Mat above_per_column;
  cv::reduce(mask.rowRange(0, baseline_row - 5) / 255, above_per_column, 0, cv::REDUCE_SUM, CV_32S);
  double tallest = 0.0;
  cv::Point tallest_at;
  cv::minMaxLoc(above_per_column, nullptr, &tallest, nullptr, &tallest_at);
  EXPECT_GT(tallest, baseline_row * 0.6) << "the spike was lost or cut short";
  EXPECT_NEAR(tallest_at.x, image.cols / 2.0, image.cols * 0.1);
  // And it stays thin: few columns are tall.
  EXPECT_LE(cv::countNonZero(above_per_column > baseline_row * 0.3), 6);
}

TEST(Render, DashedLinesHaveGaps) {
  const std::array<uint8_t, 3> colour{0, 120, 0};
  const auto line_pixels = [&](bool dashed) {
    Series s = constant("line", 0.0, colour);
    s.dashed = dashed;
    Panel panel;
    panel.y_range = std::pair{-1.0, 1.0};
    panel.series = {s};
    Figure figure;
    figure.panels = {panel};
    int count = 0;
    densest_row(colour_mask(render(figure), colour, 30), &count);
    return count;
  };
  const int solid = line_pixels(false);
  const int dashed = line_pixels(true);
  EXPECT_GT(solid, 800);
  EXPECT_GT(dashed, solid * 0.35);
  EXPECT_LT(dashed, solid * 0.85);
}

TEST(Render, DegenerateDataDoesNotCrash) {
  Panel panel;
  panel.series.push_back(constant("flat", 3.0, {10, 10, 200}));
  panel.series.push_back(Series{"single", {2.0}, {5.0}, std::nullopt});
  panel.series.push_back(Series{"all NaN", {kNaN, 1.0}, {0.0, kNaN}, std::nullopt});
  panel.series.push_back(Series{"empty", {}, {}, std::nullopt});
  panel.series.push_back(Series{"inf", {0.0, INFINITY, 1.0}, {1.0, 2.0, -INFINITY}, std::nullopt});
  Figure figure;
  figure.width_px = 600;
  figure.panel_height_px = 250;
  figure.panels = {panel, Panel{}};  // the second has nothing at all
  Panel log_nothing_positive;
  log_nothing_positive.log_y = true;
  log_nothing_positive.series.push_back(Series{"zeros", {0, 1}, {0, -1}, std::nullopt});
  figure.panels.push_back(log_nothing_positive);

  RenderReport report;
  const cv::Mat image = render(figure, &report);
  write_png(figure, (output_dir() / "degenerate.png").string());
  EXPECT_EQ(image.cols, 600);
  EXPECT_EQ(image.rows, 3 * 250);
  EXPECT_EQ(report.points_skipped_non_finite, 4u);
  EXPECT_EQ(report.points_skipped_non_positive, 2u);
  EXPECT_EQ(report.points_drawn, 2u + 1u + 1u);
  // The flat series shows as a line across the plot.
  int flat_count = 0;
  densest_row(colour_mask(image, {10, 10, 200}, 30), &flat_count);
  EXPECT_GT(flat_count, 200);  // it spans x 0..1 of the 0..2 axis: half the plot width
}

TEST(Render, MarkersOutsideAFixedRangeAreCounted) {
  Panel panel;
  panel.series.push_back(constant("y", 1.0, {0, 0, 255}));
  panel.x_range = std::pair{0.0, 1.0};
  panel.vertical_markers = {{0.5, "inside"}, {3.0, "outside"}};
  Figure figure;
  figure.panels = {panel};
  RenderReport report;
  render(figure, &report);
  EXPECT_EQ(report.markers_outside_x_range, 1u);
}

TEST(Render, AggregateInitialisationInTheDocumentedFieldOrderWorks) {
  // Callers write Series{label, x, y, rgb, width, dashed}, Panel{title, x_label, y_label, series,
  // markers, y_range, log_y} and Figure{title, width, panel_height, panels}; new fields go last.
  const Series loss{"loss", {1, 2, 3}, {1.0, 0.1, 0.01}, std::nullopt, 1.0, true};
  const Panel panel{"Loss", "epoch", "loss", {loss}, {{2.0, "converged"}}, std::nullopt, true};
  const Figure figure{"Learning curve", 800, 300, {panel}};
  const Panel partial{
      "Loss", "epoch", "loss", {Series{"only a label"}}};  // the rest defaulted, no warning
  const cv::Mat image = render(figure);
  EXPECT_EQ(image.cols, 800);
  EXPECT_EQ(image.rows, figure.title_height_px + 300);
  EXPECT_FALSE(partial.log_y);
  EXPECT_FALSE(partial.y_range.has_value());
}

void expect_invalid(const Figure& figure, const std::string& expected_in_message) {
  try {
    render(figure);
    ADD_FAILURE() << "no exception; expected one mentioning '" << expected_in_message << "'";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find(expected_in_message), std::string::npos)
        << error.what();
  }
}

TEST(Render, InvalidFiguresThrowWithAReason) {
  Figure no_panels;
  expect_invalid(no_panels, "no panels");

  Figure mismatch;
  Panel panel;
  panel.title = "Torque";
  panel.series.push_back(Series{"tau_h", {0, 1, 2}, {0, 1}, std::nullopt});
  mismatch.panels = {panel};
  expect_invalid(mismatch, "\"tau_h\"");
  expect_invalid(mismatch, "x has 3 points but y has 2");

  Figure zero_width;
  zero_width.width_px = 0;
  zero_width.panels = {Panel{}};
  expect_invalid(zero_width, "width_px");
  Figure negative_height;
  negative_height.panel_height_px = -5;
  negative_height.panels = {Panel{}};
  expect_invalid(negative_height, "panel_height_px");
  Figure too_small;
  too_small.panel_height_px = 60;
  too_small.panels = {Panel{}};
  expect_invalid(too_small, "use at least");

  Figure inverted;
  Panel inverted_panel;
  inverted_panel.y_range = std::pair{1.0, -1.0};
  inverted.panels = {inverted_panel};
  expect_invalid(inverted, "y_range");

  Figure log_from_zero;
  Panel log_panel;
  log_panel.log_y = true;
  log_panel.y_range = std::pair{0.0, 1.0};
  log_from_zero.panels = {log_panel};
  expect_invalid(log_from_zero, "log axis");

  Figure nan_marker;
  Panel marker_panel;
  marker_panel.vertical_markers = {{kNaN, "never"}};
  nan_marker.panels = {marker_panel};
  expect_invalid(nan_marker, "never");
}

void expect_write_fails(const Figure& figure, const std::string& path, const std::string& reason) {
  try {
    write_png(figure, path);
    ADD_FAILURE() << "writing '" << path << "' did not throw";
  } catch (const std::runtime_error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find(reason), std::string::npos) << message;
  }
}

TEST(WritePng, UnwritablePathsAndInvalidFiguresThrowWithThePath) {
  const Figure figure = tracking_and_loss_figure();
  expect_write_fails(figure, "/nonexistent-directory-for-exo-plot/figure.png", "does not exist");
  const fs::path directory = output_dir() / "a-directory.png";
  fs::create_directories(directory);
  expect_write_fails(figure, directory.string(), "is a directory");
  expect_write_fails(Figure{}, (output_dir() / "invalid.png").string(), "no panels");
  EXPECT_FALSE(fs::exists(output_dir() / "invalid.png"));
}

}  // namespace
}  // namespace exo::plot
