#pragma once
// Conversions between the DDS messages (idl/) and the algorithm libraries' plain structs, and the
// checks every participant runs on each received sample before using it. Doubles travel as
// doubles, so a conversion round trip is exact (the lockstep bit-identity depends on it).

#include <string>

#include <Eigen/Core>

#include "control/geometric_controller.h"
#include "perch_msgs/DroneState.h"
#include "perch_msgs/EpisodeEvent.h"
#include "perch_msgs/EpisodeStep.h"
#include "perch_msgs/LandingGoal.h"
#include "perch_msgs/PositionSetpoint.h"
#include "perch_msgs/RotorCommand.h"
#include "physics/landing_judge.h"
#include "physics/rigid_body_state.h"
#include "training/landing_goal.h"

namespace perch::twin {

using DroneStateMsg = perch_msgs::msg::dds_::DroneState_;
using RotorCommandMsg = perch_msgs::msg::dds_::RotorCommand_;
using PositionSetpointMsg = perch_msgs::msg::dds_::PositionSetpoint_;

using LandingGoalMsg = perch_msgs::msg::dds_::LandingGoal_;
using EpisodeStepMsg = perch_msgs::msg::dds_::EpisodeStep_;
using EpisodeEventMsg = perch_msgs::msg::dds_::EpisodeEvent_;

void to_msg(const physics::RigidBodyState& s, DroneStateMsg& out);
/// The body state of any message with the fields p_WB_W, q_WB (w, x, y, z), v_WB_W, w_WB_B
/// (DroneState_, EpisodeStep_, TwinControl_'s reset state).
template <typename Msg>
[[nodiscard]] physics::RigidBodyState body_state(const Msg& m) {
  physics::RigidBodyState s;
  s.p_WB_W = {m.p_WB_W()[0], m.p_WB_W()[1], m.p_WB_W()[2]};
  s.q_WB = Eigen::Quaterniond(m.q_WB()[0], m.q_WB()[1], m.q_WB()[2], m.q_WB()[3]);
  s.v_WB_W = {m.v_WB_W()[0], m.v_WB_W()[1], m.v_WB_W()[2]};
  s.w_WB_B = {m.w_WB_B()[0], m.w_WB_B()[1], m.w_WB_B()[2]};
  return s;
}

/// The episode-stream record of one step: state k as published (`state`, its episode and step),
/// the rotor command applied from k to k+1, and the setpoint and action of `cmd` (null: none,
/// e.g. the safe state flew the step).
void to_step_msg(const DroneStateMsg& state, const Eigen::VectorXd& rotor_command, const RotorCommandMsg* cmd,
                 EpisodeStepMsg& out);
/// EPISODE_FINISHED's outcome fields (NaN where the judge has no value).
[[nodiscard]] EpisodeEventMsg end_event(std::uint64_t step_count, const std::string& outcome,
                                        const physics::JudgeReport& judge);

/// Goal g = [p, ṗ, z, ω] (training::GoalLayout) <-> LandingGoal_ (episode id and plate angle untouched).
void to_msg(const training::Goal& g, LandingGoalMsg& out);
[[nodiscard]] training::Goal goal_of(const LandingGoalMsg& msg);
/// The goal an EpisodeEvent_ STARTED or a TwinControl_ RESET carries (fields goal_p_W, goal_v_W,
/// goal_z_axis_W, goal_w_B), as a LandingGoal_.
template <typename Msg>
[[nodiscard]] LandingGoalMsg landing_goal_fields(const Msg& m) {
  LandingGoalMsg g;
  g.p_W(m.goal_p_W());
  g.v_W(m.goal_v_W());
  g.z_axis_W(m.goal_z_axis_W());
  g.w_B(m.goal_w_B());
  return g;
}

void to_msg(const control::PositionSetpoint& sp, PositionSetpointMsg& out);
[[nodiscard]] control::PositionSetpoint setpoint(const PositionSetpointMsg& msg);

/// Why a received sample must not be used ("" when it is fine): non-finite values, a quaternion
/// far from unit norm, a rotor count that does not match the airframe. The reason names the
/// field and the value.
[[nodiscard]] std::string check(const DroneStateMsg& msg, std::size_t rotor_count);
[[nodiscard]] std::string check(const RotorCommandMsg& msg, std::size_t rotor_count);
/// The same, and the command must be for episode `episode_id` and a step in [lo, hi].
[[nodiscard]] std::string check(const RotorCommandMsg& msg, std::uint64_t episode_id, std::uint64_t lo,
                                std::uint64_t hi, std::size_t rotor_count);
[[nodiscard]] std::string check(const PositionSetpointMsg& msg);
/// Every goal component finite (the reason names the first one that is not).
[[nodiscard]] std::string check(const LandingGoalMsg& msg);
/// An episode-stream step: every value finite (time, state, setpoint, action, rotor command), the
/// quaternion of unit norm, an echoed action in [−1, 1]. The reason names the field and value.
[[nodiscard]] std::string check(const EpisodeStepMsg& msg);

/// Rate-limited warning log for rejected samples: the first 20 reasons, then one in 1000, so a
/// flood of bad samples cannot flood the log (every reject is still counted).
class RejectLog {
 public:
  explicit RejectLog(std::string who) : who_(std::move(who)) {}
  [[nodiscard]] const std::string& who() const { return who_; }
  void reject(const std::string& reason);
  [[nodiscard]] std::uint64_t count() const { return count_; }

 private:
  std::string who_;
  std::uint64_t count_ = 0;
};

}  // namespace perch::twin
