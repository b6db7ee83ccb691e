#include "viewer/training_plot.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "viewer/canvas.h"

namespace perch::viewer {
namespace {

std::vector<std::string> split_csv_line(std::string_view line) {
  std::vector<std::string> cells;
  std::string cell;
  for (char c : line) {
    if (c == ',') {
      cells.push_back(cell);
      cell.clear();
    } else if (c != '\r') {
      cell += c;
    }
  }
  cells.push_back(cell);
  for (auto& s : cells) {
    const auto b = s.find_first_not_of(" \t");
    const auto e = s.find_last_not_of(" \t");
    s = b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
  }
  return cells;
}

// Strict decimal parse: the whole cell must be a finite number.
bool parse_number(const std::string& s, double& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && std::isfinite(out);
}

// 1-2-5 tick step giving about `target` intervals over `span`.
double nice_step(double span, int target) {
  const double raw = span / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * mag >= raw) return m * mag;
  }
  return 10.0 * mag;
}

std::string format_count(double v) {
  char buf[32];
  if (std::abs(v) >= 1e6) {
    std::snprintf(buf, sizeof buf, "%gM", v / 1e6);
  } else if (std::abs(v) >= 1e3) {
    std::snprintf(buf, sizeof buf, "%gk", v / 1e3);
  } else {
    std::snprintf(buf, sizeof buf, "%g", v);
  }
  return buf;
}

constexpr Rgb kBackground{255, 255, 255};
constexpr Rgb kAxis{40, 40, 40};
constexpr Rgb kGridLine{225, 225, 225};

}  // namespace

TrainingCurves parse_metrics_csv(std::string_view text, const std::string& source) {
  const auto fail = [&](const std::string& what) { throw std::runtime_error("metrics " + source + ": " + what); };
  std::vector<std::string_view> lines;
  for (std::size_t pos = 0; pos <= text.size();) {
    const std::size_t nl = text.find('\n', pos);
    const std::string_view line = text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    if (!line.empty() && line != "\r") lines.push_back(line);
    if (nl == std::string_view::npos) break;
    pos = nl + 1;
  }
  if (lines.empty()) fail("empty file (expected a header row starting with q_updates)");
  const std::vector<std::string> header = split_csv_line(lines[0]);
  if (header.empty() || header[0] != "q_updates") {
    fail("first column must be q_updates, got \"" + (header.empty() ? std::string() : header[0]) + "\"");
  }
  TrainingCurves c;
  std::vector<std::size_t> columns;  // CSV column of each curve
  const std::string prefix = "success_";
  for (std::size_t k = 1; k < header.size(); ++k) {
    if (header[k].rfind(prefix, 0) != 0) continue;
    double angle = 0.0;
    if (!parse_number(header[k].substr(prefix.size()), angle)) {
      fail("column " + std::to_string(k + 1) + " \"" + header[k] + "\": expected success_<angle in radians>");
    }
    c.angles_rad.push_back(angle);
    columns.push_back(k);
  }
  if (columns.empty()) fail("no success_<angle_rad> column in the header");
  c.success.resize(columns.size());
  for (std::size_t r = 1; r < lines.size(); ++r) {
    const std::vector<std::string> cells = split_csv_line(lines[r]);
    const std::string where = "row " + std::to_string(r + 1);
    if (cells.size() != header.size()) {
      fail(where + ": " + std::to_string(cells.size()) + " cells, header has " + std::to_string(header.size()));
    }
    double q = 0.0;
    if (!parse_number(cells[0], q) || q < 0) fail(where + ": q_updates must be a number ≥ 0, got \"" + cells[0] + "\"");
    if (!c.q_updates.empty() && q < c.q_updates.back()) {
      fail(where + ": q_updates goes backwards (" + cells[0] + " after " + format_count(c.q_updates.back()) + ")");
    }
    c.q_updates.push_back(q);
    for (std::size_t i = 0; i < columns.size(); ++i) {
      const std::string& cell = cells[columns[i]];
      double v = std::numeric_limits<double>::quiet_NaN();
      const bool missing = cell.empty() || cell == "nan" || cell == "NaN" || cell == "-nan";
      if (!missing && (!parse_number(cell, v) || v < 0.0 || v > 1.0)) {
        fail(where + ", column " + header[columns[i]] + ": success must be in [0, 1], got \"" + cell + "\"");
      }
      c.success[i].push_back(v);
    }
  }
  if (c.q_updates.empty()) fail("no data rows after the header");
  return c;
}

