// `perch px4-sim`: a PX4-interface vehicle in perch's twin (twin/px4/px4_sim.h, docs/px4.md).
#include <CLI/CLI.hpp>

#include "twin/app/command.h"
#include "twin/dds/dds_waiter.h"
#include "twin/px4/px4_sim.h"

namespace perch::twin {

CommandRun px4_sim_command(CLI::App& sub) {
  auto o = std::make_shared<Px4SimOptions>();
  auto origin = std::make_shared<std::vector<double>>(std::vector<double>{0.0, 0.0, 0.0});
  auto engage = std::make_shared<std::vector<double>>(std::vector<double>{o->engage_min_s, o->engage_max_s});
  auto version = std::make_shared<std::string>("1.15");
  auto heading = std::make_shared<std::string>("random");
  auto params = std::make_shared<std::vector<std::string>>();
  sub.add_option("--px4-version", *version, "PX4 release whose topics and layouts to speak: 1.15 or 1.16")
      ->capture_default_str();
  sub.add_option("--px4-ns", o->px4_ns, "uxrce_dds_client namespace, e.g. uav_1 for rt/uav_1/fmu/...; empty: rt/fmu/")
      ->capture_default_str();
  sub.add_option("--domain", o->domain_id, "DDS domain id, 0..232 (PX4's UXRCE_DDS_DOM_ID)")->capture_default_str();
  add_dds_options(sub);
  sub.add_option("--task-config", o->task_config,
                 "training config TOML whose task gives the airframe and the start states (default: the defaults)");
  sub.add_option("--plate-angle", o->plate_angle_rad, "incline of the camera's plate, rad, [0, pi/2)")
      ->capture_default_str();
  sub.add_option("--flights", o->flights, "flights to fly, one after the other")->capture_default_str();
  sub.add_option("--seed", o->seed, "flight i starts where the landing benchmark's episode of seed + i does")
      ->capture_default_str();
  sub.add_flag("--randomize", o->randomize, "draw the dynamics μ per flight (docs/physics.md)");
  sub.add_option("--heading", *heading, "start yaw in perch's world, rad, or 'random' (uniform per flight)")
      ->capture_default_str();
  sub.add_option("--engage-after", *engage,
                 "the simulated pilot switches to OFFBOARD after a uniform delay in MIN,MAX s from the start")
      ->delimiter(',')
      ->expected(2)
      ->capture_default_str();
  auto no_pilot = std::make_shared<bool>(false);
  sub.add_flag("--no-pilot", *no_pilot, "no simulated pilot: only VehicleCommand_ messages switch the mode");
  sub.add_option("--flight-timeout", o->flight_timeout_s, "end a flight this long after engagement, s")
      ->capture_default_str();
  sub.add_option("--odometry-rate", o->odometry_rate_hz, "vehicle_odometry rate, Hz, [10, 500]")->capture_default_str();
  sub.add_option("--origin-enu", *origin, "where PX4's local NED origin lies in perch's world (ENU), x,y,z in m")
      ->delimiter(',')
      ->expected(3)
      ->capture_default_str();
  sub.add_option("--origin-yaw", o->alignment.yaw_rad,
                 "rotation of ENU axes onto perch's world axes about up, rad (the bridge must be given the same)")
      ->capture_default_str();
  sub.add_option("--param", *params,
                 "PX4 parameter NAME=VALUE in PX4's units (degrees for angles), repeatable, e.g. "
                 "MPC_TILTMAX_AIR=69 (the modelled names: docs/px4.md)");
  sub.add_option("--results", o->results_file, "write one JSON object per flight to this file (JSON lines)");
  return [o, origin, engage, version, heading, params, no_pilot] {
    o->version = px4::parse_px4_version(*version);
    o->alignment.origin_W = Eigen::Vector3d((*origin)[0], (*origin)[1], (*origin)[2]);
    o->engage_min_s = (*engage)[0];
    o->engage_max_s = (*engage)[1];
    o->pilot = !*no_pilot;
    if (*heading != "random") {
      try {
        o->heading_rad = std::stod(*heading);
      } catch (const std::exception&) {
        throw std::invalid_argument("px4-sim: --heading must be a number (rad) or 'random', got '" + *heading + "'");
      }
    }
    for (const std::string& p : *params) {
      const auto eq = p.find('=');
      if (eq == std::string::npos || eq == 0) {
        throw std::invalid_argument("px4-sim: --param must be NAME=VALUE, got '" + p + "'");
      }
      double value = 0.0;
      try {
        value = std::stod(p.substr(eq + 1));
      } catch (const std::exception&) {
        throw std::invalid_argument("px4-sim: --param " + p + ": the value is not a number");
      }
      px4::set_px4_parameter(o->vehicle, p.substr(0, eq), value);
    }
    o->validate();
    ShutdownSignal shutdown;
    return run_px4_sim(*o, shutdown);
  };
}

}  // namespace perch::twin
