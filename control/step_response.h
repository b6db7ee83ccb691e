#pragma once
// Step responses of the closed loop (controller + physics twin), the numbers of docs/control.md
// (`perch step-response`) and of the step tests in tests/control/step_response_test.cpp.
// The loop runs with the controller at every physics step and a setpoint that jumps at t = 0.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "control/geometric_controller.h"
#include "physics/airframe.h"
#include "physics/dynamics_params.h"

namespace perch::control {

enum class StepAxis { kX, kY, kZ, kYaw };
[[nodiscard]] const char* to_string(StepAxis axis);
/// "x", "y", "z", "yaw"; throws std::invalid_argument naming the bad value otherwise.
[[nodiscard]] StepAxis parse_step_axis(const std::string& name);

struct StepResponseSpec {
  StepAxis axis = StepAxis::kY;
  /// m (x, y, z) or rad (yaw). 0 = hold the start (with initial_roll_rad: tilt recovery); then
  /// rise time is −1 and overshoot 0.
  double step = 1.0;
  double duration_s = 6.0;    ///< simulated time after the step, s, > 0
  double settle_band = 0.05;  ///< |error| band for the settling time, m or rad, > 0
  /// Hover start, m. Default: 2 m up at the origin, clear of the camera pole at y = −2 m (a +y
  /// or +z step moves away from it).
  Eigen::Vector3d start_W = Eigen::Vector3d(0.0, 0.0, 2.0);
  /// Initial roll about x_W, rad (0 = level hover), |·| < 3.
  double initial_roll_rad = 0.0;
  physics::DynamicsParams mu;  ///< twin perturbation; the controller keeps the nominal model

  void validate() const;
};

struct StepResponseMetrics {
  double rise_time_s = -1.0;            ///< 10 % → 90 % of the step, s (−1: never reached 90 %)
  double overshoot_pct = 0.0;           ///< max excursion past the target, % of |step|
  double settling_time_s = -1.0;        ///< from which |error| stays within the band to the end, s (−1: never)
  double final_error = 0.0;             ///< |error| at the end, m or rad
  double max_cross_error_m = 0.0;       ///< largest position error on the other axes, m
  double max_tilt_rad = 0.0;            ///< largest angle between z_B and z_W after t = 0, rad
  double max_abs_yaw_rad = 0.0;         ///< largest |yaw| (heading of x_B about z_W) for position steps, rad
  double final_speed_mps = 0.0;         ///< |v| at the end, m/s
  double final_position_error_m = 0.0;  ///< |p − p_des| at the end, all axes, m
  bool finite = true;                   ///< every state and rotor command stayed finite
  [[nodiscard]] bool settled() const { return settling_time_s >= 0.0; }
};

/// Runs one step response in a fresh twin with the default scene (2 ms physics, controller at
/// every step). Throws std::invalid_argument on a bad spec.
[[nodiscard]] StepResponseMetrics measure_step_response(const physics::Airframe& airframe,
                                                        const GeometricControllerParams& gains,
                                                        const StepResponseSpec& spec);

/// Heading of x_B projected on the horizontal plane, rad.
[[nodiscard]] double yaw_of(const Eigen::Quaterniond& q_WB);

}  // namespace perch::control
