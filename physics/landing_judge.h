#pragma once
// The landing judge (design.md §3): watches the drone's contacts and state every physics step and
// classifies how the episode ends. Pure logic, fed by the twin with a ContactSummary built from
// Bullet's contact manifolds, so it is tested without a physics engine.
//
// Phases: in flight → (first contact) → touched down → at rest for rest_hold_s → landed.
// A first contact is a *feet-first touchdown* when only foot spheres touch and only the plate.
// Any frame contact, any contact with ground, pole or housing before that (feet included: the task
// is to land on the camera), or a touchdown too fast or too tilted → crashed.

#include <array>
#include <cstdint>

#include <Eigen/Core>

#include "physics/rigid_body_state.h"
#include "physics/scene.h"

namespace perch::physics {

enum class Outcome { kInFlight, kLanded, kCrashed, kSlidOff, kTippedOver, kOutOfBounds, kTimeout };

/// "in_flight", "landed", "crashed", "slid_off", "tipped_over", "out_of_bounds", "timeout".
[[nodiscard]] const char* to_string(Outcome outcome);

/// Every threshold of the judge, in one place.
struct LandingJudgeParams {
  double max_touchdown_speed_mps = 1.0;  ///< |v| just before the first contact, m/s
  double max_touchdown_tilt_rad = 0.25;  ///< angle(z_B, plate normal) at the first contact, rad
  double rest_speed_mps = 0.05;          ///< "at rest": |v| below this, m/s
  double rest_rate_radps = 0.1;          ///< "at rest": |ω| below this, rad/s
  double rest_hold_s = 0.5;              ///< "at rest" must hold this long (all feet on the plate, motors idle), s
  /// A rotor is "at idle" at or below rotor_speed_min + this fraction of (max − min).
  double idle_fraction = 0.02;
  /// After touchdown, a tilt from the plate normal beyond this (or a frame–plate contact) is
  /// tipped_over, rad.
  double tipped_over_tilt_rad = 0.7;
  double out_of_bounds_m = 20.0;  ///< distance from the start position, m
  /// A Bullet manifold point counts as touching at or below this signed distance, m.
  double contact_distance_m = 0.002;
  /// For "all feet on the plate" a foot counts if it touched the plate within this window, s.
  /// Bullet's resting contacts flicker for single steps (a point drops out of the manifold and
  /// comes back); 20 ms of hold bridges that without hiding a real lift-off.
  double foot_contact_hold_s = 0.02;
};

/// Which of the drone's shapes touch which scene part at this step (from the contact manifolds).
struct ContactSummary {
  uint32_t feet_on_plate_mask = 0;  ///< bit i: foot i touches the plate
  uint32_t feet_on_other_mask = 0;  ///< bit i: foot i touches ground, pole or housing
  bool frame_on_plate = false;      ///< the frame box touches the plate
  bool frame_on_other = false;      ///< the frame box touches ground, pole or housing
  bool touches_ground = false;
  bool touches_pole = false;
  bool touches_housing = false;

  [[nodiscard]] bool any() const {
    return feet_on_plate_mask != 0 || feet_on_other_mask != 0 || frame_on_plate || frame_on_other;
  }
  /// Contact with any part of the camera (plate, housing or pole): the training termination.
  [[nodiscard]] bool camera() const {
    return feet_on_plate_mask != 0 || frame_on_plate || touches_pole || touches_housing;
  }
};

struct JudgeReport {
  Outcome outcome = Outcome::kInFlight;
  bool touched_down = false;                                   ///< a feet-first touchdown on the plate happened
  double touchdown_time_s = -1.0;                              ///< time of the first contact, s (−1: none yet)
  double touchdown_speed_mps = -1.0;                           ///< |v| just before the first contact, m/s
  double touchdown_normal_speed_mps = -1.0;                    ///< −v·n (approach speed along the plate normal), m/s
  double tilt_error_rad = -1.0;                                ///< angle(z_B, plate normal) at the first contact, rad
  Eigen::Vector3d touchdown_p_PB_P = Eigen::Vector3d::Zero();  ///< CoM in the plate frame at the first contact, m
  double time_to_rest_s = -1.0;  ///< touchdown → start of the final rest window, s (landed only)
  double end_time_s = -1.0;      ///< time the outcome was decided, s
  const char* detail = "";       ///< one-line reason for the outcome (static string)
};

/// One step's input to the judge.
struct JudgeStepInput {
  double time_s = 0.0;                           ///< simulated time after the step, s
  const RigidBodyState* state_before = nullptr;  ///< state at the start of the step
  const RigidBodyState* state_after = nullptr;   ///< state at the end of the step
  bool rotors_at_idle = false;                   ///< every rotor at or below the idle threshold
  ContactSummary contacts;
};

class LandingJudge {
 public:
  /// n_feet: the airframe's foot count (all must touch for "at rest").
  void reset(const LandingJudgeParams& params, const PlateFrame& plate, const Eigen::Vector2d& plate_half_size_m,
             const Eigen::Vector3d& p_start_W, int n_feet, double time_limit_s);

  /// Advances the judge by one step; returns the (possibly still kInFlight) outcome. Once decided,
  /// the outcome never changes until reset.
  Outcome update(const JudgeStepInput& in);

  [[nodiscard]] const JudgeReport& report() const { return report_; }
  [[nodiscard]] const LandingJudgeParams& params() const { return params_; }

  /// Angle between the body z axis and the plate normal, rad.
  [[nodiscard]] double tilt_error_rad(const RigidBodyState& s) const;

 private:
  Outcome decide(Outcome outcome, double time_s, const char* detail);

  LandingJudgeParams params_;
  PlateFrame plate_{Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity()};
  Eigen::Vector2d plate_half_size_m_ = Eigen::Vector2d::Zero();
  Eigen::Vector3d p_start_W_ = Eigen::Vector3d::Zero();
  uint32_t all_feet_mask_ = 0;
  double time_limit_s_ = 0.0;
  double rest_since_s_ = -1.0;                     ///< start of the current rest window, s (−1: not at rest)
  std::array<double, 32> foot_on_plate_time_s_{};  ///< last time foot i touched the plate, s
  JudgeReport report_;
};

}  // namespace perch::physics
