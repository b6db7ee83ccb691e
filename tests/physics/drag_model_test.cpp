// Tests of physics/drag_model: eq. 1.4 by hand, and the frame change of eq. 1.5.
#include "physics/drag_model.h"

#include <gtest/gtest.h>

namespace perch::physics {
namespace {

TEST(DragModel, Equation1_4ByHand) {
  Airframe a;
  a.air_density_kgpm3 = 1.2;
  a.drag_area_m2 = Eigen::Vector3d(0.1, 0.2, 0.3);
  a.drag_coefficient = Eigen::Vector3d(1.0, 0.5, 2.0);
  const Eigen::Vector3d v(3.0, -4.0, 0.0);  // |v| = 5
  const Eigen::Vector3d f = drag_force_B(a, v);
  EXPECT_NEAR(f.x(), -0.5 * 1.2 * 0.1 * 1.0 * 3.0 * 5.0, 1e-12);
  EXPECT_NEAR(f.y(), -0.5 * 1.2 * 0.2 * 0.5 * -4.0 * 5.0, 1e-12);
  EXPECT_NEAR(f.z(), 0.0, 1e-12);
}

TEST(DragModel, WorldFrameDragRotatesWithTheBody) {
  Airframe a;
  a.drag_area_m2 = Eigen::Vector3d(0.1, 0.4, 0.2);
  a.drag_coefficient = Eigen::Vector3d::Ones();
  // Yawed by 90°: world x is body −y, so a world-x velocity sees the body's y area.
  const Eigen::Quaterniond q(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  const Eigen::Vector3d f_W = drag_force_W(a, q, Eigen::Vector3d(2.0, 0.0, 0.0));
  EXPECT_NEAR(f_W.x(), -0.5 * a.air_density_kgpm3 * 0.4 * 4.0, 1e-12);
  EXPECT_NEAR(f_W.y(), 0.0, 1e-12);
}

}  // namespace
}  // namespace perch::physics
