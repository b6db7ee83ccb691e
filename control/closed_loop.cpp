#include "control/closed_loop.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace perch::control {

void ClosedLoopOptions::validate() const {
  if (physics_steps_per_policy_step < 1) {
    throw std::invalid_argument("closed loop: physics_steps_per_policy_step must be >= 1, got " +
                                std::to_string(physics_steps_per_policy_step));
  }
  if (max_policy_steps < 1) {
    throw std::invalid_argument("closed loop: max_policy_steps must be >= 1, got " + std::to_string(max_policy_steps));
  }
  control::validate(action);
  if (px4_controller) px4_controller->validate();
}

const char* to_string(RolloutEnd end) {
  switch (end) {
    case RolloutEnd::kMaxSteps: return "max_steps";
    case RolloutEnd::kJudgeOutcome: return "judge_outcome";
    case RolloutEnd::kCameraContact: return "camera_contact";
    case RolloutEnd::kTwinFailure: return "twin_failure";
    case RolloutEnd::kPolicyStop: return "policy_stop";
  }
  return "unknown";
}

ClosedLoop::ClosedLoop(const physics::Airframe& airframe, const physics::SceneParams& scene,
                       const GeometricControllerParams& gains, ClosedLoopOptions options,
                       physics::TwinOptions twin_options)
    : twin_(airframe, scene, twin_options), controller_(airframe, gains), options_(options) {
  options_.validate();
  if (options_.px4_controller) px4_ = std::make_unique<Px4Controller>(airframe, *options_.px4_controller);
  rotor_cmd_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(airframe.rotors.size()));
  idle_cmd_ =
      Eigen::VectorXd::Constant(static_cast<Eigen::Index>(airframe.rotors.size()), airframe.rotor_speed_min_radps);
}

double ClosedLoop::policy_dt_s() const { return options_.physics_steps_per_policy_step * twin_.options().dt_s; }

void ClosedLoop::reset(const physics::RigidBodyState& s0, const physics::DynamicsParams& mu) {
  twin_.reset(s0, mu);
  controller_.reset();
  if (px4_) px4_->reset();
  policy_step_ = 0;
  motors_idle_ = false;
}

void ClosedLoop::set_action_params(const PolicyActionParams& action) {
  validate(action);
  options_.action = action;
}

namespace {
// Severity order for "worst status during the step".
int severity(ControllerStatus s) {
  switch (s) {
    case ControllerStatus::kOk: return 0;
    case ControllerStatus::kSaturated: return 1;
    case ControllerStatus::kInvalidSetpoint: return 2;
    case ControllerStatus::kInvalidState: return 3;
  }
  return 3;
}
}  // namespace

PolicyStepRecord ClosedLoop::step(const Eigen::Vector2d& action, const PhysicsStepFn& after_physics_step) {
  const Eigen::Vector2d a = clip_action(action);
  PolicyStepRecord r = step(action_to_setpoint(a, twin_.state(), options_.action), after_physics_step);
  r.action = a;
  return r;
}

PolicyStepRecord ClosedLoop::step(const PositionSetpoint& setpoint, const PhysicsStepFn& after_physics_step) {
  PolicyStepRecord r;
  r.index = policy_step_++;
  r.time_s = twin_.time_s();
  r.state = twin_.state();
  r.setpoint = setpoint;
  r.action = setpoint_to_action(setpoint, r.state, options_.action);
  const double dt = twin_.options().dt_s;
  for (int i = 0; i < options_.physics_steps_per_policy_step; ++i) {
    ControllerStatus status = ControllerStatus::kOk;
    if (px4_) {
      const Px4ControlOutput out = px4_->update(twin_.state(), setpoint, dt);
      status = out.status;
      if (motors_idle_) {
        rotor_cmd_ = idle_cmd_;
      } else {
        rotor_cmd_ = out.rotor_speed_radps;
      }
    } else {
      const ControlOutput out = controller_.update(twin_.state(), setpoint, dt);
      status = out.status;
      if (motors_idle_) {
        rotor_cmd_ = idle_cmd_;
      } else {
        rotor_cmd_ = out.rotor_speed_radps;
      }
    }
    if (severity(status) > severity(r.controller_status)) r.controller_status = status;
    r.step_status = twin_.step(rotor_cmd_);
    r.camera_contact = r.camera_contact || twin_.camera_contact();
    if (r.step_status == physics::StepStatus::kRejectedCommand || r.step_status == physics::StepStatus::kDiverged) {
      break;
    }
    if (after_physics_step && !after_physics_step(twin_, r.step_status)) break;
  }
  r.rotor_speed_cmd_radps = rotor_cmd_;
  r.outcome = twin_.judge().outcome;
  r.next_state = twin_.state();
  return r;
}

RolloutEnd ClosedLoop::run(const PolicyFn& policy, std::vector<PolicyStepRecord>& records, const StopFn& stop) {
  records.clear();
  records.reserve(static_cast<std::size_t>(options_.max_policy_steps));
  for (int k = 0; k < options_.max_policy_steps; ++k) {
    records.push_back(step(policy(twin_.state(), twin_.time_s())));
    const PolicyStepRecord& r = records.back();
    if (r.step_status == physics::StepStatus::kRejectedCommand || r.step_status == physics::StepStatus::kDiverged) {
      return RolloutEnd::kTwinFailure;
    }
    if (options_.stop_on_camera_contact && r.camera_contact) return RolloutEnd::kCameraContact;
    if (options_.stop_on_judge_outcome && r.outcome != physics::Outcome::kInFlight) return RolloutEnd::kJudgeOutcome;
    if (stop && stop(r)) return RolloutEnd::kPolicyStop;
  }
  return RolloutEnd::kMaxSteps;
}

}  // namespace perch::control
