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
#include "px4_msgs/VehicleOdometryPubSubTypes.h"
#include "twin/dds/dds_convert.h"
#include "twin/dds/dds_endpoint.h"
#include "twin/dds/dds_names.h"
#include "twin/dds/dds_waiter.h"

namespace perch::twin {

namespace msg = perch_msgs::msg::dds_;
namespace px4msg = px4_msgs::msg::dds_;
using Clock = std::chrono::steady_clock;

void Px4BridgeOptions::validate() const {
  const auto bad = [](const std::string& what) { throw std::invalid_argument("px4-bridge: " + what); };
  validate_namespace(ns);
  if (!px4_ns.empty()) validate_namespace(px4_ns);
  validate_domain_id(domain_id);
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

template <std::size_t N>
Eigen::Matrix<double, static_cast<int>(N), 1> widen(const std::array<float, N>& a) {
  Eigen::Matrix<double, static_cast<int>(N), 1> v;
  for (std::size_t i = 0; i < N; ++i) v[static_cast<int>(i)] = a[i];
  return v;
}

std::array<float, 3> to_array(const Eigen::Vector3f& v) { return {v.x(), v.y(), v.z()}; }

class BridgeRunner {
 public:
  BridgeRunner(const Px4BridgeOptions& o, ShutdownSignal& shutdown)
      : o_(o),
        shutdown_(shutdown),
        period_(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / o.heartbeat_rate_hz))),
        dds_({o.domain_id, "perch_px4_bridge_" + o.ns}),
        odometry_(dds_, px4_topic(o.px4_ns, "out", "vehicle_odometry"), "px4_reader"),
        setpoints_(dds_, set_topic(o.ns, kPositionSetpointTopic), "flight_reader"),
        states_(dds_, set_topic(o.ns, kDroneStateTopic), "flight_writer"),
        // A real drone's estimate is what its policy observes: the same sample on observed_state.
        observed_(dds_, set_topic(o.ns, kObservedStateTopic), "flight_writer"),
        trajectory_(dds_, px4_topic(o.px4_ns, "in", "trajectory_setpoint"), "telemetry_writer"),
        offboard_(dds_, px4_topic(o.px4_ns, "in", "offboard_control_mode"), "telemetry_writer"),
        odometry_rejects_("px4-bridge " + o.ns + " odometry"),
        setpoint_rejects_("px4-bridge " + o.ns + " setpoint") {
    if (o.arm_and_offboard) {
      commands_ = std::make_unique<DdsWriter<px4msg::VehicleCommand_PubSubType>>(
          dds_, px4_topic(o.px4_ns, "in", "vehicle_command"), "telemetry_writer");
    }
    if (o.goal_p_W) {
      // Latched: a policy that starts later still gets it. The landing task's goal convention:
      // at rest on the plate, z_B along its normal (training/landing_rules.h, landing_goal).
      goal_writer_ = std::make_unique<DdsWriter<msg::LandingGoal_PubSubType>>(dds_, set_topic(o.ns, kLandingGoalTopic),
                                                                              "latched_writer");
      msg::LandingGoal_ g;
      g.episode_id(o.episode_id);
      g.p_W({o.goal_p_W->x(), o.goal_p_W->y(), o.goal_p_W->z()});
      g.v_W({0.0, 0.0, 0.0});
      g.z_axis_W({0.0, std::sin(o.plate_angle_rad), std::cos(o.plate_angle_rad)});
      g.w_B({0.0, 0.0, 0.0});
      g.plate_angle_rad(o.plate_angle_rad);
      if (!goal_writer_->write(g)) throw std::runtime_error("px4-bridge: landing goal not published");
      goal_msg_ = g;
      spdlog::info("px4-bridge {}: landing goal for episode {}: p_W ({}, {}, {}) m, plate {} rad", o.ns, o.episode_id,
                   o.goal_p_W->x(), o.goal_p_W->y(), o.goal_p_W->z(), o.plate_angle_rad);
    }
    waiter_.attach(odometry_.data_condition());
    waiter_.attach(setpoints_.data_condition());
    waiter_.attach(setpoints_.events_condition());
    waiter_.attach(shutdown_.condition());
    state_msg_.episode_id(o.episode_id);
    state_msg_.rotor_speed_radps().assign(static_cast<std::size_t>(o.rotor_count), 0.0);
    state_msg_.in_contact(false);
  }

