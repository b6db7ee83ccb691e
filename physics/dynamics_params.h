#pragma once
// Dynamics parameters μ (thesis §3.1.1, design.md §3): the per-episode perturbation of the
// airframe and of the observation channel. μ is data: drawn from ranges with a passed-in RNG,
// applied to a nominal Airframe, and recorded with the episode (to_vector / names) for the
// omniscient critic (thesis §4, eq. 5.x: Q(s | {g, μ}, a, h)).

#include <array>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "physics/airframe.h"

namespace perch::physics {

struct DynamicsParams {
  /// Use the airframe's own motor time constant (motor_time_constant_s < 0 means "nominal").
  static constexpr double kNominalMotorTimeConstant = -1.0;

  double mass_scale = 1.0;                                   ///< × m, dimensionless, > 0
  Eigen::Vector3d inertia_scale = Eigen::Vector3d::Ones();   ///< × I_xx, I_yy, I_zz, dimensionless, > 0
  double thrust_coefficient_scale = 1.0;                     ///< × k_f, dimensionless, > 0
  double moment_coefficient_scale = 1.0;                     ///< × k_m, dimensionless, ≥ 0
  double drag_scale = 1.0;                                   ///< × (A C_d) on all axes, dimensionless, ≥ 0
  double motor_time_constant_s = kNominalMotorTimeConstant;  ///< s, ≥ 0; < 0 keeps the airframe's

  // Observation channel (applied by whoever builds observations, e.g. ObservationModel; the
  // twin's state() is always the truth).
  double position_noise_std_m = 0.0;    ///< σ of white noise on p_WB_W, m
  double velocity_noise_std_mps = 0.0;  ///< σ of white noise on v_WB_W, m/s
  double attitude_noise_std_rad = 0.0;  ///< σ of a small random rotation applied to q_WB, per axis, rad
  double rate_noise_std_radps = 0.0;    ///< σ of white noise on w_WB_B, rad/s
  int latency_steps = 0;                ///< observation delay in physics steps, ≥ 0
  double friction_scale = 1.0;          ///< × the drone's contact friction (feet on the plate's pad), ≥ 0

  /// The fields above in declaration order, the inertia as three entries (14 values).
  [[nodiscard]] std::vector<double> to_vector() const;
  /// Inverse of to_vector (same order, names().size() values; latency rounded to an integer).
  /// Throws std::invalid_argument on a wrong size.
  [[nodiscard]] static DynamicsParams from_vector(const Eigen::VectorXd& v);
  /// Names matching to_vector(), e.g. "mass_scale", "inertia_scale_x", ..., "latency_steps".
  [[nodiscard]] static const std::vector<std::string>& names();
};

/// A closed interval [lo, hi] for a uniform draw; lo == hi fixes the value.
struct Range {
  double lo = 0.0;
  double hi = 0.0;
};

/// Ranges for draw_dynamics. The defaults are an x500-class quadcopter flown by PX4 whose state
/// estimate reaches the policy over uXRCE-DDS (docs/physics.md, "Randomization ranges", has the
/// sources): mass ± 10 % (payload, battery), inertia ± 20 % per axis, rotor constants ± 10 %
/// (propeller spread and wear, battery sag through the ESC's map), drag × [0.5, 1.5] (the drag
/// areas are estimates), motor lag 10–40 ms, friction × [0.7, 1.3] (a wet or dusty pad), and an
/// RTK/vision-aided EKF2 estimate: white noise up to 2 cm, 10 cm/s, 0.02 rad, 0.1 rad/s, 0–20 ms
/// late (0–10 physics steps of 2 ms).
struct RandomizationRanges {
  Range mass_scale{0.9, 1.1};
  Range inertia_scale{0.8, 1.2};  ///< drawn independently per axis
  Range thrust_coefficient_scale{0.9, 1.1};
  Range moment_coefficient_scale{0.9, 1.1};
  Range drag_scale{0.5, 1.5};
  Range motor_time_constant_s{0.01, 0.04};
  Range position_noise_std_m{0.0, 0.02};
  Range velocity_noise_std_mps{0.0, 0.1};
  Range attitude_noise_std_rad{0.0, 0.02};
  Range rate_noise_std_radps{0.0, 0.1};
  int latency_steps_min = 0;
  int latency_steps_max = 10;
  Range friction_scale{0.7, 1.3};

  /// Ranges that always draw the nominal μ (DynamicsParams{}): no randomization.
  [[nodiscard]] static RandomizationRanges none();
  /// Throws std::invalid_argument naming the range if lo > hi or a value is out of its domain.
  void validate() const;
};

/// Draws μ uniformly from the ranges, consuming the RNG in a fixed order (same seed → same μ); a
/// degenerate range (lo == hi) draws nothing.
[[nodiscard]] DynamicsParams draw_dynamics(const RandomizationRanges& ranges, std::mt19937_64& rng);

/// The effective airframe under μ: scaled mass, inertia, k_f, k_m, drag areas, contact friction,
/// and the motor lag.
/// Throws std::invalid_argument if μ is out of its domain (e.g. mass_scale ≤ 0).
[[nodiscard]] Airframe apply(const Airframe& nominal, const DynamicsParams& mu);

}  // namespace perch::physics
