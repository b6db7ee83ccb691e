#pragma once
// Conversions between the DDS messages (idl/) and the algorithm libraries' plain structs, and the
// checks every participant runs on each received sample before using it. Doubles travel as
// doubles, so a conversion round trip is exact (the lockstep bit-identity depends on it).

#include <string>

#include <Eigen/Core>

#include "control/geometric_controller.h"
#include "perch_msgs/DroneState.h"
#include "perch_msgs/PositionSetpoint.h"
#include "perch_msgs/RotorCommand.h"
#include "physics/rigid_body_state.h"

namespace perch::twin {

using DroneStateMsg = perch_msgs::msg::dds_::DroneState_;
using RotorCommandMsg = perch_msgs::msg::dds_::RotorCommand_;
using PositionSetpointMsg = perch_msgs::msg::dds_::PositionSetpoint_;

void to_msg(const physics::RigidBodyState& s, DroneStateMsg& out);
[[nodiscard]] physics::RigidBodyState body_state(const DroneStateMsg& msg);

void to_msg(const control::PositionSetpoint& sp, PositionSetpointMsg& out);
[[nodiscard]] control::PositionSetpoint setpoint(const PositionSetpointMsg& msg);

/// Why a received sample must not be used ("" when it is fine): non-finite values, a quaternion
/// far from unit norm, a rotor count that does not match the airframe. The reason names the
/// field and the value.
[[nodiscard]] std::string check(const DroneStateMsg& msg, std::size_t rotor_count);
[[nodiscard]] std::string check(const RotorCommandMsg& msg, std::size_t rotor_count);
[[nodiscard]] std::string check(const PositionSetpointMsg& msg);

/// Rate-limited warning log for rejected samples: the first 20 reasons, then one in 1000, so a
/// flood of bad samples cannot flood the log (every reject is still counted).
class RejectLog {
 public:
  explicit RejectLog(std::string who) : who_(std::move(who)) {}
  void reject(const std::string& reason);
  [[nodiscard]] std::uint64_t count() const { return count_; }

 private:
  std::string who_;
  std::uint64_t count_ = 0;
};

}  // namespace perch::twin
