#include "twin/px4/px4_bridge.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "perch_msgs/DroneStatePubSubTypes.h"
#include "perch_msgs/LandingGoalPubSubTypes.h"
#include "perch_msgs/PositionSetpointPubSubTypes.h"
#include "px4_msgs/OffboardControlModePubSubTypes.h"
#include "px4_msgs/TrajectorySetpointPubSubTypes.h"
#include "px4_msgs/VehicleCommandPubSubTypes.h"
#include "px4_msgs/VehicleLandDetectedPubSubTypes.h"
#include "px4_msgs/VehicleOdometryPubSubTypes.h"
#include "px4_msgs/VehicleStatusPubSubTypes.h"
#include "training/training_config.h"
#include "twin/dds/dds_convert.h"
#include "twin/dds/dds_discovery.h"
#include "twin/dds/dds_endpoint.h"
#include "twin/dds/dds_names.h"
#include "twin/dds/dds_waiter.h"
#include "twin/px4/px4_odometry_message.h"
#include "twin/px4/px4_offboard_session.h"
#include "twin/px4/px4_status_v1_type.h"

namespace perch::twin {

namespace msg = perch_msgs::msg::dds_;
namespace px4msg = px4_msgs::msg::dds_;
using Clock = std::chrono::steady_clock;

void Px4BridgeOptions::validate() const {
  const auto bad = [](const std::string& what) { throw std::invalid_argument("px4-bridge: " + what); };
  validate_namespace(ns);
  if (!px4_ns.empty()) validate_namespace(px4_ns);
  validate_domain_id(domain_id);
  if (px4_domain_id) validate_domain_id(*px4_domain_id);
  if (!(setpoint_timeout_s > 0.0 && setpoint_timeout_s <= 5.0)) {
    bad("--setpoint-timeout must be in (0, 5] s, got " + std::to_string(setpoint_timeout_s));
  }
  if (!(odometry_timeout_s > 0.0 && odometry_timeout_s <= 5.0)) {
    bad("--odometry-timeout must be in (0, 5] s, got " + std::to_string(odometry_timeout_s));
  }
  if (!(heartbeat_rate_hz >= 10.0 && heartbeat_rate_hz <= 200.0)) {
    bad("--heartbeat-rate must be in [10, 200] Hz, got " + std::to_string(heartbeat_rate_hz));
  }
  if (!(step_dt_s > 0.0 && step_dt_s <= 0.1)) bad("--step-dt must be in (0, 0.1] s, got " + std::to_string(step_dt_s));
  if (rotor_count < 1 || rotor_count > 8) bad("--rotors must be in 1..8, got " + std::to_string(rotor_count));
  if (px4_system_id < 1 || px4_system_id > 255) {
    bad("--px4-system-id must be in 1..255, got " + std::to_string(px4_system_id));
  }
  alignment.validate();
  if (!(align_timeout_s > 0.0 && align_timeout_s <= 60.0)) {
    bad("--align-timeout must be in (0, 60] s, got " + std::to_string(align_timeout_s));
  }
  if (goal_p_W && !goal_p_W->allFinite()) bad("--goal must be finite");
  if (!(std::abs(plate_angle_rad) < std::numbers::pi / 2)) {
    bad("--plate-angle must be in (-pi/2, pi/2) rad, got " + std::to_string(plate_angle_rad));
  }
}

std::string px4_topic(const std::string& px4_ns, const std::string& direction, const std::string& name) {
  // PX4's uxrce_dds_client: "rt/<ns>/fmu/<in|out>/<topic>", or "rt/fmu/..." without a namespace.
  return px4_ns.empty() ? "rt/fmu/" + direction + "/" + name : "rt/" + px4_ns + "/fmu/" + direction + "/" + name;
}

namespace {

std::array<float, 3> to_array(const Eigen::Vector3f& v) { return {v.x(), v.y(), v.z()}; }

// The session's clock: seconds on the steady clock.
double now_s() { return std::chrono::duration<double>(Clock::now().time_since_epoch()).count(); }

class BridgeRunner {
 public:
  BridgeRunner(const Px4BridgeOptions& o, ShutdownSignal& shutdown)
      : o_(o),
        shutdown_(shutdown),
        task_(o.task_config.empty() ? training::TaskConfig{} : training::load_training_config(o.task_config).task),
        session_(session_options(o, task_)),
        period_(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / o.heartbeat_rate_hz))),
        dds_(disabled_until_enable({o.domain_id, "perch_px4_bridge_" + o.ns, "bridge"})),
        px4_dds_(px4_participant(o)),
        odometry_(px4_side(), px4_topic(o.px4_ns, "out", "vehicle_odometry"), "px4_reader"),
        land_(px4_side(), px4_topic(o.px4_ns, "out", "vehicle_land_detected"), "px4_reader"),
        setpoints_(dds_, set_topic(o.ns, kPositionSetpointTopic), "flight_reader"),
        states_(dds_, set_topic(o.ns, kDroneStateTopic), "flight_writer"),
        // A real drone's estimate is what its policy observes: the same sample on observed_state.
        observed_(dds_, set_topic(o.ns, kObservedStateTopic), "flight_writer"),
        trajectory_(px4_side(), px4_topic(o.px4_ns, "in", "trajectory_setpoint"), "telemetry_writer"),
        offboard_(px4_side(), px4_topic(o.px4_ns, "in", "offboard_control_mode"), "telemetry_writer"),
        commands_(px4_side(), px4_topic(o.px4_ns, "in", "vehicle_command"), "telemetry_writer"),
        odometry_rejects_("px4-bridge " + o.ns + " odometry"),
        setpoint_rejects_("px4-bridge " + o.ns + " setpoint") {
    const std::string status_topic = px4_topic(o.px4_ns, "out", px4::vehicle_status_topic_name(o.px4_version));
    if (o.px4_version == px4::Px4Version::k1_15) {
      status_v15_ =
          std::make_unique<DdsReader<px4msg::VehicleStatus_PubSubType>>(px4_side(), status_topic, "px4_reader");
      waiter_.attach(status_v15_->data_condition());
    } else {
      status_v16_ = std::make_unique<DdsReader<px4::VehicleStatusV1PubSubType>>(px4_side(), status_topic, "px4_reader");
      waiter_.attach(status_v16_->data_condition());
    }
    if (o.goal_p_W) {
      // Latched: a policy that starts later still gets it. The landing task's goal convention:
      // at rest on the plate, z_B along its normal (training/landing_rules.h, landing_goal).
      goal_writer_ = std::make_unique<DdsWriter<msg::LandingGoal_PubSubType>>(dds_, set_topic(o.ns, kLandingGoalTopic),
                                                                              "latched_writer");
      goal_msg_.p_W({o.goal_p_W->x(), o.goal_p_W->y(), o.goal_p_W->z()});
      goal_msg_.v_W({0.0, 0.0, 0.0});
      goal_msg_.z_axis_W({0.0, std::sin(o.plate_angle_rad), std::cos(o.plate_angle_rad)});
      goal_msg_.w_B({0.0, 0.0, 0.0});
      goal_msg_.plate_angle_rad(o.plate_angle_rad);
      spdlog::info("px4-bridge {}: landing goal p_W ({}, {}, {}) m, plate {} rad{}", o.ns, o.goal_p_W->x(),
                   o.goal_p_W->y(), o.goal_p_W->z(), o.plate_angle_rad,
                   o.commit_at_goal ? "; perch commit: force-disarm at the goal" : "");
    }
    waiter_.attach(odometry_.data_condition());
    waiter_.attach(land_.data_condition());
    waiter_.attach(setpoints_.data_condition());
    waiter_.attach(setpoints_.events_condition());
    waiter_.attach(shutdown_.condition());
    state_msg_.rotor_speed_radps().assign(static_cast<std::size_t>(o.rotor_count), 0.0);
    state_msg_.in_contact(false);
    // Every endpoint exists (DdsParticipantOptions::enabled).
    dds_.enable();
    if (px4_dds_) px4_dds_->enable();
  }

