// `perch px4-bridge`: PX4's uXRCE-DDS topics ↔ a perch set's topics (twin/px4/px4_bridge.h, docs/px4.md).
#include <CLI/CLI.hpp>

#include "training/landing_rules.h"
#include "training/training_config.h"
#include "twin/app/command.h"
#include "twin/dds/dds_waiter.h"
#include "twin/px4/px4_bridge.h"

namespace perch::twin {
CommandRun px4_bridge_command(CLI::App& sub) {
  auto o = std::make_shared<Px4BridgeOptions>();
  auto origin = std::make_shared<std::vector<double>>(std::vector<double>{0.0, 0.0, 0.0});
  sub.add_option("--ns", o->ns, "perch namespace of the drone's set: rt/<ns>/perch/...")->capture_default_str();
  sub.add_option("--px4-ns", o->px4_ns,
                 "PX4's uxrce_dds_client namespace (-n), e.g. uav_1 for rt/uav_1/fmu/...; empty for rt/fmu/...")
      ->capture_default_str();
  sub.add_option("--domain", o->domain_id, "DDS domain id, 0..232 (PX4's UXRCE_DDS_DOM_ID)")->capture_default_str();
  add_dds_options(sub);
  add_realtime_priority_option(sub);
  sub.add_option_function<int>(
      "--px4-domain", [o](int d) { o->px4_domain_id = d; },
      "PX4's topics in this DDS domain, on a participant of their own (default: --domain)");
  sub.add_flag("--px4-no-security", o->px4_no_security,
               "PX4's side without DDS Security even with --security: for a uXRCE-DDS agent not configured for "
               "the secure domain; keep that hop on the companion computer (docs/security.md)");
  sub.add_option("--px4-profile", o->px4_profile,
                 "Fast DDS participant profile of PX4's side (default: as perch's; perch_participant_companion reaches "
                 "the network: never with --px4-no-security)");
  sub.add_option("--setpoint-timeout", o->setpoint_timeout_s,
                 "Stop the offboard heartbeat when the newest position setpoint is older than this, s, (0, 5]")
      ->capture_default_str();
  sub.add_option("--odometry-timeout", o->odometry_timeout_s,
                 "Stop the offboard heartbeat when the newest odometry is older than this, s, (0, 5]")
      ->capture_default_str();
  sub.add_option("--heartbeat-rate", o->heartbeat_rate_hz,
                 "OffboardControlMode and TrajectorySetpoint rate while setpoints are fresh, Hz, [10, 200]")
      ->capture_default_str();
  sub.add_option(
         "--origin-enu", *origin,
         "Where PX4's local NED origin lies in perch's world (ENU), x,y,z in m (docs/px4.md: aligning the scene)")
      ->delimiter(',')
      ->expected(3)
      ->capture_default_str();
  sub.add_option("--origin-yaw", o->alignment.yaw_rad,
                 "Rotation of ENU axes onto perch's world axes about up, rad, [-pi, pi] (0: perch's x is east)")
      ->capture_default_str();
  sub.add_option("--episode", o->episode_id, "Episode id stamped on every drone_state (one flight)")
      ->capture_default_str();
  sub.add_option("--step-dt", o->step_dt_s,
                 "drone_state step = round(time / this): the twin's physics step, so the policy ticks on drone time, s")
      ->capture_default_str();
  sub.add_option("--rotors", o->rotor_count,
                 "Length of drone_state's rotor speeds (sent as zeros: PX4 odometry has no rotor speeds), 1..8")
      ->capture_default_str();
  sub.add_flag("--arm-and-offboard", o->arm_and_offboard,
               "DANGER: once heartbeats flow for 1 s, command PX4 into offboard mode and arm it (off by default)");
  sub.add_option("--px4-system-id", o->px4_system_id, "MAV_SYS_ID of the vehicle, target of --arm-and-offboard, 1..255")
      ->capture_default_str();
  auto goal = std::make_shared<std::vector<double>>();
  sub.add_option("--goal", *goal,
                 "Publish this landing goal (latched): the real landing point in perch's world, x,y,z in m "
                 "(docs/px4.md); none by default")
      ->delimiter(',')
      ->expected(3);
  sub.add_option("--plate-angle", o->plate_angle_rad, "--goal: incline of the real plate about x_W, rad, (-pi/2, pi/2)")
      ->capture_default_str();
  auto scene_goal = std::make_shared<bool>(false);
  sub.add_flag("--scene-goal", *scene_goal,
               "the goal of perch's own scene at --plate-angle (what px4-sim flies), instead of --goal");
  auto no_commit = std::make_shared<bool>(false);
  sub.add_flag("--no-commit", *no_commit,
               "do not force-disarm PX4 at the goal (the perch commit; on by default with a goal)");
  sub.add_option("--task-config", o->task_config,
                 "training config TOML whose task gives the airframe (--scene-goal) and the commit's goal tolerance");
  auto version = std::make_shared<std::string>("1.15");
  sub.add_option("--px4-version", *version, "PX4 release whose topics and layouts to speak: 1.15 or 1.16")
      ->capture_default_str();
  sub.add_option("--align-timeout", o->align_timeout_s,
                 "start the episode this long after OFFBOARD engaged even if the heading is not aligned, s")
      ->capture_default_str();
  return [o, origin, goal, scene_goal, no_commit, version] {
    o->alignment.origin_W = Eigen::Vector3d((*origin)[0], (*origin)[1], (*origin)[2]);
    o->px4_version = px4::parse_px4_version(*version);
    o->commit_at_goal = !*no_commit;
    if (!goal->empty() && *scene_goal) throw std::invalid_argument("px4-bridge: give --goal or --scene-goal, not both");
    if (!goal->empty()) o->goal_p_W = Eigen::Vector3d((*goal)[0], (*goal)[1], (*goal)[2]);
    if (*scene_goal) {
      const training::TaskConfig task =
          o->task_config.empty() ? training::TaskConfig{} : training::load_training_config(o->task_config).task;
      const training::Goal g =
          training::landing_goal(physics::load_airframe_by_name(task.airframe), o->plate_angle_rad);
      o->goal_p_W = g.segment<3>(training::GoalLayout::kPosition);
    }
    o->validate();
    ShutdownSignal shutdown;
    return run_px4_bridge(*o, shutdown);
  };
}

}  // namespace perch::twin