  int run() {
    spdlog::info("px4-bridge {}: up: {} -> {}, {} -> {} + {} at {} Hz (setpoint timeout {} s{})", o_.ns,
                 px4_topic(o_.px4_ns, "out", "vehicle_odometry"), set_topic(o_.ns, kDroneStateTopic),
                 set_topic(o_.ns, kPositionSetpointTopic), px4_topic(o_.px4_ns, "in", "trajectory_setpoint"),
                 px4_topic(o_.px4_ns, "in", "offboard_control_mode"), o_.heartbeat_rate_hz, o_.setpoint_timeout_s,
                 o_.arm_and_offboard ? ", will switch PX4 to offboard and arm" : "");
    auto next_heartbeat = Clock::now() + period_;
    while (!shutdown_.requested()) {
      const auto now = Clock::now();
      (void)waiter_.wait(next_heartbeat > now ? next_heartbeat - now : Clock::duration::zero());
      setpoints_.events_condition().set_trigger_value(false);
      drain_odometry();
      drain_setpoints();
      if (Clock::now() >= next_heartbeat) {
        // Until the first setpoint answers, the goal is written again at the heartbeat rate: a latched
        // sample written a moment before a late reader matched sometimes never reaches it with Fast
        // DDS 2.9 (the twin's handshake does the same, twin_participant.cpp). Repeats are harmless.
        if (goal_writer_ && forwarded_setpoints_ == 0 && !goal_writer_->write(goal_msg_)) {
          spdlog::warn("px4-bridge {}: landing goal not re-sent", o_.ns);
        }
        heartbeat();
        next_heartbeat += period_;
        if (next_heartbeat < Clock::now()) next_heartbeat = Clock::now() + period_;  // overrun: no burst
      }
    }
    spdlog::info(
        "px4-bridge {}: stopped: {} odometry samples forwarded, {} rejected; {} setpoints forwarded, {} "
        "rejected; {} heartbeats",
        o_.ns, forwarded_states_, odometry_rejects_.count(), forwarded_setpoints_, setpoint_rejects_.count(),
        heartbeats_);
    return shutdown_.signal_number() == 0 ? 0 : 128 + shutdown_.signal_number();
  }

 private:
  // PX4 odometry → DroneState_ (ENU/FLU), every valid sample.
  void drain_odometry() {
    px4msg::VehicleOdometry_ m;
    while (odometry_.take(m) == TakeResult::kSample) {
      px4::Px4Odometry o;
      o.timestamp_sample_us = m.timestamp_sample() != 0 ? m.timestamp_sample() : m.timestamp();
      o.pose_frame = m.pose_frame();
      o.position = widen(m.position());
      o.q_wxyz = widen(m.q());
      o.velocity_frame = m.velocity_frame();
      o.velocity = widen(m.velocity());
      o.angular_velocity = widen(m.angular_velocity());
      physics::RigidBodyState s;
      if (const std::string why = px4::odometry_to_world(o, o_.alignment, s); !why.empty()) {
        odometry_rejects_.reject("vehicle_odometry at " + std::to_string(o.timestamp_sample_us) + " us: " + why);
        continue;
      }
      if (!t0_us_) t0_us_ = o.timestamp_sample_us;
      to_msg(s, state_msg_);
      const double time_s = px4::seconds_between(*t0_us_, o.timestamp_sample_us);
      // The twin's step index for this drone time; strictly increasing even if PX4's clock jumps back.
      const double k = std::max(0.0, std::round(time_s / o_.step_dt_s));
      std::uint64_t step = static_cast<std::uint64_t>(k);
      if (forwarded_states_ > 0 && step <= last_step_) step = last_step_ + 1;
      last_step_ = step;
      state_msg_.step(step);
      state_msg_.time_s(time_s);
      state_msg_.twin_mode(safe_ ? msg::TWIN_MODE_SAFE : msg::TWIN_MODE_REALTIME);
      if (const std::string why = check(state_msg_, static_cast<std::size_t>(o_.rotor_count)); !why.empty()) {
        odometry_rejects_.reject("converted drone_state: " + why);  // cannot happen after the checks above
        continue;
      }
      if (!observed_.write(state_msg_) || !states_.write(state_msg_))
        spdlog::warn("px4-bridge {}: drone_state {} not published", o_.ns, forwarded_states_);
      if (forwarded_states_ == 0) spdlog::info("px4-bridge {}: first odometry forwarded", o_.ns);
      if (odometry_stale_) spdlog::info("px4-bridge {}: odometry back", o_.ns);
      odometry_stale_ = false;
      ++forwarded_states_;
      last_odometry_ = Clock::now();
    }
  }

  // perch PositionSetpoint_ (W) → PX4 TrajectorySetpoint_ (NED), published at once when fresh.
  void drain_setpoints() {
    PositionSetpointMsg m;
    bool got = false;
    while (setpoints_.take(m) == TakeResult::kSample) {
      if (const std::string why = check(m); !why.empty()) {
        setpoint_rejects_.reject("position_setpoint step " + std::to_string(m.step()) + ": " + why);
        continue;
      }
      const control::PositionSetpoint sp = setpoint(m);
      trajectory_sp_ = px4::world_to_trajectory_setpoint(sp.p_des_W, sp.v_des_W, sp.yaw_des, o_.alignment);
      last_setpoint_ = Clock::now();
      liveliness_lost_at_setpoint_ = setpoints_.liveliness_lost();
      ++forwarded_setpoints_;
      got = true;
    }
    if (got && fresh_reason().empty()) publish_trajectory_setpoint();
  }

