// The training plot reads metrics.csv as documented and draws each curve where its data says.
#include "viewer/training_plot.h"

#include <cmath>

#include <gtest/gtest.h>

#include "viewer/canvas.h"

namespace perch::viewer {
namespace {

constexpr const char* kCsv =
    "q_updates,success_0,episodes,success_0.785398\n"
    "0,0.0,10,0.0\n"
    "10000,0.5,20,\n"
    "20000,1.0,30,0.25\n";

bool close_to(Rgb a, Rgb b, int tol) {
  return std::abs(a.r - b.r) <= tol && std::abs(a.g - b.g) <= tol && std::abs(a.b - b.b) <= tol;
}

TEST(TrainingPlot, ParsesTheDocumentedColumns) {
  const TrainingCurves c = parse_metrics_csv(kCsv);
  EXPECT_EQ(c.q_updates, (std::vector<double>{0, 10000, 20000}));
  ASSERT_EQ(c.angles_rad.size(), 2u);
  EXPECT_DOUBLE_EQ(c.angles_rad[1], 0.785398);
  EXPECT_EQ(c.success[0], (std::vector<double>{0.0, 0.5, 1.0}));
  EXPECT_TRUE(std::isnan(c.success[1][1]));  // empty cell = missing point
  EXPECT_TRUE(std::isnan(parse_metrics_csv("q_updates,success_0\n0,nan\n").success[0][0]));
}

TEST(TrainingPlot, CurvesSitWhereTheDataSays) {
  const TrainingCurves c = parse_metrics_csv(kCsv);
  const PlotParams params;
  const Image img = plot_training_curves(c, params);
  const PlotLayout l = plot_layout(c, params);
  const auto pixel = [&](double q, double s) {
    const Eigen::Vector2d p = l.to_pixel(q, s);
    return img.at(static_cast<int>(p.x()), static_cast<int>(p.y()));
  };
  // Curve 0 passes through its points and the midpoints of its segments...
  EXPECT_TRUE(close_to(pixel(10000, 0.5), curve_colour(0), 30));
  EXPECT_TRUE(close_to(pixel(5000, 0.25), curve_colour(0), 30));
  EXPECT_TRUE(close_to(pixel(15000, 0.75), curve_colour(0), 30));
  // ...and not where its data is not: above and below the line is background.
  EXPECT_TRUE(close_to(pixel(5000, 0.45), Rgb{255, 255, 255}, 40));
  EXPECT_TRUE(close_to(pixel(15000, 0.55), Rgb{255, 255, 255}, 40));
  // Curve 1 has a missing middle point: its markers show at both ends, no segment in between.
  EXPECT_TRUE(close_to(pixel(20000, 0.25), curve_colour(1), 30));
  EXPECT_TRUE(close_to(pixel(10000, 0.125), Rgb{255, 255, 255}, 40));
  // The axes map 0 updates to the left edge and the last row to the right edge of the plot area.
  EXPECT_DOUBLE_EQ(l.to_pixel(0, 0).x(), l.left_px);
  EXPECT_DOUBLE_EQ(l.to_pixel(20000, 1).x(), l.right_px);
  EXPECT_DOUBLE_EQ(l.to_pixel(0, 1).y(), l.top_px);
}

TEST(TrainingPlot, ErrorsNameRowColumnAndValue) {
  const auto error_of = [](const std::string& text) {
    try {
      (void)parse_metrics_csv(text, "run/metrics.csv");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of("updates,success_0\n1,0\n").find("first column must be q_updates"), std::string::npos);
  EXPECT_NE(error_of("q_updates,loss\n1,0\n").find("no success_<angle_rad> column"), std::string::npos);
  EXPECT_NE(error_of("q_updates,success_pi\n1,0\n").find("\"success_pi\""), std::string::npos);
  EXPECT_NE(
      error_of("q_updates,success_0\n1,1.5\n").find("row 2, column success_0: success must be in [0, 1], got \"1.5\""),
      std::string::npos);
  EXPECT_NE(error_of("q_updates,success_0\n5,0\n3,0\n").find("row 3: q_updates goes backwards"), std::string::npos);
  EXPECT_NE(error_of("q_updates,success_0\n1\n").find("row 2: 1 cells, header has 2"), std::string::npos);
  EXPECT_NE(error_of("q_updates,success_0\n").find("no data rows"), std::string::npos);
  EXPECT_THROW((void)read_metrics_csv("/nonexistent_perch_run"), std::runtime_error);
}

TEST(TrainingPlot, AngleLabelsUseFractionsOfPi) {
  EXPECT_EQ(angle_label(M_PI / 8), "π/8 (22.5°)");
  EXPECT_EQ(angle_label(3 * M_PI / 16), "3π/16 (33.75°)");
  EXPECT_EQ(angle_label(0.0), "0 (0°)");
  EXPECT_EQ(angle_label(0.4), "0.40 rad (22.9°)");
}

TEST(Canvas, TextDrawsGlyphPixels) {
  Image img(20, 10, {255, 255, 255});
  draw_text(img, 0, 0, "I", {0, 0, 0});
  // 'I' of the 5×7 font: a vertical bar in column 2, serifs in columns 1–3 of rows 0 and 6.
  EXPECT_EQ(img.at(2, 3), (Rgb{0, 0, 0}));
  EXPECT_EQ(img.at(1, 0), (Rgb{0, 0, 0}));
  EXPECT_EQ(img.at(1, 3), (Rgb{255, 255, 255}));
  EXPECT_EQ(text_width("π/8°"), 4 * 6);
}

}  // namespace
}  // namespace perch::viewer
