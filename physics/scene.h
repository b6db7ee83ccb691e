#pragma once
// The landing scene (design.md §3): a ground plane and a pole carrying a camera housing whose top
// plate is inclined about the world x axis by the goal angle. Parameters only; the Bullet world is
// built from them in bullet_world.{h,cpp}.
//
// Geometry and sign convention: the pole stands on pole_base_W; the housing box sits on top of
// the pole; the plate is a thin box whose lowest edge rests on the housing's top face. The plate
// frame P is R_WP = Rx(−plate_angle_rad): for a positive angle its normal z_P = (0, sin θ, cos θ)
// leans toward +y_W, i.e. the surface faces the drone's start side (the drone starts near the
// origin, the pole is at y = −2 by default). Its high edge is the one nearer the pole base's −y.

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace perch::physics {

struct SceneParams {
  Eigen::Vector3d pole_base_W = Eigen::Vector3d(0.0, -2.0, 0.0);  ///< pole foot on the ground, m
  double pole_radius_m = 0.05;                                    ///< m, > 0
  double pole_height_m = 1.5;                                     ///< ground to the housing's underside, m, > 0
  Eigen::Vector3d housing_half_extents_m = Eigen::Vector3d(0.15, 0.15, 0.10);  ///< camera box, m
  double plate_angle_rad = 0.0;  ///< incline of the top plate (sign: see above), rad, |θ| < π/2
  Eigen::Vector2d plate_half_size_m = Eigen::Vector2d(0.35, 0.35);  ///< plate half extents in its plane (x, y), m
  double plate_thickness_m = 0.02;                                  ///< m, > 0
  /// Coulomb friction of the plate's top (a rubber pad). Bullet multiplies it by the drone's
  /// contact_friction (1.0 for the shipped airframes), so 1.2 is the effective coefficient:
  /// a plate at π/4 (tan = 1) holds a resting drone, π/3 (tan = 1.73) lets it slide.
  double plate_friction = 1.2;
  double plate_restitution = 0.05;      ///< dimensionless, [0, 1]
  double structure_friction = 0.6;      ///< pole and housing (painted metal), dimensionless
  double structure_restitution = 0.05;  ///< pole and housing, [0, 1]
  double ground_friction = 0.8;         ///< dimensionless
  double ground_restitution = 0.05;     ///< dimensionless, [0, 1]
  /// Half size of the ground's square footprint around the world origin, m. Past it there is no
  /// ground; keep it beyond the judge's out-of-bounds distance (20 m).
  double ground_half_size_m = 50.0;
};

/// Pose of the inclined plate's top-surface centre: the landing point and the landing attitude.
struct PlateFrame {
  Eigen::Vector3d p_WP_W;  ///< centre of the plate's top surface in W, m (the goal position's base)
  Eigen::Matrix3d R_WP;    ///< plate frame → world; z column is the surface normal (the goal z axis)

  [[nodiscard]] Eigen::Vector3d normal_W() const { return R_WP.col(2); }
};

/// A shape of the static scene, for the Bullet world and the viewer alike.
struct ScenePrimitive {
  /// kPlane: the ground, the square |x|, |y| ≤ half_extents_m.x() of the plane z_S = 0 (Bullet uses
  /// a 1 m thick box under it). kBox: a box of half_extents_m. kCylinderZ: axis z_S, radius
  /// half_extents_m.x(), half height half_extents_m.z().
  enum class Kind { kPlane, kBox, kCylinderZ } kind = Kind::kBox;
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();    ///< shape frame → world
  Eigen::Vector3d half_extents_m = Eigen::Vector3d::Zero();  ///< box: half sizes; cylinder: (r, r, h/2)
  enum class Role { kGround, kPole, kHousing, kPlate } role = Role::kHousing;
};

/// Throws std::invalid_argument naming the field and value if a parameter is out of range.
void validate_scene(const SceneParams& scene);

/// World height of the housing's top face, m.
[[nodiscard]] double housing_top_z_m(const SceneParams& scene);

/// The plate's top-surface centre and orientation (see the sign convention above).
[[nodiscard]] PlateFrame plate_frame(const SceneParams& scene);

/// The pose of the plate box's centre (X_WS of the kPlate primitive).
[[nodiscard]] Eigen::Isometry3d plate_box_pose(const SceneParams& scene);

/// Ground, pole, housing and plate, in that order (index = static_cast<int>(Role)).
[[nodiscard]] std::vector<ScenePrimitive> scene_primitives(const SceneParams& scene);

/// Short name of a role: "ground", "pole", "housing", "plate".
[[nodiscard]] const char* to_string(ScenePrimitive::Role role);

}  // namespace perch::physics
