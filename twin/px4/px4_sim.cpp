#include "twin/px4/px4_sim.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <memory>
#include <numbers>
#include <random>
#include <stdexcept>
#include <thread>
#include <vector>

#include <spdlog/spdlog.h>

#include "px4_msgs/OffboardControlModePubSubTypes.h"
#include "px4_msgs/TrajectorySetpointPubSubTypes.h"
#include "px4_msgs/VehicleCommandPubSubTypes.h"
#include "px4_msgs/VehicleLandDetectedPubSubTypes.h"
#include "px4_msgs/VehicleOdometryPubSubTypes.h"
#include "px4_msgs/VehicleStatusPubSubTypes.h"
#include "training/landing_rules.h"
#include "training/training_config.h"
#include "twin/dds/dds_endpoint.h"
#include "twin/dds/dds_names.h"
#include "twin/dds/dds_waiter.h"
#include "twin/px4/px4_bridge.h"
#include "twin/px4/px4_status_v1_type.h"

namespace perch::twin {

namespace px4msg = px4_msgs::msg::dds_;
using Clock = std::chrono::steady_clock;

void Px4SimOptions::validate() const {
  const auto bad = [](const std::string& what) { throw std::invalid_argument("px4-sim: " + what); };
  if (!px4_ns.empty()) validate_namespace(px4_ns);
  validate_domain_id(domain_id);
  if (!(plate_angle_rad >= 0.0 && plate_angle_rad < std::numbers::pi / 2)) {
    bad("--plate-angle must be in [0, pi/2) rad, got " + std::to_string(plate_angle_rad));
  }
  if (flights < 1) bad("--flights must be >= 1, got " + std::to_string(flights));
  alignment.validate();
  if (heading_rad && !(std::abs(*heading_rad) <= std::numbers::pi)) {
    bad("--heading must be in [-pi, pi] rad, got " + std::to_string(*heading_rad));
  }
  if (!(engage_min_s >= 0.0 && engage_max_s >= engage_min_s && engage_max_s <= 60.0)) {
    bad("--engage-after must be MIN,MAX with 0 <= MIN <= MAX <= 60 s, got " + std::to_string(engage_min_s) + "," +
        std::to_string(engage_max_s));
  }
  if (!(flight_timeout_s > 0.0 && flight_timeout_s <= 600.0)) {
    bad("--flight-timeout must be in (0, 600] s, got " + std::to_string(flight_timeout_s));
  }
  if (!(odometry_rate_hz >= 10.0 && odometry_rate_hz <= 500.0)) {
    bad("--odometry-rate must be in [10, 500] Hz, got " + std::to_string(odometry_rate_hz));
  }
  vehicle.validate();
}

namespace {

template <std::size_t N, typename V>
std::array<float, N> to_floats(const V& v) {
  std::array<float, N> a{};
  for (std::size_t i = 0; i < N; ++i) a[i] = static_cast<float>(v[static_cast<Eigen::Index>(i)]);
  return a;
}

template <std::size_t N>
Eigen::Vector3f widen3(const std::array<float, N>& a) {
  return Eigen::Vector3f(a[0], a[1], a[2]);
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::lround(q * static_cast<double>(v.size() - 1)))];
}

std::uint64_t us(double seconds) { return static_cast<std::uint64_t>(std::llround(std::max(0.0, seconds) * 1e6)); }

// vehicle_status of either release: the fields both have, filled the same way.
template <typename Status>
void fill_status(Status& m, const px4::Px4Vehicle& v, double armed_at_s) {
  const px4::Commander& c = v.commander();
  m.timestamp(us(v.clock_s()));
  m.armed_time(c.armed() ? us(armed_at_s) : 0);
  m.takeoff_time(us(armed_at_s));
  m.arming_state(c.armed() ? 2 : 1);  // ARMING_STATE_ARMED / _DISARMED
  m.nav_state_timestamp(us(c.last_change_s()));
  m.nav_state_user_intention(static_cast<std::uint8_t>(c.user_intention()));
  m.nav_state(static_cast<std::uint8_t>(c.nav_state()));
  m.vehicle_type(1);  // VEHICLE_TYPE_ROTARY_WING
  m.failsafe(c.failsafe());
  m.system_type(2);  // MAV_TYPE_QUADROTOR
  m.system_id(1);
  m.component_id(1);
  m.safety_off(true);
  m.power_input_valid(true);
  m.pre_flight_checks_pass(true);
}

