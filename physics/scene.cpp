#include "physics/scene.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace perch::physics {
namespace {

void require(bool ok, const std::string& field, const std::string& rule, double got) {
  if (ok) return;
  std::ostringstream os;
  os << "scene: " << field << " must be " << rule << ", got " << got;
  throw std::invalid_argument(os.str());
}

}  // namespace

void validate_scene(const SceneParams& s) {
  require(s.pole_base_W.allFinite(), "pole_base_W", "finite", s.pole_base_W.norm());
  require(s.pole_radius_m > 0 && std::isfinite(s.pole_radius_m), "pole_radius_m", "> 0 m", s.pole_radius_m);
  require(s.pole_height_m > 0 && std::isfinite(s.pole_height_m), "pole_height_m", "> 0 m", s.pole_height_m);
  for (int i = 0; i < 3; ++i) {
    require(s.housing_half_extents_m[i] > 0 && std::isfinite(s.housing_half_extents_m[i]),
            "housing_half_extents_m[" + std::to_string(i) + "]", "> 0 m", s.housing_half_extents_m[i]);
  }
  require(std::isfinite(s.plate_angle_rad) && std::abs(s.plate_angle_rad) < 0.5 * M_PI, "plate_angle_rad",
          "finite with |angle| < pi/2 rad", s.plate_angle_rad);
  for (int i = 0; i < 2; ++i) {
    require(s.plate_half_size_m[i] > 0 && std::isfinite(s.plate_half_size_m[i]),
            "plate_half_size_m[" + std::to_string(i) + "]", "> 0 m", s.plate_half_size_m[i]);
  }
  require(s.plate_thickness_m > 0 && std::isfinite(s.plate_thickness_m), "plate_thickness_m", "> 0 m",
          s.plate_thickness_m);
  for (auto [name, v] : {std::pair{"plate_friction", s.plate_friction},
                         {"structure_friction", s.structure_friction},
                         {"ground_friction", s.ground_friction}}) {
    require(v >= 0 && std::isfinite(v), name, ">= 0", v);
  }
  for (auto [name, v] : {std::pair{"plate_restitution", s.plate_restitution},
                         {"structure_restitution", s.structure_restitution},
                         {"ground_restitution", s.ground_restitution}}) {
    require(v >= 0 && v <= 1, name, "in [0, 1]", v);
  }
  require(s.ground_half_size_m > 0 && std::isfinite(s.ground_half_size_m), "ground_half_size_m", "> 0 m",
          s.ground_half_size_m);
}

double housing_top_z_m(const SceneParams& s) {
  return s.pole_base_W.z() + s.pole_height_m + 2.0 * s.housing_half_extents_m.z();
}

Eigen::Isometry3d plate_box_pose(const SceneParams& s) {
  const double theta = s.plate_angle_rad;
  const double half_t = 0.5 * s.plate_thickness_m;
  // The box's lowest point is at its centre − hy |sin θ| − (t/2) cos θ; put it on the housing top.
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
  X_WS.linear() = Eigen::AngleAxisd(-theta, Eigen::Vector3d::UnitX()).toRotationMatrix();
  X_WS.translation() = Eigen::Vector3d(
      s.pole_base_W.x(), s.pole_base_W.y(),
      housing_top_z_m(s) + s.plate_half_size_m.y() * std::abs(std::sin(theta)) + half_t * std::cos(theta));
  return X_WS;
}

PlateFrame plate_frame(const SceneParams& s) {
  const Eigen::Isometry3d X_WS = plate_box_pose(s);
  PlateFrame plate;
  plate.R_WP = X_WS.linear();
  plate.p_WP_W = X_WS * Eigen::Vector3d(0.0, 0.0, 0.5 * s.plate_thickness_m);
  return plate;
}

std::vector<ScenePrimitive> scene_primitives(const SceneParams& s) {
  using Kind = ScenePrimitive::Kind;
  using Role = ScenePrimitive::Role;
  std::vector<ScenePrimitive> out(4);

  out[0].kind = Kind::kPlane;
  out[0].role = Role::kGround;
  out[0].half_extents_m = Eigen::Vector3d(s.ground_half_size_m, s.ground_half_size_m, 0.0);

  out[1].kind = Kind::kCylinderZ;
  out[1].role = Role::kPole;
  out[1].X_WS.translation() = s.pole_base_W + Eigen::Vector3d(0, 0, 0.5 * s.pole_height_m);
  out[1].half_extents_m = Eigen::Vector3d(s.pole_radius_m, s.pole_radius_m, 0.5 * s.pole_height_m);

  out[2].kind = Kind::kBox;
  out[2].role = Role::kHousing;
  out[2].X_WS.translation() = s.pole_base_W + Eigen::Vector3d(0, 0, s.pole_height_m + s.housing_half_extents_m.z());
  out[2].half_extents_m = s.housing_half_extents_m;

  out[3].kind = Kind::kBox;
  out[3].role = Role::kPlate;
  out[3].X_WS = plate_box_pose(s);
  out[3].half_extents_m = Eigen::Vector3d(s.plate_half_size_m.x(), s.plate_half_size_m.y(), 0.5 * s.plate_thickness_m);
  return out;
}

const char* to_string(ScenePrimitive::Role role) {
  switch (role) {
    case ScenePrimitive::Role::kGround: return "ground";
    case ScenePrimitive::Role::kPole: return "pole";
    case ScenePrimitive::Role::kHousing: return "housing";
    case ScenePrimitive::Role::kPlate: return "plate";
  }
  return "unknown";
}

}  // namespace perch::physics
