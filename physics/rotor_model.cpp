#include "physics/rotor_model.h"

#include <algorithm>
#include <cmath>

namespace perch::physics {

MixerMatrix mixer_matrix(const Airframe& airframe) {
  const auto n = static_cast<Eigen::Index>(airframe.rotors.size());
  MixerMatrix mixer(4, n);
  const double k_f = airframe.thrust_coefficient;
  const double k_m = airframe.moment_coefficient;
  for (Eigen::Index i = 0; i < n; ++i) {
    const RotorSpec& rotor = airframe.rotors[static_cast<size_t>(i)];
    // Thrust k_f ω² along +z_B at p_i gives the moment p_i × (0, 0, k_f ω²) = k_f ω² (p_y, −p_x, 0).
    mixer(0, i) = k_f;
    mixer(1, i) = k_f * rotor.p_BR_B.y();
    mixer(2, i) = -k_f * rotor.p_BR_B.x();
    // Reaction (drag) moment of the rotor about z_B.
    mixer(3, i) = static_cast<double>(rotor.yaw_sign) * k_m;
  }
  return mixer;
}

Eigen::Vector4d body_wrench(const MixerMatrix& mixer, const Eigen::VectorXd& rotor_speed_radps) {
  Eigen::Vector4d wrench = Eigen::Vector4d::Zero();
  for (Eigen::Index i = 0; i < mixer.cols(); ++i) {
    const double w = rotor_speed_radps[i];
    wrench += mixer.col(i) * (w * w);
  }
  return wrench;
}

void clamp_rotor_speeds(const Airframe& airframe, Eigen::VectorXd& rotor_speed_radps) {
  for (Eigen::Index i = 0; i < rotor_speed_radps.size(); ++i) {
    rotor_speed_radps[i] =
        std::clamp(rotor_speed_radps[i], airframe.rotor_speed_min_radps, airframe.rotor_speed_max_radps);
  }
}

void motor_lag_step(const Eigen::VectorXd& rotor_speed_cmd_radps, double motor_time_constant_s, double dt_s,
                    Eigen::VectorXd& rotor_speed_radps) {
  if (motor_time_constant_s <= 0.0) {
    rotor_speed_radps = rotor_speed_cmd_radps;
    return;
  }
  const double alpha = 1.0 - std::exp(-dt_s / motor_time_constant_s);
  rotor_speed_radps += alpha * (rotor_speed_cmd_radps - rotor_speed_radps);
}

double equal_rotor_speed_for_thrust(const Airframe& airframe, double thrust_n) {
  const double n = static_cast<double>(airframe.rotors.size());
  return std::sqrt(std::max(thrust_n, 0.0) / (n * airframe.thrust_coefficient));
}

double hover_rotor_speed_radps(const Airframe& airframe) {
  return equal_rotor_speed_for_thrust(airframe, airframe.mass_kg * kGravityMps2);
}

}  // namespace perch::physics
