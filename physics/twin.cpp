#include "physics/twin.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "physics/bullet_world.h"
#include "physics/drag_model.h"

namespace perch::physics {

const char* to_string(StepStatus status) {
  switch (status) {
    case StepStatus::kRunning: return "running";
    case StepStatus::kEnded: return "ended";
    case StepStatus::kRejectedCommand: return "rejected_command";
    case StepStatus::kDiverged: return "diverged";
  }
  return "unknown";
}

Twin::Twin(const Airframe& airframe, const SceneParams& scene, TwinOptions options)
    : nominal_(airframe), airframe_(airframe), options_(options) {
  if (!(options_.dt_s > 0.0) || !std::isfinite(options_.dt_s)) {
    throw std::invalid_argument("twin: dt_s must be > 0 s, got " + std::to_string(options_.dt_s));
  }
  if (!(options_.time_limit_s > 0.0)) {
    throw std::invalid_argument("twin: time_limit_s must be > 0 s, got " + std::to_string(options_.time_limit_s));
  }
  world_ = std::make_unique<BulletWorld>(airframe, scene);
  RigidBodyState s0;
  s0.p_WB_W = Eigen::Vector3d(0.0, 0.0, 1.0);
  reset(s0);
}

Twin::~Twin() = default;
Twin::Twin(Twin&&) noexcept = default;
Twin& Twin::operator=(Twin&&) noexcept = default;

const SceneParams& Twin::scene() const { return world_->scene(); }

void Twin::reset(const RigidBodyState& s0, const DynamicsParams& mu, const Eigen::VectorXd& rotor_speed0_radps) {
  if (!s0.all_finite()) throw std::invalid_argument("twin reset: initial state must be finite");
  if (std::abs(s0.q_WB.norm() - 1.0) > 1e-6) {
    throw std::invalid_argument("twin reset: q_WB must be a unit quaternion, |q| = " + std::to_string(s0.q_WB.norm()));
  }
  const auto n = static_cast<Eigen::Index>(nominal_.rotors.size());
  if (rotor_speed0_radps.size() != 0 && rotor_speed0_radps.size() != n) {
    throw std::invalid_argument("twin reset: rotor_speed0 must have " + std::to_string(n) + " entries, got " +
                                std::to_string(rotor_speed0_radps.size()));
  }
  if (!rotor_speed0_radps.allFinite()) throw std::invalid_argument("twin reset: rotor_speed0 must be finite");

  // Parameters: μ applied to the nominal airframe, the mixer derived once per episode.
  airframe_ = apply(nominal_, mu);
  mu_ = mu;
  mixer_ = mixer_matrix(airframe_);
  idle_threshold_radps_ =
      airframe_.rotor_speed_min_radps +
      options_.judge.idle_fraction * (airframe_.rotor_speed_max_radps - airframe_.rotor_speed_min_radps);

  // State.
  world_->set_mass_properties(airframe_.mass_kg, airframe_.inertia_diag_kgm2);
  world_->set_drone_friction(airframe_.contact_friction);
  world_->set_drone_state(s0);
  world_->read_drone_state(state_);
  state_before_ = state_;
  rotor_speed_radps_ = rotor_speed0_radps.size() == n
                           ? rotor_speed0_radps
                           : Eigen::VectorXd::Constant(n, hover_rotor_speed_radps(airframe_));
  clamp_rotor_speeds(airframe_, rotor_speed_radps_);
  rotor_cmd_radps_ = rotor_speed_radps_;
  contacts_ = ContactSummary{};
  step_index_ = 0;
  diverged_ = false;
  judge_.reset(options_.judge, plate_frame(world_->scene()), world_->scene().plate_half_size_m, s0.p_WB_W,
               world_->foot_count(), options_.time_limit_s);
}

StepStatus Twin::step(const Eigen::VectorXd& rotor_speed_cmd_radps) {
  if (diverged_) return StepStatus::kDiverged;
  if (rotor_speed_cmd_radps.size() != rotor_speed_radps_.size() || !rotor_speed_cmd_radps.allFinite()) {
    return StepStatus::kRejectedCommand;
  }
  const double dt = options_.dt_s;

  // Rotor speeds: the command (idle after touchdown if asked), clamped, through the motor lag.
  if (options_.motor_idle_after_touchdown && judge_.report().touched_down) {
    rotor_cmd_radps_.setConstant(airframe_.rotor_speed_min_radps);
  } else {
    rotor_cmd_radps_ = rotor_speed_cmd_radps;
    clamp_rotor_speeds(airframe_, rotor_cmd_radps_);
  }
  motor_lag_step(rotor_cmd_radps_, airframe_.motor_time_constant_s, dt, rotor_speed_radps_);

  // eq. 1.1: thrust and moments in B from the rotor speeds.
  const Eigen::Vector4d wrench_B = body_wrench(mixer_, rotor_speed_radps_);
  const Eigen::Matrix3d R_WB = state_.q_WB.toRotationMatrix();
  // eq. 1.2 + eq. 1.4–1.5: rotor force and drag in W (gravity, eq. 1.3, is Bullet's).
  const Eigen::Vector3d v_WB_B = R_WB.transpose() * state_.v_WB_W;
  const Eigen::Vector3d f_W = R_WB * (Eigen::Vector3d(0.0, 0.0, wrench_B[0]) + drag_force_B(airframe_, v_WB_B));
  // eq. 1.11/1.13: τ − ω × (I ω) in B; Bullet integrates no gyroscopic term itself.
  const Eigen::Vector3d& w = state_.w_WB_B;
  const Eigen::Vector3d tau_B = wrench_B.tail<3>() - w.cross(airframe_.inertia_diag_kgm2.cwiseProduct(w));
  world_->apply_wrench_W(f_W, R_WB * tau_B);

  world_->step(dt);
  state_before_ = state_;
  world_->read_drone_state(state_);
  ++step_index_;
  if (!state_.all_finite()) {
    diverged_ = true;
    return StepStatus::kDiverged;
  }

  // The judge sees this step's contacts and the rotor speeds that produced it.
  contacts_ = world_->contacts(options_.judge.contact_distance_m);
  JudgeStepInput in;
  in.time_s = time_s();
  in.state_before = &state_before_;
  in.state_after = &state_;
  in.rotors_at_idle = rotor_speed_radps_.maxCoeff() <= idle_threshold_radps_;
  in.contacts = contacts_;
  return judge_.update(in) == Outcome::kInFlight ? StepStatus::kRunning : StepStatus::kEnded;
}

void Twin::set_plate_angle(double plate_angle_rad) { world_->set_plate_angle(plate_angle_rad); }

}  // namespace perch::physics