struct FlightResult {
  int index = 0;
  double plate_angle_rad = 0.0;
  double heading_rad = 0.0;
  double engaged_after_s = -1.0;  // from the flight's start; −1: never engaged
  std::string outcome;            // the judge's, or "timeout" / "not_engaged"
  double touchdown_speed_mps = -1.0;
  double touchdown_tilt_rad = -1.0;
};

class SimRunner {
 public:
  SimRunner(const Px4SimOptions& o, ShutdownSignal& shutdown)
      : o_(o),
        shutdown_(shutdown),
        task_(o.task_config.empty() ? training::TaskConfig{} : training::load_training_config(o.task_config).task),
        airframe_(physics::load_airframe_by_name(task_.airframe)),
        vehicle_(airframe_, physics::SceneParams{}, vehicle_options(o)),
        dds_(disabled_until_enable(
            {o.domain_id, "perch_px4_sim" + (o.px4_ns.empty() ? std::string() : "_" + o.px4_ns), "px4-sim"})),
        odometry_(dds_, px4_topic(o.px4_ns, "out", "vehicle_odometry"), "px4_writer"),
        land_(dds_, px4_topic(o.px4_ns, "out", "vehicle_land_detected"), "px4_writer"),
        heartbeat_(dds_, px4_topic(o.px4_ns, "in", "offboard_control_mode"), "px4_reader"),
        trajectory_(dds_, px4_topic(o.px4_ns, "in", "trajectory_setpoint"), "px4_reader"),
        commands_(dds_, px4_topic(o.px4_ns, "in", "vehicle_command"), "px4_reader") {
    const std::string status_topic = px4_topic(o.px4_ns, "out", px4::vehicle_status_topic_name(o.version));
    if (o.version == px4::Px4Version::k1_15) {
      status_v15_ = std::make_unique<DdsWriter<px4msg::VehicleStatus_PubSubType>>(dds_, status_topic, "px4_writer");
    } else {
      status_v16_ = std::make_unique<DdsWriter<px4::VehicleStatusV1PubSubType>>(dds_, status_topic, "px4_writer");
    }
    if (!o.results_file.empty()) {
      results_.open(o.results_file);
      if (!results_) throw std::runtime_error("px4-sim: cannot write --results " + o.results_file);
    }
    dds_.enable();  // every endpoint exists (DdsParticipantOptions::enabled)
  }

  int run() {
    spdlog::info("px4-sim: PX4 v{} interface on {} (domain {}), {} flight(s) at plate {} rad, airframe {}",
                 px4::to_string(o_.version), px4_topic(o_.px4_ns, "out", "vehicle_odometry"), o_.domain_id, o_.flights,
                 o_.plate_angle_rad, airframe_.name);
    next_tick_ = Clock::now();
    std::vector<FlightResult> results;
    for (int i = 0; i < o_.flights && !shutdown_.requested(); ++i) {
      results.push_back(fly(i));
      if (shutdown_.requested()) break;
      report(results.back());
    }
    summary(results);
    return shutdown_.signal_number() == 0 ? 0 : 128 + shutdown_.signal_number();
  }

 private:
  static px4::Px4VehicleOptions vehicle_options(const Px4SimOptions& o) {
    px4::Px4VehicleOptions v = o.vehicle;
    v.twin.time_limit_s = o.engage_max_s + o.flight_timeout_s + 30.0;  // the sim's timeout decides first
    return v;
  }

