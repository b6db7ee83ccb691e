#include "physics/dynamics_params.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace perch::physics {
namespace {

void require(bool ok, const std::string& what, double got) {
  if (ok) return;
  std::ostringstream os;
  os << what << ", got " << got;
  throw std::invalid_argument(os.str());
}

double uniform(const Range& r, std::mt19937_64& rng) {
  // A degenerate range consumes no randomness, so "none()" leaves the stream untouched.
  if (r.lo == r.hi) return r.lo;
  return std::uniform_real_distribution<double>(r.lo, r.hi)(rng);
}

}  // namespace

std::vector<double> DynamicsParams::to_vector() const {
  return {mass_scale,
          inertia_scale.x(),
          inertia_scale.y(),
          inertia_scale.z(),
          thrust_coefficient_scale,
          moment_coefficient_scale,
          drag_scale,
          motor_time_constant_s,
          position_noise_std_m,
          velocity_noise_std_mps,
          attitude_noise_std_rad,
          rate_noise_std_radps,
          static_cast<double>(latency_steps),
          friction_scale};
}

const std::vector<std::string>& DynamicsParams::names() {
  static const std::vector<std::string> kNames = {"mass_scale",
                                                  "inertia_scale_x",
                                                  "inertia_scale_y",
                                                  "inertia_scale_z",
                                                  "thrust_coefficient_scale",
                                                  "moment_coefficient_scale",
                                                  "drag_scale",
                                                  "motor_time_constant_s",
                                                  "position_noise_std_m",
                                                  "velocity_noise_std_mps",
                                                  "attitude_noise_std_rad",
                                                  "rate_noise_std_radps",
                                                  "latency_steps",
                                                  "friction_scale"};
  return kNames;
}

RandomizationRanges RandomizationRanges::none() {
  RandomizationRanges r;
  r.mass_scale = {1.0, 1.0};
  r.inertia_scale = {1.0, 1.0};
  r.thrust_coefficient_scale = {1.0, 1.0};
  r.moment_coefficient_scale = {1.0, 1.0};
  r.drag_scale = {1.0, 1.0};
  r.motor_time_constant_s = {DynamicsParams::kNominalMotorTimeConstant, DynamicsParams::kNominalMotorTimeConstant};
  r.position_noise_std_m = {0.0, 0.0};
  r.velocity_noise_std_mps = {0.0, 0.0};
  r.attitude_noise_std_rad = {0.0, 0.0};
  r.rate_noise_std_radps = {0.0, 0.0};
  r.latency_steps_min = 0;
  r.latency_steps_max = 0;
  r.friction_scale = {1.0, 1.0};
  return r;
}

void RandomizationRanges::validate() const {
  auto check = [](const char* name, const Range& r, double min_lo) {
    require(std::isfinite(r.lo) && std::isfinite(r.hi) && r.lo <= r.hi,
            std::string("randomization range ") + name + " must have finite lo <= hi (hi " + std::to_string(r.hi) + ")",
            r.lo);
    require(r.lo >= min_lo, std::string("randomization range ") + name + ".lo must be >= " + std::to_string(min_lo),
            r.lo);
  };
  check("mass_scale", mass_scale, 1e-6);
  check("inertia_scale", inertia_scale, 1e-6);
  check("thrust_coefficient_scale", thrust_coefficient_scale, 1e-6);
  check("moment_coefficient_scale", moment_coefficient_scale, 0.0);
  check("drag_scale", drag_scale, 0.0);
  if (motor_time_constant_s.lo != DynamicsParams::kNominalMotorTimeConstant ||
      motor_time_constant_s.hi != DynamicsParams::kNominalMotorTimeConstant) {
    check("motor_time_constant_s", motor_time_constant_s, 0.0);
  }
  check("position_noise_std_m", position_noise_std_m, 0.0);
  check("velocity_noise_std_mps", velocity_noise_std_mps, 0.0);
  check("attitude_noise_std_rad", attitude_noise_std_rad, 0.0);
  check("rate_noise_std_radps", rate_noise_std_radps, 0.0);
  check("friction_scale", friction_scale, 0.0);
  require(latency_steps_min >= 0 && latency_steps_min <= latency_steps_max,
          "randomization range latency_steps must have 0 <= min <= max (max " + std::to_string(latency_steps_max) + ")",
          latency_steps_min);
}

