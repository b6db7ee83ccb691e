#include "viewer/camera.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

namespace perch::viewer {

void validate(const Camera& camera) {
  const Eigen::Vector3d axis = camera.target_W - camera.eye_W;
  if (!camera.eye_W.allFinite() || !camera.target_W.allFinite() || !camera.up_W.allFinite()) {
    throw std::invalid_argument("camera: eye, target and up must be finite");
  }
  if (axis.norm() < 1e-9) throw std::invalid_argument("camera: eye and target coincide");
  if (axis.normalized().cross(camera.up_W.normalized()).norm() < 1e-6) {
    throw std::invalid_argument("camera: up is parallel to the viewing axis");
  }
  if (!(camera.fov_y_rad > 0.0 && camera.fov_y_rad < M_PI)) {
    throw std::invalid_argument("camera: fov_y_rad must be in (0, π), got " + std::to_string(camera.fov_y_rad));
  }
  if (!(camera.near_m > 0.0 && camera.far_m > camera.near_m)) {
    throw std::invalid_argument("camera: need 0 < near_m < far_m, got near " + std::to_string(camera.near_m) +
                                ", far " + std::to_string(camera.far_m));
  }
}

Eigen::Matrix4d view_matrix(const Camera& camera) {
  // gluLookAt: rows of R_EW are the eye axes (x right, y up, z back) in W.
  const Eigen::Vector3d f = (camera.target_W - camera.eye_W).normalized();
  const Eigen::Vector3d s = f.cross(camera.up_W).normalized();
  const Eigen::Vector3d u = s.cross(f);
  Eigen::Matrix4d V = Eigen::Matrix4d::Identity();
  V.block<1, 3>(0, 0) = s.transpose();
  V.block<1, 3>(1, 0) = u.transpose();
  V.block<1, 3>(2, 0) = -f.transpose();
  V.block<3, 1>(0, 3) = -V.block<3, 3>(0, 0) * camera.eye_W;
  return V;
}

Eigen::Matrix4d projection_matrix(const Camera& camera, double aspect) {
  const double f = 1.0 / std::tan(0.5 * camera.fov_y_rad);
  const double n = camera.near_m, fa = camera.far_m;
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  P(0, 0) = f / aspect;
  P(1, 1) = f;
  P(2, 2) = (fa + n) / (n - fa);
  P(2, 3) = 2.0 * fa * n / (n - fa);
  P(3, 2) = -1.0;
  return P;
}

std::optional<Eigen::Vector2d> project_to_pixel(const Camera& camera, int width, int height,
                                                const Eigen::Vector3d& p_W) {
  const Eigen::Vector4d clip =
      projection_matrix(camera, static_cast<double>(width) / height) * view_matrix(camera) * p_W.homogeneous();
  if (clip.w() <= 0.0) return std::nullopt;
  const Eigen::Vector3d ndc = clip.head<3>() / clip.w();
  if (std::abs(ndc.z()) > 1.0) return std::nullopt;
  // Viewport transform; GL's window y is up, image rows go down.
  return Eigen::Vector2d(0.5 * (ndc.x() + 1.0) * width, 0.5 * (1.0 - ndc.y()) * height);
}

Eigen::Vector3d default_view_direction_W() { return Eigen::Vector3d(1.0, -0.45, 0.35).normalized(); }

Camera frame_points(const std::vector<Eigen::Vector3d>& points_W, double aspect,
                    const Eigen::Vector3d& view_direction_W, double fov_y_rad, double margin) {
  if (points_W.empty()) throw std::invalid_argument("frame_points: no points to frame");
  Eigen::AlignedBox3d box;
  for (const auto& p : points_W) {
    if (!p.allFinite()) throw std::invalid_argument("frame_points: a point is not finite");
    box.extend(p);
  }
  const Eigen::Vector3d centre = box.center();
  double radius = 0.25;  // m: never zoom closer than a quarter metre around a single point
  for (const auto& p : points_W) radius = std::max(radius, (p - centre).norm());
  // The sphere fits where the narrower of the two half-angles sees it.
  const double half_fov_y = 0.5 * fov_y_rad;
  const double half_fov_x = std::atan(std::tan(half_fov_y) * aspect);
  const double distance = margin * radius / std::sin(std::min(half_fov_x, half_fov_y));
  Camera camera;
  camera.target_W = centre;
  camera.eye_W = centre + distance * view_direction_W.normalized();
  camera.fov_y_rad = fov_y_rad;
  camera.near_m = std::max(0.01, 0.05 * (distance - radius));
  camera.far_m = std::max(200.0, 4.0 * (distance + radius));
  return camera;
}

}  // namespace perch::viewer