TrainingCurves read_metrics_csv(const std::filesystem::path& path) {
  const std::filesystem::path file = std::filesystem::is_directory(path) ? path / "metrics.csv" : path;
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read metrics " + file.string() + " (missing or unreadable)");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_metrics_csv(text.str(), file.string());
}

Eigen::Vector2d PlotLayout::to_pixel(double q_updates, double success) const {
  const double fx = x_max > x_min ? (q_updates - x_min) / (x_max - x_min) : 0.5;
  const double fy = y_max > y_min ? (success - y_min) / (y_max - y_min) : 0.5;
  return {left_px + fx * (right_px - left_px), bottom_px - fy * (bottom_px - top_px)};
}

PlotLayout plot_layout(const TrainingCurves& curves, const PlotParams& p) {
  PlotLayout l;
  l.left_px = 70;
  l.right_px = p.width_px - 190;  // legend column on the right
  l.top_px = 40;
  l.bottom_px = p.height_px - 50;
  l.x_min = 0.0;
  l.x_max = curves.q_updates.empty() ? 1.0 : std::max(curves.q_updates.back(), 1.0);
  l.y_min = curves.y_min;
  l.y_max = curves.y_max;
  return l;
}

Rgb curve_colour(std::size_t i) {
  static constexpr std::array<Rgb, 7> kPalette = {
      {{31, 119, 180}, {255, 127, 14}, {44, 160, 44}, {214, 39, 40}, {148, 103, 189}, {140, 86, 75}, {227, 119, 194}}};
  return kPalette[i % kPalette.size()];
}

std::string angle_label(double angle_rad) {
  char buf[64];
  const double deg = angle_rad * 180.0 / M_PI;
  const double sixteenths = angle_rad * 16.0 / M_PI;
  const long k = std::lround(sixteenths);
  if (std::abs(sixteenths - k) < 1e-3) {
    if (k == 0) return "0 (0°)";
    long num = k, den = 16;
    while (num % 2 == 0 && den > 1) {
      num /= 2;
      den /= 2;
    }
    const std::string n = num == 1 ? "π" : std::to_string(num) + "π";
    std::snprintf(buf, sizeof buf, "%s%s (%.4g°)", n.c_str(), den == 1 ? "" : ("/" + std::to_string(den)).c_str(), deg);
    return buf;
  }
  std::snprintf(buf, sizeof buf, "%.2f rad (%.3g°)", angle_rad, deg);
  return buf;
}