  int run() {
    spdlog::info("px4-bridge {}: up (PX4 v{}): {} -> {}, {} -> {} + {} at {} Hz (setpoint timeout {} s{})", o_.ns,
                 px4::to_string(o_.px4_version), px4_topic(o_.px4_ns, "out", "vehicle_odometry"),
                 set_topic(o_.ns, kDroneStateTopic), set_topic(o_.ns, kPositionSetpointTopic),
                 px4_topic(o_.px4_ns, "in", "trajectory_setpoint"), px4_topic(o_.px4_ns, "in", "offboard_control_mode"),
                 o_.heartbeat_rate_hz, o_.setpoint_timeout_s,
                 o_.arm_and_offboard ? ", will switch PX4 to offboard and arm" : "");
    auto next_heartbeat = Clock::now() + period_;
    while (!shutdown_.requested()) {
      const auto now = Clock::now();
      (void)waiter_.wait(next_heartbeat > now ? next_heartbeat - now : Clock::duration::zero());
      setpoints_.events_condition().set_trigger_value(false);
      drain_status();
      drain_land_detected();
      drain_odometry();
      drain_setpoints();
      if (Clock::now() >= next_heartbeat) {
        // Until the episode's first setpoint answers, its goal is written again at the heartbeat rate:
        // a latched sample written a moment before a late reader matched sometimes never reaches it
        // with Fast DDS 2.9 (the twin's handshake does the same). Repeats are harmless.
        if (goal_writer_ && episode_running() && setpoints_in_episode_ == 0) publish_goal();
        heartbeat();
        next_heartbeat += period_;
        if (next_heartbeat < Clock::now()) next_heartbeat = Clock::now() + period_;  // overrun: no burst
      }
    }
    spdlog::info(
        "px4-bridge {}: stopped: {} episodes; {} odometry samples forwarded, {} rejected; {} setpoints forwarded, {} "
        "rejected; {} heartbeats",
        o_.ns, episodes_, forwarded_states_, odometry_rejects_.count(), forwarded_setpoints_, setpoint_rejects_.count(),
        heartbeats_);
    return shutdown_.signal_number() == 0 ? 0 : 128 + shutdown_.signal_number();
  }

