#pragma once
// Training curves: success rate vs Q-function updates, one line per incline angle, read from a
// run's metrics.csv and drawn by our own rasteriser (viewer/canvas.h) into a PNG-ready Image.
//
// metrics.csv (the contract with training/, documented in docs/viewer.md): a header row, then one
// row per evaluation. Column `q_updates` (integer ≥ 0, non-decreasing) must come first; every
// column named `success_<angle_rad>` (decimal radians, e.g. success_0.392699) is one curve with
// values in [0, 1]; an empty cell (or nan) is a missing point; other columns are ignored.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "viewer/image.h"

namespace perch::viewer {

struct TrainingCurves {
  std::vector<double> q_updates;             ///< x of every row
  std::vector<double> angles_rad;            ///< one per curve, from the column names
  std::vector<std::vector<double>> success;  ///< [curve][row], the y values; NaN = missing
  // How to draw them. The defaults are the landing runs' success curves; other curves (the
  // reference suite's returns, viewer/bench_curves.h) set their own.
  std::vector<std::string> labels;          ///< legend per curve; empty: angle_label(angles_rad[i])
  std::vector<std::vector<double>> spread;  ///< [curve][row] ± band (std over seeds); empty: none
  std::string x_label = "Q-function updates";
  std::string y_label = "success";
  bool percent = true;              ///< y ticks in % of [0, 1]; false: y_min..y_max in units
  double y_min = 0.0, y_max = 1.0;  ///< y range of the plot area
};

/// Parses metrics.csv text; `source` names the file in errors (row/column and the bad value).
[[nodiscard]] TrainingCurves parse_metrics_csv(std::string_view text, const std::string& source = "<string>");
/// Reads RUN_DIR/metrics.csv or a CSV file path. Throws std::runtime_error naming the path.
[[nodiscard]] TrainingCurves read_metrics_csv(const std::filesystem::path& file);

struct PlotParams {
  int width_px = 900;   ///< image width, px, ≥ 200
  int height_px = 540;  ///< image height, px, ≥ 150
  std::string title = "success rate vs Q-function updates";
};

/// Where data coordinates land in the image (the same mapping the plot draws with).
struct PlotLayout {
  int left_px = 0, right_px = 0, top_px = 0, bottom_px = 0;  ///< plot area, px (right/bottom exclusive)
  double x_min = 0.0, x_max = 1.0;                           ///< q_updates range of the x axis
  double y_min = 0.0, y_max = 1.0;                           ///< y range
  [[nodiscard]] Eigen::Vector2d to_pixel(double q_updates, double success) const;
};

[[nodiscard]] PlotLayout plot_layout(const TrainingCurves& curves, const PlotParams& params = {});
/// Colour of curve i (cycled from a 7-colour palette, one per thesis angle).
[[nodiscard]] Rgb curve_colour(std::size_t i);
/// "π/8 (22.5°)" for multiples of π/16, else "0.40 rad (22.9°)".
[[nodiscard]] std::string angle_label(double angle_rad);

/// Draws axes, ticks, grid, one line (with point markers) per curve and a legend.
/// Throws std::invalid_argument for bad params or no rows.
[[nodiscard]] Image plot_training_curves(const TrainingCurves& curves, const PlotParams& params = {});

}  // namespace perch::viewer