Image plot_training_curves(const TrainingCurves& curves, const PlotParams& p) {
  if (p.width_px < 200 || p.height_px < 150) {
    throw std::invalid_argument("plot: size must be at least 200×150 px, got " + std::to_string(p.width_px) + "×" +
                                std::to_string(p.height_px));
  }
  if (curves.q_updates.empty()) throw std::invalid_argument("plot: no data rows");
  const PlotLayout l = plot_layout(curves, p);
  Image img(p.width_px, p.height_px, kBackground);

  // Grid and y ticks: every 20 % for rates, else on a 1-2-5 step.
  const double y_step = curves.percent ? 0.2 : nice_step(l.y_max - l.y_min, 5);
  for (double v = std::ceil(l.y_min / y_step) * y_step; v <= l.y_max + 1e-9 * std::abs(l.y_max); v += y_step) {
    const double y = l.to_pixel(0, v).y();
    draw_line(img, l.left_px, y, l.right_px, y, kGridLine);
    char pct[16];
    std::snprintf(pct, sizeof pct, "%ld%%", std::lround(100 * v));
    const std::string label = curves.percent ? std::string(pct) : format_count(std::abs(v) < 1e-9 * y_step ? 0.0 : v);
    draw_text(img, l.left_px - 8 - text_width(label), static_cast<int>(y) - 4, label, kAxis);
  }
  // x ticks on a 1-2-5 step.
  const double step = nice_step(l.x_max - l.x_min, 6);
  for (double x = 0.0; x <= l.x_max + 1e-9 * l.x_max; x += step) {
    const double px = l.to_pixel(x, 0).x();
    draw_line(img, px, l.top_px, px, l.bottom_px, kGridLine);
    draw_line(img, px, l.bottom_px, px, l.bottom_px + 5, kAxis);
    const std::string label = format_count(x);
    draw_text(img, static_cast<int>(px) - text_width(label) / 2, l.bottom_px + 9, label, kAxis);
  }
  // Axes.
  draw_line(img, l.left_px, l.top_px, l.left_px, l.bottom_px, kAxis, 1.5);
  draw_line(img, l.left_px, l.bottom_px, l.right_px, l.bottom_px, kAxis, 1.5);
  draw_text(img, (l.left_px + l.right_px - text_width(curves.x_label)) / 2, p.height_px - 22, curves.x_label, kAxis);
  draw_text(img, 8, l.top_px - 22, curves.y_label, kAxis);
  draw_text(img, (l.left_px + l.right_px - text_width(p.title, 2)) / 2, 10, p.title, kAxis, 2);

  // Curves: segments between consecutive present points (a missing cell breaks the line).
  for (std::size_t i = 0; i < curves.success.size(); ++i) {
    const Rgb colour = curve_colour(i);
    const auto& ys = curves.success[i];
    // The ± band as two thin lines in a lighter shade.
    if (i < curves.spread.size()) {
      const Rgb light{static_cast<std::uint8_t>((colour.r + 2 * 255) / 3),
                      static_cast<std::uint8_t>((colour.g + 2 * 255) / 3),
                      static_cast<std::uint8_t>((colour.b + 2 * 255) / 3)};
      for (double sign : {-1.0, 1.0}) {
        for (std::size_t r = 0; r + 1 < ys.size(); ++r) {
          if (std::isnan(ys[r]) || std::isnan(ys[r + 1])) continue;
          const auto band = [&](std::size_t k) {
            return std::clamp(ys[k] + sign * curves.spread[i][k], l.y_min, l.y_max);  // a rate stays in [0, 1]
          };
          const Eigen::Vector2d a = l.to_pixel(curves.q_updates[r], band(r));
          const Eigen::Vector2d b = l.to_pixel(curves.q_updates[r + 1], band(r + 1));
          draw_line(img, a.x(), a.y(), b.x(), b.y(), light, 1.0);
        }
      }
    }
    for (std::size_t r = 0; r < ys.size(); ++r) {
      if (std::isnan(ys[r])) continue;
      const Eigen::Vector2d a = l.to_pixel(curves.q_updates[r], ys[r]);
      if (r + 1 < ys.size() && !std::isnan(ys[r + 1])) {
        const Eigen::Vector2d b = l.to_pixel(curves.q_updates[r + 1], ys[r + 1]);
        draw_line(img, a.x(), a.y(), b.x(), b.y(), colour, 2.5);
      }
      fill_rect(img, static_cast<int>(a.x()) - 2, static_cast<int>(a.y()) - 2, 5, 5, colour);
    }
    // Legend entry.
    const int ly = l.top_px + 10 + static_cast<int>(i) * 18;
    draw_line(img, l.right_px + 15, ly + 4, l.right_px + 40, ly + 4, colour, 2.5);
    draw_text(img, l.right_px + 48, ly, i < curves.labels.size() ? curves.labels[i] : angle_label(curves.angles_rad[i]),
              kAxis);
  }
  return img;
}

}  // namespace perch::viewer