 private:
  static px4::OffboardSessionOptions session_options(const Px4BridgeOptions& o, const training::TaskConfig& task) {
    px4::OffboardSessionOptions s;
    s.setpoint_timeout_s = o.setpoint_timeout_s;
    s.odometry_timeout_s = o.odometry_timeout_s;
    s.first_episode_id = o.episode_id;
    s.align_timeout_s = o.align_timeout_s;
    s.episode_time_limit_s = task.episode_time_s;
    s.tolerance = task.tolerance;
    s.commit_at_goal = o.commit_at_goal;
    if (o.goal_p_W) {
      training::Goal g = training::Goal::Zero();
      g.segment<3>(training::GoalLayout::kPosition) = *o.goal_p_W;
      g.segment<3>(training::GoalLayout::kZAxis) =
          Eigen::Vector3d(0.0, std::sin(o.plate_angle_rad), std::cos(o.plate_angle_rad));
      s.goal = g;
    }
    return s;
  }

  [[nodiscard]] bool episode_running() const {
    return session_.phase() == px4::SessionPhase::kEpisode || session_.phase() == px4::SessionPhase::kCommitted;
  }

  void publish_goal() {
    goal_msg_.episode_id(session_.episode_id());
    if (!goal_writer_->write(goal_msg_)) spdlog::warn("px4-bridge {}: landing goal not published", o_.ns);
  }

