// The renderer draws what the projection says: drone parts land on the pixels that
// project_to_pixel predicts, in their colours, and the inclined plate shows its true angle.
#include "viewer/scene_renderer.h"

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "physics/scene.h"
#include "tests/temp_path.h"
#include "tests/viewer/test_airframe.h"

namespace perch::viewer {
namespace {

enum class Part { kSky, kBody, kRotorPositive, kRotorNegative, kOther };

// Lit colours keep their hue: classify by channel dominance, sky by closeness to the clear colour.
Part classify(Rgb c) {
  const int r = c.r, g = c.g, b = c.b;
  const Rgb sky = Palette::kSky;
  if (std::abs(r - sky.r) < 10 && std::abs(g - sky.g) < 10 && std::abs(b - sky.b) < 10) return Part::kSky;
  if (b > r + 60 && b > g + 40) return Part::kBody;
  if (r > g + 80 && r > b + 80) return Part::kRotorPositive;
  if (r > b + 80 && g > b + 80 && std::abs(r - g) < 60) return Part::kRotorNegative;
  return Part::kOther;
}

Part part_at(const Image& img, const Camera& cam, const Eigen::Vector3d& p_W) {
  const auto px = project_to_pixel(cam, img.width, img.height, p_W);
  EXPECT_TRUE(px.has_value());
  if (!px) return Part::kOther;
  return classify(img.at(static_cast<int>(px->x()), static_cast<int>(px->y())));
}

class SceneRendererTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { renderer_ = new SceneRenderer(RendererParams{320, 240, 4}); }
  static void TearDownTestSuite() {
    delete renderer_;
    renderer_ = nullptr;
  }
  static SceneRenderer* renderer_;
};
SceneRenderer* SceneRendererTest::renderer_ = nullptr;

TEST_F(SceneRendererTest, UsesMultisampling) { EXPECT_EQ(renderer_->msaa_samples(), 4); }

TEST_F(SceneRendererTest, DronePartsAppearWhereTheProjectionSays) {
  RenderScene scene;
  scene.airframe = testing::test_quad();
  scene.drone.p_WB_W = Eigen::Vector3d(0.3, -0.2, 1.0);
  Camera cam;
  cam.eye_W = scene.drone.p_WB_W + Eigen::Vector3d(0.0, -0.6, 2.2);
  cam.target_W = scene.drone.p_WB_W;
  cam.fov_y_rad = 0.5;

  // Given yaw 0, 0.5 rad (not a symmetry of the X-quad) and 90°, when rendered from above, then each rotor disc's
  // centre shows its spin colour, the body centre is body blue, and a point beside the drone is sky.
  for (const double yaw : {0.0, 0.5, M_PI / 2}) {
    SCOPED_TRACE("yaw " + std::to_string(yaw));
    scene.drone.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
    const Image img = renderer_->render(scene, cam);
    const Eigen::Matrix3d R_WB = scene.drone.q_WB.toRotationMatrix();
    // On the body's top face, between the diagonal arms that cross over its centre.
    const Eigen::Vector3d top_of_body_W = scene.drone.p_WB_W + R_WB * Eigen::Vector3d(0.05, 0, 0.031);
    EXPECT_EQ(part_at(img, cam, top_of_body_W), Part::kBody);
    for (const auto& rotor : scene.airframe.rotors) {
      // Sample halfway between hub and rim, off the arm that runs under the hub.
      const Eigen::Vector3d on_disc_B =
          rotor.p_BR_B +
          Eigen::Vector3d(0.05, -0.05, 0.01).cwiseProduct(Eigen::Vector3d(rotor.p_BR_B.y() > 0 ? 1 : -1, 1, 1));
      EXPECT_EQ(part_at(img, cam, scene.drone.p_WB_W + R_WB * on_disc_B),
                rotor.yaw_sign > 0 ? Part::kRotorPositive : Part::kRotorNegative)
          << "rotor at " << rotor.p_BR_B.transpose();
    }
    EXPECT_EQ(part_at(img, cam, scene.drone.p_WB_W + Eigen::Vector3d(0.55, 0.0, 0.0)), Part::kSky);
  }
}

TEST_F(SceneRendererTest, TiltedDroneMovesItsRotorsWithIt) {
  // A 26° roll about x_B lifts the +y rotors and drops the −y ones; seen from +x and a little
  // above, the +y rotors must appear above the body centre's row and the −y ones below it.
  RenderScene scene;
  scene.airframe = testing::test_quad();
  scene.drone.p_WB_W = Eigen::Vector3d(0, 0, 1.0);
  scene.drone.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.45, Eigen::Vector3d::UnitX()));
  Camera cam;
  cam.eye_W = Eigen::Vector3d(3.0, 0.0, 2.2);
  cam.target_W = scene.drone.p_WB_W;
  cam.fov_y_rad = 0.35;
  const Image img = renderer_->render(scene, cam);
  const Eigen::Matrix3d R_WB = scene.drone.q_WB.toRotationMatrix();
  for (const auto& rotor : scene.airframe.rotors) {
    if (rotor.p_BR_B.x() < 0) continue;  // the near rotors (x > 0) hide the far ones
    const Eigen::Vector3d disc_W = scene.drone.p_WB_W + R_WB * (rotor.p_BR_B + Eigen::Vector3d(0, 0, 0.01));
    EXPECT_EQ(part_at(img, cam, disc_W), rotor.yaw_sign > 0 ? Part::kRotorPositive : Part::kRotorNegative)
        << "rotor at " << rotor.p_BR_B.transpose();
    const double row = project_to_pixel(cam, img.width, img.height, disc_W)->y();
    const double centre_row = project_to_pixel(cam, img.width, img.height, scene.drone.p_WB_W)->y();
    EXPECT_EQ(row<centre_row, rotor.p_BR_B.y()> 0);
  }
}

