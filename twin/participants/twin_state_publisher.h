#pragma once
// The twin's state out to its set, every physics step, on two topics (twin/dds/dds_names.h):
//   drone_state     the truth, which the control participant (the flight controller) flies on;
//   observed_state  the truth through μ's observation channel (physics::ObservationChannel:
//                   sensor noise and latency), what policy participants see — as the landing
//                   task's policy sees it in training and in perch eval.
// A real drone's bridge (twin/px4) publishes its estimate on both.

#include <cstdint>
#include <string>

#include "perch_msgs/DroneStatePubSubTypes.h"
#include "physics/dynamics_params.h"
#include "physics/observation_model.h"
#include "physics/twin.h"
#include "twin/dds/dds_convert.h"
#include "twin/dds/dds_endpoint.h"
#include "twin/dds/dds_waiter.h"
#include "twin/dds/episode_stream.h"

namespace perch::twin {

class TwinStatePublisher {
 public:
  /// Both writers on rt/<ns>/perch/..., with the flight profile (idl/qos_profiles.xml).
  TwinStatePublisher(DdsParticipant& dds, const std::string& ns);

  /// A new episode from the twin's reset state s0 under μ, its noise drawn from `noise_seed`.
  void reset(const physics::DynamicsParams& mu, const physics::RigidBodyState& s0, std::uint64_t noise_seed);
  /// After every physics step, with the twin's new true state.
  void push(const physics::RigidBodyState& truth) { observation_.push(truth); }
  /// Publishes the twin's current step: observed_state first, then drone_state. Returns the
  /// drone_state message as written (the trainers' step record starts from it).
  const DroneStateMsg& publish(const physics::Twin& twin, std::uint64_t episode_id, std::uint8_t mode,
                               const std::string& ns);
  /// Writes the last published step again, both messages exactly as they were (the observation
  /// noise is not drawn again): the lockstep handshake's re-send of state 0.
  void republish(const std::string& ns);

  /// Readers matched on both topics (control on drone_state, policies on observed_state).
  [[nodiscard]] int matched_readers() const { return truth_.matched_readers() + observed_.matched_readers(); }
  /// Wakes `waiter` on a match change of either writer.
  void attach_events(DdsWaiter& waiter);
  /// Resets both match-change conditions (after a wake-up).
  void clear_events();

 private:
  DdsWriter<perch_msgs::msg::dds_::DroneState_PubSubType> truth_;
  DdsWriter<perch_msgs::msg::dds_::DroneState_PubSubType> observed_;
  physics::ObservationChannel observation_;
  DroneStateMsg observed_msg_;  // the last observed_state written
  DroneStateMsg msg_;           // the last drone_state written
};

}  // namespace perch::twin
