#pragma once
// The closed loop shared by the landing task, tests and the CLI: physics twin + geometric controller at
// the physics rate, a policy (any callback in the §6.1.3 action space) at the policy rate.
//
//   policy tick k:  a_k = policy(state)  →  setpoint (position form, held)  →
//   N physics steps: rotor speeds = controller(state, setpoint, dt); twin.step(rotor speeds)
//
// The held reference is the position form (p_des = p_k − e_p, v_des = 0), exactly what the
// policy participant sends over DDS, so in-process and DDS episodes agree bit for bit.
// The controller flies the NOMINAL airframe model; μ perturbs only the twin (the policy, not the
// controller, must adapt — thesis §3.1.1). No heap allocation per step.

#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "control/geometric_controller.h"
#include "control/policy_action.h"
#include "control/px4_controller.h"
#include "physics/dynamics_params.h"
#include "physics/landing_judge.h"
#include "physics/twin.h"

namespace perch::control {

struct ClosedLoopOptions {
  /// Physics steps per policy step, ≥ 1. 10 × 2 ms = 50 Hz policy rate.
  int physics_steps_per_policy_step = 10;
  PolicyActionParams action;
  /// run(): episode length cap in policy steps, ≥ 1 (the twin's time limit applies as well).
  int max_policy_steps = 1000;
  /// run(): stop at the first camera contact (the training termination, design.md §5).
  bool stop_on_camera_contact = true;
  /// run(): stop when the landing judge decides (landed, crashed, ...).
  bool stop_on_judge_outcome = true;
  /// When set, the vehicle flies PX4's controller cascade (px4_controller.h) with these parameters
  /// instead of perch's geometric controller (the `gains` of the constructor are then unused for
  /// flight): a policy trained or evaluated against the autopilot a PX4 vehicle has.
  std::optional<Px4ControllerParams> px4_controller;

  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// One policy step: the state the policy saw, what it did, and what came of it.
struct PolicyStepRecord {
  int index = 0;                                                    ///< policy step k
  double time_s = 0.0;                                              ///< twin time at the tick (before the action), s
  physics::RigidBodyState state;                                    ///< state at the tick (what the policy saw)
  Eigen::Vector2d action = Eigen::Vector2d::Zero();                 ///< a_k, clipped to [−1, 1]²
  PositionSetpoint setpoint;                                        ///< the reference held for this step
  RotorVector rotor_speed_cmd_radps;                                ///< the last command of the step, rad/s
  ControllerStatus controller_status = ControllerStatus::kOk;       ///< worst status during the step
  physics::StepStatus step_status = physics::StepStatus::kRunning;  ///< last twin status
  physics::Outcome outcome = physics::Outcome::kInFlight;           ///< judge after the step
  bool camera_contact = false;                                      ///< any camera contact during the step
  physics::RigidBodyState next_state;                               ///< state after the step
};

/// Why run() stopped.
enum class RolloutEnd { kMaxSteps, kJudgeOutcome, kCameraContact, kTwinFailure, kPolicyStop };
[[nodiscard]] const char* to_string(RolloutEnd end);

/// Policy callback: the state at the tick → a ∈ [−1, 1]² (clipped by the loop).
using PolicyFn = std::function<Eigen::Vector2d(const physics::RigidBodyState& state, double time_s)>;
/// Optional early stop, called after each policy step (e.g. training's forbidden sphere).
using StopFn = std::function<bool(const PolicyStepRecord& record)>;
/// Optional hook after every physics step of a policy step that did not fail (a diverged or
/// rejected step ends the policy step first): false ends the policy step there. The landing task
/// runs its per-physics-step rules here (training/landing_rules.h: contact, forbidden sphere,
/// the perch commit).
using PhysicsStepFn = std::function<bool(const physics::Twin& twin, physics::StepStatus status)>;

class ClosedLoop {
 public:
  /// Builds the twin (airframe, scene, twin options) and the controller (the same nominal
  /// airframe, gains). Throws std::invalid_argument on bad options.
  ClosedLoop(const physics::Airframe& airframe, const physics::SceneParams& scene,
             const GeometricControllerParams& gains, ClosedLoopOptions options = {},
             physics::TwinOptions twin_options = {});

  /// New episode: twin at s0 with μ (hover rotor speeds), controller history cleared, motors on.
  void reset(const physics::RigidBodyState& s0, const physics::DynamicsParams& mu = {});

  /// Changes the action parameters (e.g. x_des_m = the goal's x for an episode whose pole is
  /// offset in x). Throws std::invalid_argument on bad values.
  void set_action_params(const PolicyActionParams& action);

  /// One policy step with action a (clipped), held as a position setpoint at the current state.
  [[nodiscard]] PolicyStepRecord step(const Eigen::Vector2d& action, const PhysicsStepFn& after_physics_step = {});
  /// One policy step with an explicit position setpoint (step responses, DDS setpoints).
  /// `action` in the record is the setpoint's action-space image (unclipped).
  [[nodiscard]] PolicyStepRecord step(const PositionSetpoint& setpoint, const PhysicsStepFn& after_physics_step = {});

  /// Motors cut (the perch commit): while set, every physics step commands each rotor's minimum
  /// speed instead of the controller's output; the controller still runs, so its state is the
  /// same either way.
  void set_motors_idle(bool idle) { motors_idle_ = idle; }

  /// Runs policy steps until an end condition; appends one record per step to `records`
  /// (cleared first, capacity reserved once).
  RolloutEnd run(const PolicyFn& policy, std::vector<PolicyStepRecord>& records, const StopFn& stop = {});

  [[nodiscard]] const physics::Twin& twin() const { return twin_; }
  [[nodiscard]] physics::Twin& twin() { return twin_; }
  [[nodiscard]] const GeometricController& controller() const { return controller_; }
  [[nodiscard]] const ClosedLoopOptions& options() const { return options_; }
  [[nodiscard]] int policy_step_index() const { return policy_step_; }
  /// Policy period: physics_steps_per_policy_step × dt, s.
  [[nodiscard]] double policy_dt_s() const;

 private:
  physics::Twin twin_;
  GeometricController controller_;
  std::unique_ptr<Px4Controller> px4_;  ///< set when options.px4_controller is
  ClosedLoopOptions options_;
  Eigen::VectorXd rotor_cmd_;  ///< preallocated command buffer for Twin::step
  Eigen::VectorXd idle_cmd_;   ///< every rotor at its minimum speed (set_motors_idle)
  bool motors_idle_ = false;
  int policy_step_ = 0;
};

}  // namespace perch::control