DynamicsParams draw_dynamics(const RandomizationRanges& ranges, std::mt19937_64& rng) {
  ranges.validate();
  DynamicsParams mu;
  // Fixed draw order: the same seed gives the same μ on every platform's libstdc++.
  mu.mass_scale = uniform(ranges.mass_scale, rng);
  for (int i = 0; i < 3; ++i) mu.inertia_scale[i] = uniform(ranges.inertia_scale, rng);
  mu.thrust_coefficient_scale = uniform(ranges.thrust_coefficient_scale, rng);
  mu.moment_coefficient_scale = uniform(ranges.moment_coefficient_scale, rng);
  mu.drag_scale = uniform(ranges.drag_scale, rng);
  mu.motor_time_constant_s = uniform(ranges.motor_time_constant_s, rng);
  mu.position_noise_std_m = uniform(ranges.position_noise_std_m, rng);
  mu.velocity_noise_std_mps = uniform(ranges.velocity_noise_std_mps, rng);
  mu.attitude_noise_std_rad = uniform(ranges.attitude_noise_std_rad, rng);
  mu.rate_noise_std_radps = uniform(ranges.rate_noise_std_radps, rng);
  mu.latency_steps = ranges.latency_steps_min == ranges.latency_steps_max
                         ? ranges.latency_steps_min
                         : std::uniform_int_distribution<int>(ranges.latency_steps_min, ranges.latency_steps_max)(rng);
  mu.friction_scale = uniform(ranges.friction_scale, rng);
  return mu;
}

Airframe apply(const Airframe& nominal, const DynamicsParams& mu) {
  require(mu.mass_scale > 0 && std::isfinite(mu.mass_scale), "dynamics: mass_scale must be > 0", mu.mass_scale);
  for (int i = 0; i < 3; ++i) {
    require(mu.inertia_scale[i] > 0 && std::isfinite(mu.inertia_scale[i]),
            "dynamics: inertia_scale[" + std::to_string(i) + "] must be > 0", mu.inertia_scale[i]);
  }
  require(mu.thrust_coefficient_scale > 0 && std::isfinite(mu.thrust_coefficient_scale),
          "dynamics: thrust_coefficient_scale must be > 0", mu.thrust_coefficient_scale);
  require(mu.moment_coefficient_scale >= 0 && std::isfinite(mu.moment_coefficient_scale),
          "dynamics: moment_coefficient_scale must be >= 0", mu.moment_coefficient_scale);
  require(mu.drag_scale >= 0 && std::isfinite(mu.drag_scale), "dynamics: drag_scale must be >= 0", mu.drag_scale);
  require(std::isfinite(mu.motor_time_constant_s), "dynamics: motor_time_constant_s must be finite",
          mu.motor_time_constant_s);
  require(mu.latency_steps >= 0, "dynamics: latency_steps must be >= 0", mu.latency_steps);
  require(mu.friction_scale >= 0 && std::isfinite(mu.friction_scale), "dynamics: friction_scale must be >= 0",
          mu.friction_scale);

  Airframe a = nominal;
  a.mass_kg *= mu.mass_scale;
  a.inertia_diag_kgm2 = a.inertia_diag_kgm2.cwiseProduct(mu.inertia_scale);
  a.thrust_coefficient *= mu.thrust_coefficient_scale;
  a.moment_coefficient *= mu.moment_coefficient_scale;
  a.drag_area_m2 *= mu.drag_scale;
  if (mu.motor_time_constant_s >= 0.0) a.motor_time_constant_s = mu.motor_time_constant_s;
  a.contact_friction *= mu.friction_scale;
  return a;
}

DynamicsParams DynamicsParams::from_vector(const Eigen::VectorXd& v) {
  if (v.size() != static_cast<Eigen::Index>(names().size())) {
    throw std::invalid_argument("DynamicsParams::from_vector: " + std::to_string(names().size()) +
                                " values expected, got " + std::to_string(v.size()));
  }
  DynamicsParams mu;
  mu.mass_scale = v[0];
  mu.inertia_scale = v.segment<3>(1);
  mu.thrust_coefficient_scale = v[4];
  mu.moment_coefficient_scale = v[5];
  mu.drag_scale = v[6];
  mu.motor_time_constant_s = v[7];
  mu.position_noise_std_m = v[8];
  mu.velocity_noise_std_mps = v[9];
  mu.attitude_noise_std_rad = v[10];
  mu.rate_noise_std_radps = v[11];
  mu.latency_steps = static_cast<int>(std::lround(v[12]));
  mu.friction_scale = v[13];
  return mu;
}

}  // namespace perch::physics