  template <typename Reader>
  void drain_status_of(Reader& reader) {
    typename Reader::Sample m;
    while (reader.take(m) == TakeResult::kSample) {
      status_seen_ = true;
      const bool armed = m.arming_state() == 2;  // ARMING_STATE_ARMED
      if (armed != px4_armed_ || m.nav_state() != px4_nav_state_) {
        spdlog::info("px4-bridge {}: PX4 {}, nav_state {}{}", o_.ns, armed ? "armed" : "disarmed", m.nav_state(),
                     m.failsafe() ? " (failsafe)" : "");
        px4_armed_ = armed;
        px4_nav_state_ = m.nav_state();
      }
      const px4::SessionPhase before = session_.phase();
      log_events(session_.on_status(now_s(), armed, m.nav_state(), m.nav_state_user_intention()));
      if (before == px4::SessionPhase::kIdle && session_.phase() == px4::SessionPhase::kAligning) {
        spdlog::info("px4-bridge {}: OFFBOARD engaged: holding position, turning to the trained heading", o_.ns);
      }
    }
  }
  void drain_status() {
    if (status_v15_) drain_status_of(*status_v15_);
    if (status_v16_) drain_status_of(*status_v16_);
  }

  void drain_land_detected() {
    px4msg::VehicleLandDetected_ m;
    while (land_.take(m) == TakeResult::kSample) session_.on_land_detected(m.ground_contact() || m.landed());
  }

  void log_events(const px4::SessionEvents& e) {
    if (!e.note.empty()) spdlog::warn("px4-bridge {}: {}", o_.ns, e.note);
    if (!e.ended.empty()) {
      spdlog::info("px4-bridge {}: episode {} ended: {}", o_.ns, session_.episode_id(), e.ended);
    }
    if (e.episode_started) {
      ++episodes_;
      setpoints_in_episode_ = 0;
      last_step_.reset();
      spdlog::info("px4-bridge {}: episode {} started ({}): episode clock 0", o_.ns, session_.episode_id(),
                   e.note.empty() ? "heading aligned" : "alignment timed out");
      if (goal_writer_) publish_goal();
    }
    if (e.commit) {
      send_command(px4::kCmdArmDisarm, 0.0f, px4::kForceDisarmCode);
      disarms_sent_ = 1;
      ticks_since_disarm_ = 0;
      spdlog::info("px4-bridge {}: episode {}: goal reached in flight: perch commit, forced disarm sent", o_.ns,
                   session_.episode_id());
    }
  }

  // PX4 odometry → the session; during an episode → DroneState_ (ENU/FLU), every valid sample.
  void drain_odometry() {
    px4msg::VehicleOdometry_ m;
    while (odometry_.take(m) == TakeResult::kSample) {
      const px4::Px4Odometry od = px4::odometry_of(m);
      physics::RigidBodyState s;
      if (const std::string why = px4::odometry_to_world(od, o_.alignment, s); !why.empty()) {
        odometry_rejects_.reject("vehicle_odometry at " + std::to_string(od.timestamp_sample_us) + " us: " + why);
        continue;
      }
      if (!first_odometry_t_) first_odometry_t_ = now_s();
      if (!status_seen_ && !status_warned_ && now_s() - *first_odometry_t_ > 5.0) {
        status_warned_ = true;
        spdlog::warn("px4-bridge {}: odometry for 5 s but no {}: no episode can start (is --px4-version {} right?)",
                     o_.ns, px4_topic(o_.px4_ns, "out", px4::vehicle_status_topic_name(o_.px4_version)),
                     px4::to_string(o_.px4_version));
      }
      const double sample_s = static_cast<double>(od.timestamp_sample_us) * 1e-6;
      log_events(session_.on_odometry(now_s(), sample_s, s));
      if (odometry_stale_) spdlog::info("px4-bridge {}: odometry back", o_.ns);
      odometry_stale_ = false;
      // During the episode, and after the bridge had to stop it (marked SAFE) until the pilot takes over.
      if (episode_running() || session_.waiting_for_pilot()) forward_state(s, session_.episode_time_s(sample_s));
    }
  }

