#pragma once
// The landing scene (design.md §3): a ground plane and a pole carrying a camera housing whose top
// plate is inclined about the world x axis by the goal angle. Parameters only; the Bullet world is
// built from them in bullet_world.{h,cpp}.

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace perch::physics {

struct SceneParams {
  Eigen::Vector3d pole_base_W = Eigen::Vector3d(0.0, -2.0, 0.0);  ///< pole foot on the ground, m
  double pole_radius_m = 0.05;
  double pole_height_m = 1.5;                  ///< ground to the housing's underside, m
  Eigen::Vector3d housing_half_extents_m = Eigen::Vector3d(0.15, 0.15, 0.10);  ///< camera box, m
  double plate_angle_rad = 0.0;                ///< incline of the top plate about +x_W, rad
  Eigen::Vector2d plate_half_size_m = Eigen::Vector2d(0.35, 0.35);  ///< plate half extents in its plane (x, y), m
  double plate_thickness_m = 0.02;
  double plate_friction = 0.8;                 ///< Coulomb friction coefficient (Bullet combines with the foot's)
  double plate_restitution = 0.05;
  double ground_friction = 0.8;
  double ground_restitution = 0.05;
};

/// Pose of the inclined plate's top-surface centre: the landing point and the landing attitude.
struct PlateFrame {
  Eigen::Vector3d p_WP_W;   ///< centre of the plate's top surface in W, m (the goal position's base)
  Eigen::Matrix3d R_WP;     ///< plate frame → world; z column is the surface normal (the goal z axis)
};

/// A shape of the static scene, for the Bullet world and the viewer alike.
struct ScenePrimitive {
  enum class Kind { kPlane, kBox, kCylinderZ } kind = Kind::kBox;
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();  ///< shape frame → world
  Eigen::Vector3d half_extents_m = Eigen::Vector3d::Zero(); ///< box: half sizes; cylinder: (r, r, h/2)
  enum class Role { kGround, kPole, kHousing, kPlate } role = Role::kHousing;
};

}  // namespace perch::physics
