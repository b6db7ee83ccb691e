#pragma once
// The physics twin (design.md §3): one quadcopter in the Bullet scene, driven by rotor-speed
// commands. Each step applies eq. 1.1–1.6 (rotor wrench, drag; gravity by Bullet) and the
// gyroscopic term of eq. 1.11/1.13 to the Bullet body, lets Bullet resolve contact, and feeds the
// landing judge. Parameters (airframe, scene, options, μ) stay apart from state (body state, rotor
// speeds, time). Same airframe, scene, μ, initial state and commands → bit-identical trajectory.

#include <cstdint>
#include <memory>

#include <Eigen/Core>

#include "physics/airframe.h"
#include "physics/dynamics_params.h"
#include "physics/landing_judge.h"
#include "physics/rigid_body_state.h"
#include "physics/rotor_model.h"
#include "physics/scene.h"

namespace perch::physics {

class BulletWorld;

struct TwinOptions {
  double dt_s = 0.002;         ///< fixed physics step, s (design.md §3), > 0
  LandingJudgeParams judge;    ///< landing judge thresholds
  double time_limit_s = 20.0;  ///< episode length before the judge says timeout, s
  /// After a feet-first touchdown, command every rotor to idle (rotor_speed_min) whatever
  /// step() is given: the landing detector of a real autopilot. Off: the caller must idle them.
  bool motor_idle_after_touchdown = true;
};

enum class StepStatus {
  kRunning,          ///< stepped; the judge has not decided
  kEnded,            ///< stepped; the judge's outcome is decided (stepping on is allowed)
  kRejectedCommand,  ///< not stepped: command has the wrong size or a non-finite entry
  kDiverged,         ///< the state became non-finite; the twin refuses to step until reset()
};

/// "running", "ended", "rejected_command", "diverged".
[[nodiscard]] const char* to_string(StepStatus status);

class Twin {
 public:
  /// Validates the airframe, scene and options (throws std::invalid_argument / runtime_error
  /// naming the bad value). The twin starts at rest 1 m above the origin with nominal μ.
  Twin(const Airframe& airframe, const SceneParams& scene, TwinOptions options = {});
  ~Twin();
  Twin(Twin&&) noexcept;
  Twin& operator=(Twin&&) noexcept;

  /// Starts an episode: the effective airframe is apply(nominal, mu); the body is put at s0
  /// (ω in B); rotor speeds start at rotor_speed0_radps, or at the effective hover speed when
  /// empty; time and step index restart at 0; the judge is reset with the current plate.
  /// Throws std::invalid_argument on a non-finite s0, a wrong-size rotor_speed0 or a bad μ.
  void reset(const RigidBodyState& s0, const DynamicsParams& mu = {},
             const Eigen::VectorXd& rotor_speed0_radps = Eigen::VectorXd());

  /// One physics step of options().dt_s with the commanded rotor speeds (rad/s, one per rotor,
  /// clamped to the airframe's range, then the motor lag). Never throws; see StepStatus.
  [[nodiscard]] StepStatus step(const Eigen::VectorXd& rotor_speed_cmd_radps);

  /// Moves the plate to a new incline: one transform update, no rebuild. Meant between
  /// episodes: the judge uses the new plate from the next reset(). Throws on |angle| ≥ π/2.
  void set_plate_angle(double plate_angle_rad);

  [[nodiscard]] const RigidBodyState& state() const { return state_; }
  [[nodiscard]] const Eigen::VectorXd& rotor_speeds() const { return rotor_speed_radps_; }
  [[nodiscard]] double time_s() const { return static_cast<double>(step_index_) * options_.dt_s; }
  [[nodiscard]] uint64_t step_index() const { return step_index_; }
  [[nodiscard]] const JudgeReport& judge() const { return judge_.report(); }
  [[nodiscard]] PlateFrame plate() const { return plate_frame(scene()); }
  [[nodiscard]] const SceneParams& scene() const;
  /// The effective airframe (after μ).
  [[nodiscard]] const Airframe& airframe() const { return airframe_; }
  [[nodiscard]] const Airframe& nominal_airframe() const { return nominal_; }
  [[nodiscard]] const DynamicsParams& dynamics() const { return mu_; }
  [[nodiscard]] const TwinOptions& options() const { return options_; }
  /// The mixer of the effective airframe (eq. 1.1).
  [[nodiscard]] const MixerMatrix& mixer() const { return mixer_; }
  /// Contacts of the last step.
  [[nodiscard]] const ContactSummary& contacts() const { return contacts_; }
  /// Any contact with the camera (plate, housing or pole) at the last step.
  [[nodiscard]] bool camera_contact() const { return contacts_.camera(); }
  /// The Bullet world, for the benchmark's bare baseline and for tools.
  [[nodiscard]] BulletWorld& bullet_world() { return *world_; }

 private:
  Airframe nominal_;
  Airframe airframe_;
  TwinOptions options_;
  DynamicsParams mu_;
  MixerMatrix mixer_;
  std::unique_ptr<BulletWorld> world_;
  LandingJudge judge_;

  RigidBodyState state_;
  RigidBodyState state_before_;
  Eigen::VectorXd rotor_cmd_radps_;
  Eigen::VectorXd rotor_speed_radps_;
  double idle_threshold_radps_ = 0.0;
  ContactSummary contacts_;
  uint64_t step_index_ = 0;
  bool diverged_ = false;
};

}  // namespace perch::physics
