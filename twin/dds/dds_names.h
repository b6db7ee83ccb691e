#pragma once
// DDS names for perch topics, following ROS 2's DDS naming (design.md §6): a ROS topic
// /<ns>/perch/<name> is the DDS topic "rt/<ns>/perch/<name>"; types are
// perch_msgs::msg::dds_::<Type>_ (fastddsgen output, see idl/). Several twin sets run side by side
// under distinct namespaces, as PX4 does with uav_N.

#include <string>
#include <string_view>

namespace perch::twin {

/// Per-set topic names (the <name> part of rt/<ns>/perch/<name>).
inline constexpr std::string_view kDroneStateTopic = "drone_state";
/// What the policy sees (DroneState_): the twin's truth through μ's observation channel (sensor
/// noise, latency; physics::ObservationModel), or a real drone's estimate (px4-bridge: the same
/// odometry as drone_state). The control participant, the flight controller, reads drone_state.
inline constexpr std::string_view kObservedStateTopic = "observed_state";
inline constexpr std::string_view kRotorCommandTopic = "rotor_command";
inline constexpr std::string_view kPositionSetpointTopic = "position_setpoint";
inline constexpr std::string_view kLandingGoalTopic = "landing_goal";
inline constexpr std::string_view kTwinControlTopic = "twin_control";
/// Topics shared by all sets (rt/perch/<name>): what trainers read and write.
inline constexpr std::string_view kEpisodeEventTopic = "episode_event";
inline constexpr std::string_view kEpisodeStepTopic = "episode_step";
inline constexpr std::string_view kPolicyWeightsTopic = "policy_weights";
inline constexpr std::string_view kTrainerDemandTopic = "trainer_demand";

/// Throws std::invalid_argument naming the value unless `ns` is a valid ROS 2 name token:
/// 1–63 characters of [a-z0-9_], starting with a letter (e.g. "twin0", "uav_1").
void validate_namespace(std::string_view ns);

/// "rt/<ns>/perch/<name>"; validates `ns`.
[[nodiscard]] std::string set_topic(std::string_view ns, std::string_view name);

/// "rt/perch/<name>" for the topics every set shares.
[[nodiscard]] std::string shared_topic(std::string_view name);

/// Valid DDS domain ids for perch (ROS_DOMAIN_ID's range): 0..232. Throws naming the value.
void validate_domain_id(int domain_id);

}  // namespace perch::twin