class PlateAngleTest : public SceneRendererTest, public ::testing::WithParamInterface<double> {};

TEST_P(PlateAngleTest, TopEdgeSlopeInSideViewIsThePlateAngle) {
  physics::SceneParams params;
  params.plate_angle_rad = GetParam();
  params.plate_half_size_m = Eigen::Vector2d(0.35, 0.35);
  RenderScene scene;
  scene.airframe = testing::test_quad();
  scene.drone.p_WB_W = Eigen::Vector3d(0, 0, -50);  // out of view
  for (const auto& prim : physics::scene_primitives(params)) {
    if (prim.role == physics::ScenePrimitive::Role::kPlate) scene.primitives.push_back(prim);
  }
  ASSERT_EQ(scene.primitives.size(), 1u);
  // Side view along −x from far away (lines in planes x = const keep their slope in the image).
  const physics::PlateFrame plate = physics::plate_frame(params);
  Camera cam;
  cam.target_W = plate.p_WP_W;
  cam.eye_W = plate.p_WP_W + Eigen::Vector3d(12.0, 0, 0);
  cam.fov_y_rad = 0.1;
  const Image img = renderer_->render(scene, cam);

  // Topmost non-sky row of each column across the middle 70 % of the plate's width.
  const double u_left = project_to_pixel(cam, img.width, img.height, plate.p_WP_W - Eigen::Vector3d(0, 0.3, 0))->x();
  const double u_right = project_to_pixel(cam, img.width, img.height, plate.p_WP_W + Eigen::Vector3d(0, 0.3, 0))->x();
  const int u0 = static_cast<int>(u_left + 0.15 * (u_right - u_left));
  const int u1 = static_cast<int>(u_right - 0.15 * (u_right - u_left));
  ASSERT_GT(u1 - u0, 40);
  double su = 0, sv = 0, suu = 0, suv = 0;
  int n = 0;
  for (int u = u0; u <= u1; ++u) {
    for (int v = 0; v < img.height; ++v) {
      if (classify(img.at(u, v)) != Part::kSky) {
        su += u;
        sv += v;
        suu += double(u) * u;
        suv += double(u) * v;
        ++n;
        break;
      }
    }
  }
  ASSERT_GT(n, 40);
  const double slope = (n * suv - su * sv) / (n * suu - su * su);  // dv/du, image rows down
  // Image right is +y_W; the top surface runs along (0, n_z, −n_y), so dv/du = n_y / n_z.
  const Eigen::Vector3d normal = plate.normal_W();
  const double expected_rad = std::atan2(normal.y(), normal.z());
  EXPECT_NEAR(std::atan(slope), expected_rad, 0.01) << "plate angle " << GetParam();
  EXPECT_NEAR(std::abs(expected_rad), std::abs(GetParam()), 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Angles, PlateAngleTest, ::testing::Values(0.0, M_PI / 8, M_PI / 4, M_PI / 3, -M_PI / 6));

TEST_F(SceneRendererTest, GhostIsTranslucentOverTheSky) {
  RenderScene scene;
  scene.airframe = testing::test_quad();
  scene.drone.p_WB_W = Eigen::Vector3d(0, 0, -50);
  scene.goal_X_WB = goal_pose(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::UnitZ());
  Camera cam;
  cam.eye_W = Eigen::Vector3d(0, -0.5, 3);
  cam.target_W = Eigen::Vector3d(0, 0, 1);
  const Image img = renderer_->render(scene, cam);
  const auto px = project_to_pixel(cam, img.width, img.height, Eigen::Vector3d(0, 0, 1.03));
  ASSERT_TRUE(px);
  const Rgb c = img.at(static_cast<int>(px->x()), static_cast<int>(px->y()));
  // Neither the sky nor the opaque body colour: a blend of the ghost over the sky.
  EXPECT_NE(classify(c), Part::kSky);
  EXPECT_NE(classify(c), Part::kBody);
  EXPECT_GT(c.r, 120);
}

TEST(SceneRenderer, RejectsBadParamsAndCamera) {
  EXPECT_THROW(SceneRenderer(RendererParams{8, 480, 4}), std::invalid_argument);
  EXPECT_THROW(SceneRenderer(RendererParams{640, 480, 1}), std::invalid_argument);
  SceneRenderer r(RendererParams{64, 48, 0});
  EXPECT_EQ(r.msaa_samples(), 0);
  Camera cam;
  cam.target_W = cam.eye_W;
  try {
    (void)r.render(RenderScene{}, cam);
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("eye and target coincide"), std::string::npos) << e.what();
  }
}

TEST(ImagePng, BadOutputPathNamesThePath) {
  const Image img(4, 4, {1, 2, 3});
  const std::filesystem::path bad = "/nonexistent_perch_dir/snap.png";
  try {
    write_png(img, bad);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(bad.string()), std::string::npos) << e.what();
  }
}

TEST(ImagePng, RoundTripsPixels) {
  Image img(5, 3, {10, 20, 30});
  img.set(4, 2, {200, 100, 50});
  const auto file = perch::test::temp_path("perch_viewer_roundtrip.png");
  write_png(img, file);
  const Image back = read_png(file);
  std::filesystem::remove(file);
  EXPECT_EQ(back.width, 5);
  EXPECT_EQ(back.height, 3);
  EXPECT_EQ(back.rgb, img.rgb);
}

}  // namespace
}  // namespace perch::viewer