  FlightResult fly(int i) {
    const std::uint64_t seed = o_.seed + static_cast<std::uint64_t>(i);
    const training::TaskEpisodeStart start = training::benchmark_episode_start(task_, o_.plate_angle_rad, seed);
    std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ULL);
    FlightResult r;
    r.index = i + 1;
    r.plate_angle_rad = o_.plate_angle_rad;
    r.heading_rad = o_.heading_rad ? *o_.heading_rad
                                   : std::uniform_real_distribution<double>(-std::numbers::pi, std::numbers::pi)(rng);
    physics::RigidBodyState s0 = start.s0;
    s0.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(r.heading_rad, Eigen::Vector3d::UnitZ())) * s0.q_WB;
    const double start_s = vehicle_.clock_s() + 0.5;  // the vehicle clock keeps running across flights
    vehicle_.reset(s0, o_.randomize ? start.mu : physics::DynamicsParams{}, o_.plate_angle_rad, start_s);
    const double engage_at = start_s + std::uniform_real_distribution<double>(o_.engage_min_s, o_.engage_max_s)(rng);
    double next_try = engage_at;
    double engaged_at = -1.0;
    std::string refused;
    for (;;) {
      if (shutdown_.requested()) return r;
      drain_inputs();
      const double t = vehicle_.clock_s();
      if (o_.pilot && engaged_at < 0.0 && t >= next_try) {
        const px4::CommandResult c = vehicle_.on_command(px4::kCmdDoSetMode, 1.0f, px4::kCustomMainModeOffboard);
        if (c.accepted) {
          spdlog::info("px4-sim: flight {}: pilot switched to OFFBOARD {:.2f} s after the start", r.index, t - start_s);
        } else if (c.reason != refused) {
          spdlog::info("px4-sim: flight {}: pilot's switch to OFFBOARD refused: {} (retrying every 0.5 s)", r.index,
                       c.reason);
          refused = c.reason;
        }
        next_try = t + 0.5;
      }
      if (engaged_at < 0.0 && vehicle_.commander().nav_state() == px4::NavState::kOffboard) engaged_at = t;
      (void)vehicle_.step();
      publish(vehicle_.clock_s());  // the state after the step, stamped with its own time
      pace();
      const physics::JudgeReport& judge = vehicle_.twin().judge();
      if (judge.outcome != physics::Outcome::kInFlight) {
        r.outcome = physics::to_string(judge.outcome);
        r.touchdown_speed_mps = judge.touchdown_speed_mps;
        r.touchdown_tilt_rad = judge.tilt_error_rad;
        break;
      }
      if (engaged_at >= 0.0 && t - engaged_at > o_.flight_timeout_s) {
        r.outcome = "timeout";
        break;
      }
      if (engaged_at < 0.0 && t - start_s > o_.engage_max_s + o_.flight_timeout_s) {
        r.outcome = "not_engaged";
        break;
      }
    }
    r.engaged_after_s = engaged_at < 0.0 ? -1.0 : engaged_at - start_s;
    // The pilot takes back: Position mode, published for a moment so a bridge sees the flight end.
    (void)vehicle_.on_command(px4::kCmdDoSetMode, 1.0f, px4::kCustomMainModePosCtl);
    for (int k = 0; k < 250 && !shutdown_.requested(); ++k) {
      drain_inputs();
      (void)vehicle_.step();
      publish(vehicle_.clock_s());
      pace();
    }
    return r;
  }

  void drain_inputs() {
    px4msg::OffboardControlMode_ hb;
    while (heartbeat_.take(hb) == TakeResult::kSample) {
      vehicle_.on_offboard_heartbeat(hb.position(), hb.velocity() || hb.acceleration() || hb.attitude() ||
                                                        hb.body_rate() || hb.thrust_and_torque() ||
                                                        hb.direct_actuator());
      const double now_s = static_cast<double>(px4::to_timestamp_us(std::chrono::system_clock::now())) * 1e-6;
      if (last_heartbeat_s_ > 0.0) heartbeat_intervals_.push_back(now_s - last_heartbeat_s_);
      last_heartbeat_s_ = now_s;
    }
    px4msg::TrajectorySetpoint_ t;
    while (trajectory_.take(t) == TakeResult::kSample) {
      px4::Px4TrajectorySetpoint sp;
      sp.position = widen3(t.position());
      sp.velocity = widen3(t.velocity());
      sp.acceleration = widen3(t.acceleration());
      sp.yaw = t.yaw();
      px4::WorldSetpoint w;
      if (const std::string why = px4::trajectory_setpoint_to_world(sp, o_.alignment, w); !why.empty()) {
        if (rejected_setpoints_++ % 100 == 0) spdlog::warn("px4-sim: trajectory_setpoint refused: {}", why);
        continue;
      }
      (void)vehicle_.on_trajectory_setpoint(control::PositionSetpoint{w.p_W, w.v_W, w.a_W, w.yaw_W});
      const double age_s = px4::seconds_between(t.timestamp(), px4::to_timestamp_us(std::chrono::system_clock::now()));
      if (t.timestamp() != 0) setpoint_ages_.push_back(age_s);
    }
    px4msg::VehicleCommand_ c;
    while (commands_.take(c) == TakeResult::kSample) {
      if (c.target_system() != 1 && c.target_system() != 0) continue;  // another vehicle's
      const px4::CommandResult r = vehicle_.on_command(c.command(), c.param1(), c.param2());
      spdlog::info("px4-sim: vehicle_command {} ({}, {}) {}{}", c.command(), c.param1(), c.param2(),
                   r.accepted ? "accepted" : "refused: ", r.reason);
      if (r.accepted && c.command() == px4::kCmdArmDisarm && c.param1() == 0.0f) {
        spdlog::info("px4-sim: disarmed{}", vehicle_.landed() ? "" : " in the air (forced): motors stopped");
      }
    }
  }

  void publish(double t) {
    const px4::Commander& c = vehicle_.commander();
    if (c.armed() && !was_armed_) armed_at_s_ = t;
    was_armed_ = c.armed();
    if (t >= next_odometry_s_) {
      next_odometry_s_ = t + 1.0 / o_.odometry_rate_hz - 1e-9;
      const px4::Px4Odometry od = px4::world_to_odometry(vehicle_.twin().state(), o_.alignment, us(t));
      px4msg::VehicleOdometry_ m;
      m.timestamp(us(t));
      m.timestamp_sample(od.timestamp_sample_us);
      m.pose_frame(od.pose_frame);
      m.position(to_floats<3>(od.position));
      m.q(to_floats<4>(od.q_wxyz));
      m.velocity_frame(od.velocity_frame);
      m.velocity(to_floats<3>(od.velocity));
      m.angular_velocity(to_floats<3>(od.angular_velocity));
      m.quality(100);
      if (!odometry_.write(m)) spdlog::warn("px4-sim: vehicle_odometry not published");
    }
    const auto key = std::make_tuple(c.armed(), c.nav_state(), c.failsafe(), c.user_intention());
    if (t >= next_status_s_ || key != last_status_key_) {
      next_status_s_ = t + 0.2;  // 5 Hz (dds_topics.yaml rate limit) and at every change
      last_status_key_ = key;
      bool ok = true;
      if (status_v15_) {
        px4msg::VehicleStatus_ m;
        fill_status(m, vehicle_, armed_at_s_);
        ok = status_v15_->write(m);
      } else {
        px4_msgs_v1_16::msg::dds_::VehicleStatus_ m;
        fill_status(m, vehicle_, armed_at_s_);
        ok = status_v16_->write(m);
      }
      if (!ok) spdlog::warn("px4-sim: vehicle_status not published");
    }
    const bool landed = vehicle_.landed();
    const bool contact = vehicle_.twin().contacts().any();
    if (t >= next_land_s_ || landed != last_landed_ || contact != last_contact_) {
      next_land_s_ = t + 1.0;
      last_landed_ = landed;
      last_contact_ = contact;
      px4msg::VehicleLandDetected_ m;
      m.timestamp(us(t));
      m.ground_contact(contact);
      m.maybe_landed(landed);
      m.landed(landed);
      m.at_rest(landed);
      if (!land_.write(m)) spdlog::warn("px4-sim: vehicle_land_detected not published");
    }
  }

  // One physics step of wall time; behind by more than 50 ms: resynchronize (and count it).
  void pace() {
    next_tick_ += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o_.vehicle.twin.dt_s));
    const auto now = Clock::now();
    if (now > next_tick_ + std::chrono::milliseconds(50)) {
      ++overruns_;
      next_tick_ = now;
      return;
    }
    std::this_thread::sleep_until(next_tick_);
  }

  void report(const FlightResult& r) {
    spdlog::info(
        "px4-sim: flight {}/{}: plate {:.3f} rad, heading {:+.2f} rad, offboard after {:.2f} s: {} "
        "(touchdown {:.2f} m/s, tilt {:.3f} rad)",
        r.index, o_.flights, r.plate_angle_rad, r.heading_rad, r.engaged_after_s, r.outcome, r.touchdown_speed_mps,
        r.touchdown_tilt_rad);
    if (results_) {
      results_ << "{\"flight\": " << r.index << ", \"plate_angle_rad\": " << r.plate_angle_rad
               << ", \"heading_rad\": " << r.heading_rad << ", \"engaged_after_s\": " << r.engaged_after_s
               << ", \"outcome\": \"" << r.outcome << "\", \"touchdown_speed_mps\": " << r.touchdown_speed_mps
               << ", \"touchdown_tilt_rad\": " << r.touchdown_tilt_rad << "}\n";
      results_.flush();
    }
  }

  void summary(const std::vector<FlightResult>& results) {
    const auto landed =
        std::count_if(results.begin(), results.end(), [](const FlightResult& r) { return r.outcome == "landed"; });
    spdlog::info(
        "px4-sim: {} of {} flights landed ({:.1f} %); trajectory_setpoint age at arrival p50 {:.2f} ms, "
        "p99 {:.2f} ms; heartbeat interval p50 {:.1f} ms, p99 {:.1f} ms; {} real-time overruns",
        landed, results.size(), results.empty() ? 0.0 : 100.0 * landed / results.size(),
        1e3 * percentile(setpoint_ages_, 0.5), 1e3 * percentile(setpoint_ages_, 0.99),
        1e3 * percentile(heartbeat_intervals_, 0.5), 1e3 * percentile(heartbeat_intervals_, 0.99), overruns_);
  }

  Px4SimOptions o_;
  ShutdownSignal& shutdown_;
  training::TaskConfig task_;
  physics::Airframe airframe_;
  px4::Px4Vehicle vehicle_;
  DdsParticipant dds_;
  DdsWriter<px4msg::VehicleOdometry_PubSubType> odometry_;
  DdsWriter<px4msg::VehicleLandDetected_PubSubType> land_;
  std::unique_ptr<DdsWriter<px4msg::VehicleStatus_PubSubType>> status_v15_;
  std::unique_ptr<DdsWriter<px4::VehicleStatusV1PubSubType>> status_v16_;
  DdsReader<px4msg::OffboardControlMode_PubSubType> heartbeat_;
  DdsReader<px4msg::TrajectorySetpoint_PubSubType> trajectory_;
  DdsReader<px4msg::VehicleCommand_PubSubType> commands_;
  std::ofstream results_;

  Clock::time_point next_tick_;
  double next_odometry_s_ = 0.0;
  double next_status_s_ = 0.0;
  double next_land_s_ = 0.0;
  std::tuple<bool, px4::NavState, bool, px4::NavState> last_status_key_{};
  bool last_landed_ = false;
  bool last_contact_ = false;
  bool was_armed_ = false;
  double armed_at_s_ = 0.0;
  double last_heartbeat_s_ = 0.0;
  std::vector<double> setpoint_ages_;
  std::vector<double> heartbeat_intervals_;
  std::uint64_t rejected_setpoints_ = 0;
  std::uint64_t overruns_ = 0;
};

}  // namespace

int run_px4_sim(const Px4SimOptions& options, ShutdownSignal& shutdown) {
  options.validate();
  SimRunner runner(options, shutdown);
  return runner.run();
}

}  // namespace perch::twin