  void forward_state(const physics::RigidBodyState& s, double time_s) {
    to_msg(s, state_msg_);
    // The twin's step index for this drone time; strictly increasing even if PX4's clock jumps back.
    std::uint64_t step = static_cast<std::uint64_t>(std::max(0.0, std::round(time_s / o_.step_dt_s)));
    if (last_step_ && step <= *last_step_) step = *last_step_ + 1;
    last_step_ = step;
    state_msg_.episode_id(session_.episode_id());
    state_msg_.step(step);
    state_msg_.time_s(std::max(0.0, time_s));
    state_msg_.twin_mode(safe_ ? msg::TWIN_MODE_SAFE : msg::TWIN_MODE_REALTIME);
    if (const std::string why = check(state_msg_, static_cast<std::size_t>(o_.rotor_count)); !why.empty()) {
      odometry_rejects_.reject("converted drone_state: " + why);  // cannot happen after the checks above
      return;
    }
    if (!observed_.write(state_msg_) || !states_.write(state_msg_))
      spdlog::warn("px4-bridge {}: drone_state {} not published", o_.ns, forwarded_states_);
    ++forwarded_states_;
  }

  // perch PositionSetpoint_ (W) → the session; published to PX4 at once when the heartbeat may flow.
  void drain_setpoints() {
    PositionSetpointMsg m;
    bool got = false;
    while (setpoints_.take(m) == TakeResult::kSample) {
      if (const std::string why = check(m); !why.empty()) {
        setpoint_rejects_.reject("position_setpoint step " + std::to_string(m.step()) + ": " + why);
        continue;
      }
      if (!episode_running() || m.episode_id() != session_.episode_id()) continue;  // not for this episode
      session_.on_setpoint(now_s(), setpoint(m));
      liveliness_lost_at_setpoint_ = setpoints_.liveliness_lost();
      ++forwarded_setpoints_;
      ++setpoints_in_episode_;
      got = true;
    }
    if (got && heartbeat_on_ && blocker().empty()) publish_trajectory_setpoint();
  }

  [[nodiscard]] std::string blocker() const {
    return session_.heartbeat_blocker(now_s(), setpoints_.alive_writers() > 0,
                                      setpoints_.liveliness_lost() > liveliness_lost_at_setpoint_);
  }

