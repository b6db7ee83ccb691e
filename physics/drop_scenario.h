#pragma once
// The scripted feet-first touchdown behind `perch drop`: no controller, only physics.
//
// The drone is placed above the plate, aligned with it (z_B = plate normal), its feet `height_m`
// above the surface, moving toward it at `speed_mps`, with every rotor at a thrust just under
// hover along the normal (thrust_fraction × m g cos θ). Aligned with an incline, the thrust has no
// component along the plate, so gravity's m g sin θ pulls the drone downhill; the script starts it
// downhill of the plate centre with the uphill velocity that this pull brings to zero exactly at
// touchdown (the "swing" of thesis §6.2). The twin idles the motors at touchdown; the judge
// decides the rest.

#include "physics/airframe.h"
#include "physics/landing_judge.h"
#include "physics/rigid_body_state.h"
#include "physics/scene.h"
#include "physics/twin.h"

namespace perch::physics {

struct DropSpec {
  double height_m = 0.3;         ///< start clearance of the lowest foot above the plate, along its normal, m, ≥ 0
  double speed_mps = 0.2;        ///< initial approach speed along −normal, m/s, ≥ 0
  double thrust_fraction = 0.9;  ///< total thrust / (m g cos θ), in [0, 1)
  double settle_time_s = 3.0;    ///< simulated time allowed after the planned touchdown, s, > 0
};

struct DropPlan {
  RigidBodyState s0;                       ///< initial state
  Eigen::VectorXd rotor_speed_radps;       ///< constant rotor speeds until touchdown
  double planned_touchdown_time_s = 0;     ///< from the closed-form motion, s
  double planned_touchdown_speed_mps = 0;  ///< along the normal, s
};

struct DropResult {
  DropPlan plan;
  JudgeReport report;
  RigidBodyState final_state;
  uint64_t steps = 0;
};

/// The initial state and rotor speeds for `spec` with the (effective) airframe over the scene's
/// plate. Throws std::invalid_argument naming a bad field (e.g. thrust_fraction ≥ 1) or a swing
/// that would start under the ground.
[[nodiscard]] DropPlan plan_drop(const Airframe& airframe, const SceneParams& scene, const DropSpec& spec);

/// The same for the twin's current effective airframe (its last reset's μ) and plate.
[[nodiscard]] DropPlan plan_drop(const Twin& twin, const DropSpec& spec);

/// Plans for apply(twin's nominal airframe, mu) and the twin's plate, resets the twin to the plan
/// with μ, and steps until the judge decides or the time runs out.
[[nodiscard]] DropResult run_drop(Twin& twin, const DropSpec& spec, const DynamicsParams& mu = {});

}  // namespace perch::physics
