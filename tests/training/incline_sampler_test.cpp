#include "training/incline_sampler.h"

#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

namespace perch::training {
namespace {

TEST(InclineSamplerTest, WithoutARecordEveryBinCountsAsMissedAndTheDrawIsUniform) {
  InclineSampler s(0.0, 0.9, 3, 10, 0.3);
  for (double p : s.bin_probabilities()) EXPECT_NEAR(p, 1.0 / 3.0, 1e-12);
  std::mt19937_64 rng(1);
  int counts[3] = {0, 0, 0};
  for (int i = 0; i < 30000; ++i) {
    const double a = s.draw(rng);
    ASSERT_GE(a, 0.0);
    ASSERT_LE(a, 0.9);
    ++counts[s.bin_of(a)];
  }
  for (int c : counts) EXPECT_NEAR(c / 30000.0, 1.0 / 3.0, 0.02);
}

TEST(InclineSamplerTest, BinsAreDrawnByTheirMissRateAboveTheUniformFloor) {
  InclineSampler s(0.0, 0.9, 3, 4, 0.3);
  // Bin 0 always reached, bin 1 half the time, bin 2 never: misses 0, 0.5, 1 (Σ 1.5).
  for (int i = 0; i < 4; ++i) {
    s.record(0.1, true);
    s.record(0.4, i % 2 == 0);
    s.record(0.8, false);
  }
  const std::vector<double> success = s.bin_success();
  EXPECT_DOUBLE_EQ(success[0], 1.0);
  EXPECT_DOUBLE_EQ(success[1], 0.5);
  EXPECT_DOUBLE_EQ(success[2], 0.0);
  const std::vector<double> p = s.bin_probabilities();
  EXPECT_NEAR(p[0], 0.1, 1e-12);
  EXPECT_NEAR(p[1], 0.1 + 0.7 * (0.5 / 1.5), 1e-12);
  EXPECT_NEAR(p[2], 0.1 + 0.7 * (1.0 / 1.5), 1e-12);
  std::mt19937_64 rng(2);
  int counts[3] = {0, 0, 0};
  for (int i = 0; i < 30000; ++i) ++counts[s.bin_of(s.draw(rng))];
  for (int b = 0; b < 3; ++b) EXPECT_NEAR(counts[b] / 30000.0, p[b], 0.02) << "bin " << b;
}

TEST(InclineSamplerTest, FrontierWeightingFavoursBinsReachedHalfTheTime) {
  InclineSampler s(0.0, 0.9, 3, 4, 0.3, InclineSampler::Weighting::kFrontier);
  // No record: each bin counts as ŝ = 1/2, so the draw starts uniform.
  for (double p : s.bin_probabilities()) EXPECT_NEAR(p, 1.0 / 3.0, 1e-12);
  // ŝ = 1, 1/2, 1/4: weights 0, 1/4, 3/16 (Σ 7/16).
  for (int i = 0; i < 4; ++i) {
    s.record(0.1, true);
    s.record(0.4, i % 2 == 0);
    s.record(0.8, i == 0);
  }
  const std::vector<double> p = s.bin_probabilities();
  EXPECT_NEAR(p[0], 0.1, 1e-12);
  EXPECT_NEAR(p[1], 0.1 + 0.7 * (4.0 / 7.0), 1e-12);
  EXPECT_NEAR(p[2], 0.1 + 0.7 * (3.0 / 7.0), 1e-12);
  // All or nothing everywhere: no frontier, uniform.
  InclineSampler edge(0.0, 1.0, 2, 2, 0.0, InclineSampler::Weighting::kFrontier);
  for (int i = 0; i < 2; ++i) {
    edge.record(0.2, true);
    edge.record(0.7, false);
  }
  for (double q : edge.bin_probabilities()) EXPECT_DOUBLE_EQ(q, 0.5);
}

TEST(InclineSamplerTest, TheWindowForgetsOldOutcomes) {
  InclineSampler s(0.0, 1.0, 1, 3, 0.0);
  for (int i = 0; i < 3; ++i) s.record(0.5, false);
  EXPECT_DOUBLE_EQ(s.bin_success()[0], 0.0);
  for (int i = 0; i < 3; ++i) s.record(0.5, true);
  EXPECT_DOUBLE_EQ(s.bin_success()[0], 1.0);
  // Every bin mastered: uniform (here the one bin).
  EXPECT_DOUBLE_EQ(s.bin_probabilities()[0], 1.0);
}

TEST(InclineSamplerTest, EveryBinMasteredDrawsUniformly) {
  InclineSampler s(0.0, 1.0, 2, 2, 0.0);
  for (int i = 0; i < 2; ++i) {
    s.record(0.2, true);
    s.record(0.7, true);
  }
  for (double p : s.bin_probabilities()) EXPECT_DOUBLE_EQ(p, 0.5);
}

TEST(InclineSamplerTest, InclinesOutsideTheRangeCountInTheEdgeBins) {
  InclineSampler s(0.2, 0.8, 3, 5, 0.3);
  EXPECT_EQ(s.bin_of(-1.0), 0);
  EXPECT_EQ(s.bin_of(0.8), 2);
  EXPECT_EQ(s.bin_of(5.0), 2);
  EXPECT_EQ(s.bin_of(0.45), 1);
  // A degenerate range is one incline: every draw is it.
  InclineSampler point(0.5, 0.5, 4, 5, 0.3);
  std::mt19937_64 rng(3);
  for (int i = 0; i < 10; ++i) EXPECT_DOUBLE_EQ(point.draw(rng), 0.5);
}

TEST(InclineSamplerTest, RefusesBadParametersNamingThem) {
  auto error = [](double lo, double hi, int bins, int window, double floor) -> std::string {
    try {
      InclineSampler s(lo, hi, bins, window, floor);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(error(0.9, 0.1, 3, 5, 0.3).find("min_rad <= max_rad"), std::string::npos);
  EXPECT_NE(error(0.0, 0.9, 0, 5, 0.3).find("bins must be >= 1, got 0"), std::string::npos);
  EXPECT_NE(error(0.0, 0.9, 3, 0, 0.3).find("window must be >= 1, got 0"), std::string::npos);
  EXPECT_NE(error(0.0, 0.9, 3, 5, 1.5).find("floor must be in [0, 1]"), std::string::npos);
  EXPECT_EQ(error(0.0, 0.9, 3, 5, 0.3), "");
}

}  // namespace
}  // namespace perch::training
