// libFuzzer target: a raw CDR buffer, as any participant on the domain could send it, decoded into
// each type perch reads (fastddsgen's deserialize, the same code Fast DDS runs on a received
// sample) and then through the reading participant's validation: the sample checks of
// twin/dds/dds_convert.h, the policy's weight acceptance, the twin's RESET rules and the bridge's
// odometry conversion, the policy's trainer-demand exploration. The first byte picks the type; the rest is the
// serialized payload (encapsulation header first). Seed corpus: one valid sample of each type, written by
// tests/fuzz/make_fuzz_corpus.cpp (.ci/fuzz runs it).
#include <cstring>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "perch_msgs/DroneStatePubSubTypes.h"
#include "perch_msgs/EpisodeStepPubSubTypes.h"
#include "perch_msgs/LandingGoalPubSubTypes.h"
#include "perch_msgs/PolicyWeightsPubSubTypes.h"
#include "perch_msgs/PositionSetpointPubSubTypes.h"
#include "perch_msgs/RotorCommandPubSubTypes.h"
#include "perch_msgs/TrainerDemandPubSubTypes.h"
#include "perch_msgs/TwinControlPubSubTypes.h"
#include "policy/weight_file.h"
#include "px4_msgs/VehicleOdometryPubSubTypes.h"
#include "px4_msgs/VehicleStatusPubSubTypes.h"
#include "tests/fuzz/fuzz_input.h"
#include "twin/dds/dds_convert.h"
#include "twin/dds/policy_weights_message.h"
#include "twin/dds/trainer_demand_message.h"
#include "twin/participants/episode_spec.h"
#include "twin/px4/px4_frames.h"
#include "twin/px4/px4_odometry_message.h"
#include "twin/px4/px4_status_v1_type.h"

namespace {

namespace msg = perch_msgs::msg::dds_;
namespace px4msg = px4_msgs::msg::dds_;
namespace tw = perch::twin;

// Deserializes `size` bytes into a `PubSubType::type`; false if the decoder refuses them.
template <class PubSubType>
bool decode(const std::uint8_t* data, std::size_t size, typename PubSubType::type& out) {
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  PubSubType type;
  try {
    return type.deserialize(&payload, &out);
  } catch (const std::exception&) {  // fastcdr's NotEnoughMemoryException, BadParamException
    return false;
  }
}

template <class PubSubType, class Check>
void fuzz(const std::uint8_t* data, std::size_t size, Check&& check) {
  typename PubSubType::type m;
  if (decode<PubSubType>(data, size, m)) perch::fuzz::expect_no_crash([&] { check(m); });
}

// The policy's architecture of the shipped MLP: what a policy participant expects to receive.
const perch::policy::NetworkSpec& expected_spec() {
  static const perch::policy::NetworkSpec spec = [] {
    perch::policy::NetworkSpec s;
    (void)perch::policy::read_weights(std::string(PERCH_SOURCE_DIR) + "/policy/models/landing_mlp_seed1.pnw", s);
    return s;
  }();
  return spec;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t kind = data[0] % 10;
  ++data, --size;
  switch (kind) {
    case 0:
      fuzz<msg::DroneState_PubSubType>(data, size, [](const auto& m) {
        if (tw::check(m, 4).empty()) (void)tw::body_state(m);
      });
      break;
    case 1:
      fuzz<msg::RotorCommand_PubSubType>(data, size, [](const auto& m) {
        (void)tw::check(m, 4);
        (void)tw::check(m, 1, 0, 100, 4);
      });
      break;
    case 2:
      fuzz<msg::PositionSetpoint_PubSubType>(data, size, [](const auto& m) {
        if (tw::check(m).empty()) (void)tw::setpoint(m);
      });
      break;
    case 3:
      fuzz<msg::LandingGoal_PubSubType>(data, size, [](const auto& m) {
        if (tw::check(m).empty()) (void)tw::goal_of(m);
      });
      break;
    case 4: fuzz<msg::EpisodeStep_PubSubType>(data, size, [](const auto& m) { (void)tw::check(m); }); break;
    case 5:
      fuzz<msg::PolicyWeights_PubSubType>(data, size, [](const auto& m) {
        tw::DecodedWeights out;
        (void)tw::check_header(m, expected_spec());
        (void)tw::accept_weights(m, expected_spec(), 0, out);
        (void)tw::from_message(m);  // throws WeightFileError on a bad blob
      });
      break;
    case 6:
      fuzz<msg::TwinControl_PubSubType>(data, size, [](const auto& m) {
        std::string why;
        (void)tw::reset_spec(m, 4, 0, why);
      });
      break;
    case 7:
      fuzz<px4msg::VehicleOdometry_PubSubType>(data, size, [](const auto& m) {
        const tw::px4::Px4Odometry od = tw::px4::odometry_of(m);  // the bridge's own conversion
        perch::physics::RigidBodyState s;
        (void)tw::px4::odometry_to_world(od, tw::px4::WorldAlignment{}, s);
      });
      break;
    case 9:
      fuzz<msg::TrainerDemand_PubSubType>(data, size, [](const auto& m) {
        std::mt19937_64 rng(1);
        if (tw::check(m).empty()) (void)tw::episode_exploration(m, rng);
      });
      break;
    default: {
      px4msg::VehicleStatus_ v15;
      (void)decode<px4msg::VehicleStatus_PubSubType>(data, size, v15);
      tw::px4::VehicleStatusV1PubSubType::type v16;
      (void)decode<tw::px4::VehicleStatusV1PubSubType>(data, size, v16);
      break;
    }
  }
  return 0;
}