  void heartbeat() {
    // The commit's disarm travels best effort: again, spaced out, until PX4 reports it.
    if (session_.phase() == px4::SessionPhase::kCommitted && session_.armed() && ++ticks_since_disarm_ >= 5) {
      ticks_since_disarm_ = 0;  // every 5th heartbeat period (250 ms at 20 Hz): ten cover 2.5 s
      if (disarms_sent_ < kMaxDisarms) {
        send_command(px4::kCmdArmDisarm, 0.0f, px4::kForceDisarmCode);
        ++disarms_sent_;
      } else if (disarms_sent_ == kMaxDisarms) {
        ++disarms_sent_;
        spdlog::error(
            "px4-bridge {}: PX4 still armed after {} forced disarms: the heartbeat is stopped, PX4's "
            "offboard-loss failsafe takes over",
            o_.ns, kMaxDisarms);
      }
    }
    const std::string why = blocker();
    if (!why.empty()) {
      if (why.rfind("newest odometry", 0) == 0 && !odometry_stale_) {
        odometry_stale_ = true;
        spdlog::warn("px4-bridge {}: no odometry for {} s", o_.ns, o_.odometry_timeout_s);
      }
      if (heartbeat_on_) {
        heartbeat_on_ = false;
        safe_ = true;
        spdlog::warn(
            "px4-bridge {}: offboard heartbeat stopped: {}; PX4 falls back to its offboard-loss failsafe "
            "(COM_OF_LOSS_T, COM_OBL_RC_ACT)",
            o_.ns, why);
      }
      // Also when the heartbeat was already off (stopped while idle, then PX4's OFFBOARD arrived):
      // an aligning or running episode without a heartbeat ends here, latched.
      if (session_.phase() == px4::SessionPhase::kAligning || session_.phase() == px4::SessionPhase::kEpisode) {
        safe_ = true;
        log_events(session_.on_heartbeat_stopped(now_s(), why));
      }
      return;
    }
    if (!heartbeat_on_) {
      spdlog::info("px4-bridge {}: offboard heartbeat {} (position control, {})", o_.ns,
                   heartbeats_ == 0 ? "started" : "resumed", px4::to_string(session_.phase()));
      heartbeat_on_ = true;
      safe_ = false;
      heartbeats_since_on_ = 0;
    }
    px4msg::OffboardControlMode_ mode;
    mode.timestamp(px4::to_timestamp_us(std::chrono::system_clock::now()));
    mode.position(true);
    mode.velocity(false);
    mode.acceleration(false);
    mode.attitude(false);
    mode.body_rate(false);
    mode.thrust_and_torque(false);
    mode.direct_actuator(false);
    if (!offboard_.write(mode)) spdlog::warn("px4-bridge {}: offboard_control_mode not published", o_.ns);
    ++heartbeats_;
    ++heartbeats_since_on_;
    publish_trajectory_setpoint();
    // PX4 accepts offboard only after it has seen the heartbeat stream for a while: ≥ 1 s here.
    if (o_.arm_and_offboard && !commanded_ && session_.phase() == px4::SessionPhase::kIdle &&
        heartbeats_since_on_ >= static_cast<std::uint64_t>(o_.heartbeat_rate_hz)) {
      send_command(px4::kCmdDoSetMode, 1.0f, px4::kCustomMainModeOffboard);
      send_command(px4::kCmdArmDisarm, 1.0f, 0.0f);
      commanded_ = true;
      spdlog::warn("px4-bridge {}: sent offboard mode and arm commands to system {}", o_.ns, o_.px4_system_id);
    }
  }

  void publish_trajectory_setpoint() {
    const std::optional<control::PositionSetpoint> sp = session_.trajectory_setpoint();
    if (!sp) return;
    const px4::Px4TrajectorySetpoint ned =
        px4::world_to_trajectory_setpoint(sp->p_des_W, sp->v_des_W, sp->yaw_des, o_.alignment);
    px4msg::TrajectorySetpoint_ t;
    t.timestamp(px4::to_timestamp_us(std::chrono::system_clock::now()));
    t.position(to_array(ned.position));
    t.velocity(to_array(ned.velocity));
    t.acceleration(to_array(ned.acceleration));
    t.jerk(to_array(ned.jerk));
    t.yaw(ned.yaw);
    t.yawspeed(ned.yawspeed);
    if (!trajectory_.write(t)) spdlog::warn("px4-bridge {}: trajectory_setpoint not published", o_.ns);
  }

  void send_command(std::uint32_t command, float param1, float param2) {
    px4msg::VehicleCommand_ c;
    c.timestamp(px4::to_timestamp_us(std::chrono::system_clock::now()));
    c.param1(param1);
    c.param2(param2);
    c.command(command);
    c.target_system(static_cast<std::uint8_t>(o_.px4_system_id));
    c.target_component(1);
    c.source_system(1);
    c.source_component(1);
    c.confirmation(0);
    c.from_external(true);
    if (!commands_.write(c)) spdlog::warn("px4-bridge {}: vehicle_command {} not published", o_.ns, command);
  }

