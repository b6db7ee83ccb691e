#include "twin/participants/twin_state_publisher.h"

#include <spdlog/spdlog.h>

#include "twin/dds/dds_names.h"

namespace perch::twin {

// Real time: no data sharing, so a killed control cannot leave a pool lock behind that
// terminates the twin (idl/qos_profiles.xml, realtime_*).
TwinStatePublisher::TwinStatePublisher(DdsParticipant& dds, const std::string& ns, bool realtime)
    : truth_(dds, set_topic(ns, kDroneStateTopic), realtime ? "realtime_writer" : "lockstep_writer"),
      observed_(dds, set_topic(ns, kObservedStateTopic), realtime ? "realtime_writer" : "lockstep_writer") {}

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
  to_msg(observation_.observed(twin.state()), msg_);
  if (!observed_.write(msg_)) spdlog::warn("twin {}: observed state of step {} not published", ns, k);
  to_msg(twin.state(), msg_);
  if (!truth_.write(msg_)) spdlog::warn("twin {}: drone state of step {} not published", ns, k);
  return msg_;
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
