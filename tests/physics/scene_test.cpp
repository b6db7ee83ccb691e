// Tests of physics/scene: the plate's sign convention and placement, the primitive list.
#include "physics/scene.h"

#include <cmath>

#include <gtest/gtest.h>

namespace perch::physics {
namespace {

// A positive angle tilts the normal toward +y_W: toward the drone's start side (the pole is at
// y = −2, the drone starts near the origin).
TEST(PlateFrame, PositiveAngleTiltsTheNormalTowardTheStartSide) {
  SceneParams s;
  s.plate_angle_rad = M_PI / 8;
  const PlateFrame p = plate_frame(s);
  EXPECT_NEAR(p.normal_W().x(), 0.0, 1e-15);
  EXPECT_NEAR(p.normal_W().y(), std::sin(M_PI / 8), 1e-15);
  EXPECT_NEAR(p.normal_W().z(), std::cos(M_PI / 8), 1e-15);
  // Horizontally, the normal points from the plate toward the start.
  const Eigen::Vector3d to_start = Eigen::Vector3d::Zero() - p.p_WP_W;
  EXPECT_GT(p.normal_W().head<2>().dot(to_start.head<2>()), 0.0);
}

// The plate's lowest point rests on the housing's top face, for any angle.
TEST(PlateFrame, LowestEdgeRestsOnTheHousing) {
  for (double angle : {0.0, 0.3, -0.3, 1.0}) {
    SceneParams s;
    s.plate_angle_rad = angle;
    const ScenePrimitive plate = scene_primitives(s)[3];
    double lowest = 1e9;
    for (int sx : {-1, 1})
      for (int sy : {-1, 1})
        for (int sz : {-1, 1}) {
          lowest = std::min(lowest, (plate.X_WS * plate.half_extents_m.cwiseProduct(Eigen::Vector3d(sx, sy, sz))).z());
        }
    EXPECT_NEAR(lowest, housing_top_z_m(s), 1e-12) << angle;
  }
}

TEST(ScenePrimitives, GroundPoleHousingPlateInRoleOrder) {
  const std::vector<ScenePrimitive> prims = scene_primitives(SceneParams{});
  ASSERT_EQ(prims.size(), 4u);
  for (size_t i = 0; i < prims.size(); ++i) EXPECT_EQ(static_cast<size_t>(prims[i].role), i);
  EXPECT_EQ(prims[0].kind, ScenePrimitive::Kind::kPlane);
  EXPECT_EQ(prims[1].kind, ScenePrimitive::Kind::kCylinderZ);
  // The pole reaches from the ground to the housing's underside.
  EXPECT_NEAR(prims[1].X_WS.translation().z() - prims[1].half_extents_m.z(), 0.0, 1e-12);
  EXPECT_NEAR(prims[2].X_WS.translation().z() - prims[2].half_extents_m.z(), SceneParams{}.pole_height_m, 1e-12);
}

TEST(ValidateScene, NamesTheBadField) {
  SceneParams s;
  s.plate_angle_rad = 2.0;
  try {
    validate_scene(s);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("plate_angle_rad"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace perch::physics
