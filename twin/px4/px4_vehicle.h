#pragma once
// The vehicle behind `perch px4-sim` (docs/px4.md), without DDS: perch's Bullet twin (airframe,
// contact, landing judge) flown by PX4's controller cascade (control/px4_controller.h) in the mode
// PX4's commander (px4_commander.h) is in. One step() is one physics step; the caller (px4_sim.cpp)
// brings the PX4 messages in and out, converted to perch's world W (ENU/FLU).
//
// Flight modes: disarmed → every rotor at its minimum speed (motors stopped); POSCTL and AUTO_LOITER
// → hold the position and yaw where the mode was entered (Position mode with centred sticks);
// OFFBOARD → the newest trajectory setpoint (the hold until one arrives); AUTO_LAND → descend at
// MPC_LAND_SPEED over the point where landing started. The land detector says `landed` when the
// twin's feet or body have touched something with the vehicle nearly at rest for kLandTriggerS
// (then the motors idle, and Land mode disarms after COM_DISARM_LAND); it clears when the contact
// ends. (A feet-first touchdown on the plate idles the motors at once in any case: the twin's own
// rule, physics::TwinOptions::motor_idle_after_touchdown.)

#include <optional>
#include <string>

#include "control/px4_controller.h"
#include "physics/airframe.h"
#include "physics/dynamics_params.h"
#include "physics/scene.h"
#include "physics/twin.h"
#include "twin/px4/px4_commander.h"

namespace perch::twin::px4 {

struct Px4VehicleOptions {
  control::Px4ControllerParams controller;  ///< PX4's MPC_* / MC_* parameters
  CommanderParams commander;                ///< COM_* parameters
  double land_speed_mps = 0.7;              ///< MPC_LAND_SPEED, m/s, > 0
  physics::TwinOptions twin;                ///< physics step, judge; the time limit bounds one episode

  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// Sets one PX4 parameter by its PX4 name and PX4 unit (angles in degrees, as PX4 stores them):
/// MPC_XY_P, MPC_Z_P, MPC_{XY,Z}_VEL_{P,I,D}_ACC, MPC_XY_VEL_MAX, MPC_Z_VEL_MAX_{UP,DN},
/// MPC_TILTMAX_AIR, MPC_THR_{MIN,MAX,HOVER,XY_MARG}, MPC_LAND_SPEED, MC_{ROLL,PITCH,YAW}_P,
/// MC_YAW_WEIGHT, MC_{ROLL,PITCH,YAW}RATE_{P,I,D,K,MAX}, MC_{RR,PR,YR}_INT_LIM, COM_OF_LOSS_T,
/// COM_OBL_RC_ACT, COM_DISARM_LAND. Throws std::invalid_argument for an unknown name (listing these)
/// or a non-finite value; ranges are checked by validate().
void set_px4_parameter(Px4VehicleOptions& options, const std::string& name, double value);

class Px4Vehicle {
 public:
  Px4Vehicle(const physics::Airframe& airframe, const physics::SceneParams& scene, const Px4VehicleOptions& options);

  /// A new flight: the vehicle hovers at s0 (armed, Position mode holding s0's position and
  /// yaw), with dynamics μ, over a plate at `plate_angle_rad`. `clock_s` is the vehicle's clock
  /// (PX4's time since boot), which keeps running across flights.
  void reset(const physics::RigidBodyState& s0, const physics::DynamicsParams& mu, double plate_angle_rad,
             double clock_s);

  void on_offboard_heartbeat(bool position, bool other_levels);
  /// The newest offboard trajectory setpoint in W (position, velocity / acceleration feed-forward,
  /// yaw). Non-finite position or yaw: refused (false), the previous one stays.
  bool on_trajectory_setpoint(const control::PositionSetpoint& setpoint_W);
  [[nodiscard]] CommandResult on_command(std::uint32_t command, float param1, float param2);

  /// One physics step: commander rules, the mode's setpoint, the cascade, the twin.
  physics::StepStatus step();

  [[nodiscard]] double clock_s() const { return clock0_s_ + twin_.time_s(); }
  [[nodiscard]] const physics::Twin& twin() const { return twin_; }
  [[nodiscard]] const Commander& commander() const { return commander_; }
  [[nodiscard]] bool landed() const { return landed_; }
  /// Vertical speed below which (with a contact) the land detector says landed, m/s.
  static constexpr double kLandedSpeedMps = 0.1;
  /// How long the landed condition must hold, s (PX4's LNDMC_TRIG_TIME default).
  static constexpr double kLandTriggerS = 1.0;

 private:
  void enter_mode(NavState mode);

  Px4VehicleOptions options_;
  physics::Twin twin_;
  control::Px4Controller controller_;
  Commander commander_;
  Eigen::VectorXd rotor_cmd_;
  Eigen::VectorXd idle_cmd_;
  double clock0_s_ = 0.0;
  NavState mode_ = NavState::kPosCtl;
  bool was_armed_ = true;
  control::PositionSetpoint hold_;
  std::optional<control::PositionSetpoint> offboard_;
  bool landed_ = false;
  double resting_s_ = 0.0;
};

}  // namespace perch::twin::px4
