#pragma once
// State of the quadcopter's rigid body (thesis §1.1.1): s = [p, q, ṗ, ω].
// Frames (design.md §2): W is world ENU (z up, gravity −z), B is body FLU (thrust along +z_B).

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace perch::physics {

struct RigidBodyState {
  Eigen::Vector3d p_WB_W = Eigen::Vector3d::Zero();          ///< position of the body origin (CoM) in W, m
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();  ///< rotation body→world, [w, x, y, z] (eq. 1.7–1.9)
  Eigen::Vector3d v_WB_W = Eigen::Vector3d::Zero();          ///< linear velocity in W, m/s
  Eigen::Vector3d w_WB_B = Eigen::Vector3d::Zero();          ///< angular velocity in B, rad/s

  /// Body z axis expressed in W (third column of R_WB, eq. 1.9).
  [[nodiscard]] Eigen::Vector3d z_B_W() const { return q_WB * Eigen::Vector3d::UnitZ(); }
  [[nodiscard]] bool all_finite() const {
    return p_WB_W.allFinite() && q_WB.coeffs().allFinite() && v_WB_W.allFinite() && w_WB_B.allFinite();
  }
};

}  // namespace perch::physics
