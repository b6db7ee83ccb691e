// bench-rl learning curves for the plot: one curve per folder on the union of x values, rates in
// %, returns over their own range, and errors that name the folder.
#include "viewer/bench_curves.h"

#include <cmath>
#include <fstream>

#include <unistd.h>

#include <gtest/gtest.h>

namespace perch::viewer {
namespace {

namespace fs = std::filesystem;

fs::path bench(const std::string& name, const std::string& summary) {
  const fs::path d = fs::temp_directory_path() / ("perch_bench_curves_" + std::to_string(::getpid())) / name;
  fs::create_directories(d);
  std::ofstream(d / "summary.json") << summary;
  return d;
}

TEST(BenchCurves, OneCurvePerFolderOnTheUnionOfX) {
  const fs::path a = bench("her", R"({"curve_y": "eval_goal_rate", "curve": [
      {"q_updates": 2560, "mean": 0.1, "std": 0.05}, {"q_updates": 5120, "mean": 0.4, "std": 0.1}]})");
  const fs::path b = bench("demos", R"({"curve_y": "eval_goal_rate", "curve": [
      {"q_updates": 5120, "mean": 0.8, "std": 0.2}, {"q_updates": 7680, "mean": 0.9, "std": 0.0}]})");
  const TrainingCurves c = read_bench_curves({a, b / ""});
  EXPECT_EQ(c.q_updates, (std::vector<double>{2560, 5120, 7680}));
  ASSERT_EQ(c.success.size(), 2u);
  EXPECT_DOUBLE_EQ(c.success[0][1], 0.4);
  EXPECT_TRUE(std::isnan(c.success[0][2]));
  EXPECT_TRUE(std::isnan(c.success[1][0]));
  EXPECT_DOUBLE_EQ(c.spread[1][1], 0.2);
  EXPECT_EQ(c.labels, (std::vector<std::string>{"her", "demos"}));
  EXPECT_TRUE(c.percent);
  EXPECT_EQ(c.y_label, "goal rate");
  // It draws.
  const Image img = plot_training_curves(c);
  EXPECT_EQ(img.width, PlotParams{}.width_px);
  fs::remove_all(a.parent_path());
}

TEST(BenchCurves, ReturnsUseTheirOwnRange) {
  const fs::path a = bench("ppo", R"({"curve_y": "eval_return_mean", "curve": [
      {"env_steps": 65536, "mean": -300, "std": 50}, {"env_steps": 131072, "mean": 200, "std": 20}]})");
  const TrainingCurves c = read_bench_curves({a});
  EXPECT_FALSE(c.percent);
  EXPECT_EQ(c.x_label, "env steps");
  EXPECT_LT(c.y_min, -350.0);
  EXPECT_GT(c.y_max, 220.0);
  const PlotLayout l = plot_layout(c);
  EXPECT_NEAR(l.to_pixel(65536, c.y_min).y(), l.bottom_px, 1e-9);
  fs::remove_all(a.parent_path());
}

TEST(BenchCurves, ErrorsNameTheFolder) {
  const auto error_of = [](const std::vector<fs::path>& dirs) {
    try {
      (void)read_bench_curves(dirs);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of({"/nonexistent/bench"}).find("/nonexistent/bench/summary.json"), std::string::npos);
  const fs::path a =
      bench("rate", R"({"curve_y": "eval_goal_rate", "curve": [{"q_updates": 1, "mean": 0, "std": 0}]})");
  const fs::path b =
      bench("ret", R"({"curve_y": "eval_return_mean", "curve": [{"q_updates": 1, "mean": 0, "std": 0}]})");
  EXPECT_NE(error_of({a, b}).find("plots eval_return_mean"), std::string::npos);
  const fs::path e = bench("empty", R"({"curve": []})");
  EXPECT_NE(error_of({e}).find("no learning curve"), std::string::npos);
  fs::remove_all(a.parent_path());
}

}  // namespace
}  // namespace perch::viewer
