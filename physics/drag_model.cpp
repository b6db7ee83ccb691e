#include "physics/drag_model.h"

namespace perch::physics {

Eigen::Vector3d drag_force_B(const Airframe& airframe, const Eigen::Vector3d& v_WB_B) {
  // eq. 1.4, the diagonal matrices as element-wise products.
  const Eigen::Vector3d k =
      0.5 * airframe.air_density_kgpm3 * airframe.drag_area_m2.cwiseProduct(airframe.drag_coefficient);
  return -k.cwiseProduct(v_WB_B) * v_WB_B.norm();
}

Eigen::Vector3d drag_force_W(const Airframe& airframe, const Eigen::Quaterniond& q_WB, const Eigen::Vector3d& v_WB_W) {
  // Velocity into B, eq. 1.4 there, back to W by eq. 1.5.
  const Eigen::Matrix3d R_WB = q_WB.toRotationMatrix();
  return R_WB * drag_force_B(airframe, R_WB.transpose() * v_WB_W);
}

}  // namespace perch::physics
