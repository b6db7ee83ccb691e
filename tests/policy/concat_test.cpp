#include "policy/concat.h"

#include <gtest/gtest.h>

namespace perch::policy {
namespace {

TEST(Concat, StacksRowsAndBroadcastsOverSteps) {
  Mat<float> a(1, 2), b(2, 2);
  a << 1, 2;
  b << 3, 4, 5, 6;
  Mat<float> out(3, 2);
  concat_rows<float>({a, b}, out);
  Mat<float> expected(3, 2);
  expected << 1, 2, 3, 4, 5, 6;
  EXPECT_EQ(out, expected);

  // A per-sample goal fed to each of 3 steps of a 2-sample window (time-major blocks).
  Mat<float> window = Mat<float>::Zero(2, 6);
  broadcast_over_steps<float>(a, 3, 2, 0, 1, window);
  Mat<float> w_expected(2, 6);
  w_expected << 0, 0, 0, 0, 0, 0, 1, 2, 1, 2, 1, 2;
  EXPECT_EQ(window, w_expected);

  // Two batches in one window: blocks 3 wide, the second batch (1 sample) at column 2.
  Mat<float> shared = Mat<float>::Zero(1, 6), one(1, 1);
  one << 9;
  broadcast_over_steps<float>(one, 2, 3, 2, 0, shared);
  Mat<float> s_expected(1, 6);
  s_expected << 0, 0, 9, 0, 0, 9;
  EXPECT_EQ(shared, s_expected);
}

}  // namespace
}  // namespace perch::policy
