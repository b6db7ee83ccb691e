// Writes the seed corpus of the targets whose inputs are not files in the tree (.ci/fuzz runs it):
//   DIR/dds/<type>.bin    one valid serialized sample of each type fuzz_dds_messages reads,
//                         prefixed with the byte that selects it there;
//   DIR/episode/short.json  a three-step episode (viewer/episode_file.h).
//   make_fuzz_corpus DIR
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "perch_msgs/DroneStatePubSubTypes.h"
#include "perch_msgs/EpisodeStepPubSubTypes.h"
#include "perch_msgs/LandingGoalPubSubTypes.h"
#include "perch_msgs/PolicyWeightsPubSubTypes.h"
#include "perch_msgs/PositionSetpointPubSubTypes.h"
#include "perch_msgs/RotorCommandPubSubTypes.h"
#include "perch_msgs/TrainerDemandPubSubTypes.h"
#include "perch_msgs/TwinControlPubSubTypes.h"
#include "px4_msgs/VehicleOdometryPubSubTypes.h"
#include "px4_msgs/VehicleStatusPubSubTypes.h"
#include "twin/dds/policy_weights_message.h"
#include "twin/dds/trainer_demand_message.h"
#include "viewer/episode_file.h"

namespace {

namespace fs = std::filesystem;
namespace msg = perch_msgs::msg::dds_;
namespace px4msg = px4_msgs::msg::dds_;

template <class PubSubType>
void write_sample(const fs::path& file, std::uint8_t selector, typename PubSubType::type sample) {
  PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&sample)());
  if (!type.serialize(&sample, &payload)) throw std::runtime_error("cannot serialize " + file.string());
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.put(static_cast<char>(selector));
  out.write(reinterpret_cast<const char*>(payload.data), payload.length);
}

void write_dds(const fs::path& dir) {
  fs::create_directories(dir);
  msg::DroneState_ state;
  state.q_WB({1.0, 0.0, 0.0, 0.0});
  state.rotor_speed_radps({100.0, 100.0, 100.0, 100.0});
  write_sample<msg::DroneState_PubSubType>(dir / "drone_state.bin", 0, state);
  msg::RotorCommand_ command;
  command.episode_id(1);
  command.rotor_speed_radps({500.0, 500.0, 500.0, 500.0});
  write_sample<msg::RotorCommand_PubSubType>(dir / "rotor_command.bin", 1, command);
  msg::PositionSetpoint_ setpoint;
  setpoint.p_des_W({0.0, 1.0, 2.0});
  write_sample<msg::PositionSetpoint_PubSubType>(dir / "position_setpoint.bin", 2, setpoint);
  msg::LandingGoal_ goal;
  goal.z_axis_W({0.0, 0.0, 1.0});
  write_sample<msg::LandingGoal_PubSubType>(dir / "landing_goal.bin", 3, goal);
  msg::EpisodeStep_ step;
  step.q_WB({1.0, 0.0, 0.0, 0.0});
  write_sample<msg::EpisodeStep_PubSubType>(dir / "episode_step.bin", 4, step);
  write_sample<msg::PolicyWeights_PubSubType>(
      dir / "policy_weights.bin", 5,
      perch::twin::weights_file_message(fs::path(PERCH_SOURCE_DIR) / "policy/models/landing_mlp_seed1.pnw", 1));
  msg::TwinControl_ reset;
  reset.episode_id(1);
  write_sample<msg::TwinControl_PubSubType>(dir / "twin_control.bin", 6, reset);
  px4msg::VehicleOdometry_ odometry;
  odometry.pose_frame(1);
  odometry.velocity_frame(1);
  odometry.q({1.0f, 0.0f, 0.0f, 0.0f});
  write_sample<px4msg::VehicleOdometry_PubSubType>(dir / "vehicle_odometry.bin", 7, odometry);
  write_sample<px4msg::VehicleStatus_PubSubType>(dir / "vehicle_status.bin", 8, px4msg::VehicleStatus_{});
  perch::training::ExplorationNoise noise;
  noise.action_noise = 0.1;
  write_sample<msg::TrainerDemand_PubSubType>(dir / "trainer_demand.bin", 9,
                                              perch::twin::to_message(100, 200, true, noise, 0.1, 1.0));
}

void write_episode(const fs::path& dir) {
  fs::create_directories(dir);
  perch::viewer::EpisodeRecord e;
  for (int i = 0; i < 3; ++i) {
    perch::viewer::EpisodeStep s;
    s.time_s = 0.002 * i;
    s.rotor_speed_radps = {400.0, 400.0, 400.0, 400.0};
    e.steps.push_back(s);
  }
  std::ofstream(dir / "short.json") << perch::viewer::episode_to_json(e);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_fuzz_corpus DIR\n");
    return 2;
  }
  write_dds(fs::path(argv[1]) / "dds");
  write_episode(fs::path(argv[1]) / "episode");
  return 0;
}