  // Why the heartbeat must not run now ("" when it may).
  std::string fresh_reason() const {
    const auto now = Clock::now();
    if (!trajectory_sp_) return "no position setpoint yet";
    const double sp_age = std::chrono::duration<double>(now - last_setpoint_).count();
    if (sp_age > o_.setpoint_timeout_s) {
      return "newest position setpoint is " + std::to_string(sp_age) + " s old (timeout " +
             std::to_string(o_.setpoint_timeout_s) + " s)";
    }
    if (setpoints_.liveliness_lost() > liveliness_lost_at_setpoint_) return "the setpoint writer lost DDS liveliness";
    if (!last_odometry_) return "no odometry yet";
    const double odo_age = std::chrono::duration<double>(now - *last_odometry_).count();
    if (odo_age > o_.odometry_timeout_s) {
      return "newest odometry is " + std::to_string(odo_age) + " s old (timeout " +
             std::to_string(o_.odometry_timeout_s) + " s)";
    }
    return "";
  }

  void heartbeat() {
    if (last_odometry_ && !odometry_stale_ &&
        std::chrono::duration<double>(Clock::now() - *last_odometry_).count() > o_.odometry_timeout_s) {
      odometry_stale_ = true;
      spdlog::warn("px4-bridge {}: no odometry for {} s", o_.ns, o_.odometry_timeout_s);
    }
    const std::string why = fresh_reason();
    if (!why.empty()) {
      if (heartbeat_on_) {
        heartbeat_on_ = false;
        safe_ = true;
        spdlog::warn(
            "px4-bridge {}: offboard heartbeat stopped: {}; PX4 falls back to its offboard-loss failsafe "
            "(COM_OF_LOSS_T, COM_OBL_RC_ACT)",
            o_.ns, why);
      }
      return;
    }
    if (!heartbeat_on_) {
      spdlog::info("px4-bridge {}: offboard heartbeat {} (position control)", o_.ns,
                   heartbeats_ == 0 ? "started" : "resumed");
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
    if (commands_ && !commanded_ && heartbeats_since_on_ >= static_cast<std::uint64_t>(o_.heartbeat_rate_hz)) {
      send_command(176, 1.0f, 6.0f);  // VEHICLE_CMD_DO_SET_MODE: custom mode, main mode 6 (offboard)
      send_command(400, 1.0f, 0.0f);  // VEHICLE_CMD_COMPONENT_ARM_DISARM: arm
      commanded_ = true;
      spdlog::warn("px4-bridge {}: sent offboard mode and arm commands to system {}", o_.ns, o_.px4_system_id);
    }
  }

  void publish_trajectory_setpoint() {
    px4msg::TrajectorySetpoint_ t;
    t.timestamp(px4::to_timestamp_us(std::chrono::system_clock::now()));
    t.position(to_array(trajectory_sp_->position));
    t.velocity(to_array(trajectory_sp_->velocity));
    t.acceleration(to_array(trajectory_sp_->acceleration));
    t.jerk(to_array(trajectory_sp_->jerk));
    t.yaw(trajectory_sp_->yaw);
    t.yawspeed(trajectory_sp_->yawspeed);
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
    if (!commands_->write(c)) spdlog::warn("px4-bridge {}: vehicle_command {} not published", o_.ns, command);
  }

  Px4BridgeOptions o_;
  ShutdownSignal& shutdown_;
  Clock::duration period_;
  DdsParticipant dds_;
  DdsReader<px4msg::VehicleOdometry_PubSubType> odometry_;
  DdsReader<msg::PositionSetpoint_PubSubType> setpoints_;
  DdsWriter<msg::DroneState_PubSubType> states_;
  DdsWriter<msg::DroneState_PubSubType> observed_;  // the same odometry, for policies (kObservedStateTopic)
  DdsWriter<px4msg::TrajectorySetpoint_PubSubType> trajectory_;
  DdsWriter<px4msg::OffboardControlMode_PubSubType> offboard_;
  std::unique_ptr<DdsWriter<px4msg::VehicleCommand_PubSubType>> commands_;
  std::unique_ptr<DdsWriter<msg::LandingGoal_PubSubType>> goal_writer_;
  msg::LandingGoal_ goal_msg_;  // the goal as published (re-sent until the first setpoint)
  DdsWaiter waiter_;
  RejectLog odometry_rejects_;
  RejectLog setpoint_rejects_;

  DroneStateMsg state_msg_;
  std::optional<std::uint64_t> t0_us_;  // timestamp_sample of the first forwarded odometry
  std::optional<Clock::time_point> last_odometry_;
  bool odometry_stale_ = false;
  std::optional<px4::Px4TrajectorySetpoint> trajectory_sp_;  // the newest setpoint, in NED
  Clock::time_point last_setpoint_{};
  std::uint64_t liveliness_lost_at_setpoint_ = 0;
  bool heartbeat_on_ = false;
  bool safe_ = false;  // the heartbeat was stopped: DroneState_ says TWIN_MODE_SAFE
  bool commanded_ = false;
  std::uint64_t forwarded_states_ = 0;
  std::uint64_t last_step_ = 0;  // step of the last forwarded DroneState_
  std::uint64_t forwarded_setpoints_ = 0;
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