  Px4BridgeOptions o_;
  ShutdownSignal& shutdown_;
  training::TaskConfig task_;
  px4::OffboardSession session_;
  Clock::duration period_;
  // PX4's side on a participant of its own when asked (another domain, profile or no security).
  static std::unique_ptr<DdsParticipant> px4_participant(const Px4BridgeOptions& o) {
    // perch's discovery servers (PERCH_DISCOVERY_SERVERS) are for perch's participants: PX4's
    // agent is found by standard discovery, so PX4's side gets a participant of its own then too.
    const bool servers = !discovery_servers_from_env().empty();
    if (!o.px4_domain_id && !o.px4_no_security && o.px4_profile.empty() && !servers) return nullptr;
    DdsParticipantOptions p{o.px4_domain_id.value_or(o.domain_id), "perch_px4_bridge_" + o.ns + "_px4", "bridge"};
    p.profile = o.px4_profile;
    p.use_discovery_servers = false;
    if (o.px4_no_security) p.security_dir = "";
    if (o.px4_no_security && !p.profile.empty() && p.profile != "perch_participant" && p.profile != kUdpOnlyProfile) {
      spdlog::warn(
          "px4-bridge {}: PX4's side without DDS Security on profile {}: if it reaches the network, anyone "
          "there can command the vehicle (fmu/in/*); keep it on loopback (docs/security.md)",
          o.ns, p.profile);
    }
    p.enabled = false;
    return std::make_unique<DdsParticipant>(p);
  }
  DdsParticipant& px4_side() { return px4_dds_ ? *px4_dds_ : dds_; }

  DdsParticipant dds_;
  std::unique_ptr<DdsParticipant> px4_dds_;  // null: PX4's topics on dds_
  DdsReader<px4msg::VehicleOdometry_PubSubType> odometry_;
  DdsReader<px4msg::VehicleLandDetected_PubSubType> land_;
  std::unique_ptr<DdsReader<px4msg::VehicleStatus_PubSubType>> status_v15_;
  std::unique_ptr<DdsReader<px4::VehicleStatusV1PubSubType>> status_v16_;
  DdsReader<msg::PositionSetpoint_PubSubType> setpoints_;
  DdsWriter<msg::DroneState_PubSubType> states_;
  DdsWriter<msg::DroneState_PubSubType> observed_;  // the same odometry, for policies (kObservedStateTopic)
  DdsWriter<px4msg::TrajectorySetpoint_PubSubType> trajectory_;
  DdsWriter<px4msg::OffboardControlMode_PubSubType> offboard_;
  DdsWriter<px4msg::VehicleCommand_PubSubType> commands_;
  std::unique_ptr<DdsWriter<msg::LandingGoal_PubSubType>> goal_writer_;
  msg::LandingGoal_ goal_msg_;  // the goal as published (episode id set per episode)
  DdsWaiter waiter_;
  RejectLog odometry_rejects_;
  RejectLog setpoint_rejects_;

  DroneStateMsg state_msg_;
  bool odometry_stale_ = false;
  std::uint64_t liveliness_lost_at_setpoint_ = 0;
  bool heartbeat_on_ = false;
  bool safe_ = false;  // the heartbeat was stopped: DroneState_ says TWIN_MODE_SAFE
  bool commanded_ = false;
  static constexpr int kMaxDisarms = 10;
  int disarms_sent_ = 0;
  int ticks_since_disarm_ = 0;
  bool px4_armed_ = false;
  bool status_seen_ = false;
  bool status_warned_ = false;
  std::optional<double> first_odometry_t_;
  std::uint8_t px4_nav_state_ = 0;
  std::uint64_t episodes_ = 0;
  std::uint64_t forwarded_states_ = 0;
  std::optional<std::uint64_t> last_step_;  // step of the episode's last forwarded DroneState_
  std::uint64_t forwarded_setpoints_ = 0;
  std::uint64_t setpoints_in_episode_ = 0;
  std::uint64_t heartbeats_ = 0;
  std::uint64_t heartbeats_since_on_ = 0;
};

}  // namespace

int run_px4_bridge(const Px4BridgeOptions& options, ShutdownSignal& shutdown) {
  options.validate();
  BridgeRunner runner(options, shutdown);
  return runner.run();
}

}  // namespace perch::twin
