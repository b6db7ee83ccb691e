#include "policy/polyak.h"

#include <cmath>

#include <gtest/gtest.h>

namespace perch::policy {
namespace {

TEST(Polyak, BlendsTowardSource) {
  Vec<double> source(2), target(2);
  source << 1.0, -2.0;
  target << 3.0, 5.0;
  polyak_update(source, 0.25, target);
  EXPECT_DOUBLE_EQ(target[0], 0.25 * 1.0 + 0.75 * 3.0);
  EXPECT_DOUBLE_EQ(target[1], 0.25 * -2.0 + 0.75 * 5.0);
}

TEST(Polyak, RepeatedUpdatesConvergeGeometrically) {
  Vec<double> source = Vec<double>::Constant(1, 1.0), target = Vec<double>::Zero(1);
  for (int k = 0; k < 100; ++k) polyak_update(source, 5e-3, target);
  EXPECT_NEAR(target[0], 1.0 - std::pow(1.0 - 5e-3, 100), 1e-12);
}

}  // namespace
}  // namespace perch::policy
