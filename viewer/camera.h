#pragma once
// A pinhole camera for the viewer: where it is, what it looks at, its field of view; the view and
// projection matrices the renderer loads into GL; the projection of a world point to a pixel (the
// same maths, so tests can predict where a body must appear); and automatic framing of an approach.

#include <optional>
#include <vector>

#include <Eigen/Core>

namespace perch::viewer {

struct Camera {
  Eigen::Vector3d eye_W = Eigen::Vector3d(4.0, -6.0, 3.0);     ///< camera centre in W, m
  Eigen::Vector3d target_W = Eigen::Vector3d(0.0, -2.0, 1.5);  ///< point on the optical axis, m
  Eigen::Vector3d up_W = Eigen::Vector3d::UnitZ();             ///< image "up" hint in W (not parallel to the axis)
  double fov_y_rad = 0.7;  ///< vertical field of view, rad, in (0, π); 0.7 rad ≈ 40°
  double near_m = 0.05;    ///< near clip distance, m, > 0
  double far_m = 200.0;    ///< far clip distance, m, > near_m
};

/// Throws std::invalid_argument naming the bad field (coincident eye and target, up parallel to
/// the axis, fov outside (0, π), bad clip distances).
void validate(const Camera& camera);

/// World → eye transform in the OpenGL convention (eye looks down −z, y up), column-major.
[[nodiscard]] Eigen::Matrix4d view_matrix(const Camera& camera);
/// Eye → clip perspective projection (gluPerspective), `aspect` = width / height.
[[nodiscard]] Eigen::Matrix4d projection_matrix(const Camera& camera, double aspect);

/// Pixel where `p_W` appears in a width × height image: x to the right, y down from the top row,
/// pixel centres at +0.5. Empty when the point is behind the camera or outside the clip range.
[[nodiscard]] std::optional<Eigen::Vector2d> project_to_pixel(const Camera& camera, int width, int height,
                                                              const Eigen::Vector3d& p_W);

/// Direction from the target towards the eye for automatic framing: from +x (the incline tilts
/// about x, so the slope shows in profile), a little to −y and above.
[[nodiscard]] Eigen::Vector3d default_view_direction_W();

/// A camera that looks along −`view_direction_W` at the points' bounding sphere and backs off
/// until the sphere (scaled by `margin` ≥ 1) fits both the vertical and the horizontal field of
/// view. Throws std::invalid_argument for no points or non-finite points.
[[nodiscard]] Camera frame_points(const std::vector<Eigen::Vector3d>& points_W, double aspect,
                                  const Eigen::Vector3d& view_direction_W = default_view_direction_W(),
                                  double fov_y_rad = 0.7, double margin = 1.15);

}  // namespace perch::viewer
