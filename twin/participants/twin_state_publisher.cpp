#include "twin/participants/twin_state_publisher.h"

#include <spdlog/spdlog.h>

#include "twin/dds/dds_names.h"

namespace perch::twin {

// The flight profile in lockstep and in real time: no data sharing (idl/qos_profiles.xml).
TwinStatePublisher::TwinStatePublisher(DdsParticipant& dds, const std::string& ns)
    : truth_(dds, set_topic(ns, kDroneStateTopic), "flight_writer"),
      observed_(dds, set_topic(ns, kObservedStateTopic), "flight_writer") {}

void TwinStatePublisher::reset(const physics::DynamicsParams& mu, const physics::RigidBodyState& s0,
                               std::uint64_t noise_seed) {
  observation_.reset(mu, s0, noise_seed);
}

const DroneStateMsg& TwinStatePublisher::publish(const physics::Twin& twin, std::uint64_t episode_id, std::uint8_t mode,
                                                 const std::string& ns) {
  const auto k = twin.step_index();
  msg_.episode_id(episode_id);
  msg_.step(k);
  msg_.time_s(twin.time_s());
  const Eigen::VectorXd& w = twin.rotor_speeds();
  msg_.rotor_speed_radps().assign(w.data(), w.data() + w.size());
  msg_.in_contact(twin.contacts().any());
  msg_.twin_mode(mode);
  observed_msg_ = msg_;
  to_msg(observation_.observed(twin.state()), observed_msg_);
  to_msg(twin.state(), msg_);
  republish(ns);
  return msg_;
}

void TwinStatePublisher::republish(const std::string& ns) {
  if (!observed_.write(observed_msg_))
    spdlog::warn("twin {}: observed state of step {} not published", ns, observed_msg_.step());
  if (!truth_.write(msg_)) spdlog::warn("twin {}: drone state of step {} not published", ns, msg_.step());
}

void TwinStatePublisher::attach_events(DdsWaiter& waiter) {
  waiter.attach(truth_.events_condition());
  waiter.attach(observed_.events_condition());
}

void TwinStatePublisher::clear_events() {
  truth_.events_condition().set_trigger_value(false);
  observed_.events_condition().set_trigger_value(false);
}

}  // namespace perch::twin
