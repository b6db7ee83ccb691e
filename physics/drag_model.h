#pragma once
// Quadratic body-frame drag (thesis eq. 1.4–1.5). Still air: the drag opposes the velocity
// relative to the world.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "physics/airframe.h"

namespace perch::physics {

/// eq. 1.4: F_drag,B = −½ ρ diag(A) diag(C_d) v_B |v_B| (N), v_B the body's velocity in B (m/s).
[[nodiscard]] Eigen::Vector3d drag_force_B(const Airframe& airframe, const Eigen::Vector3d& v_WB_B);

/// eq. 1.5: F_drag,W = R_WB F_drag,B (N), from the world-frame velocity v_WB_W (m/s).
[[nodiscard]] Eigen::Vector3d drag_force_W(const Airframe& airframe, const Eigen::Quaterniond& q_WB,
                                           const Eigen::Vector3d& v_WB_W);

}  // namespace perch::physics
