#pragma once
// Airframe parameters: constant, loaded from a TOML file in physics/airframes/, validated once at
// load (style.md §3). State lives elsewhere (RigidBodyState, rotor speeds).

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "physics/scene.h"

namespace perch::physics {

/// One rotor of a general multirotor; the mixer (eq. 1.1 generalized) is built from these.
struct RotorSpec {
  Eigen::Vector3d p_BR_B = Eigen::Vector3d::Zero();  ///< rotor hub position in B, m
  /// Sign of the rotor's reaction (drag) moment about +z_B: +1 or −1. Yaw moment of rotor i is
  /// yaw_sign_i · k_m · ω_i² (the k_m column signs of eq. 1.1).
  int yaw_sign = 1;
};

/// A foot of the landing gear: a sphere rigidly attached to the body.
struct FootSpec {
  Eigen::Vector3d p_BF_B = Eigen::Vector3d::Zero();  ///< foot centre in B, m
  double radius_m = 0.01;
};

struct Airframe {
  std::string name;    ///< e.g. "x500"
  std::string source;  ///< where the numbers came from (free text)

  double mass_kg = 0.0;                                         ///< m (eq. 1.3, 1.11)
  Eigen::Vector3d inertia_diag_kgm2 = Eigen::Vector3d::Zero();  ///< principal inertia I_cm (eq. 1.11), kg m²

  std::vector<RotorSpec> rotors;
  double thrust_coefficient = 0.0;     ///< k_f: thrust per rotor = k_f ω², N/(rad/s)²  (eq. 1.1)
  double moment_coefficient = 0.0;     ///< k_m: drag moment per rotor = k_m ω², N m/(rad/s)² (eq. 1.1)
  double rotor_speed_min_radps = 0.0;  ///< idle / minimum commanded rotor speed, rad/s
  double rotor_speed_max_radps = 0.0;  ///< maximum rotor speed, rad/s
  double motor_time_constant_s = 0.0;  ///< first-order motor lag; 0 = instantaneous (thesis §1.1.1)

  // Quadratic body-frame drag (eq. 1.4): F = −½ ρ diag(A) diag(C_d) v |v|.
  double air_density_kgpm3 = 1.225;                            ///< ρ, kg/m³ (ISA sea level)
  Eigen::Vector3d drag_area_m2 = Eigen::Vector3d::Zero();      ///< A_x, A_y, A_z, m²
  Eigen::Vector3d drag_coefficient = Eigen::Vector3d::Zero();  ///< C_dx, C_dy, C_dz, dimensionless

  // Collision geometry: a box for the frame plus spherical feet.
  Eigen::Vector3d body_half_extents_m = Eigen::Vector3d::Zero();  ///< central frame box, half sizes in B, m
  std::vector<FootSpec> feet;
  double arm_length_m = 0.0;    ///< for rendering; derived from rotor positions if 0
  double rotor_radius_m = 0.0;  ///< for rendering

  // Contact material of the drone's shapes. Bullet multiplies the two bodies' coefficients, so with
  // the default 1.0 the scene's friction and restitution (SceneParams) are the effective ones.
  double contact_friction = 1.0;     ///< Coulomb friction factor, dimensionless, ≥ 0
  double contact_restitution = 1.0;  ///< restitution factor, dimensionless, in [0, 1]
};

/// Checks every field; throws std::runtime_error "airframe <where>: <field> must be ..., got <v>".
void validate_airframe(const Airframe& airframe, const std::string& where);

}  // namespace perch::physics

namespace perch::physics {

/// Loads and validates an airframe TOML file. Throws std::runtime_error naming the file, the field
/// and the bad value, e.g. "airframe x500.toml: mass_kg must be > 0 kg, got -2".
[[nodiscard]] Airframe load_airframe(const std::filesystem::path& file);

/// Loads a shipped airframe by name ("x500", "crazyflie2") from physics/airframes/ (under
/// physics::data_dir(), or $PERCH_AIRFRAME_DIR when set). Throws, listing the known names, if absent.
[[nodiscard]] Airframe load_airframe_by_name(const std::string& name);

/// Height of the body origin above a surface every foot rests on with z_B along its normal: the
/// depth of the lowest foot point below the body origin, m.
[[nodiscard]] double com_height_on_feet_m(const Airframe& airframe);

/// The landing point in W: the body origin when the feet rest on the plate centre with z_B along
/// the plate normal, raised `clearance_m` along the normal. The one definition of the landing
/// task's goal position, the demonstrators' targets and the drop scenario's start.
[[nodiscard]] Eigen::Vector3d landing_point_W(const Airframe& airframe, const PlateFrame& plate,
                                              double clearance_m = 0.0);

/// The folder load_airframe_by_name reads: $PERCH_AIRFRAME_DIR, else data_dir()/physics/airframes.
[[nodiscard]] std::filesystem::path airframe_directory();

}  // namespace perch::physics
